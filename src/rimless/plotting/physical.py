"""Figures of the report's section "The physical wheel" (``experiments/paper/physical.py``)
and what the animation needs to show flight and slip: the stance foot's clearance above the
ground and the contact point's slip velocity, per sampled state."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from rimless.models.compliant.kernels import radius
from rimless.plotting.figures import class_kind, failure_strip, subplots

__all__ = ["clearance", "contact_velocity", "slip_velocity", "flight_mask", "slide_mask", "spans",
           "fig_physical_gait", "fig_physical_fig6", "fig_physical_fig5", "REGIME_COLORS"]

REGIME_COLORS = {"ground": "#4c72b0", "flight": "#55a868", "bounding": "#c44e52"}
FAILED_COLOR = "0.82"
FELL_COLOR = "0.45"
# the failures that are the wheel falling (rolling back, another foot hitting the ground);
# every other status is the model or the integrator unable to go on (impact_pulls,
# stalled, solver_failed, constraint_error, ...), drawn apart
FELL = ("fell_back", "scuffing")
FLIGHT_SHADE = "#8fd18f"
SLIDE_SHADE = "#f2b35e"


def _radius(y: np.ndarray, p) -> np.ndarray:
    return np.array([radius(v, p.r1, p.r2)[0] for v in y[:, 2] - y[:, 3] - math.pi / 2])


def clearance(y: np.ndarray, p) -> np.ndarray:
    """Height of the stance foot's lowest point above the ground [m] per state (rows of y):
    z - l cos th1 - r cos th2 - r, r from the ankle angle (Eq. 4); 0 on the ground."""
    y = np.atleast_2d(y)
    r = _radius(y, p)
    return y[:, 1] - p.l * np.cos(y[:, 2]) - r * np.cos(y[:, 3]) - r


def contact_velocity(y: np.ndarray, p) -> np.ndarray:
    """Velocity of the stance foot's contact point [m/s] per state (rows: tangential,
    normal): the contact Jacobian times qdot, (d/dt xo - r d/dt th2, d/dt zo - d/dt r);
    both 0 while it rolls on the ground, the tangential one alone while it slides."""
    from rimless.models.compliant import _generated as gen

    y = np.atleast_2d(y)
    r = _radius(y, p)
    J = np.zeros((2, 4))
    pv = p.vector()[:8]
    out = np.empty((y.shape[0], 2))
    for i in range(y.shape[0]):
        gen.contact_jacobian(y[i, :4], r[i], p.b, pv, J)
        out[i] = J @ y[i, 4:]
    return out


def slip_velocity(y: np.ndarray, p) -> np.ndarray:
    """Tangential velocity of the stance foot's contact point [m/s] per state."""
    return contact_velocity(y, p)[:, 0]


def _mode_mask(tr, name: str):
    mode = getattr(tr, "mode", None)
    if mode is None:
        return None
    from rimless.models.compliant.model import SPEC

    return np.asarray(mode) == SPEC.modes.index(name) if name in SPEC.modes else None


def _tols(tr, p, solver):
    """The engine's own ground-contact tolerances (its contact-gap and contact-velocity
    checks, ``SolverOptions.constraint_tol`` times l and l |th1dot| + sqrt(g l))."""
    from rimless.hybrid.options import SolverOptions

    tol = (solver or SolverOptions()).constraint_tol
    return tol * p.l, tol * (p.l * np.abs(tr.y[:, 6]) + math.sqrt(p.g * p.l))


def flight_mask(tr, p, solver=None) -> np.ndarray:
    """Samples of a trajectory in flight: from its ``mode`` where it carries one, else off
    the ground by more than the contact gap the engine accepts, or moving towards or away
    from it (a normal contact velocity above the contact-velocity tolerance: the first
    sample after a lift-off, the last one before a touchdown)."""
    m = _mode_mask(tr, "flight")
    if m is not None:
        return m
    gap, vel = _tols(tr, p, solver)
    return (clearance(tr.y, p) > gap) | (np.abs(contact_velocity(tr.y, p)[:, 1]) > vel)


def slide_mask(tr, p, solver=None) -> np.ndarray:
    """Samples of a trajectory that slide on the ground: from its ``mode`` where it carries
    one, else on the ground (not ``flight_mask``) with a tangential contact velocity above
    the contact-velocity tolerance."""
    m = _mode_mask(tr, "slide")
    if m is not None:
        return m
    _, vel = _tols(tr, p, solver)
    return ~flight_mask(tr, p, solver) & (np.abs(slip_velocity(tr.y, p)) > vel)


