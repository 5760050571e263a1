"""The (slope, c) plane of the paper's report: period-doubling and fold curves from
two-parameter continuation over a brute-force class map, and the Lyapunov spectrum
across the chaotic window.

``plane_section(out_dir, quick=False)`` computes, writes the figures (PNG + PDF) with their
data (CSV) into ``out_dir`` and returns (the section's Markdown, the names of the files it
wrote). Two panels: Table I (rd 0.045, k 500) and Fig. 6's rd 0.045, k 800. In each:
- the class map: every (slope, c) of a coarse grid simulated from the paper's initial
  condition (restart mode, 30 s, the gait classifier on the trailing window: period-p,
  aperiodic = no period <= 8 and a largest Lyapunov exponent above 0 beyond its
  uncertainty, not converged, or the failure status); a restart map sees
  one attractor per cell, so coexisting gaits (the snaking folds) show only where the
  paper's start lands;
- the PD curve of the period-1 gait, started at the first period doubling of the branch
  continued in c (from Table I's c down) at slope 0.13, continued in (c, slope)
  over the grid's slopes. Its orientation is measured, not assumed: the period-1 orbit is
  shot by Newton at c_pd +- ``side_dc`` on the curve's slope-0.13 crossing, and the side
  where it is stable (if exactly one) is printed and used to compare the class map;
- at each of ``report_slopes``, the first period doubling of the period-1 gait the paper's
  start lands on at Table I's c, continued in c: where it is off the PD curve the start
  lies on a second period-1 branch with its own period doubling (at slope 0.10, Table I:
  c 2.740 against the curve's); diamonds in the figure;
- where ``fold_search`` gives a slope range at Table I's c (set by hand per panel, not
  derived; the Markdown says so), the fold curves of the period-1 gait from the folds
  the slope branch meets there, continued in (slope, c).
At slope 0.13 the section states the side of the PD curve on which Table I's c lies, the
period-1 orbit's measured stability there and the brute-force class from the paper's
initial condition; the paper's period-2 claim itself is judged in the claims table.

The Lyapunov panel: the QR spectrum (``lyapunov_scan``) at rd ``lyap_rd``, k ``lyap_k``, c
``lyap_c`` (0.045, 800, 2.5) across the window of Fig. 10, the largest exponent with two
batch-means standard errors.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rimless.analysis import MapFailure, StepMap, continue_orbit, find_orbit
from rimless.analysis.bifurcation import classify
from rimless.analysis.confirmed import simulate_batch
from rimless.analysis.continuation2 import continue_bifurcation
from rimless.analysis.lyapunov import lyapunov_scan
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
    # per panel, set by hand (None: no search); the Markdown prints them
    fold_search: tuple[tuple[float, float] | None, ...] = (None, (0.14, 0.12))
    # the offset in c from the PD point at which the period-1 orbit's stability is shot
    # on either side [N s/m]: small against the curve's c, large against the step map's
    # ~1e-6 multiplier noise
    side_dc: float = 0.05
    lyap_rd: float = 0.045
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


def _brute_force(pts: list[Params]):
    """Each point simulated from the paper's initial condition for 30 s and classified: the
    batch's summary (one row per point) with its ``class``."""
    df = simulate_batch(pts, 30.0, n_last=16).summary.copy()
    df["class"] = [classify(s, p, g)
                   for s, p, g in zip(df.status, df.period, df.gait_class, strict=True)]
    return df


def plane_classes(cfg: PlaneConfig, rd: float, k: float):
    """The class map of one panel: a DataFrame (slope, c, class, status, period)."""
    slopes, cs = _grid(*cfg.slopes, cfg.slope_step), _grid(*cfg.cs, cfg.c_step)
    df = _brute_force([Params(slope=float(s), c=float(c), rd=rd, k=k)
                       for s in slopes for c in cs])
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
    """The PD curve's c values at ``slope`` (every crossing, Newton on the curve's
    equations; [] outside the curve)."""
    return [float(p.values[0]) for p in cv.crossings(slope)] if cv.points else []


def _fmt_cs(cs: list[float]) -> str:
    return " and ".join(f"{c:.6g}" for c in cs) + " N s/m" if cs else "not on the curve"


