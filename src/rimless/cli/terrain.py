"""``rimless mfpt`` and ``rimless gsn``: a walker on rough (segment) terrain.

The mean first-passage time by Monte Carlo or by the Markov chain, and the gait sensitivity
norm, for any model that declares how it meets a change of slope (``ModelSpec.terrain``);
``rimless.analysis.terrain`` has the methods.
"""

from __future__ import annotations

import json
from typing import Any

import click

from rimless.cli._common import (
    AnalysisFailed,
    OutputPath,
    json_option,
    jsonable,
    refuse_backend_conflicts,
)
from rimless.cli._models import grid_options, model_command, params_from, take_model
from rimless.cli.sweep import dask_options
from rimless.hybrid.params import ParameterError

_HEIGHT_SD = ("standard deviation of the footholds' heights above the slope line "
              "[length unit] (the ground between footholds a straight segment; "
              "docs/model.md, \"Foothold heights\")")


def _mfpt_options(f):
    """The terrain's, the method's and the backend's options of ``mfpt`` and
    ``mfpt-map``."""
    for opt in reversed((
            click.option("--slope-sd", "slope_sd", type=click.FloatRange(min=0),
                         default=None,
                         help="standard deviation of the segments' slopes [rad] (the mean "
                              "is the model's slope option; default 0 with --height-sd, "
                              "else required)"),
            click.option("--height-sd", "height_sd", type=click.FloatRange(min=0),
                         default=None, help=_HEIGHT_SD + "; montecarlo only"),
            click.option("--spacing", type=click.FloatRange(min=0, min_open=True),
                         default=None,
                         help="with --height-sd: the footholds' spacing along the slope "
                              "line [length unit] (default: the flat-slope gait's step "
                              "length)"),
            click.option("--method", type=click.Choice(["montecarlo", "markov"]),
                         default="montecarlo", show_default=True,
                         help="montecarlo: walkers on independent terrains (the mean steps "
                              "to a fall, its standard error); markov: the Markov chain "
                              "on a mesh of the post-impact section (MFPT = 1 / (1 - "
                              "lambda_2))"),
            click.option("--walkers", type=click.IntRange(min=1, max=10_000_000),
                         default=2000, show_default=True,
                         help="montecarlo: walkers on independent terrains"),
            click.option("--max-steps", type=click.IntRange(min=1, max=100_000_000),
                         default=20_000, show_default=True,
                         help="montecarlo: the cap on each walker's steps"),
            click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True,
                         help="the terrains' seed"),
            click.option("--mesh", type=click.IntRange(min=3, max=100_000), default=81,
                         show_default=True,
                         help="markov: nodes per section coordinate (finest level)"),
            click.option("--samples", type=click.IntRange(min=3, max=100_000), default=81,
                         show_default=True, help="markov: slopes per node (and gamma's nodes)"),
            click.option("--levels", type=click.IntRange(min=1, max=6), default=3,
                         show_default=True,
                         help="markov: mesh resolutions of the convergence table"),
            click.option("--workers", type=click.IntRange(min=1), default=None,
                         help="threads (default: all cores)"),
            dask_options,
            click.option("--chunk-walkers", type=click.IntRange(min=1), default=1024,
                         show_default=True, help="montecarlo on Dask: walkers per task"),
            click.option("--progress/--no-progress", default=False,
                         help="progress on stderr"))):
        f = opt(f)
    return f


