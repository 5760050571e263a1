"""The reference hybrid simulator on scipy's ``solve_ivp`` (RK45, or DOP853:
``SolverOptions.method``).

It drives the same model kernels as the compiled engine (the model contract:
``ModelSpec.kernels``): flow until a terminal event (a STEP event that ends a step; a
FAIL; a RESTART), apply the kernels' map, and start the next solve with a fresh integrator
(a new initial step after every map, as restarting ode45 / solve_ivp does). Events are
located by scipy on the dense-output interpolant, never on a sampling grid. Per-step
accumulators and records are the kernels' (``step_begin``, ``note_point``,
``note_marker``, ``step_check``, ``step_end``); this module writes only the generic
records and knows no model.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from rimless.hybrid import reasons
from rimless.hybrid.methods import STAGES
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.period import GaitClass, classify_gait
from rimless.hybrid.result import GENERIC_RECORDS, SimResult, StepRecords, Trajectory
from rimless.hybrid.spec import EventKind, ModelSpec
from rimless.hybrid.status import Outcome, Status

__all__ = ["run_reference"]



class _Stalled(Exception):
    """The step used up its budget of integration steps (SolverOptions.max_substeps)."""


class _Kernels:
    """One run's binding of a model's kernels: parameters, work arrays, accumulators.

    ``flow(t, y)`` is scipy's right-hand side; it counts evaluations against the step's
    budget: RK45 spends 6 per attempted step (FSAL; DOP853 12, ``methods.STAGES``) and 2 to
    choose a first step, so a solve of n step attempts costs 6 n + 2 evaluations. (DOP853's
    dense output, 3 more per step that locates an event or samples, counts too: the
    reference stalls a little earlier than the compiled engine there.)"""

    def __init__(self, spec: ModelSpec, params: Any, interpreted: bool = False):
        from rimless.hybrid import interpreted as plain
        from rimless.hybrid.compiled import engine

        # the kernels through the model's compiled engine module: its cached entry points of
        # them (each calls M.<name>), or, ``interpreted``, the kernels run as plain Python
        # (rimless.hybrid.interpreted: nothing compiles); the kernels module's sizes (N_*),
        # and the event table from the declaration (spec.events)
        module = plain.kernels(spec) if interpreted else None
        kern: Any = engine(spec) if module is None else plain.Entry(spec, module)
        self.K = kern
        self.M = M = spec.kernel_module()
        self.spec = spec
        self.p = np.ascontiguousarray(params.vector(), dtype=np.float64)
        self.work = self.K.make_work()
        self.n = int(M.N_STATE)
        self.aux = np.zeros(M.N_AUX)
        self.acc = np.zeros(M.N_ACC)
        self.F = np.zeros((1, self.n))
        self.rec = np.zeros((1, len(spec.records)))
        self.mode = 0
        self.left = 0

    def rhs(self, y: np.ndarray) -> np.ndarray:
        """dy/dt at y (NaN for a singular system); leaves the flow's outputs in ``aux``."""
        y = np.ascontiguousarray(y, dtype=np.float64)
        self.K.flow(self.mode, y, self.p, self.work, self.F, 0, self.aux)
        return self.F[0].copy()

    def flow(self, t: float, y: np.ndarray) -> np.ndarray:
        self.left -= 1
        if self.left < 0:
            raise _Stalled
        return self.rhs(y)

    def value(self, i: int, y: np.ndarray) -> float:
        """Event i at y (the flow first when the event reads its outputs)."""
        y = np.ascontiguousarray(y, dtype=np.float64)
        if self.spec.events[i].needs_flow:
            self.K.flow(self.mode, y, self.p, self.work, self.F, 0, self.aux)
        return float(self.K.event(self.mode, i, y, self.aux, self.p, self.work))

    def note(self, t: float, y: np.ndarray, projected: bool) -> None:
        """Fold an accepted point into the step's accumulators (with the flow's outputs)."""
        self.rhs(y)
        self.K.note_point(self.mode, float(t), y, self.aux, self.p, self.work, self.acc,
                          projected)

    def bad_start(self, y: np.ndarray) -> float | None:
        """None when every start-check event (EventSpec.start_check) is > 0 at y, else the
        value of the first of them (the one the reason quotes, as the compiled engine
        does)."""
        checks = [i for i, e in enumerate(self.spec.events) if e.start_check]
        values = [self.value(i, y) for i in checks]
        return values[0] if any(g <= 0.0 for g in values) else None