# Two period-1 doublings at one slope are the same point of the PD curve when their c
# agree to this [N s/m]: both are located to ~1e-6 (the continuation's bisection and Newton
# on the curve's equations), the branches' PDs at the report slopes differ by > 1e-2.
SAME_PD = 1e-4


def _start_pd(cfg: PlaneConfig, rd: float, k: float, slope: float, on_curve: list[float]
              ) -> dict:
    """The first period doubling of the period-1 gait the paper's start lands on at Table
    I's c (its brute-force run; continued in c from ``c_table`` down, ``until`` the first
    period doubling), and whether it is a point of the PD curve (``on_curve``: the curve's
    c values at ``slope``). Where it is not, the start's gait lies on another period-1
    branch (the snaking folds make several coexist), with a period doubling of its own."""
    m = StepMap(Params(slope=slope, rd=rd, k=k, c=cfg.c_table))
    try:
        br = continue_orbit(m, "c", cfg.c_table, cfg.cs[0], switch=False,
                            until="period-doubling", max_points=80)
    except MapFailure as exc:
        return {"slope": slope, "c": math.nan, "on_curve": None, "why": exc.reason}
    pds = [b.value for b in br.bifurcations if b.type == "period-doubling"]
    if not pds:
        return {"slope": slope, "c": math.nan, "on_curve": None,
                "why": f"no period doubling down to c = {cfg.cs[0]:g} ({br.reason})"}
    c = float(pds[0])
    if not on_curve:  # the computed curve does not reach this slope: nothing to compare
        return {"slope": slope, "c": c, "on_curve": None,
                "why": "the computed PD curve does not reach this slope"}
    return {"slope": slope, "c": c, "why": "",
            "on_curve": any(abs(c - x) <= SAME_PD for x in on_curve)}


def _start_text(p: dict) -> str:
    parts = []
    for d in p["start_pd"]:
        if not math.isfinite(d["c"]):
            parts.append(f"slope {d['slope']:g}: none ({d['why']})")
            continue
        where = ("on the PD curve" if d["on_curve"] else
                 f"not compared: {d['why']}" if d["on_curve"] is None else
                 "a second period-1 branch, off the PD curve (whose c there is "
                 f"{_fmt_cs(p['at'].get(float(d['slope']), []))}), with its own period "
                 "doubling")
        parts.append(f"slope {d['slope']:g}: c = {d['c']:.6g} N s/m ({where})")
    return ("  The period-1 gait the paper's start lands on at Table I's c, continued in c "
            "down to its first period doubling (diamonds in the figure; filled: off the PD "
            "curve): " + "; ".join(parts) + ".")


def _period1(params: Params, guess: np.ndarray):
    """The period-1 orbit near ``guess`` (Newton on the step map, its multipliers)."""
    return find_orbit(StepMap(params), guess, 1)


def _orientation(cfg: PlaneConfig, rd: float, k: float, cv) -> dict:
    """The PD curve's stable side at slope ``paper_slope``: the period-1 orbit shot at
    c_pd - side_dc and c_pd + side_dc from the curve point's state. ``side``: "above" or
    "below" where it is stable on exactly that side, else None; with c_pd and the two
    orbits' spectral radii (NaN where Newton fails)."""
    pts = cv.crossings(cfg.paper_slope) if cv.points else []
    rho: dict[str, float] = {}
    out: dict[str, Any] = {"c_pd": math.nan, "side": None, "rho": rho, "crossings": len(pts)}
    if len(pts) != 1:
        return out
    c_pd, state = float(pts[0].values[0]), pts[0].state
    out["c_pd"] = c_pd
    stable = {}
    for side, c in (("below", c_pd - cfg.side_dc), ("above", c_pd + cfg.side_dc)):
        o = _period1(Params(slope=cfg.paper_slope, c=c, rd=rd, k=k), state)
        rho[side] = o.spectral_radius if o.converged else math.nan
        stable[side] = bool(o.converged and o.stable)
    if stable["above"] != stable["below"]:
        out["side"] = "above" if stable["above"] else "below"
    return out


