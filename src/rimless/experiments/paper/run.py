"""Reproduce every figure of the paper from the model, plus the analyses beyond it.

``run_paper(out_dir, quick=False)`` regenerates from scratch (nothing is cached between
runs): Figs. 3 and 4 (the gaits at slopes 0.18 and 0.13), Fig. 4 again at the damping
``c_low`` below the period doubling the continuation in c at slope 0.13 finds (derived by
the rule of ``derive_c_low``, never set by hand), Fig. 5 (step period and speed against
slope for three r_d and four k), Fig. 6 (bifurcation diagram and t1 - t2 at r_d = 0.045,
k = 800) at Table I's c = 5 and beside it at ``c_low``, the largest Lyapunov exponent
across the chaotic window at ``c_low``, continuation branches over the Fig. 6 range and in
c at slope 0.13, the physical feasibility of the gaits, a sensitivity table over the open
modelling choices, the rough-terrain section (MFPT and gait sensitivity on segment
terrain, ``terrain.py``), and the claims report (Markdown and self-contained HTML). Every
figure is written as PNG and PDF with its data as CSV beside it. All values come from the
model with the defaults of ``docs/model.md``; nothing is tuned to match the paper.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from rimless.analysis import StepMap, continue_orbit, find_orbit
from rimless.analysis.bifurcation import long_format
from rimless.analysis.confirmed import Lyapunov, simulate, simulate_batch
from rimless.experiments.paper.common import Outputs, batch_classes, gait_label, grid, save_fig
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.progress import bar as tqdm
from rimless.hybrid.progress import ticking
from rimless.models.compliant.kernels import radius
from rimless.models.compliant.params import Params
from rimless.plotting.paper import fig5, fig6, fig_branches, fig_feasibility, fig_gait, fig_lyapunov
from rimless.provenance import provenance

__all__ = ["PaperConfig", "RunOptions", "Outputs", "gait_label", "run_paper", "derive_c_low",
           "C_LOW_FRACTION"]

# The second damping of Figs. 4 and 6, by a rule fixed before its results were computed:
# C_LOW_FRACTION times the first period doubling of the period-1 gait at slope 0.13
# continued in c from Table I's c = 5 (the paper states no damping but Table I's; the
# model has the paper's period-2 gait only below that doubling). 10 % below it: a round
# margin, so that the flip multiplier is past -1 by a clear step and the period-2 orbit
# born there (amplitude ~ sqrt(c_pd - c)) is well above the classifier's tolerance.
# It replaces c = 2.5, which was picked after seeing the model.
C_LOW_FRACTION = 0.9


def derive_c_low(brc, c_table: float) -> tuple[float | None, str]:
    """(c_low, how) from the continuation in c at slope 0.13 (``brc``, from Table I's c):
    ``C_LOW_FRACTION`` times its first (largest-c) period doubling of the period-1 branch
    below ``c_table``; (None, why) where it finds none."""
    pds = sorted((b.value for bb in brc.all_branches() for b in bb.bifurcations
                  if b.type == "period-doubling" and bb.period == 1 and b.value < c_table),
                 reverse=True)
    if not pds:
        return None, "the continuation in c at slope 0.13 finds no period doubling"
    c = round(C_LOW_FRACTION * float(pds[0]), 4)
    return c, (f"{C_LOW_FRACTION:g} x the period doubling of the period-1 gait at slope 0.13 "
               f"continued in c from Table I (c_pd = {pds[0]:.6f} N s/m), rounded to 1e-4")


@dataclass(frozen=True)
class PaperConfig:
    """Settings of the reproduction. ``quick``: slope step 0.01 instead of 0.001 and a
    coarser, shorter Lyapunov scan (for tests; its verdicts come from a coarse grid).

    ``c_low`` [N s/m]: the damping of the second Fig. 4 / Fig. 6; None (the default):
    derived in the run (``derive_c_low``: ``C_LOW_FRACTION`` times the period doubling
    the continuation in c finds at slope 0.13). ``lyap_window`` [rad]: the slopes of the
    Lyapunov panel, every ``lyap_step``; each exponent from ``lyap_steps`` steps after
    ``lyap_transient`` steps with its batch-means standard error (the chaos test of the
    gait classes, ``rimless.analysis.Lyapunov``, with these steps)."""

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
    c_table: float = 5.0
    c_low: float | None = None
    lyap_window: tuple[float, float] = (0.06, 0.10)

    @property
    def slope_step(self) -> float:
        return 0.01 if self.quick else 0.001

    @property
    def lyap_step(self) -> float:
        return 0.005 if self.quick else 0.002

    @property
    def lyap_steps(self) -> int:
        return 300 if self.quick else 1000

    @property
    def lyap_transient(self) -> int:
        return 50 if self.quick else 100

    def slopes(self) -> np.ndarray:
        return grid(self.slope_min, self.slope_max, self.slope_step)

    def lyap_slopes(self) -> np.ndarray:
        return grid(*self.lyap_window, self.lyap_step)


@dataclass(frozen=True)
class RunOptions:
    """The classification and solver options every simulation of the run uses (None: the
    defaults of docs/model.md)."""

    period: PeriodOptions | None = None
    solver: SolverOptions | None = None

    def kw(self) -> dict[str, Any]:
        return {"period": self.period, "solver": self.solver}


def _stage(name: str, progress: bool):
    """A progress bar per stage (tqdm), closed by the caller."""
    return tqdm(total=1, desc=name, disable=not progress, leave=True,
                bar_format="{desc:<34}{bar:20} {elapsed}")


# ---- Figs. 3 and 4 ---------------------------------------------------------------------------
def gait_data(slope: float, cfg: PaperConfig, run: RunOptions = RunOptions(),
              c: float | None = None):
    """The gait at ``slope`` (Table I, or damping ``c``): 30 s with samples every 1 ms,
    kept after the transient; ``step`` numbers the step each sample belongs to."""
    import pandas as pd

    p = Params(slope=slope) if c is None else Params(slope=slope, c=c)
    # the engine named (here and below): the figures must not depend on what is compiled
    res = simulate(p, cfg.t_end, dense=1e-3, engine="fast", **run.kw())
    tr = res.trajectory
    assert tr is not None, "simulate(dense=...) always samples a trajectory"
    keep = tr.t >= (cfg.transient if run.period is None else run.period.transient)
    y = tr.y[keep]
    th = y[:, 2] - y[:, 3] - math.pi / 2
    r = np.array([radius(v, p.r1, p.r2)[0] for v in th])
    df = pd.DataFrame({"t": tr.t[keep], "step": tr.step[keep], "th1": y[:, 2],
                       "th1dot": y[:, 6], "ankle_angle": th, "radius": r})
    return res, df


# ---- Figs. 5 and 6 ---------------------------------------------------------------------------
def _restart_sweep(cfg: PaperConfig, pts, progress: bool, run: RunOptions):
    """Each point of ``pts`` from the paper's initial condition, classified: a "restart"
    sweep (not continued from the previous point's gait), a ``BatchResult`` with the
    columns ``class`` and ``sweep``."""
    res = simulate_batch(pts, cfg.t_end, n_last=cfg.n_last, progress=progress, **run.kw())
    return res.with_columns({"class": batch_classes(res), "sweep": "restart"})


def sweep_data(cfg: PaperConfig, progress: bool, run: RunOptions = RunOptions()):
    """Every (rd, k, slope) of Fig. 5 from the paper's initial condition, on all cores."""
    return _restart_sweep(cfg, [Params(rd=rd, k=k, slope=float(s)) for rd in cfg.rds
                                for k in cfg.ks for s in cfg.slopes()], progress, run)


def diagram_low_c(cfg: PaperConfig, progress: bool, run: RunOptions = RunOptions()):
    """The Fig. 6 diagram (r_d, k of Fig. 6) at the damping ``c_low``."""
    assert cfg.c_low is not None, "run_paper derives c_low first"
    return _restart_sweep(cfg, [Params(rd=cfg.fig6_rd, k=cfg.fig6_k, c=cfg.c_low,
                                       slope=float(s)) for s in cfg.slopes()], progress, run)


def lyapunov_scan(cfg: PaperConfig, progress: bool, run: RunOptions = RunOptions()):
    """The largest Lyapunov exponent of the step map [per step] at each slope of the window
    (Fig. 6 r_d, k at ``c_low``), started on the state the brute-force run settled on.

    The estimator of the gait classes' chaos test (``rimless.analysis.Lyapunov``: QR on
    the exact Jacobians, ``lyap_steps`` steps after ``lyap_transient``); ``lyapunov_unc``
    is its batch-means standard error, and chaotic means above 0 by more than
    ``Z_CHAOS`` of them, as for the classes. A walker that falls during the scan gets the
    failure status and no exponent."""

    assert cfg.c_low is not None, "run_paper derives c_low first"
    pts = [Params(rd=cfg.fig6_rd, k=cfg.fig6_k, c=cfg.c_low, slope=float(s))
           for s in cfg.lyap_slopes()]
    res = _restart_sweep(cfg, pts, progress, run)
    from concurrent.futures import ThreadPoolExecutor

    import numba

    from rimless.models.compliant.model import SPEC

    test = Lyapunov(cfg.lyap_steps, cfg.lyap_transient)
    sections = res.fields_of(("th1_plus", "th1dot_plus", "th2dot_plus"))[:, -1]  # the last

    def one(i: int) -> tuple[float, float, str]:
        row = res.summary.iloc[i]
        if row.status != "ok" or not np.all(np.isfinite(sections[i])):
            return math.nan, math.nan, str(row.status)
        a, se, why = test.exponent(SPEC, pts[i], sections[i])  # one thread per slope
        return a, se, why.split(":", 1)[0] if why else "ok"  # the failure status

    with ThreadPoolExecutor(max_workers=max(1, numba.get_num_threads())) as ex:
        # a bar inside the stage: each slope's exponent takes seconds (the stage minutes)
        out = list(tqdm(ex.map(one, range(len(pts))), total=len(pts), unit="slope",
                        desc="Lyapunov exponents", disable=not progress, leave=False))
    lam, unc, lstat = ([o[j] for o in out] for j in range(3))
    return res.with_columns({"lyapunov": lam, "lyapunov_unc": unc, "lyapunov_status": lstat})


# ---- beyond the paper ------------------------------------------------------------------------
def continuation_slope(cfg: PaperConfig, df6, progress: bool = False):
    """Branches over the Fig. 6 range from the period-1 gait nearest the middle."""
    base = Params(rd=cfg.fig6_rd, k=cfg.fig6_k)
    per1 = df6.summary[df6.summary["class"] == "period-1"]
    mid = 0.5 * (cfg.slope_min + cfg.slope_max)
    start = float(per1.slope.iloc[int(np.argmin(np.abs(per1.slope - mid)))]) if len(per1) \
        else 0.18
    m = StepMap(base.replace(slope=start))
    up = continue_orbit(m, "slope", start, cfg.slope_max, max_points=150, progress=progress)
    down = continue_orbit(m, "slope", start, cfg.slope_min, max_points=150,
                          progress=progress)
    return start, up, down


def branches_frame(branches, param):
    import pandas as pd

    frames = []
    for i, br in enumerate(branches):
        d = br.to_pandas()
        d["run"] = i
        frames.append(d)
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def feasibility(cfg: PaperConfig, df, progress: bool, run: RunOptions = RunOptions()):
    """Minimum normal force and friction demand along the Fig. 6 sweep, and what a
    unilateral contact (no pulling ground) does to the same gaits."""
    base = Params(rd=cfg.fig6_rd, k=cfg.fig6_k)
    pts = [base.replace(slope=float(s), contact="unilateral") for s in cfg.slopes()]
    from_start = simulate_batch(pts, cfg.t_end, n_last=cfg.n_last, progress=progress,
                                **run.kw())
    # the same, started on the converged bilateral gait: can the steady gait do without a
    # pulling ground? (points that did not walk start from the paper's start)
    y0 = []
    sections = df.fields_of(("th1_plus", "th1dot_plus", "th2dot_plus"))[:, -1]  # the last
    for p, row, sec in zip(pts, df.summary.itertuples(), sections):
        if row.status == "ok" and np.all(np.isfinite(sec)):
            y0.append(StepMap(p).full_state(sec))
        else:
            from rimless.models.compliant.model import initial_state
            y0.append(initial_state(p))
    on_gait = simulate_batch(pts, cfg.t_end, n_last=cfg.n_last, y0=np.array(y0),
                             progress=progress, **run.kw())
    return from_start, on_gait


SENSITIVITY: list[tuple[str, dict[str, Any]]] = [
    ("default (paper reading)", {}),
    ("impact_mass = post", {"impact_mass": "post"}),
    ("impact_velocity = rigid", {"impact_velocity": "rigid"}),
    ("post + rigid", {"impact_mass": "post", "impact_velocity": "rigid"}),
    ("wheel_inertia = 0.0125 kg m^2 (0.1 m l^2)", {"wheel_inertia": 0.0125}),
    ("foot_position = 0.5 (mid ankle-centre)", {"foot_position": 0.5}),
    ("foot_position = 0 (foot mass at the ankle)", {"foot_position": 0.0}),
]


def sensitivity(cfg: PaperConfig, run: RunOptions = RunOptions()):
    import pandas as pd

    rows = []
    for slope in cfg.gait_slopes:
        for label, kw in SENSITIVITY:
            r = simulate(Params(slope=slope, **kw), cfg.t_end, engine="fast", **run.kw())
            rows.append({"slope": slope, "variant": label, "status": r.status.value,
                         "class": gait_label(r), "period": r.period, "n_steps": r.steps.n,
                         "th1dot_plus": float(r.steps.th1dot_plus[-1]) if r.steps.n else np.nan,
                         "step_period": r.last_period_mean("step_period"),
                         "step_speed": r.last_period_mean("step_speed"),
                         "normal_force_min":
                             float(r.steps.normal_force_min[-(r.period or 1):].min())
                         if r.steps.n else np.nan})
    return pd.DataFrame(rows)


# ---- the whole run ---------------------------------------------------------------------------
def _section(o: Outputs, make):
    """Run an analysis section that writes its own files into ``o.out`` and returns
    (Markdown, file names): the files join ``o.files``, the Markdown is returned."""
    md, files = make()
    o.files += [f for f in files if f not in o.files]
    return md


def run_paper(out_dir: str | Path = "paper", quick: bool = False, progress: bool = True, *,
              period: PeriodOptions | None = None,
              solver: SolverOptions | None = None) -> Outputs:
    """Regenerate every figure, data file and the claims report into ``out_dir``.

    ``period``/``solver``: the classification and integrator options of every simulation
    of the run (brute-force runs, sweeps, sensitivity; default: docs/model.md). Newton
    shooting, continuation and the Lyapunov scan integrate the step map with their own
    tighter solver (``gait.stepmap.ANALYSIS_SOLVER``)."""
    from rimless.experiments.paper.basins import basins_section
    from rimless.experiments.paper.physical import run_physical
    from rimless.experiments.paper.plane import plane_section
    from rimless.experiments.paper.report import write_report
    from rimless.experiments.paper.terrain import terrain_section

    cfg = PaperConfig(quick=quick)
    run = RunOptions(period=period, solver=solver)
    o = Outputs(Path(out_dir))
    o.out.mkdir(parents=True, exist_ok=True)
    o.numbers["provenance"] = provenance()
    t_all = time.perf_counter()

    def stage(name, fn):
        bar = _stage(name, progress)
        t0 = time.perf_counter()
        with ticking(bar):  # its clock moves while the stage runs
            value = fn()
        o.timings[name] = time.perf_counter() - t0
        bar.update(1)
        bar.close()
        return value

    # first: the continuation in c at slope 0.13, whose period doubling sets c_low
    brc = stage(f"continuation in c at slope {cfg.gait_slopes[1]:g}",
                lambda: continue_orbit(StepMap(Params(slope=cfg.gait_slopes[1])), "c",
                                       cfg.c_table, 1.0, progress=progress))
    c_low_how = "set by the caller"
    if cfg.c_low is None:
        c_low, c_low_how = derive_c_low(brc, cfg.c_table)
        if c_low is None:  # no doubling: the model has no period-2 gait there to show
            c_low, c_low_how = cfg.c_table / 2, f"{c_low_how}: half Table I's c"
        cfg = replace(cfg, c_low=c_low)
    assert cfg.c_low is not None  # set above
    o.numbers["c_low"] = {"value": cfg.c_low, "how": c_low_how}
    gaits = {}
    for slope, no, c in ((cfg.gait_slopes[0], "3", None), (cfg.gait_slopes[1], "4", None),
                         (cfg.gait_slopes[1], "4", cfg.c_low)):
        res, df = stage(f"Fig. {no}: gait at slope {slope}" + (f", c {c:g}" if c else ""),
                        lambda s=slope, c=c: gait_data(s, cfg, run, c))
        stem = gait_stem(no, slope, low=c is not None)
        df.to_csv(o.path(f"{stem}.csv"), index=False)
        save_fig(fig_gait(res, df, slope, no, gait_label(res), cfg.c_table), o, stem)
        gaits[(slope, c or cfg.c_table)] = res
    sweep = stage(f"Fig. 5: {len(cfg.slopes()) * len(cfg.rds) * len(cfg.ks)} simulations",
                  lambda: sweep_data(cfg, progress, run))
    long5 = []
    for (rd, k), grp in sweep.summary.groupby(["rd", "k"], sort=False):
        part = long_format(sweep.select(grp.index.to_numpy()), "slope",
                           ("step_period", "step_speed", "th1dot_plus"))
        part.insert(0, "k", k)
        part.insert(0, "rd", rd)
        long5.append(part)
    import pandas as pd

    pd.concat(long5, ignore_index=True).to_csv(o.path("fig5_slope_sweep.csv"), index=False)
    save_fig(fig5(sweep, cfg), o, "fig5_slope_sweep")
    sw = sweep.summary
    df6 = sweep.select(((sw.rd == cfg.fig6_rd) & (sw.k == cfg.fig6_k)).to_numpy())
    df6_low = stage(f"Fig. 6 at c = {cfg.c_low:g}: {len(cfg.slopes())} simulations",
                    lambda: diagram_low_c(cfg, progress, run))
    fields6 = ("step_period", "th1dot_plus", "t1_minus_t2", "tpe_minus_t2", "t2_boundary")
    parts6 = []
    for d, c in ((df6, cfg.c_table), (df6_low, cfg.c_low)):
        part = long_format(d, "slope", fields6)
        part.insert(0, "c", c)
        parts6.append(part)
    pd.concat(parts6, ignore_index=True).to_csv(o.path("fig6_bifurcation.csv"), index=False)
    save_fig(fig6(df6, df6_low, cfg), o, "fig6_bifurcation")
    dfl = stage(f"Lyapunov exponents at c = {cfg.c_low:g}: {len(cfg.lyap_slopes())} slopes",
                lambda: lyapunov_scan(cfg, progress, run))
    dfl.summary[["slope", "status", "class", "lyapunov", "lyapunov_unc",
                 "lyapunov_status"]].to_csv(
        o.path("fig10_lyapunov.csv"), index=False)
    save_fig(fig_lyapunov(dfl, cfg), o, "fig10_lyapunov")

    start, up, down = stage("continuation over the Fig. 6 range",
                            lambda: continuation_slope(cfg, df6, progress))
    branches_frame([down, up], "slope").to_csv(o.path("fig7_continuation_slope.csv"),
                                               index=False)
    save_fig(fig_branches([down, up], f"continuation in slope from {start:g} "
                           f"($r_d$ = {cfg.fig6_rd} m, k = {cfg.fig6_k:g} N/m, c = 5)",
                           "slope"), o, "fig7_continuation_slope")
    branches_frame([brc], "c").to_csv(o.path("fig8_continuation_c.csv"), index=False)
    save_fig(fig_branches([brc], "continuation in the damping c at slope 0.13 (Table I)", "c"),
              o, "fig8_continuation_c")
    orbits = {}  # Newton from the gaits of Figs. 3 and 4 (the step map's own guess would
    for key, res in gaits.items():  # simulate them again)
        orbits[key] = find_orbit(StepMap(res.params), res.steps.section[-1],
                                 res.period or 1)

    uni = stage("feasibility (unilateral contact)",
                lambda: feasibility(cfg, df6, progress, run))
    feas = df6.summary[["slope", "status", "class", "normal_force_min",
                        "friction_ratio_max"]].copy()
    feas["unilateral_status"] = uni[0].summary.status.to_numpy()
    feas["unilateral_on_gait_status"] = uni[1].summary.status.to_numpy()
    feas.to_csv(o.path("fig9_feasibility.csv"), index=False)
    save_fig(fig_feasibility(df6.summary, tuple(u.summary for u in uni), cfg), o,
             "fig9_feasibility")

    sens = stage("sensitivity to the open choices", lambda: sensitivity(cfg, run))
    sens.to_csv(o.path("table_sensitivity.csv"), index=False)
    sections = o.numbers.setdefault("sections", {})
    sections["physical"] = stage(
        "the physical wheel",
        lambda: run_physical(o, cfg, run, gaits, sweep, progress)["markdown"])
    sections["plane"] = stage("the (slope, c) plane",
                              lambda: _section(o, lambda: plane_section(o.out, quick)))
    sections["basins"] = stage("basins of attraction at slope 0.13, c 2",
                               lambda: _section(o, lambda: basins_section(o.out, quick)))
    sections["terrain"] = stage("rough terrain: MFPT and GSN",
                                lambda: _section(o, lambda: terrain_section(o.out, quick)))

    o.numbers["config"] = {k: v for k, v in asdict(cfg).items()}
    o.numbers["config"].update(c_low_how=c_low_how, slope_step=cfg.slope_step,
                               lyap_step=cfg.lyap_step,
                               lyap_steps=cfg.lyap_steps, lyap_transient=cfg.lyap_transient,
                               period=asdict(period or PeriodOptions()),
                               solver=asdict(solver or SolverOptions()))
    stage("report", lambda: write_report(o, cfg, gaits, orbits, sweep, df6, df6_low, dfl,
                                         (start, up, down), brc, uni, sens))
    o.timings["total"] = time.perf_counter() - t_all
    with open(o.path("run.json"), "w") as fh:
        json.dump({"provenance": o.numbers["provenance"], "config": o.numbers["config"],
                   "files": o.files, "timings": o.timings}, fh, indent=1, default=float)
    return o


def gait_stem(no: str, slope: float, low: bool = False) -> str:
    """File stem of a gait figure: ``fig4_gait_slope013`` (Table I), ``..._lowc`` at the
    derived ``c_low`` (named by its role: its value follows from the model)."""
    stem = f"fig{no}_gait_slope{str(slope).replace('.', '')}"
    return stem + ("_lowc" if low else "")
