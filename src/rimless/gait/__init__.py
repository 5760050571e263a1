"""Gait analysis on the post-impact section: step maps, periodic orbits, continuation."""

from .bifurcation import bifurcation_diagram, classify, long_format, phase_analysis
from .continuation import Bifurcation, Branch, BranchPoint, continue_orbit
from .orbits import Orbit, find_orbit, floquet, lyapunov_exponent, map_jacobian
from .stepmap import CompliantStepMap, MapFailure, MapResult, RigidStepMap, StepMap

__all__ = ["StepMap", "CompliantStepMap", "RigidStepMap", "MapResult", "MapFailure", "Orbit",
           "find_orbit", "floquet", "map_jacobian", "lyapunov_exponent", "continue_orbit",
           "Branch", "BranchPoint", "Bifurcation", "bifurcation_diagram", "classify",
           "long_format", "phase_analysis"]
