"""The report's section "The physical wheel" (issue 11): the paper's gaits with a ground that
cannot pull.

Fig. 3's gait (Table I, slope 0.18) and the Fig. 5 and Fig. 6 sweeps are re-run with the
physical contact (``contact = "flight"``: lift-off into flight, plastic touchdowns, Coulomb
friction of coefficient ``mu``; ``mu = inf`` is the no-slip ground) beside the paper's
bilateral model, from the same initial condition, for the same 30 s. Per point the section
records which gait survives (status, class, period), how much of each step is in the air,
whether heel strikes happen in flight (a bounding gait), whether the contact point slips,
and where the wheel falls. The sweeps use a coarser slope grid than the paper's (the
section says which), so that the section adds about a minute to ``rimless paper``.

Every verdict is computed from the data by the criterion printed beside it. Where the
physical contact is not in this build (no ``contact = "flight"``, or its per-step records
are missing), the section says so and reports nothing else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from rimless.analysis.confirmed import simulate, simulate_batch
from rimless.experiments.paper.common import batch_classes, gait_label, grid, save_fig
from rimless.experiments.paper.report import _md
from rimless.hybrid.params import ParameterError
from rimless.models.compliant.params import Params

__all__ = ["PhysicalConfig", "Verdict", "availability", "step_summary", "run_physical",
           "verdict_survives", "verdict_unchanged", "verdict_bounding", "verdict_slips",
           "verdict_flight", "BILATERAL", "FIGURES"]

BILATERAL = "bilateral (paper)"
# the section's figures (PNG and PDF each), in the order the report shows them
FIGURES = ("physical_gait_slope018", "physical_fig6", "physical_fig5")
# The per-step records of the physical contact the section reads (the contact model's).
FLIGHT_RECORDS = ("flight_time", "touchdowns", "heel_strike_in_flight", "slip_distance")


@dataclass(frozen=True)
class PhysicalConfig:
    """Grids of the section. ``mus``: the friction coefficients of the physical contact
    (``inf``: no slip). The Fig. 5 sweep (every r_d and k of the paper) runs every
    ``fig5_step`` rad, the Fig. 6 line (r_d 0.045, k 800) every ``fig6_step`` rad, both over
    the paper's slope range; ``quick`` (the tests' and ``rimless paper --quick``'s path):
    coarser grids. ``unchanged``: the slopes [rad] where the physical contact must give the
    paper's gait (no flight) to ``section_tol`` (relative, on the post-impact section)."""

    quick: bool = False
    mus: tuple[float, ...] = (0.6, 1.0, math.inf)
    unchanged: tuple[float, float] = (0.09, 0.15)
    section_tol: float = 1e-10
    trailing_contact: bool = True

    def variants(self) -> tuple[tuple[str, dict[str, Any]], ...]:
        """The physical contacts run beside the bilateral model: (label, Params fields) per
        ``mus``, then (``trailing_contact``) flight without slip with the trailing foot as a
        contact (``trailing = "contact"``, double support in flight: ``TRAILING_LABEL``)."""
        out = tuple((variant_label(mu), variant_kw(mu)) for mu in self.mus)
        if self.trailing_contact:
            out += ((TRAILING_LABEL, {"contact": "flight", "trailing": "contact"}),)
        return out

    @property
    def fig5_step(self) -> float:
        return 0.05 if self.quick else 0.01

    @property
    def fig6_step(self) -> float:
        return 0.05 if self.quick else 0.005


# the variant with the trailing foot in contact (the others snap it, as the paper does)
TRAILING_LABEL = "flight, no slip, trailing contact"


def variant_label(mu: float) -> str:
    return "flight, no slip" if math.isinf(mu) else f"flight, mu {mu:g}"


def variant_kw(mu: float) -> dict[str, Any]:
    return {"contact": "flight"} if math.isinf(mu) else {"contact": "flight", "mu": mu}


