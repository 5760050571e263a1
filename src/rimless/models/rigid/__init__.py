"""The rigid rimless wheel: the analytic limit the compliant wheel is checked against."""
