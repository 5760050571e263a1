"""rimless: passive dynamic walking of a rimless wheel with compliant feet."""

from .params import ParameterError, Params
from .sim.api import simulate
from .sim.batch import grid_points, simulate_batch
from .sim.options import PeriodOptions, SolverOptions
from .sim.period import detect_period
from .sim.result import SimResult, StepRecords, Trajectory
from .status import Status

__version__ = "0.1.0"

__all__ = ["Params", "ParameterError", "simulate", "simulate_batch", "grid_points", "SolverOptions", "PeriodOptions",
           "detect_period", "SimResult", "StepRecords", "Trajectory", "Status", "__version__"]
