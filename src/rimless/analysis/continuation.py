"""Pseudo-arclength continuation of periodic orbits in any model parameter.

Unknowns u = (s, lam): a point s of a period-p orbit on the section and the parameter.
F(u) = P^p(s; lam) - s = 0 defines a curve; each new point solves F = 0 together with
t . (u - u_pred) = 0 (t the unit tangent, u_pred = u + ds t) by Newton with a
central-difference Jacobian G = [DP^p - I, dF/dlam]. The branch is followed through folds
and through loss of stability.

Bifurcations are sign changes of test functions along the branch:
  fold (a real multiplier through +1):        psi_f = det(DP^p - I)
  period doubling (a real multiplier through -1): psi_pd = det(DP^p + I)
A complex pair contributes |mu - 1|^2 > 0 (resp. |mu + 1|^2) to these products, so a pair
that turns real (or a Neimark-Sacker crossing) changes neither sign and is never flagged.
Each sign change is located by regula falsi on the arclength. At a period-doubling point
the doubled branch (a fixed point of P^2p) leaves with tangent (v, 0), v the eigenvector of
the multiplier -1; it is computed by a corrector with the constraint v . (s - s*) = delta
and then continued like any branch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rimless.analysis.orbits import FD_STEP, find_orbit, multiplier_columns
from rimless.analysis.stepmap import MapFailure, SectionMap, fd_columns, fd_points
from rimless.hybrid.params import ParameterError

__all__ = ["BranchPoint", "Bifurcation", "Branch", "continue_orbit"]


@dataclass(frozen=True)
class BranchPoint:
    """``state``: a point of the orbit on the section; ``orbit``: all p points (p x d)."""

    value: float
    state: np.ndarray
    multipliers: np.ndarray
    period: int
    orbit: np.ndarray | None = None

    @property
    def stable(self) -> bool:
        return bool(np.all(np.abs(self.multipliers) < 1.0))


@dataclass(frozen=True)
class Bifurcation:
    type: str  # "fold" | "period-doubling"
    value: float
    state: np.ndarray
    multipliers: np.ndarray
    period: int


@dataclass
class Branch:
    """A continued branch: points in order, the bifurcations found on it, and the branches
    that were switched onto at its period-doubling points (``children``). ``coords``: the
    names of the section coordinates (the step map's; s0, s1, ... when empty)."""

    param: str
    period: int
    coords: tuple[str, ...] = ()
    points: list[BranchPoint] = field(default_factory=list)
    bifurcations: list[Bifurcation] = field(default_factory=list)
    children: list[Branch] = field(default_factory=list)
    status: str = "ok"
    reason: str = ""

    def all_branches(self) -> list[Branch]:
        out = [self]
        for c in self.children:
            out += c.all_branches()
        return out

    def to_pandas(self):
        """One row per point of this branch and of every child branch: the parameter, the
        period, stability, the multipliers (``mu1_re``, ``mu1_im``, ``mu1_abs``, ...;
        ``multiplier_columns``) and every point of the orbit, ``{coord}_plus_{i}`` for
        i = 0 .. period - 1 (the section coordinates, named as in ``simulate_batch``; NaN
        past a row's period)."""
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
    and test functions are unchanged."""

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
        """dF/dv by central differences: the 2 (d + 1) perturbed points (the parameter's
        among them) as one batch of the step map."""
        pts = fd_points(v, self.h)
        u = pts * self.scale
        s = u[:, :-1]
        P = self.map.evaluate(s, self.p, params=[self.at(lam).params for lam in u[:, -1]])
        return fd_columns((P - s) / self.scale[:-1], v, self.h)

    def tangent(self, G: np.ndarray, prev: np.ndarray) -> np.ndarray:
        t = np.linalg.svd(G)[2][-1]
        return t if t @ prev >= 0 else -t

    def orbit(self, v: np.ndarray) -> np.ndarray:
        u = v * self.scale
        s = u[:-1]
        if self.p == 1:
            return s[None, :].copy()
        r = self.at(u[-1]).iterate(s, self.p - 1)
        return np.vstack((s[None, :], r.states))

    def point(self, v: np.ndarray, mu: np.ndarray) -> BranchPoint:
        u = v * self.scale
        return BranchPoint(float(u[-1]), u[:-1].copy(), mu, self.p, self.orbit(v))

    def value(self, v: np.ndarray) -> float:
        return float(v[-1] * self.scale[-1])

    def multipliers(self, G: np.ndarray) -> np.ndarray:
        mu = np.linalg.eigvals(G[:, :self.d] + np.eye(self.d))
        return mu[np.argsort(-np.abs(mu), kind="stable")]


def _tests(mu: np.ndarray) -> tuple[float, float]:
    return float(np.prod(mu - 1).real), float(np.prod(mu + 1).real)


class _NoConvergence(Exception):
    pass


def _correct(prob: _Problem, u_pred: np.ndarray, t: np.ndarray, tol: float,
             max_iter: int = 8, normal: np.ndarray | None = None, offset: float = 0.0,
             anchor: np.ndarray | None = None):
    """Newton on [F(u); n . (u - anchor) - offset] (n = t, anchor = u_pred by default)."""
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


def _locate(prob, u_a, t_a, psi_a, sigma_b, which, tol):
    """Regula falsi (Illinois) on the arclength sigma in (0, sigma_b) for psi[which] = 0."""
    lo, hi = 0.0, sigma_b
    f_lo = psi_a[which]
    # the far end again, from the same corrector as the trial points
    u, _ = _correct(prob, u_a + hi * t_a, t_a, tol)
    G = prob.G(u)
    mu = prob.multipliers(G)
    f_hi = _tests(mu)[which]
    side = 0
    for _ in range(40):
        if f_hi == f_lo:
            break
        sig = hi - f_hi * (hi - lo) / (f_hi - f_lo)
        u, _ = _correct(prob, u_a + sig * t_a, t_a, tol)
        G = prob.G(u)
        mu = prob.multipliers(G)
        f = _tests(mu)[which]
        if abs(hi - lo) < 1e-10 * (1 + abs(sig)) or f == 0.0:
            break
        if (f > 0) == (f_hi > 0):
            hi, f_hi = sig, f
            if side == -1:
                f_lo /= 2
            side = -1
        else:
            lo, f_lo = sig, f
            if side == 1:
                f_hi /= 2
            side = 1
    return u, mu, G


def continue_orbit(stepmap: SectionMap, param: str, start: float, stop: float, *,
                   period: int = 1, guess: np.ndarray | None = None,
                   ds: float | None = None, ds_min: float | None = None,
                   ds_max: float | None = None, max_points: int = 200, tol: float = 1e-9,
                   h: float = FD_STEP, switch: bool = True, depth: int = 1,
                   progress=False) -> Branch:
    """Follow the period-``period`` orbit from ``param = start`` towards ``stop``.

    ``guess``: a section point near the orbit at ``start`` (default: brute force).
    ``ds``: initial arclength step in scaled coordinates (section coordinates over
    1 + |s_i|, the parameter over |stop - start|; default 1/50); steps adapt between
    ``ds_min`` and ``ds_max`` (default 1e-7 and 1/25).
    At every period-doubling point the doubled branch is continued too (``switch``), to
    ``depth`` levels. ``progress``: True shows a tqdm bar of the points computed; a
    callable(n_points) is called instead for every new point.
    """
    if not isinstance(param, str) or param not in type(stepmap.params).field_names():
        raise ParameterError(f"param: expected one of "
                             f"{', '.join(type(stepmap.params).field_names())}, received {param!r}")
    if isinstance(max_points, bool) or not isinstance(max_points, int) or max_points < 2:
        raise ParameterError(f"max_points: expected an integer >= 2, received {max_points!r}")
    if not (math.isfinite(start) and math.isfinite(stop)) or start == stop:
        raise ParameterError(f"range: expected two different finite values, received "
                             f"{start!r}, {stop!r}")
    span = abs(stop - start)
    # arclength in scaled coordinates: the parameter's span counts 1
    ds = 1 / 50 if ds is None else ds
    ds_max = 1 / 25 if ds_max is None else ds_max
    ds_min = 1e-7 if ds_min is None else ds_min
    m0 = stepmap.with_param(param, start)
    if guess is None:
        guess, _ = m0.guess(period)
    orb = find_orbit(m0, guess, period, tol=1e-11, multipliers=False)
    branch = Branch(param, period, tuple(stepmap.coords))
    if not orb.converged:
        branch.status = "no_start"
        branch.reason = f"no period-{period} orbit at {param} = {start}: {orb.reason}"
        return branch
    scale = np.concatenate((1.0 + np.abs(orb.fixed_point), [span]))
    prob = _Problem(stepmap, param, period, h, scale)
    v = np.concatenate((orb.fixed_point, [start])) / scale
    G = prob.G(v)
    e = np.zeros(v.size)
    e[-1] = math.copysign(1.0, stop - start)
    t = prob.tangent(G, e)
    if progress is True:
        from tqdm.auto import tqdm

        with tqdm(unit="point", desc=f"continuing in {param}") as bar:
            return _follow(prob, branch, v, t, G, ds, ds_min, ds_max, max_points, tol, start,
                           stop, switch, depth, bar.update)
    return _follow(prob, branch, v, t, G, ds, ds_min, ds_max, max_points, tol, start, stop,
                   switch, depth, progress or None)


def _follow(prob, branch, u, t, G, ds, ds_min, ds_max, max_points, tol, start, stop, switch,
            depth, progress):
    lo, hi = min(start, stop), max(start, stop)
    mu = prob.multipliers(G)
    branch.points.append(prob.point(u, mu))
    psi = _tests(mu)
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
        psi_new = _tests(mu_new)
        sigma = t @ (u_new - u)
        located = []
        for which, kind in ((0, "fold"), (1, "period-doubling")):
            if psi[which] * psi_new[which] < 0:
                try:
                    ub, mub, Gb = _locate(prob, u, t, psi, sigma, which, tol)
                except (_NoConvergence, MapFailure, np.linalg.LinAlgError, ParameterError):
                    ub, mub, Gb = u_new, mu_new, G_new
                uub = ub * prob.scale
                bif = Bifurcation(kind, float(uub[-1]), uub[:-1].copy(), mub, prob.p)
                branch.bifurcations.append(bif)
                located.append((float(t @ (ub - u)), prob.point(ub, mub)))
                if kind == "period-doubling" and switch and depth > 0:
                    child = _switch(prob, bif, Gb, ds, ds_min, ds_max, max_points, tol,
                                    start, stop, depth, progress)
                    if child is not None:
                        branch.children.append(child)
        # the bifurcation points are points of the branch too, in arclength order
        branch.points.extend(pt for _, pt in sorted(located, key=lambda a: a[0]))
        u, G, mu, psi = u_new, G_new, mu_new, psi_new
        prev_secant = secant
        t = t_new
        branch.points.append(prob.point(u, mu))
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
    """Start the doubled branch at a period-doubling point: predictor v* + delta n, n the
    (scaled) eigenvector of the multiplier -1, corrector with n . (v - v*) = delta."""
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
