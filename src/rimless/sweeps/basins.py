"""Basins of attraction of a walker's gaits on its post-impact Poincare section.

A basin map simulates every point of a grid of initial states for one parameter point:
either a grid of post-impact section states (one or two section coordinates varied, the
others fixed; ``ModelSpec.state_from_section`` gives the full state), or the model's
initial-condition family (``initial_state(params, initial_rate)``, varied in the rate: for
the compliant wheel the paper's th1dot0). The points run through the sweep engine
(``rimless.sweeps.run_sweep`` with the grid as initial-state dimensions): numba threads on
all cores, or a Dask cluster, into a Zarr store that a second call resumes.

Then every point's tail is matched to an attractor (``identify_attractors``):

- a periodic tail (the gait classifier's period p) by its cycle, the last p section
  states: two tails are one attractor when some cyclic shift of one cycle lies within
  ``match_tol`` (1 + |s|) of the other in every coordinate and phase;
- an aperiodic tail (settled, no period <= p_max, chaotic by the Lyapunov test) by
  recurrence: its points fall among another tail's points as densely as that tail's own
  points do (``_same_cloud``);
- every failure status (fell back, scuffing, ...) is its own class, and tails the
  classifier could not settle (``not_converged``, ``too_short``) are classes of their own,
  never guessed into an attractor.

Defaults, the model's (``ModelSpec.t_end``, ``transient``, ``max_extension``; the compliant
wheel's are the gait classifier's, ``PeriodOptions``): the run is 30 s with its 20 s
transient, then the classifier's trailing window of 3 p_max = 24 steps, and a tail that
still contracts is extended once by 30 s. At slope 0.13, c = 2 (Table I otherwise) the
slowest multiplier of every attractor found is at most 0.76 per step (modulus; P^2's 0.74
per two steps for the period-2 gaits), so the ~85 steps of the transient shrink an O(1)
deviation below 1e-10, far inside the classifier's tolerance. The store keeps the last
``n_last`` = 24 steps (the window the classifier judged), so a cycle of any period <= p_max
and a recurrence cloud of 24 points are there to match.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from rimless.analysis.stepmap import model_durations
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.params import ParameterError, flag, real_in
from rimless.hybrid.progress import bar as tqdm
from rimless.hybrid.progress import ticking
from rimless.hybrid.spec import ModelSpec, resolve
from rimless.hybrid.status import Status
from rimless.sweeps.engine import run_sweep

__all__ = ["BasinGrid", "basin_grid", "basins", "basin_fractions", "identify_attractors",
           "attractor_of", "settle",
           "Attractor", "MATCH_TOL", "RECURRENCE_FACTOR", "RATE"]

# Two periodic tails are one attractor when their cycles agree to MATCH_TOL (1 + |s|).
# Tails that converged to one orbit agree to ~1e-11 (measured at slope 0.13, c = 2: the
# numerical step map is a function of the post-impact state, so every run converges to its
# one fixed point); the classifier admits a tail whose period-p differences are below its
# tol = 1e-6, so two such tails differ by ~1e-6 at most. 100 x that tol keeps them
# together, while the coexisting gaits at slope 0.13, c = 2 are >= 2e-2 apart.
MATCH_TOL = 1e-4
# Two aperiodic tails are one attractor when the median distance from the points of each to
# the nearest point of the other is within RECURRENCE_FACTOR times the larger of the two
# clouds' own median nearest-neighbour spacings (points sampled from one attractor
# interleave at its own density; distinct attractors are apart by more than their spacing).
RECURRENCE_FACTOR = 3.0
# The name of the initial-condition family's dimension (``ModelSpec.initial_state``'s rate).
RATE = "initial_rate"
# Grid sizes: the sweep engine's bound on points (each is validated and held).
MAX_POINTS = 1_000_000

@dataclass(frozen=True)
class BasinGrid:
    """The initial states of a basin map, as the sweep engine's initial-state dimensions.

    ``dims``: the varied coordinates and their values, in grid order: section coordinates
    of the model (``ModelSpec.section_names``), or ``initial_rate`` alone (the model's
    initial-condition family). ``fixed``: the other section coordinates (empty for the
    family).
    """

    dims: dict[str, tuple[float, ...]]
    fixed: dict[str, float] = field(default_factory=dict)

    @property
    def kind(self) -> str:
        """``rate`` (the initial rate varies) or ``section`` (section coordinates vary)."""
        return "rate" if RATE in self.dims else "section"

    def key(self) -> dict[str, Any]:
        """What the sweep store's spec records of it (a resumed store must match)."""
        return {"kind": self.kind, "dims": {k: list(v) for k, v in self.dims.items()},
                "fixed": dict(self.fixed)}

    def states(self, model: ModelSpec, params: Sequence[Any],
               coords: Mapping[str, np.ndarray]) -> np.ndarray:
        """The full initial state of each point (row i: ``params[i]`` at ``coords[d][i]``)."""
        if self.kind == "rate":
            return np.array([model.initial_state(p, float(r))
                             for p, r in zip(params, coords[RATE], strict=True)], dtype=float)
        n = len(params)
        cols = [np.asarray(coords[c], float) if c in coords else np.full(n, self.fixed[c])
                for c in model.section_names]
        s = np.column_stack(cols)
        return np.array([model.state_from_section(p, row) for p, row in zip(params, s)],
                        dtype=float).reshape(n, len(model.state_names))


