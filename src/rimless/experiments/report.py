"""The claims report: every claim of the paper's Sections III-A to III-C against the model.

Verdicts are computed from the data with the criteria written next to them; nothing is
edited by hand. The same blocks are rendered to Markdown (``report.md``) and to one
self-contained HTML page (``report.html``, figures embedded as base64 PNG).
"""

from __future__ import annotations

import base64
import html
import json
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["write_report"]


@dataclass
class Claim:
    section: str
    claim: str
    model: str
    verdict: str  # reproduced | partly | not reproduced
    figure: str


def _speed_jumps(sub):
    """Slopes where the mean step speed jumps: a change between neighbouring slopes larger
    than 5 times the median change (a 'discontinuity' of Fig. 5)."""
    sub = sub[sub["class"].str.startswith("period-") | (sub["class"] == "none")]
    sub = sub[np.isfinite(sub.step_speed_mean)].sort_values("slope")
    v = sub.step_speed_mean.to_numpy()
    x = sub.slope.to_numpy()
    d = np.diff(v)  # between neighbouring walking gaits (failures skipped)
    if d.size < 3:
        return []
    thr = 5 * np.median(np.abs(d))
    # upward jumps only: the paper's discontinuities are where "the speed increases"
    return [float(0.5 * (a + b)) for a, b, dd in zip(x[:-1], x[1:], d) if dd > thr]


def _classes(df):
    c = df["class"]
    return {"period-1": int((c == "period-1").sum()),
            "period>1": int(c.str.startswith("period-").sum() - (c == "period-1").sum()),
            "aperiodic": int((c == "none").sum()),
            "failed": int((~c.str.startswith("period-") & (c != "none")).sum())}


def _fmt_classes(d):
    return (f"{d['period-1']} period-1, {d['period>1']} longer periods, "
            f"{d['aperiodic']} aperiodic, {d['failed']} fell or failed")


