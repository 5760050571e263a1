"""The reference hybrid simulator on scipy's ``solve_ivp`` (RK45 by default).

Generic over ``HybridModel``: flow until a terminal event (the heel-strike guard, a failure,
a restart), apply the reset, start the next step with a fresh integrator (a new initial
step after every impact, as restarting ode45 / solve_ivp does). Events are located by
scipy on the dense-output interpolant, never on a sampling grid.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from rimless.hybrid.spec import EventKind, HybridModel
from rimless.hybrid.status import Status
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid import reasons
from rimless.hybrid.period import classify_gait
from rimless.hybrid.result import GENERIC_RECORDS, SimResult, StepRecords, Trajectory

__all__ = ["run_reference"]


class _IvpEvent:
    """Adapter: scipy reads ``terminal`` and ``direction`` off the callable."""

    def __init__(self, fn, direction: float, terminal: bool):
        self.fn, self.direction, self.terminal = fn, direction, terminal

    def __call__(self, t, y):
        return self.fn(t, y)


class _Stalled(Exception):
    """The step used up its budget of integration steps (SolverOptions.max_substeps)."""


class _Counted:
    """The flow, counting evaluations: RK45 spends 6 per attempted step (FSAL) and 2 to
    choose a first step, so a solve of n step attempts costs 6 n + 2 evaluations."""

    def __init__(self, flow, budget: int):
        self.flow, self.left = flow, budget

    def __call__(self, t, y):
        self.left -= 1
        if self.left < 0:
            raise _Stalled
        return self.flow(t, y)


@dataclass
class _StepOutcome:
    kind: str                 # "impact" | "failure" | "end"
    t: float
    y: np.ndarray
    ts: np.ndarray            # accepted points of the step, start and end included
    ys: np.ndarray
    markers: dict = field(default_factory=dict)
    status: Status | None = None
    reason: str = ""
    samples: list = field(default_factory=list)
    restarts: list = field(default_factory=list)  # losses of the step's restart maps [J]
    projected: np.ndarray | None = None  # points a map projects next (kink, impact)


def _integrate_step(model: HybridModel, t0: float, y0: np.ndarray, t_stop: float,
                    solver: SolverOptions, dense_dt: float | None) -> _StepOutcome:
    events = [(None, EventKind.FAILURE)] + [(e, e.kind) for e in model.events]
    ivp_events = [_IvpEvent(model.guard, -1, True)] + [
        _IvpEvent(e.fn, e.direction, e.kind is not EventKind.MARKER) for e in model.events]
    ts, ys, samples = [], [], []
    markers: dict[str, tuple[list, list]] = {
        e.name: ([], []) for e in model.events if e.kind is EventKind.MARKER}

    restarts: list[float] = []
    t_step = t0

    def finish(kind, t, y, status=None, reason=""):
        mk = {k: (np.asarray(v[0], float), np.asarray(v[1], float).reshape(-1, y.size))
              for k, v in markers.items()}
        if not ts:  # ended before the first solve: the start is the only point
            ts.append(np.array([t]))
            ys.append(y[None, :])
        proj = np.zeros(sum(len(a) for a in ts), dtype=bool)
        ends = np.cumsum([len(a) for a in ts]) - 1
        proj[ends[:len(restarts)]] = True  # each restart closed one solve
        if kind == "impact":
            proj[-1] = True
        return _StepOutcome(kind, t, y, np.concatenate(ts), np.vstack(ys), mk, status,
                            reason, samples, restarts, proj)

    # the budget counts step attempts of the whole walking step, across restarts
    flow = _Counted(model.flow, 6 * solver.max_substeps)
    while True:
        # A non-finite first derivative would make the first step size NaN, and scipy's
        # step loop would then retry forever: stop here instead.
        try:
            f0 = model.flow(t0, y0)
        except (ArithmeticError, ValueError) as exc:
            if isinstance(exc, ValueError) and "math domain" not in str(exc):
                raise
            f0 = np.full(y0.shape, np.nan)
        if not np.all(np.isfinite(f0)):
            return finish("failure", t0, y0, Status.NON_FINITE, reasons.non_finite_rhs(t0))
        flow.left += 2  # the first-step selection is not a step attempt
        try:
            sol = solve_ivp(flow, (t0, t_stop), y0, method="RK45", rtol=solver.rtol,
                            atol=solver.atol, max_step=solver.max_step, events=ivp_events,
                            dense_output=dense_dt is not None)
        except _Stalled:  # reported at the step's start, as the compiled engine does
            return finish("failure", t_step, y0, Status.STALLED,
                          reasons.stalled(solver.max_substeps, t_step))
        except (ArithmeticError, ValueError) as exc:
            # Python-float arithmetic of the model on an overflowing state raises (x**2,
            # math.cos(inf)) where the compiled engine gets inf or NaN: the same failure.
            if isinstance(exc, ValueError) and "math domain" not in str(exc):
                raise
            return finish("failure", t0, y0, Status.NON_FINITE, reasons.non_finite(t0))
        ts.append(sol.t)
        ys.append(sol.y.T)
        if dense_dt is not None and sol.sol is not None:
            grid = np.arange(math.ceil(t0 / dense_dt) * dense_dt, sol.t[-1], dense_dt)
            inner = sol.sol(grid).T if grid.size else np.empty((0, y0.size))
            samples.append((np.append(grid, sol.t[-1]), np.vstack((inner, sol.y[:, -1]))))
        for (ev, kind), te, ye in zip(events, sol.t_events, sol.y_events):
            if ev is not None and kind is EventKind.MARKER and len(te):
                markers[ev.name][0].extend(te)
                markers[ev.name][1].extend(ye)
        t_last, y_last = float(sol.t[-1]), sol.y[:, -1].copy()
        if not np.all(np.isfinite(y_last)):
            return finish("failure", t_last, y_last, Status.NON_FINITE,
                          reasons.non_finite(t_last))
        if sol.status == -1:
            return finish("failure", t_last, y_last, Status.SOLVER_FAILED, sol.message)
        if sol.status == 0:
            return finish("end", t_last, y_last)
        # A terminal event ended this solve: the earliest terminal one at t_last.
        fired = [i for i, (te, ivp) in enumerate(zip(sol.t_events, ivp_events))
                 if ivp.terminal and len(te) and te[-1] == sol.t[-1]]
        i = fired[0]
        y_ev = sol.y_events[i][-1].copy()
        ev, kind = events[i]
        if ev is None:
            return finish("impact", t_last, y_ev)
        if kind is EventKind.FAILURE:
            return finish("failure", t_last, y_ev, ev.status, reasons.failure(ev.reason, t_last))
        # RESTART (a kink): the model's map of the located state, then a fresh integrator.
        try:
            y_before, y0, loss = model.at_restart(ev.name, y_ev)
        except (ArithmeticError, np.linalg.LinAlgError):
            return finish("failure", t_last, y_ev, Status.NON_FINITE,
                          reasons.non_finite(t_last))
        ys[-1][-1] = y_before  # the located point, on the side it was reached from
        if samples:
            samples[-1][1][-1] = y_before
        restarts.append(loss)
        t0 = t_last


def run_reference(model: HybridModel, y0: np.ndarray, t_end: float,
                  solver: SolverOptions = SolverOptions(),
                  period: PeriodOptions = PeriodOptions(),
                  dense_dt: float | None = None) -> SimResult:
    """Simulate ``model`` from ``y0`` until ``t_end`` [s] (or a failure, or the step budget).

    When ``t_end`` is past the transient but fewer than ``period.steps_needed`` steps follow
    it, the run goes on (at most ``period.max_extension`` s more) to get them.
    """
    wall0 = time.perf_counter()
    recs: dict[str, list] = {k: [] for k in GENERIC_RECORDS + ("y_minus", "y_plus", "section")}
    recs.update({k: [] for k in model.record_names})
    traj_t, traj_y, traj_k = [], [], []
    status, reason = Status.OK, reasons.walked(t_end)
    t, y = 0.0, np.asarray(y0, dtype=float).copy()
    t_hard = t_end + (period.max_extension if t_end > period.transient else 0.0)
    n_after = 0

    if not np.all(np.isfinite(y)):
        status, reason = Status.NON_FINITE, reasons.non_finite_start()
    elif model.guard(t, y) <= 0.0:
        status, reason = Status.BAD_START, reasons.bad_start(model.guard(t, y))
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
        out = _integrate_step(model, t, y, t_stop, solver, dense_dt)
        for st, sy in out.samples:
            traj_t.append(st)
            traj_y.append(sy)
            traj_k.append(np.full(st.shape, len(recs["t"])))
        if out.kind == "failure":
            status, reason, t = out.status, out.reason, out.t
            break
        check = model.step_check(out.ys, solver, out.projected)
        if check >= 0:
            status = Status.CONSTRAINT_ERROR
            reason = reasons.constraint_error(
                check, solver.energy_tol if check == 2 else solver.constraint_tol, out.t)
        if out.kind == "end":
            t, y = out.t, out.y
            if t < t_goal:
                status, reason = Status.NO_IMPACT, reasons.no_impact(
                    solver.max_step_time, recs["t"][-1] if recs["t"] else 0.0)
            elif t > t_end and status is Status.OK:
                reason = reasons.extended(t)
            break
        y_minus = out.y
        y_plus = model.reset(y_minus)
        if dense_dt is not None:
            traj_t.append(np.array([out.t]))
            traj_y.append(y_plus[None, :])
            traj_k.append(np.array([len(recs["t"]) + 1]))
        x0 = model.progress(y)
        recs["t"].append(out.t)
        recs["t_start"].append(t)
        recs["step_period"].append(out.t - t)
        recs["step_length"].append(model.progress(y_minus) - x0)
        recs["step_speed"].append((model.progress(y_minus) - x0) / (out.t - t))
        recs["y_minus"].append(y_minus)
        recs["y_plus"].append(y_plus)
        recs["section"].append(model.section(y_plus))
        for k, v in model.summarize_step(out.ts, out.ys, out.markers, y_minus, y_plus,
                                         out.restarts, out.projected).items():
            recs[k].append(v)
        if out.t >= period.transient:
            n_after += 1
        t, y = out.t, y_plus
        if status is not Status.OK:
            break
        if not np.all(np.isfinite(y_plus)):
            status, reason = Status.NON_FINITE, reasons.non_finite_after_impact(t)
        elif model.guard(t, y_plus) <= 0.0:
            status, reason = Status.BAD_START, reasons.bad_after_impact(t)

    n = len(recs["t"])
    data = {k: np.asarray(v, dtype=float) for k, v in recs.items()}
    for k in ("off_linear", "t2_boundary"):
        if k in data:
            data[k] = data[k].astype(bool)
    data["y_minus"] = data["y_minus"].reshape(n, model.state_dim)
    data["y_plus"] = data["y_plus"].reshape(n, model.state_dim)
    data["section"] = data["section"].reshape(n, len(model.section_names))
    steps = StepRecords(data)
    gait = classify_gait(data["t"], steps.section, period) if status is Status.OK else None
    p, p_reason = (gait.period, gait.reason) if gait else (None, f"no period: {status.value}")
    traj = None
    if dense_dt is not None and traj_t:
        traj = Trajectory(np.concatenate(traj_t), np.vstack(traj_y), np.concatenate(traj_k))
    return SimResult(status=status, reason=reason, period=p, period_reason=p_reason,
                     params=model.params, steps=steps, y0=np.asarray(y0, dtype=float),
                     t_final=t, engine="scipy", solver=solver, trajectory=traj,
                     wall_time=time.perf_counter() - wall0, gait=gait)
