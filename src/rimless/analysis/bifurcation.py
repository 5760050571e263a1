"""Brute-force bifurcation diagrams (as in the paper) and the t1 - t2 phase analysis.

Each parameter value is simulated on the fast batch function; after the transient the
last ``n_last`` post-impact states, step periods and phase times are kept and the value is
classified (``rimless.hybrid.period.classify_gait``, on the trailing window): ``period-p``,
``aperiodic`` (settled, no period <= p_max after the extension, and a largest Lyapunov
exponent above 0 beyond its uncertainty: chaotic), ``not_converged`` (the tail still
contracts at the extension bound, or settled without that exponent), ``too_short``, or the
failure status (``fell_back``, ``scuffing``, ...). With ``PeriodOptions(confirm=True)`` the
periods are confirmed by shooting (columns ``confirmed`` and ``multiplier_*``).

``mode="restart"`` (the paper's, default) starts every value from the model's start (the
paper's initial condition; a point of the gait at each value where the model declares
``ModelSpec.start_section``), in parallel. ``mode="carry"`` starts each value from the last
state of the previous one (a failed value restarts from the model's start), sweeping
``forward``, ``backward`` or ``both``: differences between the two directions expose
coexisting gaits (hysteresis).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from rimless.analysis.confirmed import simulate_batch
from rimless.analysis.stepmap import StepMap, model_durations
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.params import ParameterError
from rimless.hybrid.result import BatchResult

__all__ = ["bifurcation_diagram", "classify", "long_format", "phase_analysis"]

MODES = ("restart", "carry")
DIRECTIONS = ("forward", "backward", "both")


def classify(status: str, period, gait_class: str | None = None) -> str:
    """The ``class`` column.

    ``period-p`` for a periodic gait, else the gait class (``aperiodic``, ``not_converged``,
    ``too_short``) of a walking one, else the failure status. Without ``gait_class`` a
    walking gait with no period is ``aperiodic``.
    """
    import pandas as pd

    if status != "ok":
        return status
    if period is not None and not pd.isna(period):
        return f"period-{int(period)}"
    return "aperiodic" if gait_class is None or gait_class == "periodic" else gait_class


def _starts(spec, points) -> np.ndarray | None:
    """The initial states of ``points`` from the model's ``start_section``.

    None where it declares none (the batch's own ``initial_state``).
    """
    if spec.start_section is None or not points:
        return None
    return np.array([spec.state_from_section(p, spec.start_section(p)) for p in points],
                    dtype=float)


def _carry(spec, points, t_end, solver, period, n_last, workers, bar) -> BatchResult:
    section = spec.last_fields[:len(spec.section)]
    rows = []
    prev = None
    for p in points:
        if bar is not None:
            bar.update(1)
        y0 = _starts(spec, [p])
        if prev is not None:
            y0 = StepMap(p, spec).full_state(prev)[None, :]
        res = simulate_batch([p], t_end, model=spec, solver=solver, period=period,
                             n_last=n_last, y0=y0, workers=1)
        rows.append(res)
        last = np.array(res.fields_of(section)[0, -1], dtype=float)  # the last section
        prev = last if res.summary.status[0] == "ok" and np.all(np.isfinite(last)) else None
    return BatchResult.concat(rows)


def bifurcation_diagram(param: str, values: Iterable[float], *, base: Any = None,
                        model: Any = None, t_end: float | None = None, n_last: int = 16,
                        mode: str = "restart",
                        direction: str = "forward", solver: SolverOptions | None = None,
                        period: PeriodOptions | None = None, workers: int | None = None,
                        progress: bool = False):
    """The brute-force bifurcation diagram over ``values`` of ``param``.

    Parameters
    ----------
    param : str
        The field of the model's params that varies.
    values : iterable of float
        Its values.
    base : params, optional
        The other parameters, of any model (the model from their type).
    model : str or ModelSpec, optional
        A registered name or a ``ModelSpec``; default the model of ``base``, else the
        compliant wheel.
    t_end : float, optional
        The simulated time per value (default the model's ``ModelSpec.t_end``).
    n_last : int
        The last steps kept per value.
    mode : {"restart", "carry"}
        Start every value from the model's start, or from the last state of the previous
        value (module docstring).
    direction : {"forward", "backward", "both"}
        The sweep direction of ``carry``.
    solver : SolverOptions, optional
        The integrator settings.
    period : PeriodOptions, optional
        Period detection (default the model's ``transient`` and ``max_extension``;
        ``confirm=True`` confirms every period by shooting).
    workers : int, optional
        Threads (default: all cores).
    progress : bool
        A tqdm bar (of the batch in restart mode, of the values in carry mode).

    Returns
    -------
    BatchResult
        One point per value (and sweep direction): ``simulate_batch``'s, with the summary's
        columns ``class`` (``classify``) and ``sweep`` added (``to_pandas()``: the table).
    """
    from rimless import models

    spec = models.get(model if model is not None else
                      (base if base is not None else models.DEFAULT))
    base = spec.params_type() if base is None else base
    t_end, period = model_durations(spec, t_end, period)
    names = type(base).field_names()
    if param not in names:
        raise ParameterError(f"param: expected one of {', '.join(names)}, received {param!r}")
    if mode not in MODES:
        raise ParameterError(f"mode: expected one of {'|'.join(MODES)}, received {mode!r}")
    if direction not in DIRECTIONS:
        raise ParameterError(f"direction: expected one of {'|'.join(DIRECTIONS)}, "
                             f"received {direction!r}")
    values = [float(v) for v in values]
    if not values:
        raise ParameterError("values: expected at least one parameter value, received none")
    points = [base.replace(**{param: v}) for v in values]
    if mode == "restart":
        res = simulate_batch(points, t_end, model=spec, solver=solver, period=period,
                             n_last=n_last, y0=_starts(spec, points), workers=workers,
                             progress=progress).with_columns({"sweep": "restart"})
    else:
        bar = None
        if progress:
            from rimless.hybrid.progress import bar as tqdm
            bar = tqdm(total=len(points) * (2 if direction == "both" else 1), unit="value",
                       desc=f"carrying {param}")
        parts = []
        try:
            if direction in ("forward", "both"):
                f = _carry(spec, points, t_end, solver, period, n_last, workers, bar)
                parts.append(f.with_columns({"sweep": "forward"}))
            if direction in ("backward", "both"):
                b = _carry(spec, points[::-1], t_end, solver, period, n_last, workers, bar)
                parts.append(b.with_columns({"sweep": "backward"}))
        finally:
            if bar is not None:
                bar.close()
        res = BatchResult.concat(parts)
    s = res.summary
    return res.with_columns({"class": [classify(st, p, g) for st, p, g in
                                       zip(s.status, s.period, s.gait_class, strict=True)]})


def long_format(res: BatchResult, param: str, fields: Iterable[str] | None = None):
    """One row per (value, sweep, last step j): handy for scatter plots of the diagram.

    ``res``: the diagram (a ``BatchResult`` with the columns ``class`` and ``sweep``);
    ``fields``: the per-step fields to keep (default: every field of ``res``).
    """
    import pandas as pd

    fields = list(res.fields if fields is None else fields)
    values = res.fields_of(fields)  # points x n_last x fields
    out = []
    for j in range(res.n_last):
        part = res.summary[[param, "sweep", "class", "status"]].copy()
        part["step"] = j
        for c, f in enumerate(fields):
            part[f] = values[:, j, c]
        out.append(part)
    return pd.concat(out, ignore_index=True).sort_values([param, "sweep", "step"],
                                                         kind="stable").reset_index(drop=True)


def phase_analysis(res: BatchResult, param: str):
    """The paper's Sect. III-C along a sweep, one row per value and step.

    Per value and step: t1 - t2 (th1 crosses 0 minus the time of the largest radius) and
    t_pe - t2 (the true potential-energy peak minus t2) [s], with the flag for steps whose r
    was monotone (t2 on the boundary).

    Parameters
    ----------
    res : BatchResult
        A diagram of the compliant wheel (``bifurcation_diagram``).
    param : str
        Its parameter.

    Returns
    -------
    pandas.DataFrame
        ``long_format`` of the phase fields.
    """
    return long_format(res, param, ("t1_minus_t2", "tpe_minus_t2", "t2_boundary",
                                   "th1dot_plus", "step_period"))
