"""Figures (matplotlib, imported lazily, non-interactive backend)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_branch", "plot_bifurcation", "save"]

_LABELS = {"slope": "slope $\\phi$ [rad]", "k": "$k$ [N/m]", "c": "$c$ [N s/m]",
           "rd": "$r_d$ [m]", "m": "$m$ [kg]", "l": "$l$ [m]", "r1": "$r_1$ [m]",
           "r2": "$r_2$ [m]", "g": "$g$ [m/s$^2$]", "wheel_inertia": "$I_w$ [kg m$^2$]"}
_COORDS = {"th1": "$\\theta_1^+$ [rad]", "th1d": "$\\dot\\theta_1^+$ [rad/s]",
           "th2d": "$\\dot\\theta_2^+$ [rad/s]", "thd": "$\\dot\\theta^+$ [rad/s]"}


def label(name: str) -> str:
    return _LABELS.get(name, name)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path: str | Path, dpi: int = 200) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")


def plot_branch(branch, path=None, coord: int = 1, coord_name: str = "th1d", ax=None):
    """Continuation branches: section coordinate ``coord`` against the parameter, stable
    solid, unstable dashed, folds (triangles) and period doublings (circles) marked."""
    plt = _plt()
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for bi, br in enumerate(branch.all_branches()):
        if not br.points:
            continue
        x = np.array([p.value for p in br.points])
        st = np.array([p.stable for p in br.points])
        col = colors[bi % len(colors)]
        seen = set()
        for j in range(br.period):  # every point of the orbit on the section
            y = np.array([(p.orbit[j] if p.orbit is not None else p.state)[coord]
                          for p in br.points])
            start = 0
            for i in range(1, len(st) + 1):  # runs of equal stability, sharing their ends
                if i == len(st) or st[i] != st[start]:
                    stable = bool(st[start])
                    lab = f"period {br.period}, {'stable' if stable else 'unstable'}"
                    ax.plot(x[start:i + 1], y[start:i + 1], "-" if stable else "--",
                            color=col, lw=1.6, label=None if lab in seen else lab)
                    seen.add(lab)
                    start = i
        labelled: list[tuple[float, float]] = []
        span_x = max(x.max() - x.min(), 1e-12)
        for b in br.bifurcations:
            ax.plot(b.value, b.state[coord], "o" if b.type == "period-doubling" else "^",
                    color="k", ms=6, mfc="white" if b.type == "fold" else "k")
            # one label for points closer than 2 % of the range (e.g. a narrow fold pair)
            if any(abs(b.value - lx) < 0.02 * span_x and abs(b.state[coord] - ly) <
                   0.02 * (abs(ly) + 1e-12) for lx, ly in labelled):
                continue
            labelled.append((b.value, b.state[coord]))
            ax.annotate(f"{'PD' if b.type == 'period-doubling' else 'fold'} {b.value:.4g}",
                        (b.value, b.state[coord]), textcoords="offset points",
                        xytext=(4, 6), fontsize=7)
    ax.set_xlabel(label(branch.param))
    ax.set_ylabel(_COORDS.get(coord_name, coord_name))
    ax.legend(fontsize=7, frameon=False)
    ax.grid(alpha=0.3)
    if own:
        if path is not None:
            save(fig, path)
        return fig
    return ax


_BIF_FIELDS = {"th1dot_plus": "$\\dot\\theta_1^+$ [rad/s]", "step_period": "step period [s]",
               "t1_minus_t2": "$t_1 - t_2$ [s]", "step_speed": "step speed [m/s]"}


def plot_bifurcation(df, param: str, path=None, n_last: int | None = None,
                     fields: tuple[str, ...] = ("th1dot_plus", "step_period"),
                     figsize: tuple[float, float] | None = None):
    """Brute-force diagram: the last ``n_last`` values of each of ``fields`` against the
    parameter, one panel each; periodic gaits by colour of their period, aperiodic grey,
    failed values as red crosses on the bottom of the panel. Returns (figure, axes)."""
    plt = _plt()
    cols = [c for c in df.columns if c.startswith("th1dot_plus_")]
    n_last = len(cols) if n_last is None else n_last
    fig, axes = plt.subplots(len(fields), 1, sharex=True, squeeze=False,
                             figsize=figsize or (6.4, 3.0 * len(fields)))
    axes = axes[:, 0]
    classes = sorted(df["class"].unique(), key=lambda c: (not c.startswith("period-"), len(c), c))
    for ax, field in zip(axes, fields):
        cols = [f"{field}_{j}" for j in range(n_last)]
        for cls in classes:
            grp = df[df["class"] == cls]
            x = np.repeat(grp[param].to_numpy(), n_last)
            y = grp[cols].to_numpy().ravel()
            if cls.startswith("period-"):
                ax.plot(x, y, ".", ms=2.0, label=cls)
            elif cls == "none":
                ax.plot(x, y, ".", ms=1.2, color="0.45", label="aperiodic")
            else:
                ax.plot(grp[param], np.full(len(grp), np.nanmin(df[cols].to_numpy())), "x",
                        color="tab:red", ms=3, label=cls)
        ax.set_ylabel(_BIF_FIELDS.get(field, field))
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, frameon=False, markerscale=3, ncol=4)
    axes[-1].set_xlabel(label(param))
    if path is not None:
        save(fig, path)
    return fig, axes


def plot_sweep_maps(ds, xdim: str, ydim: str, sel: dict | None = None, path=None):
    """Two heat maps over (xdim, ydim): the period class (each failure status its own
    colour, aperiodic grey) and the mean step speed (blank where the walker failed)."""
    import json

    from matplotlib.colors import BoundaryNorm, ListedColormap

    plt = _plt()
    sel = sel or {}
    sub = ds.sel({d: v for d, v in sel.items()}, method="nearest") if sel else ds
    other = [d for d in sub["status"].dims if d not in (xdim, ydim)]
    if other:
        sub = sub.isel({d: 0 for d in other})
    st = sub["status"].transpose(ydim, xdim).values
    per = sub["period"].transpose(ydim, xdim).values
    spd = sub["step_speed_mean"].transpose(ydim, xdim).values.astype(float)
    codes = json.loads(ds.attrs["status_codes"])
    # classes: 0 not computed, 1..8 period p, 9 aperiodic, 10+ failure statuses
    cls = np.zeros(st.shape, dtype=int)
    walk = st == 0
    cls[walk & (per > 0)] = np.clip(per[walk & (per > 0)], 1, 8)
    cls[walk & (per <= 0)] = 9
    for i, name in enumerate(codes[1:], start=1):
        cls[st == i] = 9 + i
    names = ["not computed"] + [f"period {p}" for p in range(1, 9)] + ["aperiodic"] + \
        [c.replace("_", " ") for c in codes[1:]]
    base = plt.get_cmap("viridis", 8)
    colors = ["white"] + [base(i) for i in range(8)] + ["0.6"] + \
        ["#d62728", "#ff7f0e", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"][:len(codes) - 1]
    cmap = ListedColormap(colors)
    norm = BoundaryNorm(np.arange(len(colors) + 1) - 0.5, len(colors))
    x, y = sub[xdim].values, sub[ydim].values
    spd[~walk] = np.nan
    fig, ax = plt.subplots(1, 2, figsize=(12.0, 4.6))
    im = ax[0].pcolormesh(x, y, cls, cmap=cmap, norm=norm, shading="nearest")
    present = sorted(set(np.unique(cls)))
    cb = fig.colorbar(im, ax=ax[0], ticks=present)
    cb.ax.set_yticklabels([names[i] for i in present], fontsize=7)
    ax[0].set_title("gait class", fontsize=10)
    im2 = ax[1].pcolormesh(x, y, spd, cmap="magma", shading="nearest")
    fig.colorbar(im2, ax=ax[1], label="mean step speed [m/s]")
    ax[1].set_title("step speed (blank: fell or failed)", fontsize=10)
    for a in ax:
        a.set_xlabel(label(xdim))
        a.set_ylabel(label(ydim))
    if sel:
        fig.suptitle(", ".join(f"{k} = {v:g}" for k, v in sel.items()), fontsize=10)
    fig.tight_layout()
    if path is not None:
        save(fig, path)
    return fig
