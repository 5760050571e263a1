"""The rimless wheel with compliant (designed-shape) feet of Zheng et al."""
