"""Gait analysis on the post-impact section: step maps, periodic orbits, continuation."""

from rimless.analysis.bifurcation import bifurcation_diagram, classify, long_format, phase_analysis
from rimless.analysis.continuation import Bifurcation, Branch, BranchPoint, continue_orbit
from rimless.analysis.orbits import (
                     Orbit,
                     confirm_gait,
                     confirm_gaits,
                     find_orbit,
                     floquet,
                     lyapunov_exponent,
                     map_jacobian,
                     minimal_period,
)
from rimless.analysis.stepmap import (
                     CompliantStepMap,
                     MapFailure,
                     MapResult,
                     RigidStepMap,
                     SectionMap,
                     StepMap,
)

__all__ = ["StepMap", "SectionMap", "CompliantStepMap", "RigidStepMap", "MapResult",
           "MapFailure", "Orbit", "find_orbit", "floquet", "confirm_gait", "confirm_gaits",
           "minimal_period", "map_jacobian", "lyapunov_exponent", "continue_orbit",
           "Branch", "BranchPoint", "Bifurcation", "bifurcation_diagram", "classify",
           "long_format", "phase_analysis"]
