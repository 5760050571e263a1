"""The claims report: every claim of the paper's Sections III-A to III-C against the model.

Every verdict is computed from the data by the criterion printed beside it; none is written
by hand. A verdict that rests on a comparison whose margin is smaller than the uncertainty
of the measured value says so (the uncertainty is estimated per comparison: the slope grid
step for locations, the classifier and solver tolerances for periodic values, the sampling
error for averages and counts). ``not_converged`` runs never count as the paper's
multi-periodic gaits. The same blocks are rendered to Markdown (``report.md``) and to one
self-contained HTML page (``report.html``, figures embedded as base64 PNG).
"""

from __future__ import annotations

import base64
import html
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rimless.experiments.paper.common import gait_label
from rimless.hybrid.period import Z_CHAOS

__all__ = ["write_report", "Claim", "Check", "class_counts", "feasibility_share",
           "markdown_blocks", "speed_jumps"]

VERDICTS = ("reproduced", "partly", "not reproduced")


@dataclass
class Claim:
    section: str
    claim: str
    model: str
    criterion: str
    verdict: str  # one of VERDICTS
    figure: str
    note: str = ""  # set when the verdict hangs on a margin smaller than its uncertainty
    # where every number of the criterion comes from: the paper's text, or a rule or
    # convention fixed before the model's result it judges (never a value read off it)
    sources: str = ""


def _g(v: float, unit: str = "") -> str:
    return ("nan" if not np.isfinite(v) else f"{v:.4g}") + unit


@dataclass(frozen=True)
class Check:
    """One comparison a verdict rests on: ``value`` above (or below) ``threshold``, with
    the uncertainty of ``value``. Not decisive when the margin is within the uncertainty."""

    what: str
    value: float
    threshold: float
    uncertainty: float
    above: bool = True
    unit: str = ""

    @property
    def passes(self) -> bool:
        if not np.isfinite(self.value):
            return False
        return self.value > self.threshold if self.above else self.value < self.threshold

    @property
    def decisive(self) -> bool:
        # an exact value (no uncertainty) decides even at a tie
        return (not np.isfinite(self.value) or self.uncertainty == 0
                or abs(self.value - self.threshold) > self.uncertainty)

    def note(self) -> str:
        return (f"{self.what} {_g(self.value, self.unit)} against {_g(self.threshold, self.unit)}"
                f": the margin {_g(abs(self.value - self.threshold), self.unit)} is within its "
                f"uncertainty {_g(self.uncertainty, self.unit)}, so this verdict could go "
                "either way")


def _notes(*checks: Check) -> str:
    return "; ".join(c.note() for c in checks if not c.decisive)


# ---- classes ---------------------------------------------------------------------------------
def class_counts(classes) -> dict[str, int]:
    """Counts of a ``class`` column: ``period-1``, ``period>1``, ``aperiodic`` (walking,
    settled, no period), ``not_converged``, ``too_short`` and ``failed`` (any status)."""
    from rimless.plotting.figures import class_kind

    out = dict.fromkeys(("period-1", "period>1", "aperiodic", "not_converged", "too_short",
                         "failed"), 0)
    for c in classes:
        kind = class_kind(c)
        if kind == "period":
            out["period-1" if c == "period-1" else "period>1"] += 1
        elif kind == "failed":
            out["failed"] += 1
        else:
            out[c] += 1
    return out


def _fmt_classes(d: dict[str, int]) -> str:
    txt = (f"{d['period-1']} period-1, {d['period>1']} longer periods, "
           f"{d['aperiodic']} aperiodic")
    for k in ("not_converged", "too_short"):
        if d[k]:
            txt += f", {d[k]} {k.replace('_', ' ')}"
    return txt + f", {d['failed']} fell or failed"


def _multi(d: dict[str, int]) -> int:
    """The paper's multi-periodic gaits: periods > 1 only (never not_converged)."""
    return d["period>1"]


# ---- speed jumps (Fig. 5) --------------------------------------------------------------------
def _mean_speed(res, n_last: int) -> tuple[np.ndarray, np.ndarray]:
    """Mean step speed per point of ``res`` (a ``BatchResult`` with a ``class`` column) and
    its uncertainty: over the period for periodic gaits (uncertainty: the classifier's
    tolerance, 1e-6 relative), over the last steps for the others (uncertainty: their
    standard error)."""
    from rimless.plotting.figures import class_kind

    df = res.summary
    last = res.field("step_speed")[:, :n_last] if "step_speed" in res.fields \
        else np.full((len(df), 1), np.nan)
    periodic = np.array([class_kind(c) == "period" for c in df["class"]], dtype=bool)
    ok = np.isfinite(last)
    n = ok.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):  # rows without a step: NaN
        m = np.where(ok, last, 0.0).sum(axis=1) / n
        var = np.where(ok, (last - m[:, None]) ** 2, 0.0).sum(axis=1) / n
        se = np.sqrt(var / n)
    mean = np.where(periodic, df["step_speed_mean"].to_numpy(dtype=float), m)
    unc = np.where(periodic, 1e-6 * np.abs(mean), se)
    return mean, unc


# Neighbouring changes on each side that set the local scale of a speed curve: enough for a
# robust median (6 values), few enough to follow the curve's steepening near the falls.
JUMP_WINDOW = 3


def speed_jumps(sub, n_last: int, factor: float = 5.0, window: int = JUMP_WINDOW) -> list[dict]:
    """Upward jumps of the mean step speed along one (r_d, k) curve of Fig. 5 (``sub``: its
    ``BatchResult``, with a ``class`` column).

    A jump is a change between two ADJACENT slopes of the grid, both walking, larger than
    ``factor`` times the median |change| of up to ``window`` adjacent walking changes on
    each side: the curve's local scale, so a steep but smooth stretch is no jump. A change
    across failed slopes is not a jump (no curve is there). Consecutive jumps are one
    discontinuity, reported at its largest change. Returns the jumps and the upward changes
    whose comparison is not decisive: ``slope`` (midpoint of the largest change), ``lo``,
    ``hi`` (the slopes the discontinuity spans), ``rel`` (the largest change, relative),
    ``jump`` (above the threshold), ``check`` (that change against its threshold)."""
    from rimless.plotting.figures import class_kind

    sub = sub.select(np.argsort(sub.summary.slope.to_numpy(dtype=float), kind="stable"))
    x = sub.summary.slope.to_numpy(dtype=float)
    walk = np.array([class_kind(c) != "failed" for c in sub.summary["class"]])
    v, u = _mean_speed(sub, n_last)
    walk &= np.isfinite(v)
    d = np.diff(v)
    idx = np.flatnonzero(walk[:-1] & walk[1:])
    found, undecided = [], []
    for n, i in enumerate(idx):
        nb = np.r_[idx[max(0, n - window):n], idx[n + 1:n + 1 + window]]
        if nb.size < 2:
            continue
        chk = Check(f"speed change {x[i]:g}-{x[i + 1]:g}", float(d[i]),
                    factor * float(np.median(np.abs(d[nb]))), math.hypot(u[i], u[i + 1]),
                    unit=" m/s")
        if chk.passes:
            found.append((i, chk))
        elif d[i] > 0 and not chk.decisive:
            undecided.append((i, chk))
    out = []
    while found:  # runs of consecutive changes: one discontinuity each
        run = [found.pop(0)]
        while found and found[0][0] == run[-1][0] + 1:
            run.append(found.pop(0))
        i, chk = max(run, key=lambda r: d[r[0]])
        out.append({"slope": float(0.5 * (x[i] + x[i + 1])), "lo": float(x[run[0][0]]),
                    "hi": float(x[run[-1][0] + 1]), "rel": float(d[i] / v[i]), "jump": True,
                    "check": chk})
    out += [{"slope": float(0.5 * (x[i] + x[i + 1])), "lo": float(x[i]), "hi": float(x[i + 1]),
             "rel": float(d[i] / v[i]), "jump": False, "check": chk} for i, chk in undecided]
    return out


