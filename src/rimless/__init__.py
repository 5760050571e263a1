"""Passive dynamic walking of a rimless wheel with compliant feet, and of other walkers.

All on the same generic hybrid engine; the names below are the public API.
"""

from rimless._version import __version__
from rimless.analysis import (
    Branch,
    CompliantStepMap,
    Curve,
    Design,
    LyapunovSpectrum,
    Orbit,
    RigidStepMap,
    StepMap,
    bifurcation_diagram,
    continue_bifurcation,
    continue_orbit,
    design_gait,
    find_orbit,
    floquet,
    lyapunov_exponent,
    lyapunov_spectrum,
    phase_analysis,
)
from rimless.analysis.confirmed import simulate, simulate_batch
from rimless.analysis.terrain import GSN, MFPT, SegmentTerrain, gsn, mfpt
from rimless.hybrid.batch import grid_points
from rimless.hybrid.contract import ModelContractError, check_model
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.params import ParameterError
from rimless.hybrid.period import GaitClass, classify_gait, detect_period
from rimless.hybrid.result import (
    BatchResult,
    Feasibility,
    FeasibilityCheck,
    SimResult,
    StepRecords,
    Trajectory,
)
from rimless.hybrid.spec import (
    EventKind,
    EventSpec,
    FeasibilitySpec,
    ModelSpec,
    RecordSpec,
    TerrainSpec,
)
from rimless.hybrid.status import ModelStatus, Status
from rimless.models import available as available_models
from rimless.models import get as get_model
from rimless.models.compliant.params import Params
from rimless.models.rigid.model import RigidParams
from rimless.models.simplest.params import SimplestParams
from rimless.sweeps import basin_fractions, basins, load_sweep, run_sweep, sweep_status

__all__ = ["Params", "RigidParams", "SimplestParams", "ParameterError", "simulate",
           "simulate_batch", "BatchResult", "grid_points", "SolverOptions", "PeriodOptions",
           "detect_period", "classify_gait", "GaitClass", "SimResult", "StepRecords",
           "Trajectory", "Feasibility", "FeasibilityCheck", "FeasibilitySpec", "Status",
           "ModelSpec", "EventSpec", "EventKind", "RecordSpec", "ModelStatus", "check_model",
           "ModelContractError", "get_model", "available_models", "StepMap",
           "CompliantStepMap", "RigidStepMap", "Orbit", "find_orbit", "floquet",
           "lyapunov_exponent", "continue_orbit", "Branch", "bifurcation_diagram",
           "phase_analysis", "basins", "basin_fractions", "continue_bifurcation", "Curve",
           "lyapunov_spectrum", "LyapunovSpectrum", "design_gait", "Design", "run_sweep",
           "load_sweep", "sweep_status", "SegmentTerrain", "MFPT", "GSN", "mfpt", "gsn",
           "TerrainSpec", "__version__"]