def availability() -> str | None:
    """Why the physical contact cannot run in this build (None: it can): the parameter
    ``contact = "flight"`` with a finite ``mu`` is refused, or the model lacks one of
    ``FLIGHT_RECORDS`` or does not keep it for a batch's last steps."""
    from rimless.models.compliant.model import SPEC

    try:
        Params(**variant_kw(0.6))
    except (ParameterError, TypeError) as exc:
        return f"this build has no physical contact (Params(contact='flight', mu=0.6): {exc})"
    missing = [r for r in FLIGHT_RECORDS if r not in SPEC.record_names]
    if missing:
        return f"the compliant model records no {', '.join(missing)} per step"
    missing = [r for r in FLIGHT_RECORDS if r not in SPEC.last_fields]
    if missing:
        return f"a batch keeps no {', '.join(missing)} for its last steps"
    return None


# ---- per-point summaries ---------------------------------------------------------------------
def step_summary(step_period, flight_time, in_flight, slip, touchdowns) -> dict[str, np.ndarray]:
    """Per row of (rows x steps) arrays of the last steps (NaN where a run had fewer):
    ``flight_fraction`` = sum(flight_time) / sum(step_period) [-], the share of the time
    in the air; ``bounding_share`` the share of steps whose heel strike happened in flight;
    ``slip_max`` [m] the largest slip distance of a step; ``touchdowns_mean`` per step.
    NaN for a row without a step."""
    T, F = np.asarray(step_period, float), np.asarray(flight_time, float)
    ok = np.isfinite(T)
    n = ok.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):  # rows without a step: NaN
        frac = np.where(ok, F, 0.0).sum(axis=1) / np.where(ok, T, 0.0).sum(axis=1)
        bound = np.where(ok, np.asarray(in_flight, float), 0.0).sum(axis=1) / n
        tdn = np.where(ok, np.asarray(touchdowns, float), 0.0).sum(axis=1) / n
    slip_max = np.where(n > 0, np.where(ok, np.asarray(slip, float), 0.0).max(axis=1), np.nan)
    return {"flight_fraction": frac, "bounding_share": bound, "slip_max": slip_max,
            "touchdowns_mean": tdn}


def regime(status: str, flight_fraction: float, bounding_share: float) -> str:
    """The contact regime of one point: its failure status, ``bounding`` (a heel strike in
    flight among the last steps), ``flight`` (time in the air, every heel strike on the
    ground) or ``ground`` (no flight)."""
    if status != "ok":
        return status
    if bounding_share > 0:
        return "bounding"
    return "flight" if flight_fraction > 0 else "ground"


def summarize_batch(res, n_last: int):
    """A batch result (``BatchResult``) with the section's columns added over its first
    ``n_last`` last steps (``flight_fraction``, ``bounding_share``, ``slip_max``,
    ``touchdowns_mean``, ``regime``, ``slips``)."""
    def f(name: str) -> np.ndarray:
        return res.field(name)[:, :n_last]

    s = step_summary(f("step_period"), f("flight_time"), f("heel_strike_in_flight"),
                     f("slip_distance"), f("touchdowns"))
    st = res.summary.status
    regimes = [regime(a, b, c) for a, b, c in
               zip(st, s["flight_fraction"], s["bounding_share"])]
    return res.with_columns({**s, "regime": regimes,
                             "slips": ((st == "ok") & (s["slip_max"] > 0)).to_numpy()})


def _slowest_multiplier(res) -> float:
    """Largest |Floquet multiplier| of the Newton orbit from the run's last section (the
    step map at the analysis tolerances), NaN when the run has no period or Newton does not
    converge."""
    from rimless.analysis import MapFailure, StepMap, find_orbit

    if not res.ok or not res.period:
        return math.nan
    try:
        orb = find_orbit(StepMap(res.params), res.steps.section[-1], res.period)
    except MapFailure:
        return math.nan
    return float(np.max(np.abs(orb.multipliers))) if orb.converged else math.nan