def _jump_txt(js, most: int = 6) -> str:
    js = [j for j in js if j["jump"]]
    txt = ", ".join(f"{j['slope']:.4g} ({j['rel'] * 100:+.1f} %)" for j in js[:most])
    return (txt + (f" and {len(js) - most} more" if len(js) > most else "")) or "none"


# ---- the claims, each a function of its data -------------------------------------------------
# Uncertainty of a Floquet multiplier. The multipliers are the exact Jacobian's (the
# variational equations, rimless.hybrid.tangent), within 1e-8 of converged finite
# differences (tests/test_tangent.py); the bound stays that of the fourth-order finite
# differences of the map integrated to 1e-10 (FD_STEP), about 1e-6, which the verdicts
# were written with: a wider band only makes a verdict near |mu| = 1 more cautious.
MU_UNC = 1e-6


def _verdict(full: bool, some: bool) -> str:
    return "reproduced" if full else ("partly" if some else "not reproduced")


def claim_period1(cls: str, summary: str, multipliers) -> Claim:
    mu = np.abs(np.asarray(multipliers))
    rho = float(mu.max()) if mu.size else math.nan
    stable = Check("largest |multiplier|", rho, 1.0, MU_UNC, above=False)
    return Claim(
        "III-A", "At slope 0.18 rad a period-1 gait emerges (Fig. 3).",
        f"{summary}; Floquet multipliers "
        + ", ".join(f"{m:.4f}" for m in mu) + " (moduli)",
        "reproduced when the brute-force run is period-1 and the Newton orbit from its last "
        "state has every |multiplier| < 1; partly when only one holds",
        _verdict(cls == "period-1" and stable.passes, cls == "period-1" or stable.passes),
        "fig3_gait_slope018", _notes(stable),
        "slope 0.18 and period-1: the paper (III-A, Fig. 3); |multiplier| < 1: the "
        "definition of a stable orbit")


def claim_mapping(n_off: int, n_steps: int) -> Claim:
    return Claim(
        "III-A", "The actual radius-ankle-angle mapping strictly follows the designed one "
        "(Fig. 3a).",
        "the radius is the function of the ankle angle by construction (Eq. 4); "
        f"{n_off} of {n_steps} steps leave its linear piece (the clamped radius)",
        "reproduced when no step leaves the linear piece 0 < theta <= pi, else partly",
        "reproduced" if n_off == 0 else "partly", "fig3_gait_slope018",
        sources="0 < theta <= pi: the paper's Eq. 4")


def claim_radius(r_lo: float, r_hi: float, rd: float, nf_min: float, r_unc: float,
                 f_unc: float) -> Claim:
    osc = Check("radius range", r_hi - r_lo, 0.0, r_unc, unit=" m")
    below = Check("largest radius minus r_d", r_hi - rd, 0.0, r_unc, above=False, unit=" m")
    push = Check("smallest normal force", nf_min, 0.0, f_unc, unit=" N")
    return Claim(
        "III-A", "The radius does not settle at r_d but oscillates, in a range smaller than "
        "r_d, because the ground pushes the foot up.",
        f"r in [{r_lo * 1e3:.3f}, {r_hi * 1e3:.3f}] mm against r_d = {rd * 1e3:g} mm; the "
        f"normal force reaches {nf_min:.3f} N"
        + (" (the ground pulls on the foot for part of the stance)" if nf_min < 0 else ""),
        "three parts: r oscillates (max - min > 0), max r < r_d, normal force > 0 throughout; "
        "reproduced when all hold, partly when r oscillates (the claim's core) but not all "
        "hold",
        _verdict(osc.passes and below.passes and push.passes, osc.passes),
        "fig3_gait_slope018", _notes(osc, below, push),
        "r_d = 45 mm: Table I; the three parts: the paper's sentence (III-A); 0: no number "
        "is chosen")


def claim_period2(cls_table: str, cls_low: str, c_table: float, c_low: float,
                  pd_values, mu_table, summary: str, summary_low: str = "",
                  c_low_how: str = "") -> Claim:
    mu = np.asarray(mu_table)
    flip = float(np.min(np.abs(mu + 1))) if mu.size else math.nan
    pds = sorted(float(v) for v in pd_values)
    inside = [v for v in pds if c_low < v < c_table]
    pd_chk = (Check("period-doubling c", inside[0], c_table, 1e-6 * c_table, above=False,
                    unit=" N s/m") if inside else None)
    at_table = cls_table == "period-2"
    at_low = cls_low == "period-2" and bool(inside)
    mu_txt = ", ".join(f"{m.real:.4f}" if abs(m.imag) < 1e-9 else f"{m.real:.4f}{m.imag:+.4f}j"
                       for m in mu)
    return Claim(
        "III-A", "At slope 0.13 rad a period-2 gait emerges (Fig. 4).",
        f"c = {c_table:g} (Table I): {summary}; multipliers {mu_txt} (nearest to -1 at "
        f"distance {flip:.3f}). c = {c_low:g}: {summary_low or cls_low}. Continuing the period-1 "
        "orbit in c from Table I: period doubling at "
        + (", ".join(f"c = {v:.6f} N s/m" for v in pds) if pds else "none found"),
        f"reproduced when the gait at Table I's c = {c_table:g} is period-2; partly when it "
        f"is period-2 only at c = {c_low:g}, below a period doubling the continuation finds "
        "between the two (the model has the gait at a lower damping); else not reproduced",
        _verdict(at_table, at_low), "fig4_gait_slope013",
        _notes(*([pd_chk] if pd_chk and not at_table else [])),
        f"slope 0.13 and period-2: the paper (III-A, Fig. 4); c = {c_table:g}: Table I; "
        f"c = {c_low:g}: " + (c_low_how or "the run's c_low")
        + " (a rule fixed before any result at that damping; it replaces c = 2.5, which was "
        "picked after seeing the model)")


def _share_check(what: str, hi: dict, lo: dict) -> Check:
    """Share of period-1 above minus below, with the binomial standard error."""
    n_hi, n_lo = max(1, sum(hi.values())), max(1, sum(lo.values()))
    p_hi, p_lo = hi["period-1"] / n_hi, lo["period-1"] / n_lo
    se = math.sqrt(p_hi * (1 - p_hi) / n_hi + p_lo * (1 - p_lo) / n_lo)
    return Check(what, p_hi - p_lo, 0.0, se)


def claim_energy(lo: dict, hi: dict, split: float = 0.18) -> Claim:
    share = _share_check(f"period-1 share at slopes >= {split:g} minus below", hi, lo)
    multi = _multi(lo) > 0
    return Claim(
        "III-A", "Larger slopes (more energy) make the compliant gait converge; smaller ones "
        "lead to multi-periodic gaits.",
        f"Table I (r_d 0.045, k 500) along the Fig. 5 sweep: slopes < {split:g}: "
        f"{_fmt_classes(lo)}; slopes >= {split:g}: {_fmt_classes(hi)}",
        f"two parts: the period-1 share is larger at slopes >= {split:g} than below (by "
        "more than its binomial standard error), and some gait below has a period > 1 "
        "(aperiodic and not converged runs do not count); reproduced when both hold, partly "
        "when one does",
        _verdict(share.passes and share.decisive and multi,
                 (share.passes and share.decisive) or multi),
        "fig5_slope_sweep", _notes(share),
        f"the split at {split:g} rad: the paper's period-1 slope (III-A, Fig. 3), above "
        "its period-2 slope 0.13; r_d 0.045, k 500: Table I")