def plane_section(out_dir: str | Path, quick: bool = False,
                  cfg: PlaneConfig | None = None) -> tuple[str, list[str]]:
    """Compute the section, write ``plane_slope_c.{png,pdf,csv}``,
    ``plane_curves.csv``, ``plane_lyapunov.{png,pdf,csv}`` into ``out_dir``; return (the
    Markdown: statements computed from the data, criteria stated; the names of the files
    written)."""
    from rimless.plotting.figures import plot_lyapunov_spectrum, plot_plane, save

    cfg = cfg or PlaneConfig(quick=quick)
    out = Path(out_dir)
    t0 = time.perf_counter()
    files: list[str] = []
    panels = []
    map_slopes = _grid(*cfg.slopes, cfg.slope_step)
    for (rd, k), fsearch in zip(cfg.panels, cfg.fold_search, strict=True):
        classes = plane_classes(cfg, rd, k)
        pd = _pd_curve(cfg, rd, k)
        folds = _fold_curves(cfg, rd, k, fsearch)
        at = {float(s): _c_on(pd, float(s))
              for s in sorted({*map(float, map_slopes), *cfg.report_slopes})}
        starts = [_start_pd(cfg, rd, k, float(s), at[float(s)]) for s in cfg.report_slopes]
        panels.append({"rd": rd, "k": k, "classes": classes, "pd": pd, "folds": folds,
                       "fold_search": fsearch, "at": at, "start_pd": starts,
                       "orientation": _orientation(cfg, rd, k, pd)})
    import pandas as pd_

    pd_.concat([p["classes"] for p in panels], ignore_index=True).to_csv(
        out / "plane_slope_c.csv", index=False)
    files.append("plane_slope_c.csv")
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
        files.append("plane_curves.csv")
    fig = plot_plane(panels, c_table=cfg.c_table)
    for ext in ("png", "pdf"):
        save(fig, out / f"plane_slope_c.{ext}")
        files.append(f"plane_slope_c.{ext}")
    lyap = lyapunov_scan("slope", _grid(*cfg.lyap_window, cfg.lyap_step),
                         base=Params(rd=cfg.lyap_rd, k=cfg.lyap_k, c=cfg.lyap_c),
                         n=cfg.lyap_steps, transient=cfg.lyap_transient)
    lyap.to_csv(out / "plane_lyapunov.csv", index=False)
    files.append("plane_lyapunov.csv")
    fig = plot_lyapunov_spectrum(lyap, "slope")
    for ext in ("png", "pdf"):
        save(fig, out / f"plane_lyapunov.{ext}")
        files.append(f"plane_lyapunov.{ext}")
    table = _table_point(cfg, panels[0])
    wall = time.perf_counter() - t0
    return _markdown(cfg, panels, table, lyap, wall), files


def _table_point(cfg: PlaneConfig, table) -> dict:
    """Table I's (slope ``paper_slope``, c ``c_table``, the panel's rd and k): the
    period-1 orbit (Newton from the brute-force run's last section) and the brute-force
    class from the paper's initial condition."""
    params = Params(slope=cfg.paper_slope, c=cfg.c_table, rd=table["rd"], k=table["k"])
    m = StepMap(params)
    g, _ = m.guess()
    o = find_orbit(m, g, 1)
    bf = _brute_force([params])
    return {"orbit": o, "class": str(bf["class"].iloc[0])}


def _side_text(o: dict) -> str:
    rho = ", ".join(f"{s} (c_pd {'+' if s == 'above' else '-'} dc): "
                    + (f"{r:.4f}" if math.isfinite(r) else "no orbit")
                    for s, r in o["rho"].items())
    side = (f"the period-1 orbit is stable {o['side']} the curve" if o["side"] else
            "the period-1 orbit is not stable on exactly one side of the curve")
    return f"{side} (spectral radius {rho})"


