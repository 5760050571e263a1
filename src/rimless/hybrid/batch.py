"""``simulate_batch``: many parameter sets on all cores.

One summary row per point and its last steps as one array (a ``BatchResult``).

This is the one function that parameter sweeps, bifurcation diagrams and the paper's
figures call. Each point runs the model's compiled engine from its own initial condition; a
point that falls or fails is a row with its status, never an exception for the batch. Only
the per-point summary (plus the last ``n_last`` steps) is kept, so memory does not grow
with the length of the runs. Any registered model (the model from the points' params type)
or an outside model (``model=`` its ModelSpec).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np

from rimless.hybrid import compiled
from rimless.hybrid._layout import BatchScalar as _SC
from rimless.hybrid.confirm import (
    ChaosTest,
    Confirmation,
    check_chaos,
    check_confirmation,
    judge_tails,
    not_confirmed_here,
)
from rimless.hybrid.fast import END_EXTENDED, END_T_END, pack_solver, reason_for
from rimless.hybrid.feasibility import frame_columns as feasibility_columns
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.params import ParameterError
from rimless.hybrid.period import GaitClass, classify_gait
from rimless.hybrid.result import BatchResult
from rimless.hybrid.spec import ModelSpec, resolve
from rimless.hybrid.status import Status

__all__ = ["BatchResult", "batch_units", "grid_points", "last_fields", "numba_threads",
           "simulate_batch"]


def last_fields(model: Any = None) -> tuple[str, ...]:
    """The per-step fields a batch keeps for the last steps (``ModelSpec.last_fields``)."""
    return resolve(model).last_fields


def __getattr__(name: str):
    if name == "LAST_FIELDS":  # the default model's, as before models were pluggable
        return last_fields()
    raise AttributeError(name)


def grid_points(grid: Mapping[str, Iterable[Any]], base: Any = None, *,
                model: Any = None) -> list[Any]:
    """The Cartesian product of ``grid`` over ``base``, the last name fastest.

    Parameters
    ----------
    grid : mapping
        Field name -> values.
    base : params, optional
        The other parameters (default: the model's default params).
    model : ModelSpec or str, optional
        The model, when ``base`` does not name it.

    Returns
    -------
    list
        One params object per point, each validated: a bad name or value raises
        ``ParameterError``.
    """
    cls = resolve(model if model is not None else base).params_type
    base = cls() if base is None else base
    names = list(grid)
    unknown = [n for n in names if n not in cls.field_names()]
    if unknown:
        raise ParameterError(f"grid: expected parameter names among "
                             f"{', '.join(cls.field_names())}, received {unknown}")
    values = [list(grid[n]) for n in names]
    for n, v in zip(names, values):
        if not v:
            raise ParameterError(f"grid: expected at least one value for {n}, received none")
    return [base.replace(**dict(zip(names, combo))) for combo in itertools.product(*values)]


def _threads(workers: int | None) -> int:
    import numba

    # numba.config (py.typed) makes its options through globals() at import: mypy sees none
    cores = numba.config.NUMBA_NUM_THREADS  # type: ignore[attr-defined]  # set via globals()
    n = cores if workers is None else int(workers)
    if n < 1:
        raise ParameterError(f"workers: expected an integer >= 1, received {workers!r}")
    return min(n, cores)


@contextmanager
def numba_threads(workers: int | None) -> Iterator[None]:
    """Numba's parallel launches on ``workers`` threads meanwhile.

    None: all, at most the cores; the previous count is restored afterwards.
    """
    import numba

    prev = numba.get_num_threads()
    numba.set_num_threads(_threads(workers))
    try:
        yield
    finally:
        numba.set_num_threads(prev)


# run_batch's scalar outputs (_layout.BatchScalar, the engine's SC_*), then one per
# spec.batch_summaries entry
_SC_STATUS, _SC_END, _SC_T_FINAL, _SC_N, _SC_WALL, _SC_FAIL_T, _SC_FAIL_EVENT, _SC_SUM = (
    _SC.STATUS, _SC.END, _SC.T_FINAL, _SC.N, _SC.WALL, _SC.FAIL_T, _SC.FAIL_EVENT, _SC.SUM)


def _run_points(eng, PP, S, Y0, MODE0, n_last: int, n_keep: int, workers, chunk_size: int,
                bar):
    """run_batch over the rows of PP in chunks: (scalars, last steps)."""
    n = PP.shape[0]
    scal = np.full((n, eng.NSC), np.nan)
    last = np.full((n, n_keep, eng.NLF), np.nan)
    with numba_threads(workers):
        for a in range(0, n, chunk_size):
            b = min(a + chunk_size, n)
            eng.run_batch(PP[a:b], S, Y0[a:b], MODE0[a:b], n_last, scal[a:b], last[a:b])
            if bar is not None:
                bar.update(b - a)
    return scal, last


def _classify_rows(spec: ModelSpec, statuses, last, period: PeriodOptions, t_col: int
                   ) -> list[GaitClass | None]:
    nsec = len(spec.section)
    return [classify_gait(last[i, :, t_col], last[i, :, :nsec], period) if st is Status.OK
            else None for i, st in enumerate(statuses)]


def simulate_batch(points: Sequence[Any] | Mapping[str, Iterable[Any]], t_end: float = 30.0,
                   *, base: Any = None, model: ModelSpec | str | None = None,
                   solver: SolverOptions | None = None, period: PeriodOptions | None = None,
                   n_last: int = 8, initial_rate: float | None = None, y0: np.ndarray | None = None,
                   workers: int | None = None, chunk_size: int = 64, progress: bool = False,
                   confirm: Confirmation | None = None,
                   chaos: ChaosTest | None = None) -> BatchResult:
    """Simulate every point, in parallel threads.

    Parameters
    ----------
    points : sequence of params, or mapping
        A list of params objects of one model (the model from their type, or ``model``), or a
        grid ``{name: values}`` expanded over ``base`` (``grid_points``).
    t_end : float
        The simulated time of each point [the model's time unit].
    base : params, optional
        The other parameters of a grid (the model's default params when None).
    model : ModelSpec or str, optional
        A registered name or a ModelSpec.
    solver, period : SolverOptions, PeriodOptions, optional
        As for ``simulate``.
    n_last : int
        How many of the last steps the per-step columns keep.
    initial_rate : float, optional
        The rate of the model's ``initial_state`` (None: the model's
        ``ModelSpec.initial_rate``).
    y0 : ndarray, optional
        Initial states (n x N_STATE) instead of the model's ``initial_state``.
    workers : int, optional
        Threads (default: all cores).
    chunk_size : int
        Points per parallel launch.
    progress : bool
        Show a tqdm bar.

    confirm : Confirmation, optional
        What confirms the gaits when ``period.confirm`` is set (see Notes).
    chaos : ChaosTest, optional
        What alone makes a settled tail ``aperiodic`` (see Notes).

    Returns
    -------
    BatchResult
        Its ``summary``, a ``pandas.DataFrame`` with one row per point, in order: the
        parameters, then ``status``, ``reason``, ``period`` (nullable integer),
        ``gait_class`` (the ``GaitClass.kind``, or ``failed`` when status is not ok),
        ``contraction`` (the tail's contraction factor per step, NaN when none),
        ``lyapunov`` and ``lyapunov_stderr`` (the chaos test of a settled tail: its largest
        Lyapunov exponent and standard error per step, NaN where none ran), ``t_final``
        [s], ``n_steps``, ``step_period_mean`` [s] and ``step_speed_mean`` [m/s] over the
        last max(period, 1) steps, the model's summaries over the last ``n_last`` steps
        (``ModelSpec.batch_summaries``; the default model: ``normal_force_min`` [N],
        ``friction_ratio_max``), ``wall_time`` [s], the model's summaries over all
        completed steps (the default model: ``constraint_gap_max`` [m],
        ``constraint_velocity_max`` [m/s], ``off_linear``), NaN without a step; its
        ``last`` (points x n_last x fields, oldest first) the ``ModelSpec.last_fields`` of
        the last steps, named ``BatchResult.fields`` (the post-impact section
        ``<name>_plus``, ``step_period`` [s], ``step_speed`` [m/s], then the model's
        ``batch_last``), NaN where a run had fewer steps. ``to_pandas()`` gives one table
        with the last steps as ``<field>_<j>`` columns, ``to_xarray()`` a Dataset over
        (point, last) with each variable's ``units``. Last in the summary, for a model that
        declares feasibility checks, the verdict per point from its summaries
        (``rimless.hybrid.feasibility.frame_columns``: ``feasible`` and per check
        ``feasibility_<name>``, ``feasibility_<name>_ok``). The units are the default
        model's; another model's are its own.

    Notes
    -----
    Points whose tail is ``not_converged`` at ``t_end`` (still contracting, or settled with
    no period) are run again, alone, to ``t_end + period.max_extension`` (from t = 0, so
    that their records are those of one run). A tail still settled there is ``aperiodic``
    only when ``chaos`` (``rimless.simulate_batch`` passes ``rimless.analysis.LYAPUNOV``)
    finds its largest Lyapunov exponent above 0 beyond its uncertainty, as ``simulate``
    decides; otherwise, or without ``chaos``, it stays ``not_converged``.
    With ``period.confirm`` (off by default here) every periodic or not-converged point is
    confirmed by ``confirm`` (a ``Confirmation``; ``rimless.simulate_batch`` passes the
    shooting, ``rimless.analysis.SHOOTING``: ``confirm_gaits`` in ``workers`` threads; here
    without one ``period.confirm=True`` raises ``ParameterError``), and the columns
    ``confirmed``, ``multiplier_re``, ``multiplier_im``, ``multiplier_abs`` (the slowest
    Floquet multiplier) are added.
    """
    import pandas as pd

    if isinstance(points, Mapping):
        points = grid_points(points, base, model=model)
    points = list(points)
    if model is None and points:
        model = points[0]
    spec = resolve(model)
    if not all(isinstance(p, spec.params_type) for p in points):
        raise ParameterError(f"points: expected {spec.params_type.__name__} objects (the "
                             f"model {spec.name!r}) or a grid mapping")
    if isinstance(n_last, bool) or not isinstance(n_last, int) or n_last < 1:
        raise ParameterError(f"n_last: expected an integer >= 1, received {n_last!r}")
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
        raise ParameterError(f"t_end: expected a finite number > 0 [s], received {t_end!r}")
    solver = (SolverOptions() if solver is None else solver).for_model(spec)
    period = PeriodOptions() if period is None else period
    confirm = check_confirmation(confirm)
    chaos = check_chaos(chaos)
    if period.confirm and confirm is None:
        raise not_confirmed_here("rimless.hybrid.batch.simulate_batch")
    eng = compiled.engine(spec, solver.method)
    n = len(points)
    n_state = len(spec.state_names)
    vectors = [p.vector() for p in points]
    PP = np.array(vectors).reshape(n, -1 if n else 0)
    if y0 is None:
        rate = spec.initial_rate if initial_rate is None else initial_rate
        Y0 = np.array([spec.initial_state(p, rate) for p in points]).reshape(n, n_state)
    else:
        Y0 = np.ascontiguousarray(y0, dtype=float)
        if Y0.shape != (n, n_state):
            raise ParameterError(f"y0: expected shape ({n}, {n_state}), received {Y0.shape}")
    MODE0 = np.zeros(n, dtype=np.int64)
    n_keep = max(n_last, period.steps_needed)
    t_col = eng.LF_T

    bar = None
    if progress and n > chunk_size:
        from rimless.hybrid.progress import bar as tqdm
        bar = tqdm(total=n, unit="sim", desc="simulating")
    try:
        scal, last = _run_points(eng, PP, pack_solver(solver, period, float(t_end), None), Y0,
                                 MODE0, n_last, n_keep, workers, chunk_size, bar)
        statuses = [spec.status_of(s) for s in scal[:, _SC_STATUS]]
        gaits = _classify_rows(spec, statuses, last, period, t_col)
        t_ext = float(t_end) + period.max_extension
        ext = np.array([i for i, g in enumerate(gaits) if g is not None
                        and g.kind == "not_converged" and scal[i, _SC_T_FINAL] < t_ext], int)
        if ext.size:
            if bar is not None:
                bar.total += ext.size
                bar.set_description("extending")
            S2 = pack_solver(solver, dataclasses.replace(period, max_extension=0.0), t_ext, None)
            sc2, la2 = _run_points(eng, PP[ext], S2, Y0[ext], MODE0[ext], n_last, n_keep,
                                   workers, chunk_size, bar)
            sc2[:, _SC_WALL] += scal[ext, _SC_WALL]
            # a rerun that walked to its end was extended past t_end
            walked = sc2[:, _SC_END] == END_T_END
            sc2[walked, _SC_END] = END_EXTENDED
            scal[ext], last[ext] = sc2, la2
            statuses = [spec.status_of(s) for s in scal[:, _SC_STATUS]]
            gaits = _classify_rows(spec, statuses, last, period, t_col)
        gaits = judge_tails(chaos, spec, points, gaits, last[:, -1, :len(spec.section)],
                            _threads(workers))
        if period.confirm:
            assert confirm is not None  # refused above
            gaits = confirm.gaits(spec, points, gaits, last[:, :, :len(spec.section)],
                                  workers, tail_tol=max(period.tol, solver.rtol, solver.atol))
    finally:
        if bar is not None:
            bar.close()

    rows: dict[str, Any] = {}
    dicts = [p.to_dict() for p in points]
    for f in spec.params_type.field_names():
        rows[f] = [d[f] for d in dicts]
    rows["status"] = [s.value for s in statuses]
    reasons = []
    for i, st in enumerate(statuses):
        g0 = None
        if st is Status.BAD_START:
            g0 = float(eng.first_start_value(0, Y0[i], PP[i]))
        reasons.append(reason_for(spec, st, int(scal[i, _SC_END]), int(scal[i, _SC_FAIL_EVENT]),
                                  scal[i, _SC_T_FINAL],
                                  scal[i, _SC_FAIL_T], float(t_end), solver, g0))
    rows["reason"] = reasons
    rows["period"] = pd.array([None if g is None else g.period for g in gaits], dtype="Int64")
    rows["gait_class"] = ["failed" if g is None else g.kind for g in gaits]
    rows["contraction"] = np.array([np.nan if g is None or g.contraction is None
                                    else g.contraction for g in gaits])
    # the chaos test of a settled tail (NaN where none ran): aperiodic rests on it
    for col, attr in (("lyapunov", "lyapunov"), ("lyapunov_stderr", "lyapunov_stderr")):
        rows[col] = np.array([np.nan if g is None or getattr(g, attr) is None
                              else getattr(g, attr) for g in gaits])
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
    for name, col in (("step_period_mean", eng.LF_PERIOD), ("step_speed_mean", eng.LF_SPEED)):
        rows[name] = np.array([np.mean(last[i, n_keep - q[i]:, col]) if scal[i, _SC_N] > 0
                               else np.nan for i in range(n)])
    summaries = list(enumerate(spec.batch_summaries))
    for over in ("last", "all"):
        if over == "all":
            rows["wall_time"] = scal[:, _SC_WALL]
        for c, (name, rec, _, o) in summaries:
            if o == over:
                v = scal[:, _SC_SUM + c]
                rows[name] = v > 0 if rec in spec.bool_records else v
    fields = spec.last_fields
    # the engine's per-step columns: the section, speed and period, the impact time, the rest
    cols = [c if c < len(spec.section) + 2 else c + 1 for c in range(len(fields))]
    rows.update(feasibility_columns(spec, rows, points))
    return BatchResult(pd.DataFrame(rows), last[:, n_keep - n_last:][:, :, cols], fields,
                       spec.params_type.field_names(), batch_units(spec), spec.name)


def batch_units(model: Any = None) -> dict[str, str]:
    """The units of a batch's columns and fields (``BatchResult.units``).

    Times and speeds in the model's ``time_unit`` and ``length_unit`` (``wall_time`` in
    s), the section as the state's coordinates declare (``ModelSpec.state_units``), the
    model's summaries and last-step records as their records declare
    (``ModelSpec.record_units``; a difference of two records in the first one's).
    """
    spec = resolve(model)
    t, speed = spec.time_unit, f"{spec.length_unit}/{spec.time_unit}"
    units = {"t_final": t, "wall_time": "s", "step_period_mean": t, "step_period": t,
             "step_speed_mean": speed, "step_speed": speed, "lyapunov": "1/step",
             "lyapunov_stderr": "1/step"}
    rec = spec.record_units
    for name in spec.section_names:  # the section's <name>_plus: its state's unit
        if name in spec.state_units:
            units[f"{name}_plus"] = spec.state_units[name]
    for col, name, _, _ in spec.batch_summaries:
        if name in rec:
            units[col] = rec[name]
    for entry in spec.batch_last:
        col, name = (entry, entry) if isinstance(entry, str) else (entry[0], entry[1])
        if name in rec:
            units[col] = rec[name]
    return units