def gait_summary(res, label: str) -> dict[str, Any]:
    """One row of the gait table from a simulation: over the last max(period, 1) steps (of
    a run that failed, its last step)."""
    st = res.steps
    p = res.period or 1
    row: dict[str, Any] = {"contact": label, "status": res.status.value,
                           "class": gait_label(res), "period": res.period, "n_steps": st.n}
    if st.n == 0:
        return row
    sl = slice(-p, None)
    s = step_summary(st.step_period[None, sl], st.flight_time[None, sl],
                     st.heel_strike_in_flight[None, sl], st.slip_distance[None, sl],
                     st.touchdowns[None, sl])
    row.update({k: float(v[0]) for k, v in s.items()})
    row["friction_work"] = float(np.mean(st.friction_work[sl]))
    row["multiplier_abs"] = _slowest_multiplier(res)
    row.update(th1dot_plus=float(np.mean(st.th1dot_plus[sl])),
               step_period=float(np.mean(st.step_period[sl])),
               step_speed=float(np.mean(st.step_speed[sl])),
               normal_force_min=float(np.min(st.normal_force_min[sl])),
               friction_ratio_max=float(np.max(st.friction_ratio_max[sl])))
    row["regime"] = regime(row["status"], row["flight_fraction"], row["bounding_share"])
    return row


# ---- verdicts --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Verdict:
    """One question about the physical wheel, answered ``yes``/``no`` from the data by
    ``criterion``; ``evidence`` the numbers it rests on."""

    question: str
    contact: str
    answer: str
    criterion: str
    evidence: str


def _yes(b: bool) -> str:
    return "yes" if b else "no"


def verdict_survives(bil: dict, phys: dict) -> Verdict:
    """Fig. 3's gait survives when the physical run walks in the bilateral run's class, that
    class is period-1, and the physical orbit is stable (every |multiplier| < 1)."""
    rho = phys.get("multiplier_abs", math.nan)
    ok = phys["status"] == "ok" and phys["class"] == bil["class"] == "period-1" and rho < 1
    ev = f"bilateral: {bil['class']}; {phys['contact']}: {phys['class']}"
    if phys["status"] == "ok":
        ev += (f", slowest multiplier modulus {phys.get('multiplier_abs', math.nan):.4g}, "
               f"flight fraction {phys['flight_fraction']:.4f}, post-impact th1dot "
               f"{phys['th1dot_plus']:.6f} rad/s, step period {phys['step_period']:.6f} s, "
               f"speed {phys['step_speed']:.6f} m/s")
    return Verdict("Does the period-1 gait of Fig. 3 (Table I, slope 0.18) survive?",
                   phys["contact"], _yes(ok),
                   "yes when the bilateral gait is period-1, the physical run from the same "
                   "start walks period-1 too (status ok) and the Newton orbit from its last "
                   "state has every multiplier modulus below 1", ev)


def verdict_flight(phys: dict) -> Verdict:
    """The Fig. 3 gait leaves the ground when its flight fraction is above 0."""
    f = phys.get("flight_fraction", math.nan)
    return Verdict("Does the physical wheel walk at Fig. 3's slope with time in the air?",
                   phys["contact"],
                   _yes(phys["status"] == "ok" and f > 0),
                   "yes when the physical run walks and the time in flight over its last "
                   "period is above 0", f"flight fraction {f:.4g}, status {phys['status']}")


def _window(res, lo: float, hi: float):
    """The points of ``res`` with slope in [lo, hi], by slope (stable)."""
    x = res.summary.slope.to_numpy()
    idx = np.flatnonzero((x >= lo - 1e-12) & (x <= hi + 1e-12))
    return res.select(idx[np.argsort(x[idx], kind="stable")])


