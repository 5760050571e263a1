"""Figures (matplotlib, imported lazily). Each figure is a ``matplotlib.figure.Figure`` on
its own Agg canvas, never a pyplot figure: plotting from rimless changes neither the
backend nor the open figures of a notebook or script that imports it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["plot_branch", "plot_curves", "plot_plane", "plot_lyapunov_spectrum",
           "plot_trajectory", "plot_bifurcation", "plot_sweep_maps", "failure_strip",
           "period_color", "class_kind", "save", "subplots"]

_LABELS = {"slope": "slope $\\phi$ [rad]", "k": "$k$ [N/m]", "c": "$c$ [N s/m]",
           "rd": "$r_d$ [m]", "m": "$m$ [kg]", "l": "$l$ [m]", "r1": "$r_1$ [m]",
           "r2": "$r_2$ [m]", "g": "$g$ [m/s$^2$]", "wheel_inertia": "$I_w$ [kg m$^2$]"}
# section coordinates, under the model's names (the compliant wheel's either spelling)
_COORDS = {"th1": "$\\theta_1^+$ [rad]", "th1dot": "$\\dot\\theta_1^+$ [rad/s]",
           "th2dot": "$\\dot\\theta_2^+$ [rad/s]", "thdot": "$\\dot\\theta^+$ [rad/s]"}


def label(name: str) -> str:
    return _LABELS.get(name, name)


def matplotlib_module():
    """matplotlib, imported on first use; ModuleNotFoundError naming the optional extra
    ``plot`` when it is missing (the wording of ``rimless._optional.require``, which
    replaces this once that module is merged)."""
    try:
        import matplotlib
    except ImportError as err:
        raise ModuleNotFoundError(
            "matplotlib is not installed; it comes with the 'plot' extra (matplotlib, "
            'pillow, imageio-ffmpeg): pip install "rimless[plot]"', name="matplotlib") from err
    return matplotlib


def subplots(nrows: int = 1, ncols: int = 1, *, figsize=None, dpi=None, **kw):
    """``(fig, axes)`` as ``pyplot.subplots`` gives them, on a Figure of its own Agg
    canvas (not registered with pyplot)."""
    matplotlib_module()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, **kw)


def save(fig, path: str | Path, dpi: int = 200) -> None:
    """Write ``fig`` to ``path`` atomically (``rimless._outputs``; its folder is made)."""
    from rimless._outputs import atomic_output

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format=path.suffix.lstrip(".").lower())


def _label_clusters(points, ax, dx: float = 0.09, dy: float = 0.06):
    """Group bifurcation points whose labels would overlap: points closer than ``dx`` of the
    axis width and ``dy`` of its height (single linkage). Returns lists of indices."""
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    u = [((x - x0) / (x1 - x0 or 1.0), (y - y0) / (y1 - y0 or 1.0)) for x, y, _ in points]
    group = list(range(len(points)))

    def root(i):
        while group[i] != i:
            i = group[i]
        return i
    for i in range(len(u)):
        for j in range(i):
            if abs(u[i][0] - u[j][0]) < dx and abs(u[i][1] - u[j][1]) < dy:
                group[root(i)] = root(j)
    out: dict[int, list[int]] = {}
    for i in range(len(u)):
        out.setdefault(root(i), []).append(i)
    return list(out.values())


def _cluster_text(pts) -> str:
    names = {"period-doubling": "PD", "fold": "fold", "neimark-sacker": "NS",
             "nonsmooth": "non-smooth"}
    if len(pts) == 1:
        x, _, t = pts[0]
        return f"{names.get(t, t)} {x:.4g}"
    kinds = []
    for t in dict.fromkeys(t for _, _, t in pts):
        n = sum(tt == t for _, _, tt in pts)
        kinds.append(f"{n} {names.get(t, t)}{'s' if n > 1 else ''}")
    lo, hi = (f"{v:.4g}" for v in (min(x for x, _, _ in pts), max(x for x, _, _ in pts)))
    return f"{', '.join(kinds)} " + (f"at {lo}" if lo == hi else f"{lo}-{hi}")


# branch markers: PD filled circle, fold open triangle, NS open square, non-smooth cross
_BIF_MARKERS = {"period-doubling": "o", "fold": "^", "neimark-sacker": "s", "nonsmooth": "x"}
# two-parameter curves: one colour per kind, codim-2 points by type
_CURVE_STYLE = {"period-doubling": ("C3", "PD"), "fold": ("C0", "fold")}
_CODIM2_MARKERS = {"fold-flip": "D", "1:2 resonance": "s", "1:1 resonance": "v",
                   "cusp": "P", "generalized flip": "*", "nonsmooth": "x"}


def plot_curves(curves, path=None, ax=None, x: str | None = None):
    """Two-parameter curves (``continuation2.Curve``) in one plane: ``x`` names the
    parameter along the x axis (default the first curve's param2; a curve whose params
    are the other way round is drawn swapped), PD red, fold blue, codim-2 points marked
    and named in the legend."""
    own = ax is None
    if own:
        fig, ax = subplots(figsize=(6.0, 4.2))
    cv0 = curves[0]
    x = cv0.param2 if x is None else x
    y = cv0.param if x == cv0.param2 else cv0.param2
    seen: set[str] = set()
    for cv in curves:
        if not cv.points:
            continue
        swap = cv.param == x  # (param, param2) = (x, y): draw columns the other way
        v = cv.values()
        xs, ys = (v[:, 0], v[:, 1]) if swap else (v[:, 1], v[:, 0])
        col, name = _CURVE_STYLE.get(cv.kind, ("k", cv.kind))
        lab = f"{name} of period {cv.period}"
        ax.plot(xs, ys, "-", color=col, lw=1.8, label=None if lab in seen else lab)
        seen.add(lab)
        for c in cv.codim2:
            cx, cy = (c.values[0], c.values[1]) if swap else (c.values[1], c.values[0])
            # located points filled, unlocated (interpolated) ones open
            lab = c.type if c.located or c.type == "nonsmooth" else f"{c.type} (not located)"
            ax.plot(cx, cy, _CODIM2_MARKERS.get(c.type, "o"), color="k", ms=6,
                    mfc="k" if c.located or c.type == "nonsmooth" else "none",
                    label=None if lab in seen else lab)
            seen.add(lab)
    ax.set_xlabel(label(x))
    ax.set_ylabel(label(y))
    ax.legend(fontsize=7, frameon=False)
    ax.grid(alpha=0.3)
    if own:
        if path is not None:
            save(fig, path)
        return fig


# the class map's classes, in legend order, and their colours (periods as everywhere);
# "aperiodic": no period <= p_max after the extension and a largest Lyapunov exponent above
# 0 beyond its uncertainty (rimless.hybrid.period.judge_chaos); a settled tail that fails
# that test is "not converged"
_APERIODIC = "aperiodic (chaotic: Lyapunov exponent > 0)"


def _plane_class(cls: str) -> str:
    if cls in ("period-1", "period-2", "period-4"):
        return cls
    if cls.startswith("period-"):
        return "other period"
    if cls == "aperiodic":
        return _APERIODIC
    return "walks, no period found" if cls in _WALKING else "falls / fails"


def plot_plane(panels, path=None, c_table: float | None = None):
    """The (slope, c) plane, one axis per panel (dicts with ``rd``, ``k``, ``classes``
    (slope, c, class), ``pd`` and ``folds``: continuation2 curves, optionally
    ``start_pd``: dicts with ``slope``, ``c``, ``on_curve``, the period doublings of the
    branches the paper's start lands on): the class map as cells, the curves over it,
    those doublings as diamonds (filled where off the PD curve), Table I's c dashed."""
    matplotlib_module()
    from matplotlib.patches import Patch

    names = ["period-1", "period-2", "period-4", "other period", _APERIODIC,
             "walks, no period found", "falls / fails"]
    colors = [period_color(1), period_color(2), period_color(4), period_color(3), "#555555",
              "#bbbbbb", "#f2c6c6"]
    fig, axes = subplots(1, len(panels), figsize=(5.6 * len(panels), 4.4), squeeze=False)
    legend: dict[str, Any] = {}  # one legend for all panels, below them: none covers data
    for ax, p in zip(axes[0], panels, strict=True):
        df = p["classes"]
        slopes, cs = np.unique(df.slope), np.unique(df.c)
        grid = np.full((len(cs), len(slopes)), np.nan)
        for s, c, cls in zip(df.slope, df.c, df["class"], strict=True):
            grid[np.searchsorted(cs, c), np.searchsorted(slopes, s)] = \
                names.index(_plane_class(cls))

        def edges(v):
            d = np.diff(v) / 2 if len(v) > 1 else np.array([0.5])
            return np.concatenate(([v[0] - d[0]], v[:-1] + d, [v[-1] + d[-1]]))
        from matplotlib.colors import BoundaryNorm, ListedColormap
        ax.pcolormesh(edges(slopes), edges(cs), grid, cmap=ListedColormap(colors),
                      norm=BoundaryNorm(np.arange(-0.5, len(names)), len(names)), alpha=0.55)
        curves = [cv for cv in [p["pd"], *p["folds"]] if cv.points]
        if curves:
            plot_curves(curves, ax=ax, x="slope")
        if c_table is not None:
            ax.axhline(c_table, color="k", ls="--", lw=0.8)
        for off, face, what in ((True, "k", "PD of the start's branch, off the PD curve"),
                                (False, "none",
                                 "PD of the start's branch (on the curve, or not compared)")):
            pts = [(d["slope"], d["c"]) for d in p.get("start_pd", ())
                   if (d["on_curve"] is False) is off and np.isfinite(d["c"])]
            if pts:
                x, y = zip(*pts)
                ax.plot(x, y, "D", ms=5, mfc=face, mec="k", ls="", label=what)
        ax.set_xlim(edges(slopes)[0], edges(slopes)[-1])
        ax.set_ylim(edges(cs)[0], edges(cs)[-1])
        ax.set_xlabel(label("slope"))
        ax.set_ylabel(label("c"))
        ax.set_title(f"$r_d$ = {p['rd']:g} m, $k$ = {p['k']:g} N/m", fontsize=9)
        present = sorted({int(v) for v in grid[np.isfinite(grid)]})
        for h, lab in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(lab, h)
        for i in present:
            legend.setdefault(names[i], Patch(color=colors[i], alpha=0.55))
    if c_table is not None:
        from matplotlib.lines import Line2D

        legend[f"Table I's c = {c_table:g} N s/m"] = Line2D([], [], color="k", ls="--",
                                                           lw=0.8)
    curves_first = sorted(legend, key=lambda k: k in names)
    fig.legend([legend[k] for k in curves_first], curves_first, loc="upper center",
               bbox_to_anchor=(0.5, 0.02), ncol=min(5, len(legend)), fontsize=8,
               frameon=False)
    if path is not None:
        save(fig, path)
    return fig


def plot_lyapunov_spectrum(df, param: str = "slope", path=None):
    """The largest Lyapunov exponent (``lyapunov_scan``'s lambda1) against ``param`` with
    two standard errors, the second exponent beside it, zero marked."""
    fig, ax = subplots(figsize=(6.0, 3.8))
    ok = df[df.status == "ok"]
    ax.errorbar(ok[param], ok.lambda1, yerr=2 * ok.stderr1, fmt="o-", ms=3.5, lw=1.2,
                capsize=2, color="C3", label="$\\lambda_1$ (QR), $\\pm$ 2 s.e.")
    if "lambda2" in ok:
        ax.plot(ok[param], ok.lambda2, "s--", ms=3, lw=0.9, color="C0", label="$\\lambda_2$")
    bad = df[df.status != "ok"]
    if len(bad):
        ax.plot(bad[param], np.zeros(len(bad)), "x", color=_FAIL_COLOR, label="falls")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel(label(param))
    ax.set_ylabel("Lyapunov exponent [1/step]")
    ax.legend(fontsize=7, frameon=False)
    ax.grid(alpha=0.3)
    if path is not None:
        save(fig, path)
    return fig


def plot_branch(branch, path=None, coord: int = 1, coord_name: str = "th1dot", ax=None):
    """Continuation branches (a Branch or a list of them, drawn on one axis): section
    coordinate ``coord`` against the parameter, stable solid, unstable dashed, folds
    (open triangles) and period doublings (filled circles) marked; bifurcations whose
    labels would overlap share one label (count and range)."""
    own = ax is None
    if own:
        fig, ax = subplots(figsize=(6.4, 4.0))
    roots = list(branch) if isinstance(branch, (list, tuple)) else [branch]
    colors = matplotlib_module().rcParams["axes.prop_cycle"].by_key()["color"]
    seen: set[str] = set()
    bifs: list[tuple[float, float, str]] = []
    param = roots[0].param
    for br in (b for root in roots for b in root.all_branches()):
        if not br.points:
            continue
        x = np.array([p.value for p in br.points])
        st = np.array([p.stable for p in br.points])
        col = colors[(br.period.bit_length() - 1) % len(colors)]  # one colour per period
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
        for b in br.bifurcations:
            mk = _BIF_MARKERS.get(b.type, "^")
            ax.plot(b.value, b.state[coord], mk, color="k", ms=6,
                    mfc="white" if b.type in ("fold", "neimark-sacker") else "k")
            bifs.append((float(b.value), float(b.state[coord]), b.type))
    ax.autoscale_view()
    for members in _label_clusters(bifs, ax):
        pts = [bifs[i] for i in members]
        x, y, _ = max(pts)  # beside the rightmost member, clear of the cluster's markers
        ax.annotate(_cluster_text(pts), (x, y), textcoords="offset points", xytext=(7, -3),
                    fontsize=7, va="center")
    ax.set_xlabel(label(param))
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

# Period classes in a qualitative palette that holds no red (red marks nothing here, and
# failures are drawn apart from the data); periods beyond 8 reuse it with a darker edge.
_PERIOD_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2",
                  "#bcbd22", "#17becf")