def claim_rd025(spreads, slopes, counts: dict, tol: float = 1e-6) -> Claim:
    rel = np.asarray(spreads, dtype=float)
    have = rel.size > 0 and np.isfinite(rel).any()
    med = float(np.nanmedian(rel)) if have else math.nan
    top = float(np.nanmax(rel)) if have else math.nan
    worst = float(np.asarray(slopes)[int(np.nanargmax(rel))]) if have else math.nan
    # the step periods of periodic gaits are repeated to the classifier's tolerance
    c_max = Check("largest spread", top, 0.05, 2 * tol, above=False)
    c_med = Check("median spread", med, 0.05, 2 * tol, above=False)
    return Claim(
        "III-B", "r_d = 0.025 m: as the slope increases the gait tends to stability, and the "
        "stiffness k has almost no effect (Fig. 5a, b).",
        f"{_fmt_classes(counts)} over all k; where all four k walk period-1 the step periods "
        f"differ between k by {med * 100:.2f} % (median over slopes), at most "
        f"{top * 100:.1f} % (at slope {worst:g})",
        "where every k walks period-1, the spread (max - min) / mean of the step period "
        "between k is below 5 % at every slope (reproduced) or at the median slope (partly)",
        _verdict(c_max.passes, c_med.passes), "fig5_slope_sweep",
        _notes(c_max if c_med.passes else c_med),
        "5 %: a convention of this report for the paper's 'almost identical' (III-B), the "
        "same grading as the phase claims' 5 %; the paper gives no number")


def _first_jumps(jumps: dict, lim: float, step: float):
    """Per k, the jumps at slopes above ``lim`` and checks of their location against lim
    (uncertainty: half a grid step, the jump lies between two grid slopes)."""
    high, checks = {}, []
    for k, js in jumps.items():
        high[k] = [j for j in js if j["jump"] and j["slope"] > lim]
        checks += [Check(f"jump slope (k {k:g})", j["slope"], lim, step / 2, unit=" rad")
                   for j in js if j["jump"]]
        checks += [j["check"] for j in js]
    return high, checks


# The paper's "high slopes (greater than 0.25 [rad])" (III-B, r_d 0.035); its r_d 0.045
# sentence speaks of "the discontinuities at high slopes" again, so the same limit serves
# both (the 0.2 used for r_d 0.045 before was no number of the paper).
HIGH_SLOPE = 0.25
# "Low slopes" (III-B, r_d 0.045; III-A "smaller" slopes) have no number in the paper: the
# lower third of the report's slope range 0.05-0.35, whose upper third is the paper's
# high slopes above 0.25.
LOW_SLOPE = 0.15


def _some_k(have: list, jumps: dict) -> bool:
    """The rule for "the curves have jumps", the same for every r_d: at least half of the
    k have one (a single k of four is one curve, not the figure's)."""
    return len(have) >= max(1, math.ceil(len(jumps) / 2))


def _top(high: dict) -> float:
    """The largest relative jump among ``high`` (0 when none)."""
    return max((j["rel"] for js in high.values() for j in js), default=0.0)


def claim_rd035(jumps: dict, counts_low: dict, step: float, lim: float = HIGH_SLOPE) -> Claim:
    high, checks = _first_jumps(jumps, lim, step)
    have = [k for k in sorted(high) if high[k]]
    first = {k: high[k][0]["slope"] for k in have}
    order = [Check(f"first jump k {a:g} to k {b:g}", first[b] - first[a], 0.0, step,
                   unit=" rad") for a, b in zip(have, have[1:])]
    # "earlier for smaller k": the first jump does not move down as k grows
    ordered = len(have) >= 2 and all(c.value >= 0 for c in order)
    return Claim(
        "III-B", f"r_d = 0.035 m: discontinuities appear at high slopes (> {lim:g} rad) with "
        "higher speeds, earlier for smaller k (Fig. 5c, d).",
        "upward speed jumps between adjacent walking slopes: "
        + "; ".join(f"k {k:g}: {_jump_txt(js)}" for k, js in jumps.items())
        + f" ({len(have)} of {len(jumps)} k above {lim:g} rad). Low slopes (< {LOW_SLOPE:g}): "
        + _fmt_classes(counts_low),
        f"a jump: an upward change of the mean speed between adjacent walking slopes of the "
        f"grid larger than 5x the median of the {2 * JUMP_WINDOW} neighbouring changes "
        "(consecutive ones are one jump); reproduced when every k has one "
        f"above {lim:g} rad and the first comes no later for smaller k, partly when at "
        "least half of the k have one (the same rule as for r_d 0.045)",
        _verdict(len(have) == len(jumps) and ordered, _some_k(have, jumps)),
        "fig5_slope_sweep", _notes(*checks, *order),
        f"{lim:g} rad and 'earlier for smaller k': the paper (III-B); 5x the median of "
        f"{2 * JUMP_WINDOW} neighbours: this report's definition of a jump, fixed for every "
        "curve; half of the k: one rule for both r_d")


def claim_rd045(jumps: dict, top_035: float, counts_low: dict, counts_low025: dict,
                step: float, lim: float = HIGH_SLOPE) -> Claim:
    high, checks = _first_jumps(jumps, lim, step)
    have = [k for k in sorted(high) if high[k]]
    a = _multi(counts_low) + counts_low["aperiodic"]
    b = _multi(counts_low025) + counts_low025["aperiodic"]
    richer = Check("settled non-period-1 gaits at low slopes, r_d 0.045 minus 0.025", a - b,
                   0.0, math.sqrt(a + b))  # Poisson error of the two counts
    top = _top(high)
    # "more pronounced, with higher speeds": the curves have jumps (the r_d 0.035 rule)
    # and the largest is larger than r_d 0.035's
    more_jumps = _some_k(have, jumps) and top > top_035
    return Claim(
        "III-B", "r_d = 0.045 m: the high-slope discontinuities are more pronounced, with "
        "higher speeds; at low slopes nonlinear phenomena and bifurcations are stronger "
        "(Fig. 5e, f).",
        f"upward speed jumps between adjacent walking slopes at slopes > {lim:g}: "
        + "; ".join(f"k {k:g}: {_jump_txt(high[k])}" for k in jumps)
        + f" ({len(have)} of {len(jumps)} k here; the largest "
        + (f"{top * 100:+.1f} %" if top else "none") + " against "
        + (f"{top_035 * 100:+.1f} %" if top_035 else "none") + " at r_d 0.035). All jumps: "
        + "; ".join(f"k {k:g}: {_jump_txt(js)}" for k, js in jumps.items())
        + f". Low slopes (< {LOW_SLOPE:g}): {_fmt_classes(counts_low)}; r_d 0.025 there: "
        f"{_fmt_classes(counts_low025)}",
        f"two parts: at least half of the k have a jump above {lim:g} rad (the rule of "
        "r_d 0.035) and the largest is larger than at r_d 0.035; and more settled gaits "
        "other than period-1 (period > 1 or chaotic; not converged never counts) at slopes "
        f"< {LOW_SLOPE:g} than r_d 0.025 has, by more than the counts' Poisson error; "
        "reproduced when both hold, partly when one does",
        _verdict(more_jumps and richer.passes and richer.decisive,
                 more_jumps or (richer.passes and richer.decisive)),
        "fig5_slope_sweep", _notes(*checks, richer),
        f"{lim:g} rad: the paper's high slopes (III-B, r_d 0.035; the 0.045 sentence refers "
        f"to the same discontinuities); {LOW_SLOPE:g} rad: the lower third of the slope "
        "range (no number in the paper); half of the k: one rule for both r_d; "
        "r_d 0.025 as the reference: the paper's contrast (III-B)")


def _chaos_txt(settled: tuple[int, int] | None) -> str:
    if settled is None:
        return ""
    n_chaos, n_settled = settled
    return (f"; of the {n_settled} tails that settle with no period <= 8 after the "
            f"extension, {n_chaos} are confirmed chaotic (aperiodic: largest Lyapunov "
            f"exponent above 0 by more than {Z_CHAOS:g} standard errors), "
            f"{n_settled - n_chaos} not (not converged)")


