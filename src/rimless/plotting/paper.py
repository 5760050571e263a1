"""The figures of ``rimless paper`` (the compliant wheel): Figs. 3 to 6 of the paper, the
Lyapunov scan, the continuation branches and the feasibility panels. Data come from
``rimless.experiments.paper.run``; ``cfg`` is its ``PaperConfig``."""

from __future__ import annotations

import math

import numpy as np

from rimless.plotting.figures import (
    _fail_marker,
    class_kind,
    matplotlib_module,
    plot_bifurcation,
    plot_branch,
    subplots,
)

__all__ = ["phase_portrait", "fig_gait", "fig5", "fig6", "fig_lyapunov", "fig_branches",
           "fig_feasibility"]


def phase_portrait(ax, df, color="tab:purple") -> None:
    """th1 against th1dot: the flow of each step solid, the impact (the jump from the last
    state of a step to the first of the next, no motion in between) as thin dashed
    segments."""
    step = df.step.to_numpy()
    th, w = df.th1.to_numpy(), df.th1dot.to_numpy()
    cut = np.flatnonzero(np.diff(step) != 0) + 1  # first sample of each new step
    ax.plot(np.insert(th, cut, np.nan), np.insert(w, cut, np.nan), "-", lw=0.8, color=color,
            label="flow (stance)")
    jx = np.column_stack((th[cut - 1], th[cut], np.full(cut.size, np.nan))).ravel()
    jy = np.column_stack((w[cut - 1], w[cut], np.full(cut.size, np.nan))).ravel()
    ax.plot(jx, jy, "--", lw=0.6, color="0.5", label="impact (jump)")
    ax.legend(fontsize=7, frameon=False, loc="best")


def fig_gait(res, df, slope: float, fig_no: str, cls: str, c_table: float):
    """Figs. 3 and 4: (a) the radius map and the range used, (b) th1, (c) th1dot against
    time, (d) the phase portrait; ``cls`` the gait's class, ``c_table`` Table I's c."""
    p = res.params
    fig, ax = subplots(2, 2, figsize=(9.0, 6.6))
    a = ax[0, 0]
    th = np.linspace(-0.4, math.pi + 0.4, 400)
    r_map = np.where(th <= 0, p.r1, np.where(th > math.pi, p.r2, p.r1 + p.b * th))
    a.plot(th, r_map * 1e3, "--", color="tab:blue", lw=1.2, label="designed map (Eq. 4)")
    a.plot(df.ankle_angle, df.radius * 1e3, "-", color="tab:red", lw=2.4, label="range used")
    a.axhline(p.rd * 1e3, color="0.5", lw=0.8, ls=":")
    a.annotate(f"$r_d$ = {p.rd * 1e3:g} mm", (1.2, p.rd * 1e3), fontsize=8,
               xytext=(0, 3), textcoords="offset points")
    a.set_xlabel("ankle angle $\\theta$ [rad]")
    a.set_ylabel("foot radius $r$ [mm]")
    a.set_title("(a) radius against ankle angle", fontsize=10)
    a.legend(fontsize=8, frameon=False, loc="center right")
    ins = a.inset_axes([0.08, 0.08, 0.42, 0.42])
    ins.plot(th, r_map * 1e3, "--", color="tab:blue", lw=1.0)
    ins.plot(df.ankle_angle, df.radius * 1e3, "-", color="tab:red", lw=2.0)
    lo, hi = df.ankle_angle.min(), df.ankle_angle.max()
    pad = 0.15 * (hi - lo) + 1e-3
    ins.set_xlim(lo - pad, hi + pad)
    ins.set_ylim(df.radius.min() * 1e3 - 0.5, df.radius.max() * 1e3 + 0.5)
    ins.tick_params(labelsize=6)
    ins.set_title("used range", fontsize=7)
    ax[0, 1].plot(df.t, df.th1, lw=1.0)
    ax[0, 1].set_xlabel("time $t$ [s]")
    ax[0, 1].set_ylabel("leg angle $\\theta_1$ [rad]")
    ax[0, 1].set_title("(b) leg angle", fontsize=10)
    ax[1, 0].plot(df.t, df.th1dot, lw=1.0, color="tab:green")
    ax[1, 0].set_xlabel("time $t$ [s]")
    ax[1, 0].set_ylabel("leg angular velocity $\\dot\\theta_1$ [rad/s]")
    ax[1, 0].set_title("(c) leg angular velocity", fontsize=10)
    phase_portrait(ax[1, 1], df)
    ax[1, 1].set_xlabel("$\\theta_1$ [rad]")
    ax[1, 1].set_ylabel("$\\dot\\theta_1$ [rad/s]")
    ax[1, 1].set_title("(d) phase portrait", fontsize=10)
    for a in ax.flat:
        a.grid(alpha=0.3)
    cls = cls.replace("_", " ")
    where = "Table I" if p.c == c_table else f"Table I but c = {p.c:g} N s/m"
    fig.suptitle(f"Fig. {fig_no}: gait at slope {slope} rad ({where}), {cls}; "
                 f"data after {df.t.min():.0f} s", fontsize=11)
    fig.tight_layout()
    return fig


