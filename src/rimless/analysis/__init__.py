"""Gait analysis on the post-impact section: step maps, periodic orbits, continuation."""

from rimless.analysis.bifurcation import bifurcation_diagram, classify, long_format, phase_analysis
from rimless.analysis.confirmed import (
    LYAPUNOV,
    SHOOTING,
    Lyapunov,
    Shooting,
    simulate,
    simulate_batch,
)
from rimless.analysis.continuation import Bifurcation, Branch, BranchPoint, continue_orbit
from rimless.analysis.continuation2 import Curve, continue_bifurcation
from rimless.analysis.design import Design, design_gait
from rimless.analysis.lyapunov import LyapunovSpectrum, lyapunov_scan, lyapunov_spectrum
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
from rimless.analysis.terrain import GSN, MFPT, SegmentTerrain, gsn, mfpt, walk

__all__ = ["StepMap", "SectionMap", "CompliantStepMap", "RigidStepMap", "MapResult",
           "MapFailure", "Orbit", "find_orbit", "floquet", "confirm_gait", "confirm_gaits",
           "minimal_period", "map_jacobian", "lyapunov_exponent", "continue_orbit",
           "Branch", "BranchPoint", "Bifurcation", "bifurcation_diagram", "classify",
           "long_format", "phase_analysis",
           "continue_bifurcation", "Curve", "lyapunov_spectrum", "lyapunov_scan",
           "LyapunovSpectrum", "design_gait", "Design", "SHOOTING", "Shooting", "simulate",
           "simulate_batch", "SegmentTerrain", "MFPT", "GSN", "mfpt", "gsn", "walk",
           "LYAPUNOV", "Lyapunov"]

