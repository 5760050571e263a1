"""``rimless mfpt`` and ``rimless gsn``: a walker on rough (segment) terrain.

The mean first-passage time by Monte Carlo or by the Markov chain, and the gait sensitivity
norm, for any model that declares how it meets a change of slope (``ModelSpec.terrain``);
``rimless.analysis.terrain`` has the methods.
"""

from __future__ import annotations

import json
from typing import Any

import click

from rimless.cli._common import json_option, jsonable
from rimless.cli._models import model_command, params_from


@model_command()
@click.option("--slope-sd", "slope_sd", type=click.FloatRange(min=0), required=True,
              help="standard deviation of the segments' slopes [rad] (the mean is the "
                   "model's slope option)")
@click.option("--method", type=click.Choice(["montecarlo", "markov"]), default="montecarlo",
              show_default=True, help="montecarlo: walkers on independent terrains "
                                      "(the mean steps to a fall, its standard error); "
                                      "markov: the Markov chain on a mesh of the post-impact "
                                      "section (MFPT = 1 / (1 - lambda_2))")
@click.option("--walkers", type=click.IntRange(min=1, max=10_000_000), default=2000,
              show_default=True, help="montecarlo: walkers on independent terrains")
@click.option("--max-steps", type=click.IntRange(min=1, max=100_000_000), default=20_000,
              show_default=True, help="montecarlo: the cap on each walker's steps")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True,
              help="the terrains' seed")
@click.option("--mesh", type=click.IntRange(min=3, max=100_000), default=81,
              show_default=True, help="markov: nodes per section coordinate (finest level)")
@click.option("--samples", type=click.IntRange(min=3, max=100_000), default=81,
              show_default=True, help="markov: slopes per node (and gamma's nodes)")
@click.option("--levels", type=click.IntRange(min=1, max=6), default=3, show_default=True,
              help="markov: mesh resolutions of the convergence table")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="threads (default: all cores)")
@click.option("--progress/--no-progress", default=False, help="progress on stderr")
@json_option
def mfpt(**kw: Any) -> None:
    """Mean first-passage time (steps until failure) on segment terrain.

    The ground between footholds is a straight segment whose slope is drawn i.i.d. from
    N(slope, slope-sd^2). Monte Carlo walks --walkers walkers from the flat-slope gait
    until each fails or reaches --max-steps (MFPT = steps walked / failures, standard
    error MFPT / sqrt(failures)); the Markov chain meshes the post-impact section and the
    last slope (MFPT = 1 / (1 - lambda_2), its uncertainty the change from the coarser
    mesh)."""
    from rimless.analysis.terrain import mfpt_markov, mfpt_montecarlo

    spec, params = params_from(kw)
    if kw["method"] == "markov":
        r = mfpt_markov(params, kw["slope_sd"], model=spec, mesh=kw["mesh"],
                        samples=kw["samples"], levels=kw["levels"], seed=kw["seed"],
                        workers=kw["workers"], progress=kw["progress"])
    else:
        r = mfpt_montecarlo(params, kw["slope_sd"], model=spec, n_walkers=kw["walkers"],
                            max_steps=kw["max_steps"], seed=kw["seed"],
                            workers=kw["workers"], progress=kw["progress"])
    out = r.to_dict()
    out["params"] = params.to_dict()
    if kw["as_json"]:
        click.echo(json.dumps(jsonable(out)))
        return
    click.echo(f"model         {r.model}, slope {r.slope:g} rad, slope sd {r.sd:g} rad")
    click.echo(f"MFPT          {r.describe()}")
    d = r.details
    if r.method == "montecarlo":
        click.echo(f"walkers       {d['n_walkers']} (cap {d['max_steps']} steps, seed "
                   f"{d['seed']}): {d['n_failed']} failed {d['failures']}")
        click.echo(f"estimator     {d['estimator']}")
    else:
        click.echo(f"lambda_2      {d['lambda_2']:.10f}")
        click.echo(f"mesh          {d['mesh']} (section coordinates, then gamma), "
                   f"{d['samples']} slopes per node, {d['simulations']} one-step runs")
        for row in d["convergence"]:
            click.echo(f"  mesh {row['mesh']}: lambda_2 {row['lambda_2']:.8f}, MFPT "
                       f"{row['mfpt']:.6g} ({row['seconds']:.1f} s)")


@model_command()
@json_option
def gsn(**kw: Any) -> None:
    """Gait sensitivity norm of the flat-slope gait to segment terrain.

    The H2 norm of the walk linearised at the period-1 gait, from the slopes' disturbance
    (white, unit variance) to the step period and the step length: per indicator its
    standard deviation per rad of slope standard deviation, and their root sum of
    squares (also relative to the nominal indicators)."""
    from rimless.analysis.terrain import gsn as gsn_of

    spec, params = params_from(kw)
    g = gsn_of(params, model=spec)
    out = g.to_dict()
    out["params"] = params.to_dict()
    if kw["as_json"]:
        click.echo(json.dumps(jsonable(out)))
        return
    click.echo(f"model         {g.model}, slope {g.slope:g} rad")
    click.echo(f"GSN           {g.gsn:.6g} (indicators in their units per rad), relative "
               f"{g.gsn_relative:.6g} per rad")
    for k, v in g.norms.items():
        click.echo(f"  {k:<12s} {v:.6g} per rad (nominal {g.nominal[k]:.6g})")
    click.echo(f"spectral radius {g.spectral_radius:.6f}")
