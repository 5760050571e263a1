"""rimless: passive dynamic walking of a rimless wheel with compliant feet."""

from .gait import (Branch, CompliantStepMap, Orbit, RigidStepMap, bifurcation_diagram,
                   continue_orbit, find_orbit, floquet, lyapunov_exponent, phase_analysis)
from .model.rigid import RigidParams
from .params import ParameterError, Params
from .sim.api import simulate
from .sim.batch import grid_points, simulate_batch
from .sim.options import PeriodOptions, SolverOptions
from .sim.period import GaitClass, classify_gait, detect_period
from .sim.result import SimResult, StepRecords, Trajectory
from .status import Status
from .sweeps import load_sweep, run_sweep, sweep_status

__version__ = "0.1.0"

__all__ = ["Params", "ParameterError", "simulate", "simulate_batch", "grid_points", "SolverOptions", "PeriodOptions",
           "detect_period", "classify_gait", "GaitClass", "SimResult", "StepRecords",
           "Trajectory", "Status", "RigidParams",
           "CompliantStepMap", "RigidStepMap", "Orbit", "find_orbit", "floquet",
           "lyapunov_exponent", "continue_orbit", "Branch", "bifurcation_diagram",
           "phase_analysis", "run_sweep", "load_sweep", "sweep_status", "__version__"]