def claim_route(counts_table: dict, counts_low: dict, c_table: float, c_low: float,
                lyap, lyap_unc, lyap_slopes, bifs: str,
                settled_table: tuple[int, int] | None = None,
                settled_low: tuple[int, int] | None = None) -> Claim:
    lam = np.asarray(lyap, dtype=float)
    unc = np.asarray(lyap_unc, dtype=float)
    ok = np.isfinite(lam)
    # the gait classes' chaos rule (rimless.hybrid.period.judge_chaos), on the scan too
    chaotic = [float(s) for s, l, u in zip(lyap_slopes, lam, unc)
               if np.isfinite(l) and l - Z_CHAOS * u > 0]
    i = int(np.nanargmax(lam)) if ok.any() else None

    def route(d):  # "aperiodic" is a chaos verdict in every diagram (judge_chaos)
        return d["period-1"] > 0 and _multi(d) > 0 and d["aperiodic"] > 0

    full_table = route(counts_table)
    full_low = route(counts_low)  # class counts are exact: no margin to be within
    return Claim(
        "III-C", "At r_d = 0.045 m, k = 800 N/m the diagram against slope shows single-cycle, "
        "multi-cycle, bifurcation and chaotic gaits (Fig. 6a).",
        f"c = {c_table:g} (Table I): {_fmt_classes(counts_table)}{_chaos_txt(settled_table)}. "
        f"c = {c_low:g}: {_fmt_classes(counts_low)}{_chaos_txt(settled_low)}. Lyapunov scan "
        f"across the window: exponent above 0 by more than {Z_CHAOS:g} standard errors "
        f"at {len(chaotic)} of {int(ok.sum())} slopes"
        + (f" ({', '.join(f'{s:g}' for s in chaotic)})" if chaotic else "")
        + (f", at most {lam[i]:.3f} per step" if i is not None else "")
        + f". Continuation at c = {c_table:g}: {bifs}",
        f"reproduced when the Table I diagram (c = {c_table:g}) holds period-1 gaits, gaits "
        "of period > 1 and chaotic gaits (aperiodic: no period <= 8 after the extension "
        f"and a largest Lyapunov exponent above 0 by more than {Z_CHAOS:g} standard errors; "
        f"not converged never counts); partly when that holds only at c = {c_low:g}, or "
        "when the Table I diagram has some of the non-period-1 kinds",
        _verdict(full_table, full_low or _multi(counts_table) > 0
                 or counts_table["aperiodic"] > 0),
        "fig6_bifurcation", "",
        f"r_d 0.045, k 800 and the four kinds: the paper (III-C); c = {c_table:g}: Table I; "
        f"c = {c_low:g}: the run's c_low (derived from the period doubling at slope 0.13, "
        f"not picked); {Z_CHAOS:g} standard errors: the gait classes' chaos test, fixed "
        "for every diagram")


def _phase_stats(dt, T):
    rel = np.abs(np.asarray(dt, dtype=float)) / np.asarray(T, dtype=float)
    if rel.size == 0 or not np.isfinite(rel).any():
        return math.nan, math.nan
    return float(np.nanmedian(np.abs(dt))), float(np.nanmedian(rel))


def _graded(what: str, value: float, tol: float):
    """below 5 % reproduced, below 15 % partly; the check of the threshold that decides."""
    c5 = Check(what, value, 0.05, tol, above=False)
    c15 = Check(what, value, 0.15, tol, above=False)
    return _verdict(c5.passes, c15.passes), _notes(c5 if c15.passes else c15)


def claim_t1t2(dt_table, T_table, boundary_share: float, dt_low, T_low, c_table: float,
               c_low: float, tol: float = 1e-6) -> Claim:
    med_abs, med_rel = _phase_stats(dt_table, T_table)
    low_abs, low_rel = _phase_stats(dt_low, T_low)
    # t1 and t2 are roots on the dense output: accurate to the solver's tolerance
    verdict, note = _graded("median |t1 - t2| / step period", med_rel, tol)
    model = (f"c = {c_table:g}: over {len(np.asarray(dt_table))} period-1 slopes |t1 - t2| has "
             f"median {med_abs * 1e3:.1f} ms, {med_rel * 100:.1f} % of the step period (t2 on a "
             f"step boundary in {boundary_share * 100:.0f} % of them). c = {c_low:g}: "
             + (f"median {low_abs * 1e3:.1f} ms, {low_rel * 100:.1f} % over "
                f"{len(np.asarray(dt_low))} period-1 slopes" if np.isfinite(low_rel)
                else "no period-1 slope"))
    if not np.isfinite(med_rel):
        verdict, note = "not reproduced", ""
    return Claim("III-C", "For period-1 gaits t1 - t2 is almost 0 (Fig. 6b): the radius "
                 "peaks when th1 crosses 0.", model,
                 f"at Table I's c = {c_table:g}, the median over period-1 slopes of "
                 "|t1 - t2| / step period is below 5 % (reproduced) or 15 % (partly)",
                 verdict, "fig6_bifurcation", note,
                 "period-1 and t1 - t2: the paper (III-C, Fig. 6b); 5 % / 15 %: this "
                 "report's grading of 'almost 0' (no number in the paper), the same for both "
                 "phase claims and fixed before either result")


def claim_pe_peak(dpe_table, T_table, dpe_low, T_low, c_table: float, c_low: float,
                  tol: float = 1e-6) -> Claim:
    d = np.asarray(dpe_table, dtype=float)
    med = float(np.nanmedian(d)) if np.isfinite(d).any() else math.nan
    _, rel = _phase_stats(d, T_table)
    _, rel_low = _phase_stats(dpe_low, T_low)
    verdict, note = _graded("median |t_pe - t1| / step period", rel, tol)
    if not np.isfinite(rel):
        verdict, note = "not reproduced", ""
    return Claim(
        "III-C", "The potential-energy barrier of the rimless wheel peaks at th1 = 0.",
        f"c = {c_table:g}: the true peak of the gravity potential comes {abs(med) * 1e3:.1f} ms "
        f"(median) {'after' if med > 0 else 'before'} th1 = 0, {rel * 100:.1f} % of the step "
        f"period (c = {c_low:g}: {rel_low * 100:.1f} %); the foot centre is off the leg axis, "
        "the foot rolls and gravity is tilted, so t1 is a proxy for the barrier",
        f"at Table I's c = {c_table:g}, the median over period-1 slopes of |t_pe - t1| / step "
        "period is below 5 % (reproduced) or 15 % (partly)",
        verdict, "fig6_bifurcation", note,
        "th1 = 0: the paper (III-C); 5 % / 15 %: the grading of the t1 - t2 claim")


# ---- from the run to the claims --------------------------------------------------------------
def _summary(res) -> str:
    gait = f"{res.gait.describe(res.t_final)}; " if res.gait.kind != "failed" else ""
    return (gait + f"th1dot+ = {res.steps.th1dot_plus[-1]:.6f} rad/s, step period "
            f"{res.last_period_mean('step_period'):.6f} s, speed "
            f"{res.last_period_mean('step_speed'):.6f} m/s")


def _spreads(rd25):
    piv = rd25.pivot_table(index="slope", columns="k", values="step_period_mean")
    allper = rd25.groupby("slope")["class"].apply(lambda c: (c == "period-1").all())
    piv = piv[allper.reindex(piv.index).fillna(False).to_numpy().astype(bool)]
    rel = ((piv.max(axis=1) - piv.min(axis=1)) / piv.mean(axis=1)).to_numpy()
    return rel, piv.index.to_numpy()


def _phase_cols(res, n: int):
    """Of the period-1 points of ``res`` (a ``BatchResult``), at the n-th of the last steps:
    t1 - t2, the step period, t_pe - t1, and the mean t2 boundary flag."""
    per1 = res.select((res.summary["class"] == "period-1").to_numpy())

    def at(name: str) -> np.ndarray:
        return per1.field(name)[:, n - 1]

    return (at("t1_minus_t2"), at("step_period"), at("tpe_minus_t2") - at("t1_minus_t2"),
            float(np.nanmean(at("t2_boundary"))) if len(per1) else math.nan)


