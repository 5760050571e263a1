"""``simulate_batch``: many parameter sets on all cores, one summary row per point.

This is the one function that parameter sweeps, bifurcation diagrams and the paper's
figures call. Each point runs the compiled engine from its own initial condition; a point
that falls or fails is a row with its status, never an exception for the batch. Only the
per-point summary (plus the last ``n_last`` steps) is kept, so memory does not grow with
the length of the runs.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from rimless.models.compliant.model import initial_state
from rimless.hybrid.params import ParameterError
from rimless.models.compliant.params import Params
from rimless.hybrid.status import Status
from rimless.hybrid.fast import _STATUS, kernel, pack_params, pack_solver, reason_for
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.period import GaitClass, classify_gait

__all__ = ["simulate_batch", "grid_points"]

LAST_FIELDS = ("th1_plus", "th1dot_plus", "th2dot_plus", "step_period", "step_speed",
               "t1_minus_t2", "tpe_minus_t2", "t2_boundary")


def grid_points(grid: Mapping[str, Iterable[Any]], base: Params | None = None) -> list[Params]:
    """Cartesian product of ``grid`` (field name -> values) over ``base`` (last name
    fastest). Every point is validated; a bad name or value raises ``ParameterError``."""
    base = Params() if base is None else base
    names = list(grid)
    unknown = [n for n in names if n not in Params.field_names()]
    if unknown:
        raise ParameterError(f"grid: expected parameter names among "
                             f"{', '.join(Params.field_names())}, received {unknown}")
    values = [list(grid[n]) for n in names]
    for n, v in zip(names, values):
        if not v:
            raise ParameterError(f"grid: expected at least one value for {n}, received none")
    return [base.replace(**dict(zip(names, combo))) for combo in itertools.product(*values)]


def _threads(workers: int | None) -> int:
    import numba

    n = numba.config.NUMBA_NUM_THREADS if workers is None else int(workers)
    if n < 1:
        raise ParameterError(f"workers: expected an integer >= 1, received {workers!r}")
    return min(n, numba.config.NUMBA_NUM_THREADS)


# run_batch's scalar outputs (``_kernel.run_batch``) and its per-step fields: LAST_FIELDS
# and the impact time, which the classifier needs to cut the transient.
(_SC_STATUS, _SC_END, _SC_T_FINAL, _SC_N, _SC_NMIN, _SC_FRIC, _SC_WALL, _SC_FAIL_T, _SC_GAP,
 _SC_VEL, _SC_OFF) = range(11)
_KERNEL_FIELDS = LAST_FIELDS + ("t",)


def _run_points(PP, S, Y0, n_last: int, n_keep: int, workers, chunk_size: int, bar):
    """run_batch over the rows of PP in chunks: (scalars, last steps)."""
    import numba

    k = kernel()
    n = PP.shape[0]
    scal = np.full((n, _SC_OFF + 1), np.nan)
    last = np.full((n, n_keep, len(_KERNEL_FIELDS)), np.nan)
    prev = numba.get_num_threads()
    numba.set_num_threads(_threads(workers))
    try:
        for a in range(0, n, chunk_size):
            b = min(a + chunk_size, n)
            k.run_batch(PP[a:b], S, Y0[a:b], n_last, scal[a:b], last[a:b])
            if bar is not None:
                bar.update(b - a)
    finally:
        numba.set_num_threads(prev)
    return scal, last


def _classify_rows(statuses, last, period: PeriodOptions) -> list[GaitClass | None]:
    t = last[:, :, len(LAST_FIELDS)]
    return [classify_gait(t[i], last[i, :, :3], period) if st is Status.OK else None
            for i, st in enumerate(statuses)]


def simulate_batch(points: Sequence[Params] | Mapping[str, Iterable[Any]], t_end: float = 30.0,
                   *, base: Params | None = None, solver: SolverOptions | None = None,
                   period: PeriodOptions | None = None, n_last: int = 8,
                   initial_rate: float = 5.0, y0: np.ndarray | None = None,
                   workers: int | None = None,
                   chunk_size: int = 64, progress: bool = False):
    """Simulate every point (in parallel threads, ``workers`` = all cores by default).

    ``points``: a list of ``Params``, or a grid ``{name: values}`` expanded over ``base``.
    Returns a ``pandas.DataFrame`` with one row per point, in order: the parameters, then
    ``status``, ``reason``, ``period`` (nullable integer), ``gait_class`` (the
    ``GaitClass.kind``, or ``failed`` when status is not ok), ``contraction`` (the tail's
    contraction factor per step, NaN when none), ``t_final`` [s], ``n_steps``,
    ``step_period_mean`` [s] and ``step_speed_mean`` [m/s] over the last max(period, 1)
    steps, ``normal_force_min`` [N] and ``friction_ratio_max`` over the last ``n_last``
    steps, ``wall_time`` [s], ``constraint_gap_max`` [m] and ``constraint_velocity_max``
    [m/s] (largest |gap| and contact velocity over the completed steps, NaN without one),
    ``off_linear`` (any step left the linear piece of Eq. 4), and for j = 0 .. n_last-1
    (oldest first) the post-impact
    section ``th1_plus_j`` [rad], ``th1dot_plus_j``, ``th2dot_plus_j`` [rad/s] and
    ``step_period_j`` [s], ``step_speed_j`` [m/s], the phase differences
    ``t1_minus_t2_j`` and ``tpe_minus_t2_j`` [s] and ``t2_boundary_j`` (1 when r was
    monotone in the step) of the last steps (NaN where a run had fewer steps).
    ``y0``: initial states (n x 8) instead of the paper's start from ``initial_rate``.

    Points whose tail is ``not_converged`` at ``t_end`` are run again, alone, to ``t_end +
    period.max_extension`` (from t = 0, so that their records are those of one run).
    With ``period.confirm`` (off by default here) every periodic or not-converged point is
    confirmed by shooting (``rimless.analysis.confirm_gait``, in ``workers`` threads), and the
    columns ``confirmed``, ``multiplier_re``, ``multiplier_im``, ``multiplier_abs`` (the
    slowest Floquet multiplier) are added.
    """
    import pandas as pd

    if isinstance(points, Mapping):
        points = grid_points(points, base)
    points = list(points)
    if not all(isinstance(p, Params) for p in points):
        raise ParameterError("points: expected rimless.Params objects or a grid mapping")
    if isinstance(n_last, bool) or not isinstance(n_last, int) or n_last < 1:
        raise ParameterError(f"n_last: expected an integer >= 1, received {n_last!r}")
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
        raise ParameterError(f"t_end: expected a finite number > 0 [s], received {t_end!r}")
    solver = SolverOptions() if solver is None else solver
    period = PeriodOptions() if period is None else period
    k = kernel()
    n = len(points)
    PP = np.array([pack_params(p) for p in points]).reshape(n, k.NP)
    if y0 is None:
        Y0 = np.array([initial_state(p, initial_rate) for p in points]).reshape(n, 8)
    else:
        Y0 = np.ascontiguousarray(y0, dtype=float)
        if Y0.shape != (n, 8):
            raise ParameterError(f"y0: expected shape ({n}, 8), received {Y0.shape}")
    n_keep = max(n_last, period.steps_needed)

    bar = None
    if progress and n > chunk_size:
        from tqdm.auto import tqdm
        bar = tqdm(total=n, unit="sim", desc="simulating")
    try:
        scal, last = _run_points(PP, pack_solver(solver, period, float(t_end), None), Y0,
                                 n_last, n_keep, workers, chunk_size, bar)
        statuses = [_STATUS[int(s)] for s in scal[:, _SC_STATUS]]
        gaits = _classify_rows(statuses, last, period)
        t_ext = float(t_end) + period.max_extension
        ext = np.array([i for i, g in enumerate(gaits) if g is not None
                        and g.kind == "not_converged" and scal[i, _SC_T_FINAL] < t_ext], int)
        if ext.size:
            if bar is not None:
                bar.total += ext.size
                bar.set_description("extending")
            S2 = pack_solver(solver, dataclasses.replace(period, max_extension=0.0), t_ext, None)
            sc2, la2 = _run_points(PP[ext], S2, Y0[ext], n_last, n_keep, workers, chunk_size,
                                   bar)
            sc2[:, _SC_WALL] += scal[ext, _SC_WALL]
            # a rerun that walked to its end was extended past t_end
            walked = sc2[:, _SC_END] == k.END_T_END
            sc2[walked, _SC_END] = k.END_EXTENDED
            scal[ext], last[ext] = sc2, la2
            statuses = [_STATUS[int(s)] for s in scal[:, _SC_STATUS]]
            gaits = _classify_rows(statuses, last, period)
        if period.confirm:
            from rimless.analysis.orbits import confirm_gaits
            gaits = confirm_gaits(points, gaits, last[:, :, :3], workers)
    finally:
        if bar is not None:
            bar.close()

    rows: dict[str, Any] = {}
    dicts = [p.to_dict() for p in points]
    for f in Params.field_names():
        rows[f] = [d[f] for d in dicts]
    rows["status"] = [s.value for s in statuses]
    reasons = []
    for i, st in enumerate(statuses):
        g0 = None
        if st is Status.BAD_START:
            g0 = float(k.event_value(k.EV_GUARD, Y0[i], PP[i], np.zeros(4)))
        reasons.append(reason_for(st, int(scal[i, _SC_END]), -1, scal[i, _SC_T_FINAL],
                                  scal[i, _SC_FAIL_T], float(t_end), solver, g0))
    rows["reason"] = reasons
    rows["period"] = pd.array([None if g is None else g.period for g in gaits], dtype="Int64")
    rows["gait_class"] = ["failed" if g is None else g.kind for g in gaits]
    rows["contraction"] = np.array([np.nan if g is None or g.contraction is None
                                    else g.contraction for g in gaits])
    if period.confirm:
        rows["confirmed"] = pd.array([None if g is None else g.confirmed for g in gaits],
                                     dtype="boolean")
        mu = np.array([np.nan if g is None or g.multiplier is None else g.multiplier
                       for g in gaits], dtype=complex)
        rows["multiplier_re"], rows["multiplier_im"] = mu.real, mu.imag
        rows["multiplier_abs"] = np.abs(mu)
    rows["t_final"] = scal[:, _SC_T_FINAL]
    rows["n_steps"] = scal[:, _SC_N].astype(np.int64)
    q = np.array([1 if g is None or g.period is None else g.period for g in gaits])
    for name, col in (("step_period_mean", 3), ("step_speed_mean", 4)):
        rows[name] = np.array([np.mean(last[i, n_keep - q[i]:, col]) if scal[i, _SC_N] > 0
                               else np.nan for i in range(n)])
    rows["normal_force_min"] = scal[:, _SC_NMIN]
    rows["friction_ratio_max"] = scal[:, _SC_FRIC]
    rows["wall_time"] = scal[:, _SC_WALL]
    rows["constraint_gap_max"] = scal[:, _SC_GAP]
    rows["constraint_velocity_max"] = scal[:, _SC_VEL]
    rows["off_linear"] = scal[:, _SC_OFF] > 0
    for c, name in enumerate(LAST_FIELDS):
        for j in range(n_last):
            rows[f"{name}_{j}"] = last[:, n_keep - n_last + j, c]
    return pd.DataFrame(rows)