# walking gaits without a period: dark grey dots (settled), light grey crosses (not settled)
_WALKING = {"aperiodic": ("0.3", "."), "not_converged": ("0.6", "+"),
            "too_short": ("0.75", "1"), "no period": ("0.45", ".")}
_FAIL_MARKERS = ("v", "s", "D", "^", "X", "P", "*", "h", "p", "<", ">", "d")
_FAIL_COLOR = "#5a0000"


def period_color(p: int) -> str:
    """The colour of period-p (p >= 1) in every figure."""
    return _PERIOD_COLORS[(int(p) - 1) % len(_PERIOD_COLORS)]


def class_kind(cls: str) -> str:
    """``period``, ``walking`` (aperiodic, not_converged, too_short: data without a period)
    or ``failed`` (a failure status: no gait, nothing to plot as data)."""
    if cls.startswith("period-"):
        return "period"
    return "walking" if cls in _WALKING else "failed"


def _fail_marker(status: str) -> str:
    """One marker shape per failure status: the engine's in the order of the Status enum,
    then every registered model's own in the registry's order (a model from elsewhere: by
    a checksum of its name), so that a status keeps its shape across figures."""
    import zlib

    from rimless import models
    from rimless.hybrid.status import Status

    names = [s.value for s in Status if s is not Status.OK]
    for name in models.available():
        names += [str(s) for s in models.get(name).statuses if str(s) not in names]
    i = names.index(status) if status in names else zlib.crc32(status.encode())
    return _FAIL_MARKERS[i % len(_FAIL_MARKERS)]