def settled_counts(summary) -> tuple[int, int] | None:
    """(chaotic, settled) of a diagram: the tails that settled with no period (those the
    chaos test ran on: a finite ``lyapunov``) and of them the ones it calls aperiodic."""
    if "lyapunov" not in summary:
        return None
    tested = np.isfinite(summary["lyapunov"].to_numpy(dtype=float))
    chaotic = (summary["class"] == "aperiodic").to_numpy()
    return int((tested & chaotic).sum()), int(tested.sum())


def build_claims(cfg, gaits, orbits, sweep, df6, df6_low, dfl, cont, brc, tol: float = 1e-6,
                 c_low_how: str = ""):
    """The claims from the run's data (``sweep``, ``df6``, ``df6_low``, ``dfl``: the
    ``BatchResult`` s of ``run_paper``); ``tol``: the classifier's tolerance; ``c_low_how``:
    how the run derived ``cfg.c_low``."""
    ct, cl = cfg.c_table, cfg.c_low
    s18, s13 = cfg.gait_slopes
    g18, g13, g13l = gaits[(s18, ct)], gaits[(s13, ct)], gaits[(s13, cl)]
    p = g18.params
    st = g18.steps
    claims = [claim_period1(gait_label(g18), _summary(g18), orbits[(s18, ct)].multipliers),
              claim_mapping(int(st.off_linear.sum()), st.n)]
    solver = g18.solver
    atol = getattr(solver, "atol", 1e-6)
    rtol = getattr(solver, "rtol", 1e-6)
    # the radius is a state function: its error is the states' absolute tolerance; the
    # normal force scales with the weight, its error with the relative tolerance
    claims.append(claim_radius(float(st.r_min[-1]), float(st.r_max[-1]), p.rd,
                               float(st.normal_force_min[-1]), atol, p.m * p.g * rtol))
    pds = [b.value for bb in brc.all_branches() for b in bb.bifurcations
           if b.type == "period-doubling" and bb.period == 1]
    claims.append(claim_period2(gait_label(g13), gait_label(g13l), ct, cl, pds,
                                orbits[(s13, ct)].multipliers, _summary(g13), _summary(g13l),
                                c_low_how=c_low_how))
    claims[-1].figure = "fig4_gait_slope013, fig4_gait_slope013_lowc"
    sw = sweep.summary
    t1 = sw[(sw.rd == 0.045) & (sw.k == 500.0)]
    claims.append(claim_energy(class_counts(t1[t1.slope < 0.18]["class"]),
                               class_counts(t1[t1.slope >= 0.18]["class"])))
    rd25 = sw[sw.rd == 0.025]
    rel, sl = _spreads(rd25)
    claims.append(claim_rd025(rel, sl, class_counts(rd25["class"]), tol=tol))
    jumps = {}
    for rd in (0.035, 0.045):
        jumps[rd] = {k: speed_jumps(sweep.select(((sw.rd == rd) & (sw.k == k)).to_numpy()),
                                    cfg.n_last) for k in cfg.ks}

    def low(rd):
        return class_counts(sw[(sw.rd == rd) & (sw.slope < LOW_SLOPE)]["class"])
    c035 = claim_rd035(jumps[0.035], low(0.035), cfg.slope_step)
    top035 = _top(_first_jumps(jumps[0.035], HIGH_SLOPE, cfg.slope_step)[0])
    claims += [c035, claim_rd045(jumps[0.045], top035, low(0.045), low(0.025),
                                 cfg.slope_step)]
    start, up, down = cont
    bifs = ", ".join(f"{b.type} at {b.value:.4f}" for br in (down, up) for bb in br.all_branches()
                     for b in bb.bifurcations) or "none"
    lyap = dfl.summary
    ok = lyap.lyapunov_status == "ok"
    claims.append(claim_route(class_counts(df6.summary["class"]),
                              class_counts(df6_low.summary["class"]), ct, cl,
                              lyap.lyapunov[ok], lyap.lyapunov_unc[ok], lyap.slope[ok], bifs,
                              settled_counts(df6.summary), settled_counts(df6_low.summary)))
    claims[-1].figure = "fig6_bifurcation, fig10_lyapunov"
    n = cfg.n_last
    dt, T, dpe, bnd = _phase_cols(df6, n)
    dt_l, T_l, dpe_l, _ = _phase_cols(df6_low, n)
    claims.append(claim_t1t2(dt, T, bnd, dt_l, T_l, ct, cl, tol=tol))
    claims.append(claim_pe_peak(dpe, T, dpe_l, T_l, ct, cl, tol=tol))
    return claims


# ---- physical feasibility of each figure's gaits ---------------------------------------------
def _checks(checks=None):
    if checks is not None:
        return tuple(checks)
    from rimless.models.compliant.model import FEASIBILITY

    return FEASIBILITY


def _flag(v) -> bool | None:
    """A nullable flag of a frame (pandas NA, None or NaN: no verdict) as True/False/None."""
    import pandas as pd

    return None if v is None or pd.isna(v) else bool(v)


def feasibility_share(df, checks=None) -> dict[str, Any]:
    """The physically infeasible share of a frame's walking gaits, in all and per check.

    ``df``: rows with ``status`` and the feasibility columns of ``simulate_batch``
    (``feasible``, ``feasibility_<name>``, ``feasibility_<name>_ok``; a single run's from
    ``rimless.hybrid.feasibility.row_of``); ``checks``: the model's ``FeasibilitySpec``
    (default: the compliant wheel's). A walking gait is a row with status ok. Returns
    ``walking``, ``infeasible`` (some check that applies fails), ``unknown`` (no verdict),
    and per check name: ``fails``, ``applies`` (walking gaits it applies to) and ``worst``
    (its smallest value for a lower bound, its largest for an upper one, over those gaits;
    NaN when none).
    """
    walk = df[df["status"] == "ok"]
    flags = [_flag(v) for v in (walk["feasible"] if "feasible" in walk else [None] * len(walk))]
    out: dict[str, Any] = {"walking": len(walk), "infeasible": flags.count(False),
                           "unknown": flags.count(None), "checks": {}}
    for c in _checks(checks):
        col = f"feasibility_{c.name}"
        ok = [_flag(v) for v in (walk[f"{col}_ok"] if f"{col}_ok" in walk
                                 else [None] * len(walk))]
        vals = (walk[col].to_numpy(dtype=float) if col in walk else np.full(len(walk), np.nan))
        vals = vals[np.array([o is not None for o in ok], dtype=bool)] if len(ok) else vals
        worst = (float(np.nanmin(vals) if c.bound == "min" else np.nanmax(vals))
                 if np.isfinite(vals).any() else math.nan)
        out["checks"][c.name] = {"fails": ok.count(False), "applies": len(ok) - ok.count(None),
                                 "worst": worst}
    return out


def _of(n: int, m: int) -> str:
    # three digits, so that 344 of 345 does not read as 100 %
    return f"{n} of {m}" + (f" ({100 * n / m:.3g} %)" if m else "")


def _share_cell(d: dict[str, Any]) -> str:
    """The infeasible share of one figure, for the claims table."""
    if not d["walking"]:
        return "no walking gait"
    return _of(d["infeasible"], d["walking"]) + (f", {d['unknown']} without a verdict"
                                                 if d["unknown"] else "")