def verdict_unchanged(bil, phys, lo: float, hi: float, n_last: int, tol: float,
                      contact: str) -> Verdict:
    """The physical contact leaves the paper's gaits on [lo, hi] alone: at every slope of
    the window both walk in the same class, the physical one never flies and its post-impact
    sections of the last steps equal the bilateral ones to ``tol`` (relative). ``bil``,
    ``phys``: ``BatchResult`` s with the section's columns (``summarize_batch``)."""
    rb, rf = _window(bil, lo, hi), _window(phys, lo, hi)
    b, f = rb.summary, rf.summary
    names = [c for c in rb.fields if c.endswith("_plus")]
    worst = 0.0
    for nm in names:
        sb, sf = rb.field(nm)[:, :n_last], rf.field(nm)[:, :n_last]
        with np.errstate(invalid="ignore"):
            d = np.abs(sf - sb) / (1 + np.abs(sb))
        worst = max(worst, float(np.nanmax(d)) if np.isfinite(d).any() else math.inf)
    same = list(b["class"]) == list(f["class"]) and len(b) == len(f) > 0
    walks = bool((f.status == "ok").all())
    ground = bool((f.flight_fraction == 0).all())
    slips = bool((f.slip_max > 0).any()) if "slip_max" in f else False
    ok = same and walks and ground and worst <= tol
    slopes = ", ".join(f"{v:g}" for v in f.slope)
    return Verdict(f"Are the gaits at slopes {lo:g}-{hi:g} (Table I) unchanged?", contact,
                   _yes(ok),
                   f"yes when at every slope of the grid in [{lo:g}, {hi:g}] the physical run "
                   "walks in the bilateral run's class, never flies, and its post-impact "
                   f"sections of the last {n_last} steps equal the bilateral ones to "
                   f"{tol:g} (relative)",
                   f"slopes {slopes}; same classes: {_yes(same)}; no flight: {_yes(ground)}; "
                   f"slips: {_yes(slips)}; largest section difference {worst:.2g}")


def _onset(df, sel) -> str:
    x = df.slope[sel]
    return f"from slope {x.min():g} ({int(sel.sum())} of {len(df)} slopes)" if len(x) else \
        f"at none of {len(df)} slopes"


def verdict_bounding(line, contact: str, step: float) -> Verdict:
    """Along the Fig. 6 line the wheel bounds where a walking gait has a heel strike in
    flight among its last steps."""
    sel = (line.status == "ok") & (line.bounding_share > 0)
    return Verdict("Does the wheel switch to a bounding gait (heel strikes in flight) along "
                   "the Fig. 6 line?", contact, _yes(bool(sel.any())),
                   "yes when a walking run has a heel strike in flight among its last steps; "
                   f"the onset is the smallest such slope of the grid (step {step:g} rad)",
                   "bounding " + _onset(line, sel))


def verdict_slips(line, contact: str, step: float) -> Verdict:
    """Along the Fig. 6 line the contact point slips where a walking gait has a step with a
    slip distance above 0 among its last steps."""
    sel = (line.status == "ok") & (line.slip_max > 0)
    fell = line.status != "ok"
    return Verdict("Does the contact point slip along the Fig. 6 line?", contact,
                   _yes(bool(sel.any())),
                   "yes when a walking run has a step with slip distance > 0 among its last "
                   f"steps; the onset is the smallest such slope of the grid (step {step:g} "
                   "rad)", "slips " + _onset(line, sel) + "; falls or fails "
                   + _onset(line, fell))


# ---- the section -----------------------------------------------------------------------------
def _reuse(sweep, pts_kw: list[dict]):
    """The points of the paper's Fig. 5 sweep (a ``BatchResult``) at the given (rd, k,
    slope) in order, or None when one is missing (the sweep ran on another grid)."""
    if sweep is None:
        return None
    s = sweep.summary
    idx = []
    for kw in pts_kw:
        m = np.flatnonzero(np.isclose(s.rd, kw["rd"]) & np.isclose(s.k, kw["k"])
                           & np.isclose(s.slope, kw["slope"], rtol=0, atol=1e-9))
        if m.size == 0:
            return None
        idx.append(int(m[0]))
    return sweep.select(idx)