def _class_order(classes) -> list[str]:
    def key(c):
        k = class_kind(c)
        if k == "period":
            return (0, int(c.split("-", 1)[1]), c)
        return (1 if k == "walking" else 2, 0, c)
    return sorted(set(classes), key=key)


def failure_strip(ax, x, status, sweep=None, *, rows: list[str] | None = None) -> list[str]:
    """Mark failed parameter values in ``ax``, an axis of its own beside the data: one row
    per failure status (named on the y axis), one marker shape per status; backward sweeps
    hollow. Returns the rows drawn."""
    x = np.asarray(x, dtype=float)
    status = np.asarray(status, dtype=object)
    sweep = np.full(x.shape, "restart", dtype=object) if sweep is None else np.asarray(sweep)
    rows = rows if rows is not None else _class_order(status)
    for i, st in enumerate(rows):
        for sw in ("restart", "forward", "backward"):
            sel = (status == st) & (sweep == sw)
            if sel.any():
                ax.plot(x[sel], np.full(int(sel.sum()), i), _fail_marker(st), ls="",
                        ms=4.5, color=_FAIL_COLOR,
                        mfc="none" if sw == "backward" else _FAIL_COLOR)
    ax.set_ylim(-0.7, max(len(rows), 1) - 0.3)
    ax.set_yticks(range(len(rows)), [r.replace("_", " ") for r in rows], fontsize=7)
    ax.tick_params(axis="y", length=0)
    ax.grid(alpha=0.3, axis="x")
    ax.set_facecolor("#f6f2f2")
    return rows


