"""The fast engine: pack the inputs, call the compiled kernel, build the same result."""

from __future__ import annotations

import math
import time

import numpy as np

from rimless.models.compliant.model import FAILURE_TEXT, param_vector
from rimless.models.compliant.params import Params
from rimless.hybrid.status import Status
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid import reasons
from rimless.hybrid.period import classify_gait
from rimless.hybrid.result import SimResult, StepRecords, Trajectory

__all__ = ["run_fast", "pack_params", "pack_solver", "kernel"]

_STATUS = tuple(Status)  # the kernel's status codes are the enum's order


def kernel():
    """The compiled kernel module (imported, and compiled or loaded from cache, lazily)."""
    from rimless.hybrid import _kernel
    return _kernel


def pack_params(p: Params) -> np.ndarray:
    """Runtime parameter vector of the kernel (layout ``_kernel.P_*``)."""
    k = kernel()
    P = np.zeros(k.NP)
    P[:8] = param_vector(p)
    P[k.P_R1], P[k.P_R2], P[k.P_RD], P[k.P_K], P[k.P_C] = p.r1, p.r2, p.rd, p.k, p.c
    P[k.P_ALPHA], P[k.P_B], P[k.P_THD], P[k.P_LEGS] = p.alpha, p.b, p.th_d, p.legs
    P[k.P_LOCKED] = p.ankle == "locked"
    P[k.P_POST] = p.impact_mass == "post"
    P[k.P_RIGID] = p.impact_velocity == "rigid"
    P[k.P_UNILATERAL] = p.contact == "unilateral"
    P[k.P_KINKS] = p.kink_events
    P[k.P_BAUMGARTE] = p.stabilisation == "baumgarte"
    P[k.P_BETA] = p.baumgarte_rate
    P[k.P_CA], P[k.P_SA] = math.cos(p.alpha), math.sin(p.alpha)
    return P


def pack_solver(solver: SolverOptions, period: PeriodOptions, t_end: float,
                dense_dt: float | None) -> np.ndarray:
    k = kernel()
    S = np.zeros(k.NS)
    S[k.S_RTOL], S[k.S_ATOL], S[k.S_MAX_STEP] = solver.rtol, solver.atol, solver.max_step
    S[k.S_MAX_STEP_TIME], S[k.S_MAX_STEPS] = solver.max_step_time, solver.max_steps
    S[k.S_T_END], S[k.S_TRANSIENT] = t_end, period.transient
    S[k.S_STEPS_NEEDED], S[k.S_MAX_EXTENSION] = period.steps_needed, period.max_extension
    S[k.S_DENSE_DT] = 0.0 if dense_dt is None else dense_dt
    S[k.S_MAX_SUBSTEPS] = solver.max_substeps
    S[k.S_CONSTRAINT_TOL], S[k.S_ENERGY_TOL] = solver.constraint_tol, solver.energy_tol
    return S


def reason_for(status: Status, end: int, fail_event: int, t_final: float, fail_t: float,
               t_end: float, solver: SolverOptions, guard0: float | None = None) -> str:
    """The reference path's reason texts (``reasons``), from the kernel's codes."""
    k = kernel()
    if status is Status.OK:
        if end == k.END_BUDGET:
            return reasons.budget(solver.max_steps, t_final)
        if end == k.END_EXTENDED:
            return reasons.extended(t_final)
        return reasons.walked(t_end)
    if status is Status.NON_FINITE:
        if end == k.END_FAILED_START_NONFINITE:
            return reasons.non_finite_start()
        if end == k.END_NONFINITE_RHS:
            return reasons.non_finite_rhs(fail_t)
        return reasons.non_finite(fail_t)
    if status is Status.CONSTRAINT_ERROR:
        check = end - k.END_CHECK
        return reasons.constraint_error(
            check, solver.energy_tol if check == 2 else solver.constraint_tol, fail_t)
    if status is Status.STALLED:
        return reasons.stalled(solver.max_substeps, fail_t)
    if status is Status.BAD_START:
        if fail_t == 0.0 and guard0 is not None:
            return reasons.bad_start(guard0)
        return reasons.bad_after_impact(fail_t)
    if status is Status.NO_IMPACT:
        return reasons.no_impact(solver.max_step_time, fail_t)
    if status is Status.SOLVER_FAILED:
        return f"required step size below the spacing of numbers at t = {fail_t:.6g} s"
    return reasons.failure(FAILURE_TEXT[status], fail_t)


def records_from(rec: np.ndarray) -> StepRecords:
    k = kernel()
    data = {name: rec[:, col].copy() for name, col in k.RECORD_COLUMNS.items()}
    for name in ("off_linear", "t2_boundary"):
        data[name] = data[name].astype(bool)
    data["y_minus"] = rec[:, k.R_YM:k.R_YM + 8].copy()
    data["y_plus"] = rec[:, k.R_YP:k.R_YP + 8].copy()
    data["section"] = data["y_plus"][:, [2, 6, 7]]
    return StepRecords(data)


def run_fast(params: Params, y0: np.ndarray, t_end: float, solver: SolverOptions,
             period: PeriodOptions, dense_dt: float | None) -> SimResult:
    """One simulation on the compiled engine; same result object as the reference path."""
    k = kernel()
    wall0 = time.perf_counter()
    P = pack_params(params)
    S = pack_solver(solver, period, t_end, dense_dt)
    y0 = np.ascontiguousarray(y0, dtype=float)
    st, end, fe, t_final, n, rec, ns, s_t, s_y, s_k, fail_t = k.run(P, S, y0)
    status = _STATUS[st]
    guard0 = (k.event_value(k.EV_GUARD, y0, P, np.zeros(4)) if status is Status.BAD_START
              else None)
    steps = records_from(rec)
    gait = classify_gait(steps.t, steps.section, period) if status is Status.OK else None
    p, p_reason = (gait.period, gait.reason) if gait else (None, f"no period: {status.value}")
    traj = None
    if dense_dt is not None and ns:
        traj = Trajectory(s_t.copy(), s_y.copy(), s_k.astype(np.int64))
    return SimResult(status=status,
                     reason=reason_for(status, end, fe, t_final, fail_t, t_end, solver, guard0),
                     period=p, period_reason=p_reason, params=params, steps=steps,
                     y0=y0, t_final=float(t_final), engine="fast", solver=solver,
                     trajectory=traj, wall_time=time.perf_counter() - wall0, gait=gait)
