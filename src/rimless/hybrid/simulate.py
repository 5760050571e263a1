"""``simulate``: the one verb of the simulation layer.

``dense`` sampling is bounded: at most ``MAX_DENSE_SAMPLES`` samples over ``t_end`` and the
period detection's largest extension, refused up front (``ParameterError``)."""

from __future__ import annotations

import dataclasses

import numpy as np

from rimless.models.compliant.model import CompliantWheel
from rimless.hybrid.params import ParameterError, finite_real, positive_real
from rimless.models.compliant.params import Params
from rimless.hybrid import reasons
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.reference import run_reference
from rimless.hybrid.result import SimResult

__all__ = ["simulate", "ENGINES"]

ENGINES = ("fast", "scipy")
# Dense samples are held in memory (9 floats each: t and the state): 10^7 samples are
# 0.7 GB. Beyond that, sample more coarsely or simulate in pieces from ``y0``.
MAX_DENSE_SAMPLES = 10_000_000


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
    not-converged gait is then confirmed by shooting (``rimless.analysis.confirm_gait``), which
    sets ``gait.confirmed`` and the slowest Floquet multiplier.
    """
    params = Params() if params is None else params
    if not isinstance(params, Params):
        raise ParameterError(f"params: expected a rimless.Params, received "
                             f"{type(params).__name__}")
    positive_real("t_end", t_end, " [s]")
    if dense is not None:
        positive_real("dense", dense, " [s]")
    if not isinstance(engine, str) or engine not in ENGINES:
        raise ParameterError(f"engine: expected one of {'|'.join(ENGINES)}, received {engine!r}")
    solver = SolverOptions() if solver is None else solver
    period = PeriodOptions() if period is None else period
    for name, v, cls in (("solver", solver, SolverOptions), ("period", period, PeriodOptions)):
        if not isinstance(v, cls):
            raise ParameterError(f"{name}: expected a rimless {cls.__name__} or None, received "
                                 f"{type(v).__name__}")
    if dense is not None and (t_end + period.max_extension) / dense > MAX_DENSE_SAMPLES:
        raise ParameterError(f"dense: (t_end + max_extension) / dense = "
                             f"{(t_end + period.max_extension) / dense:.3g} samples, expected at "
                             f"most {MAX_DENSE_SAMPLES}; received dense={dense!r} s")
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
        from rimless.hybrid.fast import run_fast  # imports numba and loads (or compiles) the kernel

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
        from rimless.analysis.orbits import confirm_gait
        from rimless.analysis.stepmap import CompliantStepMap

        gait = confirm_gait(CompliantStepMap(params), res.gait, res.steps.section)
        res = dataclasses.replace(res, gait=gait, period=gait.period, period_reason=gait.reason)
    return res