def plot_bifurcation(res, param: str, path=None, n_last: int | None = None,
                     fields: tuple[str, ...] = ("th1dot_plus", "step_period"),
                     figsize: tuple[float, float] | None = None, axes=None, strip=None,
                     legend: bool = True):
    """Brute-force diagram ``res`` (a ``BatchResult`` with the columns ``class`` and, in
    carry mode, ``sweep``: ``bifurcation_diagram``): the last ``n_last`` values (default
    all it kept) of each of ``fields`` against the parameter, one panel each. Periodic
    gaits in the colour of their period, walking gaits without a period in greys (aperiodic
    dots, not converged crosses); failed values (a status other than ok) have no data and
    are marked in a strip below the panels, one row and marker per status, never on the
    data axes. Backward sweeps (carry mode) are hollow circles, forward and restart sweeps
    filled dots. ``axes``/``strip``: draw into these (one axis per field, and the strip
    axis) instead of a new figure. Returns (figure, data axes)."""
    n_last = res.n_last if n_last is None else n_last
    df = res.summary
    failed = df[[class_kind(c) == "failed" for c in df["class"]]]
    if axes is None:
        nrow = len(fields) + (1 if len(failed) else 0)
        n_fail = failed["class"].nunique()
        heights = [3.0] * len(fields) + ([0.35 + 0.22 * n_fail] if len(failed) else [])
        fig, ax_all = subplots(nrow, 1, sharex=True, squeeze=False,
                               figsize=figsize or (6.4, sum(heights) + 0.3),
                               gridspec_kw={"height_ratios": heights})
        axes = list(ax_all[:len(fields), 0])
        strip = ax_all[len(fields), 0] if len(failed) else None
    else:
        fig = axes[0].figure
        if len(failed) and strip is None:
            raise ValueError("plot_bifurcation: failed values need a strip axis")
    sweeps = df["sweep"].to_numpy() if "sweep" in df else np.full(len(df), "restart")
    for ax, field in zip(axes, fields):
        values = res.field(field)[:, :n_last]
        for cls in _class_order(df["class"]):
            kind = class_kind(cls)
            if kind == "failed":
                continue
            if kind == "period":
                color, marker, ms = period_color(int(cls.split("-", 1)[1])), ".", 2.5
            else:
                (color, marker), ms = _WALKING[cls], 2.0
            for sw in ("restart", "forward", "backward"):
                sel = ((df["class"] == cls) & (sweeps == sw)).to_numpy()
                if not sel.any():
                    continue
                grp = df[sel]
                x = np.repeat(grp[param].to_numpy(), n_last)
                y = values[sel].ravel()
                back = sw == "backward"
                ax.plot(x, y, "o" if back else marker, ls="", ms=3.5 if back else ms,
                        color=color, mfc="none" if back else color, mew=0.6 if back else 1,
                        label=cls.replace("_", " ") + (" (backward)" if back else
                                                        " (forward)" if sw == "forward"
                                                        else ""))
        ax.set_ylabel(_BIF_FIELDS.get(field, field))
        ax.grid(alpha=0.3)
    if strip is not None and len(failed):
        failure_strip(strip, failed[param], failed["class"],
                      failed["sweep"] if "sweep" in failed else None)
        strip.set_ylabel("failed", fontsize=8)
    if legend:
        h, lab = axes[0].get_legend_handles_labels()
        if len(failed):
            from matplotlib.lines import Line2D

            for st in _class_order(failed["class"]):
                h.append(Line2D([], [], ls="", marker=_fail_marker(st), ms=2.5,
                                color=_FAIL_COLOR))
                lab.append(st.replace("_", " ") + " (strip)")
        axes[0].legend(h, lab, fontsize=7, frameon=False, markerscale=2, ncol=4)
    (strip if strip is not None else axes[-1]).set_xlabel(label(param))
    if path is not None:
        save(fig, path)
    return fig, axes


