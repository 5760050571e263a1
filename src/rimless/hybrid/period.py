"""Gait classification on the post-impact Poincare section (``docs/model.md``, "Gait classes").

The classifier judges the *trailing window*, the last ``W = opts.steps_needed`` steps of a
run (default 3 p_max), never every step since the transient: a longer run can only move
the window further into the converged tail, so it never makes a period harder to find.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from rimless.hybrid.options import PeriodOptions
from rimless.hybrid.params import ParameterError

__all__ = ["GaitClass", "classify_gait", "detect_period", "judge_chaos", "KINDS", "Z_CHAOS"]

KINDS = ("periodic", "aperiodic", "not_converged", "too_short", "failed")

# A difference counts as contracting only if its fitted factor per step is below RHO_MAX:
# slower contraction gains less than a decade in 2e4 steps (over an hour of walking), far
# beyond any extension, and it keeps differences that settle on a nonzero limit (the
# period-1 differences of a converged period-2 gait drift by ~tol over the window, a
# factor 1 - O(tol) per step) from counting as contracting.
RHO_MAX = 1.0 - 1e-4
# ... and only if the fitted slope is Z_SIGNIFICANT standard errors below 0, or
# Z_STRONG standard errors below 0 with a fitted decay of STRONG_DECADES decades over the
# window. A geometric decay fits log d_k to rounding, a chaotic tail scatters log d_k by
# O(1); with 8 values of p per window and neighbouring d_k correlated, a t-test at 3 alone
# flags a fifth of chaotic windows. Measured with the phase-wise fit (``_loglinear``): the
# model's slowly converging tails at rd 0.045, k 800, c 2.5 (slopes 0.08 .. 0.17, 30 s)
# reach t = -35 to -2e7; a fast one with a complex multiplier (slope 0.0917, 0.74 per step,
# P^4 multiplier 0.07 +- 0.27j) only t = -8.0, over 2.4 decades: the second test catches it.
# Of the windows of the logistic map (r = 3.6 .. 4) 0.3 - 2.9 %, of the model's chaotic
# tails (slopes 0.062 .. 0.079, 300 s) 0 - 5 % pass either test: such a window costs an
# extension, and at the bound it is reported not_converged (a "cannot tell", never a
# period).
Z_SIGNIFICANT = 8.0
Z_STRONG = 5.0
STRONG_DECADES = 2.0
# Differences below FLOOR_FACTOR tol count as converged and are left out of the fit (an
# exact cycle has d_k = 0, and log 0 is no data).
FLOOR_FACTOR = 1e-3
# |mu| at or above this is reported as "converging slowly" (1 % of a deviation left after
# some 40 periods or more).
SLOW_MULTIPLIER = 0.9
# A settled tail is aperiodic (chaotic) only when its largest Lyapunov exponent is above 0
# by more than Z_CHAOS standard errors (the caller's chaos test: rimless.analysis.LYAPUNOV,
# batch means over 10 blocks, so the ratio is t-distributed with 9 degrees of freedom: a
# tail with a true exponent <= 0 passes with probability below 0.8 %). A quasi-periodic
# tail (exponent 0) or a tail still converging slowly (exponent log|mu| / p < 0) fails it
# and stays not_converged: "cannot tell", never a claim of chaos.
Z_CHAOS = 3.0
# what a settled tail's reason says until a chaos test judges it (judge_chaos replaces it)
_UNJUDGED = "; aperiodic only with a largest Lyapunov exponent above 0 beyond its uncertainty"


@dataclass(frozen=True)
class GaitClass:
    """The class of a gait, from the trailing window of its post-impact sections.

    ``kind``: ``periodic`` (period ``period``), ``aperiodic`` (settled, no period <= p_max,
    and chaotic by the chaos test passed in: ``judge_chaos``),
    ``not_converged`` (the tail still contracts), ``too_short`` (fewer than the window's
    steps after the transient), ``failed`` (the run fell or failed: no gait to classify;
    ``GaitClass.failed``: a result's ``gait`` is always one of these). ``contraction``: the
    fitted contraction factor per step of the tail's differences |s_{k+p} - s_k| (None
    when no difference contracts).
    ``candidate``: the period the tail converges towards (not_converged) or has (periodic).
    ``confirmed``: the shooting confirmation (None when not run); ``multiplier``: the
    slowest (largest-modulus) Floquet multiplier of P^period of the orbit shooting found.
    ``settled``: the tail has no period <= p_max and does not contract (the candidate for
    ``aperiodic``, which only a chaos test passed to ``simulate``/``simulate_batch`` grants:
    ``judge_chaos``); ``lyapunov``, ``lyapunov_stderr``: that test's largest Lyapunov
    exponent and its standard error [per step] (None when not run).
    """

    kind: str
    period: int | None
    contraction: float | None
    reason: str
    confirmed: bool | None = None
    multiplier: complex | None = None
    candidate: int | None = None
    settled: bool = False
    lyapunov: float | None = None
    lyapunov_stderr: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ParameterError(f"kind: expected one of {', '.join(KINDS)}, received "
                                 f"{self.kind!r}")

    @classmethod
    def failed(cls, status: object) -> GaitClass:
        """The class of a run that ended with ``status`` (not ``ok``): no gait, no period."""
        return cls("failed", None, None, f"no period: {status}")

    def with_(self, **kw) -> GaitClass:
        """A copy with the fields ``kw`` changed."""
        return replace(self, **kw)

    def describe(self, t_final: float | None = None) -> str:
        """One line for summaries.

        E.g. "period 1 (confirmed; slowest multiplier -0.98, converging slowly)" or "not
        converged (contraction 0.97 per step after 50 s)"; ``t_final`` [s], when given, says
        after how long.
        """
        notes = []
        if self.confirmed is not None:
            notes.append("confirmed" if self.confirmed else "not confirmed")
        if self.multiplier is not None:
            mu = self.multiplier
            txt = f"{mu.real:.4g}" if abs(mu.imag) < 1e-12 else f"{mu.real:.4g}{mu.imag:+.4g}j"
            notes.append(f"slowest multiplier {txt}"
                         + (", converging slowly" if abs(mu) >= SLOW_MULTIPLIER else ""))
        if self.lyapunov is not None:
            se = self.lyapunov_stderr if self.lyapunov_stderr is not None else math.nan
            notes.append(f"largest Lyapunov exponent {self.lyapunov:.3g} +- {se:.2g} per step"
                         + ("" if self.kind == "aperiodic" else
                            ", not above 0 beyond its uncertainty"))
        if self.kind == "periodic":
            head = f"period {self.period}"
        elif self.kind == "failed":
            return f"no gait ({self.reason.removeprefix('no period: ')}: the run failed)"
        elif self.kind == "not_converged":
            head = "not converged"
            c = (f"contraction {self.contraction:.4g} per step" if self.contraction is not None
                 else "")
            if t_final is not None:
                c += f" after {t_final:.4g} s"
            if self.candidate:
                c += f", towards period {self.candidate}"
            if self.settled:
                c = "settled, no period" + (f" after {t_final:.4g} s" if t_final is not None
                                            else "")
            notes.insert(0, c.strip(", "))
        else:
            head = self.kind.replace("_", " ")
        notes = [n for n in notes if n]
        return head + (f" ({'; '.join(notes)})" if notes else "")



def _differences(w: np.ndarray, p: int) -> np.ndarray:
    """d_k = max over coordinates of |s_{k+p} - s_k| / (1 + |s_k|), k over the window."""
    return np.max(np.abs(w[p:] - w[:-p]) / (1.0 + np.abs(w[:-p])), axis=1)


def _loglinear(d: np.ndarray, p: int, floor: float) -> tuple[float, float]:
    """Least-squares slope beta of log d_k against k, and its standard error.

    The fit has one intercept per phase k mod p. For a tail converging geometrically to a
    period-p orbit, d_{k+p} / d_k tends to |mu|, mu the slowest multiplier of P^p, so
    log d_k = a_(k mod p) + beta k with beta = log |mu| / p per step: the phases of the
    orbit carry different amplitudes, and one common line through them would leave that
    modulation in the residuals. A complex mu adds a bounded oscillation that the fit
    averages out (and shows in the standard error). Only d_k above ``floor`` enter (below
    it the sequence has converged, and a decay that reaches the floor inside the window
    would bend the line); with fewer than 3 of them the decay is at least from max d_k to
    the floor within the window (standard error 0). Without enough points for the phases,
    one intercept is used.
    """
    k = np.flatnonzero(d > floor)
    if k.size < 3:
        if k.size == 0:
            return 0.0, 0.0
        return math.log(floor / float(np.max(d))) / d.size, 0.0
    y = np.log(d[k])
    kf = k.astype(float)
    phase = k % p
    groups = np.unique(phase)
    yc, kc = y.copy(), kf.copy()
    for q in groups:
        m = phase == q
        yc[m] -= y[m].mean()
        kc[m] -= kf[m].mean()
    dof = k.size - groups.size - 1
    sxx = float(kc @ kc)
    if dof < 1 or sxx == 0.0:
        yc, kc, dof = y - y.mean(), kf - kf.mean(), k.size - 2
        sxx = float(kc @ kc)
    beta = float(kc @ yc / sxx)
    res = yc - beta * kc
    se = math.sqrt(float(res @ res) / dof / sxx)
    return beta, se


def classify_gait(t: np.ndarray, sections: np.ndarray,
                  opts: PeriodOptions = PeriodOptions()) -> GaitClass:
    """Classify a gait from its impact times and post-impact sections.

    On the window w of the last W = ``opts.steps_needed`` steps (all after the transient):

    1. d_k^(p) = max_i |w_{k+p,i} - w_{k,i}| / (1 + |w_{k,i}|) for p = 1 .. p_max; p
       *passes* when every d_k^(p) <= tol (MODEL.md's test, on the window only).
    2. Per p, the least-squares slope beta_p of log d_k^(p) against k (``_loglinear``);
       rho_p = exp(beta_p) is the contraction factor per step. p *contracts* when rho_p <
       RHO_MAX and beta_p + Z_SIGNIFICANT se_p < 0 (or beta_p + Z_STRONG se_p < 0 over a
       fitted decay of STRONG_DECADES decades).
    3. Smallest passing p0, and no smaller p still contracting: ``periodic`` p0. A smaller
       p that contracts means the tail converges to period p (the p0 test passed early, as
       a slowly decaying alternation near a flip passes the test for 2 p):
       ``not_converged``.
    4. No p passes but some contract: ``not_converged``, contraction rho* = min rho_p, and
       ``candidate`` the smallest contracting p with beta_p <= beta*/2 (differences that
       tend to 0 all decay at the slowest mode's rate; those that settle on a nonzero
       limit flatten out).
    5. Nothing passes, nothing contracts: ``not_converged`` with ``settled`` True (bounded,
       no period <= p_max: quasi-periodic, chaotic, or converging more slowly than the fit
       can tell). Only a chaos test makes it ``aperiodic`` (``judge_chaos``: after an
       extension, a largest Lyapunov exponent above 0 beyond its uncertainty); the
       classifier alone never says so.

    Parameters
    ----------
    t : ndarray
        The impact time of each step [s; the model's time unit].
    sections : ndarray
        The post-impact section of each step (n x d).
    opts : PeriodOptions
        The transient, the largest period, the window and the tolerance.

    Returns
    -------
    GaitClass
        The class, the period (``periodic`` only), the contraction factor and the reason.
    """
    t = np.asarray(t, dtype=float)
    s = np.asarray(sections, dtype=float)
    s = s.reshape(t.shape[0], -1 if t.shape[0] else 1)[t >= opts.transient]  # 0 steps: (0, 1)
    n, W = s.shape[0], opts.steps_needed
    if n < W:
        return GaitClass("too_short", None, None,
                         f"only {n} steps after the {opts.transient:g} s transient, {W} needed")
    w = s[-W:]
    floor = FLOOR_FACTOR * opts.tol
    passes, beta, significant, contracts = {}, {}, {}, {}
    for p in range(1, opts.p_max + 1):
        d = _differences(w, p)
        passes[p] = bool(np.all(d <= opts.tol))
        b, se = _loglinear(d, p, floor)
        beta[p] = b
        significant[p] = b < math.log(RHO_MAX) and (
            b + Z_SIGNIFICANT * se < 0
            or (b + Z_STRONG * se < 0 and -b * (d.size - 1) >= STRONG_DECADES * math.log(10)))
        contracts[p] = significant[p] and not passes[p]
    passing = [p for p in passes if passes[p]]
    p0 = passing[0] if passing else None
    moving = [p for p in contracts if contracts[p] and (p0 is None or p < p0)]
    where = f"over the last {W} steps"
    if p0 is not None and not moving:
        # the tail's rate while it converged, when the window still resolves it
        rho = math.exp(beta[p0]) if significant[p0] and np.sum(
            _differences(w, p0) > floor) >= 3 else None
        return GaitClass("periodic", p0, rho, f"period {p0} {where}", candidate=p0)
    if moving:
        b_star = min(beta[p] for p in moving)
        cand = min(p for p in moving if beta[p] <= 0.5 * b_star)
        rho = math.exp(b_star)
        if p0 is not None:
            why = (f"the period-{p0} test passes {where}, but the period-{cand} differences "
                   f"still contract by {rho:.4g} per step")
        else:
            why = f"the tail still contracts by {rho:.4g} per step {where}"
        return GaitClass("not_converged", None, rho, why, candidate=cand)
    return GaitClass("not_converged", None, None,
                     f"settled, no period <= {opts.p_max} within tolerance {opts.tol:g} {where}"
                     + _UNJUDGED, settled=True)


def judge_chaos(gait: GaitClass, exponent: float, stderr: float, why: str = "") -> GaitClass:
    """The class of a settled tail from its largest Lyapunov exponent.

    ``aperiodic`` when exponent - Z_CHAOS stderr > 0 (chaotic), else ``not_converged`` (a
    quasi-periodic tail, one still converging, or a chaos test that failed: ``why``). Any
    other gait is returned unchanged.

    Parameters
    ----------
    gait : GaitClass
        The classifier's class; only a ``settled`` one is judged.
    exponent, stderr : float
        The largest Lyapunov exponent of the step map from the tail's last section and its
        standard error [per step]; NaN when the test could not run.
    why : str
        Why the test could not run (e.g. the walker fell during it).

    Returns
    -------
    GaitClass
    """
    if not gait.settled:
        return gait
    gait = gait.with_(reason=gait.reason.removesuffix(_UNJUDGED))
    lam, se = float(exponent), float(stderr)
    if not (math.isfinite(lam) and math.isfinite(se)):
        return gait.with_(kind="not_converged", reason=(
            f"{gait.reason}; no Lyapunov exponent" + (f" ({why})" if why else "")))
    got = dict(lyapunov=lam, lyapunov_stderr=se)
    if lam - Z_CHAOS * se > 0:
        return gait.with_(kind="aperiodic", reason=(
            f"{gait.reason}; chaotic: largest Lyapunov exponent {lam:.4g} per step, above 0 "
            f"by more than {Z_CHAOS:g} standard errors ({se:.2g})"), **got)
    return gait.with_(kind="not_converged", reason=(
        f"{gait.reason}; not chaotic beyond its uncertainty: largest Lyapunov exponent "
        f"{lam:.4g} +- {se:.2g} per step (needs > {Z_CHAOS:g} standard errors above 0)"),
        **got)


def detect_period(t: np.ndarray, sections: np.ndarray,
                  opts: PeriodOptions = PeriodOptions()) -> tuple[int | None, str]:
    """The period and its reason, as ``classify_gait`` finds them.

    Parameters
    ----------
    t, sections, opts
        As for ``classify_gait``.

    Returns
    -------
    period : int or None
        The period of a periodic gait, else None.
    reason : str
        Why (``GaitClass.reason``).
    """
    g = classify_gait(t, sections, opts)
    return g.period, g.reason