class _IvpEvent:
    """Event i as scipy wants it: a callable carrying ``terminal`` and ``direction``."""

    def __init__(self, k: _Kernels, i: int):
        self.k, self.i = k, i
        self.direction = float(k.spec.events[i].direction)
        self.terminal = k.spec.events[i].kind is not EventKind.MARKER

    def __call__(self, t, y):
        return self.k.value(self.i, y)


@dataclass
class _StepOutcome:
    kind: str                 # "step" | "failure" | "end"
    t: float
    y: np.ndarray
    event: int = -1           # the STEP event that ended the step
    status: Outcome = Status.OK
    reason: str = ""
    samples: list = field(default_factory=list)


# ---- the hybrid loop ---------------------------------------------------------------------
# ``run_reference`` and the helpers below are the parts of the hybrid loop, in the order and
# under the names of the compiled engine's (rimless/hybrid/_loop.py, ``run``), so that the
# two read side by side. solve_ivp does per solve what the compiled ``run`` does per
# Runge-Kutta step (attempt a step, locate the events on it, sample and note it):
#
#   reference engine             compiled engine                what
#   run_reference                run                            the steps, until t_end, a
#                                                               failure or the step budget
#     _begin_step                begin_step                     a step's start: step_begin,
#                                                               its budget of attempts
#     _integrate_step            (loop of solves)               solves until a STEP or FAIL
#                                                               event or t_stop, a RESTART
#                                                               event's map between them
#       _start_solve             start_solve                    a fresh integrator: the flow
#                                                               finite, the armed events
#       solve_ivp                (loop of RK steps)
#         RK45.step (scipy)      attempt_step                   one step, scipy's controller
#         its event handling,    locate_events                  the crossed events, located
#         then _locate_events                                   (Brent), in time order; the
#                                                               first terminal one
#       _emit_samples            emit_samples                   the dense samples
#       _note_points             note_points (start_solve: the  the markers and the accepted
#                                solve's first point)           points to the kernels
#       (the end of              (the terminal event)           RESTART: restart, a fresh
#       _integrate_step)                                        solve; STEP: the step ends;
#                                                               FAIL: the run ends
#     (step_check, t_stop)       (the same, in run)             the step's checks; no step-
#                                                               ending event by t_stop
#     _close_step                close_step                     the reset and the records
#     _Kernels.bad_start         start_status                   y+ a valid start


def _begin_step(k: _Kernels, t: float, y: np.ndarray, solver: SolverOptions) -> None:
    """A step's start (the compiled ``begin_step``): the model's accumulators begun
    (``step_begin``), and the step's budget of integration steps (across its restarts)."""
    k.K.step_begin(k.mode, t, y, k.p, k.work, k.acc)
    # step attempts of the whole step, across restarts
    k.left = STAGES[solver.method] * solver.max_substeps


def _start_solve(k: _Kernels, y0: np.ndarray) -> list[_IvpEvent] | None:
    """A fresh integrator from y0 in ``k.mode`` (the compiled ``start_solve``): None where
    the flow at y0 is not finite, else the events armed in this mode, as solve_ivp wants
    them (solve_ivp chooses the first step)."""
    # A non-finite first derivative would make the first step size NaN, and scipy's
    # step loop would then retry forever: stop here instead.
    if not np.all(np.isfinite(k.rhs(y0))):
        return None
    ivp_events = [_IvpEvent(k, i) for i in range(len(k.spec.events))
                  if k.K.event_enabled(k.mode, i, k.p)]
    k.left += 2  # the first-step selection is not a step attempt
    return ivp_events


