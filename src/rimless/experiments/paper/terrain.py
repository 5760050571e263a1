"""The report's rough-terrain section: do compliant feet make the wheel walk longer?

``terrain_section(out_dir, quick)`` walks the compliant wheel at Table I and the rigid
rimless wheel of the same mass, leg length and legs (point feet, the mass at the hub) on
segment terrain (``rimless.analysis.terrain``; docs/model.md, "Segment terrain") at the
slope 0.18 rad, and writes:

- the MFPT against the slopes' standard deviation sd for both wheels (Monte Carlo, with
  the standard error; the rigid wheel's at one sd checked by the Markov chain);
- an MFPT map of the compliant wheel over (k, c) at a fixed sd (a resumable store,
  ``rimless.sweeps.mfpt``, made afresh in a temporary folder: nothing is cached between
  runs);
- the gait sensitivity norm of both wheels beside them;
- the answer in one computed sentence with its criterion.

The CPU cost is bounded by the walkers and caps below (about 40 s on one core at full
size, a few seconds with ``quick``).
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path
from typing import Any

from rimless.analysis.terrain import gsn, mfpt_markov, mfpt_montecarlo
from rimless.models.compliant.params import Params
from rimless.models.rigid.params import RigidParams
from rimless.sweeps.mfpt import run_mfpt_map

__all__ = ["terrain_section", "SLOPE", "STEM_SD", "STEM_MAP", "settings"]

SLOPE = 0.18
STEM_SD, STEM_MAP = "terrain_mfpt_sd", "terrain_mfpt_kc"


def settings(quick: bool) -> dict[str, Any]:
    """The section's sizes: sd values, walkers and caps, the (k, c) map and its sd, the
    Markov check's mesh."""
    if quick:
        return {"sds": (0.10, 0.12), "walkers_rigid": 40, "walkers_compliant": 16,
                "cap": 300, "map_sd": 0.10, "ks": (300.0, 800.0), "cs": (2.5, 5.0),
                "map_walkers": 12, "map_cap": 200, "markov_sd": 0.12, "mesh": 21,
                "samples": 21}
    return {"sds": (0.06, 0.08, 0.10, 0.12), "walkers_rigid": 150, "walkers_compliant": 40,
            "cap": 1000, "map_sd": 0.10, "ks": (300.0, 500.0, 800.0, 1200.0),
            "cs": (2.5, 5.0, 10.0), "map_walkers": 30, "map_cap": 500, "markov_sd": 0.10,
            "mesh": 41, "samples": 41}


def _cell(m: float | None, se: float | None) -> str:
    if m is None or not math.isfinite(m):
        return "no failure (cap)"
    return f"{m:.4g} +- {se:.2g}"


def _compare(a, b) -> tuple[str, float, float]:
    """('longer' | 'shorter' | 'undecided', difference a - b, its standard error)."""
    if not (math.isfinite(a.mfpt) and math.isfinite(b.mfpt)):
        if math.isfinite(b.mfpt) and not math.isfinite(a.mfpt):
            return "longer", math.inf, math.nan
        if math.isfinite(a.mfpt) and not math.isfinite(b.mfpt):
            return "shorter", -math.inf, math.nan
        return "undecided", math.nan, math.nan
    d, se = a.mfpt - b.mfpt, math.hypot(a.stderr, b.stderr)
    word = "longer" if d > 2 * se else "shorter" if d < -2 * se else "undecided"
    return word, d, se


