"""``rimless simulate``: one run from the model's start, summarised or as JSON."""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import click

from rimless.cli._common import (
    PLOT_SUFFIXES,
    OutputPath,
    analysis_from,
    analysis_options,
    force_option,
    jsonable,
    section_keys,
    start_from,
    start_option,
)
from rimless.cli._models import ModelDefault, model_command, params_from, spec_value
from rimless.hybrid.params import ParameterError


def _gait_dict(g) -> dict[str, Any] | None:
    """A GaitClass as JSON (the multiplier as [re, im])."""
    if g is None:
        return None
    d = dataclasses.asdict(g)
    d["multiplier"] = None if g.multiplier is None else [g.multiplier.real, g.multiplier.imag]
    return d


def result_to_dict(res, section_names) -> dict[str, Any]:
    """The JSON form of a simulation result (NaN becomes null), with its feasibility verdict
    (null for a model without checks or a run without a step). Each step carries ``t``,
    the post-impact section as ``<coordinate>_plus`` (``section_names``: the model's
    coordinates) and every per-step record of the result (the states y_minus, y_plus
    left out)."""
    s = res.steps
    cols = {"t": s.t}
    cols.update({k: s.section[:, j] for j, k in enumerate(section_keys(section_names))})
    cols.update({k: v for k, v in s.items() if k not in cols and v.ndim == 1})
    steps = [{k: v[i] for k, v in cols.items()} for i in range(s.n)]
    return jsonable({
        "status": res.status.value, "reason": res.reason, "period": res.period,
        "period_reason": res.period_reason, "engine": res.engine, "t_final": res.t_final,
        "gait": _gait_dict(res.gait),
        "feasibility": None if res.feasibility is None else res.feasibility.to_dict(),
        "params": res.params.to_dict(), "solver": dataclasses.asdict(res.solver), "steps": steps,
    })


def _summary(res, spec) -> str:
    """The status, the gait, the last period's means (the contact's radius range and
    normal force where the model records them) and the last post-impact sections, times
    and speeds in the model's units."""
    section_names = spec.section_names
    t_unit, l_unit = spec_value(spec, "time_unit", "s"), spec_value(spec, "length_unit", "m")
    s = res.steps
    gait = res.gait.describe(res.t_final)
    lines = [f"status           {res.status.value}  ({res.reason})",
             f"gait             {gait}",
             f"                 {res.period_reason}"]
    if s.n:
        p = res.period or 1
        over = (f"  (mean over the period, {p} steps)" if res.period and p > 1
                else "" if res.period else "  (last step; no period)")
        lines += [
            f"steps            {s.n}",
            f"step period      {res.last_period_mean('step_period'):.6f} {t_unit}" + over,
            f"step speed       {res.last_period_mean('step_speed'):.6f} {l_unit}/{t_unit}"
            + over]
        if "r_min" in s and "r_max" in s:
            lines.append(f"radius range     [{s.r_min[-p:].min():.6f}, "
                         f"{s.r_max[-p:].max():.6f}] m")
        if "normal_force_min" in s:
            # at the printed precision: a flight's lift-off is located where the force is 0
            # to round-off (-1e-13 N), which is not a pulling ground
            low = float(f"{s.normal_force_min[-p:].min():.6f}") + 0.0
            lines.append(f"min normal force {low:.6f} N"
                         + ("  (the ground pulls on the foot)" if low < 0 else ""))
        lines += [f"last {name + '+':<12}" + " ".join(f"{v:.6f}" for v in
                                                   s.section[-max(p, 4):, j])
                  for j, name in enumerate(section_names)]
    if res.feasibility is not None:
        f = res.feasibility
        over = "the last period" if res.period and f.steps == res.period else \
            f"the last {f.steps} step{'s' if f.steps != 1 else ''}"
        lines.append(f"feasibility      {f.describe()}  (over {over})")
    return "\n".join(lines)