def build_claims(cfg, gaits, orbits, sweep, df6, cont, brc):
    claims: list[Claim] = []
    g18, g13 = gaits[0.18], gaits[0.13]
    s18, s13 = g18.steps, g13.steps
    p = g18.params
    claims.append(Claim(
        "III-A", "At slope 0.18 rad a period-1 gait emerges (Fig. 3).",
        f"period {g18.period}; th1dot+ = {s18.th1dot_plus[-1]:.6f} rad/s, step period "
        f"{g18.last_period_mean('step_period'):.6f} s, speed "
        f"{g18.last_period_mean('step_speed'):.6f} m/s; Floquet multipliers "
        + ", ".join(f"{abs(m):.4f}" for m in orbits[0.18].multipliers) + " (moduli)",
        "reproduced" if g18.period == 1 else "not reproduced", "fig3_gait_slope018"))
    claims.append(Claim(
        "III-A", "The actual radius-ankle-angle mapping strictly follows the designed one "
        "(Fig. 3a).",
        "true by construction: the radius is the function of the ankle angle (Eq. 4); "
        + ("the ankle stays on the linear piece" if not s18.off_linear.any() else
           "but the ankle leaves the linear piece in some steps (the clamped radius)"),
        "reproduced" if not s18.off_linear.any() else "partly", "fig3_gait_slope018"))
    r_lo, r_hi = float(s18.r_min[-1]), float(s18.r_max[-1])
    above = r_hi > p.rd
    claims.append(Claim(
        "III-A", "The radius does not settle at r_d but oscillates, in a range smaller than "
        "r_d, because the ground pushes the foot up.",
        f"r in [{r_lo * 1e3:.3f}, {r_hi * 1e3:.3f}] mm against r_d = {p.rd * 1e3:g} mm: it "
        "oscillates and is mostly below r_d" + (", but exceeds it briefly" if above else "")
        + f"; the normal force reaches {s18.normal_force_min[-1]:.3f} N"
        + (", i.e. the ground pulls on the foot for part of the stance"
           if s18.normal_force_min[-1] < 0 else " (the ground only pushes)"),
        "partly" if above or s18.normal_force_min[-1] < 0 else "reproduced",
        "fig3_gait_slope018"))
    o13 = orbits[0.13]
    pds = [b for b in brc.bifurcations if b.type == "period-doubling"]
    pd_txt = f"c = {pds[0].value:.4f} N s/m" if pds else "not found in c in [1, 5]"
    mu = o13.multipliers
    real = bool(np.all(np.abs(mu.imag) < 1e-9))
    dist = float(np.min(np.abs(mu + 1))) if mu.size else math.nan
    mu_txt = ", ".join(f"{m.real:.4f}" if abs(m.imag) < 1e-9 else f"{m.real:.4f}{m.imag:+.4f}j"
                       for m in mu)
    claims.append(Claim(
        "III-A", "At slope 0.13 rad a period-2 gait emerges (Fig. 4).",
        f"period {g13.period} (th1dot+ = {s13.th1dot_plus[-1]:.6f} rad/s, step period "
        f"{g13.last_period_mean('step_period'):.6f} s, speed "
        f"{g13.last_period_mean('step_speed'):.6f} m/s); the period-{o13.period} orbit is "
        f"{'stable' if o13.stable else 'unstable'} with {'real ' if real else ''}multipliers "
        f"{mu_txt} (nearest to -1 at distance {dist:.3f}). Continuing in the damping c, the "
        f"period-1 orbit doubles at {pd_txt} (Fig. 8); with Table I's c = 5 the model is "
        + (f"period-{g13.period}" if g13.period else "aperiodic"),
        "reproduced" if g13.period == 2 else "not reproduced", "fig4_gait_slope013"))
    t1 = sweep[(sweep.rd == 0.045) & (sweep.k == 500.0)]
    lo = _classes(t1[t1.slope < 0.18])
    hi = _classes(t1[t1.slope >= 0.18])
    frac = lambda d: d["period-1"] / max(1, sum(d.values()))  # noqa: E731
    claims.append(Claim(
        "III-A", "Larger slopes (more energy) make the compliant gait converge; smaller ones "
        "lead to multi-periodic gaits.",
        f"Table I (r_d 0.045, k 500) along the Fig. 5 sweep: slopes < 0.18: {_fmt_classes(lo)}; "
        f"slopes >= 0.18: {_fmt_classes(hi)}",
        "reproduced" if frac(hi) > frac(lo) and lo["period>1"] + lo["aperiodic"] > 0
        else ("partly" if frac(hi) > frac(lo) else "not reproduced"), "fig5_slope_sweep"))
    # III-B
    rd25 = sweep[sweep.rd == 0.025]
    piv = rd25.pivot_table(index="slope", columns="k", values="step_period_mean")
    allper = rd25.groupby("slope")["class"].apply(lambda c: (c == "period-1").all())
    piv = piv[allper.reindex(piv.index).fillna(False).to_numpy()]
    rel = ((piv.max(axis=1) - piv.min(axis=1)) / piv.mean(axis=1)).to_numpy()
    spread_med = float(np.nanmedian(rel)) if len(piv) else math.nan
    spread_max = float(np.nanmax(rel)) if len(piv) else math.nan
    worst = float(piv.index[int(np.nanargmax(rel))]) if len(piv) else math.nan
    c25 = _classes(rd25)
    claims.append(Claim(
        "III-B", "r_d = 0.025 m: as the slope increases the gait tends to stability, and the "
        "stiffness k has almost no effect (Fig. 5a, b).",
        f"{_fmt_classes(c25)} over all k; where all four k walk period-1 the step periods "
        f"differ between k by {spread_med * 100:.2f} % (median over slopes), at most "
        f"{spread_max * 100:.1f} % (at slope {worst:g}, the slowest gaits)",
        "reproduced" if spread_max < 0.05 else ("partly" if spread_med < 0.05 else
                                                "not reproduced"), "fig5_slope_sweep"))
    n_have_035 = 0
    for rd, letters in ((0.035, "c, d"), (0.045, "e, f")):
        sub = sweep[sweep.rd == rd]
        jumps = {k: _speed_jumps(sub[sub.k == k]) for k in cfg.ks}
        # r_d 0.035: the paper says "greater than 0.25 rad"; r_d 0.045: "high slopes",
        # read here as slopes >= 0.2
        lim = 0.25 if rd == 0.035 else 0.2
        high = {k: [j for j in v if j >= lim] for k, v in jumps.items()}
        first = {k: (min(v) if v else None) for k, v in high.items()}
        txt = "; ".join(f"k {k:g}: " + (", ".join(f"{j:.3f}" for j in v[:4]) if v else "none")
                        for k, v in high.items())
        have = [k for k in cfg.ks if first[k] is not None]
        ordered = len(have) >= 2 and all(
            first[a] <= first[b] for a, b in zip(sorted(have), sorted(have)[1:]))
        claim = (f"r_d = {rd} m: discontinuities appear at high slopes (> 0.25 rad) with "
                 "higher speeds, earlier for smaller k" if rd == 0.035 else
                 f"r_d = {rd} m: the high-slope discontinuities are more pronounced, with "
                 "higher speeds; at low slopes nonlinear phenomena and bifurcations are "
                 "stronger")
        cls = _classes(sub[sub.slope < 0.15])
        every = "; ".join(f"k {k:g}: " + (", ".join(f"{j:.3f}" for j in v[:5]) or "none")
                          for k, v in jumps.items())
        model = (f"upward jumps of the speed (> 5x the median change between neighbouring "
                 f"walking gaits) at slopes >= {lim:g}: {txt}. All jumps: {every}. "
                 f"Low slopes (< 0.15): {_fmt_classes(cls)}")
        if rd == 0.035:  # jumps above 0.25 for every k, earlier for smaller k
            verdict = ("reproduced" if len(have) == len(cfg.ks) and ordered else
                       "partly" if have else "not reproduced")
            n_have_035 = len(have)
        else:  # more k with high-slope jumps than at r_d 0.035, and more non-period-1
            # gaits at low slopes than r_d 0.025 has
            low25 = _classes(sweep[(sweep.rd == 0.025) & (sweep.slope < 0.15)])
            richer = (cls["period>1"] + cls["aperiodic"]) > (low25["period>1"]
                                                             + low25["aperiodic"])
            # "more pronounced": at least half of the k show them, and more than at 0.035
            more_jumps = len(have) >= max(1, len(cfg.ks) // 2) and len(have) > n_have_035
            verdict = ("reproduced" if richer and more_jumps else
                       "partly" if richer or more_jumps else "not reproduced")
            model += (f"; r_d 0.025 at low slopes: {_fmt_classes(low25)}; k with high-slope "
                      f"jumps: {len(have)} here, {n_have_035} at r_d 0.035")
        claims.append(Claim("III-B", claim + f" (Fig. 5{letters}).", model, verdict,
                            "fig5_slope_sweep"))
    # III-C
    c6 = _classes(df6)
    route = c6["period-1"] > 0 and c6["period>1"] > 0 and c6["aperiodic"] > 0
    claims.append(Claim(
        "III-C", f"At r_d = {cfg.fig6_rd} m, k = {cfg.fig6_k:g} N/m the diagram against slope "
        "shows single-cycle, multi-cycle, bifurcation and chaotic gaits (Fig. 6a).",
        f"{_fmt_classes(c6)} over {len(df6)} slopes"
        + "; continuation bifurcations: " + (", ".join(
            f"{b.type} at {b.value:.4f}" for br in (cont[1], cont[2]) for b in br.bifurcations)
            or "none"),
        "reproduced" if route else ("partly" if c6["period>1"] or c6["aperiodic"] else
                                    "not reproduced"), "fig6_bifurcation"))
    per1 = df6[df6["class"] == "period-1"]
    n = cfg.n_last
    if len(per1):
        dt = per1[f"t1_minus_t2_{n - 1}"].to_numpy()
        T = per1[f"step_period_{n - 1}"].to_numpy()
        rel = np.abs(dt) / T
        med_abs, med_rel = float(np.nanmedian(np.abs(dt))), float(np.nanmedian(rel))
        bnd = float(np.nanmean(per1[f"t2_boundary_{n - 1}"]))
        model = (f"over the {len(per1)} period-1 slopes |t1 - t2| has median {med_abs * 1e3:.1f} ms, "
                 f"{med_rel * 100:.1f} % of the step period (t2 on a step boundary in "
                 f"{bnd * 100:.0f} % of them)")
        verdict = "reproduced" if med_rel < 0.05 else ("partly" if med_rel < 0.15 else
                                                         "not reproduced")
    else:
        model, verdict = "no period-1 gait in the sweep", "not reproduced"
    claims.append(Claim("III-C", "For period-1 gaits t1 - t2 is almost 0 (Fig. 6b): the radius "
                        "peaks when th1 crosses 0.", model, verdict, "fig6_bifurcation"))
    tpe = df6[f"tpe_minus_t2_{n - 1}"] - df6[f"t1_minus_t2_{n - 1}"]
    claims.append(Claim(
        "III-C", "The potential-energy barrier of the rimless wheel peaks at th1 = 0.",
        f"on the slope the true peak of the gravity potential comes "
        f"{abs(np.nanmedian(tpe)) * 1e3:.1f} ms (median) "
        f"{'after' if np.nanmedian(tpe) > 0 else 'before'} th1 = 0: the foot centre is off "
        "the leg axis, the foot rolls and gravity is tilted, so t1 is a proxy for the "
        "barrier, not its maximum",
        "partly", "fig6_bifurcation"))
    return claims


def _blocks(o, cfg, claims, orbits, cont, brc, uni, sens, df6):
    start, up, down = cont
    B = []
    B.append(("h1", "rimless: reproducing Zheng et al., Passive Rimless Wheel with Compliant Feet"))
    B.append(("p", f"Regenerated by `rimless paper{' --quick' if cfg.quick else ''}` from the "
                   "model with the defaults of docs/model.md (Table I, literal impact Eq. 19, "
                   "bilateral contact, RK45 rtol = atol = 1e-6, max step 1 ms, 20 s transient). "
                   f"Slope step {cfg.slope_step:g} rad. Nothing is tuned to match the paper."))
    counts = {v: sum(c.verdict == v for c in claims) for v in ("reproduced", "partly",
                                                              "not reproduced")}
    B.append(("h2", "Claims of the paper, side by side with the model"))
    B.append(("p", f"{counts['reproduced']} reproduced, {counts['partly']} partly, "
                   f"{counts['not reproduced']} not reproduced."))
    B.append(("table", ["section", "paper", "model", "verdict", "figure"],
              [[c.section, c.claim, c.model, c.verdict, c.figure] for c in claims]))
    captions = {
        "fig3_gait_slope018": "Fig. 3: the gait at slope 0.18 (period-1).",
        "fig4_gait_slope013": "Fig. 4: the gait at slope 0.13 (the paper: period-2).",
        "fig5_slope_sweep": "Fig. 5: step period and speed against slope, three r_d, four k.",
        "fig6_bifurcation": "Fig. 6: bifurcation diagram and t1 - t2 at r_d 0.045, k 800.",
        "fig7_continuation_slope": "Beyond the paper: continuation over the Fig. 6 range.",
        "fig8_continuation_c": "Beyond the paper: continuation in c at slope 0.13.",
        "fig9_feasibility": "Beyond the paper: normal force, friction demand, unilateral contact.",
    }
    B.append(("h2", "Figures"))
    for stem, cap in captions.items():
        B.append(("img", f"{stem}.png", cap))
    B.append(("h2", "Periodic orbits and bifurcations"))
    rows = []
    for slope, orb in orbits.items():
        rows.append([f"{slope}", str(orb.period), ", ".join(f"{v:.6f}" for v in orb.fixed_point),
                     ", ".join(f"{m.real:.5f}{m.imag:+.5f}j" for m in orb.multipliers),
                     "yes" if orb.stable else "no"])
    B.append(("table", ["slope", "period", "fixed point (th1+, th1dot+, th2dot+)",
                        "multipliers", "stable"], rows))
    bif_rows = [[f"slope (from {start:g})", b.type, f"{b.value:.6f}", str(b.period)]
                for br in (down, up) for bb in br.all_branches() for b in bb.bifurcations]
    bif_rows += [["c (slope 0.13)", b.type, f"{b.value:.6f}", str(b.period)]
                 for bb in brc.all_branches() for b in bb.bifurcations]
    B.append(("table", ["continuation in", "type", "value", "period of the branch"],
              bif_rows or [["-", "none found", "-", "-"]]))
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
    B.append(("table", ["slope", "variant", "status", "period", "th1dot+ [rad/s]",
                        "step period [s]", "speed [m/s]", "min normal force [N]"],
              [[f"{r.slope}", r.variant, r.status, "none" if r.period is None or
                (isinstance(r.period, float) and math.isnan(r.period)) else str(int(r.period)),
                f"{r.th1dot_plus:.6f}", f"{r.step_period:.6f}", f"{r.step_speed:.6f}",
                f"{r.normal_force_min:.4f}"] for r in sens.itertuples()]))
    B.append(("h2", "Run"))
    B.append(("p", "Stage times: " + ", ".join(f"{k} {v:.1f} s" for k, v in o.timings.items())
              + ". Data beside every figure as CSV; the numbers of this page in claims.json."))
    return B


def _md(blocks):
    out = []
    for b in blocks:
        if b[0] == "h1":
            out.append(f"# {b[1]}\n")
        elif b[0] == "h2":
            out.append(f"\n## {b[1]}\n")
        elif b[0] == "p":
            out.append(b[1] + "\n")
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
figcaption{font-size:0.9em;color:#444}h1{font-size:1.5em}h2{border-bottom:1px solid #ccc}"""


def _html(blocks, out_dir):
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'>",
             "<title>rimless: paper reproduction</title>", f"<style>{_CSS}</style></head><body>"]
    for b in blocks:
        if b[0] in ("h1", "h2"):
            parts.append(f"<{b[0]}>{html.escape(b[1])}</{b[0]}>")
        elif b[0] == "p":
            parts.append(f"<p>{html.escape(b[1])}</p>")
        elif b[0] == "table":
            parts.append("<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in b[1])
                         + "</tr>")
            for row in b[2]:
                cells = []
                for c in row:
                    cls = {"reproduced": "reproduced", "partly": "partly",
                           "not reproduced": "not"}.get(str(c), "")
                    cells.append(f"<td class='{cls}'>{html.escape(str(c))}</td>")
                parts.append("<tr>" + "".join(cells) + "</tr>")
            parts.append("</table>")
        elif b[0] == "img":
            data = base64.b64encode((out_dir / b[1]).read_bytes()).decode()
            parts.append(f"<figure><img alt='{html.escape(b[2])}' "
                         f"src='data:image/png;base64,{data}'><figcaption>{html.escape(b[2])}"
                         "</figcaption></figure>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(o, cfg, gaits, orbits, sweep, df6, cont, brc, uni, sens):
    claims = build_claims(cfg, gaits, orbits, sweep, df6, cont, brc)
    blocks = _blocks(o, cfg, claims, orbits, cont, brc, uni, sens, df6)
    o.path("report.md").write_text(_md(blocks))
    o.path("report.html").write_text(_html(blocks, o.out))
    numbers = {}
    for slope, res in gaits.items():
        s = res.steps
        numbers[str(slope)] = {
            "status": res.status.value, "period": res.period,
            "th1dot_plus": float(s.th1dot_plus[-1]),
            "step_period": float(s.step_period[-1]), "step_speed": float(s.step_speed[-1]),
            "r_min": float(s.r_min[-1]), "r_max": float(s.r_max[-1]),
            "normal_force_min": float(s.normal_force_min[-1])}
    claims_json = {"gaits": numbers,
                   "claims": [c.__dict__ for c in claims],
                   "config": o.numbers.get("config", {})}
    with open(o.path("claims.json"), "w") as fh:
        json.dump(claims_json, fh, indent=1, default=float)
    return claims
