"""Periodic orbits of a step map: Newton shooting, Floquet multipliers, Lyapunov exponent."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rimless.analysis.stepmap import (
    CONFIRM_SOLVER,
    FD_STEP,
    MapFailure,
    SectionMap,
    StepMap,
    check_analysis,
    check_map,
    fd_columns,
    fd_points,
)
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.params import ParameterError, bounded_int, flag, real_in, section_point

# Steps of a Lyapunov average (and of its transient), the CLI's bound (--n, --transient).
MAX_LYAPUNOV_STEPS = 10 ** 7

__all__ = ["Orbit", "find_orbit", "floquet", "map_jacobian", "lyapunov_exponent",
           "lyapunov_blocks", "multiplier_columns",
           "minimal_period", "confirm_gait", "confirm_gaits", "section_miss", "tail_distance",
           "tail_tolerance", "SECTION_FACTOR", "REMAINDER_FACTOR", "TAIL_CAP", "TAIL_TOL",
           "FD_STEP"]


def multiplier_columns(mu) -> dict[str, float]:
    """Floquet multipliers as table columns ``mu1_re``, ``mu1_im``, ``mu1_abs``, ...

    In the order given (the analyses sort them by decreasing modulus, so mu1 is the
    slowest). One naming for every table: CLI CSVs, branch DataFrames.
    """
    out: dict[str, float] = {}
    for j, m in enumerate(np.asarray(mu, dtype=complex), start=1):
        out.update({f"mu{j}_re": float(m.real), f"mu{j}_im": float(m.imag),
                    f"mu{j}_abs": float(abs(m))})
    return out


def map_jacobian(f, x: np.ndarray, h: float = FD_STEP, order: int = 2) -> np.ndarray:
    """The Jacobian d f / d x of any function by central differences, step h (1 + |x_i|).

    ``order`` 2 or 4 (``fd_points``; a step map's own ``jacobian`` runs the points as one
    batch).
    """
    x = np.asarray(x, dtype=float)
    pts = fd_points(x, h, order)
    return fd_columns(np.array([f(q) for q in pts]).reshape(len(pts), -1), x, h, order)


@dataclass(frozen=True)
class Orbit:
    """A period-p orbit of the step map.

    Attributes
    ----------
    status : str
        ``converged``, or why not (``map_failed``, ``not_converged``, ...); ``reason`` says
        more.
    period : int
        The period p searched.
    fixed_point : ndarray
        A point of the orbit on the section.
    multipliers : ndarray
        Its Floquet multipliers (eigenvalues of DP^p), sorted by modulus, largest first.
    monodromy : ndarray or None
        DP^p at ``fixed_point``.
    residuals : tuple of float
        Newton's residuals |F|_inf, one per iteration.
    orbit : ndarray or None
        The p points of the orbit (p x d).
    minimal_period : int or None
        Of a converged orbit, the smallest q | p with P^q(s) = s.
    """

    status: str
    reason: str
    period: int
    fixed_point: np.ndarray
    multipliers: np.ndarray = field(default_factory=lambda: np.empty(0, complex))
    monodromy: np.ndarray | None = None
    residuals: tuple[float, ...] = ()
    orbit: np.ndarray | None = None
    minimal_period: int | None = None

    @property
    def converged(self) -> bool:
        """Whether Newton converged."""
        return self.status == "converged"

    @property
    def stable(self) -> bool:
        """Whether it converged with every multiplier inside the unit circle."""
        return self.converged and bool(np.all(np.abs(self.multipliers) < 1.0))

    @property
    def spectral_radius(self) -> float:
        """The largest multiplier modulus, |mu|max (NaN without multipliers)."""
        return float(np.max(np.abs(self.multipliers))) if self.multipliers.size else math.nan

    def __repr__(self) -> str:
        s = "[" + ", ".join(f"{x:.6g}" for x in np.ravel(self.fixed_point)) + "]"
        mu = f", |mu|max={self.spectral_radius:.4g}" if self.multipliers.size else ""
        return f"Orbit(period={self.period}, {self.status}, s={s}{mu})"


def floquet(stepmap: SectionMap, s: np.ndarray, period: int = 1, h: float = FD_STEP,
            order: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """The Floquet multipliers and the monodromy matrix DP^p at s.

    Parameters
    ----------
    stepmap : SectionMap
        The map.
    s : ndarray
        A point of the orbit on the section.
    period : int
        p.
    h, order : float, int
        The differences' step and order (``stepmap.jacobian``); with ``order`` 4 a StepMap's
        Jacobian is exact unless it is told "differences".

    Returns
    -------
    multipliers : ndarray
        Sorted by decreasing modulus.
    monodromy : ndarray
        DP^p (d x d).
    """
    check_map(stepmap)
    check_analysis(h=h, period=period)
    s = section_point("s", s, stepmap.dim, stepmap.coords)
    if order not in (2, 4) or isinstance(order, bool):
        raise ParameterError(f"order: expected 2 or 4, received {order!r}")
    D = stepmap.jacobian(s, period, h, order)
    mu = np.linalg.eigvals(D)
    return mu[np.argsort(-np.abs(mu), kind="stable")], D


def find_orbit(stepmap: SectionMap, guess: np.ndarray, period: int = 1, *, tol: float = 1e-10,
               max_iter: int = 20, h: float = FD_STEP, multipliers: bool = True) -> Orbit:
    """Find a period-p orbit by Newton shooting on F(s) = P^p(s) - s.

    Newton's Jacobian is the map's second-order one (central differences, step ``h``, one
    batch; exact for a StepMap told "variational"); the multipliers come from ``floquet``
    (exact by default). Converged when the residual |F|_inf and the last Newton step are
    below ``tol`` (1 + |s|), or when the residual stops decreasing below 100 tol (the
    integration floor).

    Parameters
    ----------
    stepmap : SectionMap
        The map (a model's ``StepMap``).
    guess : ndarray
        A section point near the orbit.
    period : int
        p.
    tol : float
        The residual and step tolerance, relative to 1 + |s|.
    max_iter : int
        Newton iterations at most.
    h : float
        The differences' step, relative to 1 + |s_i|.
    multipliers : bool
        Compute the multipliers (and the monodromy matrix) of a converged orbit.

    Returns
    -------
    Orbit
        Converged or not (``status``, ``reason``): a step of the map that fails is a status
        (``map_failed``), not an exception.
    """
    check_map(stepmap)
    check_analysis(tol=tol, h=h, period=period)
    bounded_int("max_iter", max_iter, 1, 10_000)
    flag("multipliers", multipliers)
    s = section_point("guess", guess, stepmap.dim, stepmap.coords)
    residuals: list[float] = []
    try:
        for _ in range(max_iter):
            F = stepmap(s, period) - s
            r = float(np.max(np.abs(F)))
            residuals.append(r)
            scale = 1.0 + float(np.max(np.abs(s)))
            if not np.isfinite(r):
                return Orbit("failed", "non-finite residual", period, s, residuals=tuple(residuals))
            if r <= tol * scale:
                break
            if len(residuals) > 2 and r >= residuals[-2] and r <= 100 * tol * scale:
                break  # at the floor of the integration error
            D = stepmap.jacobian(s, period, h)
            ds = np.linalg.solve(D - np.eye(s.size), -F)
            s = s + ds
        else:
            return Orbit("not_converged", f"no convergence in {max_iter} Newton iterations "
                         f"(residual {residuals[-1]:.3g})", period, s,
                         residuals=tuple(residuals))
        res = stepmap.iterate(s, period)
        orbit = np.vstack((s[None, :], res.states[:-1])) if period > 1 else s[None, :]
        mu, mono = (floquet(stepmap, s, period, h) if multipliers
                    else (np.empty(0, complex), None))
    except MapFailure as exc:
        return Orbit("map_failed", exc.reason, period, s, residuals=tuple(residuals))
    except np.linalg.LinAlgError as exc:
        return Orbit("failed", f"singular Newton system: {exc}", period, s,
                     residuals=tuple(residuals))
    try:
        q = minimal_period(stepmap, s, period, tol)
    except MapFailure as exc:
        return Orbit("map_failed", exc.reason, period, s, residuals=tuple(residuals))
    why = (f"converged, but the orbit has period {q}" if q < period
           else f"converged in {len(residuals) - 1} Newton iterations")
    return Orbit("converged", why, period, s, np.asarray(mu), mono, tuple(residuals), orbit, q)


def minimal_period(stepmap: SectionMap, s: np.ndarray, period: int, tol: float = 1e-10) -> int:
    """The smallest divisor q of ``period`` with |P^q(s) - s| <= 1e3 tol (1 + |s|).

    A period-p search may land on an orbit of a smaller period (Newton on P^2 onto the
    period-1 fixed point). 1e3 tol: the residual floor of the integration, with margin.
    """
    for q in range(1, period):
        if period % q == 0 and np.max(np.abs(stepmap(s, q) - s)) \
                <= 1e3 * tol * (1 + np.max(np.abs(s))):
            return q
    return period


# What confirmation accepts (issue 24): the orbit of the gait the simulation walked, never
# another one. Both tests measure as the classifier does, max_i |a_i - b_i| / (1 + |b_i|),
# against tol, the scale to which the tail is known: the larger of the classifier's tol
# (``PeriodOptions.tol``, default 1e-6: two sections it calls the same point of a cycle)
# and the brute force's rtol and atol (default 1e-6: the sections it records are no
# better than its integration).
# - SECTION_FACTOR tol bounds how far the step map, started from a tail section, may land
#   from the next section the simulation recorded. Where the section holds the post-impact
#   state only the integration differs (the brute force at rtol 1e-6 against the map at
#   1e-10): measured <= 1e-9 at Table I slope 0.18 (bilateral, flight, trailing contact),
#   slope 0.30 (flight), slope 0.13 with c = 2, 2.5 and 3, slope 0.09 and 0.1085 with rd
#   0.045, k 800, c 2.5, the rigid wheel and the simplest walker. Where it does not (a heel
#   strike that ends sliding leaves a slip velocity the section drops) the map iterates
#   another system: 0.18 at slope 0.18, flight contact, mu = 0.6.
# - The shot orbit's p points may lie from the tail's last p sections (phase by phase) at
#   most SECTION_FACTOR tol (the same floor; basins' MATCH_TOL is this 100 tol; converged
#   tails lie <= 5e-9 from their orbit at the same points) plus REMAINDER_FACTOR e, e the
#   tail's remaining distance to that orbit. To first order s_n - s* = DP^p (s_{n-p} - s*),
#   so the oldest compared section s_{n-p} lies e = |(DP^p - I)^-1 (s_n - s_{n-p})| from
#   it and the later ones closer; REMAINDER_FACTOR 2 leaves room for second-order terms
#   as large as e. Measured: at slope 0.1085, rd 0.045, k 800, c 2.5 (multiplier -0.993,
#   not converged after 30 and 60 s) distance / e = 0.99 and 1.0. An orbit with a multiplier
#   near 1 would make e large whatever the tail: e is at most TAIL_CAP times the tail's own
#   bound d / (1 - r) (d = |s_n - s_{n-p}|, r = rho^p from the classifier's contraction
#   rho per step, 0 without one; the bound holds for every |mu| <= r, and 10 covers the
#   classifier's 1e-3 error in rho up to rho = 0.9999). Another orbit lies at a macroscopic
#   distance: 0.42 at slope 0.18, flight contact, mu = 0.6; the coexisting gaits at slope
#   0.13, c = 2 are >= 2e-2 apart (basins' MATCH_TOL).
SECTION_FACTOR = 100.0
# the default tol: the classifier's and the integrator's defaults
TAIL_TOL = max(PeriodOptions().tol, SolverOptions().rtol, SolverOptions().atol)
REMAINDER_FACTOR = 2.0
TAIL_CAP = 10.0


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    """max_i |a_i - b_i| / (1 + |b_i|) over all rows: the classifier's measure."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b) / (1.0 + np.abs(b)))) if a.size else 0.0


def section_miss(stepmap: SectionMap, sections: np.ndarray, period: int) -> float:
    """How far one step of the map from the tail's sections lands from the next recorded one.

    From each of the tail's last ``period`` sections but one, by the classifier's measure:
    ~the integration error where the section holds the simulated post-impact state, O(1)
    where it does not. 0 with fewer than two sections. MapFailure where the map fails from
    one of them.
    """
    s = np.asarray(sections, dtype=float)
    k = min(period, s.shape[0] - 1)
    if k < 1:
        return 0.0
    return _rel(stepmap.evaluate(s[-k - 1:-1], 1), s[-k:])


def tail_distance(orbit: np.ndarray, sections: np.ndarray) -> float:
    """The distance of a period-p ``orbit`` from the tail's last p sections, phase by phase.

    ``orbit`` holds p points, ``orbit[0]`` shot from the last section; section n-1-p+j is
    compared with orbit[j mod p] (the classifier's measure; fewer sections: those there are).
    """
    o = np.asarray(orbit, dtype=float)
    s = np.asarray(sections, dtype=float)
    p, n = o.shape[0], s.shape[0]
    j = np.arange(max(1, p - n + 1), p + 1)
    return _rel(s[n - 1 - p + j], o[j % p])


def tail_tolerance(sections: np.ndarray, period: int, monodromy: np.ndarray | None,
                   contraction: float | None, tail_tol: float) -> float:
    """The distance from the tail within which a shot orbit is the one the tail approaches.

    For a period-``period`` orbit of ``monodromy`` DP^p: SECTION_FACTOR tail_tol +
    REMAINDER_FACTOR e, e the tail's remaining distance to it, |(DP^p - I)^-1 (s_n -
    s_{n-p})| at most TAIL_CAP d / (1 - rho^p) (the constants' comment; ``contraction``: the
    classifier's rho, None for none).
    """
    s = np.asarray(sections, dtype=float)
    if s.shape[0] <= period:
        return SECTION_FACTOR * tail_tol
    old, step = s[-1 - period], s[-1] - s[-1 - period]
    r = contraction ** period if contraction is not None else 0.0
    e = TAIL_CAP * _rel(s[-1], old) / (1.0 - r)
    if monodromy is not None:
        try:
            lin = np.linalg.solve(np.asarray(monodromy, dtype=float) - np.eye(step.size), step)
            e = min(e, _rel(old + lin, old))
        except np.linalg.LinAlgError:
            pass  # a multiplier at 1: the tail's own bound
    return SECTION_FACTOR * tail_tol + REMAINDER_FACTOR * e


def confirm_gait(stepmap: SectionMap, gait, sections: np.ndarray, *, tol: float = 1e-10,
                 max_iter: int = 20, tail_tol: float = TAIL_TOL):
    """Confirm a brute-force ``GaitClass`` by shooting from the last of its ``sections``.

    The candidate p (the period, or the period a not-converged tail tends to) is accepted
    when (1) the step map reproduces the tail: one step from each of its last sections
    lands within SECTION_FACTOR ``tail_tol`` of the next (``section_miss``; otherwise the
    section does not hold the simulated post-impact state, e.g. a heel strike that ends
    sliding, and the map is another system's), (2) Newton on P^p (``find_orbit``, on
    ``stepmap`` at its analysis tolerances, residual ``tol``) converges to an orbit within
    ``tail_tolerance`` of the tail's last p sections (``tail_distance``; otherwise it is
    another orbit), (3) its minimal period is p and (4) its multipliers are all inside the
    unit circle; an orbit of a smaller period q | p (a slow alternation near a flip passing
    the period-2p test) makes the gait period q, if stable. Either way the class becomes
    ``periodic`` with ``confirmed`` True and the slowest (largest-modulus) multiplier of
    P^q. Otherwise ``confirmed`` is False, the brute-force class stays and the reason says
    which test failed. ``tail_tol``: the scale to which the tail is known, the larger of
    the classifier's tol and the brute-force run's rtol and atol (default 1e-6, both).
    Aperiodic, too-short and failed gaits are returned unchanged (``confirmed`` None).
    """
    if gait is None or gait.kind not in ("periodic", "not_converged") or not gait.candidate:
        return gait
    p = gait.candidate
    sections = np.asarray(sections, dtype=float).reshape(-1, stepmap.dim)
    limit = SECTION_FACTOR * tail_tol
    try:
        miss = section_miss(stepmap, sections, p)
    except MapFailure as exc:
        return gait.with_(confirmed=False, reason=(
            f"{gait.reason}; not confirmed: the section does not hold the simulated state "
            f"(the step map from the tail's sections fails where the run walked on: "
            f"{exc.reason})"))
    if not miss <= limit:
        return gait.with_(confirmed=False, reason=(
            f"{gait.reason}; not confirmed: the section does not hold the simulated state "
            f"(the step map from the tail's sections misses the next by {miss:.3g}, more "
            f"than {limit:.3g}: the post-impact state has more than the section's "
            f"coordinates, e.g. a heel strike that ends sliding)"))
    guess = sections[-1]
    orb = find_orbit(stepmap, guess, p, tol=tol, max_iter=max_iter)
    if not orb.converged:
        return gait.with_(confirmed=False,
                          reason=f"{gait.reason}; shooting for period {p}: {orb.reason}")
    assert orb.orbit is not None  # set on every converged orbit
    dist = tail_distance(orb.orbit, sections)
    allowed = tail_tolerance(sections, p, orb.monodromy, gait.contraction, tail_tol)
    if not dist <= allowed:
        return gait.with_(confirmed=False, reason=(
            f"{gait.reason}; not confirmed: Newton converged to another orbit (distance "
            f"{dist:.3g} from the tail, more than {allowed:.3g})"))
    q = orb.minimal_period or p  # set on every converged orbit
    try:
        mu = orb.multipliers if q == p else floquet(stepmap, orb.fixed_point, q)[0]
    except MapFailure as exc:
        return gait.with_(confirmed=False,
                          reason=f"{gait.reason}; shooting for period {p}: {exc.reason}")
    slow = complex(mu[0])
    if not np.all(np.abs(mu) < 1.0):
        return gait.with_(confirmed=False, multiplier=slow,
                          reason=f"{gait.reason}; shooting: the period-{q} orbit is unstable "
                                 f"(multiplier modulus {abs(slow):.4g})")
    how = f"period {q} confirmed by shooting (slowest multiplier modulus {abs(slow):.4g})"
    if gait.kind != "periodic" or gait.period != q:
        how += f"; brute force: {gait.reason}"
    return gait.with_(kind="periodic", period=q, candidate=q, confirmed=True,
                      multiplier=slow, reason=how)


def confirm_gaits(points, gaits, tails: np.ndarray, workers: int | None = None, *,
                  tail_tol: float = TAIL_TOL, model=None):
    """``confirm_gait`` for each of ``points`` (any model's parameters), in threads.

    ``model``: their ModelSpec or name (default: the model of each point's type).

    Each with its gait and its last sections ``tails[i]`` (NaN-padded at the front), in
    ``workers`` threads (the compiled step map releases the GIL); ``tail_tol`` as
    ``confirm_gait``'s.
    """
    from concurrent.futures import ThreadPoolExecutor

    import numba

    def one(i):
        numba.set_num_threads(1)  # this worker's batches run row by row: one point a thread
        g = gaits[i]
        if g is None or g.kind not in ("periodic", "not_converged"):
            return g
        tail = tails[i][np.all(np.isfinite(tails[i]), axis=1)]
        # RK45 at the analysis tolerances: the batch's own engine (stepmap.CONFIRM_SOLVER)
        return confirm_gait(StepMap(points[i], model, CONFIRM_SOLVER), g, tail,
                            tail_tol=tail_tol)

    n = numba.get_num_threads() if workers is None else int(workers)
    with ThreadPoolExecutor(max_workers=max(1, min(n, len(gaits) or 1))) as ex:
        return list(ex.map(one, range(len(gaits))))


def lyapunov_exponent(stepmap: SectionMap, s0: np.ndarray, n: int = 1000, transient: int = 100,
                      d0: float = 1e-6, seed: int = 0) -> float:
    """The largest Lyapunov exponent of the step map [per step].

    Two nearby trajectories, renormalised every step (Benettin et al.).

    Parameters
    ----------
    stepmap : SectionMap
        The map.
    s0 : ndarray
        The section point to start from.
    n : int
        Steps averaged.
    transient : int
        Steps discarded first.
    d0 : float
        The separation of the two trajectories.
    seed : int
        The seed of the random initial direction.

    Returns
    -------
    float
        The exponent [per step].

    Raises
    ------
    MapFailure
        When the walker falls on the way.
    """
    return float(lyapunov_blocks(stepmap, s0, n, 1, transient, d0, seed)[0])


def lyapunov_blocks(stepmap: SectionMap, s0: np.ndarray, n: int, blocks: int,
                    transient: int = 100, d0: float = 1e-6, seed: int = 0) -> np.ndarray:
    """``lyapunov_exponent`` over ``blocks`` consecutive blocks of n steps, in one pass.

    Block b is the exponent ``lyapunov_exponent(stepmap, s0, n, transient + b n, d0, seed)``
    would return, to the bit (the same trajectory from the same start and seed, the same
    sums in the same order), for (transient + blocks n) steps instead of
    sum_b (transient + (b + 1) n).

    Returns
    -------
    ndarray
        The ``blocks`` exponents [per step], in order.
    """
    check_map(stepmap)
    n = bounded_int("n", n, 1, MAX_LYAPUNOV_STEPS)
    blocks = bounded_int("blocks", blocks, 1, MAX_LYAPUNOV_STEPS)
    transient = bounded_int("transient", transient, 0, MAX_LYAPUNOV_STEPS)
    bounded_int("steps", transient + blocks * n, 1, 2 * MAX_LYAPUNOV_STEPS)
    real_in("d0", d0, 0, 1e-2, lo_open=True)
    bounded_int("seed", seed, 0, 2 ** 63 - 1)
    rng = np.random.default_rng(seed)
    s = section_point("s0", s0, stepmap.dim, stepmap.coords)
    v = rng.standard_normal(s.size)
    v /= np.linalg.norm(v)
    out = np.empty(blocks)
    total = 0.0
    for k in range(transient + blocks * n):
        s_next, s_near = stepmap.evaluate(np.array([s, s + d0 * v]))  # one batch
        w = (s_near - s_next) / d0
        g = float(np.linalg.norm(w))
        v = w / g
        if k >= transient:
            total += math.log(g)
            if (k - transient + 1) % n == 0:  # a block's last step
                out[(k - transient) // n] = total / n
                total = 0.0
        s = s_next
    return out
