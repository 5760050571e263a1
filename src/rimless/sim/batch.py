"""``simulate_batch``: many parameter sets on all cores, one summary row per point.

This is the one function that parameter sweeps, bifurcation diagrams and the paper's
figures call. Each point runs the compiled engine from its own initial condition; a point
that falls or fails is a row with its status, never an exception for the batch. Only the
per-point summary (plus the last ``n_last`` steps) is kept, so memory does not grow with
the length of the runs.
"""

from __future__ import annotations

import itertools
import math
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from ..model.compliant import initial_state
from ..params import ParameterError, Params
from ..status import Status
from .fast import _STATUS, kernel, pack_params, pack_solver, reason_for
from .options import PeriodOptions, SolverOptions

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


def simulate_batch(points: Sequence[Params] | Mapping[str, Iterable[Any]], t_end: float = 30.0,
                   *, base: Params | None = None, solver: SolverOptions | None = None,
                   period: PeriodOptions | None = None, n_last: int = 8,
                   initial_rate: float = 5.0, y0: np.ndarray | None = None,
                   workers: int | None = None,
                   chunk_size: int = 64, progress: bool = False):
    """Simulate every point (in parallel threads, ``workers`` = all cores by default).

    ``points``: a list of ``Params``, or a grid ``{name: values}`` expanded over ``base``.
    Returns a ``pandas.DataFrame`` with one row per point, in order: the parameters, then
    ``status``, ``reason``, ``period`` (nullable integer), ``t_final`` [s], ``n_steps``,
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
    """
    import numba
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
    S = pack_solver(solver, period, float(t_end), None)
    scal = np.full((n, 14), np.nan)
    last = np.full((n, n_last, len(LAST_FIELDS)), np.nan)

    bar = None
    if progress and n > chunk_size:
        from tqdm.auto import tqdm
        bar = tqdm(total=n, unit="sim", desc="simulating")
    prev = numba.get_num_threads()
    numba.set_num_threads(_threads(workers))
    try:
        for a in range(0, n, chunk_size):
            b = min(a + chunk_size, n)
            k.run_batch(PP[a:b], S, Y0[a:b], n_last, period.p_max, period.tol, scal[a:b],
                        last[a:b])
            if bar is not None:
                bar.update(b - a)
    finally:
        numba.set_num_threads(prev)
        if bar is not None:
            bar.close()

    rows: dict[str, Any] = {}
    dicts = [p.to_dict() for p in points]
    for f in Params.field_names():
        rows[f] = [d[f] for d in dicts]
    statuses = [_STATUS[int(s)] for s in scal[:, 0]]
    rows["status"] = [s.value for s in statuses]
    reasons = []
    for i, st in enumerate(statuses):
        g0 = None
        if st is Status.BAD_START:
            g0 = float(k.event_value(k.EV_GUARD, Y0[i], PP[i], np.zeros(4)))
        reasons.append(reason_for(st, int(scal[i, 1]), -1, scal[i, 3], scal[i, 10],
                                  float(t_end), solver, g0))
    rows["reason"] = reasons
    per = scal[:, 2]
    rows["period"] = pd.array([int(v) if v > 0 else None for v in per], dtype="Int64")
    rows["t_final"] = scal[:, 3]
    rows["n_steps"] = scal[:, 4].astype(np.int64)
    rows["step_period_mean"] = scal[:, 5]
    rows["step_speed_mean"] = scal[:, 6]
    rows["normal_force_min"] = scal[:, 7]
    rows["friction_ratio_max"] = scal[:, 8]
    rows["wall_time"] = scal[:, 9]
    rows["constraint_gap_max"] = scal[:, 11]
    rows["constraint_velocity_max"] = scal[:, 12]
    rows["off_linear"] = scal[:, 13] > 0
    for c, name in enumerate(LAST_FIELDS):
        for j in range(n_last):
            rows[f"{name}_{j}"] = last[:, j, c]
    return pd.DataFrame(rows)

