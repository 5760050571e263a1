"""The (slope, c) plane of the paper's report: period-doubling and fold curves from
two-parameter continuation over a brute-force class map, and the Lyapunov spectrum
across the chaotic window.

``plane_section(out_dir, quick=False)`` computes, writes the figures (PNG + PDF) with their
data (CSV) into ``out_dir`` and returns the section's Markdown. Two panels: Table I (rd
0.045, k 500) and Fig. 6's rd 0.045, k 800. In each:
- the class map: every (slope, c) of a coarse grid simulated from the paper's initial
  condition (restart mode, 30 s, the gait classifier on the trailing window: period-p,
  aperiodic = no period <= 8, not converged, or the failure status); a restart map sees
  one attractor per cell, so coexisting gaits (the snaking folds) show only where the
  paper's start lands;
- the PD curve of the period-1 gait, started at the first period doubling of the branch
  continued in c (from Table I's c down) at slope 0.13, continued in (c, slope)
  over the grid's slopes; the period-1 gait is stable above it (checked at the start:
  the branch is stable above its PD point) and doubles below;
- where ``fold_search`` gives a slope range at Table I's c, the fold curves of the
  period-1 gait from the folds the slope branch meets there, continued in (slope, c).
The paper's period-2 claim at slope 0.13 becomes the position of Table I's c relative
to the PD curve's c at that slope, with the curve's c at slopes 0.10, 0.13, 0.16.

The Lyapunov panel: the QR spectrum (``lyapunov_scan``) at rd 0.045, k 800, c 2.5 across
the window of Fig. 10, the largest exponent with two batch-means standard errors.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rimless.analysis import StepMap, continue_orbit, find_orbit
from rimless.analysis.bifurcation import classify
from rimless.analysis.continuation2 import continue_bifurcation
from rimless.analysis.lyapunov import lyapunov_scan
from rimless.hybrid.batch import simulate_batch
from rimless.models.compliant.params import Params

__all__ = ["PlaneConfig", "plane_section", "plane_classes"]


@dataclass(frozen=True)
class PlaneConfig:
    """The section's settings; ``quick`` makes every grid coarser (for tests)."""

    quick: bool = False
    slopes: tuple[float, float] = (0.05, 0.25)
    cs: tuple[float, float] = (0.5, 6.0)
    panels: tuple[tuple[float, float], ...] = ((0.045, 500.0), (0.045, 800.0))
    c_table: float = 5.0
    paper_slope: float = 0.13
    report_slopes: tuple[float, ...] = (0.10, 0.13, 0.16)
    # slope ranges (from, to) at Table I's c where the slope branch is searched for folds,
    # per panel (the k 800 branch snakes through folds at 0.129 and 0.149)
    fold_search: tuple[tuple[float, float] | None, ...] = (None, (0.14, 0.12))
    lyap_k: float = 800.0
    lyap_c: float = 2.5
    lyap_window: tuple[float, float] = (0.06, 0.10)

    @property
    def slope_step(self) -> float:
        return 0.04 if self.quick else 0.02

    @property
    def c_step(self) -> float:
        return 1.1 if self.quick else 0.5

    @property
    def curve_points(self) -> int:
        return 14 if self.quick else 40

    # the curves' arclength steps (scaled: param2's range counts 1): long, since the
    # figure needs shape, and exact values come from Newton on the curve (crossings)
    curve_ds: float = 1 / 20
    curve_ds_max: float = 1 / 8

    @property
    def lyap_step(self) -> float:
        return 0.02 if self.quick else 0.005

    @property
    def lyap_steps(self) -> int:
        return 80 if self.quick else 200

    @property
    def lyap_transient(self) -> int:
        return 20 if self.quick else 30


def _grid(lo: float, hi: float, step: float) -> np.ndarray:
    return np.round(np.arange(lo, hi + 0.5 * step, step), 10)


def plane_classes(cfg: PlaneConfig, rd: float, k: float):
    """The class map of one panel: a DataFrame (slope, c, class, status, period)."""
    slopes, cs = _grid(*cfg.slopes, cfg.slope_step), _grid(*cfg.cs, cfg.c_step)
    pts = [Params(slope=float(s), c=float(c), rd=rd, k=k) for s in slopes for c in cs]
    df = simulate_batch(pts, 30.0, n_last=16)
    df["class"] = [classify(s, p, g)
                   for s, p, g in zip(df.status, df.period, df.gait_class, strict=True)]
    df["rd"], df["k"] = rd, k
    return df[["rd", "k", "slope", "c", "class", "status", "period"]]


def _pd_curve(cfg: PlaneConfig, rd: float, k: float):
    """The period-1 PD curve through slope ``paper_slope`` (None and why when none)."""
    m = StepMap(Params(slope=cfg.paper_slope, rd=rd, k=k))
    cv = continue_bifurcation(m, "period-doubling", "c", "slope", cfg.slopes,
                              search=(cfg.c_table, cfg.cs[0]), bounds=cfg.cs,
                              max_points=cfg.curve_points, ds=cfg.curve_ds,
                              ds_max=cfg.curve_ds_max)
    return cv