def _markdown(cfg: PlaneConfig, panels, table_pt: dict, lyap, wall: float) -> str:
    slopes = _grid(*cfg.slopes, cfg.slope_step)
    cs = _grid(*cfg.cs, cfg.c_step)
    lines = ["## The (slope, c) plane", "",
             f"Class map: {len(slopes)} slopes x {len(cs)} damping values "
             f"(slope {cfg.slopes[0]:g}..{cfg.slopes[1]:g} step {cfg.slope_step:g}, c "
             f"{cfg.cs[0]:g}..{cfg.cs[1]:g} step {cfg.c_step:g}) per panel, each from the "
             "paper's initial condition (30 s, classified on the trailing window; one "
             "attractor per cell; aperiodic = no period <= 8 after the extension and a "
             "largest Lyapunov exponent above 0 beyond its uncertainty, as everywhere in "
             "the report; a settled tail without one is not converged). Curves: "
             "two-parameter continuation of the period-1 gait's period "
             f"doubling (PD, started at slope {cfg.paper_slope:g} on the branch continued "
             f"in c from c = {cfg.c_table:g} down) and of its folds. The PD curve's stable "
             f"side is measured at slope {cfg.paper_slope:g} only: the period-1 orbit shot "
             f"by Newton at c_pd - dc and c_pd + dc (dc = {cfg.side_dc:g} N s/m). "
             "Codim-2 points on the curves: a sign change between consecutive curve points "
             "of a second test function (fold-flip: the other of det(DP - I), det(DP + I); "
             "1:2 / 1:1 resonance: a second multiplier at -1 / +1; cusp: the fold's "
             "quadratic normal-form coefficient; generalized flip: the PD's cubic one), "
             "located on the curve by regula falsi and given with the final bracket's "
             "half-width in each parameter (a bound on the root finder's part of the error "
             "only; 'not located' where a trial point failed).",
             "", "![The (slope, c) plane](plane_slope_c.png)", ""]
    table = panels[0]
    for p in panels:
        cv = p["pd"]
        name = (f"Table I (rd {p['rd']:g}, k {p['k']:g})" if p is table
                else f"rd {p['rd']:g}, k {p['k']:g}")
        fs = p["fold_search"]
        fold_txt = (f"  Fold search: the slope branch at c = {cfg.c_table:g} over slopes "
                    f"{fs[0]:g}..{fs[1]:g} (a range set by hand, not derived: folds outside "
                    f"it are not searched); {len(p['folds'])} fold(s) found there."
                    if fs is not None else
                    "  Fold search: none for this panel (set by hand: no fold curves).")
        if not cv.points:
            lines += [f"- {name}: no PD curve ({cv.reason}).", fold_txt, ""]
            continue
        vals = cv.values()
        imax = int(np.argmax(vals[:, 0]))
        o = p["orientation"]
        lines.append(f"- {name}: the PD curve's c at slopes "
                     + ", ".join(f"{s:g}: {_fmt_cs(p['at'][float(s)])}"
                                 for s in cfg.report_slopes)
                     + f"; its largest c on the computed points is "
                       f"{vals[imax, 0]:.4g} at slope {vals[imax, 1]:.4g} (the curve "
                       f"covers slopes {vals[:, 1].min():.4g}..{vals[:, 1].max():.4g}: "
                       f"{cv.reason})."
                     + _codim2_text(cv)
                     + (f" At slope {cfg.paper_slope:g}: {_side_text(o)}."
                        if math.isfinite(o["c_pd"]) else
                        f" At slope {cfg.paper_slope:g} the curve crosses {o['crossings']} "
                        "times: no orientation measured."))
        for f in p["folds"]:
            if f.points:
                v = f.values()
                lines.append(f"  Fold curve from the fold at slope "
                             f"{f.points[f.start_index].values[0]:.4g}, c {cfg.c_table:g}: "
                             f"slopes {v[:, 0].min():.4g}..{v[:, 0].max():.4g} over c "
                             f"{v[:, 1].min():.3g}..{v[:, 1].max():.3g} ({f.reason})."
                             + _codim2_text(f))
        lines.append(fold_txt)
        lines.append(_start_text(p))
        if o["side"] is not None:
            agree, n_cells, skipped = _map_agreement(p["classes"], p["at"], o["side"])
            lines.append(f"  Class map against the curve: of {n_cells} cells at slopes the "
                         f"curve crosses once, {agree} are period-1 exactly where they lie "
                         f"{o['side']} it (criterion: period-1 on the stable side measured at "
                         f"slope {cfg.paper_slope:g}, any other class on the other; {skipped} "
                         "cells at slopes the curve crosses 0 or several times not compared).")
        lines.append("")
    lines += _claim(cfg, table, table_pt)
    lines += ["", "![Largest Lyapunov exponent (QR) in the chaotic window](plane_lyapunov.png)",
              "", _lyap_text(cfg, lyap), "",
              f"(section computed in {wall:.0f} s{', quick grids' if cfg.quick else ''})", ""]
    return "\n".join(lines)