def _method_settings(kw: dict[str, Any]) -> tuple[float, dict[str, Any]]:
    """Pop the terrain's and the method's options out of ``kw``, checked together: the
    slopes' sd and the keywords of ``rimless.analysis.terrain.mfpt`` for ``kw["method"]``."""
    if kw["slope_sd"] is None and kw["height_sd"] is None:
        raise ParameterError("--slope-sd: expected a number >= 0 [rad] (or --height-sd), "
                             "received neither")
    if kw["spacing"] is not None and kw["height_sd"] is None:
        raise ParameterError("--spacing: expected with --height-sd, received it alone")
    refuse_backend_conflicts(kw)
    dask = bool(kw["scheduler"] or kw["dask_workers"])
    if kw["method"] == "markov" and (dask or kw["height_sd"]):
        raise ParameterError(f"--method markov: expected no "
                             f"{'--scheduler/--dask-workers' if dask else '--height-sd'} "
                             f"(Monte Carlo only), received it")
    # option -> the keyword of mfpt_markov / mfpt_montecarlo (None: the function's default)
    common = {"seed": "seed", "workers": "workers"}
    own = ({"mesh": "mesh", "samples": "samples", "levels": "levels"}
           if kw["method"] == "markov" else
           {"walkers": "n_walkers", "max_steps": "max_steps", "height_sd": "height_sd",
            "spacing": "spacing", "scheduler": "scheduler", "dask_workers": "dask_workers",
            "chunk_walkers": "chunk_walkers"})
    options = ("mesh", "samples", "levels", "walkers", "max_steps", "seed", "height_sd",
               "spacing", "workers", "scheduler", "dask_workers", "chunk_walkers")
    values = {opt: kw.pop(opt) for opt in options}
    out = {key: values[opt] for opt, key in {**common, **own}.items()
           if values[opt] is not None}
    if not out.get("height_sd"):  # 0 is no heights: the same terrain (and map) as none
        out.pop("height_sd", None)
    if dask:
        out["backend"] = "dask"
    return kw.pop("slope_sd") or 0.0, out


@model_command()
@_mfpt_options
@json_option
def mfpt(**kw: Any) -> None:
    """Mean first-passage time (steps until failure) on segment terrain.

    The ground between footholds is a straight segment whose slope is drawn i.i.d. from
    N(slope, slope-sd^2). Monte Carlo walks --walkers walkers from the flat-slope gait
    until each fails or reaches --max-steps (MFPT = steps walked / failures, standard
    error MFPT / sqrt(failures)); the Markov chain meshes the post-impact section and the
    last slope (MFPT = 1 / (1 - lambda_2), its uncertainty the change from the coarser
    mesh). --height-sd adds foothold heights (Monte Carlo); --scheduler or --dask-workers
    run the Monte Carlo's walkers on Dask (the same result as on the local cores)."""
    from rimless.analysis.terrain import mfpt as mfpt_of
    from rimless.hybrid.cluster import BackendError

    slope_sd, settings = _method_settings(kw)
    spec, params = params_from(kw)
    try:
        r = mfpt_of(params, slope_sd, kw["method"], model=spec, progress=kw["progress"],
                    **settings)
    except BackendError as exc:
        raise AnalysisFailed(str(exc)) from None
    out = r.to_dict()
    out["params"] = params.to_dict()
    if kw["as_json"]:
        click.echo(json.dumps(jsonable(out)))
        return
    d = r.details
    heights = (f", foothold height sd {d['height_sd']:g} (spacing {d['spacing']:.6g})"
               if d.get("height_sd") else "")
    click.echo(f"model         {r.model}, slope {r.slope:g} rad, slope sd {r.sd:g} rad"
               + heights)
    click.echo(f"MFPT          {r.describe()}")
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


@model_command(name="mfpt-map", fields=grid_options)
@_mfpt_options
@click.option("--store", type=OutputPath("store"), required=True,
              help="the map's folder: created, or resumed when it holds the same map "
                   "(refused while another process writes it)")