def _fold_curves(cfg: PlaneConfig, rd: float, k: float, search):
    """Fold curves in (slope, c) from every fold the slope branch meets in ``search`` at
    Table I's c."""
    if search is None:
        return []
    m = StepMap(Params(slope=search[0], rd=rd, k=k, c=cfg.c_table))
    br = continue_orbit(m, "slope", search[0], search[1], switch=False, max_points=60)
    out = []
    for b in (b for b in br.bifurcations if b.type == "fold"):
        mb = m.with_param("slope", b.value)
        out.append(continue_bifurcation(mb, "fold", "slope", "c", cfg.cs, start=b,
                                        bounds=cfg.slopes, max_points=cfg.curve_points,
                                        ds=cfg.curve_ds, ds_max=cfg.curve_ds_max))
    return out


def _c_on(cv, slope: float) -> list[float]:
    """The PD curve's c values at ``slope`` (every crossing; [] outside the curve)."""
    return [float(p.values[0]) for p in cv.crossings(slope)] if cv.points else []


def _fmt_cs(cs: list[float]) -> str:
    return " and ".join(f"{c:.6g}" for c in cs) + " N s/m" if cs else "not on the curve"


def plane_section(out_dir: str | Path, quick: bool = False,
                  cfg: PlaneConfig | None = None) -> str:
    """Compute the section, write ``plane_slope_c.{png,pdf,csv}``,
    ``plane_curves.csv``, ``plane_lyapunov.{png,pdf,csv}`` into ``out_dir``; return the
    Markdown (statements computed from the data, criteria stated)."""
    from rimless.plotting.figures import plot_lyapunov_spectrum, plot_plane, save

    cfg = cfg or PlaneConfig(quick=quick)
    out = Path(out_dir)
    t0 = time.perf_counter()
    panels = []
    for (rd, k), fsearch in zip(cfg.panels, cfg.fold_search, strict=True):
        classes = plane_classes(cfg, rd, k)
        pd = _pd_curve(cfg, rd, k)
        folds = _fold_curves(cfg, rd, k, fsearch)
        panels.append({"rd": rd, "k": k, "classes": classes, "pd": pd, "folds": folds})
    import pandas as pd_

    pd_.concat([p["classes"] for p in panels], ignore_index=True).to_csv(
        out / "plane_slope_c.csv", index=False)
    rows = []
    for p in panels:
        for cv in [p["pd"], *p["folds"]]:
            if cv.points:
                df = cv.to_pandas()
                df.insert(0, "rd", p["rd"])
                df.insert(1, "k", p["k"])
                rows.append(df)
    if rows:
        pd_.concat(rows, ignore_index=True).to_csv(out / "plane_curves.csv", index=False)
    fig = plot_plane(panels, c_table=cfg.c_table)
    for ext in ("png", "pdf"):
        save(fig, out / f"plane_slope_c.{ext}")
    lyap = lyapunov_scan("slope", _grid(*cfg.lyap_window, cfg.lyap_step),
                         base=Params(k=cfg.lyap_k, c=cfg.lyap_c), n=cfg.lyap_steps,
                         transient=cfg.lyap_transient)
    lyap.to_csv(out / "plane_lyapunov.csv", index=False)
    fig = plot_lyapunov_spectrum(lyap, "slope")
    for ext in ("png", "pdf"):
        save(fig, out / f"plane_lyapunov.{ext}")
    wall = time.perf_counter() - t0
    return _markdown(cfg, panels, lyap, wall)


def _markdown(cfg: PlaneConfig, panels, lyap, wall: float) -> str:
    slopes = _grid(*cfg.slopes, cfg.slope_step)
    cs = _grid(*cfg.cs, cfg.c_step)
    lines = ["## The (slope, c) plane", "",
             f"Class map: {len(slopes)} slopes x {len(cs)} damping values "
             f"(slope {cfg.slopes[0]:g}..{cfg.slopes[1]:g} step {cfg.slope_step:g}, c "
             f"{cfg.cs[0]:g}..{cfg.cs[1]:g} step {cfg.c_step:g}) per panel, each from the "
             "paper's initial condition (30 s, classified on the trailing window; one "
             "attractor per cell). Curves: two-parameter continuation of the period-1 "
             "gait's period doubling (PD, started at slope "
             f"{cfg.paper_slope:g} on the branch continued in c) and of its folds; the "
             "period-1 gait is stable above the PD curve and doubles below it.", "",
             "![The (slope, c) plane](plane_slope_c.png)", ""]
    table = panels[0]
    for p in panels:
        cv = p["pd"]
        name = (f"Table I (rd {p['rd']:g}, k {p['k']:g})" if p is table
                else f"rd {p['rd']:g}, k {p['k']:g}")
        if not cv.points:
            lines += [f"- {name}: no PD curve ({cv.reason}).", ""]
            continue
        at = {s: _c_on(cv, s) for s in cfg.report_slopes}
        vals = cv.values()
        imax = int(np.argmax(vals[:, 0]))
        lines.append(f"- {name}: the PD curve's c at slopes "
                     + ", ".join(f"{s:g}: {_fmt_cs(c)}" for s, c in at.items())
                     + f"; its largest c on the computed points is "
                       f"{vals[imax, 0]:.4g} at slope {vals[imax, 1]:.4g} (the curve "
                       f"covers slopes {vals[:, 1].min():.4g}..{vals[:, 1].max():.4g}: "
                       f"{cv.reason})."
                     + "".join(f" {c.type} at (c {c.values[0]:.4g}, slope "
                               f"{c.values[1]:.4g})." for c in cv.codim2))
        for f in p["folds"]:
            if f.points:
                v = f.values()
                lines.append(f"  Fold curve from the fold at slope "
                             f"{f.points[f.start_index].values[0]:.4g}, c {cfg.c_table:g}: "
                             f"slopes {v[:, 0].min():.4g}..{v[:, 0].max():.4g} over c "
                             f"{v[:, 1].min():.3g}..{v[:, 1].max():.3g} ({f.reason}).")
        agree, n_cells = _map_agreement(p["classes"], cv)
        lines.append(f"  Class map against the curve: of {n_cells} cells within the curve's "
                     f"slopes, {agree} are period-1 exactly where they lie above it (criterion: "
                     "period-1 above, any other class below).")
        lines.append("")
    lines += _claim(cfg, table)
    lines += ["", "![Largest Lyapunov exponent (QR) in the chaotic window](plane_lyapunov.png)",
              "", _lyap_text(cfg, lyap), "",
              f"(section computed in {wall:.0f} s{', quick grids' if cfg.quick else ''})", ""]
    return "\n".join(lines)