def _grid_axis(values) -> tuple[np.ndarray, bool]:
    """Cell centres for a heat-map axis: the values themselves when they are many and
    evenly spaced, else the positions 0..n-1 (categorical, labelled with the values), so
    that e.g. k = 300 and 800 are two equal cells, not two cells stretched over 50-1050."""
    v = np.asarray(values, dtype=float)
    if v.size >= 6:
        d = np.diff(v)
        if np.all(d > 0) and np.ptp(d) <= 1e-6 * np.max(np.abs(d)):
            return v, False
    return np.arange(v.size, dtype=float), True


def _cell_widths(c: np.ndarray) -> np.ndarray:
    """Widths of the cells centred on ``c`` (as pcolormesh's shading="nearest" draws them)."""
    if c.size == 1:
        return np.ones(1)
    edges = np.concatenate(([c[0] - (c[1] - c[0]) / 2], (c[1:] + c[:-1]) / 2,
                            [c[-1] + (c[-1] - c[-2]) / 2]))
    return np.diff(edges)


def sweep_classes(st, per, codes, gait=None) -> np.ndarray:
    """Class names of a sweep's points: ``period-p``, the walking class without a period
    (from ``gait`` where the store has it, else ``no period``), the failure status, or
    ``not computed`` (status code < 0)."""
    out = np.empty(st.shape, dtype=object)
    for idx in np.ndindex(st.shape):
        s = int(st[idx])
        if s < 0 or s >= len(codes):
            out[idx] = "not computed"
        elif codes[s] != "ok":
            out[idx] = codes[s]
        elif per[idx] > 0:
            out[idx] = f"period-{int(per[idx])}"
        else:
            g = None if gait is None else str(gait[idx])
            out[idx] = g if g in _WALKING else "no period"
    return out


