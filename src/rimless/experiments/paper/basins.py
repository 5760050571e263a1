"""The report's basin section: the basins of the coexisting gaits at slope 0.13, c = 2.

``basins_section(out_dir, quick)`` computes the basin map of the compliant wheel at slope
0.13 rad, c = 2 N s/m (Table I otherwise) on the post-impact plane (th1dot+, th2dot+) at
th1+ = -0.27 rad, writes the figure (PNG and PDF) and its data (CSV: one row per grid point;
a second CSV: the attractors), and returns the section's markdown, every number in it
computed from the map.

The plane: th1+ = -0.27 lies inside the range of the three orbits' th1+ (-0.286 ..
-0.248), and the ranges of th1dot+ (3 .. 5.5 rad/s) and th2dot+ (-20 .. -2 rad/s) contain
every orbit point's projection, so each basin appears around its attractor. Default grid
51 x 37 = 1887 points (about 45 s of CPU: some 25 s on 2 quiet cores), quick 11 x 10 =
110.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from rimless.analysis.confirmed import simulate
from rimless.models.compliant.params import Params
from rimless.sweeps.basins import attractor_of, basins, settle

__all__ = ["basins_section", "SLOPE", "C", "TH1", "STEM", "SETTLE"]

SLOPE, C = 0.13, 2.0
TH1 = -0.27
STEM = "basins_slope013_c2"
SETTLE = 200.0  # [s]: the rerun of points whose class Newton does not confirm


def _grid(quick: bool) -> dict:
    d1, d2 = (0.25, 2.0) if quick else (0.05, 0.5)
    return {"th1": TH1,
            "th1dot": np.round(np.arange(3.0, 5.5 + d1 / 2, d1), 6),
            "th2dot": np.round(np.arange(-20.0, -2.0 + d2 / 2, d2), 6)}


def basins_section(out_dir: str | Path, quick: bool = False, *,
                   progress: bool = False) -> tuple[str, list[str]]:
    """Compute the basin map, write ``basins_slope013_c2.{png,pdf,csv}`` and
    ``basins_slope013_c2_attractors.csv`` into ``out_dir``; return (the markdown, the
    names of the files written).

    The map at the defaults (30 s runs) is settled (``settle``: points in classes Newton
    does not confirm run again for ``SETTLE`` s); the figure shows the settled map, the
    table both."""
    from rimless.plotting.basins import plot_basins
    from rimless.plotting.figures import save

    out = Path(out_dir)
    params = Params(slope=SLOPE, c=C)
    grid = _grid(quick)
    raw = basins(params, grid, progress=progress)
    fin = settle(raw, params, SETTLE)
    names, fin_names = raw["name"].values, fin["name"].values
    settled = {str(n): float(f) for n, f in zip(fin_names, fin["fraction"].values)}

    flat = fin[["label", "status", "period"]].to_dataframe().reset_index()
    flat["attractor"] = fin_names[flat["label"].to_numpy()]
    flat["attractor_30s"] = names[raw["label"].values.ravel()]
    flat.to_csv(out / f"{STEM}.csv", index=False)
    coords = [str(c) for c in raw["coord"].values]
    table = raw[["name", "kind", "attractor_period", "count", "fraction", "fraction_se",
                 "spectral_radius", "stable", "shot_distance"]].to_dataframe()
    table["fraction_settled"] = [settled.get(str(n), 0.0) for n in names]
    for j, c in enumerate(coords):
        table[f"{c}_plus"] = raw["state"].values[:, j]
    table.to_csv(out / f"{STEM}_attractors.csv", index=False)
    fig = plot_basins(fin, title=f"basins at slope {SLOPE:g} rad, c = {C:g} N s/m "
                                 f"(th1+ = {TH1:g} rad)")
    save(fig, out / f"{STEM}.png", dpi=200)
    save(fig, out / f"{STEM}.pdf")

    stable_walk = [a for a in range(fin.sizes["attractor"])
                   if fin["kind"].values[a] == "periodic" and fin["stable"].values[a] == 1]
    periods = sorted({int(fin["attractor_period"].values[a]) for a in stable_walk})
    paper = simulate(params, 30.0, engine="fast")
    shot = json.loads(raw.attrs["shot_solver"])
    landed = (attractor_of(raw, paper.steps.section, paper.period) if paper.period else None)
    n = int(raw["label"].size)
    rows = ["| attractor | period | th1+ [rad] | th1dot+ [rad/s] | th2dot+ [rad/s] | "
            "largest abs(multiplier) | basin fraction (30 s) | after settling |",
            "|---|---|---|---|---|---|---|---|"]
    for a in range(raw.sizes["attractor"]):
        p = int(raw["attractor_period"].values[a])
        cells = [f"{v:.6f}" for v in raw["state"].values[a]] if p else ["-"] * 3
        mu = float(raw["spectral_radius"].values[a])
        mu_txt = f"{mu:.4f}" if np.isfinite(mu) else "-"
        if p and int(raw["stable"].values[a]) == 0:
            mu_txt += " (Newton's orbit is unstable)"
        elif p and int(raw["stable"].values[a]) == -1:
            mu_txt = "not confirmed (Newton does not return to this cycle)"
        frac = (f"{100 * raw['fraction'].values[a]:.1f} % "
                f"(+- {100 * raw['fraction_se'].values[a]:.1f})")
        rows.append(f"| {names[a]} | {p or '-'} | {' | '.join(cells)} | {mu_txt} | {frac} | "
                    f"{100 * settled.get(str(names[a]), 0.0):.1f} % |")
    verdict = (f"multistable: {len(stable_walk)} stable walking gaits coexist (periods "
               f"{', '.join(map(str, periods))})" if len(stable_walk) > 1 else
               f"not multistable on this grid: {len(stable_walk)} stable walking gait")
    grid_txt = (f"{raw.sizes['th1dot']} x {raw.sizes['th2dot']} = {n} initial post-impact "
                f"states, th1dot+ {grid['th1dot'][0]:g} .. {grid['th1dot'][-1]:g} rad/s, "
                f"th2dot+ {grid['th2dot'][0]:g} .. {grid['th2dot'][-1]:g} rad/s, th1+ = "
                f"{TH1:g} rad")
    lines = [
        f"### Basins of attraction at slope {SLOPE:g}, c = {C:g}",
        "",
        f"{'Quick run (coarse grid): ' if quick else ''}{grid_txt}; each simulated "
        f"{raw.attrs['t_end']:g} s and classified after the {raw.attrs['transient']:g} s "
        "transient (a still-contracting tail extended once), its tail matched to an "
        "attractor: periodic tails by their cycle up to phase (to "
        f"{raw.attrs['match_tol']:g} relative), failures by their status; each periodic "
        f"attractor shot by Newton on P^p (step map at rtol = {shot['rtol']:g}, atol = "
        f"{shot['atol']:g}) for its multipliers. "
        f"The {fin.attrs['rerun']} points in classes Newton does not confirm stable "
        f"(aperiodic, not converged, or a periodic class whose shot is unstable or does "
        f"not return to its cycle) were run again for {SETTLE:g} s: "
        f"{fin.attrs['settled']} of them then walk on a confirmed attractor and are "
        "counted there (after settling; the figure shows that map).",
        "",
        *rows,
        "",
        "Criterion: multistable when at least two attractors are walking gaits that "
        f"Newton confirms stable (every abs(multiplier) < 1). Result: **{verdict}**. "
        f"The paper's initial condition (th1dot0 = 5 rad/s) walks into "
        f"{landed or 'none of them'}. Fractions are shares of the grid's points (+- the "
        "binomial standard error, as if the points were independent draws); they depend "
        "on the plane and ranges chosen.",
        "",
        f"![Basins at slope {SLOPE:g}, c = {C:g}]({STEM}.png)",
        "",
    ]
    files = [f"{STEM}.csv", f"{STEM}_attractors.csv", f"{STEM}.png", f"{STEM}.pdf"]
    return "\n".join(lines), files