def _batch(pts_kw, extra, cfg, run, progress):
    res = simulate_batch([Params(**kw, **extra) for kw in pts_kw], cfg.t_end,
                         n_last=cfg.n_last, progress=progress, **run.kw())
    return res.with_columns({"class": batch_classes(res), "sweep": "restart"})


def sweeps(cfg, pcfg: PhysicalConfig, run, sweep=None, progress: bool = False):
    """The Fig. 5 points (every r_d, k) and the Fig. 6 line, per contact: ``{figure:
    {contact: BatchResult}}`` with the section's columns. The bilateral frames are the paper's
    sweep's rows where it has every point, else run here."""
    grids = {"fig5": [dict(rd=rd, k=k, slope=float(s)) for rd in cfg.rds for k in cfg.ks
                      for s in grid(cfg.slope_min, cfg.slope_max, pcfg.fig5_step)],
             "fig6": [dict(rd=cfg.fig6_rd, k=cfg.fig6_k, slope=float(s))
                      for s in grid(cfg.slope_min, cfg.slope_max, pcfg.fig6_step)]}
    out: dict[str, dict[str, Any]] = {}
    for fig, pts in grids.items():
        bil = _reuse(sweep, pts)
        if bil is None:
            bil = _batch(pts, {}, cfg, run, progress)
        out[fig] = {BILATERAL: summarize_batch(bil, cfg.n_last)}
        for label, kw in pcfg.variants():
            res = _batch(pts, kw, cfg, run, progress)
            out[fig][label] = summarize_batch(res, cfg.n_last)
    return out


TABLE_COLUMNS = ("figure", "contact", "rd", "k", "slope", "status", "class", "period",
                 "regime", "flight_fraction", "bounding_share", "slips", "slip_max",
                 "touchdowns_mean", "step_period_mean", "step_speed_mean", "normal_force_min",
                 "friction_ratio_max")


def table(data) -> Any:
    """The long table: one row per (figure, contact, r_d, k, slope), ``TABLE_COLUMNS``."""
    import pandas as pd

    parts = []
    for fig, per in data.items():
        for contact, res in per.items():
            d = res.summary.copy()
            d["figure"], d["contact"] = fig, contact
            parts.append(d[list(TABLE_COLUMNS)])
    return pd.concat(parts, ignore_index=True)


def counts(data) -> list[list[Any]]:
    """Per figure and contact: points, walking, same class as bilateral, in flight,
    bounding, slipping, fallen or failed (and the failure statuses)."""
    rows = []
    for fig, per in data.items():
        bil = per[BILATERAL].summary
        for contact, res in per.items():
            df = res.summary
            walk = df.status == "ok"
            same = (df["class"].to_numpy() == bil["class"].to_numpy()) & walk
            fails = df.status[~walk].value_counts()
            rows.append([fig, contact, len(df), int(walk.sum()), int(same.sum()),
                         int((df.regime == "flight").sum()), int((df.regime == "bounding").sum()),
                         int(df.slips.sum()), int((~walk).sum()),
                         ", ".join(f"{k} {v}" for k, v in fails.items()) or "-"])
    return rows


COUNT_HEADER = ["sweep", "contact", "points", "walk", "same class as bilateral",
                "flight (heel strikes on the ground)", "bounding", "slip", "fall or fail",
                "failure statuses"]


def _gait_run(slope: float, kw: dict, cfg, run):
    return simulate(Params(slope=slope, **kw), cfg.t_end, dense=1e-3, engine="fast",
                    **run.kw())


