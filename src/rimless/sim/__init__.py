"""Simulation layer: hybrid integration of a model, results, period detection."""