def _map_agreement(classes, cv) -> tuple[int, int]:
    """Cells within the curve's slope range whose class is period-1 iff c lies above the
    curve's c at their slope (linear interpolation of the curve's points, which are a
    function of slope here: the PD curve c(slope))."""
    if not cv.points:
        return 0, 0
    v = cv.values()
    o = np.argsort(v[:, 1])
    s_pts, c_pts = v[o, 1], v[o, 0]
    sub = classes[(classes.slope >= s_pts[0]) & (classes.slope <= s_pts[-1])]
    above = sub.c.to_numpy() > np.interp(sub.slope.to_numpy(), s_pts, c_pts)
    p1 = (sub["class"] == "period-1").to_numpy()
    return int(np.sum(above == p1)), int(len(sub))


def _claim(cfg: PlaneConfig, table) -> list[str]:
    """The paper's period-2 claim at slope 0.13 against the Table I PD curve."""
    cv = table["pd"]
    cs = _c_on(cv, cfg.paper_slope)
    c_pd = cs[0] if len(cs) == 1 else math.nan
    if not math.isfinite(c_pd):
        return [f"**Period-2 at slope {cfg.paper_slope:g} (paper):** the PD curve crosses "
                f"that slope {len(cs)} times ({_fmt_cs(cs)}); no single statement."]
    m = StepMap(Params(slope=cfg.paper_slope, c=cfg.c_table))
    g, _ = m.guess()
    o = find_orbit(m, g, 1)
    stable = o.converged and o.stable
    side = "above" if cfg.c_table > c_pd else "below"
    verdict = ("so the model's gait there is period-1, not the paper's period-2"
               if side == "above" and stable else
               "so the model's period-1 gait there has doubled, as the paper reports"
               if side == "below" else "and the period-1 orbit is not stable there")
    rho = f"{o.spectral_radius:.4f}" if o.converged else "n/a"
    return [f"**Period-2 at slope {cfg.paper_slope:g} (paper):** the period-1 gait doubles "
            f"at c = {c_pd:.6g} N s/m on the PD curve; Table I's c = {cfg.c_table:g} lies "
            f"{abs(cfg.c_table - c_pd):.4g} N s/m {side} it, where the period-1 orbit is "
            f"{'stable' if stable else 'not stable'} (spectral radius {rho}), {verdict}. "
            f"The paper's period-2 gait at slope {cfg.paper_slope:g} needs c < {c_pd:.4g} "
            "(criterion: the side of the PD curve on which Table I's c lies, and the "
            "stability of the period-1 orbit at Table I)."]


def _lyap_text(cfg: PlaneConfig, lyap) -> str:
    ok = lyap[lyap.status == "ok"]
    pos = ok[ok.lambda1 > 2 * ok.stderr1]
    return (f"Lyapunov spectrum (QR method on the step map's Jacobians; {cfg.lyap_steps} "
            f"steps after {cfg.lyap_transient}) at rd 0.045, k {cfg.lyap_k:g}, c "
            f"{cfg.lyap_c:g}, slopes {cfg.lyap_window[0]:g}..{cfg.lyap_window[1]:g} step "
            f"{cfg.lyap_step:g}: {len(ok)} of {len(lyap)} slopes walk; the largest exponent "
            f"exceeds two standard errors at {len(pos)} of them"
            + (f" ({', '.join(f'{s:g}' for s in pos.slope)}; at most "
               f"{pos.lambda1.max():.3f} per step)" if len(pos) else "")
            + " (criterion: chaos = lambda1 > 2 standard errors).")