def plot_sweep_maps(ds, xdim: str, ydim: str, sel: dict | None = None, path=None):
    """Two heat maps over (xdim, ydim): the gait class and the mean step speed (blank where
    the walker failed). Period classes take the colours of ``period_color``, walking gaits
    without a period greys, each failure status its own hatched colour; the legend names
    every class present. A dimension with few or unevenly spaced values is drawn as
    categories (equal cells labelled with the values). ``sel``: exact values of the other
    dimensions (a value not on the grid raises ParameterError)."""
    import json

    matplotlib_module()
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    sel = sel or {}
    from rimless.sweeps.select import select_exact

    sub = select_exact(ds, sel)
    other = [d for d in sub["status"].dims if d not in (xdim, ydim)]
    if other:
        sub = sub.isel({d: 0 for d in other})
    st = sub["status"].transpose(ydim, xdim).values
    per = sub["period"].transpose(ydim, xdim).values
    spd = sub["step_speed_mean"].transpose(ydim, xdim).values.astype(float)
    gait = (sub["gait_class"].transpose(ydim, xdim).values if "gait_class" in sub else None)
    if "done" in sub:
        st = np.where(sub["done"].transpose(ydim, xdim).values.astype(bool), st, -1)
    codes = json.loads(ds.attrs["status_codes"])
    names = sweep_classes(st, per, codes, gait)
    present = _class_order(n for n in np.unique(names) if n != "not computed")
    if (names == "not computed").any():
        present.append("not computed")
    fail_colors = ["#d62728", "#7f0000", "#ff9896", "#c49c94", "#ad494a", "#e7969c",
                   "#843c39", "#d6616b"]
    colors: list[str] = []
    hatches: list[str] = []  # the failure classes, hatched
    for n in present:
        kind = "blank" if n == "not computed" else class_kind(n)
        if kind == "period":
            colors.append(period_color(int(n.split("-", 1)[1])))
        elif n in _WALKING:
            colors.append(_WALKING[n][0])
        elif kind == "blank":
            colors.append("white")
        else:
            colors.append(fail_colors[(len(hatches)) % len(fail_colors)])
            hatches.append(n)
    code = np.vectorize({n: i for i, n in enumerate(present)}.get, otypes=[float])(names)
    xs, xcat = _grid_axis(sub[xdim].values)
    ys, ycat = _grid_axis(sub[ydim].values)
    spd[np.isin(names, hatches + ["not computed"])] = np.nan
    fig, ax = subplots(1, 2, figsize=(12.5, 4.8))
    ax[0].pcolormesh(xs, ys, code, cmap=ListedColormap(colors), vmin=-0.5,
                     vmax=len(colors) - 0.5, shading="nearest", edgecolors="white",
                     linewidth=0.3 if max(code.shape) < 40 else 0)
    from matplotlib.patches import Rectangle

    wx, wy = _cell_widths(xs), _cell_widths(ys)
    for i, j in zip(*np.nonzero(np.isin(names, hatches))):  # failures hatched too (grey print)
        ax[0].add_patch(Rectangle((xs[j] - wx[j] / 2, ys[i] - wy[i] / 2), wx[j], wy[i],
                                  fill=False, hatch="xxx", edgecolor="0.15", lw=0))
    handles = [Patch(facecolor=c, edgecolor="0.3", hatch="xxx" if n in hatches else None,
                     label=n.replace("_", " ")) for n, c in zip(present, colors)]
    ax[0].legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                 frameon=False, title="gait class", title_fontsize=8)
    ax[0].set_title("gait class", fontsize=10)
    im2 = ax[1].pcolormesh(xs, ys, spd, cmap="magma", shading="nearest")
    fig.colorbar(im2, ax=ax[1], label="mean step speed [m/s]")
    ax[1].set_title("step speed (blank: fell or failed)", fontsize=10)
    for a in ax:
        a.set_xlabel(label(xdim))
        a.set_ylabel(label(ydim))
        if xcat:
            a.set_xticks(xs, [f"{v:g}" for v in sub[xdim].values])
        if ycat:
            a.set_yticks(ys, [f"{v:g}" for v in sub[ydim].values])
    if sel:
        fig.suptitle(", ".join(f"{k} = {v:g}" for k, v in sel.items()), fontsize=10)
    fig.tight_layout()
    if path is not None:
        save(fig, path)
    return fig