def figure_frames(cfg, gaits, sweep, df6, df6_low, dfl) -> list[tuple[str, str, Any]]:
    """(figure stem, label, frame) for every figure whose gaits the run simulated; a single
    gait as a one-row frame of its verdict (Figs. 7 and 8 are continuation branches, with no
    per-step records)."""
    import pandas as pd

    from rimless.hybrid.feasibility import row_of
    from rimless.models.compliant.model import SPEC

    def one(res):
        return pd.DataFrame([{"status": res.status.value, **row_of(SPEC, res.feasibility)}])

    ct, cl = cfg.c_table, cfg.c_low
    s18, s13 = cfg.gait_slopes
    return [("fig3_gait_slope018", f"Fig. 3 (slope {s18:g})", one(gaits[(s18, ct)])),
            ("fig4_gait_slope013", f"Fig. 4 (slope {s13:g})", one(gaits[(s13, ct)])),
            ("fig4_gait_slope013_lowc", f"Fig. 4 at c = {cl:g}", one(gaits[(s13, cl)])),
            ("fig5_slope_sweep", "Fig. 5 (three r_d, four k)", sweep),
            ("fig6_bifurcation", f"Fig. 6 at c = {ct:g} (and Fig. 9)", df6),
            ("fig6_bifurcation", f"Fig. 6 at c = {cl:g}", df6_low),
            ("fig10_lyapunov", f"Lyapunov window at c = {cl:g}", dfl)]


def _figure_shares(frames, checks=None) -> dict[str, dict[str, Any]]:
    """The share per figure stem (the frames of one stem together)."""
    import pandas as pd

    by: dict[str, list] = {}
    for stem, _, df in frames:
        by.setdefault(stem, []).append(df)
    out = {stem: feasibility_share(pd.concat(dfs, ignore_index=True), checks)
           for stem, dfs in by.items()}
    out["fig9_feasibility"] = out["fig6_bifurcation"] if "fig6_bifurcation" in by else {}
    return out


def _claim_share(c: Claim, shares: dict[str, dict[str, Any]]) -> str:
    stems = [f.strip() for f in c.figure.split(",")]
    cells = [(f, shares[f]) for f in stems if shares.get(f)]
    if len(cells) == 1:
        return _share_cell(cells[0][1])
    return "; ".join(f"{f}: {_share_cell(d)}" for f, d in cells) or "-"


def _check_cell(d: dict[str, Any], unit: str) -> str:
    if not d["applies"]:
        return "does not apply"
    u = f" {unit}" if unit and unit != "1" else ""
    worst = f", worst {d['worst']:.4g}{u}" if np.isfinite(d["worst"]) else ""
    return _of(d["fails"], d["applies"]) + worst


def feasibility_blocks(frames, checks=None) -> list[Block]:
    """The report's table of each figure's physically infeasible gaits, per check, and the
    checks' thresholds (``ModelSpec.feasibility``, docs/model.md "Feasibility")."""
    from rimless.hybrid.feasibility import check_unit
    from rimless.models.compliant.model import SPEC

    cs = _checks(checks)
    B: list[Block] = [("h2", "Physical feasibility of each figure's gaits")]
    B.append(("p", "Every walking gait (status ok) of each figure, against the model's "
                   "feasibility checks over its last steps (the last period of a periodic "
                   "gait; a sweep's last n_last steps): a gait is physically infeasible when "
                   "a check that applies to it fails. The claims' verdicts above do not "
                   "depend on it. The checks (docs/model.md, Feasibility):"))
    B += [("p", f"- {c.name} ({c.failure}): {c.description}") for c in cs]
    rows = []
    for _, label, df in frames:
        d = feasibility_share(df, cs)
        rows.append([label, str(d["walking"]), _share_cell(d) if d["walking"] else "-"]
                    + [_check_cell(d["checks"][c.name], check_unit(SPEC, c)) for c in cs])
    B.append(("table", ["figure", "walking gaits", "physically infeasible"]
              + [c.failure for c in cs], rows))
    return B


# ---- rendering -------------------------------------------------------------------------------
def captions(cfg) -> dict[str, str]:
    """The figures of the report and their captions (``cfg.c_low``: the run's)."""
    cl = cfg.c_low
    return {
        "fig3_gait_slope018": "Fig. 3: the gait at slope 0.18 (Table I).",
        "fig4_gait_slope013": "Fig. 4: the gait at slope 0.13 (Table I; the paper: period-2).",
        "fig4_gait_slope013_lowc": f"Fig. 4 at c = {cl:g} N s/m: the gait at slope 0.13 "
                                   "below the period doubling.",
        "fig5_slope_sweep": "Fig. 5: step period and speed against slope, three r_d, four k.",
        "fig6_bifurcation": "Fig. 6: bifurcation diagram and t1 - t2 at r_d 0.045, k 800, at "
                            f"c = 5 (Table I) and c = {cl:g}.",
        "fig10_lyapunov": "Beyond the paper: the largest Lyapunov exponent across the chaotic "
                          f"window at c = {cl:g}.",
        "fig7_continuation_slope": "Beyond the paper: continuation over the Fig. 6 range.",
        "fig8_continuation_c": "Beyond the paper: continuation in c at slope 0.13.",
        "fig9_feasibility": "Beyond the paper: normal force, friction demand, unilateral "
                            "contact.",
    }


def _figure_links(figures: str) -> str:
    """The claim's figures as links to their PNG files (``report.html`` points them at the
    embedded figure)."""
    stems = [f.strip() for f in str(figures).split(",") if f.strip()]
    return ", ".join(f"[{f}]({f}.png)" if re.fullmatch(r"[\w.-]+", f) else f for f in stems)


def _verdict_cell(c: Claim) -> str:
    return c.verdict + (f" (not decisive: {c.note})" if c.note else "")


def quick_banner(cfg) -> str | None:
    """The warning at the top of a --quick report (None for a full run)."""
    if not cfg.quick:
        return None
    return (f"Quick run (--quick): the verdicts below come from a coarse grid (slope step "
            f"{cfg.slope_step:g} rad, Lyapunov exponents every {cfg.lyap_step:g} rad from "
            f"{cfg.lyap_steps} steps), not from the paper's 0.001 rad grid; run `rimless paper` "
            "without --quick for the report to quote.")


# The report as blocks that _md and _html render: (kind, text) for h1, h2, p and banner,
# ("img", file, caption), ("table", header, rows).
Block = tuple[str, str] | tuple[str, str, str] | tuple[str, list[str], list[list[Any]]]