def _codim2_text(cv) -> str:
    """The codim-2 points of a curve, each with its location and bracket (or 'none')."""
    def one(c) -> str:
        where = ", ".join(f"{n} {x:.6g}" for n, x in zip((cv.param, cv.param2), c.values,
                                                         strict=True))
        if c.located:
            acc = "+- " + ", ".join(f"{b:.1g}" for b in c.bracket)
        else:
            acc = ("between two curve points" if c.type == "nonsmooth" else
                   "not located, interpolated between two curve points")
        return f"{c.type} at ({where}; {acc})"
    if not cv.codim2:
        return " Codim-2 points on it: none."
    return " Codim-2 points on it: " + "; ".join(one(c) for c in cv.codim2) + "."


def _map_agreement(classes, at: dict, stable_side: str) -> tuple[int, int, int]:
    """(agreeing, compared, skipped) cells: at a slope where the curve's crossings ``at``
    (slope -> c values) hold exactly one c, a cell agrees when it is period-1 iff it lies
    on ``stable_side`` ("above": larger c) of that c; cells at slopes with no or several
    crossings are skipped (no side without a point-in-region test)."""
    agree = n = skipped = 0
    for s, c, cls in zip(classes.slope, classes.c, classes["class"], strict=True):
        cs = at.get(round(float(s), 10), [])
        if len(cs) != 1:
            skipped += 1
            continue
        on_stable = (c > cs[0]) == (stable_side == "above")
        agree += int(on_stable == (cls == "period-1"))
        n += 1
    return agree, n, skipped


def _claim(cfg: PlaneConfig, table, pt: dict) -> list[str]:
    """Table I at slope ``paper_slope`` against its PD curve: the side, the measured
    stability, the brute-force class (facts only; the claims table judges the paper)."""
    o = table["orientation"]
    head = f"**Table I at slope {cfg.paper_slope:g}:** "
    if not math.isfinite(o["c_pd"]):
        return [head + f"the PD curve crosses that slope {o['crossings']} times "
                f"({_fmt_cs(table['at'].get(cfg.paper_slope, []))}); no single statement."]
    c_pd = o["c_pd"]
    orb = pt["orbit"]
    side = "above" if cfg.c_table > c_pd else "below"
    stab = (f"{'stable' if orb.stable else 'not stable'} (spectral radius "
            f"{orb.spectral_radius:.4f})" if orb.converged else
            f"not found by Newton ({orb.reason})")
    return [head + f"the PD curve's c there is {c_pd:.6g} N s/m and Table I's c = "
            f"{cfg.c_table:g} lies {abs(cfg.c_table - c_pd):.4g} N s/m {side} it; "
            f"{_side_text(o)}. At Table I's c the period-1 orbit is {stab}, and the "
            f"brute-force run from the paper's initial condition (30 s) is {pt['class']}. "
            "Coexisting gaits are not covered by this statement; the paper's period-2 "
            "claim is judged in the claims table (III-A, period-2 at slope 0.13)."]


def _lyap_text(cfg: PlaneConfig, lyap) -> str:
    ok = lyap[lyap.status == "ok"]
    pos = ok[ok.lambda1 > 2 * ok.stderr1]
    return (f"Lyapunov spectrum (QR method on the step map's Jacobians; {cfg.lyap_steps} "
            f"steps after {cfg.lyap_transient}) at rd {cfg.lyap_rd:g}, k {cfg.lyap_k:g}, c "
            f"{cfg.lyap_c:g}, slopes {cfg.lyap_window[0]:g}..{cfg.lyap_window[1]:g} step "
            f"{cfg.lyap_step:g}: {len(ok)} of {len(lyap)} slopes walk; the largest exponent "
            f"exceeds two standard errors at {len(pos)} of them"
            + (f" ({', '.join(f'{s:g}' for s in pos.slope)}; at most "
               f"{pos.lambda1.max():.3f} per step)" if len(pos) else "")
            + " (criterion: chaos = lambda1 > 2 standard errors).")
