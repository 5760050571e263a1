"""The rough-terrain figure: MFPT against the slopes' sd, and an MFPT map over (k, c)."""

from __future__ import annotations

import numpy as np

from rimless.plotting.figures import subplots

__all__ = ["fig_terrain"]


def fig_terrain(df, markov, kc, ks, cs, slope: float, map_sd: float):
    """Left: MFPT [steps] against sd for each wheel of ``df`` (columns wheel, slope_sd, mfpt,
    stderr; log scale, error bars the standard errors) and the Markov chain's point
    ``markov`` = (sd, mfpt, stderr); right: the (k, c) map ``kc`` (a ``load_mfpt_map``
    frame) as log10 MFPT with the values written in."""
    fig, ax = subplots(1, 2, figsize=(10, 3.8))
    for name, mark in (("rigid", "o-"), ("compliant", "s-")):
        sub = df[df.wheel == name]
        fin = np.isfinite(sub.mfpt.to_numpy(float))
        ax[0].errorbar(sub.slope_sd[fin], sub.mfpt[fin], yerr=sub.stderr[fin], fmt=mark,
                       capsize=3, label=f"{name} wheel")
    ax[0].errorbar([markov[0]], [markov[1]], yerr=[markov[2]], fmt="x", color="k",
                   capsize=3, label="rigid, Markov chain")
    ax[0].set_yscale("log")
    ax[0].set_xlabel("slope sd [rad]")
    ax[0].set_ylabel("MFPT [steps]")
    ax[0].set_title(f"segment terrain, mean slope {slope:g} rad")
    ax[0].legend(fontsize=8)
    grid = np.full((len(cs), len(ks)), np.nan)
    for _, row in kc.iterrows():
        if row.mfpt is not None and np.isfinite(row.mfpt):
            grid[cs.index(row.c), ks.index(row.k)] = row.mfpt
    im = ax[1].imshow(np.log10(grid), origin="lower", aspect="auto", cmap="viridis")
    ax[1].set_xticks(range(len(ks)), [f"{k:g}" for k in ks])
    ax[1].set_yticks(range(len(cs)), [f"{c:g}" for c in cs])
    for _, row in kc.iterrows():
        i, j = cs.index(row.c), ks.index(row.k)
        txt = ("no gait" if row.no_gait else "cap" if row.reached_cap
               else f"{row.mfpt:.0f}\n+-{row.stderr:.0f}")
        ax[1].text(j, i, txt, ha="center", va="center", fontsize=7,
                   color="k" if np.isnan(grid[i, j]) else "w")
    ax[1].set_xlabel("k [N/m]")
    ax[1].set_ylabel("c [N s/m]")
    ax[1].set_title(f"compliant wheel MFPT at sd {map_sd:g} rad")
    fig.colorbar(im, ax=ax[1], label="log10 MFPT")
    return fig
