"""Reproduce every figure of the paper from the model, plus the analyses beyond it.

``run_paper(out_dir, quick=False)`` regenerates from scratch (nothing is cached between
runs): Figs. 3 and 4 (the gaits at slopes 0.18 and 0.13), Fig. 5 (step period and speed
against slope for three r_d and four k), Fig. 6 (bifurcation diagram and t1 - t2 at
r_d = 0.045, k = 800), continuation branches over the Fig. 6 range and in c at slope
0.13, the physical feasibility of the gaits, a sensitivity table over the open modelling
choices, and the claims report (Markdown and self-contained HTML). Every figure is written
as PNG and PDF with its data as CSV beside it. All values come from the model with the
defaults of ``docs/model.md``; nothing is tuned to match the paper.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..gait import CompliantStepMap, bifurcation_diagram, continue_orbit, find_orbit
from ..gait.bifurcation import long_format
from ..model.compliant import CompliantWheel
from ..params import Params
from ..sim.api import simulate
from ..sim.batch import simulate_batch

__all__ = ["PaperConfig", "run_paper"]


@dataclass(frozen=True)
class PaperConfig:
    """Settings of the reproduction. ``quick``: slope step 0.01 instead of 0.001."""

    quick: bool = False
    slope_min: float = 0.05
    slope_max: float = 0.35
    rds: tuple[float, ...] = (0.025, 0.035, 0.045)
    ks: tuple[float, ...] = (300.0, 500.0, 800.0, 1200.0)
    fig6_rd: float = 0.045
    fig6_k: float = 800.0
    t_end: float = 30.0
    transient: float = 20.0
    n_last: int = 16
    gait_slopes: tuple[float, float] = (0.18, 0.13)

    @property
    def slope_step(self) -> float:
        return 0.01 if self.quick else 0.001

    def slopes(self) -> np.ndarray:
        n = int(round((self.slope_max - self.slope_min) / self.slope_step)) + 1
        return np.round(np.linspace(self.slope_min, self.slope_max, n), 6)


@dataclass
class Outputs:
    out: Path
    files: list[str] = field(default_factory=list)
    numbers: dict[str, Any] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)

    def path(self, name: str) -> Path:
        self.files.append(name)
        return self.out / name


def _stage(name: str, progress: bool):
    """A progress bar per stage (tqdm), closed by the caller."""
    from tqdm.auto import tqdm

    return tqdm(total=1, desc=name, disable=not progress, leave=True,
                bar_format="{desc:<34}{bar:20} {elapsed}")


def _save_fig(fig, o: Outputs, stem: str) -> None:
    from ..plots import save

    save(fig, o.path(f"{stem}.png"), dpi=200)
    save(fig, o.path(f"{stem}.pdf"))
    import matplotlib.pyplot as plt

    plt.close(fig)


# ---- Figs. 3 and 4 ---------------------------------------------------------------------------
def gait_data(slope: float, cfg: PaperConfig):
    """The gait at ``slope`` (Table I): 30 s with samples every 1 ms, kept after 20 s."""
    import pandas as pd

    p = Params(slope=slope)
    res = simulate(p, cfg.t_end, dense=1e-3)
    tr = res.trajectory
    keep = tr.t >= cfg.transient
    y = tr.y[keep]
    th = y[:, 2] - y[:, 3] - math.pi / 2
    model = CompliantWheel(p)
    r = np.array([model.ankle(v)[2] for v in y])
    df = pd.DataFrame({"t": tr.t[keep], "th1": y[:, 2], "th1dot": y[:, 6],
                       "ankle_angle": th, "radius": r})
    return res, df


def fig_gait(res, df, slope: float, fig_no: int):
    from ..plots import _plt

    plt = _plt()
    p = res.params
    fig, ax = plt.subplots(2, 2, figsize=(9.0, 6.6))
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
    ax[1, 1].plot(df.th1, df.th1dot, lw=0.8, color="tab:purple")
    ax[1, 1].set_xlabel("$\\theta_1$ [rad]")
    ax[1, 1].set_ylabel("$\\dot\\theta_1$ [rad/s]")
    ax[1, 1].set_title("(d) phase portrait", fontsize=10)
    for a in ax.flat:
        a.grid(alpha=0.3)
    per = f"period-{res.period}" if res.period else "no period detected"
    fig.suptitle(f"Fig. {fig_no}: gait at slope {slope} rad (Table I), {per}; "
                 f"data after {20:g} s", fontsize=11)
    fig.tight_layout()
    return fig


# ---- Figs. 5 and 6 ---------------------------------------------------------------------------
def sweep_data(cfg: PaperConfig, progress: bool):
    """Every (rd, k, slope) of Fig. 5 from the paper's initial condition, on all cores."""
    import pandas as pd

    pts = [Params(rd=rd, k=k, slope=float(s)) for rd in cfg.rds for k in cfg.ks
           for s in cfg.slopes()]
    df = simulate_batch(pts, cfg.t_end, n_last=cfg.n_last, progress=progress)
    from ..gait.bifurcation import classify

    df["class"] = [classify(s, p) for s, p in zip(df.status, df.period)]
    df["sweep"] = "restart"
    return df


