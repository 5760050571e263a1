"""``simulate``: the one verb of the simulation layer."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..model.compliant import CompliantWheel
from ..params import ParameterError, Params
from . import reasons
from .options import PeriodOptions, SolverOptions
from .reference import run_reference
from .result import SimResult

__all__ = ["simulate", "ENGINES"]

ENGINES = ("fast", "scipy")


def _check_time(name: str, v, unit: str = " [s]") -> None:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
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

    The gait is classified on the trailing window (``classify_gait``); a tail that still
    contracts at ``t_end`` (``not_converged``) is run once more, from the start, to
    ``t_end + period.max_extension``. Unless ``period.confirm`` is False, a periodic or
    not-converged gait is then confirmed by shooting (``rimless.gait.confirm_gait``), which
    sets ``gait.confirmed`` and the slowest Floquet multiplier.
    """
    params = Params() if params is None else params
    if not isinstance(params, Params):
        raise ParameterError(f"params: expected a rimless.Params, received "
                             f"{type(params).__name__}")
    _check_time("t_end", t_end)
    if dense is not None:
        _check_time("dense", dense)
    if engine not in ENGINES:
        raise ParameterError(f"engine: expected one of {'|'.join(ENGINES)}, received {engine!r}")
    solver = SolverOptions() if solver is None else solver
    period = PeriodOptions() if period is None else period
    model = CompliantWheel(params)
    if y0 is None:
        if not math.isfinite(initial_rate):
            raise ParameterError(f"initial_rate: expected a finite number [rad/s], received "
                                 f"{initial_rate!r}")
        y0 = model.initial_state(initial_rate)
    else:
        y0 = np.asarray(y0, dtype=float)
        if y0.shape != (model.state_dim,):
            raise ParameterError(f"y0: expected shape ({model.state_dim},), received "
                                 f"{y0.shape}")
    if engine == "fast":
        from .fast import run_fast  # imports numba and loads (or compiles) the kernel

        def run(t: float, opts: PeriodOptions) -> SimResult:
            return run_fast(params, y0, t, solver, opts, dense)
    else:
        def run(t: float, opts: PeriodOptions) -> SimResult:
            return run_reference(model, y0, t, solver, opts, dense)
    res = run(float(t_end), period)
    t_ext = float(t_end) + period.max_extension
    if res.gait is not None and res.gait.kind == "not_converged" and res.t_final < t_ext:
        # the tail still contracts: once more, from t = 0 (one run's records), to the bound
        wall = res.wall_time
        res = run(t_ext, dataclasses.replace(period, max_extension=0.0))
        reason = reasons.extended(res.t_final) if res.reason == reasons.walked(t_ext) \
            else res.reason
        res = dataclasses.replace(res, reason=reason, wall_time=wall + res.wall_time)
    if (period.confirm is None or period.confirm) and res.gait is not None:
        from ..gait.orbits import confirm_gait
        from ..gait.stepmap import CompliantStepMap

        gait = confirm_gait(CompliantStepMap(params), res.gait, res.steps.section)
        res = dataclasses.replace(res, gait=gait, period=gait.period, period_reason=gait.reason)
    return res
