"""Two-parameter continuation of fold and period-doubling points of periodic orbits.

Unknowns u = (s, a, b): a point s of a period-p orbit on the section and two parameters
(any two fields of the model's parameters). The codim-1 curve is the solution set of

    H(u) = [ P^p(s; a, b) - s ;  psi(DP^p(s; a, b)) ] = 0,

psi = det(DP^p - I) = prod (mu_i - 1) for a fold, det(DP^p + I) = prod (mu_i + 1) for a
period doubling (``bifurcation_tests``): d + 1 equations in d + 2 unknowns. Each new point
solves H = 0 with t . (u - u_pred) = 0 by Newton (pseudo-arclength, ``continuation``'s
corrector), in the same scaled coordinates as the one-parameter continuation. The
Jacobian of the P^p rows is a central-difference batch of the step map; the psi row
differentiates psi, each psi from the step map's Jacobians at the perturbed points
(``SectionMap.jacobians``, with a 10 times larger step: chosen for the ~1e-6 noise of a
difference Jacobian, which a smaller step would amplify; a StepMap's Jacobians are exact
by default, ~1e-9); the psi of the residual itself comes from the point's Jacobian
(``floquet``: exact, or fourth-order differences with ``jacobian_method="differences"``).

Codim-2 points met on the way are detected by sign changes of a second test function
between consecutive curve points, all from the Jacobian D = DP^p of the point
(``floquet``) and, for the normal-form coefficients, directional differences of P^p:
  fold-flip: a PD curve where a multiplier also passes +1 (psi_fold changes sign), or a
             fold curve where one passes -1 (psi_pd);
  1:2 resonance: on a PD curve a second multiplier reaches -1; 1:1 resonance: on a fold
             curve a second reaches +1. Test: e_{d-1}(D + I) (resp. e_{d-1}(D - I)), the
             sum of the principal (d-1)-minors; on the curve one factor mu_i -+ 1 is zero,
             so it equals prod_{j != i} (mu_j +- 1), but it is a polynomial in D's entries
             (no eigenvalue of a near-defective matrix, whose error is sqrt(noise), enters);
  cusp:      on a fold curve, the fold's quadratic normal-form coefficient
             a = <p, B(q, q)> / 2 (MatCont's cusp test) changes sign; q, p the right and left
             eigenvectors of D for the multiplier 1, |q| = 1, <p, q> = 1, B(q, q) = D^2P^p(q, q);
             q is oriented continuously along the curve (a changes sign with q);
  generalized flip: on a PD curve, the flip's cubic normal-form coefficient
             c = <p, C(q, q, q)> / 6 + <p, B(q, (I - D)^{-1} B(q, q))> / 2 (Kuznetsov,
             Elements of Applied Bifurcation Theory, sec. 5.4 and 8.7; q, p for the multiplier
             -1, normalised as above) changes sign: the period doubling turns from super- to
             subcritical;
  nonsmooth: the orbit's step signature (``continuation.signature``) changes: the curve
             leaves the smooth piece of the map it started on; the curve stops there.
All of it runs in the scaled coordinates (a similarity transform: multipliers unchanged,
the normal-form coefficients' signs unchanged). a and c have poles where <p, q> -> 0 (a
Jordan block: 1:1 on a fold curve, 1:2 on a PD curve) and c where I - D is singular
(fold-flip): a sign change there is that point, not a cusp or generalized flip. It is not
reported when the resonance's own test changes sign on the same step, or when the located
point's |coefficient| exceeds both ends' (a pole, not a root).

Each sign change is located (``_locate2``): regula falsi (``illinois``) on the arclength of
the step from the earlier point along its tangent, every trial point re-solved on the
curve's system H = 0 (the corrector at the curve's tolerance: psi's ~1e-9 noise keeps a
tighter one from converging), its test functions recomputed, until the bracket is below
1e-10 in the arclength (scaled coordinates). ``Codim2.bracket`` is the half-distance of the
final bracket's two trial points in each parameter (a bound on the root finder's part of
the error only; the test function's own error, from the difference Jacobian's ~1e-9 and
the normal-form coefficients' differences, adds to it). A point whose location fails
keeps its linear interpolation and NaN brackets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rimless.analysis.continuation import (
    Bifurcation,
    _changed,
    _correct,
    _NoConvergence,
    bifurcation_tests,
    continue_orbit,
    illinois,
    signature,
)
from rimless.analysis.orbits import FD_STEP, floquet, multiplier_columns
from rimless.analysis.stepmap import (
    MapFailure,
    SectionMap,
    check_analysis,
    check_arclength,
    check_map,
    fd_columns,
    fd_points,
)
from rimless.hybrid.params import ParameterError, real_in, short_repr

__all__ = ["CurvePoint", "Codim2", "Curve", "continue_bifurcation", "CURVE_KINDS",
           "CODIM2_TYPES"]

CURVE_KINDS = {"fold": 0, "period-doubling": 1}
# the codim-2 points each kind of curve tests for (module docstring), and nonsmooth
CODIM2_TYPES = {"fold": ("fold-flip", "1:1 resonance", "cusp"),
                "period-doubling": ("fold-flip", "1:2 resonance", "generalized flip")}
# normal-form coefficients, and the resonances whose poles they share (module docstring)
_POLES = {"cusp": ("1:1 resonance",), "generalized flip": ("fold-flip", "1:2 resonance")}
_PSI_STEP = 10  # the psi row's difference step, in units of h
# The normal-form coefficients' directional differences: step eps along a unit vector of
# the scaled coordinates, fourth-order stencils
#   f2 ~ (-f(2) + 16 f(1) - 30 f(0) + 16 f(-1) - f(-2)) / (12 eps^2),  error eps^4 f^(6) / 90,
#   f3 ~ (-f(3) + 8 f(2) - 13 f(1) + 13 f(-1) - 8 f(-2) + f(-3)) / (8 eps^3),
#                                                                  error 7 eps^4 f^(7) / 120.
# With the map integrated to 1e-10 its noise delta is at most that (the h = 1e-4
# difference Jacobians carry ~1e-6 = delta / h): the stencils' noise is at most
# 64 delta / (12 eps^2) and 44 delta / (8 eps^3). Measured on the compliant wheel (the
# report's curves' starts: the k 800 fold, Table I's PD at slope 0.13), eps = 5e-3, 1e-2,
# 2e-2, 4e-2 give a = -2.713888, -2.713874, -2.713654, -2.710362 and c = 1.32148,
# 1.32118, 1.31697, 1.28388: the differences shrink 16-fold per halving (truncation,
# eps^4), with no sign of noise even at 5e-3. eps = 1e-2: truncation ~1.5e-5 in a and
# ~3e-4 in c (relative 1e-5 and 2e-4; |a| >= 2.3 and |c| >= 0.7 on those curves), noise
# below 5e-6 and 5.5e-4, and the stencil stays within 3e-2 of the orbit (a kink of the
# map within the stencil would spoil it). Polynomials of degree <= 5 (B) and <= 6 (C) are
# differenced exactly.
_NF_STEP = 1e-2
# the codim-2 location: the bracket in the (scaled) arclength it stops at
_CODIM2_XTOL = 1e-10


@dataclass(frozen=True)
class CurvePoint:
    """A point of a codim-1 curve.

    The two parameter ``values`` (param, param2), a point ``state`` of the orbit on the
    section, its multipliers (fourth-order differences, sorted by modulus), the orbit's step
    signature and ``tests``: the values of the codim-2 test functions there
    (``CODIM2_TYPES`` of the curve's kind; module docstring).
    """

    values: tuple[float, float]
    state: np.ndarray
    multipliers: np.ndarray
    period: int
    signature: tuple = ()
    tests: dict = field(default_factory=dict, compare=False)

    def __repr__(self) -> str:
        a, b = self.values
        return f"CurvePoint(values=({a:.6g}, {b:.6g}), period={self.period})"


@dataclass(frozen=True)
class Codim2:
    """A codim-2 point between two curve points.

    Attributes
    ----------
    type : str
        One of ``CODIM2_TYPES`` of the curve's kind, or nonsmooth.
    values : tuple of float
        (param, param2) there.
    state, multipliers : ndarray
        The orbit's section point and multipliers there.
    note : str
        How it was found.
    bracket : tuple of float
        The half-widths in (param, param2) of the final bracket of its location on the curve
        (module docstring; a bound on the root finder's part of the error only), NaN where
        it was not located (``values`` then interpolated linearly between the two curve
        points); for nonsmooth, half the step between the two curve points whose signatures
        differ.
    """

    type: str
    values: tuple[float, float]
    state: np.ndarray
    multipliers: np.ndarray
    note: str = ""
    bracket: tuple[float, float] = (math.nan, math.nan)

    @property
    def located(self) -> bool:
        """Whether the point was located (a finite bracket; never for nonsmooth)."""
        return bool(np.all(np.isfinite(self.bracket))) and self.type != "nonsmooth"

    def __repr__(self) -> str:
        a, b = self.values
        where = "located" if self.located else "not located"
        return f"Codim2({self.type!r}, values=({a:.6g}, {b:.6g}), {where})"


@dataclass
class Curve:
    """A continued fold or period-doubling curve in (param, param2).

    Attributes
    ----------
    kind : str
        "fold" or "period-doubling".
    param, param2 : str
        The two parameters.
    period : int
        The orbit's period.
    coords : tuple of str
        The names of the section coordinates.
    points : list of CurvePoint
        The points in order along it (the start is ``points[start_index]``).
    codim2 : list of Codim2
        The codim-2 points met.
    status, reason : str
        Why each end stopped.
    start_index : int
        The position of the start among ``points``.
    """

    kind: str
    param: str
    param2: str
    period: int
    coords: tuple[str, ...] = ()
    points: list[CurvePoint] = field(default_factory=list)
    codim2: list[Codim2] = field(default_factory=list)
    status: str = "ok"
    reason: str = ""
    start_index: int = 0
    _prob: Any = field(default=None, repr=False, compare=False)

    def __repr__(self) -> str:
        n, m = len(self.points), len(self.codim2)
        parts = [f"kind={self.kind!r}", f"params=({self.param!r}, {self.param2!r})",
                 f"period={self.period}", f"{n} point{'' if n == 1 else 's'}",
                 f"{m} codim-2 point{'' if m == 1 else 's'}"]
        if self.status != "ok":
            parts.append(self.status)
        return f"Curve({', '.join(parts)})"

    def values(self) -> np.ndarray:
        """(n, 2): the curve's (param, param2) values."""
        return np.array([p.values for p in self.points], dtype=float).reshape(-1, 2)

    def crossings(self, value2: float, tol: float = 1e-10) -> list[CurvePoint]:
        """Every point of the curve at param2 = value2 exactly, in curve order.

        Newton on H = 0 with b = value2 from each pair of consecutive curve points that
        brackets value2 (a curve that turns in param2 crosses a value more than once). []
        when none brackets it; a bracket where Newton fails is left out.
        """
        v = self.values()
        prob = self._prob
        out: list[CurvePoint] = []
        for i in range(len(self.points) - 1):
            b0, b1 = v[i, 1], v[i + 1, 1]
            if (b0 - value2) * (b1 - value2) > 0 or (b1 == value2 and i + 2 < len(v)):
                continue  # a point exactly on value2 is taken once, as a bracket's start
            w = 0.0 if b1 == b0 else (value2 - b0) / (b1 - b0)
            p, q = self.points[i], self.points[i + 1]
            u0 = np.concatenate(((1 - w) * p.state + w * q.state,
                                 [(1 - w) * p.values[0] + w * q.values[0], value2]))
            u0 = u0 / prob.scale
            n = np.zeros(u0.size)
            n[-1] = 1.0
            for t in (tol, 1e3 * tol):  # near a codim-2 point psi's zero is ill-conditioned
                try:
                    u, _ = _correct(prob, u0, n, t, max_iter=12, normal=n, offset=0.0,
                                    anchor=u0)
                    out.append(prob.point(u)[0])
                    break
                except (_NoConvergence, MapFailure, np.linalg.LinAlgError):
                    continue
        return out

    def at(self, value2: float, tol: float = 1e-10) -> CurvePoint:
        """The first of ``crossings(value2)``.

        ParameterError when the curve does not reach param2 = value2.
        """
        pts = self.crossings(value2, tol)
        if not pts:
            v = self.values()
            rng = (f"[{v[:, 1].min():.6g}, {v[:, 1].max():.6g}]" if v.size else "(empty)")
            raise ParameterError(f"value2: expected {self.param2} within the curve's range "
                                 f"{rng}, received {value2!r}")
        return pts[0]

    def to_pandas(self, codim2: bool = False):
        """One row per curve point.

        The two parameters, the section point (``{coord}_plus``), ``spectral_radius`` (the
        largest multiplier modulus, named as in ``Orbit`` and ``Branch.to_pandas``), the
        multipliers (``multiplier_columns``), and ``index`` along the curve. ``codim2``:
        then one row per codim-2 point (``index`` NaN), with columns ``codim2`` (its type;
        empty on curve points) and ``bracket_{param}``, ``bracket_{param2}``
        (``Codim2.bracket``; NaN on curve points).
        """
        import pandas as pd

        names = self.coords or tuple(f"s{j}" for j in range(len(self.points[0].state)))
        rows = []
        items: list[tuple[float, Any, Codim2 | None]] = [
            (i, p, None) for i, p in enumerate(self.points)]
        if codim2:
            items += [(math.nan, c, c) for c in self.codim2]
        for i, p, c in items:
            row = {"index": i, "kind": self.kind, "period": self.period,
                   self.param: p.values[0], self.param2: p.values[1]}
            if codim2:
                row.update({"codim2": "" if c is None else c.type,
                            f"bracket_{self.param}": math.nan if c is None else c.bracket[0],
                            f"bracket_{self.param2}": math.nan if c is None else c.bracket[1]})
            row.update(zip((f"{n}_plus" for n in names), map(float, p.state), strict=True))
            row["spectral_radius"] = float(np.max(np.abs(p.multipliers)))
            row.update(multiplier_columns(p.multipliers))
            rows.append(row)
        return pd.DataFrame(rows)


class _Problem2:
    """H(v) of the module docstring in scaled coordinates v = u / scale.

    The section coordinates over 1 + |s_i|, the parameters over their spans.
    """

    def __init__(self, stepmap: SectionMap, kind: str, param: str, param2: str, period: int,
                 h: float, scale: np.ndarray):
        self.map, self.kind, self.which = stepmap, kind, CURVE_KINDS[kind]
        self.param, self.param2, self.p, self.h = param, param2, period, h
        self.d = stepmap.dim
        self.scale = np.asarray(scale, dtype=float)
        self._cache: dict[tuple[float, float], SectionMap] = {}

    def at(self, a: float, b: float) -> SectionMap:
        key = (float(a), float(b))
        m = self._cache.get(key)
        if m is None:
            if len(self._cache) > 256:
                self._cache.clear()
            m = self._cache[key] = self.map.with_params(
                self.map.params.replace(**{self.param: key[0], self.param2: key[1]}))
        return m

    def _split(self, v: np.ndarray):
        u = np.asarray(v, dtype=float) * self.scale
        return u[:self.d], float(u[self.d]), float(u[self.d + 1])

    def _psi(self, D: np.ndarray) -> float:
        return bifurcation_tests(np.linalg.eigvals(D))[self.which]

    def F(self, v: np.ndarray) -> np.ndarray:
        s, a, b = self._split(v)
        m = self.at(a, b)
        r = (m(s, self.p) - s) / self.scale[:self.d]
        return np.concatenate((r, [self._psi(m.jacobian(s, self.p, self.h, order=4))]))

    def G(self, v: np.ndarray) -> np.ndarray:
        """dH/dv from two difference batches.

        The P^p rows from one central-difference batch, the psi row from the Jacobians at the
        points of a second, wider stencil (one ``jacobians`` batch).
        """
        def rows(pts):
            u = pts * self.scale
            return u[:, :self.d], [self.at(a, b).params for a, b in u[:, self.d:]]

        pf = fd_points(v, self.h)
        s, qs = rows(pf)
        P = self.map.evaluate(s, self.p, params=qs)
        dF = fd_columns((P - s) / self.scale[:self.d], v, self.h)
        hp = _PSI_STEP * self.h
        pp = fd_points(v, hp)
        s, qs = rows(pp)
        D = self.map.jacobians(s, self.p, params=qs, h=self.h)
        psi = np.array([[self._psi(Dk)] for Dk in D])
        return np.vstack((dF, fd_columns(psi, v, hp)))

    def tangent(self, G: np.ndarray, prev: np.ndarray) -> np.ndarray:
        t = np.linalg.svd(G)[2][-1]
        return t if t @ prev >= 0 else -t

    def point(self, v: np.ndarray, q_ref: np.ndarray | None = None):
        """The curve point at v, its codim-2 test functions and the eigenvector they used.

        (CurvePoint, tests (``_tests``), the oriented eigenvector q).
        """
        s, a, b = self._split(v)
        m = self.at(a, b)
        mu, D = floquet(m, s, self.p, self.h, order=4)
        r = m.iterate(s, self.p)
        if not r.ok:
            raise MapFailure(r.status, r.reason)
        tests, q = self._tests(m, s, mu, D, q_ref)
        return CurvePoint((a, b), s.copy(), mu, self.p, signature(r.records, m), tests), tests, q

    def _second(self, m: SectionMap, s: np.ndarray, dirs: list[np.ndarray],
                third: bool = False) -> tuple[list[np.ndarray], np.ndarray | None]:
        """Second (and third) directional derivatives of P^p, in scaled coordinates y = s / scale.

        D^2 Q(u, u) for every u of ``dirs`` (Q(y) = P^p(scale y) / scale), and
        D^3 Q(u0, u0, u0) when ``third``; the stencils of ``_NF_STEP`` along u / |u|, one
        ``evaluate`` batch.
        """
        sc, e = self.scale[:self.d], _NF_STEP
        ks = (1, -1, 2, -2, 3, -3) if third else (1, -1, 2, -2)
        units = [u / nrm if (nrm := np.linalg.norm(u)) > 0 else u for u in dirs]
        rows = [s] + [s + k * e * sc * u for u in units for k in ks]
        f = self.map.evaluate(np.array(rows), self.p, params=[m.params] * len(rows)) / sc
        n, out = len(ks), []
        for i, u in enumerate(dirs):
            g = f[1 + i * n:1 + (i + 1) * n]
            d2 = (-(g[2] + g[3]) + 16 * (g[0] + g[1]) - 30 * f[0]) / (12 * e * e)
            out.append(d2 * float(u @ u))
        c3 = None
        if third:
            g = f[1:1 + n]
            c3 = ((-(g[4] - g[5]) + 8 * (g[2] - g[3]) - 13 * (g[0] - g[1])) / (8 * e ** 3)
                  * float(np.linalg.norm(dirs[0])) ** 3)
        return out, c3

    def _tests(self, m: SectionMap, s: np.ndarray, mu: np.ndarray, D: np.ndarray,
               q_ref: np.ndarray | None):
        """The codim-2 test functions of the module docstring at the curve point s, and q.

        With multipliers mu and D = DP^p; q: the unit eigenvector of the multiplier +-1 in
        scaled coordinates, oriented along q_ref when given, else its largest component
        positive.
        """
        psi = bifurcation_tests(mu)
        crit = -1.0 if self.kind == "period-doubling" else 1.0
        A = D * self.scale[None, :self.d] / self.scale[:self.d, None]  # S^-1 D S
        M = A - crit * np.eye(self.d)
        minors = (1.0 if self.d == 1 else
                  float(sum(np.linalg.det(np.delete(np.delete(M, i, 0), i, 1))
                            for i in range(self.d))))
        lam, V = np.linalg.eig(A)
        q = np.real(V[:, int(np.argmin(np.abs(lam - crit)))])
        q = q / np.linalg.norm(q)
        ref = q_ref if q_ref is not None else np.sign(q[int(np.argmax(np.abs(q)))]) * q
        if q @ ref < 0:
            q = -q
        lam_t, W = np.linalg.eig(A.T)
        w = np.real(W[:, int(np.argmin(np.abs(lam_t - crit)))])
        pq = float(w @ q)  # exactly 0 only on an exact Jordan block: no coefficient (NaN)
        pv = w / pq if pq != 0 else None
        if self.kind == "fold":
            (bqq,), _ = self._second(m, s, [q])
            return {"fold-flip": psi[1], "1:1 resonance": minors,
                    "cusp": math.nan if pv is None else 0.5 * float(pv @ bqq)}, q
        (bqq,), cqqq = self._second(m, s, [q], third=True)
        try:
            r = np.linalg.solve(np.eye(self.d) - A, bqq)
        except np.linalg.LinAlgError:  # exactly at a fold-flip: c's pole
            pv = None
        if pv is None or cqqq is None:
            c = math.nan
        else:
            bp, bm = self._second(m, s, [q + r, q - r])[0]
            c = float(pv @ cqqq) / 6 + float(pv @ (0.25 * (bp - bm))) / 2
        return {"fold-flip": psi[0], "1:2 resonance": minors, "generalized flip": c}, q


def _start(stepmap, kind, param, search, period, tol):
    """The first ``kind`` point on the period-``period`` branch over ``search`` (no switching)."""
    br = continue_orbit(stepmap, param, search[0], search[1], period=period, tol=tol,
                        switch=False, until=kind)
    for b in br.bifurcations:
        if b.type == kind:
            return b, br
    return None, br


def continue_bifurcation(stepmap: SectionMap, kind: str, param: str, param2: str,
                         bounds2: tuple[float, float], *, start: Bifurcation | None = None,
                         search: tuple[float, float] | None = None,
                         bounds: tuple[float, float] | None = None, period: int = 1,
                         ds: float | None = None, ds_min: float = 1e-6,
                         ds_max: float | None = None, max_points: int = 100,
                         tol: float = 1e-9, h: float = FD_STEP, progress=None) -> Curve:
    """Follow a fold or period-doubling point of an orbit in two parameters.

    The ``kind`` point of the period-``period`` orbit is followed in (``param``, ``param2``)
    while param2 stays in ``bounds2`` (and param in ``bounds``, when given), in both
    directions from the start.

    Parameters
    ----------
    stepmap : SectionMap
        The map at the other parameters.
    kind : {"fold", "period-doubling"}
        The curve's kind.
    param, param2 : str
        The two fields of the map's params that vary.
    bounds2 : tuple of float
        The range of param2.
    start : Bifurcation, optional
        A point of that kind found by ``continue_orbit`` in ``param`` at the map's param2.
    search : tuple of float, optional
        Without ``start``: (from, to) in ``param``, the branch continued over it to find
        the first such point.
    bounds : tuple of float, optional
        The range of param.
    period : int
        The orbit's period.
    ds : float, optional
        The arclength step in scaled coordinates (param2 over the width of ``bounds2``,
        param over the width of ``bounds`` or ``search``; default 1/40).
    ds_min, ds_max : float, optional
        The bounds the step adapts between (``ds_max`` default 1/15).
    max_points : int
        Points at most, both directions together.
    tol : float
        The corrector's tolerance.
    h : float
        The differences' step, relative to 1 + |s_i|.
    progress : callable, optional
        Called as progress(n) once per new point.

    Returns
    -------
    Curve
        The points, and in ``Curve.codim2`` the codim-2 points met (``CODIM2_TYPES``,
        nonsmooth), each located on the curve with its bracket (module docstring), in order
        of param2.
    """
    check_map(stepmap)
    check_analysis(tol=tol, h=h, max_points=max_points, period=period, progress=progress)
    check_arclength(ds, ds_min, ds_max)
    for opt, pair in (("bounds2", bounds2), ("search", search), ("bounds", bounds)):
        if pair is None and opt != "bounds2":
            continue
        if not isinstance(pair, (tuple, list, np.ndarray)) or len(pair) != 2:
            raise ParameterError(f"{opt}: expected two numbers (from, to), received "
                                 f"{short_repr(pair)}")
        for x in pair:
            real_in(opt, x)
    if start is not None and not isinstance(start, Bifurcation):
        raise ParameterError(f"start: expected a Bifurcation of continue_orbit or None, "
                             f"received {short_repr(start)}")
    names = type(stepmap.params).field_names()
    for opt, nm in (("param", param), ("param2", param2)):
        if nm not in names:
            raise ParameterError(f"{opt}: expected one of {', '.join(names)}, received {nm!r}")
    if param == param2:
        raise ParameterError(f"param2: expected a parameter other than {param!r}, received "
                             f"{param2!r}")
    if not isinstance(kind, str) or kind not in CURVE_KINDS:
        raise ParameterError(f"kind: expected one of {', '.join(CURVE_KINDS)}, received "
                             f"{kind!r}")
    if isinstance(max_points, bool) or not isinstance(max_points, int) or max_points < 2:
        raise ParameterError(f"max_points: expected an integer >= 2, received {max_points!r}")
    lo2, hi2 = sorted(float(x) for x in bounds2)
    if not (math.isfinite(lo2) and math.isfinite(hi2)) or lo2 == hi2:
        raise ParameterError(f"bounds2: expected two different finite values, received "
                             f"{bounds2!r}")
    b0 = float(getattr(stepmap.params, param2))
    if not lo2 <= b0 <= hi2:
        raise ParameterError(f"bounds2: expected a range holding the start's {param2} = "
                             f"{b0:g}, received [{lo2:g}, {hi2:g}]")
    curve = Curve(kind, param, param2, period, tuple(stepmap.coords))
    if start is None:
        if search is None:
            raise ParameterError("search: expected (from, to) in param to find the start, "
                                 "or a start, received neither")
        start, br = _start(stepmap, kind, param, search, period, tol)
        if start is None:
            curve.status = "no_start"
            curve.reason = (f"no {kind} point on the period-{period} branch over {param} in "
                            f"[{search[0]:g}, {search[1]:g}] at {param2} = {b0:g} "
                            f"({br.status}: {br.reason})")
            return curve
    if start.type != kind:
        raise ParameterError(f"start: expected a {kind} point, received a {start.type} point")
    period = start.period
    curve.period = period
    span1 = (abs(bounds[1] - bounds[0]) if bounds is not None else
             abs(search[1] - search[0]) if search is not None else
             max(abs(start.value), 1e-3))
    lo1, hi1 = (sorted(bounds) if bounds is not None else (-math.inf, math.inf))
    scale = np.concatenate((1.0 + np.abs(start.state), [span1, hi2 - lo2]))
    prob = _Problem2(stepmap, kind, param, param2, period, h, scale)
    curve._prob = prob
    ds = 1 / 40 if ds is None else ds
    ds_max = 1 / 15 if ds_max is None else ds_max
    v0 = np.concatenate((start.state, [start.value, b0])) / scale
    try:
        e = np.zeros(v0.size)
        e[-1] = 1.0
        # onto the curve at exactly b0 (the start was located on a branch to ~1e-10)
        v0, _ = _correct(prob, v0, e, tol, max_iter=12, normal=e, offset=0.0, anchor=v0)
        G0 = prob.G(v0)
        p0, tests0, q0 = prob.point(v0)
    except (_NoConvergence, MapFailure, np.linalg.LinAlgError) as exc:
        curve.status = "no_start"
        curve.reason = f"the {kind} system did not converge at the start ({exc or 'Newton'})"
        return curve
    t0 = prob.tangent(G0, e)
    halves, reasons = [], []
    budget = max_points - 1
    for sign in (1.0, -1.0):
        n = budget // 2 + (budget % 2 if sign > 0 else 0)
        pts, why = _follow2(prob, curve, v0, sign * t0, (p0, tests0, q0), ds, ds_min,
                            ds_max, n, tol, (lo1, hi1), (lo2, hi2), progress)
        halves.append(pts)
        reasons.append(f"{'increasing' if sign > 0 else 'decreasing'} {param2}: {why}")
    curve.points = halves[1][::-1] + [p0] + halves[0]
    curve.start_index = len(halves[1])
    curve.reason = "; ".join(reasons)
    curve.codim2.sort(key=lambda c: c.values[1])
    return curve


def _follow2(prob, curve, v, t, start, ds, ds_min, ds_max, n, tol, box1, box2, progress):
    """Up to n new points from v along t (``start``: the point at v, its tests and q).

    Returns them and why it stopped.
    """
    out: list[CurvePoint] = []
    p, tests, q = start
    while len(out) < n:
        try:
            v_new, its = _correct(prob, v + ds * t, t, tol, max_iter=10)
            G_new = prob.G(v_new)
            p_new, tests_new, q_new = prob.point(v_new, q)
        except (_NoConvergence, MapFailure, np.linalg.LinAlgError, ParameterError) as exc:
            ds /= 2
            if ds < ds_min:
                return out, (f"step size below {ds_min:g} at ({p.values[0]:.6g}, "
                             f"{p.values[1]:.6g})" + (f" ({exc})" if str(exc) else ""))
            continue
        t_new = prob.tangent(G_new, t)
        if t_new @ t < 0.9 and ds > 4 * ds_min:
            ds /= 2  # turned by more than ~25 degrees: retry shorter
            continue
        a, b = p_new.values
        if p_new.signature != p.signature:
            curve.codim2.append(Codim2(
                "nonsmooth", tuple(0.5 * np.add(p.values, p_new.values)), p_new.state,
                p_new.multipliers,
                f"the step's events change: {_changed(p.signature, p_new.signature)}",
                tuple(0.5 * np.abs(np.subtract(p_new.values, p.values)))))
            return out, (f"left the smooth piece of the map between ({p.values[0]:.6g}, "
                         f"{p.values[1]:.6g}) and ({a:.6g}, {b:.6g})")
        if not (box1[0] <= a <= box1[1] and box2[0] <= b <= box2[1]):
            return out, f"left the parameter box at ({a:.6g}, {b:.6g})"
        changed = [k for k, f0 in tests.items() if f0 * tests_new[k] < 0]
        for name in changed:
            if any(r in changed for r in _POLES.get(name, ())):
                continue  # the coefficient's pole at that resonance, not a root
            c2 = _locate2(prob, v, t, v_new, name, (p, tests, q), (p_new, tests_new, q_new),
                          tol)
            if c2 is not None:
                curve.codim2.append(c2)
        out.append(p_new)
        if progress is not None:
            progress(1)
        v, p, t, tests, q = v_new, p_new, t_new, tests_new, q_new
        if its <= 3:
            ds = min(ds * 1.5, ds_max)
        elif its >= 7:
            ds = max(ds / 2, ds_min)
    return out, f"{n} points"


def _locate2(prob, v_a, t_a, v_b, name, end_a, end_b, tol) -> Codim2 | None:
    """The root of the test function ``name`` between the curve points v_a and v_b.

    v_a at arclength 0 along t_a, ``end_a``, ``end_b``: their (point, tests, q).
    ``illinois`` on the arclength, each trial re-solved on H = 0 (module docstring).
    Unlocated (a trial failing): the linear interpolation, NaN brackets. None: a normal-form
    coefficient's sign change that is a pole (|coefficient| at the located point above both
    ends').
    """
    q_a = end_a[2]

    def fun(sig, _lo, _hi):
        try:
            u = _correct(prob, v_a + sig * t_a, t_a, tol, max_iter=10)[0]
            pt, tests, _ = prob.point(u, q_a)
        except (_NoConvergence, MapFailure, np.linalg.LinAlgError, ParameterError):
            return None
        return tests[name], (sig, pt, tests)

    def done(lo, hi, last):
        return abs(hi[0] - lo[0]) <= _CODIM2_XTOL

    (p, tests, _), (p_new, tests_new, _) = end_a, end_b
    f0, f1 = tests[name], tests_new[name]
    sigma = float(t_a @ (v_b - v_a))
    ends = ((0.0, p, tests), (sigma, p_new, tests_new))
    res = illinois(fun, 0.0, sigma, f0, f1, *ends, done)
    if res is None:
        w = f0 / (f0 - f1)
        return Codim2(name, tuple((1 - w) * np.array(p.values) + w * np.array(p_new.values)),
                      (1 - w) * p.state + w * p_new.state, p_new.multipliers,
                      "sign change of its test function; not located (a trial point "
                      "failed): linearly interpolated between two curve points")
    last, lo, hi = res
    _, pt, tst = ends[1] if last is None else last[1]
    if name in _POLES and abs(tst[name]) > min(abs(f0), abs(f1)):
        return None
    half = (0.0, 0.0) if last is not None and last[0] == 0.0 else tuple(
        0.5 * abs(x - y) for x, y in zip(hi[1].values, lo[1].values, strict=True))
    return Codim2(name, pt.values, pt.state, pt.multipliers,
                  "sign change of its test function, located on the curve by regula "
                  "falsi", half)