def _blocks(o, cfg, claims, orbits, cont, brc, uni, sens, df6, dfl,
            frames=None, df6_low=None) -> list[Block]:
    start, up, down = cont
    prov = o.numbers.get("provenance", {})
    B: list[Block] = [
        ("h1", "rimless: reproducing Zheng et al., Passive Rimless Wheel with Compliant Feet")]
    banner = quick_banner(cfg)
    if banner:
        B.append(("banner", banner))
    B.append(("p", f"rimless {prov.get('version', '?')}, revision {prov.get('revision', '?')}; "
                   f"command `{prov.get('command', '?')}`; {prov.get('date', '?')}."))
    B.append(("p", "Regenerated from the model with the defaults of docs/model.md (Table I, "
                   "literal impact Eq. 19, bilateral contact, RK45 rtol = atol = 1e-6, max step "
                   "1 ms, 20 s transient) unless the command above set other options. "
                   f"Slope step {cfg.slope_step:g} rad. Nothing is tuned to match the paper."))
    counts = {v: sum(c.verdict == v for c in claims) for v in VERDICTS}
    undecided = sum(bool(c.note) for c in claims)
    B.append(("h2", "Claims of the paper, side by side with the model"))
    B.append(("p", f"{counts['reproduced']} reproduced, {counts['partly']} partly, "
                   f"{counts['not reproduced']} not reproduced"
                   + (f"; {undecided} of these verdicts rest on a margin within its uncertainty"
                      if undecided else "") + ". Each verdict follows from the criterion "
                   "beside it."))
    shares = _figure_shares(frames) if frames else {}
    B.append(("table", ["section", "paper", "model", "criterion", "verdict", "figure",
                        "physically infeasible gaits of the figure"],
              [[c.section, c.claim, c.model, c.criterion, _verdict_cell(c),
                _figure_links(c.figure),
                _claim_share(c, shares) if shares else "-"] for c in claims]))
    B.append(("p", "Where the numbers of each criterion come from: the paper's text, or a "
                   "rule or convention of this report fixed before the result it judges; no "
                   "threshold or parameter value of a criterion is read off the model's "
                   "output."))
    B.append(("table", ["section", "the paper says", "the criterion's numbers come from"],
              [[c.section, c.claim, c.sources or "-"] for c in claims]))
    if frames:
        B += feasibility_blocks(frames)
    B.append(("h2", "Figures"))
    for stem, cap in captions(cfg).items():
        B.append(("img", f"{stem}.png", cap))
    B.append(("h2", "Periodic orbits and bifurcations"))
    rows = []
    for (slope, c), orb in orbits.items():
        rows.append([f"{slope}", f"{c:g}", str(orb.period),
                     ", ".join(f"{v:.6f}" for v in orb.fixed_point),
                     ", ".join(f"{m.real:.5f}{m.imag:+.5f}j" for m in orb.multipliers),
                     "yes" if orb.stable else "no"])
    B.append(("table", ["slope", "c", "period", "fixed point (th1+, th1dot+, th2dot+)",
                        "multipliers", "stable"], rows))
    bif_rows = [[f"slope (from {start:g})", b.type, f"{b.value:.6f}", str(b.period)]
                for br in (down, up) for bb in br.all_branches() for b in bb.bifurcations]
    bif_rows += [["c (slope 0.13)", b.type, f"{b.value:.6f}", str(b.period)]
                 for bb in brc.all_branches() for b in bb.bifurcations]
    B.append(("table", ["continuation in", "type", "value", "period of the branch"],
              bif_rows or [["-", "none found", "-", "-"]]))
    B.append(("h2", f"Largest Lyapunov exponent (c = {cfg.c_low:g})"))
    ok = dfl[dfl.lyapunov_status == "ok"]
    chaos = ok.lyapunov - Z_CHAOS * ok.lyapunov_unc > 0
    ap = ok["class"] == "aperiodic"
    n_chaos, n_settled = (settled_counts(df6_low) if df6_low is not None else None) or (0, 0)
    B.append(("p", f"Fig. 6 at c = {cfg.c_low:g}: of the {n_settled} tails that settle with no "
                   f"period <= 8 after the extension, {n_chaos} are confirmed chaotic (the "
                   "class aperiodic: the largest Lyapunov exponent of the step map from the "
                   f"tail, above 0 by more than {Z_CHAOS:g} batch-means standard errors), "
                   f"{n_settled - n_chaos} are not (not converged). The scan below (the "
                   f"same estimator and rule, {cfg.lyap_steps} steps after "
                   f"{cfg.lyap_transient}, slope step {cfg.lyap_step:g} rad): "
                   f"{int(chaos.sum())} of {len(ok)} slopes chaotic; "
                   f"{int((ap & ~chaos).sum())} slopes classed aperiodic are not chaotic on "
                   f"the scan's own run, {int((~ap & chaos).sum())} slopes not classed "
                   "aperiodic are (the scan runs from the end of its own brute-force run)."))
    B.append(("table", ["slope", "class", "exponent [per step]", "uncertainty"],
              [[f"{r.slope:g}", r.cls,
                f"{r.lyapunov:.4f}" if np.isfinite(r.lyapunov) else r.lyapunov_status,
                f"{r.lyapunov_unc:.4f}" if np.isfinite(r.lyapunov_unc) else "-"]
               for r in dfl.rename(columns={"class": "cls"}).itertuples()]))
    B.append(("h2", "Physical feasibility"))
    walk = df6[df6.status == "ok"]
    pull = int((walk.normal_force_min < 0).sum())
    B.append(("p", f"Along the Fig. 6 sweep {pull} of {len(walk)} walking gaits need the ground "
                   "to pull on the foot (negative normal force) for part of the stance. With a "
                   "unilateral contact (`--contact unilateral`) the same sweep gives, from the "
                   "paper's start: "
                   + ", ".join(f"{k} {v}" for k, v in uni[0].status.value_counts().items())
                   + "; started on the converged bilateral gait: "
                   + ", ".join(f"{k} {v}" for k, v in uni[1].status.value_counts().items())
                   + "."))
    B.append(("h2", "Sensitivity to the open modelling choices"))
    B.append(("table", ["slope", "variant", "status", "class", "th1dot+ [rad/s]",
                        "step period [s]", "speed [m/s]", "min normal force [N]"],
              [[f"{r.slope}", r.variant, r.status, r.cls, f"{r.th1dot_plus:.6f}",
                f"{r.step_period:.6f}", f"{r.step_speed:.6f}", f"{r.normal_force_min:.4f}"]
               for r in sens.rename(columns={"class": "cls"}).itertuples()]))
    for md in o.numbers.get("sections", {}).values():  # the analysis sections (run.py)
        sec = markdown_blocks(md)
        first = sec[0] if sec else None
        if first is not None and first[0] == "h3":  # each section is a chapter of the report
            sec[0] = ("h2", str(first[1]))
        B += sec
    B.append(("h2", "Run"))
    B.append(("table", ["package", "version", "revision", "command", "date"],
              [[prov.get(k, "?") for k in ("package", "version", "revision", "command",
                                            "date")]]))
    B.append(("p", "Stage times: " + ", ".join(f"{k} {v:.1f} s" for k, v in o.timings.items())
              + ". Data beside every figure as CSV; the numbers of this page in claims.json; "
              "the same provenance in run.json."))
    return B


def markdown_blocks(text: str) -> list[Block]:
    """The blocks of a section that comes as Markdown (the analysis sections of
    ``experiments/paper``: headings, paragraphs and lists, pipe tables, images alone on
    their line), so that it renders into report.md and report.html like the rest."""
    blocks: list[Block] = []
    para: list[str] = []
    table: list[list[str]] = []

    def flush() -> None:
        if para:
            blocks.append(("p", " ".join(para)))
            para.clear()
        if table:
            blocks.append(("table", table[0], table[2:] if len(table) > 1 else []))
            table.clear()

    for line in text.splitlines():
        s = line.strip()
        if s.startswith("|"):
            if para:
                flush()
            table.append([c.strip() for c in s.strip("|").split("|")])
            continue
        if table:
            flush()
        if not s:
            flush()
        elif s.startswith("#"):
            flush()
            level = len(s) - len(s.lstrip("#"))
            blocks.append(("h2" if level <= 2 else "h3", s[level:].strip()))
        elif s.startswith("![") and s.endswith(")") and "](" in s:
            flush()
            cap, file = s[2:-1].split("](", 1)
            blocks.append(("img", file, cap))
        elif (blocks and blocks[-1][0] == "img" and len(blocks[-1]) == 3 and not para
              and s == f"*{blocks[-1][2]}*"):  # an img block is (kind, file, caption)
            continue  # the image's caption line: the img block renders its caption
        elif s.startswith(("- ", "* ")):
            flush()
            para.append(s)
        else:
            para.append(s)
    flush()
    return blocks


def _md(blocks):
    out = []
    for b in blocks:
        if b[0] == "h1":
            out.append(f"# {b[1]}\n")
        elif b[0] == "h2":
            out.append(f"\n## {b[1]}\n")
        elif b[0] == "h3":
            out.append(f"\n### {b[1]}\n")
        elif b[0] == "p":
            out.append(b[1] + "\n")
        elif b[0] == "banner":
            out.append(f"> **{b[1]}**\n")
        elif b[0] == "table":
            out.append("| " + " | ".join(b[1]) + " |")
            out.append("|" + "---|" * len(b[1]))
            for row in b[2]:
                out.append("| " + " | ".join(str(c).replace("|", "/") for c in row) + " |")
            out.append("")
        elif b[0] == "img":
            out.append(f"![{b[2]}]({b[1]})\n\n*{b[2]}*\n")
    return "\n".join(out) + "\n"