def fig5(df, cfg: PaperConfig):
    from ..plots import _plt

    plt = _plt()
    fig, ax = plt.subplots(len(cfg.rds), 2, figsize=(10.0, 3.0 * len(cfg.rds) + 0.6),
                           sharex=True)
    colors = dict(zip(cfg.ks, ("tab:blue", "tab:orange", "tab:green", "tab:red")))
    letters = "abcdefghij"
    n = cfg.n_last
    for i, rd in enumerate(cfg.rds):
        for j, (field, ylab) in enumerate((("step_period", "step period [s]"),
                                           ("step_speed", "step speed [m/s]"))):
            a = ax[i, j]
            for k in cfg.ks:
                sub = df[(df.rd == rd) & (df.k == k)]
                per = sub[sub["class"].str.startswith("period-")]
                non = sub[sub["class"] == "none"]
                cols = [f"{field}_{q}" for q in range(n)]
                x = np.repeat(per.slope.to_numpy(), n)
                a.plot(x, per[cols].to_numpy().ravel(), ".", ms=2.0, color=colors[k],
                       label=f"k = {k:g} N/m")
                if len(non):
                    a.plot(np.repeat(non.slope.to_numpy(), n), non[cols].to_numpy().ravel(),
                           ".", ms=1.0, color=colors[k], alpha=0.25)
            a.set_ylabel(ylab)
            a.set_title(f"({letters[2 * i + j]}) $r_d$ = {rd:g} m", fontsize=10)
            a.grid(alpha=0.3)
    # failures: crosses on the bottom edge of each panel, after the limits are known
    for i, rd in enumerate(cfg.rds):
        for j in range(2):
            a = ax[i, j]
            y0 = a.get_ylim()[0]
            for k in cfg.ks:
                sub = df[(df.rd == rd) & (df.k == k)]
                bad = sub[~sub["class"].str.startswith("period-") & (sub["class"] != "none")]
                if len(bad):
                    a.plot(bad.slope, np.full(len(bad), y0), "x", ms=3, color=colors[k],
                           clip_on=False)
    for a in ax[-1]:
        a.set_xlabel("slope $\\phi$ [rad]")
    handles, labels = ax[0, 0].get_legend_handles_labels()
    from matplotlib.lines import Line2D

    handles += [Line2D([], [], ls="", marker=".", color="0.4", alpha=0.3),
                Line2D([], [], ls="", marker="x", color="0.4")]
    labels += ["faint: no period <= 8 (aperiodic)", "x: fell or failed (status)"]
    fig.legend(handles, labels, loc="lower center", ncol=6, fontsize=8, frameon=False,
               markerscale=2)
    fig.suptitle("Fig. 5: step period and step speed against slope (last "
                 f"{n} steps after the transient; every point from the paper's start)",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    return fig


def fig6(df6, cfg: PaperConfig):
    from ..plots import plot_bifurcation

    fig, ax = plot_bifurcation(df6, "slope", n_last=cfg.n_last, figsize=(8.0, 9.0),
                               fields=("step_period", "th1dot_plus", "t1_minus_t2"))
    ax[2].axhline(0.0, color="k", lw=0.6)
    ax[0].set_title(f"(a) bifurcation diagram, $r_d$ = {cfg.fig6_rd} m, k = {cfg.fig6_k:g} N/m "
                    f"(last {cfg.n_last} steps)", fontsize=10)
    ax[2].set_title("(b) $t_1 - t_2$: $\\theta_1 = 0$ minus the time of the largest radius",
                    fontsize=10)
    fig.suptitle("Fig. 6: bifurcation diagram and phase difference against slope", fontsize=11)
    fig.tight_layout()
    return fig


# ---- beyond the paper ------------------------------------------------------------------------
def continuation_slope(cfg: PaperConfig, df6):
    """Branches over the Fig. 6 range from the period-1 gait nearest the middle."""
    base = Params(rd=cfg.fig6_rd, k=cfg.fig6_k)
    per1 = df6[df6["class"] == "period-1"]
    mid = 0.5 * (cfg.slope_min + cfg.slope_max)
    start = float(per1.slope.iloc[int(np.argmin(np.abs(per1.slope - mid)))]) if len(per1) \
        else 0.18
    m = CompliantStepMap(base.replace(slope=start))
    up = continue_orbit(m, "slope", start, cfg.slope_max, max_points=150)
    down = continue_orbit(m, "slope", start, cfg.slope_min, max_points=150)
    return start, up, down


def fig_branches(branches, title, param):
    from ..plots import _plt, plot_branch

    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    for br in branches:
        plot_branch(br, ax=ax)
    # one legend entry per label
    h, l = ax.get_legend_handles_labels()
    seen = {}
    for hh, ll in zip(h, l):
        seen.setdefault(ll, hh)
    ax.legend(seen.values(), seen.keys(), fontsize=7, frameon=False)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def branches_frame(branches, param):
    import pandas as pd

    frames = []
    for i, br in enumerate(branches):
        d = br.to_pandas()
        d["run"] = i
        frames.append(d)
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def feasibility(cfg: PaperConfig, df, progress: bool):
    """Minimum normal force and friction demand along the Fig. 6 sweep, and what a
    unilateral contact (no pulling ground) does to the same gaits."""
    base = Params(rd=cfg.fig6_rd, k=cfg.fig6_k)
    pts = [base.replace(slope=float(s), contact="unilateral") for s in cfg.slopes()]
    from_start = simulate_batch(pts, cfg.t_end, n_last=cfg.n_last, progress=progress)
    # the same, started on the converged bilateral gait: can the steady gait do without a
    # pulling ground? (points that did not walk start from the paper's start)
    n = cfg.n_last - 1
    y0 = []
    for p, row in zip(pts, df.itertuples()):
        sec = np.array([getattr(row, f"th1_plus_{n}"), getattr(row, f"th1dot_plus_{n}"),
                        getattr(row, f"th2dot_plus_{n}")])
        if row.status == "ok" and np.all(np.isfinite(sec)):
            y0.append(CompliantStepMap(p).full_state(sec))
        else:
            from ..model.compliant import initial_state
            y0.append(initial_state(p))
    on_gait = simulate_batch(pts, cfg.t_end, n_last=cfg.n_last, y0=np.array(y0),
                             progress=progress)
    return from_start, on_gait


def fig_feasibility(df6, uni, cfg: PaperConfig):
    from ..plots import _plt

    plt = _plt()
    fig, ax = plt.subplots(2, 1, figsize=(7.5, 6.0), sharex=True)
    walk = df6[df6.status == "ok"]
    ax[0].plot(walk.slope, walk.normal_force_min, ".", ms=2.5, label="bilateral (paper)")
    ax[0].axhline(0.0, color="k", lw=0.7)
    from_start, on_gait = uni
    for d, y, lab in ((from_start, 1.5, "from the paper's start"),
                      (on_gait, -1.5, "started on the bilateral gait")):
        lifted = d[d.status == "lift_off"]
        ax[0].plot(lifted.slope, np.full(len(lifted), y), "|", ms=7,
                   color="tab:red" if y > 0 else "tab:orange",
                   label=f"unilateral, {lab}: lifts off")
        ok_uni = d[d.status == "ok"]
        ax[0].plot(ok_uni.slope, ok_uni.normal_force_min, ".", ms=3,
                   color="tab:green" if y > 0 else "tab:olive",
                   label=f"unilateral, {lab}: walks")
    ax[0].set_ylabel("min normal force [N]")
    ax[0].legend(fontsize=7, frameon=False)
    ax[0].set_title(f"(a) does the gait need a pulling ground? ($r_d$ = {cfg.fig6_rd} m, "
                    f"k = {cfg.fig6_k:g} N/m)", fontsize=10)
    pos = walk[walk.normal_force_min > 0]
    ax[1].semilogy(pos.slope, pos.friction_ratio_max, ".", ms=2.5)
    ax[1].set_ylabel("max $|\\lambda_t / \\lambda_n|$ (where $\\lambda_n > 0$)")
    ax[1].set_xlabel("slope $\\phi$ [rad]")
    ax[1].set_title("(b) friction coefficient the gait needs", fontsize=10)
    for a in ax:
        a.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return fig


SENSITIVITY = [
    ("default (paper reading)", {}),
    ("impact_mass = post", {"impact_mass": "post"}),
    ("impact_velocity = rigid", {"impact_velocity": "rigid"}),
    ("post + rigid", {"impact_mass": "post", "impact_velocity": "rigid"}),
    ("wheel_inertia = 0.0125 kg m^2 (0.1 m l^2)", {"wheel_inertia": 0.0125}),
    ("foot_position = 0.5 (mid ankle-centre)", {"foot_position": 0.5}),
    ("foot_position = 0 (foot mass at the ankle)", {"foot_position": 0.0}),
]


def sensitivity(cfg: PaperConfig):
    import pandas as pd

    rows = []
    for slope in cfg.gait_slopes:
        for label, kw in SENSITIVITY:
            r = simulate(Params(slope=slope, **kw), cfg.t_end)
            rows.append({"slope": slope, "variant": label, "status": r.status.value,
                         "period": r.period,
                         "th1dot_plus": float(r.steps.th1dot_plus[-1]) if r.steps.n else np.nan,
                         "step_period": r.last_period_mean("step_period"),
                         "step_speed": r.last_period_mean("step_speed"),
                         "normal_force_min": float(r.steps.normal_force_min[-(r.period or 1):].min())
                         if r.steps.n else np.nan})
    return pd.DataFrame(rows)


# ---- the whole run ---------------------------------------------------------------------------
def run_paper(out_dir: str | Path = "paper", quick: bool = False, progress: bool = True,
              log: Callable[[str], None] | None = None) -> Outputs:
    """Regenerate every figure, data file and the claims report into ``out_dir``."""
    from .report import write_report

    cfg = PaperConfig(quick=quick)
    o = Outputs(Path(out_dir))
    o.out.mkdir(parents=True, exist_ok=True)
    t_all = time.perf_counter()

    def stage(name, fn):
        bar = _stage(name, progress)
        t0 = time.perf_counter()
        value = fn()
        o.timings[name] = time.perf_counter() - t0
        bar.update(1)
        bar.close()
        return value

    gaits = {}
    for slope, no in zip(cfg.gait_slopes, (3, 4)):
        res, df = stage(f"Fig. {no}: gait at slope {slope}", lambda s=slope: gait_data(s, cfg))
        stem = f"fig{no}_gait_slope{str(slope).replace('.', '')}"
        df.to_csv(o.path(f"{stem}.csv"), index=False)
        _save_fig(fig_gait(res, df, slope, no), o, stem)
        gaits[slope] = res
    sweep = stage(f"Fig. 5: {len(cfg.slopes()) * len(cfg.rds) * len(cfg.ks)} simulations",
                  lambda: sweep_data(cfg, progress))
    long5 = []
    for (rd, k), grp in sweep.groupby(["rd", "k"], sort=False):
        part = long_format(grp, "slope", ("step_period", "step_speed", "th1dot_plus"))
        part.insert(0, "k", k)
        part.insert(0, "rd", rd)
        long5.append(part)
    import pandas as pd

    pd.concat(long5, ignore_index=True).to_csv(o.path("fig5_slope_sweep.csv"), index=False)
    _save_fig(fig5(sweep, cfg), o, "fig5_slope_sweep")
    df6 = sweep[(sweep.rd == cfg.fig6_rd) & (sweep.k == cfg.fig6_k)].reset_index(drop=True)
    long_format(df6, "slope", ("step_period", "th1dot_plus", "t1_minus_t2", "tpe_minus_t2",
                               "t2_boundary")).to_csv(o.path("fig6_bifurcation.csv"),
                                                      index=False)
    _save_fig(fig6(df6, cfg), o, "fig6_bifurcation")

    start, up, down = stage("continuation over the Fig. 6 range",
                            lambda: continuation_slope(cfg, df6))
    branches_frame([down, up], "slope").to_csv(o.path("fig7_continuation_slope.csv"),
                                               index=False)
    _save_fig(fig_branches([down, up], f"continuation in slope from {start:g} "
                           f"($r_d$ = {cfg.fig6_rd} m, k = {cfg.fig6_k:g} N/m, c = 5)",
                           "slope"), o, "fig7_continuation_slope")
    brc = stage("continuation in c at slope 0.13",
                lambda: continue_orbit(CompliantStepMap(Params(slope=0.13)), "c", 5.0, 1.0))
    branches_frame([brc], "c").to_csv(o.path("fig8_continuation_c.csv"), index=False)
    _save_fig(fig_branches([brc], "continuation in the damping c at slope 0.13 (Table I)", "c"),
              o, "fig8_continuation_c")
    orbits = {}  # Newton from the gaits of Figs. 3 and 4 (the step map's own guess would
    for slope, res in gaits.items():  # simulate them again)
        orbits[slope] = find_orbit(CompliantStepMap(res.params), res.steps.section[-1],
                                   res.period or 1)

    uni = stage("feasibility (unilateral contact)", lambda: feasibility(cfg, df6, progress))
    feas = df6[["slope", "status", "class", "normal_force_min", "friction_ratio_max"]].copy()
    feas["unilateral_status"] = uni[0].status.to_numpy()
    feas["unilateral_on_gait_status"] = uni[1].status.to_numpy()
    feas.to_csv(o.path("fig9_feasibility.csv"), index=False)
    _save_fig(fig_feasibility(df6, uni, cfg), o, "fig9_feasibility")

    sens = stage("sensitivity to the open choices", lambda: sensitivity(cfg))
    sens.to_csv(o.path("table_sensitivity.csv"), index=False)

    o.numbers["config"] = {k: v for k, v in asdict(cfg).items()}
    o.numbers["config"]["slope_step"] = cfg.slope_step
    stage("report", lambda: write_report(o, cfg, gaits, orbits, sweep, df6, (start, up, down),
                                         brc, uni, sens))
    o.timings["total"] = time.perf_counter() - t_all
    with open(o.path("run.json"), "w") as fh:
        json.dump({"files": o.files, "timings": o.timings}, fh, indent=1)
    return o