def check_match_tol(match_tol: Any) -> float:
    """The attractor-matching tolerance: a finite number in (0, 1) (relative)."""
    return real_in("match_tol", match_tol, 0, 1, lo_open=True, hi_open=True)


def _values(name: str, v: Any) -> tuple[float, ...]:
    try:
        a = np.asarray(v, dtype=float).ravel()
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"grid {name}: expected numbers, received {v!r:.80}") from None
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"grid {name}: expected finite values, received {v!r:.80}")
    if np.unique(a).size != a.size:
        raise ParameterError(f"grid {name}: expected distinct values, received {v!r:.80}")
    return tuple(float(x) for x in a)


def basin_grid(grid: Mapping[str, Any], model: Any = None) -> BasinGrid:
    """The ``BasinGrid`` of ``{name: values or value}`` for ``model`` (a ModelSpec, name or params).

    One or two section coordinates with several values and every other section coordinate a
    single value, or ``initial_rate`` alone with several values. Bad names, sizes or values
    raise ParameterError.
    """
    spec = resolve(model)
    names = spec.section_names
    if not isinstance(grid, Mapping) or not grid:
        raise ParameterError(f"grid: expected a mapping of section coordinates "
                             f"({', '.join(names)}) or {RATE} to values, received "
                             f"{grid!r:.80}")
    unknown = [k for k in grid if k not in names and k != RATE]
    if unknown:
        raise ParameterError(f"grid: expected names among {', '.join(names)} or {RATE}, "
                             f"received {unknown}")
    vals = {k: _values(k, v) for k, v in grid.items()}
    dims = {k: v for k, v in vals.items() if len(v) > 1}
    fixed = {k: v[0] for k, v in vals.items() if len(v) == 1}
    if RATE in grid:
        if len(grid) != 1 or RATE not in dims:
            raise ParameterError(f"grid: expected {RATE} alone with several values (the "
                                 f"model's initial-condition family), received {sorted(grid)}")
    else:
        missing = [n for n in names if n not in grid]
        if missing:
            raise ParameterError(f"grid: expected a value or values for every section "
                                 f"coordinate ({', '.join(names)}), missing {missing}")
        if not 1 <= len(dims) <= 2:
            raise ParameterError(f"grid: expected one or two section coordinates with several "
                                 f"values, received {len(dims)} ({sorted(dims)})")
    n = math.prod(len(v) for v in dims.values())
    if n > MAX_POINTS:
        raise ParameterError(f"grid: {n} points, expected at most {MAX_POINTS}")
    # grid order: the model's section order (the rate family has one dimension)
    order = [RATE] if RATE in dims else [c for c in names if c in dims]
    return BasinGrid({k: dims[k] for k in order}, {k: fixed[k] for k in names if k in fixed})


@dataclass(frozen=True)
class Attractor:
    """One class of a basin map.

    ``kind`` ``periodic`` (``period``, its ``cycle``: p x d section states, starting at the
    phase with the smallest first coordinate), ``aperiodic`` (``cycle``: a representative
    tail), ``not_converged`` or ``too_short`` (the classifier could not settle the tail), or
    ``failed`` (``status``: the failure). ``count``: grid points in its basin.
    """

    name: str
    kind: str
    period: int
    status: str
    count: int
    cycle: np.ndarray

    @property
    def state(self) -> np.ndarray:
        """A representative section state (NaN for a class without one)."""
        d = self.cycle.shape[1]
        return self.cycle[0] if len(self.cycle) else np.full(d, np.nan)