@model_command()
@analysis_options(confirm=True)
@click.option("--initial-rate", type=float, default=None,
              help="initial rate of the model's start, in the model's units [default: the "
                   "model's; the compliant wheel: th1dot = 5 rad/s of the double-support "
                   "start]")
@start_option("the post-impact state the run starts from (not with --initial-rate)")
@click.option("--engine", type=click.Choice(["auto", "fast", "scipy"]), default="auto",
              show_default=True,
              help="integrator: fast (compiled once per machine, then about 100x scipy's "
                   "speed), scipy (the reference path, compiles nothing) or auto (fast once "
                   "compiled here, scipy while its runs cost less CPU than the compile)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option("--dense", type=float, default=None, metavar="DT", cls=ModelDefault,
              help="sample the trajectory every DT [{unit}] (for --csv and --plot)  "
                   "[default: not sampled]")
@click.option("--csv", "csv_path", type=OutputPath("file", (".csv",)),
              help="write the sampled trajectory here (.csv: t, step and one column per "
                   "state, units in the header); needs --dense")
@click.option("--plot", type=OutputPath("file", PLOT_SUFFIXES),
              help="plot the sampled trajectory here (.png, .pdf or .svg: one panel per "
                   "state); needs --dense")
@force_option
def simulate(**kw: Any) -> None:
    """Simulate from the model's start (its initial state at --initial-rate: the compliant
    wheel's is the paper's double support) or from --start, and summarise the gait. The
    durations are in the model's time unit, their defaults the model's. With --dense DT
    the trajectory is sampled every DT, written by --csv and plotted by --plot."""
    from rimless.analysis.confirmed import simulate as run

    spec, params = params_from(kw)
    start = start_from(kw, spec)
    if start is not None and kw["initial_rate"] is not None:
        raise ParameterError("--start and --initial-rate: expected one of them, received "
                             "both")
    if kw["dense"] is None and (kw["csv_path"] or kw["plot"]):
        raise ParameterError("--csv and --plot write the sampled trajectory: expected --dense "
                             "DT with them (e.g. --dense 0.001)")
    t_end, solver, period = analysis_from(kw, spec)
    y0 = None if start is None else spec.state_from_section(params, start)
    res = run(params, t_end, model=spec, engine=kw["engine"], solver=solver, period=period,
              initial_rate=kw["initial_rate"], y0=y0, dense=kw["dense"])
    tr = res.trajectory
    if kw["csv_path"] and tr is not None:
        write_trajectory_csv(tr, kw["csv_path"])
    if kw["plot"] and tr is not None:
        from rimless.plotting.figures import plot_trajectory

        plot_trajectory(tr, kw["plot"], title=f"{spec.name}: {res.status.value}, "
                        f"{res.gait.describe(res.t_final)}")
    if kw["as_json"]:
        click.echo(json.dumps(result_to_dict(res, spec.section_names)))
    else:
        click.echo(_summary(res, spec))
        if kw["dense"] is not None:
            t_unit = spec_value(spec, "time_unit", "s")
            n = 0 if tr is None else len(tr.t)
            click.echo(f"trajectory       {n} samples every {kw['dense']:g} {t_unit}"
                       + "".join(f"; {what} {p}" for what, p in
                                 (("written to", kw["csv_path"]), ("plotted in", kw["plot"]))
                                 if p and tr is not None))


def write_trajectory_csv(tr, path: str) -> None:
    """The trajectory as CSV: ``t``, ``step`` and one column per state, each header with
    its unit in brackets (``th1dot [rad/s]``), so that the file says what it holds."""
    df = tr.to_pandas()
    units = df.attrs.get("units", {})
    df.columns = [f"{c} [{units[c]}]" if units.get(c) else c for c in df.columns]
    # 17 significant digits: every float64 round-trips (older pandas print 16 by default)
    df.to_csv(path, index=False, float_format="%.17g")