def spans(t: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    """The (start, end) times of each run of consecutive True samples."""
    m = np.r_[False, np.asarray(mask, bool), False]
    d = np.diff(m.astype(int))
    a, b = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    return [(float(t[i]), float(t[j])) for i, j in zip(a, b)]


def _shade(ax, t, fl, sl) -> None:
    for a, b in spans(t, fl):
        ax.axvspan(a, b, color=FLIGHT_SHADE, alpha=0.45, lw=0)
    for a, b in spans(t, sl):
        ax.axvspan(a, b, color=SLIDE_SHADE, alpha=0.45, lw=0)


def fig_physical_gait(res: dict, slope: float, window: float = 1.0):
    """Fig. 3's gait per contact (rows): th1dot and the stance foot's clearance over the
    last ``window`` s of each run (of a run that fell, the last before its end), flight
    (green) and sliding (orange) shaded; ``res``: contact label -> SimResult with a
    trajectory."""
    from matplotlib.patches import Patch

    n = len(res)
    fig, ax = subplots(n, 2, figsize=(11.0, 1.9 * n + 0.9), squeeze=False)
    for i, (lab, r) in enumerate(res.items()):
        tr = r.trajectory
        if tr is None or tr.t.size == 0:
            ax[i, 0].text(0.5, 0.5, f"{lab}: no trajectory ({r.status.value})",
                          transform=ax[i, 0].transAxes, ha="center")
            continue
        keep = tr.t >= tr.t[-1] - window
        t, y = tr.t[keep], tr.y[keep]
        mode = getattr(tr, "mode", None)  # the kept samples, their mode where there is one
        sub = SimpleNamespace(t=t, y=y, mode=None if mode is None else np.asarray(mode)[keep])
        fl, sl = flight_mask(sub, r.params), slide_mask(sub, r.params)
        for a in ax[i]:
            _shade(a, t, fl, sl)
            a.grid(alpha=0.3)
        ax[i, 0].plot(t, y[:, 6], lw=1.0, color="tab:green")
        h = clearance(y, r.params) * 1e3
        ax[i, 1].plot(t, h, lw=1.0, color="tab:brown")
        # on the ground the clearance is the constraint drift (~1e-9 mm): one scale for all
        ax[i, 1].set_ylim(-0.05, max(0.2, 1.1 * float(np.max(h))))
        for a in ax[i]:
            a.set_xlim(t[0], max(t[-1], t[0] + 1e-3))
        ax[i, 0].set_ylabel("$\\dot\\theta_1$ [rad/s]", fontsize=8)
        ax[i, 1].set_ylabel("foot clearance [mm]", fontsize=8)
        st = r.status.value if r.status.value != "ok" else \
            (f"period-{r.period}" if r.period else "walks, no period")
        share = float(fl.mean()) if fl.size else 0.0
        ax[i, 0].set_title(f"{lab}: {st}; {share * 100:.1f} % of these samples in flight"
                           + (f" (the run ended at {tr.t[-1]:.2f} s)" if not r.ok else ""),
                           fontsize=9, loc="left")
    for a in ax[-1]:
        a.set_xlabel("time $t$ [s]")
    fig.legend([Patch(color=FLIGHT_SHADE, alpha=0.45), Patch(color=SLIDE_SHADE, alpha=0.45)],
               ["flight", "sliding"], loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle(f"Fig. 3's gait (slope {slope} rad, Table I) with a ground that only "
                 f"pushes: the last {window:g} s of each run", fontsize=11)
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    return fig


def _regime_color(reg: str) -> str:
    return REGIME_COLORS.get(reg, FAILED_COLOR)


def fig_physical_fig6(data: dict, cfg):
    """The Fig. 6 line per contact (columns): (a) th1dot+ of the last steps coloured by the
    contact regime, slipping points ringed; (b) flight fraction and bounding share;
    (c) failures in a strip. ``data``: contact label -> the section's ``BatchResult``
    (``summarize_batch``)."""
    from matplotlib.lines import Line2D

    n = len(data)
    fig, ax = subplots(3, n, figsize=(3.4 * n + 0.6, 7.6), sharex=True, sharey="row",
                       squeeze=False,
                       gridspec_kw={"height_ratios": [3, 2, 0.9]})
    rows_all = sorted({s for r in data.values() for s in r.summary.status if s != "ok"})
    for j, (lab, res) in enumerate(data.items()):
        d = res.summary.reset_index(drop=True)
        rate = res.field("th1dot_plus")  # points x last steps; row i is d's row i
        walk = d[d.status == "ok"]
        for reg, grp in walk.groupby("regime"):
            ax[0, j].plot(np.repeat(grp.slope.to_numpy(), rate.shape[1]),
                          rate[grp.index.to_numpy()].ravel(), ".", ms=2.2,
                          color=_regime_color(reg))
        slip = walk[walk.slips]
        ax[0, j].plot(slip.slope, rate[slip.index.to_numpy()].mean(axis=1), "o", mfc="none",
                      ms=5, color="k", mew=0.6, ls="")
        ax[0, j].set_title(lab, fontsize=10)
        on = d.status == "ok"  # the line breaks where the wheel does not walk
        ax[1, j].plot(d.slope, d.flight_fraction.where(on), "-o", ms=2.5, lw=0.9,
                      color=REGIME_COLORS["flight"], label="flight fraction")
        ax[1, j].plot(d.slope, d.bounding_share.where(on), "s", ms=2.5, ls="",
                      color=REGIME_COLORS["bounding"], label="share of heel strikes in flight")
        ax[1, j].set_ylim(-0.05, 1.05)
        bad = d[d.status != "ok"]
        failure_strip(ax[2, j], bad.slope, bad.status, rows=rows_all or None)
        if not rows_all:
            ax[2, j].set_yticks([])
            ax[2, j].text(0.5, 0.5, "no failures", transform=ax[2, j].transAxes,
                          ha="center", va="center", fontsize=7)
        ax[2, j].set_xlabel("slope $\\phi$ [rad]")
        for a in ax[:2, j]:
            a.grid(alpha=0.3)
    ax[0, 0].set_ylabel("$\\dot\\theta_1^+$ [rad/s]\n(last steps)")
    ax[1, 0].set_ylabel("share of the step")
    ax[1, 0].legend(fontsize=7, frameon=False, loc="upper left")
    handles = [Line2D([], [], ls="", marker="o", ms=4, color=c) for c in REGIME_COLORS.values()]
    labels = ["on the ground", "with flight", "bounding (heel strike in flight)"]
    handles.append(Line2D([], [], ls="", marker="o", mfc="none", ms=6, color="k"))
    labels.append("slips (mean of the last steps)")
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(f"The Fig. 6 line ($r_d$ = {cfg.fig6_rd} m, k = {cfg.fig6_k:g} N/m, c = "
                 f"{cfg.c_table:g}) per contact, every point from the paper's start",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    return fig


def _class_mark(cls: str) -> str:
    """The text of a map cell: the period above 1, ``a`` aperiodic, ``n`` not converged,
    ``s`` too short; nothing for period-1 and failures (their colour says it)."""
    if class_kind(cls) == "period":
        p = int(cls.split("-", 1)[1])
        return "" if p == 1 else str(p)
    return {"aperiodic": "a", "not_converged": "n", "too_short": "s"}.get(cls, "")


def fig_physical_fig5(data: dict, cfg):
    """The Fig. 5 sweep's contact regimes per contact (panels): rows (r_d, k), columns the
    slopes; colour = regime (falls dark grey, other failures light grey), a cross where it
    slips, the period in the cell where it is above 1 (``a`` aperiodic, ``n`` not
    converged)."""
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    n = len(data)
    nc = 2 if n > 1 else 1
    nr = math.ceil(n / nc)
    # labels at 7-8 pt at the 200 dpi of the report (they were 4.5-6 pt): wider panels
    fig, ax = subplots(nr, nc, figsize=(8.0 * nc, 3.8 * nr + 0.9), squeeze=False)
    cats = list(REGIME_COLORS) + ["fell", "stopped"]
    cmap = ListedColormap([REGIME_COLORS[c] for c in REGIME_COLORS] + [FELL_COLOR, FAILED_COLOR])
    pairs = [(rd, k) for rd in cfg.rds for k in cfg.ks]
    for a, (lab, res) in zip(ax.flat, data.items()):
        d = res.summary
        slopes = np.unique(d.slope.to_numpy())
        img = np.full((len(pairs), slopes.size), np.nan)
        for r, (rd, k) in enumerate(pairs):
            sub = d[np.isclose(d.rd, rd) & np.isclose(d.k, k)]
            for row in sub.itertuples():
                c = int(np.searchsorted(slopes, row.slope))
                reg = row.regime if row.regime in REGIME_COLORS else \
                    ("fell" if row.regime in FELL else "stopped")
                img[r, c] = cats.index(reg)
                mark = _class_mark(sub.loc[row.Index, "class"])
                if mark:
                    a.text(slopes[c], r, mark, ha="center", va="center", fontsize=7,
                           color="w")
                if row.slips:
                    a.plot(slopes[c], r, "x", ms=3.5, color="k", mew=0.7)
        step = float(np.diff(slopes).min()) if slopes.size > 1 else 0.01
        a.imshow(img, aspect="auto", cmap=cmap, vmin=-0.5, vmax=len(cats) - 0.5,
                 interpolation="nearest", origin="lower",
                 extent=(slopes[0] - step / 2, slopes[-1] + step / 2, -0.5, len(pairs) - 0.5))
        a.set_yticks(range(len(pairs)), [f"$r_d$ {rd:g}, k {k:g}" for rd, k in pairs],
                     fontsize=8)
        a.tick_params(axis="x", labelsize=8)
        a.set_title(lab, fontsize=10)
        a.set_xlabel("slope $\\phi$ [rad]")
    for a in list(ax.flat)[n:]:
        a.set_axis_off()
    handles: list = [Patch(color=REGIME_COLORS[c]) for c in REGIME_COLORS]
    handles += [Patch(color=FELL_COLOR), Patch(color=FAILED_COLOR),
                Line2D([], [], ls="", marker="x", color="k")]
    labels = ["walks on the ground", "walks with flight", "bounding (heel strike in flight)",
              "falls (" + ", ".join(s.replace("_", " ") for s in FELL) + ")",
              "stops: the model or solver cannot go on (other statuses)"]
    labels.append("slips")
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.suptitle("The Fig. 5 sweep per contact: regime of the last steps (digits: period > 1; "
                 "a: aperiodic; n: not converged)", fontsize=11)
    fig.tight_layout(rect=(0, 0.07, 1, 0.96))
    return fig
