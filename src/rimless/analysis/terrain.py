"""Rough terrain: segment ground, walkers stepped one step at a time, MFPT and GSN.

Segment terrain (docs/model.md, "Segment terrain"): the ground between footholds n and
n + 1 is a straight segment whose slope gamma_{n+1} is drawn i.i.d. from N(slope, sd^2)
(``SegmentTerrain``, seeded and reproducible). A walker's post-impact section point s_n is
relative to the segment of its last heel strike (slope gamma_n); the next step runs on the
segment of slope gamma_{n+1}: the model's ``TerrainSpec.retilt`` re-expresses the state
relative to it and the compiled engine takes one ordinary step of the model with its slope
set to gamma_{n+1} (``TerrainStepper``: many walkers as the rows of one parallel batch,
each with its own slope; the engine's step budget ``SolverOptions.max_steps = 1`` stops
each row after its heel strike, as ``StepMap`` does). With sd = 0 this is the model's step
map, bit for bit.

The mean first-passage time (MFPT, steps until failure; Byl and Tedrake, IJRR 2009) two
ways that check each other:

- ``mfpt_montecarlo``: many walkers on independent terrains from the flat-slope gait, each
  until it fails or reaches the cap; the estimate is the failure rate's maximum likelihood
  for a constant hazard, MFPT = (steps walked by all) / (failures), with its standard error
  MFPT / sqrt(failures) (the exact mean and its standard error of the mean when every walker
  failed).
- ``mfpt_markov``: the walk is a Markov chain on x_n = (s_n, gamma_n). A tensor mesh over a
  box of it (the section's box from a pilot Monte Carlo run, gamma within slope +- 4 sd), a
  transition matrix from one step of every mesh point on each of ``samples`` terrain
  slopes (the midpoint quantiles of N(slope, sd^2)), the next point's probability shared
  among the mesh nodes by multilinear interpolation (a point outside the box is put on its
  face), failure the absorbing state. The largest eigenvalue lambda_2 of the chain within
  the walking states (the absorbing state's own is lambda_1 = 1) gives MFPT = 1 / (1 -
  lambda_2), its left eigenvector the quasi-stationary distribution.

The gait sensitivity norm (GSN; Hobbelen and Wisse, IEEE T-RO 2007): the H2 norm of the
walk linearised at the flat-slope gait, from the terrain disturbance e_{n+1} = gamma_{n+1} -
slope (white, unit variance) to the gait indicators (step period, step length), ``gsn``.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.params import ParameterError, finite_real
from rimless.hybrid.spec import ModelSpec, TerrainSpec, resolve

__all__ = ["NoGait", "SegmentTerrain", "TerrainStepper", "TerrainWalk", "MFPT", "GSN", "gsn",
           "walk", "mfpt", "mfpt_montecarlo", "mfpt_markov", "flat_gait", "flat_step_length",
           "MFPT_METHODS",
           "INDICATORS", "TERRAIN_SOLVER"]

MFPT_METHODS = ("montecarlo", "markov")
# The gait indicators of the GSN and of the walks' records: the step's duration and the
# distance its hub travelled (the model's step_length, along its segment).
INDICATORS = ("step_period", "step_length")
# The terrain walks' integrator: the simulations' defaults (rtol = atol = 1e-6, max_step
# 1 ms). A walk's failures are decided by O(sd) slopes; 1e-6 moves a failure only for a
# walker within 1e-6 of the failure boundary (the closed-form test measures it).
TERRAIN_SOLVER = SolverOptions()
# Rows per parallel launch of one step (bounds the batch's scratch memory).
_CHUNK = 4096
# Walkers per (seed, step, group) draw of a terrain's slopes (SegmentTerrain.slopes).
_GROUP = 1024


class NoGait(ParameterError):
    """No flat-slope period-1 gait to start the walkers from (a MFPT map records it)."""


def _terrain_spec(spec: ModelSpec) -> TerrainSpec:
    if spec.terrain is None:
        raise ParameterError(f"model: expected a model that declares how it walks on segment "
                             f"terrain (ModelSpec.terrain), received {spec.name!r}")
    return spec.terrain


@functools.lru_cache(maxsize=256)
def _normal_group(seed: int, step: int, group: int, stream: int = 0) -> np.ndarray:
    """Standard normal draws of terrain step ``step`` for the walkers of ``group``.

    ``_GROUP`` of them, walker i's at i % _GROUP of group i // _GROUP, from
    ``default_rng([seed, step, group])`` for the slopes (``stream`` 0) and
    ``default_rng([seed, step, group, 1])`` for the foothold heights (``stream`` 1,
    independent of the slopes): a walker's terrain depends on the seed and its index
    only (not on how many walk, nor how they are split among tasks), and memory stays
    bounded for any number of walkers.
    """
    key = [int(seed), int(step), int(group)] + ([int(stream)] if stream else [])
    out = np.random.default_rng(key).standard_normal(_GROUP)
    out.setflags(write=False)
    return out


def _draws(seed: int, step: int, walkers: np.ndarray, stream: int) -> np.ndarray:
    z = np.empty(walkers.shape)
    groups = walkers // _GROUP
    for g in np.unique(groups):
        sel = groups == g
        z[sel] = _normal_group(seed, step, int(g), stream)[walkers[sel] % _GROUP]
    return z


@dataclass(frozen=True)
class SegmentTerrain:
    """Segment terrain: the slope gamma_n of the ground before foothold n.

    gamma_n = slope + sd z_n + atan((h_{n-1} - h_n) / spacing) (docs/model.md, "Segment
    terrain" and "Foothold heights"): z_n i.i.d. N(0, 1), and the footholds' heights h_n
    [length unit] above the nominal slope line (perpendicular to it) i.i.d. N(0,
    height_sd^2) for n >= 1, h_0 = 0 (the walker starts on the line); the ground between
    footholds n - 1 and n is the straight segment from one height to the other,
    ``spacing`` apart along the line.

    Parameters
    ----------
    slope : float
        The mean slope [rad] (the walker starts on it: gamma_0 = slope).
    sd : float
        The standard deviation of the segments' own slopes [rad], >= 0 (0 and height_sd
        0: the model's slope).
    seed : int
        The terrain's seed: walker i's z_n is entry i % 1024 of the normals of
        ``numpy.random.default_rng([seed, n, i // 1024])``, its h_n / height_sd that of
        ``default_rng([seed, n, i // 1024, 1])``, reproducible.
    height_sd : float
        The standard deviation of the footholds' heights [length unit], >= 0.
    spacing : float
        The footholds' distance along the slope line [length unit], > 0 (needed when
        ``height_sd`` > 0; ``flat_step_length`` is the walker's own).
    """

    slope: float
    sd: float
    seed: int = 0
    height_sd: float = 0.0
    spacing: float = math.nan

    def __post_init__(self) -> None:
        finite_real("slope", self.slope, "a finite slope [rad]")
        finite_real("sd", self.sd, "a finite number >= 0 [rad]")
        if not self.sd >= 0:
            raise ParameterError(f"slope_sd: expected a number >= 0 [rad], received {self.sd!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) \
                or self.seed < 0:
            raise ParameterError(f"seed: expected an integer >= 0, received {self.seed!r}")
        _check_sd(self.height_sd, "height_sd")
        if self.height_sd > 0 and not (isinstance(self.spacing, (int, float))
                                       and math.isfinite(self.spacing) and self.spacing > 0):
            raise ParameterError(f"spacing: expected a finite number > 0 [length unit] "
                                 f"with height_sd > 0, received {self.spacing!r}")

    def heights(self, step: int, walkers: np.ndarray) -> np.ndarray:
        """h_step [length unit], foothold ``step``'s height above the slope line."""
        walkers = np.asarray(walkers, dtype=np.int64).reshape(-1)
        if step < 1 or self.height_sd == 0:
            return np.zeros(walkers.shape)
        return self.height_sd * _draws(int(self.seed), int(step), walkers, 1)

    def slopes(self, step: int, walkers: np.ndarray) -> np.ndarray:
        """gamma_step [rad] of the segment before foothold ``step`` (>= 1) for each walker.

        gamma = slope + sd z + atan((h_{step-1} - h_step) / spacing): with sd = 0 and
        height_sd = 0 exactly ``slope`` (with height_sd = 0 the atan term is not added).
        """
        walkers = np.asarray(walkers, dtype=np.int64).reshape(-1)
        if step < 1:
            return np.full(walkers.shape, float(self.slope))
        g = self.slope + self.sd * _draws(int(self.seed), int(step), walkers, 0)
        if self.height_sd > 0:
            rise = self.heights(step, walkers) - self.heights(step - 1, walkers)
            g = g + np.arctan(-rise / self.spacing)
        return g


@dataclass(frozen=True)
class StepBatch:
    """One step of m walkers: the sections after it, and how it ended.

    Attributes: ``section`` (m x dim, relative to the new segment), ``ok`` (the step ended
    at a heel strike), ``status`` (the outcome's name per row: ``ok``, the engine's or the
    model's failure), ``step_period`` [time unit], ``step_length`` [length unit].
    """

    section: np.ndarray
    ok: np.ndarray
    status: list[str]
    step_period: np.ndarray
    step_length: np.ndarray


class TerrainStepper:
    """One step of many walkers on segment terrain, on the model's compiled batch engine.

    Parameters
    ----------
    params : params
        The model's parameters (their slope field is replaced per row by the segment's).
    model : ModelSpec or str, optional
        The model, when ``params`` do not name it.
    solver : SolverOptions, optional
        The integrator (default ``TERRAIN_SOLVER``).
    workers : int, optional
        numba threads for the batch (default: all).
    """

    def __init__(self, params: Any = None, model: Any = None,
                 solver: SolverOptions | None = None, workers: int | None = None):
        self.spec = resolve(model if model is not None else params)
        self.terrain = _terrain_spec(self.spec)
        self.params = self.spec.params_type() if params is None else params
        if not isinstance(self.params, self.spec.params_type):
            raise ParameterError(f"params: expected {self.spec.params_type.__name__} (the "
                                 f"model {self.spec.name!r}), received "
                                 f"{type(self.params).__name__}")
        # the model's max_step where the options leave it to the model (as StepMap does)
        self.solver = (TERRAIN_SOLVER if solver is None else solver).for_model(self.spec)
        self.workers = workers
        self.dim = len(self.spec.section)
        self.slope = float(getattr(self.params, self.terrain.slope))
        self._slot = self._slope_slot()

    def _slope_slot(self) -> int | None:
        """The runtime vector's slot that is the slope and the only one it changes, or None.

        With a slot, a row's vector is the base vector with that slot set; without, each
        row's vector comes from its own params.
        """
        name = self.terrain.slope
        if name not in self.spec.parameters:
            return None
        i = self.spec.parameters.index(name)
        v0 = self.params.vector()
        for g in (self.slope + 0.0123, self.slope - 0.0456):
            v = self.params.replace(**{name: g}).vector()
            d = np.flatnonzero(v != v0)
            if v[i] != g or not set(d.tolist()) <= {i}:
                return None
        return i

    def vectors(self, slopes: np.ndarray) -> np.ndarray:
        """The runtime parameter vectors of the rows, each with its segment's slope."""
        slopes = np.asarray(slopes, dtype=float)
        if self._slot is not None:
            PP = np.tile(self.params.vector(), (len(slopes), 1))
            PP[:, self._slot] = slopes
            return PP
        name = self.terrain.slope
        return np.array([self.params.replace(**{name: float(g)}).vector()
                         for g in slopes]).reshape(len(slopes), -1)

    def states(self, sections: np.ndarray, old: np.ndarray, new: np.ndarray) -> np.ndarray:
        """The re-tilted start states (``TerrainSpec.retilt``), m x N_STATE."""
        m = len(sections)
        y = self.terrain.retilt(self.params, np.asarray(sections, dtype=float).reshape(m, -1),
                                np.broadcast_to(np.asarray(old, dtype=float), (m,)),
                                np.broadcast_to(np.asarray(new, dtype=float), (m,)))
        return np.ascontiguousarray(y, dtype=float).reshape(m, len(self.spec.state_names))

    def step(self, sections: np.ndarray, old: np.ndarray, new: np.ndarray) -> StepBatch:
        """One step of every row.

        From the section point ``sections[i]`` (relative to the slope ``old[i]``) on the
        segment of slope ``new[i]``.
        """
        from rimless.hybrid import compiled
        from rimless.hybrid.batch import numba_threads
        from rimless.hybrid.fast import pack_solver

        sections = np.asarray(sections, dtype=float).reshape(-1, self.dim)
        m = len(sections)
        new = np.broadcast_to(np.asarray(new, dtype=float), (m,))
        eng = compiled.engine(self.spec, self.solver.method)  # the options' method's engine
        Y0 = self.states(sections, old, new)
        PP = self.vectors(new)
        # one heel strike within one max_step_time, the transient past it (never extended)
        bound = self.solver.max_step_time
        S = pack_solver(dataclasses.replace(self.solver, max_steps=1),
                        PeriodOptions(transient=bound), bound, None)
        scal = np.full((m, eng.NSC), np.nan)
        last = np.full((m, 1, eng.NLF), np.nan)
        with numba_threads(self.workers):
            for a in range(0, m, _CHUNK):
                b = min(a + _CHUNK, m)
                eng.run_batch(PP[a:b], S, Y0[a:b], np.zeros(b - a, dtype=np.int64), 1,
                              scal[a:b], last[a:b])
        code = scal[:, eng.SC_STATUS].astype(np.int64)
        n = scal[:, eng.SC_N]
        ok = (code == 0) & (n == 1)
        status = [str(self.spec.status_of(c)) if (c != 0 or k == 1) else "no_impact"
                  for c, k in zip(code, n, strict=True)]
        period = last[:, 0, eng.LF_PERIOD]
        return StepBatch(last[:, 0, :self.dim].copy(), ok, status, period.copy(),
                         period * last[:, 0, eng.LF_SPEED])


def flat_gait(params: Any, model: Any = None) -> np.ndarray:
    """The section point of the period-1 gait on the flat slope, the walks' default start.

    Newton from the model's brute-force run; ``NoGait`` when there is no stable one.
    """
    from rimless.analysis.orbits import find_orbit
    from rimless.analysis.stepmap import StepMap

    sm = StepMap(params, model)
    try:
        s, _ = sm.guess()
        orbit = find_orbit(sm, s, 1)
    except Exception as exc:  # noqa: BLE001 - any failure means: no gait to start from
        raise NoGait(f"start: no period-1 gait at these parameters to start the "
                     f"walkers from ({exc}); pass start=") from None
    if not orbit.converged:
        raise NoGait(f"start: no period-1 gait at these parameters to start the "
                     f"walkers from ({orbit.reason}); pass start=")
    if not orbit.stable:
        raise NoGait(f"start: the period-1 gait at these parameters is unstable (spectral "
                     f"radius {orbit.spectral_radius:.4g}); pass start=")
    return np.asarray(orbit.fixed_point, dtype=float)


def flat_step_length(params: Any, model: Any = None, start: np.ndarray | None = None
                     ) -> float:
    """The step length [length unit] of the flat-slope period-1 gait.

    Its hub's travel per step along the slope (the footholds' spacing), from one step of
    ``start`` (the gait, ``flat_gait``, by default): the foothold-height terrain's default
    ``spacing``.
    """
    stepper = TerrainStepper(params, model)
    s0 = flat_gait(stepper.params, stepper.spec) if start is None else start
    g = np.array([stepper.slope])
    r = stepper.step(np.asarray(s0, dtype=float), g, g)
    if not r.ok[0]:
        raise NoGait(f"start: the flat-slope gait's step failed ({r.status[0]})")
    return float(r.step_length[0])


@dataclass(frozen=True)
class TerrainWalk:
    """Walkers on segment terrain until each fails or reaches the cap.

    Attributes
    ----------
    steps : ndarray of int
        Per walker, the steps it took: the index of the failing step (1-based, the step
        that failed counts) or ``max_steps`` for a walker that never failed.
    failed : ndarray of bool
        Whether the walker failed within ``max_steps``.
    status : list of str
        The failing step's outcome (``fell_back``, ...), ``ok`` for a survivor.
    sections : ndarray, optional
        The post-impact sections (walkers x max_steps x dim, NaN after a failure) when
        recorded.
    indicators : dict, optional
        ``step_period`` and ``step_length`` per walker and step (NaN after a failure), when
        recorded.
    wall_time : float
        Seconds of the walk.
    """

    steps: np.ndarray
    failed: np.ndarray
    status: list[str]
    max_steps: int
    sections: np.ndarray | None = None
    indicators: dict[str, np.ndarray] | None = None
    wall_time: float = 0.0


def walk(params: Any, terrain: SegmentTerrain, n_walkers: int, max_steps: int, *,
         model: Any = None, start: np.ndarray | None = None,
         solver: SolverOptions | None = None, workers: int | None = None,
         record: bool = False, progress: bool = False, first: int = 0) -> TerrainWalk:
    """Walk ``n_walkers`` walkers on segment terrain, for at most ``max_steps`` each.

    Walker i (the i-th row of the results) on the terrain of walker ``first + i``, from
    ``start`` (the flat-slope gait by default, relative to gamma_0 = ``terrain.slope``):
    walkers ``first`` .. ``first + n_walkers - 1`` of a larger walk, row for row as that
    walk's (each row's terrain and steps are its own).

    The model's slope parameter is the terrain's per step (``params``' own slope is not
    used). ``record``: keep every step's section and indicators (memory n x steps).
    """
    stepper = TerrainStepper(params, model, solver, workers)
    n = _positive_int("n_walkers", n_walkers)
    cap = _positive_int("max_steps", max_steps)
    if isinstance(first, bool) or not isinstance(first, (int, np.integer)) or first < 0:
        raise ParameterError(f"first: expected an integer >= 0, received {first!r}")
    base = params if params is not None else stepper.params
    if start is None:
        start = flat_gait(base.replace(**{stepper.terrain.slope: terrain.slope}), model)
    s = np.tile(np.asarray(start, dtype=float).reshape(1, stepper.dim), (n, 1))
    old = np.full(n, float(terrain.slope))
    alive = np.arange(n)
    steps = np.full(n, cap, dtype=np.int64)
    failed = np.zeros(n, dtype=bool)
    status = ["ok"] * n
    secs = np.full((n, cap, stepper.dim), np.nan) if record else None
    ind = {k: np.full((n, cap), np.nan) for k in INDICATORS} if record else None
    t0 = time.perf_counter()
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=cap, unit="step", desc="walking")
    try:
        for k in range(1, cap + 1):
            if alive.size == 0:
                break
            new = terrain.slopes(k, first + alive)
            r = stepper.step(s[alive], old[alive], new)
            if record:
                assert secs is not None and ind is not None
                secs[alive, k - 1] = np.where(r.ok[:, None], r.section, np.nan)
                ind["step_period"][alive, k - 1] = np.where(r.ok, r.step_period, np.nan)
                ind["step_length"][alive, k - 1] = np.where(r.ok, r.step_length, np.nan)
            bad = alive[~r.ok]
            steps[bad] = k
            failed[bad] = True
            for i, j in zip(bad, np.flatnonzero(~r.ok), strict=True):
                status[i] = r.status[j]
            good = alive[r.ok]
            s[good] = r.section[r.ok]
            old[good] = new[r.ok]
            alive = good
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return TerrainWalk(steps, failed, status, cap, secs, ind, time.perf_counter() - t0)


def _positive_int(name: str, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
        raise ParameterError(f"{name}: expected an integer >= 1, received {v!r}")
    return int(v)


@dataclass(frozen=True)
class MFPT:
    """A mean first-passage time on segment terrain.

    Attributes
    ----------
    mfpt : float
        Steps until failure (inf: no walker failed within the cap; ``lower_bound`` then).
    stderr : float
        Its standard error [steps] (Monte Carlo: sampling; Markov chain: the difference to
        the next coarser mesh, a measure of the discretisation's error).
    method : str
        "montecarlo" or "markov".
    model, slope, sd : str, float, float
        The model and the terrain (mean slope, sd [rad]).
    details : dict
        The method's sizes and by-products (walkers, failures, cap, seed; mesh, samples,
        lambda_2, the convergence table, the quasi-stationary distribution's summary).
    """

    mfpt: float
    stderr: float
    method: str
    model: str
    slope: float
    sd: float
    details: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (an infinite MFPT is None with ``reached_cap`` true)."""
        fin = math.isfinite(self.mfpt)
        return {"mfpt": self.mfpt if fin else None, "stderr": self.stderr if fin else None,
                "unit": "steps", "method": self.method, "model": self.model,
                "slope": self.slope, "slope_sd": self.sd, "reached_cap": not fin,
                **{k: v for k, v in self.details.items() if not k.startswith("_")}}

    def describe(self) -> str:
        """The result in a line."""
        if not math.isfinite(self.mfpt):
            return (f"MFPT > {self.details.get('lower_bound', float('nan')):.4g} steps "
                    f"({self.method}: no failure within the cap)")
        if not math.isfinite(self.stderr):
            return f"MFPT {self.mfpt:.4g} steps ({self.method}; one level: no error estimate)"
        return f"MFPT {self.mfpt:.4g} +- {self.stderr:.2g} steps ({self.method})"


def _check_sd(sd: Any, name: str = "slope_sd") -> float:
    unit = "[rad]" if name == "slope_sd" else "[length unit]"
    v = finite_real(name, sd, f"a finite number >= 0 {unit}")
    if v < 0:
        raise ParameterError(f"{name}: expected a number >= 0 {unit}, received {sd!r}")
    return v


def mfpt_montecarlo(params: Any, slope_sd: float, *, model: Any = None,
                    n_walkers: int = 1000, max_steps: int = 10_000, seed: int = 0,
                    height_sd: float = 0.0, spacing: float | None = None,
                    start: np.ndarray | None = None, solver: SolverOptions | None = None,
                    workers: int | None = None, backend: str = "local",
                    scheduler: str | None = None, dask_workers: int | None = None,
                    chunk_walkers: int = _GROUP, progress: bool = False) -> MFPT:
    """The MFPT by Monte Carlo: ``n_walkers`` walkers on independent terrains (seeded).

    The terrain's mean slope is the params' slope, its roughness the slopes' ``slope_sd``
    and the footholds' ``height_sd`` (``SegmentTerrain``; ``spacing`` by default the
    flat-slope gait's step length). Each walker walks until it fails or
    reaches ``max_steps``. With F failures among the walkers and W steps walked by all
    (a failing step counts), MFPT = W / F, the maximum-likelihood estimate for a constant
    failure rate per step (the metastable regime: a walker forgets its start within a few
    steps), standard error MFPT / sqrt(F). When every walker failed, the plain mean of the
    first-passage steps and its standard error std / sqrt(n). No failure at all: MFPT inf,
    ``lower_bound`` W / 3 (the 95 % one-sided bound of a rate with no event seen).

    ``backend``: "local" (numba threads, ``workers``) or "dask" (the ``scheduler`` at an
    address, or a local cluster of ``dask_workers`` processes; ``rimless.hybrid.cluster``):
    there the walkers are split into groups of ``chunk_walkers``, one task each. A
    walker's terrain depends on the seed and its index only, and its steps on nothing
    else, so the result is the local run's bit for bit (``details["_steps"]``: the steps
    per walker).
    """
    from rimless.hybrid.cluster import check_backend

    spec = resolve(model if model is not None else params)
    params = spec.params_type() if params is None else params
    tspec = _terrain_spec(spec)
    sd = _check_sd(slope_sd)
    n = _positive_int("n_walkers", n_walkers)
    cap = _positive_int("max_steps", max_steps)
    chunk = _positive_int("chunk_walkers", chunk_walkers)
    check_backend(backend, scheduler, dask_workers, workers)
    if scheduler is not None:  # the handshake, before any work
        from rimless.hybrid.scheduler import check_scheduler

        check_scheduler(scheduler)
    slope = float(getattr(params, tspec.slope))
    hsd = _check_sd(height_sd, "height_sd")
    if start is None:
        start = flat_gait(params.replace(**{tspec.slope: slope}), spec)
    if hsd > 0 and spacing is None:
        spacing = flat_step_length(params, spec)
    terrain = SegmentTerrain(slope, sd, seed, hsd, math.nan if spacing is None else spacing)
    if backend == "local":
        w = walk(params, terrain, n, cap, model=spec, start=start, solver=solver,
                 workers=workers, progress=progress)
        steps, failed, status, wall = w.steps, w.failed, w.status, w.wall_time
    else:
        steps, failed, status, wall = _walk_dask(params, terrain, n, cap, spec, start, solver,
                                                 scheduler, dask_workers, chunk, progress)
    f = int(failed.sum())
    total = float(steps.sum())
    details: dict[str, Any] = {"n_walkers": n, "max_steps": cap,
                               "n_failed": f, "steps_walked": int(total), "seed": int(seed),
                               "height_sd": hsd, "backend": backend,
                               "wall_time": wall, "failures": _count(status, failed),
                               "_steps": steps}
    if hsd > 0:
        details["spacing"] = terrain.spacing
    if f == len(steps):
        m = float(np.mean(steps))
        se = float(np.std(steps, ddof=1) / math.sqrt(len(steps))) if f > 1 else m
        details["estimator"] = "mean of the first-passage steps (every walker failed)"
    elif f > 0:
        m, se = total / f, total / f / math.sqrt(f)
        details["estimator"] = "steps walked / failures (censored at the cap)"
    else:
        m, se = math.inf, math.inf
        details["estimator"] = "no failure within the cap"
        details["lower_bound"] = total / 3.0
    return MFPT(m, se, "montecarlo", spec.name, slope, sd, details)


def _walk_group(params: Any, terrain: SegmentTerrain, first: int, n: int, cap: int,
                spec: ModelSpec, start: np.ndarray, solver: SolverOptions | None
                ) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """One Dask task: walkers ``first`` .. ``first + n - 1`` on one thread."""
    w = walk(params, terrain, n, cap, model=spec, start=start, solver=solver, workers=1,
             first=first)
    return w.steps, w.failed, w.status


def _walk_dask(params: Any, terrain: SegmentTerrain, n: int, cap: int, spec: ModelSpec,
               start: np.ndarray, solver: SolverOptions | None, scheduler: str | None,
               dask_workers: int | None, chunk: int, progress: bool
               ) -> tuple[np.ndarray, np.ndarray, list[str], float]:
    """The walk's (steps, failed, status, seconds) on Dask.

    Its groups of ``chunk`` walkers are the tasks, their results put back in the walkers'
    order.
    """
    from distributed import as_completed

    from rimless.hybrid.cluster import dask_client

    t0 = time.perf_counter()
    steps = np.zeros(n, dtype=np.int64)
    failed = np.zeros(n, dtype=bool)
    status = [""] * n
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=n, unit="walker", desc="walking (dask)")
    try:
        with dask_client(scheduler, dask_workers) as client:
            futs = {client.submit(_walk_group, params, terrain, a, min(chunk, n - a), cap,
                                  spec, start, solver, pure=False): a
                    for a in range(0, n, chunk)}
            for fut in as_completed(futs):
                a = futs[fut]
                st, fa, ss = fut.result()
                steps[a:a + len(st)], failed[a:a + len(st)] = st, fa
                status[a:a + len(st)] = ss
                if bar is not None:
                    bar.update(len(st))
    finally:
        if bar is not None:
            bar.close()
    return steps, failed, status, time.perf_counter() - t0


def _count(status: Sequence[str], failed: np.ndarray) -> dict[str, int]:
    out: dict[str, int] = {}
    for s, f in zip(status, failed, strict=True):
        if f:
            out[s] = out.get(s, 0) + 1
    return out


def _interp_weights(x: np.ndarray, grid: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                               np.ndarray]:
    """Linear interpolation on a uniform 1-D grid.

    (lower index, weight of the upper node, whether x was outside and put on the face),
    x clipped into the grid.
    """
    lo, hi = grid[0], grid[-1]
    out = (x < lo) | (x > hi)
    xc = np.clip(x, lo, hi)
    h = (hi - lo) / (len(grid) - 1)
    u = (xc - lo) / h
    i = np.minimum(np.floor(u).astype(np.int64), len(grid) - 2)
    return i, u - i, out


def _chain(stepper: TerrainStepper, grids: list[np.ndarray], samples: np.ndarray,
           slope: float, sd: float, halvings: int) -> tuple[Any, np.ndarray, float, int]:
    """The Markov chain of the terrain walk on a mesh.

    Returns the transition matrix among the walking mesh nodes (sparse; row i sums to 1 -
    the failure probability of node i), the failure probability per node, the share of
    the probability put on a face of the box, and the number of one-step simulations.

    The nodes: the section's ``grids`` times the slope samples (gamma_n takes the values
    of the samples, so the next point's gamma is a node: no interpolation in it). The
    next slope's distribution by quadrature on the uniform ``samples``: sample j
    carries the normal probability of its cell (between the midpoints to its neighbours,
    the outer cells to +- infinity). Where the outcome (walks / fails) changes between two
    neighbouring samples, the boundary is located by ``halvings`` bisections and the cell
    it falls in is split there exactly (its other part takes the neighbour's outcome and
    next point), so that the failure probability is not quantised by the samples.
    """
    from scipy import sparse
    from scipy.special import ndtr

    dim = stepper.dim
    grids = list(grids) + [samples]  # the section's grids, then gamma_n on the samples
    shape = tuple(len(g) for g in grids)
    nodes = np.stack(np.meshgrid(*grids, indexing="ij"), -1).reshape(-1, len(grids))
    M, q = len(nodes), len(samples)
    S = np.repeat(nodes[:, :dim], q, axis=0)
    old = np.repeat(nodes[:, dim], q)
    new = np.tile(samples, M)
    r = stepper.step(S, old, new)
    nsim = len(S)
    ok = r.ok.reshape(M, q)
    edges = np.concatenate(([-np.inf], 0.5 * (samples[1:] + samples[:-1]), [np.inf]))
    cdf = ndtr((edges - slope) / sd)
    mass = np.tile(np.diff(cdf), (M, 1))            # (M, q): each sample's own cell
    # mass moved to the neighbour's outcome: (node, from-sample, to-sample, mass)
    bi, bj = np.nonzero(ok[:, 1:] != ok[:, :-1])     # boundary between samples j, j + 1
    if bi.size:
        lo_g, hi_g = samples[bj].copy(), samples[bj + 1].copy()
        ok_lo = ok[bi, bj]
        for _ in range(halvings):
            mid = 0.5 * (lo_g + hi_g)
            rm = stepper.step(nodes[bi, :dim], nodes[bi, dim], mid)
            nsim += len(mid)
            same = rm.ok == ok_lo  # the midpoint's outcome is the lower sample's
            lo_g = np.where(same, mid, lo_g)
            hi_g = np.where(same, hi_g, mid)
        tb = 0.5 * (lo_g + hi_g)
        cb = ndtr((tb - slope) / sd)
        left = tb <= edges[bj + 1]   # the boundary splits cell j, else cell j + 1
        d = np.where(left, cdf[bj + 1] - cb, cb - cdf[bj + 1])
        src_s = np.where(left, bj, bj + 1)
        dst_s = np.where(left, bj + 1, bj)
        np.subtract.at(mass, (bi, src_s), d)
        extra = (bi, dst_s, d)
    else:
        extra = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0))
    # every (node, sample, mass) whose outcome is the sample's own (walks: its next point)
    ni = np.concatenate((np.repeat(np.arange(M), q), extra[0]))
    sj = np.concatenate((np.tile(np.arange(q), M), extra[1]))
    w = np.concatenate((mass.ravel(), extra[2]))
    good = ok[ni, sj]
    p_fail = np.bincount(ni[~good], weights=w[~good], minlength=M)
    ni, sj, w = ni[good], sj[good], w[good]
    flat_row = ni * q + sj
    x = r.section[flat_row]
    # multilinear weights over the 2^dim corners of the section cell of each next point;
    # its gamma is the sample's own, a node of the mesh
    idx, frac, outside = zip(*(_interp_weights(x[:, j], grids[j]) for j in range(dim)),
                             strict=True)
    clipped = np.any(np.column_stack(outside), axis=1) if len(x) else np.zeros(0, bool)
    rows, cols, vals = [], [], []
    strides = np.cumprod((1,) + shape[::-1])[:-1][::-1]
    for corner in range(2 ** dim):
        flat = sj * strides[dim]
        wgt = w.copy()
        for j in range(dim):
            bj_ = (corner >> j) & 1
            flat = flat + (idx[j] + bj_) * strides[j]
            wgt *= frac[j] if bj_ else 1.0 - frac[j]
        rows.append(ni)
        cols.append(flat)
        vals.append(wgt)
    T = sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(M, M))
    share = float(w[clipped].sum() / M)
    return T, p_fail, share, nsim


def _eigen(T: Any) -> tuple[float, np.ndarray]:
    """lambda_2 and the quasi-stationary distribution of the sub-stochastic T.

    Its largest eigenvalue and left eigenvector (>= 0, summing to 1).
    """
    from scipy.sparse.linalg import eigs

    M = T.shape[0]
    if M <= 1500:
        w, v = np.linalg.eig(T.toarray().T)
    else:
        w, v = eigs(T.T.tocsc(), k=4, which="LM")
    k = int(np.argmax(w.real))
    lam = float(w[k].real)
    qsd = np.abs(v[:, k].real)
    return lam, qsd / qsd.sum()


def _section_box(params: Any, spec: ModelSpec, sd: float, start: np.ndarray | None,
                 solver: SolverOptions | None, workers: int | None, seed: int
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The box of the section the walk visits.

    A pilot Monte Carlo run (64 walkers, 200 steps, seed + 1), its range widened by a
    quarter on each side.
    """
    tspec = _terrain_spec(spec)
    w = walk(params, SegmentTerrain(float(getattr(params, tspec.slope)), sd, seed + 1), 64,
             200, model=spec, start=start, solver=solver, workers=workers, record=True)
    assert w.sections is not None
    pts = w.sections.reshape(-1, w.sections.shape[-1])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.25 * np.maximum(hi - lo, 1e-6 * (1 + np.abs(hi)))
    return lo - pad, hi + pad


def mfpt_markov(params: Any, slope_sd: float, *, model: Any = None,
                mesh: int | Sequence[int] = 81, samples: int = 81, halvings: int = 10,
                levels: int = 3, span: float = 5.0, box: tuple[Any, Any] | None = None,
                start: np.ndarray | None = None, solver: SolverOptions | None = None,
                workers: int | None = None, seed: int = 0, height_sd: float = 0.0,
                progress: bool = False) -> MFPT:
    """The MFPT from the Markov chain on the post-impact section and the last slope.

    The chain's state is x_n = (s_n, gamma_n): the section is relative to the segment of
    the last heel strike, so the next step depends on its slope too. Segment terrain only
    (``height_sd`` must be 0: with foothold heights the next slope depends on the last
    height too). Its nodes: a uniform
    tensor mesh over the section's box times the ``samples`` slopes (``_chain``).

    Parameters
    ----------
    mesh : int or sequence of int
        Nodes per section coordinate at the finest level.
    samples : int
        The slopes: gamma_n's nodes and the next slope's quadrature points, uniform over
        slope +- ``span`` sd, each with the normal probability of its cell (one step of
        every node on each).
    halvings : int
        Bisections of each walk/fail boundary between two samples (``_chain``).
    levels : int
        The mesh and the slopes at ``levels`` resolutions, halving their spacings up to
        the finest (``mesh``, ``samples``): the convergence table. The finest gives the
        result, its ``stderr`` the change from the level before (the discretisation's
        size).
    span : float
        The slopes' range in sd.
    box : (lo, hi), optional
        The section's box (default: a pilot Monte Carlo run's range, widened by a quarter
        on each side).

    Returns
    -------
    MFPT
        ``details``: ``lambda_2``, ``mesh`` (nodes per coordinate, gamma last),
        ``samples``, ``simulations``, ``clipped`` (the probability per step and node put on
        the box's face), ``convergence`` (per level: mesh, nodes, lambda_2, MFPT, seconds),
        ``qsd_mean`` (the quasi-stationary distribution's mean point), ``box``, and
        ``_qsd``, ``_grids`` (the distribution on the mesh, not in JSON).
    """
    spec = resolve(model if model is not None else params)
    params = spec.params_type() if params is None else params
    sd = _check_sd(slope_sd)
    if _check_sd(height_sd, "height_sd") > 0:
        raise ParameterError("height_sd: expected 0 for the Markov chain (its state, the "
                             "section and the last slope, has no foothold height): use "
                             "montecarlo")
    if sd == 0:
        raise ParameterError("slope_sd: expected a number > 0 for the Markov chain (on the "
                             "flat slope nothing is random: use montecarlo), received 0")
    stepper = TerrainStepper(params, spec, solver, workers)
    dim = stepper.dim
    nsec = [mesh] * dim if isinstance(mesh, (int, np.integer)) else list(mesh)
    if len(nsec) != dim or any(isinstance(k, bool) or int(k) < 3 for k in nsec):
        raise ParameterError(f"mesh: expected {dim} integers >= 3 (one per section "
                             f"coordinate), received {mesh!r}")
    q = _positive_int("samples", samples)
    if q < 3:
        raise ParameterError(f"samples: expected an integer >= 3, received {samples!r}")
    lv = _positive_int("levels", levels)
    slope = stepper.slope
    if box is None:
        lo, hi = _section_box(params, spec, sd, start, solver, workers, seed)
    else:
        lo, hi = (np.asarray(b, dtype=float).reshape(dim) for b in box)
    table = []
    mfpts: list[float] = []
    res = None
    for level in range(lv):
        f = 2 ** (lv - 1 - level)
        ns = [max(3, (int(k) - 1) // f + 1) for k in nsec]
        nq = max(3, (q - 1) // f + 1)
        quant = np.linspace(slope - span * sd, slope + span * sd, nq)
        grids = [np.linspace(lo[j], hi[j], ns[j]) for j in range(dim)]
        t0 = time.perf_counter()
        T, p_fail, clipped, nsim = _chain(stepper, grids, quant, slope, sd, halvings)
        lam, qsd = _eigen(T)
        dt = time.perf_counter() - t0
        m = 1.0 / (1.0 - lam) if lam < 1 else math.inf
        table.append({"mesh": ns + [nq], "nodes": int(np.prod(ns) * nq), "lambda_2": lam,
                      "mfpt": m, "seconds": dt, "clipped": clipped, "simulations": nsim})
        mfpts.append(m)
        res = (grids, quant, p_fail, clipped, nsim, lam, qsd, ns + [nq])
        if progress:
            print(f"markov level {level + 1}/{lv}: mesh {ns + [nq]}, lambda_2 {lam:.8f}, "
                  f"MFPT {m:.5g} ({dt:.1f} s)", file=sys.stderr, flush=True)
    assert res is not None
    grids, quant, p_fail, clipped, nsim, lam, qsd, shape = res
    m = mfpts[-1]
    se = abs(m - mfpts[-2]) if lv > 1 else math.nan
    grids = grids + [quant]
    nodes = np.stack(np.meshgrid(*grids, indexing="ij"), -1).reshape(-1, len(grids))
    mean = qsd @ nodes
    names = list(spec.section_names) + ["gamma"]
    details = {"lambda_2": lam, "mesh": shape, "samples": shape[-1], "halvings": halvings,
               "simulations": nsim, "clipped": clipped, "convergence": table,
               "qsd_mean": dict(zip(names, map(float, mean), strict=True)),
               "failure_per_step_qsd": float(qsd @ p_fail),
               "box": {"lo": list(map(float, lo)), "hi": list(map(float, hi)),
                       "gamma": [float(quant[0]), float(quant[-1])]},
               "stderr_meaning": "|MFPT - MFPT at the next coarser section mesh|",
               "_qsd": qsd.reshape(shape), "_grids": grids}
    return MFPT(m, se, "markov", spec.name, slope, sd, details)


def mfpt(params: Any, slope_sd: float, method: str = "montecarlo", **kw: Any) -> MFPT:
    """The MFPT by ``method``, the keywords passed on.

    "montecarlo": ``mfpt_montecarlo``, "markov": ``mfpt_markov``.
    """
    if method not in MFPT_METHODS:
        raise ParameterError(f"method: expected one of {'|'.join(MFPT_METHODS)}, received "
                             f"{method!r}")
    f = mfpt_montecarlo if method == "montecarlo" else mfpt_markov
    return f(params, slope_sd, **kw)


@dataclass(frozen=True)
class GSN:
    """The gait sensitivity norm of a model's flat-slope gait to segment terrain.

    Attributes
    ----------
    gsn : float
        sqrt(sum_i norms_i^2), the indicators in their own units (Hobbelen and Wisse's
        definition; the step period [time unit] and length [length unit] per rad).
    gsn_relative : float
        The same of the norms relative to the nominal indicators [1/rad].
    norms : dict
        Per indicator, its H2 norm: the standard deviation of the indicator per unit
        standard deviation of the slopes, in the linear response [indicator unit / rad].
    nominal : dict
        The indicators on the flat slope's gait.
    fixed_point : ndarray
        The flat-slope gait's section point.
    spectral_radius : float
        Of the linearised walk's state matrix (< 1: the gait is stable).
    A, B, C, D : ndarray
        The linearised walk x_{n+1} = A x_n + B e_{n+1}, y_n = C x_n + D e_{n+1} with
        x_n = (s_n - s*, gamma_n - slope), e_{n+1} = gamma_{n+1} - slope.
    jacobian : str
        How each block was computed.
    disturbance : str
        "slope" (the segments' slopes, norms per rad) or "height" (the footholds' heights,
        norms per length unit; x_n then has h_n last).
    spacing : float
        The footholds' spacing d [length unit] of the "height" disturbance (else NaN).
    """

    gsn: float
    gsn_relative: float
    norms: dict[str, float]
    nominal: dict[str, float]
    fixed_point: np.ndarray
    spectral_radius: float
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    model: str = ""
    slope: float = math.nan
    jacobian: str = ""
    disturbance: str = "slope"
    spacing: float = math.nan

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        out = {"gsn": self.gsn, "gsn_relative": self.gsn_relative, "norms": self.norms,
               "nominal": self.nominal, "model": self.model, "slope": self.slope,
               "fixed_point": list(map(float, self.fixed_point)),
               "spectral_radius": self.spectral_radius, "indicators": list(INDICATORS),
               "jacobian": self.jacobian, "disturbance": self.disturbance}
        if self.disturbance == "height":
            out["spacing"] = self.spacing
        return out

    def variance(self, sd: float) -> dict[str, float]:
        """The indicators' variances in the linear response, sd^2 norms^2.

        Under slopes of standard deviation ``sd`` [rad] (``disturbance`` "slope") or
        foothold heights of standard deviation ``sd`` [length unit] ("height").
        """
        return {k: (sd * v) ** 2 for k, v in self.norms.items()}


def gsn(params: Any, *, model: Any = None, start: np.ndarray | None = None,
        h: float = 1e-4, disturbance: str = "slope", spacing: float | None = None) -> GSN:
    """The gait sensitivity norm of the flat-slope period-1 gait to segment terrain.

    The walk linearised at the gait s* (slope gamma = slope on every segment): with
    F(s, g, g') the section after the step from s (relative to g) on the segment g' and
    Y(s, g, g') its indicators (``INDICATORS``),

        x_{n+1} = A x_n + B e_{n+1},   y_n = C x_n + D e_{n+1},
        A = [[F_s, F_g], [0, 0]],  B = [F_g'; 1],  C = [Y_s, Y_g],  D = Y_g',

    x_n = (s_n - s*, gamma_n - slope). For white e of unit variance the stationary
    covariance of x solves P = A P A^T + B B^T (discrete Lyapunov), and the indicators'
    is C P C^T + D D^T: its diagonal are the squared H2 norms (``GSN.norms``), their sum
    the squared GSN. F_s is the exact step-map Jacobian (the tangent engine: at g = g'
    the re-tilt is ``state_from_section``, so F_s is ``StepMap.jacobian``); the slope
    columns and the indicators' rows are fourth-order central differences of the terrain
    step (``h`` relative, at the analysis tolerance 1e-10; error ~1e-6 relative), since
    the slope is a parameter of the flow, which the tangent engine does not
    differentiate.

    ``disturbance`` "height": the footholds' heights are the disturbance (``SegmentTerrain``
    with sd = 0; e_{n+1} = h_{n+1}, white, unit variance [length unit]), the slope
    gamma_{n+1} - slope = atan((h_n - h_{n+1}) / d) ~ (h_n - h_{n+1}) / d with d the
    ``spacing`` (default ``flat_step_length``); the state takes h_n as a third block:

        x_n = (s_n - s*, gamma_n - slope, h_n),
        A = [[F_s, F_g, F_g' / d], [0, 0, 1 / d], [0, 0, 0]],  B = [-F_g' / d; -1 / d; 1],
        C = [Y_s, Y_g, Y_g' / d],  D = -Y_g' / d,

    the norms then per unit height standard deviation [indicator unit / length unit].
    """
    from scipy.linalg import solve_discrete_lyapunov

    from rimless.analysis.stepmap import ANALYSIS_SOLVER, StepMap, fd_columns, fd_points

    if disturbance not in ("slope", "height"):
        raise ParameterError(f"disturbance: expected slope|height, received "
                             f"{disturbance!r}")
    spec = resolve(model if model is not None else params)
    params = spec.params_type() if params is None else params
    stepper = TerrainStepper(params, spec, ANALYSIS_SOLVER, None)
    dim, g0 = stepper.dim, stepper.slope
    s0 = flat_gait(params, spec) if start is None else np.asarray(start, dtype=float)
    sm = StepMap(params, spec, jacobian_method="variational")
    Fs = sm.jacobian(s0)
    # the stencil in z = (s, g, g'), every point one row of one batch
    z0 = np.concatenate((s0, [g0, g0]))
    pts = np.vstack((z0[None, :], fd_points(z0, h, 4)))
    r = stepper.step(pts[:, :dim], pts[:, dim], pts[:, dim + 1])
    if not r.ok.all():
        raise ParameterError("gsn: a step of the difference stencil failed (the gait is on "
                             "the edge of failing)")
    out = np.column_stack((r.section, r.step_period, r.step_length))
    J = fd_columns(out[1:], z0, h, 4)  # (dim + 2 outputs) x (dim + 2 inputs)
    A = np.zeros((dim + 1, dim + 1))
    A[:dim, :dim] = Fs
    A[:dim, dim] = J[:dim, dim]
    B = np.zeros((dim + 1, 1))
    B[:dim, 0] = J[:dim, dim + 1]
    B[dim, 0] = 1.0
    C = J[dim:, :dim + 1]
    D = J[dim:, dim + 1:dim + 2]
    d = math.nan
    if disturbance == "height":
        d = flat_step_length(params, spec, s0) if spacing is None else float(spacing)
        if not (math.isfinite(d) and d > 0):
            raise ParameterError(f"spacing: expected a finite number > 0 [length unit], "
                                 f"received {spacing!r}")
        # the slope input e' = (h_n - e) / d: B's column moves to h_n's (/ d) and to e
        Ah = np.zeros((dim + 2, dim + 2))
        Ah[:dim + 1, :dim + 1] = A
        Ah[:dim + 1, dim + 1] = B[:, 0] / d
        Bh = np.zeros((dim + 2, 1))
        Bh[:dim + 1, 0] = -B[:, 0] / d
        Bh[dim + 1, 0] = 1.0
        C = np.column_stack((C, D[:, 0] / d))
        A, B, D = Ah, Bh, -D / d
    rho = float(np.max(np.abs(np.linalg.eigvals(A))))
    if not rho < 1:
        raise ParameterError(f"gsn: the flat-slope gait is not stable (spectral radius "
                             f"{rho:.4g}): no stationary response")
    P = solve_discrete_lyapunov(A, B @ B.T)
    cov = C @ P @ C.T + D @ D.T
    norms = {k: float(math.sqrt(max(cov[i, i], 0.0))) for i, k in enumerate(INDICATORS)}
    nominal = {"step_period": float(out[0, dim]), "step_length": float(out[0, dim + 1])}
    rel = math.sqrt(sum((norms[k] / nominal[k]) ** 2 for k in INDICATORS if nominal[k]))
    return GSN(float(math.sqrt(sum(v ** 2 for v in norms.values()))), rel, norms, nominal,
               s0, rho, A, B, C, D, spec.name, g0,
               "F_s exact (tangent engine); slope columns and indicators by fourth-order "
               "central differences", disturbance, d)
