"""``rimless simulate``: one run from the model's start, summarised or as JSON."""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import click

from rimless.cli._common import analysis_from, analysis_options, jsonable, section_keys
from rimless.cli._models import model_command, params_from


def _gait_dict(g) -> dict[str, Any] | None:
    """A GaitClass as JSON (the multiplier as [re, im])."""
    if g is None:
        return None
    d = dataclasses.asdict(g)
    d["multiplier"] = None if g.multiplier is None else [g.multiplier.real, g.multiplier.imag]
    return d


def result_to_dict(res, section_names) -> dict[str, Any]:
    """The JSON form of a simulation result (NaN becomes null). Each step carries ``t``,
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
        "params": res.params.to_dict(), "solver": dataclasses.asdict(res.solver), "steps": steps,
    })


def _summary(res, section_names) -> str:
    """The status, the gait, the last period's means (the contact's radius range and
    normal force where the model records them) and the last post-impact sections."""
    s = res.steps
    gait = res.gait.describe(res.t_final) if res.gait is not None else "none (the run failed)"
    lines = [f"status           {res.status.value}  ({res.reason})",
             f"gait             {gait}",
             f"                 {res.period_reason}"]
    if s.n:
        p = res.period or 1
        over = (f"  (mean over the period, {p} steps)" if res.period and p > 1
                else "" if res.period else "  (last step; no period)")
        lines += [
            f"steps            {s.n}",
            f"step period      {res.last_period_mean('step_period'):.6f} s" + over,
            f"step speed       {res.last_period_mean('step_speed'):.6f} m/s" + over]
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
    return "\n".join(lines)


@model_command()
@analysis_options(confirm=True)
@click.option("--initial-rate", type=float, default=None,
              help="initial rate of the model's start, in the model's units [default: the "
                   "model's; the compliant wheel: th1dot = 5 rad/s of the double-support "
                   "start]")
@click.option("--engine", type=click.Choice(["fast", "scipy"]), default="fast",
              show_default=True, help="integrator: fast (compiled) or scipy (reference path)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def simulate(**kw: Any) -> None:
    """Simulate from the model's start (the paper's double support) and summarise the gait."""
    from rimless.hybrid.simulate import simulate as run

    spec, params = params_from(kw)
    t_end, solver, period = analysis_from(kw)
    res = run(params, t_end, engine=kw["engine"], solver=solver, period=period,
              initial_rate=kw["initial_rate"])
    if kw["as_json"]:
        click.echo(json.dumps(result_to_dict(res, spec.section_names)))
    else:
        click.echo(_summary(res, spec.section_names))