def terrain_section(out_dir: str | Path, quick: bool = False) -> tuple[str, list[str]]:
    """Compute the section, write its figures and CSVs into ``out_dir``; return (the
    markdown, the names of the files written)."""
    import pandas as pd

    from rimless.plotting.figures import save
    from rimless.plotting.terrain import fig_terrain

    out = Path(out_dir)
    st = settings(quick)
    compliant = Params(slope=SLOPE)
    rigid = RigidParams(slope=SLOPE, m=compliant.m, l=compliant.l, legs=compliant.legs)
    rows, res = [], {}
    for sd in st["sds"]:
        for name, p, n in (("rigid", rigid, st["walkers_rigid"]),
                           ("compliant", compliant, st["walkers_compliant"])):
            r = mfpt_montecarlo(p, sd, n_walkers=n, max_steps=st["cap"], seed=11)
            res[(name, sd)] = r
            rows.append({"wheel": name, "slope_sd": sd, "mfpt": r.mfpt, "stderr": r.stderr,
                         "walkers": n, "cap": st["cap"], "failed": r.details["n_failed"],
                         "failures": json.dumps(r.details["failures"])})
    df = pd.DataFrame(rows)
    df.to_csv(out / f"{STEM_SD}.csv", index=False)
    mk = mfpt_markov(rigid, st["markov_sd"], mesh=st["mesh"], samples=st["samples"],
                     levels=2)
    mc_k = res[("rigid", st["markov_sd"])]

    with tempfile.TemporaryDirectory(prefix="rimless-mfpt-map-") as tmp:
        kc = run_mfpt_map({"k": st["ks"], "c": st["cs"]}, compliant, st["map_sd"],
                          Path(tmp) / "map", n_walkers=st["map_walkers"],
                          max_steps=st["map_cap"], seed=11)
    kc.to_csv(out / f"{STEM_MAP}.csv", index=False)
    g_r, g_c = gsn(rigid), gsn(compliant)

    fig = fig_terrain(df, (st["markov_sd"], mk.mfpt, mk.stderr), kc, st["ks"], st["cs"],
                      SLOPE, st["map_sd"])
    save(fig, out / f"{STEM_MAP}.png", dpi=200)
    save(fig, out / f"{STEM_MAP}.pdf")

    table = ["| slope sd [rad] | rigid wheel MFPT [steps] | its failures | compliant wheel "
             "MFPT [steps] | its failures | compliant vs rigid |", "|---|---|---|---|---|---|"]
    verdicts = {}
    for sd in st["sds"]:
        a, b = res[("compliant", sd)], res[("rigid", sd)]
        word, d, se = _compare(a, b)
        verdicts[sd] = word
        table.append(f"| {sd:g} | {_cell(b.mfpt, b.stderr)} | {b.details['failures']} | "
                     f"{_cell(a.mfpt, a.stderr)} | {a.details['failures']} | {word} |")
    sd0 = st["map_sd"]
    word0 = verdicts.get(sd0, "undecided")
    a0, b0 = res[("compliant", sd0)], res[("rigid", sd0)]
    _, d0, se0 = _compare(a0, b0)
    diff0 = (f" (difference {d0:.4g} +- {se0:.2g} steps)" if math.isfinite(d0)
             and math.isfinite(se0) else "")
    walk = kc[kc.mfpt.notna()]
    best = walk.loc[walk.mfpt.astype(float).idxmax()] if len(walk) else None
    n_scuff = sum(res[("compliant", sd)].details["failures"].get("scuffing", 0)
                  for sd in st["sds"])
    n_fail = sum(res[("compliant", sd)].details["n_failed"] for sd in st["sds"])
    longer = [f"{sd:g}" for sd, w in verdicts.items() if w == "longer"]
    shorter = [f"{sd:g}" for sd, w in verdicts.items() if w == "shorter"]
    answer = (f"At slope {SLOPE:g} rad on segment terrain of sd {sd0:g} rad the compliant "
              f"wheel at Table I walks {_cell(a0.mfpt, a0.stderr)} steps before it fails, "
              f"the rigid wheel {_cell(b0.mfpt, b0.stderr)}{diff0}: "
              + ("whether compliant feet make the wheel walk longer is **undecided** (the "
                 "difference is within twice the combined standard error)"
                 if word0 == "undecided" else
                 f"compliant feet make the wheel walk **{word0}**")
              + f"; over sd {', '.join(f'{s:g}' for s in st['sds'])} they walk longer at sd "
              f"{', '.join(longer) or 'none'} and shorter at {', '.join(shorter) or 'none'}"
              + (f", and in the (k, c) map the longest MFPT is {best.mfpt:.4g} +- "
                 f"{best.stderr:.2g} at k = {best.k:g} N/m, c = {best.c:g} N s/m"
                 if best is not None else "") + ". "
              + f"{n_scuff} of the compliant wheel's {n_fail} failures over these sd are "
              "its trailing foot scuffing, judged against the new segment's line extended "
              "behind the stance contact (docs/model.md, \"Segment terrain\"): where they "
              "dominate, its MFPT depends on that modelling choice.")
    lines = [
        "### Rough terrain: mean first-passage time and gait sensitivity",
        "",
        f"{'Quick run (few walkers): ' if quick else ''}Segment terrain: the ground between "
        "footholds is a straight segment whose slope is drawn i.i.d. from N(slope, sd^2) "
        "(docs/model.md, \"Segment terrain\"; the compliant foot re-seats on each new "
        "segment, and its trailing foot is judged against the new segment's line). Monte "
        f"Carlo: {st['walkers_rigid']} rigid and {st['walkers_compliant']} compliant walkers "
        f"per sd (seed 11), each from its flat-slope gait until it fails or walks "
        f"{st['cap']} steps; MFPT = steps walked / failures, standard error MFPT / "
        "sqrt(failures). The rigid wheel has Table I's mass, leg length and legs with the "
        "mass at the hub and point feet.",
        "",
        *table,
        "",
        f"Markov chain check (rigid wheel, sd {st['markov_sd']:g}): mesh "
        f"{mk.details['mesh']} (thdot+, gamma_n), {mk.details['samples']} slopes per node, "
        f"{mk.details['simulations']} one-step runs: lambda_2 = "
        f"{mk.details['lambda_2']:.6f}, MFPT {mk.mfpt:.4g} +- {mk.stderr:.2g} (the change "
        f"from the mesh {mk.details['convergence'][0]['mesh']}), Monte Carlo "
        f"{_cell(mc_k.mfpt, mc_k.stderr)}.",
        "",
        f"MFPT map of the compliant wheel over (k, c) at sd {sd0:g} rad ({st['map_walkers']} "
        f"walkers per point, cap {st['map_cap']}; points without a stable flat-slope "
        "gait marked): see the figure and "
        f"`{STEM_MAP}.csv`.",
        "",
        f"Gait sensitivity norm (H2 norm from the slope disturbance to step period and step "
        f"length, per rad of slope sd): rigid wheel {g_r.norms['step_period']:.4g} s and "
        f"{g_r.norms['step_length']:.4g} m (relative GSN {g_r.gsn_relative:.4g}), compliant "
        f"wheel {g_c.norms['step_period']:.4g} s and {g_c.norms['step_length']:.4g} m "
        f"(relative {g_c.gsn_relative:.4g}).",
        "",
        "Criterion: compliant feet make the wheel walk longer (shorter) when its MFPT "
        "exceeds (falls short of) the rigid wheel's by more than twice the combined "
        "standard error; otherwise undecided. " + answer,
        "",
        f"![MFPT on rough terrain]({STEM_MAP}.png)",
        "",
    ]
    files = [f"{STEM_SD}.csv", f"{STEM_MAP}.csv", f"{STEM_MAP}.png", f"{STEM_MAP}.pdf"]
    return "\n".join(lines), files