def run_physical(o, cfg, run, gaits: dict | None = None, sweep=None, progress: bool = False,
                 pcfg: PhysicalConfig | None = None) -> dict[str, Any]:
    """Run the section into ``o`` (the paper's ``Outputs``): figures, ``physical_table.csv``,
    ``physical_gait_slope018.csv``, ``physical.md``, ``physical.json``; its report blocks in
    ``o.numbers["physical"]["blocks"]``, the same as Markdown in ``["markdown"]`` (what
    ``run_paper`` files under ``o.numbers["sections"]``). ``cfg``/``run``: the paper's
    config and run options; ``gaits``/``sweep``: the paper's Fig. 3 gait and Fig. 5 sweep,
    reused for the bilateral side where given. Returns the section's numbers."""
    pcfg = pcfg or PhysicalConfig(quick=cfg.quick)
    why = availability()
    slope = cfg.gait_slopes[0]
    head = ("h2", "The physical wheel: flight, touchdowns and friction")
    if why is not None:
        blocks = [head, ("p", "The physical-contact runs are unavailable: " + why
                         + ". Nothing of this section was computed.")]
        result: dict[str, Any] = {"available": False, "reason": why, "blocks": blocks}
        _finish(o, result)
        return result
    import pandas as pd

    from rimless.plotting.physical import fig_physical_fig5, fig_physical_fig6, fig_physical_gait

    bil_res = (gaits or {}).get((slope, cfg.c_table))
    if bil_res is None or bil_res.trajectory is None:
        bil_res = _gait_run(slope, {}, cfg, run)
    res = {BILATERAL: bil_res}
    for label, kw in pcfg.variants():
        res[label] = _gait_run(slope, kw, cfg, run)
    rows = [gait_summary(r, lab) for lab, r in res.items()]
    gtab = pd.DataFrame(rows)
    gtab.to_csv(o.path("physical_gait_slope018.csv"), index=False)
    save_fig(fig_physical_gait(res, slope), o, "physical_gait_slope018")

    data = sweeps(cfg, pcfg, run, sweep, progress)
    tab = table(data)
    tab.to_csv(o.path("physical_table.csv"), index=False)
    save_fig(fig_physical_fig6(data["fig6"], cfg), o, "physical_fig6")
    save_fig(fig_physical_fig5(data["fig5"], cfg), o, "physical_fig5")

    bil_row = rows[0]
    fig5 = data["fig5"]
    table1 = {c: d.select(np.isclose(d.summary.rd, 0.045) & np.isclose(d.summary.k, 500.0))
              for c, d in fig5.items()}
    verdicts: list[Verdict] = []
    for row in rows[1:]:
        c = row["contact"]
        verdicts += [verdict_survives(bil_row, row), verdict_flight(row)]
        if c != TRAILING_LABEL:
            # (the trailing contact changes the gait where the ground pushes too, docs/
            # model.md: the question "flight changes nothing there" is not its own)
            verdicts.append(verdict_unchanged(table1[BILATERAL], table1[c], *pcfg.unchanged,
                                              cfg.n_last, pcfg.section_tol, c))
        verdicts += [verdict_bounding(data["fig6"][c].summary, c, pcfg.fig6_step),
                     verdict_slips(data["fig6"][c].summary, c, pcfg.fig6_step)]
    blocks = section_blocks(cfg, pcfg, gtab, verdicts, counts(data))
    result = {"available": True, "blocks": blocks, "verdicts": [v.__dict__ for v in verdicts],
              "gaits": rows}
    _finish(o, result)
    return result


def _finish(o, result) -> None:
    """Write physical.md (the section alone) and physical.json (its verdicts and gait rows)
    and hand the blocks to the report."""
    import json

    result["markdown"] = _md(result["blocks"])
    o.path("physical.md").write_text(result["markdown"])
    with open(o.path("physical.json"), "w") as fh:
        json.dump({k: v for k, v in result.items() if k not in ("blocks", "markdown")}, fh,
                  indent=1, default=float)
    o.numbers["physical"] = result


def _f(v, fmt: str = ".4g") -> str:
    return "-" if v is None or (isinstance(v, float) and not np.isfinite(v)) else format(v, fmt)