_CSS = """body{font-family:-apple-system,Segoe UI,Helvetica,Arial,sans-serif;max-width:1100px;
margin:2em auto;padding:0 1em;color:#222;line-height:1.45}table{border-collapse:collapse;
margin:1em 0;font-size:0.86em}td,th{border:1px solid #bbb;padding:4px 7px;vertical-align:top}
th{background:#eef}td.reproduced{background:#d9f2d9}td.partly{background:#fff2c6}
td.not{background:#f7d4d4}figure{margin:1.5em 0}img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:0.9em;color:#444}h1{font-size:1.5em}h2{border-bottom:1px solid #ccc}
.banner{background:#fff2c6;border:1px solid #d9b650;padding:0.6em 1em;font-weight:bold}
nav.toc{background:#f6f6fa;border:1px solid #ddd;padding:0.4em 1.2em;margin:1em 0}
nav.toc ol{margin:0.3em 0;padding-left:1.4em}code{background:#f3f3f3;padding:0 3px}"""


def _slug(text: str, taken: set[str]) -> str:
    """A heading's anchor: lower-case words joined by "-", unique within the page."""
    base = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "section"
    slug, i = base, 2
    while slug in taken:
        slug, i = f"{base}-{i}", i + 1
    taken.add(slug)
    return slug


def render_html(markdown: str, out_dir, title: str = "rimless: paper reproduction") -> str:
    """``report.md``'s text as a self-contained page, rendered by markdown-it-py (CommonMark
    with tables): every heading an anchor, a table of contents of the h2 and h3 headings
    after the h1, each image embedded (base64 PNG from ``out_dir``) as a figure with its
    caption and the anchor ``fig-<stem>``, and each link to such a figure pointed at it."""
    from rimless._optional import require

    md = require("markdown_it", "plot").MarkdownIt("commonmark", {"html": False}).enable("table")
    tokens = md.parse(markdown)
    taken: set[str] = set()
    toc: list[tuple[int, str, str]] = []
    figures = {}
    for i, t in enumerate(tokens):
        if t.type == "heading_open":
            text = tokens[i + 1].content
            slug = _slug(text, taken)
            t.attrSet("id", slug)
            if t.tag in ("h2", "h3"):
                toc.append((int(t.tag[1]), slug, text))
        for c in t.children or ():
            if c.type == "image":
                src = str(c.attrGet("src") or "")
                f = Path(out_dir) / src
                if "/" not in src and f.is_file():
                    figures[src] = f
    for t in tokens:  # links to an embedded figure: to its anchor
        for c in t.children or ():
            href = str(c.attrGet("href") or "") if c.type == "link_open" else ""
            if href in figures:
                c.attrSet("href", f"#fig-{Path(href).stem}")

    def image(renderer, tokens_, idx, options, env):
        tok = tokens_[idx]
        src, cap = str(tok.attrGet("src") or ""), html.escape(tok.content)
        if src not in figures:
            return f"<img alt='{cap}' src='{html.escape(src)}'>"
        data = base64.b64encode(figures[src].read_bytes()).decode()
        return (f"<figure id='fig-{html.escape(Path(src).stem)}'><img alt='{cap}' "
                f"src='data:image/png;base64,{data}'><figcaption>{cap}</figcaption></figure>")

    md.add_render_rule("image", image)
    body = md.renderer.render(tokens, md.options, {})
    # the caption line under each image repeats its caption: the figure shows it already
    body = re.sub(r"(</figure>)\s*</p>\s*<p><em>[^<]*</em></p>", r"\1</p>", body)
    # the banner (``> **...**`` in report.md): a highlighted paragraph
    body = re.sub(r"<blockquote>\s*<p><strong>(.*?)</strong></p>\s*</blockquote>",
                  r"<p class='banner'>\1</p>", body, flags=re.S)
    verdict = {"reproduced": "reproduced", "partly": "partly", "not reproduced": "not"}
    body = re.sub(r"<td>(reproduced|partly|not reproduced)(?=</td>| \(not decisive)",
                  lambda m: f"<td class='{verdict[m[1]]}'>{m[1]}", body)
    items, level = [], 2
    for lv, slug, text in toc:
        if lv > level:
            items.append("<ol>")
        elif lv < level:
            items.append("</ol>")
        level = lv
        items.append(f"<li><a href='#{slug}'>{html.escape(text)}</a></li>")
    items += ["</ol>"] * (level - 2)
    nav = ("<nav class='toc'><strong>Contents</strong><ol>" + "".join(items) + "</ol></nav>"
           if toc else "")
    body = re.sub(r"(</h1>)", lambda m: m[1] + nav, body, count=1) if "</h1>" in body \
        else nav + body
    return ("<!DOCTYPE html><html><head><meta charset='utf-8'>"
            f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>\n"
            + body + "</body></html>\n")


def _blocks_html_demo() -> str:
    """A small report in the shape of the real one (the blocks ``_md`` renders), for the
    rendering tests: a banner, emphasis and code, a claims table with verdicts and figure
    links, two figures with captions and a section in markdown."""
    blocks: list[Block] = [
        ("h1", "rimless: a demo report"),
        ("banner", "Quick run (--quick): the verdicts below come from a coarse grid."),
        ("p", "rimless 0.1.0; command `rimless paper --quick`; the **model** gives."),
        ("h2", "Claims of the paper, side by side with the model"),
        ("table", ["section", "paper", "criterion", "verdict", "figure"],
         [["III-A", "a period-1 gait", "reproduced when the run is period-1", "reproduced",
           _figure_links("fig3_gait")],
          ["III-C", "chaos", "partly when some k has one",
           "partly (not decisive: margin 1 within 1)", _figure_links("fig6_bif, fig3_gait")]]),
        ("h2", "Figures"), ("img", "fig3_gait.png", "Fig. 3: the gait."),
        ("img", "fig6_bif.png", "Fig. 6: the diagram.")]
    blocks += markdown_blocks("### Beyond the paper\n\nA section with `code` and *emphasis*.")
    return _md(blocks)


def _html(blocks, out_dir):
    return render_html(_md(blocks), out_dir)


def write_report(o, cfg, gaits, orbits, sweep, df6, df6_low, dfl, cont, brc, uni, sens):
    """The report into ``o`` (``report.md``, ``report.html``) from the run's data: the
    sweeps ``sweep``, ``df6``, ``df6_low``, ``dfl`` and the pair ``uni`` as ``BatchResult``
    s, the rest as ``run_paper`` computes them."""
    tol = o.numbers.get("config", {}).get("period", {}).get("tol", 1e-6)
    claims = build_claims(cfg, gaits, orbits, sweep, df6, df6_low, dfl, cont, brc, tol=tol,
                          c_low_how=o.numbers.get("c_low", {}).get("how", ""))
    frames = figure_frames(cfg, gaits, sweep.summary, df6.summary, df6_low.summary,
                           dfl.summary)
    blocks = _blocks(o, cfg, claims, orbits, cont, brc, tuple(u.summary for u in uni), sens,
                     df6.summary, dfl.summary, frames, df6_low.summary)
    o.path("report.md").write_text(_md(blocks))
    o.path("report.html").write_text(_html(blocks, o.out))
    numbers = {}
    for (slope, c), res in gaits.items():
        s = res.steps
        key = str(slope) if c == cfg.c_table else f"{slope} c {c:g}"
        numbers[key] = {
            "status": res.status.value, "period": res.period, "c": c,
            "th1dot_plus": float(s.th1dot_plus[-1]),
            "step_period": float(s.step_period[-1]), "step_speed": float(s.step_speed[-1]),
            "r_min": float(s.r_min[-1]), "r_max": float(s.r_max[-1]),
            "normal_force_min": float(s.normal_force_min[-1]),
            "feasibility": None if res.feasibility is None else res.feasibility.to_dict()}
    feas = [{"figure": stem, "label": label, **feasibility_share(df)}
            for stem, label, df in frames]
    claims_json = {"provenance": o.numbers.get("provenance", {}), "gaits": numbers,
                   "claims": [c.__dict__ for c in claims], "feasibility": feas,
                   "config": o.numbers.get("config", {})}
    with open(o.path("claims.json"), "w") as fh:
        json.dump(claims_json, fh, indent=1, default=float)
    return claims
