"""``simulate``: the one verb of the simulation layer."""

from __future__ import annotations


import numpy as np

from ..model.compliant import CompliantWheel
from ..params import ParameterError, Params, finite_real
from .options import PeriodOptions, SolverOptions
from .reference import run_reference
from .result import SimResult

__all__ = ["simulate", "ENGINES"]

ENGINES = ("fast", "scipy")


def _check_time(name: str, v, unit: str = " [s]") -> None:
    if finite_real(name, v, f"a finite number > 0{unit}") <= 0:
        raise ParameterError(f"{name}: expected a finite number > 0{unit}, received {v!r}")


def simulate(params: Params | None = None, t_end: float = 30.0, *, engine: str = "fast",
             solver: SolverOptions | None = None, period: PeriodOptions | None = None,
             y0: np.ndarray | None = None, initial_rate: float = 5.0,
             dense: float | None = None) -> SimResult:
    """Simulate the compliant-foot rimless wheel for ``t_end`` seconds.

    ``params``: model parameters (Table I, slope 0.18 by default). ``engine``: ``"fast"``
    (compiled, the default) or ``"scipy"`` (the reference path, ``solve_ivp``); both give
    the same result object and agree to ~1e-12. ``solver``/``period``: integrator and period-detection settings.
    ``y0``: initial state [x, z, th1, th2, xd, zd, th1d, th2d]; by default the paper's double
    support with th1dot = ``initial_rate`` [rad/s]. ``dense``: sample the trajectory every
    ``dense`` seconds (off by default). Failures are returned as a status, not raised;
    bad input raises ``ParameterError``.
    """
    params = Params() if params is None else params
    if not isinstance(params, Params):
        raise ParameterError(f"params: expected a rimless.Params, received "
                             f"{type(params).__name__}")
    _check_time("t_end", t_end)
    if dense is not None:
        _check_time("dense", dense)
    if not isinstance(engine, str) or engine not in ENGINES:
        raise ParameterError(f"engine: expected one of {'|'.join(ENGINES)}, received {engine!r}")
    solver = SolverOptions() if solver is None else solver
    period = PeriodOptions() if period is None else period
    if not isinstance(solver, SolverOptions) or not isinstance(period, PeriodOptions):
        raise ParameterError(f"solver, period: expected SolverOptions and PeriodOptions, "
                             f"received {type(solver).__name__}, {type(period).__name__}")
    model = CompliantWheel(params)
    if y0 is None:
        y0 = model.initial_state(finite_real("initial_rate", initial_rate,
                                             "a finite number [rad/s]"))
    else:
        try:
            y0 = np.asarray(y0, dtype=float)
        except (TypeError, ValueError, OverflowError):
            raise ParameterError(f"y0: expected {model.state_dim} numbers, received "
                                 f"{y0!r:.60}") from None
        if y0.shape != (model.state_dim,):
            raise ParameterError(f"y0: expected shape ({model.state_dim},), received "
                                 f"{y0.shape}")
    if engine == "fast":
        from .fast import run_fast  # imports numba and loads (or compiles) the kernel
        return run_fast(params, y0, float(t_end), solver, period, dense)
    return run_reference(model, y0, float(t_end), solver, period, dense)