def _locate_events(k: _Kernels, sol, ivp_events: list[_IvpEvent]
                   ) -> tuple[float, np.ndarray, int, EventKind | None]:
    """The solve's end and the terminal event that ended it (the compiled
    ``locate_events``; solve_ivp found and located the crossings): the earliest terminal
    event at the solve's end (the first in the kernels' order among simultaneous ones), its
    located state after ``on_root``. Returns (t_last, y_last, the event or -1, its kind or
    None)."""
    t_last, y_last = float(sol.t[-1]), np.ascontiguousarray(sol.y[:, -1])
    fired = [j for j, ev in enumerate(ivp_events) if ev.terminal and
             len(sol.t_events[j]) and sol.t_events[j][-1] == t_last] \
        if sol.status == 1 else []
    if not fired:
        return t_last, y_last, -1, None
    i = ivp_events[fired[0]].i
    y_end = np.ascontiguousarray(sol.y_events[fired[0]][-1], dtype=np.float64)
    k.K.on_root(k.mode, i, y_end, k.p)  # the located point, e.g. on its old side
    return t_last, y_end, i, k.spec.events[i].kind


def _emit_samples(samples: list, sol, t0: float, t_last: float, y_last: np.ndarray,
                  dense_dt: float | None) -> None:
    """The solve's dense samples (the compiled ``emit_samples``): the grid's points
    k dense_dt in [t0, t_last) on the interpolant, then its last point."""
    if dense_dt is not None and sol.sol is not None:
        grid = np.arange(math.ceil(t0 / dense_dt) * dense_dt, t_last, dense_dt)
        inner = sol.sol(grid).T if grid.size else np.empty((0, y_last.size))
        samples.append((np.append(grid, t_last), np.vstack((inner, y_last))))


def _note_points(k: _Kernels, sol, ivp_events: list[_IvpEvent], end: np.ndarray | None,
                 projected: bool) -> None:
    """Feed one solve's accepted points and marker crossings to the kernels in time order
    (a crossing before the accepted point that closes its integration step; the compiled
    ``note_points``). ``end``: the located terminal point (after ``on_root``), which
    replaces scipy's last point."""
    marks = sorted(((float(te), j, ye) for j, ev in enumerate(ivp_events) if not ev.terminal
                    for te, ye in zip(sol.t_events[j], sol.y_events[j], strict=True)),
                   key=lambda a: a[:2])
    ts, ys = sol.t, sol.y.T
    m = 0
    for a in range(len(ts)):
        while a > 0 and m < len(marks) and marks[m][0] <= ts[a]:
            te, j, ye = marks[m]
            k.K.note_marker(k.mode, ivp_events[j].i, te, np.ascontiguousarray(ye), k.p,
                            k.work, k.acc)
            m += 1
        last = a == len(ts) - 1
        y = end if (last and end is not None) else np.ascontiguousarray(ys[a])
        k.note(ts[a], y, projected and last)