def _cycle_distance(C: np.ndarray, R: np.ndarray) -> np.ndarray:
    """The distance of every cycle of C (m x p x d) from the cycle R, over R's shifts.

    Per row of C: min over cyclic shifts r of R (p x d) of max over phases and coordinates
    |C - roll(R, r)| / (1 + |roll(R, r)|).
    """
    p = R.shape[0]
    shifts = np.stack([np.roll(R, r, axis=0) for r in range(p)])  # p x p x d
    d = np.abs(C[:, None] - shifts[None]) / (1.0 + np.abs(shifts[None]))
    return d.reshape(len(C), p, -1).max(axis=2).min(axis=1)


def _canonical(cycle: np.ndarray) -> np.ndarray:
    """The cycle rotated to start at its phase of smallest first coordinate."""
    return np.roll(cycle, -int(np.argmin(cycle[:, 0])), axis=0)


def _nearest(A: np.ndarray, B: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """For each point of A (k x d), the max-norm distance to the nearest point of B.

    In units of ``scale``.
    """
    return (np.abs(A[:, None] - B[None]) / scale).max(axis=2).min(axis=1)


def _spacing(A: np.ndarray, scale: np.ndarray) -> float:
    """Median nearest-neighbour distance within A (each point to the nearest other one)."""
    D = (np.abs(A[:, None] - A[None]) / scale).max(axis=2)
    np.fill_diagonal(D, np.inf)
    return float(np.median(D.min(axis=1)))


def _same_cloud(A: np.ndarray, B: np.ndarray, scale: np.ndarray,
                factor: float = RECURRENCE_FACTOR) -> bool:
    """Whether two point clouds are one attractor, by recurrence.

    Each cloud's points lie among the other's within ``factor`` times the clouds' own
    spacing (medians, so a few transient-like points do not decide).
    """
    r = factor * max(_spacing(A, scale), _spacing(B, scale))
    return bool(np.median(_nearest(B, A, scale)) <= r and np.median(_nearest(A, B, scale)) <= r)


def identify_attractors(status: npt.ArrayLike, gait_class: npt.ArrayLike,
                        period: npt.ArrayLike, tails: npt.ArrayLike, *,
                        match_tol: float = MATCH_TOL) -> tuple[np.ndarray, list[Attractor]]:
    """Match every point's tail to an attractor: (label per point, the attractors).

    ``status``: each point's status value (``ok`` or a failure); ``gait_class``: the
    classifier's kind; ``period``: its period (ignored unless periodic); ``tails`` (n x W x
    d): the last W section states of each point, oldest first (W >= every period). Labels
    index the returned list, which is ordered: periodic attractors by period, then by
    their cycle (lexicographic in the section coordinates, from the phase of smallest
    first coordinate), aperiodic ones by basin size (largest first), then
    ``not_converged``, ``too_short`` and the failure statuses (the engine's own in
    ``Status`` order, then the model's by name).
    Names: ``period-p``, with a letter when several attractors of this call share a
    period (``period-2 a``, ``period-2 b``), ``aperiodic`` likewise, and the kind
    (``not_converged``, ``too_short``) or the status for the others. Names are local to
    one call: a grid that finds only one of two period-2 gaits names it ``period-2``, and
    the letters follow the gaits found; compare attractors of different maps by their
    cycles (``attractor_of``), not by name.
    """
    if not (isinstance(match_tol, (int, float)) and math.isfinite(match_tol) and match_tol > 0):
        raise ParameterError(f"match_tol: expected a finite number > 0, received {match_tol!r}")
    tails = np.asarray(tails, dtype=float)
    status = np.asarray(status, dtype=str)
    n = status.size
    if tails.ndim != 3 or tails.shape[0] != n:
        raise ParameterError(f"tails: expected shape ({n}, W, d), received {tails.shape}")
    kind = np.asarray(gait_class, dtype=str)
    per = np.asarray(period, dtype=np.int64)
    W = tails.shape[1]
    ok = status == Status.OK.value
    # (sort key, kind, period, status, members, cycle); the key's third entry only meets
    # keys of its own kind: the cycle (periodic), or (-size, first member)
    groups: list[tuple[tuple[int, int, tuple], str, int, str, np.ndarray, np.ndarray]] = []

    periodic = ok & (kind == "periodic")
    for p in sorted(set(per[periodic].tolist())):
        if p > W:
            raise ParameterError(f"tails: a period-{p} tail needs at least {p} steps, "
                                 f"received {W}")
        idx = np.flatnonzero(periodic & (per == p))
        C = tails[idx, W - p:]
        left = np.ones(idx.size, dtype=bool)
        while left.any():
            first = int(np.flatnonzero(left)[0])
            hit = left & (_cycle_distance(C, C[first]) <= match_tol)
            hit[first] = True
            cyc = _canonical(C[first])
            groups.append(((0, p, tuple(cyc.ravel().tolist())), "periodic", p, "ok", idx[hit],
                           cyc))
            left &= ~hit

    aper = np.flatnonzero(ok & (kind == "aperiodic"))
    if aper.size:
        scale = 1.0 + np.abs(tails[aper].reshape(-1, tails.shape[2]).mean(axis=0))
        reps: list[np.ndarray] = []
        members: list[list[int]] = []
        for pt in aper.tolist():
            for j, R in enumerate(reps):
                if _same_cloud(R, tails[pt], scale):
                    members[j].append(pt)
                    break
            else:
                reps.append(tails[pt])
                members.append([pt])
        for R, mem in zip(reps, members):
            groups.append(((1, 0, (-len(mem), mem[0])), "aperiodic", 0, "ok", np.array(mem),
                           R))

    d = tails.shape[2]
    for rank, k in enumerate(("not_converged", "too_short")):
        idx = np.flatnonzero(ok & (kind == k))
        if idx.size:
            groups.append(((2, rank, ()), k, 0, "ok", idx, np.empty((0, d))))
    codes = [s.value for s in Status]
    for st in set(status[~ok].tolist()):
        order = codes.index(st) if st in codes else len(codes)
        groups.append(((3, order, (st,)), "failed", 0, st, np.flatnonzero(status == st),
                       np.empty((0, d))))
    unknown = ok & ~np.isin(kind, ["periodic", "aperiodic", "not_converged", "too_short"])
    if unknown.any():
        raise ParameterError(f"gait_class: expected classifier kinds, received "
                             f"{sorted(set(kind[unknown].tolist()))}")

    groups.sort(key=lambda g: g[0])
    labels = np.full(n, -1, dtype=np.int16)
    out: list[Attractor] = []
    for i, (_, k, p, st, m, cyc) in enumerate(groups):
        labels[m] = i
        base = f"period-{p}" if k == "periodic" else k if k != "failed" else st
        out.append(Attractor(base, k, p, st, int(m.size), cyc))
    # letters where several attractors share a name
    for base in {a.name for a in out}:
        same = [i for i, a in enumerate(out) if a.name == base]
        if len(same) > 1:
            for j, i in enumerate(same):
                old = out[i]
                out[i] = Attractor(f"{base} {_letter(j)}", old.kind, old.period, old.status,
                                   old.count, old.cycle)
    return labels, out


def attractor_of(ds, sections: npt.ArrayLike, period: int | None,
                 match_tol: float | None = None) -> str | None:
    """The name of the periodic attractor of the basin map ``ds`` that a run's tail matches.

    The last ``period`` rows of ``sections`` (a run's post-impact section states, oldest
    first) are matched with the attractors' cycles as ``identify_attractors`` matches
    (``match_tol``: the map's); None if none.
    """
    if not period:
        return None
    tol = float(ds.attrs["match_tol"]) if match_tol is None else match_tol
    s = np.asarray(sections, dtype=float)
    if s.ndim != 2 or len(s) < period:
        return None
    cyc = s[-period:]
    for a in range(ds.sizes["attractor"]):
        if int(ds["attractor_period"].values[a]) == period:
            ref = ds["cycle"].values[a, :period]
            if _cycle_distance(cyc[None], ref)[0] <= tol:
                return str(ds["name"].values[a])
    return None


def _letter(j: int) -> str:
    s = ""
    j += 1
    while j:
        j, r = divmod(j - 1, 26)
        s = chr(97 + r) + s
    return s


def _confirm(params: Any, spec: ModelSpec, a: Attractor,
             match_tol: float) -> tuple[float, int, float]:
    """Newton shooting on P^p from the attractor's representative state.

    At the analysis tolerances. Returns (spectral radius = largest multiplier modulus,
    stable 1/0, the distance of the shot orbit from the tail's cycle, relative as in the
    matching). Stable -1 (and NaN radius) where Newton does not converge, converges to
    another minimal period, or lands on an orbit farther than ``match_tol`` from the tail's
    cycle (another orbit of the same period: its stability says nothing about this
    attractor).
    """
    from rimless.analysis.orbits import find_orbit
    from rimless.analysis.stepmap import StepMap

    orb = find_orbit(StepMap(params, spec, _shot_solver()), a.cycle[0], a.period)
    if not orb.converged or orb.orbit is None or orb.minimal_period != a.period:
        return math.nan, -1, math.nan
    dist = float(_cycle_distance(a.cycle[None], orb.orbit)[0])
    if not dist <= match_tol:
        return math.nan, -1, dist
    return orb.spectral_radius, int(orb.stable), dist


def _shot_solver() -> SolverOptions:
    """The integrator settings of the step map ``_confirm`` shoots with."""
    from rimless.analysis.stepmap import ANALYSIS_SOLVER

    return ANALYSIS_SOLVER


def _tails(ds, spec: ModelSpec) -> np.ndarray:
    """The section states of the last steps of every point (n x last x d), grid order."""
    dims = [d for d in ds["status"].dims]
    cols = [ds[f"{c}_plus"].transpose(*dims, "last").values for c in spec.section_names]
    n = int(np.prod([ds.sizes[d] for d in dims]))
    return np.stack(cols, axis=-1).reshape(n, ds.sizes["last"], len(cols))


def _classes(ds) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    codes = json.loads(ds.attrs["status_codes"])
    st = np.asarray(codes)[ds["status"].values.ravel()]
    st = np.where(ds["done"].values.ravel() == 1, st, "not_done")
    return st, ds["gait_class"].values.ravel().astype(str), ds["period"].values.ravel()


def _spec_of(params: Any, model: Any) -> ModelSpec:
    """The model of ``params`` (or ``model``), and params of its type."""
    spec = resolve(model if model is not None else params)
    if not isinstance(params, spec.params_type):
        raise ParameterError(f"params: expected {spec.params_type.__name__} (the model "
                             f"{spec.name!r}), received {type(params).__name__}")
    return spec


def _settings(spec, t_end, solver, period, n_last):
    for name, v, want in (("solver", solver, SolverOptions), ("period", period, PeriodOptions)):
        if v is not None and not isinstance(v, want):
            raise ParameterError(f"{name}: expected a {want.__name__} or None, received "
                                 f"{type(v).__name__}")
    t_end, period = model_durations(spec, t_end, period)
    n_last = period.steps_needed if n_last is None else n_last
    if isinstance(n_last, bool) or not isinstance(n_last, int) or n_last < period.p_max:
        raise ParameterError(f"n_last: expected an integer >= p_max = {period.p_max} (a "
                             f"cycle of every period is matched), received {n_last!r}")
    return t_end, solver or SolverOptions(), period, n_last


def basins(params: Any, grid: Mapping[str, Any], *, model: Any = None,
           t_end: float | None = None,
           solver: SolverOptions | None = None, period: PeriodOptions | None = None,
           n_last: int | None = None, match_tol: float = MATCH_TOL, confirm: bool = True,
           store: Any = None, backend: str = "local", scheduler: str | None = None,
           dask_workers: int | None = None, workers: int | None = None,
           chunk_points: int = 256, progress: bool = False):
    """The basin map of ``params`` on the initial-state ``grid``.

    Every grid point is simulated for ``t_end`` from its initial state and classified (the
    batch extends a still-contracting tail once), on the sweep engine, its tail of
    ``n_last`` steps matched by ``identify_attractors``. With ``confirm`` every periodic
    attractor is shot by Newton from its representative state at the analysis tolerances
    (its largest multiplier modulus and stability).

    Parameters
    ----------
    params : params
        One parameter point of any model.
    grid : mapping
        ``{name: values or value}`` (``basin_grid``): one or two section coordinates with
        several values, or ``initial_rate`` alone.
    model : str or ModelSpec, optional
        A name or ModelSpec; default the params' model.
    t_end : float, optional
        The simulated time per point (default the model's ``ModelSpec.t_end``).
    solver : SolverOptions, optional
        The integrator settings.
    period : PeriodOptions, optional
        The classification (default the model's ``transient`` and ``max_extension``).
    n_last : int, optional
        The tail's steps (default the classifier's window).
    match_tol : float
        How close two tails' cycles must be to be one attractor.
    confirm : bool
        Shoot every periodic attractor.
    store : str or path, optional
        A Zarr store for the points (a second call with the same arguments resumes it).
    backend : {"local", "dask"}
        ``local``: numba threads (``workers``); ``dask``: the ``scheduler`` or a local
        cluster of ``dask_workers`` processes.
    scheduler, dask_workers, workers, chunk_points, progress
        As for ``run_sweep``.

    Returns
    -------
    xarray.Dataset
        Over the grid dimensions ``label`` (attractor index), ``status``, ``period``; over
        ``attractor``: ``name``, ``kind``, ``attractor_period`` (0: none),
        ``attractor_status``, ``count``, ``fraction`` (of all grid points), ``fraction_se``
        (the binomial standard error sqrt(f (1 - f) / N), as if the points were independent
        draws), ``state`` (attractor x coord: a representative section state, NaN where
        none), ``cycle`` (attractor x phase x coord, NaN-padded), ``spectral_radius`` (the
        shot orbit's largest multiplier modulus), ``stable`` (1, 0; -1 where not shot or
        Newton did not return to it: ``_confirm``), ``shot_distance``; attrs: the params,
        model, fixed coordinates and settings (``shot_solver``: the shooting's integrator
        settings, JSON).
    """
    import xarray as xr

    spec = _spec_of(params, model)
    check_match_tol(match_tol)
    flag("confirm", confirm)
    bg = basin_grid(grid, spec)
    t_end, solver, period, n_last = _settings(spec, t_end, solver, period, n_last)
    sw = run_sweep(
        {}, base=params, model=spec, t_end=t_end, n_last=n_last, solver=solver,
        period=period, store=store, backend=backend, scheduler=scheduler,
        dask_workers=dask_workers, chunk_points=chunk_points, workers=workers,
        progress=progress, initial=bg)
    # after the sweep's bar: reading the tails, matching them into attractors and
    # confirming each periodic one by shooting (seconds each), on a bar of their own
    post = tqdm(total=2, desc="basins: attractors", unit="step", disable=not progress,
                leave=False)
    with ticking(post):
        st, kind, per = _classes(sw)
        tails = _tails(sw, spec)
        post.update(1)
        labels, atts = identify_attractors(st, kind, per, tails, match_tol=match_tol)
        post.update(1)
        post.total = 2 + sum(confirm and a.kind == "periodic" for a in atts)
        post.refresh()
        shot = []
        for a in atts:
            if confirm and a.kind == "periodic":
                shot.append(_confirm(params, spec, a, match_tol))
                post.update(1)
            else:
                shot.append((math.nan, -1, math.nan))
    post.close()
    dims = list(bg.dims)
    shape = tuple(len(v) for v in bg.dims.values())
    N = labels.size
    d = len(spec.section_names)
    P = max([len(a.cycle) for a in atts if a.kind == "periodic"] + [1])
    cyc = np.full((len(atts), P, d), np.nan)
    for i, a in enumerate(atts):
        if a.kind == "periodic":
            cyc[i, :a.period] = a.cycle
    frac = np.array([a.count / N for a in atts])
    ds = xr.Dataset(
        {"label": (dims, labels.reshape(shape)),
         "status": (dims, st.reshape(shape)),
         "period": (dims, np.asarray(per, np.int16).reshape(shape)),
         "name": ("attractor", [a.name for a in atts]),
         "kind": ("attractor", [a.kind for a in atts]),
         "attractor_period": ("attractor", np.array([a.period for a in atts], np.int16)),
         "attractor_status": ("attractor", [a.status for a in atts]),
         "count": ("attractor", np.array([a.count for a in atts], np.int64)),
         "fraction": ("attractor", frac),
         "fraction_se": ("attractor", np.sqrt(frac * (1 - frac) / N)),
         "state": (("attractor", "coord"), np.array([a.state for a in atts]).reshape(-1, d)),
         "cycle": (("attractor", "phase", "coord"), cyc),
         "spectral_radius": ("attractor", np.array([s[0] for s in shot])),
         "stable": ("attractor", np.array([s[1] for s in shot], np.int8)),
         "shot_distance": ("attractor", np.array([s[2] for s in shot]))},
        coords={**{k: np.asarray(v) for k, v in bg.dims.items()},
                "attractor": np.arange(len(atts)), "coord": list(spec.section_names),
                "phase": np.arange(P)})
    ds.attrs.update({
        "model": spec.name, "params": json.dumps(params.to_dict(), default=str),
        "fixed": json.dumps(bg.fixed), "grid_kind": bg.kind, "t_end": float(t_end),
        "transient": period.transient, "p_max": period.p_max, "n_last": n_last,
        "match_tol": float(match_tol), "recurrence_factor": RECURRENCE_FACTOR,
        "blocks_computed": int(sw.attrs.get("blocks_computed", 0)),
        "label_note": "label indexes attractor; fraction = count / grid points",
        "shot": int(bool(confirm)), "settled": 0,
        "solver": json.dumps(asdict(solver)), "period_options": json.dumps(asdict(period)),
        "shot_solver": json.dumps(asdict(_shot_solver()))})
    return ds


def _confirmed(ds) -> np.ndarray:
    """Attractors that are walking gaits Newton confirmed (stable, minimal period)."""
    return (ds["kind"].values == "periodic") & (ds["stable"].values == 1)


def settle(ds, params: Any, t_end: float = 200.0, *, model: Any = None,
           solver: SolverOptions | None = None, workers: int | None = None):
    """The basin map ``ds`` after running its points in unconfirmed classes longer.

    ``ds``: a map of ``basins`` with ``confirm``. Every point whose class is not a walking
    gait Newton confirmed (aperiodic, not converged, too short, or a periodic class whose
    shot failed: near basin boundaries these are mostly long transients) is simulated again
    from its start for ``t_end`` [s] (``simulate_batch``, all cores; the map's solver and
    classifier settings unless ``solver`` is given) and moved to the confirmed attractor of
    the map its tail then matches (``attractor_of``), else left where it was (a tail that
    settles on an attractor the map has not found stays too). Failures are final and not
    rerun. Returns a new dataset: labels, counts and fractions updated, classes left empty
    dropped, ``settled`` (per point: moved by the long run) and the attrs ``settled`` (how
    many) and ``settle_t_end``.
    """
    from rimless.analysis.confirmed import simulate_batch

    if not int(ds.attrs.get("shot", 0)):
        raise ParameterError("ds: expected a basin map whose attractors were shot "
                             "(basins(..., confirm=True)), received one made with "
                             "confirm=False")
    spec = _spec_of(params, model)
    if json.loads(ds.attrs["params"]) != json.loads(json.dumps(params.to_dict(),
                                                               default=str)):
        raise ParameterError(f"params: expected the parameters the basin map was made with "
                             f"({ds.attrs['params']}), received "
                             f"{json.dumps(params.to_dict(), default=str)}")
    conf = _confirmed(ds)
    kind = ds["kind"].values
    dims = list(ds["label"].dims)
    lab = ds["label"].values.ravel().copy()
    redo = np.flatnonzero(~conf[lab] & (kind[lab] != "failed"))
    moved = np.zeros(lab.size, dtype=bool)
    if redo.size:
        bg = BasinGrid({d: tuple(ds[d].values.tolist()) for d in dims},
                       json.loads(ds.attrs["fixed"]))
        sub = np.unravel_index(redo, ds["label"].shape)
        coords = {d: ds[d].values[j] for d, j in zip(dims, sub)}
        y0 = bg.states(spec, [params] * redo.size, coords)
        period = PeriodOptions(**json.loads(ds.attrs["period_options"]))
        solver = SolverOptions(**json.loads(ds.attrs["solver"])) if solver is None else solver
        p_max = period.p_max
        res = simulate_batch([params] * redo.size, t_end, model=spec, solver=solver,
                             period=period, n_last=p_max, y0=y0, workers=workers)
        tails = res.fields_of(spec.last_fields[:len(spec.section)])  # points x p_max x d
        index = {str(n): a for a, n in enumerate(ds["name"].values)}
        for r, pt in enumerate(redo):
            row = res.summary.iloc[r]
            if row["status"] != Status.OK.value or row["gait_class"] != "periodic":
                continue
            per = int(row["period"])
            hit = attractor_of(ds, tails[r], per)
            if hit is not None and conf[index[hit]]:
                lab[pt] = index[hit]
                moved[pt] = True
    keep = np.flatnonzero(np.bincount(lab, minlength=ds.sizes["attractor"]) > 0)
    new = np.full(ds.sizes["attractor"], -1, dtype=np.int16)
    new[keep] = np.arange(keep.size)
    out = ds.isel(attractor=keep).assign_coords(attractor=np.arange(keep.size))
    count = np.bincount(new[lab], minlength=keep.size)
    frac = count / lab.size
    shape = ds["label"].shape
    out["label"] = (dims, new[lab].reshape(shape))
    out["settled"] = (dims, moved.reshape(shape))
    out["count"] = ("attractor", count.astype(np.int64))
    out["fraction"] = ("attractor", frac)
    out["fraction_se"] = ("attractor", np.sqrt(frac * (1 - frac) / lab.size))
    out.attrs.update({"settled": int(moved.sum()), "settle_t_end": float(t_end),
                      "rerun": int(redo.size)})
    return out


def basin_fractions(params: Any, param: str, values: Sequence[float], grid: Mapping[str, Any],
                    *, model: Any = None, t_end: float | None = None,
                    solver: SolverOptions | None = None, period: PeriodOptions | None = None,
                    n_last: int | None = None, match_tol: float = MATCH_TOL, store: Any = None,
                    backend: str = "local", scheduler: str | None = None,
                    dask_workers: int | None = None, workers: int | None = None,
                    chunk_points: int = 256, progress: bool = False):
    """Basin fractions against one parameter, on the same initial-state grid at every value.

    One sweep (parameter x grid; resumable like ``basins``). The attractors are identified at
    each value separately and counted by class: ``period-p``, ``aperiodic``,
    ``not_converged``, ``too_short`` and each failure status.

    Parameters
    ----------
    params : params
        The other parameters, of any model.
    param : str
        The field that varies (e.g. slope or c).
    values : sequence of float
        Its values.
    grid : mapping
        The initial-state grid, as for ``basins``.
    model, t_end, solver, period, n_last, match_tol, store, backend, scheduler
        As for ``basins``.
    dask_workers, workers, chunk_points, progress
        As for ``basins``.

    Returns
    -------
    xarray.Dataset
        Over (``param``, ``class``): ``fraction`` (of the grid's points), ``count``, and
        ``attractors`` (distinct attractors of the class at that value: 2 where two period-2
        gaits coexist).
    """
    import xarray as xr

    spec = _spec_of(params, model)
    check_match_tol(match_tol)
    if not isinstance(param, str) or param not in spec.params_type.field_names():
        raise ParameterError(f"param: expected a parameter among "
                             f"{', '.join(spec.params_type.field_names())}, received {param!r}")
    vals = list(_values(param, values))
    if len(vals) < 2:
        raise ParameterError(f"values: expected at least two values of {param}, received "
                             f"{values!r:.80}")
    bg = basin_grid(grid, spec)
    t_end, solver, period, n_last = _settings(spec, t_end, solver, period, n_last)
    sw = run_sweep(
        {param: vals}, base=params, model=spec, t_end=t_end, n_last=n_last, solver=solver,
        period=period, store=store, backend=backend, scheduler=scheduler,
        dask_workers=dask_workers, chunk_points=chunk_points, workers=workers,
        progress=progress, initial=bg)
    per_value = []
    for v in sw[param].values:
        sl = sw.sel({param: v})
        st, kind, per = _classes(sl)
        _, atts = identify_attractors(st, kind, per, _tails(sl, spec), match_tol=match_tol)
        per_value.append(atts)
    def cls(a: Attractor) -> str:
        return (f"period-{a.period}" if a.kind == "periodic" else a.status if a.kind == "failed"
                else a.kind)

    classes: list[str] = []
    for atts in per_value:
        for a in atts:
            if cls(a) not in classes:
                classes.append(cls(a))
    codes = [st.value for st in Status]

    def rank(c: str) -> tuple[int, int, str]:  # the order of identify_attractors' table
        if c.startswith("period-"):
            return 0, int(c.split("-", 1)[1]), ""
        if c in ("aperiodic", "not_converged", "too_short"):
            return 1, ("aperiodic", "not_converged", "too_short").index(c), ""
        return 2, codes.index(c) if c in codes else len(codes), c

    classes.sort(key=rank)
    N = math.prod(len(v) for v in bg.dims.values())
    count = np.zeros((len(vals), len(classes)), np.int64)
    n_att = np.zeros((len(vals), len(classes)), np.int64)
    for i, atts in enumerate(per_value):
        for a in atts:
            j = classes.index(cls(a))
            count[i, j] += a.count
            n_att[i, j] += 1
    ds = xr.Dataset({"fraction": ((param, "class"), count / N),
                     "count": ((param, "class"), count),
                     "attractors": ((param, "class"), n_att)},
                    coords={param: np.asarray(sw[param].values), "class": classes})
    ds.attrs.update({"model": spec.name, "params": json.dumps(params.to_dict(), default=str),
                     "grid": json.dumps(bg.key()), "points_per_value": N,
                     "t_end": float(t_end), "match_tol": float(match_tol),
                     "blocks_computed": int(sw.attrs.get("blocks_computed", 0))})
    return ds
