"""The fast engine: pack the inputs, call the model's compiled engine, build the result."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from rimless.hybrid import compiled, reasons
from rimless.hybrid._layout import End, Solver
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.period import GaitClass, classify_gait
from rimless.hybrid.result import GENERIC_RECORDS, SimResult, StepRecords, Trajectory
from rimless.hybrid.spec import ModelSpec
from rimless.hybrid.status import Outcome, Status

__all__ = ["NS", "pack_solver", "reason_for", "records_from", "run_engine", "run_fast"]

# The solver vector S and the engine's end codes: rimless.hybrid._layout (the engine's S_*
# and END_*). END_T_END and END_EXTENDED under these names for batch.
NS = len(Solver)
END_T_END, END_EXTENDED = End.T_END, End.EXTENDED


def pack_solver(solver: SolverOptions, period: PeriodOptions, t_end: float,
                dense_dt: float | None) -> np.ndarray:
    """The engine's solver vector S (``_layout.Solver``)."""
    v = dict(rtol=solver.rtol, atol=solver.atol, max_step=solver.max_step,
             max_step_time=solver.max_step_time, max_steps=solver.max_steps, t_end=t_end,
             transient=period.transient, steps_needed=period.steps_needed,
             max_extension=period.max_extension, dense_dt=0.0 if dense_dt is None else dense_dt,
             max_substeps=solver.max_substeps, constraint_tol=solver.constraint_tol,
             energy_tol=solver.energy_tol)
    return np.array([v[f.name.lower()] for f in Solver], dtype=np.float64)


def reason_for(spec: ModelSpec, status: Outcome, end: int, fail_event: int, t_final: float,
               fail_t: float, t_end: float, solver: SolverOptions,
               start_value: float | None = None) -> str:
    """The reason text of a run's end from the engine's codes (``reasons``, the model's
    event reasons and check texts), worded as the reference path words it."""
    if status is Status.OK:
        if end == End.BUDGET:
            return reasons.budget(solver.max_steps, t_final)
        if end == End.EXTENDED:
            return reasons.extended(t_final)
        return reasons.walked(t_end)
    if status is Status.NON_FINITE:
        if end == End.FAILED_START_NONFINITE:
            return reasons.non_finite_start()
        if end == End.NONFINITE_RHS:
            return reasons.non_finite_rhs(fail_t)
        return reasons.non_finite(fail_t)
    if status is Status.CONSTRAINT_ERROR:
        check = end - End.CHECK
        tol = spec.check_tol(check, solver.constraint_tol, solver.energy_tol)
        return reasons.check_failed(spec.checks[check], tol, fail_t)
    if status is Status.STALLED:
        return reasons.stalled(solver.max_substeps, fail_t)
    if status is Status.BAD_START:
        if fail_t == 0.0 and start_value is not None:
            return reasons.bad_start(start_value, spec.start_event)
        return reasons.bad_after_impact(fail_t)
    if status is Status.NO_IMPACT:
        return reasons.no_impact(solver.max_step_time, fail_t, spec.step_event)
    if status is Status.SOLVER_FAILED:
        return f"required step size below the spacing of numbers at t = {fail_t:.6g} s"
    if 0 <= fail_event < len(spec.events):
        return reasons.failure(spec.events[fail_event].reason, fail_t)
    return reasons.failure(status.value, fail_t)


def records_from(spec: ModelSpec, grec: np.ndarray, rec: np.ndarray) -> StepRecords:
    """StepRecords from the engine's generic table (t, t_start, step_period, step_length,
    step_speed, y_minus, y_plus) and the model's (``spec.records``)."""
    n_state = len(spec.state_names)
    data: dict[str, Any] = {name: grec[:, c].copy() for c, name in enumerate(GENERIC_RECORDS)}
    for c, name in enumerate(spec.record_names):
        data[name] = rec[:, c].astype(bool) if name in spec.bool_records else rec[:, c].copy()
    g = len(GENERIC_RECORDS)
    data["y_minus"] = grec[:, g:g + n_state].copy()
    data["y_plus"] = grec[:, g + n_state:g + 2 * n_state].copy()
    data["section"] = data["y_plus"][:, list(spec.section)]
    return StepRecords(data, spec.state_names, spec.section_names)


def run_engine(spec: ModelSpec, params: Any, y0: np.ndarray, S: np.ndarray, mode0: int = 0,
               method: str = "RK45"):
    """The compiled engine's ``run`` for params of the model: (status, end, fail_event,
    t_final, n, generic records, model records, n_samples, sample_t, sample_y, sample_k,
    fail_t, mode)."""
    return compiled.engine(spec, method).run(params.vector(), S,
                                             np.ascontiguousarray(y0, dtype=float), mode0)


def run_fast(spec: ModelSpec, params: Any, y0: np.ndarray, t_end: float,
             solver: SolverOptions, period: PeriodOptions, dense: float | None,
             mode0: int = 0) -> SimResult:
    """One simulation on the compiled engine; the same result object as the reference."""
    wall0 = time.perf_counter()
    solver = solver.for_model(spec)
    eng = compiled.engine(spec, solver.method)
    p = params.vector()
    S = pack_solver(solver, period, t_end, dense)
    y0 = np.ascontiguousarray(y0, dtype=float)
    st, end, fe, t_final, _, grec, rec, ns, s_t, s_y, s_k, fail_t, _ = eng.run(p, S, y0, mode0)
    status = spec.status_of(st)
    start_value = (float(eng.first_start_value(mode0, y0, p)) if status is Status.BAD_START
                   else None)
    steps = records_from(spec, grec, rec)
    gait = (classify_gait(steps.t, steps.section, period) if status is Status.OK
            else GaitClass.failed(status.value))
    per, p_reason = gait.period, gait.reason
    traj = None
    if dense is not None and ns:
        traj = Trajectory(s_t.copy(), s_y.copy(), s_k.astype(np.int64), spec.state_names,
                          spec.state_units, spec.time_unit)
    return SimResult(status=status,
                     reason=reason_for(spec, status, end, fe, t_final, fail_t, t_end, solver,
                                       start_value),
                     period=per, period_reason=p_reason, params=params, steps=steps,
                     y0=y0, t_final=float(t_final), engine="fast", solver=solver,
                     trajectory=traj, wall_time=time.perf_counter() - wall0, gait=gait)