def _integrate_step(k: _Kernels, t0: float, y0: np.ndarray, t_stop: float,
                    solver: SolverOptions, dense_dt: float | None) -> _StepOutcome:
    """One walking step from (t0, y0): solves until a STEP or FAIL event or t_stop, with a
    RESTART event's map and a fresh solve in between. Accumulators go to ``k.acc``."""
    samples: list = []
    t_step = t0

    def finish(kind, t, y, status=Status.OK, reason="", event=-1):
        return _StepOutcome(kind, t, y, event, status, reason, samples)

    while True:
        ivp_events = _start_solve(k, y0)
        if ivp_events is None:
            return finish("failure", t0, y0, Status.NON_FINITE, reasons.non_finite_rhs(t0))
        try:
            sol = solve_ivp(k.flow, (t0, t_stop), y0, method=solver.method, rtol=solver.rtol,
                            atol=solver.atol, max_step=solver.max_step, events=ivp_events,
                            dense_output=dense_dt is not None)
        except _Stalled:  # reported at the step's start, as the compiled engine does
            return finish("failure", t_step, y0, Status.STALLED,
                          reasons.stalled(solver.max_substeps, t_step))
        except ValueError as exc:
            # scipy saw an event change sign between two accepted points, but its root
            # finder found the same sign at both ends on the interpolant: the step's end
            # and the interpolant's disagree in rounding (states of huge magnitude).
            if "different signs" not in str(exc):
                raise
            return finish("failure", t0, y0, Status.SOLVER_FAILED,
                          reasons.event_not_located(t0))
        t_last, y_last, i, kind = _locate_events(k, sol, ivp_events)
        _emit_samples(samples, sol, t0, t_last, y_last, dense_dt)
        _note_points(k, sol, ivp_events, y_last if i >= 0 else None,
                     i >= 0 and kind is not EventKind.FAIL)
        if not np.all(np.isfinite(y_last)):
            return finish("failure", t_last, y_last, Status.NON_FINITE,
                          reasons.non_finite(t_last))
        if sol.status == -1:
            return finish("failure", t_last, y_last, Status.SOLVER_FAILED, sol.message)
        if i < 0:
            return finish("end", t_last, y_last)
        if kind is EventKind.STEP:
            return finish("step", t_last, y_last, event=i)
        if kind is EventKind.FAIL:
            return finish("failure", t_last, y_last, k.spec.status(k.spec.events[i].status),
                          reasons.failure(k.spec.events[i].reason, t_last))
        # RESTART: the kernels' map of the located state, then a fresh integrator
        y0 = y_last.copy()
        k.mode = int(k.K.restart(k.mode, i, t_last, y0, k.p, k.work, k.acc))
        t0 = t_last


def _close_step(k: _Kernels, out: _StepOutcome, t: float, y: np.ndarray,
                recs: dict[str, list], model_recs: list[np.ndarray], traj: tuple[list, ...],
                dense_dt: float | None) -> np.ndarray:
    """The reset that ends the step begun at (t, y) (the compiled ``close_step``): the
    model's map of y- = out.y (``reset``, by the STEP event out.event), its records
    (``step_end``) and the mode after it, y+'s sample, the generic records. Returns y+."""
    y_minus = out.y
    y_plus = np.zeros(k.n)
    mode_next = int(k.K.reset(k.mode, out.event, out.t, y_minus, k.p, k.work, k.acc,
                              y_plus))
    k.K.step_end(k.mode, out.t, y_minus, y_plus, k.p, k.work, k.acc, k.rec, 0)
    k.mode = mode_next
    model_recs.append(k.rec[0].copy())
    if dense_dt is not None:
        traj_t, traj_y, traj_k = traj
        traj_t.append(np.array([out.t]))
        traj_y.append(y_plus[None, :])
        traj_k.append(np.array([len(recs["t"]) + 1]))
    length = float(k.K.step_length(y, y_minus, k.p))
    recs["t"].append(out.t)
    recs["t_start"].append(t)
    recs["step_period"].append(out.t - t)
    recs["step_length"].append(length)
    with np.errstate(divide="ignore", invalid="ignore"):  # a zero-length step (a start
        # that strikes at once, refused as bad_start after it): inf or NaN, as compiled
        recs["step_speed"].append(float(np.float64(length) / np.float64(out.t - t)))
    recs["y_minus"].append(y_minus)
    recs["y_plus"].append(y_plus)
    return y_plus


