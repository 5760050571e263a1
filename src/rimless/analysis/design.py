"""Inverse gait design: the parameter value that gives a target speed, step period or length.

On a branch of periodic gaits: the period-p branch is continued in the varied parameter
over [from, to] (``continue_orbit``, no branch switching); at every point the gait's
measure is computed from one run of the orbit's p steps (the engine's generic per-step
records):

    speed       = sum step_length / sum step_period    [m/s]  (mean over the orbit)
    step_period = sum step_period / p                  [s]
    step_length = sum step_length / p                  [m]

Sign changes of measure - target between consecutive branch points bracket the solutions;
each is refined by regula falsi (Illinois, ``continuation.illinois``) on the parameter, the
orbit re-converged by Newton at every trial value, until the measure is within ``tol`` (1 +
|target|) of the target. Every solution comes with its orbit, multipliers and stability;
stable ones are listed first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rimless.analysis.continuation import continue_orbit, illinois
from rimless.analysis.orbits import Orbit, find_orbit
from rimless.analysis.stepmap import MapFailure, SectionMap, check_analysis, check_map
from rimless.hybrid.params import ParameterError, real_in, short_repr

__all__ = ["QUANTITIES", "DesignSolution", "Design", "design_gait", "gait_measure",
           "parse_target"]

QUANTITIES = {"speed": "m/s", "step_period": "s", "step_length": "m"}


def gait_measure(stepmap: SectionMap, s: np.ndarray, period: int, quantity: str) -> float:
    """The measure (module docstring) of the period-``period`` orbit through s."""
    r = stepmap.iterate(s, period)
    if not r.ok:
        raise MapFailure(r.status, r.reason)
    T = float(np.sum(r.records["step_period"]))
    L = float(np.sum(r.records["step_length"]))
    return {"speed": L / T, "step_period": T / period, "step_length": L / period}[quantity]


@dataclass(frozen=True)
class DesignSolution:
    """One parameter ``value`` whose gait has the measure ``achieved`` (the target to ``tol``).

    ``orbit``: its orbit (Newton, with multipliers).
    """

    value: float
    achieved: float
    orbit: Orbit

    @property
    def stable(self) -> bool:
        """Whether its orbit is stable."""
        return self.orbit.stable


@dataclass
class Design:
    """The answer of ``design_gait``.

    Attributes
    ----------
    quantity : str
        The measure (``QUANTITIES``).
    target : float
        Its target.
    param : str
        The parameter varied.
    period : int
        The gait's period.
    status : str
        ``found`` (a stable solution), ``unstable_only``, ``not_reached`` (the measure stays
        on one side of the target over the branch: its range is ``measure_range``) or
        ``no_branch``; ``reason`` says more.
    solutions : list of DesignSolution
        Stable first.
    measure_range : tuple of float
        The measure's range over the branch.
    """

    quantity: str
    target: float
    param: str
    period: int
    status: str = "not_reached"
    reason: str = ""
    solutions: list[DesignSolution] = field(default_factory=list)
    measure_range: tuple[float, float] = (math.nan, math.nan)

    @property
    def best(self) -> DesignSolution | None:
        """The first solution (stable where there is one), or None."""
        return self.solutions[0] if self.solutions else None


def design_gait(stepmap: SectionMap, quantity: str, target: float, vary: str,
                start: float, stop: float, *, period: int = 1, guess: np.ndarray | None = None,
                tol: float = 1e-10, max_points: int = 200) -> Design:
    """Find the values of ``vary`` where the gait's ``quantity`` equals ``target``.

    On the period-``period`` branch over [start, stop] (module docstring); the other
    parameters are the map's.

    Parameters
    ----------
    stepmap : SectionMap
        The map at the other parameters.
    quantity : str
        One of ``QUANTITIES``: speed, step_period or step_length.
    target : float
        Its target, > 0 [the model's units].
    vary : str
        The field of the map's params to vary.
    start, stop : float
        Its range.
    period : int
        The gait's period.
    guess : ndarray, optional
        A section point near the orbit at ``start`` (default: brute force).
    tol : float
        The measure's tolerance, relative to 1 + |target|.
    max_points : int
        Points of the branch at most.

    Returns
    -------
    Design
        The solutions, stable first, and the status.
    """
    check_map(stepmap)
    check_analysis(tol=tol, max_points=max_points, period=period)
    if not isinstance(vary, str) or vary not in type(stepmap.params).field_names():
        raise ParameterError(f"vary: expected one of "
                             f"{', '.join(type(stepmap.params).field_names())}, received "
                             f"{short_repr(vary)}")
    if not isinstance(quantity, str) or quantity not in QUANTITIES:
        raise ParameterError(f"quantity: expected one of {', '.join(QUANTITIES)}, received "
                             f"{quantity!r}")
    real_in("target", target, 0, lo_open=True, unit=f" (a {quantity})")
    out = Design(quantity, float(target), vary, period)
    br = continue_orbit(stepmap, vary, start, stop, period=period, guess=guess,
                        max_points=max_points, switch=False)
    if br.status == "no_start" or len(br.points) < 2:
        out.status, out.reason = "no_branch", f"no branch to search: {br.reason}"
        return out
    pts = [p for p in br.points if p.period == period]
    q = np.array([gait_measure(stepmap.with_param(vary, p.value), p.state, period, quantity)
                  for p in pts])
    out.measure_range = (float(q.min()), float(q.max()))
    g = q - target
    for i in np.flatnonzero(g[:-1] * g[1:] <= 0):
        a, b = pts[i], pts[i + 1]
        if g[i] == 0 and i > 0 and g[i - 1] * g[i] <= 0:
            continue  # a branch point exactly on the target: found from the bracket before
        sol = _refine(stepmap, vary, period, quantity, target, a, b, g[i], g[i + 1], tol)
        if sol is not None:
            out.solutions.append(sol)
    out.solutions.sort(key=lambda x: (not x.stable, x.value))
    if not out.solutions:
        out.reason = (f"the {quantity} of the period-{period} branch over {vary} in "
                      f"[{start:g}, {stop:g}] ({br.reason}) ranges over "
                      f"[{q.min():.6g}, {q.max():.6g}] {QUANTITIES[quantity]}")
    elif out.solutions[0].stable:
        out.status = "found"
        out.reason = f"{len(out.solutions)} solution(s), the first stable"
    else:
        out.status = "unstable_only"
        out.reason = f"{len(out.solutions)} solution(s), none stable"
    return out


def _refine(m, vary, period, quantity, target, a, b, ga, gb, tol):
    """``illinois`` on the parameter between two branch points.

    The orbit re-converged by Newton at every trial value from the interpolation of the
    bracket ends' orbits.
    """

    def fun(lam, lo, hi):
        w = 0.0 if hi[0] == lo[0] else (lam - lo[0]) / (hi[0] - lo[0])
        mm = m.with_param(vary, lam)
        o = find_orbit(mm, (1 - w) * lo[1] + w * hi[1], period, tol=1e-11)
        if not o.converged:
            return None
        try:
            g = gait_measure(mm, o.fixed_point, period, quantity) - target
        except MapFailure:
            return None
        return g, (float(lam), o.fixed_point, DesignSolution(float(lam), g + target, o))

    def done(lo, hi, last):
        return last is not None and (abs(last[0]) <= tol * (1 + abs(target))
                                     or abs(hi[0] - lo[0]) <= 1e-14 * (1 + abs(last[1][0])))

    res = illinois(fun, a.value, b.value, ga, gb, (a.value, a.state, None),
                   (b.value, b.state, None), done)
    return None if res is None or res[0] is None else res[0][1][2]


def parse_target(text: str) -> tuple[str, float]:
    """``speed=1.0`` -> ("speed", 1.0); ParameterError on anything else."""
    name, sep, val = str(text).partition("=")
    try:
        v = float(val)
    except ValueError:
        v = math.nan
    if not sep or name.strip() not in QUANTITIES or not math.isfinite(v):
        raise ParameterError(f"target: expected NAME=VALUE with NAME one of "
                             f"{', '.join(QUANTITIES)}, received {text!r}")
    return name.strip(), v