def plot_trajectory(traj, path=None, names=None, *, title: str | None = None):
    """A sampled trajectory against time, one panel per state.

    Parameters
    ----------
    traj : Trajectory
        ``simulate(..., dense=dt).trajectory``: its columns named by the model's states,
        their units on the axis labels.
    path : str or path, optional
        Write the figure here (PNG, PDF or SVG by the suffix, 200 dpi).
    names : sequence of str, optional
        The states to plot (default: every state), in this order.
    title : str, optional
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure; impacts (two samples at one time) are drawn as dotted vertical lines.
    """
    names = list(traj.names if names is None else names)
    if not names:
        raise ValueError("names: expected at least one state of the trajectory, received none")
    for n in names:
        traj[n]  # a KeyError naming the columns there are
    fig, axes = subplots(len(names), 1, figsize=(7.0, 1.6 + 1.25 * len(names)), sharex=True,
                         squeeze=False)
    t = np.asarray(traj.t)
    impacts = t[1:][np.diff(np.asarray(traj.step)) != 0] if len(t) > 1 else t[:0]
    for ax, n in zip(axes[:, 0], names):
        ax.plot(t, traj[n], lw=1.0, color="C0")
        for ti in impacts:
            ax.axvline(ti, color="0.75", lw=0.5, ls=":", zorder=0)
        unit = traj.unit(n)
        ax.set_ylabel(f"{n} [{unit}]" if unit else n)
        ax.grid(alpha=0.3, lw=0.4)
    axes[-1, 0].set_xlabel(f"t [{traj.time_unit}]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    if path is not None:
        save(fig, path)
    return fig