def run_reference(spec: ModelSpec, params: Any, y0: np.ndarray, t_end: float,
                  solver: SolverOptions = SolverOptions(),
                  period: PeriodOptions = PeriodOptions(),
                  dense_dt: float | None = None, interpreted: bool = False) -> SimResult:
    """Simulate the model ``spec`` with ``params`` from ``y0`` until ``t_end`` [s] (or a
    failure, or the step budget).

    When ``t_end`` is past the transient but fewer than ``period.steps_needed`` steps follow
    it, the run goes on (at most ``period.max_extension`` s more) to get them.
    ``interpreted``: the kernels run as plain Python (``rimless.hybrid.interpreted``:
    nothing compiles; ``simulate(engine="auto")`` before the fast engine is compiled).
    """
    wall0 = time.perf_counter()
    solver = solver.for_model(spec)  # the model's max_step where none is given
    k = _Kernels(spec, params, interpreted)
    recs: dict[str, list] = {n: [] for n in GENERIC_RECORDS + ("y_minus", "y_plus")}
    model_recs: list[np.ndarray] = []
    traj_t, traj_y, traj_k = [], [], []
    status: Outcome = Status.OK
    reason = reasons.walked(t_end)
    t, y = 0.0, np.array(y0, dtype=np.float64)
    t_hard = t_end + (period.max_extension if t_end > period.transient else 0.0)
    n_after = 0

    if not np.all(np.isfinite(y)):
        status, reason = Status.NON_FINITE, reasons.non_finite_start()
    elif (g0 := k.bad_start(y)) is not None:
        status, reason = Status.BAD_START, reasons.bad_start(g0, spec.start_event)
    while status is Status.OK:
        if len(recs["t"]) >= solver.max_steps:
            reason = reasons.budget(solver.max_steps, t)
            break
        # Past t_end only while the period detection still lacks post-transient steps.
        extend = t_end > period.transient and n_after < period.steps_needed
        t_goal = t_hard if extend else t_end
        if t >= t_goal:
            break
        t_stop = min(t_goal, t + solver.max_step_time)
        _begin_step(k, t, y, solver)
        out = _integrate_step(k, t, y, t_stop, solver, dense_dt)
        for st, sy in out.samples:
            traj_t.append(st)
            traj_y.append(sy)
            traj_k.append(np.full(st.shape, len(recs["t"])))
        if out.kind == "failure":
            status, reason, t = out.status, out.reason, out.t
            break
        check = int(k.K.step_check(k.mode, out.t, out.y, k.p, k.work, k.acc,
                                 solver.constraint_tol, solver.energy_tol))
        if check >= 0:
            status = Status.CONSTRAINT_ERROR
            reason = reasons.check_failed(
                spec.checks[check],
                spec.check_tol(check, solver.constraint_tol, solver.energy_tol), out.t)
        if out.kind == "end":
            t, y = out.t, out.y
            if t < t_goal:
                status, reason = Status.NO_IMPACT, reasons.no_impact(
                    solver.max_step_time, recs["t"][-1] if recs["t"] else 0.0,
                    spec.step_event)
            elif t > t_end and status is Status.OK:
                reason = reasons.extended(t)
            break
        y_plus = _close_step(k, out, t, y, recs, model_recs, (traj_t, traj_y, traj_k),
                             dense_dt)
        if out.t >= period.transient:
            n_after += 1
        t, y = out.t, y_plus
        if status is not Status.OK:
            break
        if not np.all(np.isfinite(y_plus)):
            status, reason = Status.NON_FINITE, reasons.non_finite_after_impact(t)
        elif k.bad_start(y_plus) is not None:
            status, reason = Status.BAD_START, reasons.bad_after_impact(t)

    n = len(recs["t"])
    data = {name: np.asarray(v, dtype=float) for name, v in recs.items()}
    data["y_minus"] = data["y_minus"].reshape(n, k.n)
    data["y_plus"] = data["y_plus"].reshape(n, k.n)
    data["section"] = data["y_plus"][:, list(spec.section)]
    table = np.asarray(model_recs, dtype=float).reshape(n, len(spec.records))
    for j, name in enumerate(spec.record_names):
        data[name] = table[:, j].astype(bool) if name in spec.bool_records else table[:, j]
    steps = StepRecords(data, spec.state_names, spec.section_names)
    gait = (classify_gait(data["t"], steps.section, period) if status is Status.OK
            else GaitClass.failed(status.value))
    p, p_reason = gait.period, gait.reason
    traj = None
    if dense_dt is not None and traj_t:
        traj = Trajectory(np.concatenate(traj_t), np.vstack(traj_y), np.concatenate(traj_k),
                          spec.state_names, spec.state_units, spec.time_unit)
    return SimResult(status=status, reason=reason, period=p, period_reason=p_reason,
                     params=params, steps=steps, y0=np.asarray(y0, dtype=float),
                     t_final=t, engine="scipy", solver=solver, trajectory=traj,
                     wall_time=time.perf_counter() - wall0, gait=gait)
