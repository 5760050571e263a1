"""Pseudo-arclength continuation of periodic orbits in any model parameter.

Unknowns u = (s, lam): a point s of a period-p orbit on the section and the parameter.
F(u) = P^p(s; lam) - s = 0 defines a curve; each new point solves F = 0 together with
t . (u - u_pred) = 0 (t the unit tangent, u_pred = u + ds t) by Newton with a
central-difference Jacobian G = [DP^p - I, dF/dlam] (one batch: the parameter's column
needs the differences anyway). The test functions at the branch points come from G's
multipliers (second-order differences, computed anyway); a sign change is located with the
map's own Jacobian (``floquet``: exact for a StepMap, unless it is told "differences").
The branch is followed through folds
and through loss of stability.

Bifurcations are sign changes of test functions along the branch:
  fold (a real multiplier through +1):        psi_f = det(DP^p - I) = prod (mu_i - 1)
  period doubling (a real multiplier through -1): psi_pd = det(DP^p + I) = prod (mu_i + 1)
  Neimark-Sacker (a complex pair through |mu| = 1): psi_ns = prod_{i<j} (mu_i mu_j - 1)
(psi_ns is the determinant of the bialternate product DP (.) DP - I.) A complex pair
contributes |mu - 1|^2 > 0 (resp. |mu + 1|^2) to psi_f and psi_pd, and |mu|^2 - 1 to
psi_ns; a pair that turns real inside the circle moves continuously through mu_1 mu_2 =
|mu|^2 < 1, so it changes no sign and is never flagged. psi_ns also vanishes where two
real multipliers have product 1 (a neutral saddle, no bifurcation): a sign change is an
NS point only if the pair found there is complex. Each sign change is located by
regula falsi (Illinois, ``illinois``) on the arclength, every trial point re-converged at a
tight tolerance and its multipliers from fourth-order differences, until the bracket is
below 1e-10 (1 + |lam|) in the parameter. ``Bifurcation.bracket`` is that final bracket's
half-width, not the error: the error is set by the fourth-order multipliers' own error
(measured on Garcia's walker, map integrated to 1e-10: 6.5e-10 and 5.6e-9 off the
converged values). The sign change is re-checked with the fourth-order multipliers at
both ends of the step; where they no longer differ in sign (the second-order test saw a
sign change that the finer one does not) the point is kept as detected but unlocated
(``bracket`` NaN, no branch switching there).

The map is smooth only while the pattern of events in a step stays the same: the
discrete records of the steps of the orbit (those the model declares ``discrete``, the
compliant wheel's kink crossings, the ankle leaving the linear piece, touchdowns, heel
strikes in flight) are the orbit's
``signature``. Where it changes between two points the switching point is located by
bisection and reported as ``nonsmooth`` (with the records that change and the test
functions that jump across it) instead of a fold or a period doubling; sign changes on
either smooth side of it are located as usual. At a period-doubling point
the doubled branch (a fixed point of P^2p) leaves with tangent (v, 0), v the eigenvector of
the multiplier -1; it is computed by a corrector with the constraint v . (s - s*) = delta
and then continued like any branch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rimless.analysis.orbits import FD_STEP, find_orbit, floquet, multiplier_columns
from rimless.analysis.stepmap import (
    MapFailure,
    SectionMap,
    check_analysis,
    check_arclength,
    check_map,
    fd_columns,
    fd_points,
)
from rimless.hybrid.params import ParameterError, bounded_int, flag, real_in, section_point

__all__ = ["BranchPoint", "Bifurcation", "Branch", "continue_orbit", "bifurcation_tests",
           "signature", "illinois", "BIFURCATION_TYPES"]

# Per-step records whose change makes the step map non-smooth (a kink or grazing event
# appearing in the step), the names the engine's models record them under: kink
# crossings of the compliant ankle, the ankle leaving the linear piece of Eq. 4, and the
# contact model's touchdowns and bounding heel strikes. A model without them is smooth.
# the codim-1 points of a branch, in the order of ``bifurcation_tests``
BIFURCATION_TYPES = ("fold", "period-doubling", "neimark-sacker")
# trial points of the location: the corrector's tolerance and the bracket it stops at
_LOCATE_TOL = 1e-11
# A branch point is an orbit when its residual |P^p(s) - s| is within this many tol of
# 1 + |s_i| in every coordinate: the integration floor find_orbit allows (100 tol). The
# corrector accepts up to 100 tol (1 + max|u|), a few times more; a bifurcation is only
# reported between points that pass this check (issue 25: a "fold" between two points with
# residuals of 270 tol, the multiplier jumping from 1.09 to 5.06).
ORBIT_FACTOR = 100.0
_LOCATE_XTOL = 1e-10


@dataclass(frozen=True)
class BranchPoint:
    """``state``: a point of the orbit on the section; ``orbit``: all p points (p x d)."""

    value: float
    state: np.ndarray
    multipliers: np.ndarray
    period: int
    orbit: np.ndarray | None = None
    signature: tuple = ()

    @property
    def stable(self) -> bool:
        """Whether every multiplier is inside the unit circle."""
        return bool(np.all(np.abs(self.multipliers) < 1.0))

    def __repr__(self) -> str:
        return (f"BranchPoint(value={self.value:.6g}, period={self.period}, "
                f"{'stable' if self.stable else 'unstable'})")


@dataclass(frozen=True)
class Bifurcation:
    """A bifurcation point of a branch.

    ``type`` one of ``BIFURCATION_TYPES`` or ``nonsmooth``; ``value`` of the parameter;
    ``bracket``: the half-width of the final bracket of the location, in the parameter's
    units (a bound on the root finder's part of the error only, not on the test function's
    own error; NaN: detected but not located); ``note``: what changes at a non-smooth point.
    """

    type: str  # "fold" | "period-doubling" | "neimark-sacker" | "nonsmooth"
    value: float
    state: np.ndarray
    multipliers: np.ndarray
    period: int
    bracket: float = math.nan
    note: str = ""

    def __repr__(self) -> str:
        located = self.type == "nonsmooth" or math.isfinite(self.bracket)
        return (f"Bifurcation({self.type!r}, value={self.value:.6g}, period={self.period}"
                f"{'' if located else ', not located'})")


def _count(n: int, one: str, many: str | None = None) -> str:
    """``1 point``, ``2 points``."""
    return f"{n} {one if n == 1 else many or one + 's'}"


@dataclass
class Branch:
    """A continued branch of periodic orbits.

    Attributes
    ----------
    param : str
        The parameter continued in.
    period : int
        The orbits' period.
    coords : tuple of str
        The names of the section coordinates (the step map's; s0, s1, ... when empty).
    points : list of BranchPoint
        The points, in order along the branch.
    bifurcations : list of Bifurcation
        The bifurcations found on it.
    children : list of Branch
        The branches switched onto at its period-doubling points.
    status, reason : str
        ``ok``, or how it stopped early (``no_start``, ``stopped``, ``reversed``), and
        why.
    """

    param: str
    period: int
    coords: tuple[str, ...] = ()
    points: list[BranchPoint] = field(default_factory=list)
    bifurcations: list[Bifurcation] = field(default_factory=list)
    children: list[Branch] = field(default_factory=list)
    status: str = "ok"
    reason: str = ""

    def __repr__(self) -> str:
        parts = [f"param={self.param!r}", f"period={self.period}",
                 _count(len(self.points), "point"), _count(len(self.bifurcations),
                                                           "bifurcation")]
        if self.children:
            parts.append(_count(len(self.children), "child", "children"))
        if self.status != "ok":
            parts.append(self.status)
        return f"Branch({', '.join(parts)})"

    def all_branches(self) -> list[Branch]:
        """The branch and, depth first, every branch switched onto from it."""
        out = [self]
        for c in self.children:
            out += c.all_branches()
        return out

    def to_pandas(self):
        """One row per point of this branch and of every child branch.

        The parameter, the period, stability, the multipliers (``mu1_re``, ``mu1_im``,
        ``mu1_abs``, ...; ``multiplier_columns``) and every point of the orbit,
        ``{coord}_plus_{i}`` for i = 0 .. period - 1 (the section coordinates, named as in
        ``simulate_batch``; NaN past a row's period).
        """
        import pandas as pd

        rows = []
        for bi, br in enumerate(self.all_branches()):
            for pt in br.points:
                row = {"branch": bi, "period": pt.period, br.param: pt.value,
                       "stable": pt.stable,
                       "spectral_radius": float(np.max(np.abs(pt.multipliers)))}
                row.update(multiplier_columns(pt.multipliers))
                orbit = pt.orbit if pt.orbit is not None else pt.state[None, :]
                names = self.coords or tuple(f"s{j}" for j in range(orbit.shape[1]))
                for i, st in enumerate(orbit):
                    for name, v in zip(names, st, strict=True):
                        row[f"{name}_plus_{i}"] = v
                rows.append(row)
        return pd.DataFrame(rows)


class _Problem:
    """F(u) = P^p(s; lam) - s in scaled coordinates v = u / scale.

    Scaling each section coordinate by (1 + |s_i|) and the parameter by the span of the
    continuation makes arclength steps comparable in every direction (th2dot+ moves some
    50 times faster than the slope along a branch; unscaled, the steps in the parameter
    would shrink accordingly). The scaling is a similarity transform of DP, so multipliers
    and test functions are unchanged.
    """

    def __init__(self, stepmap: SectionMap, param: str, period: int, h: float,
                 scale: np.ndarray):
        self.map, self.param, self.p, self.h = stepmap, param, period, h
        self.d = stepmap.dim
        self.scale = np.asarray(scale, dtype=float)
        self._cache: dict[float, SectionMap] = {}

    def at(self, lam: float) -> SectionMap:
        m = self._cache.get(lam)
        if m is None:
            if len(self._cache) > 64:
                self._cache.clear()
            m = self._cache[lam] = self.map.with_param(self.param, float(lam))
        return m

    def F(self, v: np.ndarray) -> np.ndarray:
        u = v * self.scale
        s, lam = u[:-1], u[-1]
        return (self.at(lam)(s, self.p) - s) / self.scale[:-1]

    def G(self, v: np.ndarray) -> np.ndarray:
        """dF/dv by central differences.

        The 2 (d + 1) perturbed points (the parameter's among them) as one batch of the step
        map.
        """
        pts = fd_points(v, self.h)
        u = pts * self.scale
        s = u[:, :-1]
        P = self.map.evaluate(s, self.p, params=[self.at(lam).params for lam in u[:, -1]])
        return fd_columns((P - s) / self.scale[:-1], v, self.h)

    def tangent(self, G: np.ndarray, prev: np.ndarray) -> np.ndarray:
        t = np.linalg.svd(G)[2][-1]
        return t if t @ prev >= 0 else -t

    def orbit(self, v: np.ndarray) -> tuple[np.ndarray, tuple]:
        """The p points of the orbit through v and its ``signature``."""
        u = v * self.scale
        s = u[:-1]
        m = self.at(u[-1])
        r = m.iterate(s, self.p)
        if not r.ok:
            raise MapFailure(r.status, r.reason)
        return np.vstack((s[None, :], r.states[:-1])), signature(r.records, m)

    def point(self, v: np.ndarray, mu: np.ndarray) -> BranchPoint:
        u = v * self.scale
        orbit, sig = self.orbit(v)
        return BranchPoint(float(u[-1]), u[:-1].copy(), mu, self.p, orbit, sig)

    def fine_multipliers(self, v: np.ndarray) -> np.ndarray:
        """The multipliers of the map's own fourth-order Jacobian, for locating.

        ``floquet``: exact for a StepMap unless it is told "differences".
        """
        u = v * self.scale
        return floquet(self.at(u[-1]), u[:-1], self.p, self.h, order=4)[0]

    def value(self, v: np.ndarray) -> float:
        return float(v[-1] * self.scale[-1])

    def multipliers(self, G: np.ndarray) -> np.ndarray:
        mu = np.linalg.eigvals(G[:, :self.d] + np.eye(self.d))
        return mu[np.argsort(-np.abs(mu), kind="stable")]


def bifurcation_tests(mu: np.ndarray) -> tuple[float, float, float]:
    """(psi_fold, psi_pd, psi_ns) of the multipliers mu (see the module docstring).

    prod (mu_i - 1), prod (mu_i + 1), prod_{i<j} (mu_i mu_j - 1); real parts (the products
    of a real matrix's spectrum are real up to round-off).
    """
    mu = np.asarray(mu, dtype=complex)
    i, j = np.triu_indices(mu.size, 1)
    return (float(np.prod(mu - 1).real), float(np.prod(mu + 1).real),
            float(np.prod(mu[i] * mu[j] - 1).real))



def signature(records, step_map: Any = None) -> tuple:
    """The discrete records of the steps of a run, as a tuple of (name, per-step values).

    The map's ``discrete_records``: those its model declares ``discrete``. Equal signatures
    mean the same pattern of events in every step. () for a map without records or without
    such records.
    """
    if records is None:
        return ()
    out = []
    for name in getattr(step_map, "discrete_records", ()):
        if name in records:
            vals = np.asarray(records[name], dtype=float)
            out.append((name, tuple(int(round(x)) if np.isfinite(x) else -1 for x in vals)))
    return tuple(out)


def _ns_pair(mu: np.ndarray) -> tuple[complex, complex]:
    """The pair of multipliers whose product is closest to 1."""
    i, j = np.triu_indices(mu.size, 1)
    k = int(np.argmin(np.abs(mu[i] * mu[j] - 1)))
    return complex(mu[i[k]]), complex(mu[j[k]])


def _genuine(kind: str, mu: np.ndarray) -> bool:
    """Whether a sign change of the ``kind`` test function is a bifurcation.

    An NS sign change is one only on a complex pair (two real multipliers of product 1 are a
    neutral saddle); fold and PD sign changes always are (a simple real multiplier through
    +-1: complex ones enter psi_f, psi_pd as |mu -+ 1|^2 > 0).
    """
    if kind != "neimark-sacker":
        return True
    a, b = _ns_pair(mu)
    return abs(a.imag) > 1e-6 and abs(a - b.conjugate()) < 1e-6


class _NoConvergence(Exception):
    pass


def _orbit_residual(prob: Any, v: np.ndarray) -> float:
    """|P^p(s) - s| / (1 + |s|) at the branch point v, the largest over the coordinates.

    inf where the map fails there.
    """
    try:
        return float(np.max(np.abs(prob.F(v))))
    except (MapFailure, ParameterError):
        return math.inf


def _correct(prob: Any, u_pred: np.ndarray, t: np.ndarray, tol: float,
             max_iter: int = 8, normal: np.ndarray | None = None, offset: float = 0.0,
             anchor: np.ndarray | None = None):
    """Newton on [F(u); n . (u - anchor) - offset] (n = t, anchor = u_pred by default).

    ``prob``: any problem with F(u) and its Jacobian G(u) (``_Problem``, continuation2's).
    """
    n = t if normal is None else normal
    a = u_pred if anchor is None else anchor
    u = u_pred.copy()
    for it in range(1, max_iter + 1):
        F = prob.F(u)
        G = prob.G(u)
        A = np.vstack((G, n[None, :]))
        b = -np.concatenate((F, [n @ (u - a) - offset]))
        du = np.linalg.solve(A, b)
        u = u + du
        if np.max(np.abs(du)) <= tol * (1 + np.max(np.abs(u))):
            F = prob.F(u)
            if np.max(np.abs(F)) <= 1e2 * tol * (1 + np.max(np.abs(u))):
                return u, it
    raise _NoConvergence()


def _trial(prob, u_a, t_a, sig, tol):
    """The branch point at arclength sig from u_a along t_a.

    Corrector at the tight location tolerance (the map's floor permitting; else at tol).
    """
    try:
        return _correct(prob, u_a + sig * t_a, t_a, min(tol, _LOCATE_TOL))[0]
    except _NoConvergence:
        return _correct(prob, u_a + sig * t_a, t_a, tol)[0]


class _Unlocated(Exception):
    """The fourth-order test functions at the two ends of a step have the same sign."""


def illinois(fun, lo: float, hi: float, f_lo: float, f_hi: float, item_lo: Any,
             item_hi: Any, done, max_iter: int = 60):
    """Regula falsi with the Illinois modification for fun(x) = 0 on the bracket (lo, hi).

    With f_lo f_hi <= 0: the trial x = hi - f_hi (hi - lo) / (f_hi - f_lo) (the midpoint
    where that leaves the bracket or f_hi = f_lo), the kept end's f halved when the same end
    moves twice. ``fun(x, item_lo, item_hi)`` returns (f(x), item) (any payload of the trial;
    the bracket ends' items are passed for a starting guess) or None to give up;
    ``done(item_lo, item_hi, last)`` (last: the latest (f, item), None before the first
    trial) ends the search. Returns (last, item_lo, item_hi), or None when fun gave up.
    """
    last = None
    side = 0
    for _ in range(max_iter):
        if done(item_lo, item_hi, last) or (last is not None and last[0] == 0.0):
            break
        x = hi - f_hi * (hi - lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
        if not min(lo, hi) <= x <= max(lo, hi):
            x = 0.5 * (lo + hi)
        res = fun(x, item_lo, item_hi)
        if res is None:
            return None
        last = res
        f, item = res
        if (f > 0) == (f_hi > 0):
            hi, f_hi, item_hi = x, f, item
            if side == -1:
                f_lo /= 2
            side = -1
        else:
            lo, f_lo, item_lo = x, f, item
            if side == 1:
                f_hi /= 2
            side = 1
    return last, item_lo, item_hi


def _locate(prob, u_a, t_a, lo, hi, which, tol):
    """``illinois`` on the arclength sigma in (lo, hi) for psi[which] = 0.

    psi from the fourth-order multipliers of every trial point, until the bracket is below
    _LOCATE_XTOL (1 + |lam|) in the parameter. Returns (u, mu, G, bracket: the final
    bracket's half-width in the parameter). _Unlocated when the fourth-order psi at the ends
    do not differ in sign (the sign change came from the second-order ones).
    """
    u_lo = _trial(prob, u_a, t_a, lo, tol) if lo > 0 else u_a
    u_hi = _trial(prob, u_a, t_a, hi, tol)
    mu_lo, mu_hi = prob.fine_multipliers(u_lo), prob.fine_multipliers(u_hi)
    f_lo, f_hi = (bifurcation_tests(m)[which] for m in (mu_lo, mu_hi))
    if not f_lo * f_hi < 0:
        raise _Unlocated()

    def fun(sig, _a, _b):
        u = _trial(prob, u_a, t_a, sig, tol)
        mu = prob.fine_multipliers(u)
        return bifurcation_tests(mu)[which], (u, mu, prob.value(u))

    def done(a, b, last):
        return abs(b[2] - a[2]) <= _LOCATE_XTOL * (1 + abs(b[2]))

    ends = ((u_lo, mu_lo, prob.value(u_lo)), (u_hi, mu_hi, prob.value(u_hi)))
    last, a, b = illinois(fun, lo, hi, f_lo, f_hi, *ends, done)
    u, mu, lam = ends[1] if last is None else last[1]
    if last is not None and last[0] == 0.0:
        return u, mu, prob.G(u), 0.0
    return u, mu, prob.G(u), 0.5 * abs(b[2] - a[2])


def _kink(prob, u_a, t_a, sigma, sig_a, tol):
    """Bisection on the arclength in (0, sigma) for where the orbit's signature changes.

    From sig_a: the last point before and the first after, to 1e-9 sigma.
    """
    lo, hi = 0.0, sigma
    u_lo = u_a
    u_hi = None
    for _ in range(32):
        mid = 0.5 * (lo + hi)
        u = _trial(prob, u_a, t_a, mid, tol)
        if prob.orbit(u)[1] == sig_a:
            lo, u_lo = mid, u
        else:
            hi, u_hi = mid, u
        if hi - lo <= 1e-9 * sigma:
            break
    if u_hi is None:
        u_hi = _trial(prob, u_a, t_a, hi, tol)
    return lo, u_lo, hi, u_hi


def _changed(a: tuple, b: tuple) -> str:
    da, db = dict(a), dict(b)
    return ", ".join(f"{k} {da.get(k)} -> {db.get(k)}" for k in sorted(set(da) | set(db))
                     if da.get(k) != db.get(k))


def continue_orbit(stepmap: SectionMap, param: str, start: float, stop: float, *,
                   period: int = 1, guess: np.ndarray | None = None,
                   ds: float | None = None, ds_min: float | None = None,
                   ds_max: float | None = None, max_points: int = 200, tol: float = 1e-9,
                   h: float = FD_STEP, switch: bool = True, depth: int = 1,
                   progress=False, until: str | None = None) -> Branch:
    """Follow the period-``period`` orbit from ``param = start`` towards ``stop``.

    Pseudo-arclength continuation (the module docstring): the branch goes through folds
    and loss of stability, and its bifurcations are located on the way.

    Parameters
    ----------
    stepmap : SectionMap
        The map at the other parameters (a model's ``StepMap``).
    param : str
        The field of the map's params that varies.
    start, stop : float
        The range of ``param``.
    period : int
        The orbit's period.
    guess : ndarray, optional
        A section point near the orbit at ``start`` (default: brute force).
    ds : float, optional
        The initial arclength step in scaled coordinates (section coordinates over
        1 + |s_i|, the parameter over |stop - start|; default 1/50).
    ds_min, ds_max : float, optional
        The bounds the steps adapt between (default 1e-7 and 1/25).
    max_points : int
        Points at most, over all branches.
    tol : float
        The corrector's tolerance.
    h : float
        The differences' step, relative to 1 + |s_i|.
    switch : bool
        At every period-doubling point continue the doubled branch too, to ``depth``
        levels.
    depth : int
        How many levels of doubled branches.
    progress : bool or callable
        True shows a tqdm bar of the points computed; a callable(n_points) is called
        instead for every new point.
    until : str, optional
        A bifurcation type (``BIFURCATION_TYPES`` or ``nonsmooth``): stop at the first one
        of it.

    Returns
    -------
    Branch
        The points in order, the bifurcations, the switched branches (``children``), and
        why it stopped (``status``, ``reason``).
    """
    check_map(stepmap)
    check_analysis(tol=tol, h=h, max_points=max_points, period=period, progress=progress)
    check_arclength(ds, ds_min, ds_max)
    start = real_in("start", start)
    stop = real_in("stop", stop)
    flag("switch", switch)
    bounded_int("depth", depth, 0, 16)
    if guess is not None:
        guess = section_point("guess", guess, stepmap.dim, stepmap.coords)
    if not isinstance(param, str) or param not in type(stepmap.params).field_names():
        raise ParameterError(f"param: expected one of "
                             f"{', '.join(type(stepmap.params).field_names())}, received {param!r}")
    if isinstance(max_points, bool) or not isinstance(max_points, int) or max_points < 2:
        raise ParameterError(f"max_points: expected an integer >= 2, received {max_points!r}")
    if not (math.isfinite(start) and math.isfinite(stop)) or start == stop:
        raise ParameterError(f"range: expected two different finite values, received "
                             f"{start!r}, {stop!r}")
    if until is not None and until not in (*BIFURCATION_TYPES, "nonsmooth"):
        raise ParameterError(f"until: expected one of {', '.join(BIFURCATION_TYPES)}, "
                             f"nonsmooth or None, received {until!r}")
    span = abs(stop - start)
    # arclength in scaled coordinates: the parameter's span counts 1
    ds = 1 / 50 if ds is None else ds
    ds_max = 1 / 25 if ds_max is None else ds_max
    ds_min = 1e-7 if ds_min is None else ds_min
    m0 = stepmap.with_param(param, start)
    branch = Branch(param, period, tuple(stepmap.coords))
    if guess is None:
        try:
            guess, _ = m0.guess(period)
        except MapFailure as exc:  # the brute-force run for a guess falls
            branch.status = "no_start"
            branch.reason = f"no guess at {param} = {start}: {exc.reason}"
            return branch
    orb = find_orbit(m0, guess, period, tol=1e-11, multipliers=False)
    if not orb.converged:
        branch.status = "no_start"
        branch.reason = f"no period-{period} orbit at {param} = {start}: {orb.reason}"
        return branch
    scale = np.concatenate((1.0 + np.abs(orb.fixed_point), [span]))
    prob = _Problem(stepmap, param, period, h, scale)
    v = np.concatenate((orb.fixed_point, [start])) / scale
    try:
        G = prob.G(v)
    except (MapFailure, ParameterError) as exc:
        # the orbit holds but a neighbour of its difference stencil fails (falls), or
        # leaves the admissible parameters: no tangent to start along
        branch.status = "no_start"
        branch.reason = (f"no tangent at the period-{period} orbit at {param} = {start}: "
                         f"{getattr(exc, 'reason', exc)}")
        return branch
    e = np.zeros(v.size)
    e[-1] = math.copysign(1.0, stop - start)
    t = prob.tangent(G, e)
    if progress is True:
        from rimless.hybrid.progress import bar as tqdm

        with tqdm(unit="point", desc=f"continuing in {param}") as bar:
            return _follow(prob, branch, v, t, G, ds, ds_min, ds_max, max_points, tol, start,
                           stop, switch, depth, bar.update, until)
    return _follow(prob, branch, v, t, G, ds, ds_min, ds_max, max_points, tol, start, stop,
                   switch, depth, progress or None, until)


def _follow(prob, branch, u, t, G, ds, ds_min, ds_max, max_points, tol, start, stop, switch,
            depth, progress, until=None):
    lo, hi = min(start, stop), max(start, stop)
    mu = prob.multipliers(G)
    branch.points.append(prob.point(u, mu))
    psi = bifurcation_tests(mu)
    prev_secant = None
    visited: list[np.ndarray] = []
    while len(branch.points) < max_points:
        try:
            u_new, its = _correct(prob, u + ds * t, t, tol)
            G_new = prob.G(u_new)
        except (_NoConvergence, MapFailure, np.linalg.LinAlgError, ParameterError) as exc:
            # ParameterError: the corrector wandered outside the admissible parameters
            ds /= 2
            if ds < ds_min:
                branch.status = "stopped"
                branch.reason = (f"step size below {ds_min:g} at {branch.param} = "
                                 f"{prob.value(u):.6g}"
                                 + (f" ({exc})" if str(exc) else ""))
                break
            continue
        lam = prob.value(u_new)
        if not lo - 1e-12 <= lam <= hi + 1e-12:
            # finish exactly on the end of the range
            target = stop if abs(lam - stop) <= abs(lam - start) else start
            m_end = prob.at(target)
            orb = find_orbit(m_end, u_new[:-1] * prob.scale[:-1], prob.p, tol=1e-11,
                             multipliers=False)
            if orb.converged and abs(t[-1]) > 1e-3:
                uu = np.concatenate((orb.fixed_point, [target])) / prob.scale
                Gt = prob.G(uu)
                branch.points.append(prob.point(uu, prob.multipliers(Gt)))
            branch.reason = f"reached {branch.param} = {target:g}"
            break
        t_new = prob.tangent(G_new, t)
        if t_new @ t < 0.9 and ds > 4 * ds_min:
            # the direction turned by more than ~25 degrees in one step: the corrector may
            # have jumped to another part of the curve; retry with half the step
            ds /= 2
            continue
        secant = u_new - u
        visited.append(u)
        old = np.array(visited[:-3]) if len(visited) > 3 else None
        if (prev_secant is not None and secant @ prev_secant < 0) or (
                old is not None and np.min(np.linalg.norm(old - u_new, axis=1)) < 0.3 * abs(ds)):
            # Back over the last step, or onto points already visited: a fold turns only the
            # parameter, never the whole (s, lam) direction, so this is a cusp or a point
            # where the map is not smooth (the ankle reaching a kink, a scuff boundary).
            branch.status = "reversed"
            branch.reason = (f"the branch came back onto itself at {branch.param} = "
                             f"{prob.value(u):.6g} (cusp or non-smooth map)")
            break
        mu_new = prob.multipliers(G_new)
        psi_new = bifurcation_tests(mu_new)
        try:
            pt_new = prob.point(u_new, mu_new)
        except MapFailure:
            ds /= 2  # the orbit's steps fail at the new point: as a failed corrector
            if ds < ds_min:
                branch.status, branch.reason = "stopped", (
                    f"step size below {ds_min:g} at {branch.param} = {prob.value(u):.6g}")
                break
            continue
        flagged = (pt_new.signature != branch.points[-1].signature
                   or any(psi[w] * psi_new[w] < 0 for w in range(len(BIFURCATION_TYPES))))
        if flagged:
            bad = [(prob.value(x), r) for x in (u, u_new)
                   if (r := _orbit_residual(prob, x)) > ORBIT_FACTOR * tol]
            if bad:
                branch.status = "stopped"
                branch.reason = (
                    "no bifurcation reported: the points bracketing a change of the test "
                    "functions or of the step's events are not orbits ("
                    + ", ".join(f"|P^p(s) - s| = {r:.2g} (1 + |s|) at {branch.param} = {v:.6g}"
                                for v, r in bad)
                    + f", tol {tol:g})")
                break
        sigma = t @ (u_new - u)
        located = []
        # the smooth pieces of the step (0, sigma): one, or two either side of a kink
        pieces = [(0.0, psi, sigma, psi_new)]
        sig_old = branch.points[-1].signature
        if pt_new.signature != sig_old:
            try:
                a, ua, b, ub = _kink(prob, u, t, sigma, sig_old, tol)
                mua = prob.multipliers(prob.G(ua))
                psi_a = bifurcation_tests(mua)
                psi_b = bifurcation_tests(prob.multipliers(prob.G(ub)))
                lam_a, lam_b = prob.value(ua), prob.value(ub)
                jumps = [k for w, k in enumerate(BIFURCATION_TYPES)
                         if psi_a[w] * psi_b[w] < 0]
                note = (f"the step's events change: {_changed(sig_old, prob.orbit(ub)[1])}"
                        + (f"; the {', '.join(jumps)} test function(s) jump in sign across "
                           f"it: a discontinuous bifurcation, not a smooth one" if jumps
                           else ""))
                uua = ua * prob.scale
                branch.bifurcations.append(Bifurcation(
                    "nonsmooth", 0.5 * (lam_a + lam_b), uua[:-1].copy(), mua, prob.p,
                    0.5 * abs(lam_b - lam_a), note))
                located.append((a, prob.point(ua, mua)))
                pieces = [(0.0, psi, a, psi_a), (b, psi_b, sigma, psi_new)]
            except (_NoConvergence, MapFailure, np.linalg.LinAlgError, ParameterError):
                pieces = []  # not resolved: no smooth bifurcation claimed across it
                branch.bifurcations.append(Bifurcation(
                    "nonsmooth", prob.value(u_new), pt_new.state, mu_new, prob.p,
                    abs(prob.value(u_new) - prob.value(u)),
                    f"the step's events change: {_changed(sig_old, pt_new.signature)} "
                    f"(not located)"))
        for lo_s, psi_lo, hi_s, psi_hi in pieces:
            for which, kind in enumerate(BIFURCATION_TYPES):
                if not psi_lo[which] * psi_hi[which] < 0:
                    continue
                try:
                    ub, mub, Gb, acc = _locate(prob, u, t, lo_s, hi_s, which, tol)
                except (_NoConvergence, MapFailure, np.linalg.LinAlgError, ParameterError,
                        _Unlocated):
                    ub, mub, Gb, acc = u_new, mu_new, G_new, math.nan
                if not _genuine(kind, mub):
                    continue
                uub = ub * prob.scale
                bif = Bifurcation(kind, float(uub[-1]), uub[:-1].copy(), mub, prob.p, acc)
                branch.bifurcations.append(bif)
                if math.isnan(acc):
                    continue  # not located: no point of its own, nothing to switch at
                located.append((float(t @ (ub - u)), prob.point(ub, mub)))
                if kind == "period-doubling" and switch and depth > 0:
                    child = _switch(prob, bif, Gb, ds, ds_min, ds_max, max_points, tol,
                                    start, stop, depth, progress)
                    if child is not None:
                        branch.children.append(child)
        # the bifurcation points are points of the branch too, in arclength order
        branch.points.extend(pt for _, pt in sorted(located, key=lambda a: a[0]))
        if until is not None and any(b.type == until for b in branch.bifurcations):
            branch.reason = f"stopped at its first {until} point"
            break
        u, G, mu, psi = u_new, G_new, mu_new, psi_new
        prev_secant = secant
        t = t_new
        branch.points.append(pt_new)
        if progress is not None:
            progress(1)
        if its <= 3:
            ds = min(ds * 1.5, ds_max)
        elif its >= 6:
            ds = max(ds / 2, ds_min)
    else:
        branch.reason = f"{max_points} points"
    if not branch.reason:
        branch.reason = "done"
    return branch


def _switch(prob, bif, G, ds, ds_min, ds_max, max_points, tol, start, stop, depth, progress):
    """Start the doubled branch at a period-doubling point.

    Predictor v* + delta n, n the (scaled) eigenvector of the multiplier -1, corrector with
    n . (v - v*) = delta.
    """
    d = prob.d
    DP = G[:, :d] + np.eye(d)  # scaled coordinates: eigenvectors are scaled too
    w, V = np.linalg.eig(DP)
    i = int(np.argmin(np.abs(w + 1)))
    vec = np.real(V[:, i])
    vec /= np.linalg.norm(vec)
    prob2 = _Problem(prob.map, prob.param, 2 * prob.p, prob.h, prob.scale)
    v_star = np.concatenate((bif.state, [bif.value])) / prob.scale
    normal = np.concatenate((vec, [0.0]))
    child = Branch(prob.param, 2 * prob.p, tuple(prob.map.coords))
    for delta in (1e-3, 3e-3, 1e-2):
        try:
            v2, _ = _correct(prob2, v_star + delta * normal, normal, tol, normal=normal,
                             offset=delta, anchor=v_star)
        except (_NoConvergence, MapFailure, np.linalg.LinAlgError, ParameterError):
            continue
        # a genuine doubled orbit: P^p(s) differs from s
        if np.max(np.abs(prob.F(v2))) > 10 * tol * (1 + np.max(np.abs(v2))):
            G2 = prob2.G(v2)
            t2 = prob2.tangent(G2, normal)
            return _follow(prob2, child, v2, t2, G2, ds, ds_min, ds_max, max_points, tol,
                           start, stop, True, depth - 1, progress)
    child.status, child.reason = "no_switch", f"no doubled branch found at {bif.value:.6g}"
    return child
