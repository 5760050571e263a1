"""``simulate``: the one verb of the simulation layer, for any model.

``dense`` sampling is bounded: at most ``MAX_DENSE_SAMPLES`` samples over ``t_end`` and the
period detection's largest extension, refused up front (``ParameterError``).
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import numpy as np

from rimless.hybrid import reasons
from rimless.hybrid.confirm import (
    ChaosTest,
    Confirmation,
    check_chaos,
    check_confirmation,
    judge_tails,
    not_confirmed_here,
)
from rimless.hybrid.feasibility import evaluate as feasibility_of
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.params import ParameterError, finite_real, positive_real
from rimless.hybrid.result import SimResult
from rimless.hybrid.spec import ModelSpec, resolve

__all__ = ["ENGINES", "simulate"]

ENGINES = ("auto", "fast", "scipy")
# Dense samples are held in memory (1 + N_STATE floats each): 10^7 samples of an 8-state
# model are 0.7 GB. Beyond that, sample more coarsely or simulate in pieces from ``y0``.
MAX_DENSE_SAMPLES = 10_000_000


def simulate(params: Any = None, t_end: float = 30.0, *, model: ModelSpec | str | None = None,
             engine: str = "auto", solver: SolverOptions | None = None,
             period: PeriodOptions | None = None, y0: np.ndarray | None = None,
             initial_rate: float | None = None, dense: float | None = None,
             confirm: Confirmation | None = None,
             chaos: ChaosTest | None = None) -> SimResult:
    """Simulate a walker for ``t_end``.

    Failures are returned as a status, not raised; bad input raises ``ParameterError``.

    Parameters
    ----------
    params : params, optional
        The parameters of any registered model (the model follows from their type,
        ``type(params).MODEL``), or of the model ``model`` (default params
        ``model.params_type()``). Without either: the default model
        (``rimless.models.DEFAULT``, ``rimless.Params()``: Table I, slope 0.18).
    t_end : float
        The simulated time, in the model's time unit (seconds for the default model).
    model : ModelSpec or str, optional
        A registered name, an import path ``package.module:ATTRIBUTE``, or the ModelSpec of a
        model defined outside the package.
    engine : {"auto", "fast", "scipy"}
        ``"fast"`` (compiled) or ``"scipy"`` (the reference path, ``solve_ivp``); both give
        the same result object and agree to ~1e-12. ``"auto"`` (the default): the fast
        engine once compiled on this machine, the scipy one while its runs cost less than
        the compile (``rimless.hybrid.auto``); ``SimResult.engine`` says which ran.
    solver : SolverOptions, optional
        The integrator settings (default ``SolverOptions()``).
    period : PeriodOptions, optional
        The period-detection settings (default ``PeriodOptions()``, whose transient is the
        compliant wheel's 20 s: pass a model's ``ModelSpec.transient`` for another).
    y0 : ndarray, optional
        The initial state (the model's ``state_names``); by default the model's
        ``initial_state`` from ``initial_rate``.
    initial_rate : float, optional
        The rate of that start (None: the model's ``ModelSpec.initial_rate``; for the
        default model the paper's start at 5 rad/s).
    dense : float, optional
        Sample the trajectory every ``dense`` (off by default).
    confirm : Confirmation, optional
        What confirms the gait (see Notes); ``rimless.simulate`` passes the shooting.
    chaos : ChaosTest, optional
        What alone makes a settled tail ``aperiodic`` (see Notes); ``rimless.simulate``
        passes the largest Lyapunov exponent (``rimless.analysis.LYAPUNOV``).

    Returns
    -------
    SimResult
        The status and its reason, the gait class and period, the per-step records, the
        feasibility verdict of the gait's steps (``rimless.hybrid.feasibility``) and the
        trajectory when ``dense`` is given.

    Notes
    -----
    The gait is classified on the trailing window (``classify_gait``); a tail that still
    contracts at ``t_end``, or has settled with no period (both ``not_converged``), is run
    once more, from the start, to ``t_end + period.max_extension``. A tail still settled with
    no period there is ``aperiodic`` only when ``chaos`` finds its largest Lyapunov exponent
    above 0 beyond its uncertainty (``judge_chaos``), else it stays ``not_converged`` (also
    without a ``chaos``). With a ``confirm`` (a ``Confirmation``) and unless
    ``period.confirm`` is False, a periodic or not-converged gait is then confirmed by it;
    ``rimless.simulate`` passes the shooting (``rimless.analysis.SHOOTING``:
    ``confirm_gait`` on the model's ``StepMap``), which sets ``gait.confirmed`` and the
    slowest Floquet multiplier: only for the orbit the simulated tail approaches, on a
    section that holds the simulated state (else not confirmed, and ``gait.reason`` says
    why). Without ``confirm`` the gait is not confirmed, and ``period.confirm=True`` raises
    ``ParameterError`` (this layer does not shoot).
    """
    spec = resolve(model if model is not None else params)
    params = spec.params_type() if params is None else params
    if not isinstance(params, spec.params_type):
        raise ParameterError(f"params: expected a {spec.params_type.__name__} (the model "
                             f"{spec.name!r}), received {type(params).__name__}")
    t_end = positive_real("t_end", t_end, " [s]")
    if dense is not None:
        dense = positive_real("dense", dense, " [s]")
    if not isinstance(engine, str) or engine not in ENGINES:
        raise ParameterError(f"engine: expected one of {'|'.join(ENGINES)}, received {engine!r}")
    solver = SolverOptions() if solver is None else solver
    for name, v, want in (("solver", solver, SolverOptions), ("period", period, PeriodOptions)):
        if v is not None and not isinstance(v, want):
            raise ParameterError(f"{name}: expected a {want.__name__} or None, received "
                                 f"{type(v).__name__}")
    period = PeriodOptions() if period is None else period
    for name, v, cls in (("solver", solver, SolverOptions), ("period", period, PeriodOptions)):
        if not isinstance(v, cls):
            raise ParameterError(f"{name}: expected a rimless {cls.__name__} or None, received "
                                 f"{type(v).__name__}")
    solver = solver.for_model(spec)  # the model's max_step where none is given
    confirm = check_confirmation(confirm)
    chaos = check_chaos(chaos)
    if period.confirm and confirm is None:
        raise not_confirmed_here("rimless.hybrid.simulate.simulate")
    if dense is not None and (t_end + period.max_extension) / dense > MAX_DENSE_SAMPLES:
        raise ParameterError(f"dense: (t_end + max_extension) / dense = "
                             f"{(t_end + period.max_extension) / dense:.3g} samples, expected at "
                             f"most {MAX_DENSE_SAMPLES}; received dense={dense!r} s")
    n_state = len(spec.state_names)
    if y0 is None:
        rate = spec.initial_rate if initial_rate is None else initial_rate
        y0 = spec.initial_state(params, finite_real("initial_rate", rate, "a finite number"))
    else:
        try:
            y0 = np.asarray(y0, dtype=float)
        except (TypeError, ValueError, OverflowError):
            raise ParameterError(f"y0: expected {n_state} numbers, received "
                                 f"{y0!r:.60}") from None
        if y0.shape != (n_state,):
            raise ParameterError(f"y0: expected shape ({n_state},), received {y0.shape}")
    interpreted = False  # the scipy path on the kernels as plain Python (auto's first tier)
    if engine == "auto":
        from rimless.hybrid import auto as tiers

        # a run past the transient is confirmed by shooting (with ``confirm``), whose step map
        # runs on the fast RK45 engine only: a compile the run may as well use
        confirmed = (confirm is not None and period.confirm is not False
                     and solver.method == "RK45" and float(t_end) > period.transient)
        engine = tiers.choose(spec, solver.method, float(t_end) + period.max_extension,
                              compiles_anyway=confirmed)
        interpreted = engine == "scipy"
        cpu0 = time.process_time()
    if engine == "fast":
        from rimless.hybrid.fast import (
            run_fast,  # imports numba, loads (or compiles) the engine
        )

        def run(t: float, opts: PeriodOptions) -> SimResult:
            return run_fast(spec, params, y0, t, solver, opts, dense)
    else:
        from rimless.hybrid.reference import run_reference

        def run(t: float, opts: PeriodOptions) -> SimResult:
            return run_reference(spec, params, y0, t, solver, opts, dense,
                                 interpreted=interpreted)
    res = run(float(t_end), period)
    simulated = res.t_final
    t_ext = float(t_end) + period.max_extension
    if res.gait.kind == "not_converged" and res.t_final < t_ext:
        # the tail still contracts: once more, from t = 0 (one run's records), to the bound
        wall = res.wall_time
        res = run(t_ext, dataclasses.replace(period, max_extension=0.0))
        reason = reasons.extended(res.t_final) if res.reason == reasons.walked(t_ext) \
            else res.reason
        res = dataclasses.replace(res, reason=reason, wall_time=wall + res.wall_time)
        simulated += res.t_final
    if interpreted:  # the runs' cost (the analysis after them is not the engine's)
        tiers.record(spec, time.process_time() - cpu0, simulated)
    if res.gait.kind != "failed" and res.gait.settled and res.steps.n:
        judged = judge_tails(chaos, spec, [params], [res.gait], res.steps.section[-1:])[0]
        assert judged is not None  # a gait in, a gait out
        res = dataclasses.replace(res, gait=judged, period_reason=judged.reason)
    if confirm is not None and period.confirm is not False and res.gait.kind != "failed":
        gait = confirm.gait(spec, params, res.gait, res.steps.section,
                            tail_tol=max(period.tol, solver.rtol, solver.atol))
        res = dataclasses.replace(res, gait=gait, period=gait.period, period_reason=gait.reason)
    # the verdict on the gait's steps: its last period, else the classifier's window
    return dataclasses.replace(res, feasibility=feasibility_of(
        spec, params, res.steps, res.period, period.steps_needed))