def section_blocks(cfg, pcfg, gtab, verdicts, count_rows) -> list:
    """The section as report blocks (``report._md``/``_html`` render them)."""
    n_yes = sum(v.answer == "yes" for v in verdicts)
    mus = ", ".join("inf (no slip)" if math.isinf(m) else f"{m:g}" for m in pcfg.mus)
    return [
        ("h2", "The physical wheel: flight, touchdowns and friction"),
        ("p", "The paper's ground holds the foot and may pull on it. Here the same wheel runs "
              "on a ground that only pushes (`--contact flight`): the foot lifts off where "
              "the normal force would turn negative, touches down plastically, and slides "
              f"where the friction demand exceeds mu (mu = {mus}), beside the paper's bilateral "
              "model"
              + (" (and, without slip, with the trailing foot as a contact instead of the "
                 "paper's snap: `--trailing contact`, double support in flight too, "
                 f"'{TRAILING_LABEL}')" if pcfg.trailing_contact else "")
              + ", from the paper's start, for "
              f"{cfg.t_end:g} s, the last {cfg.n_last} steps kept. Grids: the Fig. 5 sweep "
              f"every {pcfg.fig5_step:g} rad and the Fig. 6 line every {pcfg.fig6_step:g} "
              f"rad over [{cfg.slope_min:g}, {cfg.slope_max:g}] (the paper's sweeps: every "
              "0.001 rad), to keep the section's run time modest. Flight fraction = time in "
              "flight / step period over the last steps; bounding = a heel strike in "
              "flight; slip = a step with slip distance > 0. Where Painleve's paradox "
              "leaves a slide undetermined the foot lifts off if its free motion lifts it "
              "(the penalty-contact check converges to that); a run that ends `painleve` "
              "is the inconsistent case, which needs a tangential impact this model does "
              "not have (counted under the failure statuses). Table: physical_table.csv "
              "(one row per sweep, contact and point)."),
        ("p", f"{n_yes} of {len(verdicts)} questions answered yes; each answer follows from "
              "the criterion beside it."),
        ("table", ["question", "contact", "answer", "criterion", "evidence"],
         [[v.question, v.contact, v.answer, v.criterion, v.evidence] for v in verdicts]),
        ("table", ["contact", "status", "class", "th1dot+ [rad/s]", "step period [s]",
                   "speed [m/s]", "flight fraction", "touchdowns / step", "bounding share",
                   "max slip [m]", "friction work [J]", "min normal force [N]",
                   "max friction demand", "slowest multiplier modulus"],
         [[r.contact, r.status, r.cls, _f(r.th1dot_plus, ".6f"), _f(r.step_period, ".6f"),
           _f(r.step_speed, ".6f"), _f(r.flight_fraction), _f(r.touchdowns_mean),
           _f(r.bounding_share), _f(r.slip_max), _f(r.friction_work),
           _f(r.normal_force_min), _f(r.friction_ratio_max), _f(r.multiplier_abs)]
          for r in gtab.rename(columns={"class": "cls"}).reindex(
              columns=["contact", "status", "cls", "th1dot_plus", "step_period", "step_speed",
                       "flight_fraction", "touchdowns_mean", "bounding_share", "slip_max",
                       "friction_work", "normal_force_min", "friction_ratio_max",
                       "multiplier_abs"]
          ).itertuples()]),
        ("table", COUNT_HEADER, count_rows),
        ("img", "physical_gait_slope018.png", "The physical wheel: Fig. 3's gait (slope 0.18, "
                "Table I) per contact; flight shaded."),
        ("img", "physical_fig6.png", "The physical wheel: the Fig. 6 line (r_d 0.045, k 800) "
                "per contact: post-impact rate, flight fraction, regime."),
        ("img", "physical_fig5.png", "The physical wheel: the Fig. 5 sweep's contact regimes "
                "per r_d, k and slope."),
    ]
