"""Step maps on the post-impact Poincare section: the analysis layer's only view of a model.

A step map takes section coordinates s and returns the section after one (or n) steps,
with a status. ``StepMap`` is the one map of every model (``ModelSpec``): section
coordinates from ``spec.section``, the full post-impact state from
``spec.state_from_section``, the steps on the fast engine at the analysis tolerances
(rtol = atol = 1e-10: finite differences need a map that is smooth to well below their
step). Its Jacobian is exact (``jacobian_method="variational"``: the variational
equations and saltation matrices of ``rimless.hybrid.tangent``, one run of the tangent
engine per point) or central differences (``"differences"``: the perturbed starts as one
parallel batch). The default, ``"auto"``, chooses per use from what
benchmarks/bench_jacobian.py measured on 2 cores: the exact Jacobian where a
fourth-order difference is asked for (the multipliers, the bifurcation test functions,
the Lyapunov QR; 0.8-1.35x as fast on two threads, 2-3x faster on one, and 100-1000x more
accurate), the second-order difference batch for Newton's steps (twice as fast on two
threads, as fast on one; ~1e-7 is accurate enough there).
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from rimless.hybrid.options import MAX_PERIOD, PeriodOptions, SolverOptions
from rimless.hybrid.params import (
    ParameterError,
    bounded_int,
    progress_arg,
    real_in,
    section_point,
    short_repr,
)
from rimless.hybrid.status import Outcome, Status

__all__ = ["SectionMap", "StepMap", "MapResult", "MapFailure", "CompliantStepMap",
           "RigidStepMap", "ANALYSIS_SOLVER", "CONFIRM_SOLVER", "FD_STEP",
           "JACOBIAN_METHODS", "fd_points",
           "fd_columns", "model_durations"]

# DOP853 (rimless.hybrid.methods): at these tolerances it takes several times fewer
# right-hand sides than RK45; max_step the model's (1 ms for the compliant wheel, none for
# the dimensionless walkers)
ANALYSIS_SOLVER = SolverOptions(rtol=1e-10, atol=1e-10, method="DOP853")
# The confirmation inside simulate and simulate_batch (rimless.analysis.confirmed): RK45 at
# the same tolerances, the engine the run itself compiled, so that a first simulate compiles
# one method only (a cold start is mostly compilation)
CONFIRM_SOLVER = SolverOptions(rtol=1e-10, atol=1e-10)

# Finite-difference step, relative to (1 + |s_i|). The map is integrated to ~1e-10, so a
# central difference has error ~1e-10/h + h^2 |P'''|: h = 1e-4 balances the two (~1e-6),
# and the fourth-order stencil used for the multipliers brings the truncation to ~h^4.
FD_STEP = 1e-4

# How a StepMap's Jacobian is computed: "variational" (exact: the tangent engine),
# "differences" (central differences of the map, ``fd_points``), or "auto" (the default:
# exact where order 4 is asked for, differences for order 2; the module docstring).
JACOBIAN_METHODS = ("auto", "variational", "differences")
_COLUMNS_NOT_FINITE = ("the variational equations turned non-finite (the step map itself is "
                       "finite here: its Jacobian is not defined, e.g. at a grazing event)")


class MapFailure(RuntimeError):
    """The map could not be applied (the walker fell, scuffed, ...): carries the status."""

    def __init__(self, status: Outcome, reason: str):
        super().__init__(f"{status.value}: {reason}")
        self.status, self.reason = status, reason


@dataclass(frozen=True)
class MapResult:
    """The steps of a map from one section point.

    Attributes
    ----------
    states : ndarray
        ``states[k]``: the section after step k + 1.
    status : Status or ModelStatus
        How the steps ended; ``reason`` says why.
    step_period : ndarray
        ``step_period[k]``: the period of step k + 1 [the model's time unit].
    records : StepRecords, optional
        The per-step records of the underlying simulation (phase times, forces, ...).
    """

    states: np.ndarray
    status: Outcome
    reason: str
    step_period: np.ndarray
    records: Any = None

    @property
    def ok(self) -> bool:
        """Whether every step was taken (``status`` is ``ok``)."""
        return self.status is Status.OK

    def __repr__(self) -> str:
        return f"MapResult(status={str(self.status)!r}, steps={len(self.states)})"


def _params_text(params: Any) -> str:
    """The parameters in a line.

    The first field (a model's main one: the slope) and every other field that differs from
    its default, ``slope=0.2, k=800``.
    """
    fields = dataclasses.fields(params) if dataclasses.is_dataclass(params) else ()
    try:
        defaults = type(params)()
    except (TypeError, ValueError):
        defaults = None
    shown = [f"{f.name}={getattr(params, f.name)!r}" for i, f in enumerate(fields)
             if i == 0 or defaults is None or getattr(params, f.name) != getattr(defaults,
                                                                                 f.name)]
    return ", ".join(shown)


def fd_points(x: np.ndarray, h: float = FD_STEP, order: int = 2) -> np.ndarray:
    """The points of the central-difference stencil of d f / d x, step h (1 + |x_i|).

    x +- h_i e_i (``order`` 2), and x +- 2 h_i e_i (``order`` 4), column by column.
    """
    x = np.asarray(x, dtype=float)
    if order not in (2, 4):
        raise ParameterError(f"order: expected 2 or 4, received {order!r}")
    rows = []
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = h * (1.0 + abs(x[i]))
        rows += [x + e, x - e] + ([x + 2 * e, x - 2 * e] if order == 4 else [])
    return np.array(rows).reshape(-1, x.size)


def fd_columns(values: np.ndarray, x: np.ndarray, h: float = FD_STEP,
               order: int = 2) -> np.ndarray:
    """The Jacobian d f / d x from f at the ``fd_points(x, h, order)``, one row each.

    (f(x + e) - f(x - e)) / 2 h_i, or the fourth-order
    (8 (f(x + e) - f(x - e)) - (f(x + 2e) - f(x - 2e))) / 12 h_i.
    """
    x = np.asarray(x, dtype=float)
    k = order  # stencil points per column
    cols = []
    for i in range(x.size):
        hi = h * (1.0 + abs(x[i]))
        f = values[k * i:k * (i + 1)]
        if order == 2:
            cols.append((f[0] - f[1]) / (2 * hi))
        else:
            cols.append((8 * (f[0] - f[1]) - (f[2] - f[3])) / (12 * hi))
    return np.column_stack(cols)


def check_map(stepmap: Any, name: str = "stepmap") -> SectionMap:
    """``stepmap`` if it is a SectionMap (a model's ``StepMap``).

    ParameterError otherwise (a params object passed where the map is expected, say).
    """
    if not isinstance(stepmap, SectionMap):
        hint = (" (make one with StepMap(params))" if hasattr(stepmap, "vector") else "")
        raise ParameterError(f"{name}: expected a StepMap or another SectionMap{hint}, "
                             f"received {short_repr(stepmap)}")
    return stepmap


def check_steps(n: Any, name: str = "n") -> int:
    """A number of map steps: an integer in [1, MAX_PERIOD].

    The CLI's bound: each map evaluation is one compiled run, which Ctrl-C cannot stop
    before it returns (10^4 compliant steps take about 1.2 s).
    """
    return bounded_int(name, n, 1, MAX_PERIOD)


# Most points of a continuation (each is a Newton correction of a few map evaluations):
# beyond 10^6 a branch or curve is a study of its own, and the records only cost memory.
MAX_POINTS = 1_000_000


_SKIP: Any = object()  # check_analysis: an option the entry does not have


def check_analysis(*, tol: Any = _SKIP, h: Any = _SKIP, max_points: Any = _SKIP,
                   min_points: int = 2, period: Any = _SKIP, progress: Any = False) -> None:
    """The options every analysis entry shares, checked before any work.

    A tolerance and a difference step in (0, 1), points in [min_points, MAX_POINTS], a
    period in [1, MAX_PERIOD], ``progress`` True/False/None or a callable (an option not
    passed is not checked).
    """
    if tol is not _SKIP:
        real_in("tol", tol, 0, 1, lo_open=True, hi_open=True)
    if h is not _SKIP:
        real_in("h", h, 0, 1, lo_open=True, hi_open=True)
    if max_points is not _SKIP:
        bounded_int("max_points", max_points, min_points, MAX_POINTS)
    if period is not _SKIP:
        bounded_int("period", period, 1, MAX_PERIOD)
    progress_arg(progress)


def check_arclength(ds: Any, ds_min: Any, ds_max: Any) -> None:
    """Arclength steps (scaled; None: the default), checked before any work.

    Finite, > 0 and <= 1 (the parameter's whole span), with ds_min <= ds_max. A NaN step
    made ``continue_orbit`` loop for ever.
    """
    vals = {}
    for name, v in (("ds", ds), ("ds_min", ds_min), ("ds_max", ds_max)):
        if v is not None:
            vals[name] = real_in(name, v, 0, 1, lo_open=True)
    if "ds_min" in vals and "ds_max" in vals and vals["ds_min"] > vals["ds_max"]:
        raise ParameterError(f"ds_min: expected ds_min <= ds_max = {vals['ds_max']:g}, "
                             f"received {vals['ds_min']:g}")


class SectionMap(ABC):
    """P: section -> section, for analyses on any map (models' ``StepMap``, test maps).

    Subclasses set ``dim``, ``coords`` and ``params``; ``discrete_records``: the names of
    the records of ``iterate`` that make a step's combinatorial signature (a model's
    ``ModelSpec.discrete_records``).
    """

    dim: int
    coords: tuple[str, ...]
    params: Any
    discrete_records: tuple[str, ...] = ()

    @abstractmethod
    def iterate(self, s: np.ndarray, n: int = 1) -> MapResult:
        """Apply the map n times from s; a failing step ends early with its status."""

    @abstractmethod
    def with_params(self, params: Any) -> SectionMap:
        """The same map for other parameters."""

    @abstractmethod
    def guess(self, period: int | None = None) -> tuple[np.ndarray, int | None]:
        """A starting point for orbit searches and the period it appears to have."""

    def with_param(self, name: str, value: float) -> SectionMap:
        """The same map with the field ``name`` set to ``value`` (ParameterError: no such field)."""
        names = type(self.params).field_names()
        if name not in names:
            raise ParameterError(f"param: expected one of {', '.join(names)}, "
                                 f"received {name!r}")
        return self.with_params(self.params.replace(**{name: value}))

    def __call__(self, s: np.ndarray, n: int = 1) -> np.ndarray:
        """P^n(s); raises MapFailure when a step fails."""
        r = self.iterate(s, n)
        if not r.ok:
            raise MapFailure(r.status, r.reason)
        return r.states[-1]

    def evaluate(self, starts: np.ndarray, n: int = 1,
                 params: Sequence[Any] | None = None) -> np.ndarray:
        """P^n of every row of ``starts`` (with ``params[i]`` for row i when given).

        Raises MapFailure when any fails. Here one row after the other; ``StepMap`` runs
        them as one parallel batch.
        """
        maps = [self] * len(starts) if params is None else [self.with_params(q) for q in params]
        return np.array([m(s, n) for m, s in zip(maps, starts, strict=True)]).reshape(
            len(starts), self.dim)

    def jacobian(self, s: np.ndarray, n: int = 1, h: float = FD_STEP,
                 order: int = 2) -> np.ndarray:
        """D P^n at s by central differences (``fd_points``), every column at once."""
        s = np.asarray(s, dtype=float)
        return fd_columns(self.evaluate(fd_points(s, h, order), n), s, h, order)

    def linearize(self, s: np.ndarray, n: int = 1, h: float = FD_STEP,
                  order: int = 2) -> tuple[np.ndarray, np.ndarray]:
        """(P^n(s), D P^n(s)), the point and its difference stencil as one ``evaluate`` batch.

        A trajectory's step and its Jacobian in one launch; a map with exact Jacobians
        overrides this with ``jacobian``.
        """
        s = np.asarray(s, dtype=float)
        vals = self.evaluate(np.vstack((s[None, :], fd_points(s, h, order))), n)
        return vals[0].copy(), fd_columns(vals[1:], s, h, order)

    def jacobians(self, starts: np.ndarray, n: int = 1, params: Sequence[Any] | None = None,
                  h: float = FD_STEP, order: int = 2) -> np.ndarray:
        """D P^n at every row of ``starts``, an (m, dim, dim) array.

        With ``params[i]`` for row i when given: the stencils of all rows as one ``evaluate``
        batch. The one place, with ``jacobian``, where a map with exact Jacobians plugs in.
        """
        starts = np.asarray(starts, dtype=float).reshape(-1, self.dim)
        k = (2 if order == 2 else 4) * self.dim  # stencil points per row
        rows = np.vstack([fd_points(s, h, order) for s in starts])
        qs = None if params is None else [q for q in params for _ in range(k)]
        vals = self.evaluate(rows, n, qs)
        return np.array([fd_columns(vals[i * k:(i + 1) * k], s, h, order)
                         for i, s in enumerate(starts)]).reshape(-1, self.dim, self.dim)


class StepMap(SectionMap):
    """The step map of any model, on the fast engine.

    Parameters
    ----------
    params : params, optional
        The model's parameters (the model is ``type(params).MODEL``).
    model : str or ModelSpec, optional
        A registered name, an import path or a ``ModelSpec`` (for a model defined outside the
        package; default parameters are then ``spec.params_type()``). Neither: the compliant
        wheel at its defaults.
    solver : SolverOptions
        The map's integrator settings (default ``ANALYSIS_SOLVER``).
    jacobian_method : {"auto", "variational", "differences"}
        "auto" (the default: exact where ``order`` 4 is asked for, differences of ``order``
        2 otherwise; the module docstring), "variational" (exact everywhere: ``h`` and
        ``order`` are not used) or "differences" (``JACOBIAN_METHODS``).

    Notes
    -----
    Where the model's ``tangent_limit`` says the tangent model cannot differentiate these
    parameters, the map uses "differences" and ``jacobian_note`` says why
    (``jacobian_method`` is the method used, ``jacobian_requested`` the one asked for).
    """

    def __init__(self, params: Any = None, model: Any = None,
                 solver: SolverOptions = ANALYSIS_SOLVER,
                 jacobian_method: str = "auto"):
        from rimless import models

        self.spec = models.get(model if model is not None else
                               (params if params is not None else models.DEFAULT))
        self.params: Any = self.spec.params_type() if params is None else params
        if not issubclass(type(self.params), self.spec.params_type):
            raise ParameterError(f"params: expected {self.spec.params_type.__name__} for the "
                                 f"{self.spec.name} model, received "
                                 f"{type(self.params).__name__}")
        if jacobian_method not in JACOBIAN_METHODS:
            raise ParameterError(f"jacobian_method: expected one of "
                                 f"{', '.join(JACOBIAN_METHODS)}, received {jacobian_method!r}")
        self.solver = solver
        self._run_solver = solver.for_model(self.spec)  # the model's max_step unless given
        self.jacobian_requested = jacobian_method
        limit = self.spec.tangent_limit
        self.jacobian_note = (limit(self.params) if limit is not None and
                              jacobian_method != "differences" else None)
        self.jacobian_method = "differences" if self.jacobian_note else jacobian_method
        self._p = self.params.vector()
        self.dim = len(self.spec.section)
        self.coords = tuple(self.spec.section_names)
        self.discrete_records = self.spec.discrete_records

    def with_params(self, params: Any) -> StepMap:
        """The same map (model, solver, Jacobian method) for other parameters."""
        return StepMap(params, self.spec, self.solver, self.jacobian_requested)

    def __repr__(self) -> str:
        jac = "" if self.jacobian_method == "auto" else f", jacobian={self.jacobian_method!r}"
        return (f"{type(self).__name__}(model={self.spec.name!r}, dim={self.dim}, "
                f"{_params_text(self.params)}{jac})")

    def section_tangent(self, s: np.ndarray) -> np.ndarray:
        """V = d full_state / d s (N x dim).

        The fourth-order central difference, step eps^(1/5) (1 + |s_i|) (truncation and
        rounding both ~1e-13 for the models' closed forms of ``state_from_section``).
        """
        s = np.asarray(s, dtype=float)
        h = float(np.finfo(float).eps) ** 0.2
        pts = fd_points(s, h, 4)
        return fd_columns(np.array([self.full_state(q) for q in pts]), s, h, 4)

    def variational(self, s: np.ndarray, n: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """(P^n(s), D P^n(s)) by the tangent engine (``rimless.hybrid.tangent``).

        One run of n steps from s with the columns V = ``section_tangent(s)``, D P^n = the
        section rows of the columns after the last reset. Its trajectory is the map's own,
        bit for bit. MapFailure when the map fails (with the status and reason of
        ``iterate``) or the columns turn non-finite.
        """
        from rimless.hybrid.fast import pack_solver
        from rimless.hybrid.tangent import variational_run

        s = np.asarray(s, dtype=float)
        solver, period, bound = self._setup(n)
        eng, out = variational_run(self.spec, self.params, self.full_state(s),
                                   self.section_tangent(s),
                                   pack_solver(solver, period, bound, None),
                                   method=solver.method)
        st, m, grec = out[0], out[4], out[5]
        if st != 0 or m < n:
            r = self.iterate(s, n)
            if not r.ok:
                raise MapFailure(r.status, r.reason)
            # the map itself is fine: the tangent run stopped on its columns
            raise MapFailure(Status.NON_FINITE, _COLUMNS_NOT_FINITE)
        nb = len(self.spec.state_names)
        z = grec[m - 1, eng.G_YP:eng.G_YP + nb * (1 + self.dim)]
        sec = list(self.spec.section)
        D = z[nb:].reshape(self.dim, nb).T[sec, :]
        if not np.all(np.isfinite(D)):
            raise MapFailure(Status.NON_FINITE, _COLUMNS_NOT_FINITE)
        return z[sec].copy(), np.ascontiguousarray(D)

    def exact(self, order: int = 2) -> bool:
        """Whether a Jacobian asked for with this difference ``order`` is the exact one."""
        return self.jacobian_method == "variational" or (self.jacobian_method == "auto"
                                                         and order == 4)

    def jacobian(self, s: np.ndarray, n: int = 1, h: float = FD_STEP,
                 order: int = 2) -> np.ndarray:
        """D P^n at s: exact (``variational``) or by differences, as ``exact(order)`` says."""
        if not self.exact(order):
            return super().jacobian(s, n, h, order)
        return self.variational(s, n)[1]

    def linearize(self, s: np.ndarray, n: int = 1, h: float = FD_STEP,
                  order: int = 2) -> tuple[np.ndarray, np.ndarray]:
        """(P^n(s), D P^n(s)): exact or by differences, as ``exact(order)`` says."""
        if not self.exact(order):
            return super().linearize(s, n, h, order)
        return self.variational(s, n)

    def jacobians(self, starts: np.ndarray, n: int = 1, params: Sequence[Any] | None = None,
                  h: float = FD_STEP, order: int = 2) -> np.ndarray:
        """D P^n at every row of ``starts``, exact or by differences as ``exact(order)`` says.

        Exact: one tangent run per row, the rows on numba's threads (the engine releases the
        GIL).
        """
        if not self.exact(order):
            return super().jacobians(starts, n, params, h, order)
        import numba

        starts = np.asarray(starts, dtype=float).reshape(-1, self.dim)
        maps = [self] * len(starts) if params is None else [self.with_params(q)
                                                             for q in params]
        if len(starts) == 0:
            return np.empty((0, self.dim, self.dim))
        work = list(zip(maps, starts, strict=True))
        threads = min(numba.get_num_threads(), len(work))
        if threads <= 1:
            out = [m.variational(x, n)[1] for m, x in work]
        else:
            from concurrent.futures import ThreadPoolExecutor

            with ThreadPoolExecutor(threads) as pool:
                out = list(pool.map(lambda mx: mx[0].variational(mx[1], n)[1], work))
        return np.array(out).reshape(-1, self.dim, self.dim)

    def full_state(self, s: np.ndarray) -> np.ndarray:
        """The post-impact state whose section coordinates are s (``spec.state_from_section``)."""
        return np.asarray(self.spec.state_from_section(self.params, np.asarray(s, float)),
                          dtype=float)

    def _setup(self, n: int) -> tuple[SolverOptions, PeriodOptions, float]:
        """The map's run.

        A step budget of n within n max_step_time, the transient at the end so that the run
        is never extended.
        """
        n = check_steps(n)
        bound = n * self.solver.max_step_time
        return dataclasses.replace(self._run_solver, max_steps=n), PeriodOptions(transient=bound), \
            bound

    def iterate(self, s: np.ndarray, n: int = 1) -> MapResult:
        """Apply the map n times from s; a failing step ends early with its status."""
        from rimless.hybrid import reasons
        from rimless.hybrid.compiled import engine
        from rimless.hybrid.fast import pack_solver, reason_for, records_from

        solver, period, bound = self._setup(n)
        s = section_point("s", s, self.dim, self.coords)
        y0 = np.ascontiguousarray(self.full_state(s))
        eng = engine(self.spec, self.solver.method)
        st, end, fe, t_final, m, grec, rec, *_, fail_t, _ = eng.run(
            self._p, pack_solver(solver, period, bound, None), y0, 0)
        status = self.spec.status_of(st)
        steps = records_from(self.spec, grec, rec)
        if status is Status.OK and m < n:
            status = Status.NO_IMPACT
            reason = reasons.no_impact(self.solver.max_step_time,
                                       float(steps.t[-1]) if m else 0.0,
                                       self.spec.step_event)
        else:
            start = (float(eng.first_start_value(0, y0, self._p))
                     if status is Status.BAD_START else None)
            reason = reason_for(self.spec, status, end, fe, t_final, fail_t, bound, solver,
                                start)
        return MapResult(steps.section, status, reason, steps.step_period, steps)

    def evaluate(self, starts: np.ndarray, n: int = 1,
                 params: Sequence[Any] | None = None) -> np.ndarray:
        """P^n of every row of ``starts`` as one parallel batch on the compiled engine.

        ``params[i]`` for row i when given (``run_batch``). A single row, or any batch on one
        thread (the worker threads of ``confirm_gaits`` and the Lyapunov scans), runs row by
        row on ``run`` with no parallel launch (safe on every numba threading layer,
        workqueue included). MapFailure: the status and reason of the first row that
        failed (run again alone, for its reason).
        """
        import numba

        from rimless.hybrid.compiled import engine
        from rimless.hybrid.fast import pack_solver

        starts = np.asarray(starts, dtype=float).reshape(-1, self.dim)
        m = len(starts)
        qs = [self.params] * m if params is None else list(params)
        solver, period, bound = self._setup(n)
        S = pack_solver(solver, period, bound, None)
        eng = engine(self.spec, self.solver.method)
        if m <= 1 or numba.get_num_threads() == 1:
            out = np.empty((m, self.dim))
            cols = eng.G_YP + np.asarray(self.spec.section)
            for i in range(m):
                q = qs[i]
                y0 = np.ascontiguousarray(self.spec.state_from_section(q, starts[i]),
                                          dtype=float)
                st, _, _, _, k, grec, *_ = eng.run(self._p if q is self.params else q.vector(),
                                                   S, y0, 0)
                if st != 0 or k != n:
                    r = self.with_params(q).iterate(starts[i], n)
                    raise MapFailure(r.status, r.reason)
                out[i] = grec[n - 1, cols]
            return out
        PP = np.array([self._p if q is self.params else q.vector() for q in qs]).reshape(m, -1)
        Y0 = np.array([self.spec.state_from_section(q, s)
                       for q, s in zip(qs, starts, strict=True)], dtype=float).reshape(m, -1)
        scal = np.full((m, eng.NSC), np.nan)
        last = np.full((m, 1, eng.NLF), np.nan)
        eng.run_batch(PP, S, Y0, np.zeros(m, dtype=np.int64), 1, scal, last)
        bad = np.flatnonzero((scal[:, eng.SC_STATUS] != 0) | (scal[:, eng.SC_N] != n))
        if bad.size:
            i = int(bad[0])
            r = self.with_params(qs[i]).iterate(starts[i], n)
            raise MapFailure(r.status, r.reason)
        return last[:, 0, :self.dim].copy()

    def brute_force(self, t_end: float | None = None, solver: SolverOptions | None = None,
                    options: PeriodOptions | None = None, start: Any = None):
        """The model's brute-force run from the section point ``start``.

        ``simulate``, extended while its tail contracts, never confirmed (the caller shoots),
        from ``start``, by default the model's start for the analyses
        (``ModelSpec.start_section`` where it declares one, else simulate's, ``initial_state``
        at ``initial_rate``), for ``t_end`` (default ``ModelSpec.t_end``), with the model's
        transient and extension unless ``options`` are given.
        """
        from rimless.hybrid.simulate import simulate

        spec = self.spec
        t_end, options = model_durations(spec, t_end, options)
        if start is None and spec.start_section is not None:
            start = spec.start_section(self.params)
        y0 = None
        if start is not None:
            try:
                s = np.asarray(start, dtype=float).reshape(-1)
            except (TypeError, ValueError):
                s = np.empty(0)
            if s.shape != (self.dim,) or not np.all(np.isfinite(s)):
                raise ParameterError(f"start: expected {self.dim} finite section coordinates "
                                     f"({', '.join(self.coords)}), received {start!r:.80}")
            y0 = self.full_state(s)
        return simulate(self.params, t_end, model=spec, solver=solver, engine="fast",
                        period=dataclasses.replace(options, confirm=False), y0=y0)

    def guess(self, period: int | None = None,
              start: Any = None) -> tuple[np.ndarray, int | None]:
        """A start for orbit searches: the last section of the model's brute-force run.

        ``brute_force`` from ``start`` or the model's start; returns that section and the period
        its tail has or converges to (``GaitClass.candidate``; None for an aperiodic run).
        """
        r = self.brute_force(start=start)
        if r.steps.n == 0:
            raise MapFailure(r.status, r.reason)
        return r.steps.section[-1].copy(), r.gait.candidate


# Thin aliases kept for the package's public names (rimless.CompliantStepMap and
# rimless.RigidStepMap), the CLI, the paper's experiments and the fuzz worker: the one
# StepMap of a given model, with the old (params, solver) signature.
class CompliantStepMap(StepMap):
    """``StepMap`` of the compliant wheel (its default parameters when none)."""

    def __init__(self, params: Any = None, solver: SolverOptions = ANALYSIS_SOLVER,
                 jacobian_method: str = "auto"):
        super().__init__(params, "compliant", solver, jacobian_method)


class RigidStepMap(StepMap):
    """``StepMap`` of the rigid rimless wheel (its default parameters when none)."""

    def __init__(self, params: Any = None, solver: SolverOptions = ANALYSIS_SOLVER,
                 jacobian_method: str = "auto"):
        super().__init__(params, "rigid", solver, jacobian_method)


def model_durations(spec: Any, t_end: float | None,
                    period: PeriodOptions | None) -> tuple[float, PeriodOptions]:
    """(t_end, period) with the model's declared defaults where None.

    ``ModelSpec.t_end``, and ``PeriodOptions`` with its ``transient`` and ``max_extension``
    (the compliant wheel's are the engine's own defaults, 30 s, 20 s, 30 s).
    """
    if period is None:
        period = PeriodOptions(transient=spec.transient, max_extension=spec.max_extension)
    return (spec.t_end if t_end is None else t_end), period