@json_option
def mfpt_map(**kw: Any) -> None:
    """The MFPT at every point of a parameter grid, into a resumable store.

    Each parameter is a value, a list v1,v2,... or start:stop:step; every point's MFPT as
    ``rimless mfpt`` computes it, kept in --store as it is done (a run interrupted and
    started again computes only the points not done; a second process writing the same
    store is refused)."""
    import math

    from rimless.hybrid.cluster import BackendError
    from rimless.sweeps import parse_grid
    from rimless.sweeps.mfpt import run_mfpt_map

    slope_sd, settings = _method_settings(kw)
    model = take_model(kw)
    specs = {n: kw[n] for n in model.params_type.field_names() if kw[n] is not None}
    dims, fixed = parse_grid(specs, model.params_type)
    try:
        df = run_mfpt_map(dims, model.params_type(**fixed), slope_sd, kw["store"],
                          method=kw["method"], model=model, progress=kw["progress"],
                          **settings)
    except BackendError as exc:
        raise AnalysisFailed(str(exc)) from None
    cols = list(dims) + ["mfpt", "stderr", "reached_cap", "no_gait"]
    rows = df[cols].to_dict(orient="records")
    if kw["as_json"]:
        click.echo(json.dumps(jsonable({"store": kw["store"], "points": len(df), **df.attrs,
                                        "rows": rows})))
        return
    click.echo(f"{len(df)} points, {df.attrs['method']}, slope sd {df.attrs['slope_sd']:g} "
               f"rad, foothold height sd {df.attrs['height_sd']:g}: {kw['store']}")
    for row in rows:
        at = ", ".join(f"{d} {row[d]:g}" for d in dims) or "the point"
        m = row["mfpt"]
        what = ("no gait" if row["no_gait"] else "reached the cap" if row["reached_cap"]
                else f"MFPT {m:.4g} +- {row['stderr']:.2g} steps"
                if m is not None and math.isfinite(m) else "-")
        click.echo(f"  {at}: {what}")


@model_command()
@click.option("--height-sd", "height_sd", type=click.FloatRange(min=0), default=None,
              help=_HEIGHT_SD + ": the disturbance is the footholds' heights, and the "
                   "indicators' linear-response standard deviations at this sd are given")
@click.option("--spacing", type=click.FloatRange(min=0, min_open=True), default=None,
              help="with --height-sd: the footholds' spacing along the slope line "
                   "[length unit] (default: the flat-slope gait's step length)")
@json_option
def gsn(**kw: Any) -> None:
    """Gait sensitivity norm of the flat-slope gait to segment terrain.

    The H2 norm of the walk linearised at the period-1 gait, from the slopes' disturbance
    (white, unit variance) to the step period and the step length: per indicator its
    standard deviation per rad of slope standard deviation, and their root sum of
    squares (also relative to the nominal indicators). With --height-sd the disturbance
    is the footholds' heights (per length unit of height standard deviation)."""
    from rimless.analysis.terrain import gsn as gsn_of

    if kw["spacing"] is not None and kw["height_sd"] is None:
        raise ParameterError("--spacing: expected with --height-sd, received it alone")
    spec, params = params_from(kw)
    heights = kw["height_sd"] is not None
    g = gsn_of(params, model=spec, disturbance="height" if heights else "slope",
               spacing=kw["spacing"])
    out = g.to_dict()
    if heights:
        out["height_sd"] = kw["height_sd"]
        out["std_at_height_sd"] = {k: v ** 0.5 for k, v in g.variance(kw["height_sd"]).items()}
    out["params"] = params.to_dict()
    if kw["as_json"]:
        click.echo(json.dumps(jsonable(out)))
        return
    per = "per length unit of foothold height" if heights else "per rad"
    click.echo(f"model         {g.model}, slope {g.slope:g} rad"
               + (f", foothold spacing {g.spacing:.6g}" if heights else ""))
    click.echo(f"GSN           {g.gsn:.6g} (indicators in their units {per}), relative "
               f"{g.gsn_relative:.6g} {per}")
    for k, v in g.norms.items():
        click.echo(f"  {k:<12s} {v:.6g} {per} (nominal {g.nominal[k]:.6g})"
                   + (f", std {out['std_at_height_sd'][k]:.4g} at height sd "
                      f"{kw['height_sd']:g}" if heights else ""))
    click.echo(f"spectral radius {g.spectral_radius:.6f}")
