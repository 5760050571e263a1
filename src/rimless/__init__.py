"""rimless: passive dynamic walking of a rimless wheel with compliant feet."""

from .params import ParameterError, Params
from .sim.api import simulate
from .sim.options import PeriodOptions, SolverOptions
from .sim.period import detect_period
from .sim.result import SimResult, StepRecords, Trajectory
from .status import Status

__version__ = "0.1.0"

__all__ = ["Params", "ParameterError", "simulate", "SolverOptions", "PeriodOptions",
           "detect_period", "SimResult", "StepRecords", "Trajectory", "Status", "__version__"]