def fig5(res, cfg):
    """Fig. 5: step period and speed against slope for each r_d and k of ``cfg``
    (a ``PaperConfig``) from the sweep ``res`` (a ``BatchResult`` with a ``class``
    column), failures in a strip below each panel."""
    matplotlib_module()
    from matplotlib.lines import Line2D

    nk = len(cfg.ks)
    heights = [3.0, 0.25 + 0.18 * nk] * len(cfg.rds)
    fig, ax = subplots(2 * len(cfg.rds), 2, figsize=(10.0, sum(heights) + 0.9),
                           sharex=True, gridspec_kw={"height_ratios": heights})
    colors = dict(zip(cfg.ks, ("tab:blue", "tab:orange", "tab:green", "tab:purple")))
    letters = "abcdefghij"
    n = cfg.n_last
    df = res.summary
    fails: set[str] = set()
    for i, rd in enumerate(cfg.rds):
        for j, (field, ylab) in enumerate((("step_period", "step period [s]"),
                                           ("step_speed", "step speed [m/s]"))):
            a, strip = ax[2 * i, j], ax[2 * i + 1, j]
            values = res.field(field)[:, :n]
            for r, k in enumerate(cfg.ks):
                here = ((df.rd == rd) & (df.k == k)).to_numpy()
                sub = df[here]
                kind = np.array([class_kind(c) for c in sub["class"]])
                per, non, bad = sub[kind == "period"], sub[kind == "walking"], sub[kind == "failed"]
                v = values[here]
                a.plot(np.repeat(per.slope.to_numpy(), n), v[kind == "period"].ravel(), ".",
                       ms=2.0, color=colors[k], label=f"k = {k:g} N/m")
                if len(non):
                    a.plot(np.repeat(non.slope.to_numpy(), n), v[kind == "walking"].ravel(),
                           ".", ms=1.0, color=colors[k], alpha=0.25)
                for st in sorted(set(bad["class"])):
                    x = bad.slope[bad["class"] == st]
                    strip.plot(x, np.full(len(x), r), _fail_marker(st), ls="", ms=3.5,
                               color=colors[k])
                    fails.add(st)
            a.set_ylabel(ylab)
            a.set_title(f"({letters[2 * i + j]}) $r_d$ = {rd:g} m", fontsize=10)
            a.grid(alpha=0.3)
            strip.set_ylim(-0.7, nk - 0.3)
            strip.set_yticks(range(nk), [f"k {k:g}" for k in cfg.ks], fontsize=6)
            strip.tick_params(axis="y", length=0)
            strip.set_facecolor("#f6f2f2")
            strip.grid(alpha=0.3, axis="x")
            strip.set_ylabel("failed", fontsize=7)
    for a in ax[-1]:
        a.set_xlabel("slope $\\phi$ [rad]")
    handles, labels = ax[0, 0].get_legend_handles_labels()
    handles.append(Line2D([], [], ls="", marker=".", color="0.4", alpha=0.3))
    labels.append("faint: walking, no period (aperiodic or not converged)")
    for st in sorted(fails):
        handles.append(Line2D([], [], ls="", marker=_fail_marker(st), ms=2.5, color="0.3"))
        labels.append(f"strip: {st.replace('_', ' ')}")
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False,
               markerscale=2)
    fig.suptitle("Fig. 5: step period and step speed against slope (last "
                 f"{n} steps after the transient; every point from the paper's start)",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    return fig


def fig6(df6, df6_low, cfg):
    """The paper's Fig. 6 at Table I's c (left) and at ``c_low`` (right): step period,
    th1dot+ and t1 - t2 of the last steps against slope, failures in a strip below (both
    ``BatchResult`` diagrams with a ``class`` column)."""
    fields = ("step_period", "th1dot_plus", "t1_minus_t2")
    fig, ax = subplots(len(fields) + 1, 2, figsize=(13.0, 10.5), sharex=True,
                           gridspec_kw={"height_ratios": [3, 3, 3, 1.0]})
    for col, (d, c) in enumerate(((df6, cfg.c_table), (df6_low, cfg.c_low))):
        axes = list(ax[:len(fields), col])
        strip = ax[len(fields), col]
        plot_bifurcation(d, "slope", n_last=cfg.n_last, fields=fields, axes=axes, strip=strip)
        if not (d.summary.status != "ok").any():
            strip.set_yticks([])
            strip.text(0.5, 0.5, "no failures", transform=strip.transAxes, ha="center",
                       va="center", fontsize=7)
        axes[2].axhline(0.0, color="k", lw=0.6)
        tag = "Table I" if c == cfg.c_table else "below the period doubling"
        axes[0].set_title(f"({'ab'[col]}) c = {c:g} N s/m ({tag}), $r_d$ = {cfg.fig6_rd} m, "
                          f"k = {cfg.fig6_k:g} N/m, last {cfg.n_last} steps", fontsize=10)
        axes[2].set_title(f"({'ab'[col]}') $t_1 - t_2$: $\\theta_1 = 0$ minus the time of the "
                          "largest radius", fontsize=9)
    fig.suptitle("Fig. 6: bifurcation diagram and phase difference against slope", fontsize=11)
    fig.tight_layout()
    return fig


def fig_lyapunov(res, cfg):
    """(a) the Fig. 6 diagram at c_low over the window, (b) the largest Lyapunov exponent
    with its uncertainty (the columns of ``res``, a ``BatchResult``: ``lyapunov_scan``);
    positive beyond its uncertainty = chaotic."""
    fig, ax = subplots(3, 1, figsize=(7.5, 7.2), sharex=True,
                           gridspec_kw={"height_ratios": [3, 2.4, 0.8]})
    plot_bifurcation(res, "slope", n_last=cfg.n_last, fields=("th1dot_plus",), axes=[ax[0]],
                     strip=ax[2])
    from rimless.hybrid.period import Z_CHAOS

    dfl = res.summary
    ok = dfl[dfl.lyapunov_status == "ok"]
    bar = Z_CHAOS * ok.lyapunov_unc  # the gait classes' chaos rule (judge_chaos)
    chaos = ok.lyapunov - bar > 0
    ax[1].errorbar(ok.slope[~chaos], ok.lyapunov[~chaos], yerr=bar[~chaos],
                   fmt="o", ms=3.5, color="0.45", mfc="none", capsize=2, label="not chaotic")
    ax[1].errorbar(ok.slope[chaos], ok.lyapunov[chaos], yerr=bar[chaos],
                   fmt="o", ms=3.5, color="k", capsize=2,
                   label=f"chaotic: exponent > {Z_CHAOS:g} standard errors above 0")
    ax[1].axhline(0.0, color="k", lw=0.7)
    ax[1].set_ylabel("largest Lyapunov exponent\n[per step]")
    ax[1].legend(fontsize=7, frameon=False)
    ax[1].grid(alpha=0.3)
    lost = dfl[(dfl.status == "ok") & (dfl.lyapunov_status != "ok")]
    if len(lost):  # walked in the brute-force run, fell on the longer Lyapunov run
        ax[1].text(0.01, 0.02, "no exponent (fell during the scan) at slopes "
                   + ", ".join(f"{v:g}" for v in lost.slope), transform=ax[1].transAxes,
                   fontsize=7)
    if not (dfl.status != "ok").any():
        ax[2].set_yticks([])
        ax[2].text(0.5, 0.5, "no failures", transform=ax[2].transAxes, ha="center",
                   va="center", fontsize=7)
    ax[2].set_xlabel("slope $\\phi$ [rad]")
    ax[0].set_title(f"(a) bifurcation diagram, c = {cfg.c_low:g} N s/m, $r_d$ = {cfg.fig6_rd} m, "
                    f"k = {cfg.fig6_k:g} N/m (slope step {cfg.lyap_step:g})", fontsize=9)
    ax[1].set_title(f"(b) largest Lyapunov exponent of the step map ({cfg.lyap_steps} steps "
                    f"after {cfg.lyap_transient}; bars: {Z_CHAOS:g} batch-means standard "
                    "errors)", fontsize=9)
    fig.tight_layout()
    return fig


def fig_branches(branches, title, param):
    """Continuation branches on one axis (overlapping labels merge across branches)."""
    fig, ax = subplots(figsize=(7.5, 4.6))
    plot_branch(list(branches), ax=ax)  # one call: overlapping labels merge across branches
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def fig_feasibility(df6, uni, cfg):
    """(a) the smallest normal force of the bilateral gaits and of the unilateral ones that
    walk; the unilateral runs that lift off (no force to plot) in a strip below, one row per
    start; (b) the friction coefficient the bilateral gaits need."""
    fig, ax = subplots(3, 1, figsize=(7.5, 7.0), sharex=True,
                           gridspec_kw={"height_ratios": [3, 0.7, 3]})
    walk = df6[df6.status == "ok"]
    ax[0].plot(walk.slope, walk.normal_force_min, ".", ms=2.5, label="bilateral (paper)")
    ax[0].axhline(0.0, color="k", lw=0.7)
    starts = (("from the paper's start", "tab:red", "tab:green"),
              ("started on the bilateral gait", "tab:orange", "tab:olive"))
    for row, (d, (lab, c_off, c_ok)) in enumerate(zip(uni, starts)):
        lifted = d[d.status == "lift_off"]
        ax[1].plot(lifted.slope, np.full(len(lifted), row), "|", ms=7, color=c_off)
        ok_uni = d[d.status == "ok"]
        ax[0].plot(ok_uni.slope, ok_uni.normal_force_min, ".", ms=3, color=c_ok,
                   label=f"unilateral, {lab}: walks")
    ax[1].set_ylim(-0.7, 1.7)
    ax[1].set_yticks([0, 1], ["from the start", "on the gait"], fontsize=7)
    ax[1].set_ylabel("lifts off", fontsize=8)
    ax[1].set_facecolor("#f6f2f2")
    ax[1].tick_params(axis="y", length=0)
    ax[0].set_ylabel("min normal force [N]")
    ax[0].legend(fontsize=7, frameon=False)
    ax[0].set_title(f"(a) does the gait need a pulling ground? ($r_d$ = {cfg.fig6_rd} m, "
                    f"k = {cfg.fig6_k:g} N/m; strip: unilateral runs that lift off)",
                    fontsize=10)
    pos = walk[walk.normal_force_min > 0]
    ax[2].semilogy(pos.slope, pos.friction_ratio_max, ".", ms=2.5)
    ax[2].set_ylabel("max $|\\lambda_t / \\lambda_n|$ (where $\\lambda_n > 0$)")
    ax[2].set_xlabel("slope $\\phi$ [rad]")
    ax[2].set_title("(b) friction coefficient the gait needs", fontsize=10)
    for a in ax:
        a.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return fig
