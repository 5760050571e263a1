"""``rimless basins``: basins of attraction on a grid of initial states, and basin fractions
against a parameter, for any model."""

from __future__ import annotations

import dataclasses
import json
import math
import time
from typing import Any

import click
import numpy as np

from rimless.cli._common import (
    AnalysisFailed,
    OutputPath,
    analysis_from,
    analysis_options,
    csv_option,
    force_option,
    json_option,
    jsonable,
    plot_option,
    refuse_backend_conflicts,
    refuse_varied_and_fixed,
    section_keys,
    write_csv,
)
from rimless.cli._models import model_command, params_from
from rimless.cli.sweep import backend_options
from rimless.hybrid.params import ParameterError, ParamsBase


def _coordinate_type(spec) -> type[ParamsBase]:
    """A params-like dataclass whose float fields are the model's section coordinates and
    ``initial_rate``: the sweep grammar (``parse_values``) reads the axes through it."""
    from rimless.sweeps.basins import RATE

    return dataclasses.make_dataclass(
        "SectionCoordinates", [(n, float, 0.0) for n in (*spec.section_names, RATE)],
        bases=(ParamsBase,), frozen=True)


def _pairs(items: tuple[str, ...], option: str) -> list[tuple[str, str]]:
    out = []
    for item in items:
        if "=" not in item:
            raise ParameterError(f"{option}: expected NAME=SPEC, received {item!r}")
        k, v = item.split("=", 1)
        out.append((k.strip(), v))
    return out


def _grid(spec, axes: tuple[str, ...], fixed: tuple[str, ...]) -> dict[str, Any]:
    from rimless.sweeps.grid import parse_values

    coords = _coordinate_type(spec)
    grid: dict[str, Any] = {}
    for option, items in (("--axis", axes), ("--fix", fixed)):
        for k, v in _pairs(items, option):
            if k in grid:
                raise ParameterError(f"{option}: expected each coordinate once, received "
                                     f"{k!r} twice")
            vals = parse_values(k, v, coords)
            if option == "--fix" and len(vals) != 1:
                raise ParameterError(f"--fix {k}: expected one value, received {v!r}")
            grid[k] = vals if option == "--axis" else vals[0]
    from rimless.sweeps.basins import basin_grid

    basin_grid(grid, spec)  # every check before any work
    return grid


@model_command()
@click.option("--axis", "axes", multiple=True, metavar="NAME=SPEC",
              help="a varied initial coordinate: a section coordinate of the model (the "
                   "compliant wheel: th1, th1dot, th2dot) or initial_rate (the model's "
                   "initial-condition family), SPEC start:stop:step or v1,v2,...; once or "
                   "twice")
@click.option("--fix", "fixed", multiple=True, metavar="NAME=VALUE",
              help="a section coordinate held fixed (every one not on an --axis)")
@click.option("--vary", default=None, metavar="PARAM=SPEC",
              help="basin fractions against this parameter (e.g. slope=0.10:0.16:0.01) "
                   "instead of one basin map")
@analysis_options(confirm=None)
@click.option("--match-tol", type=float, default=None,
              help="periodic tails are one attractor when their cycles agree to this, "
                   "relative (1e-4)")
@click.option("--shoot/--no-shoot", default=True, show_default=True,
              help="shoot each periodic attractor by Newton (its multipliers)")
@click.option("--settle", type=float, default=None, metavar="SECONDS",
              help="rerun the points in classes Newton does not confirm for this long and "
                   "move those that then walk on a confirmed attractor there (``settle``; "
                   "default 200 s, as the report's basin section; 0: off; needs --shoot; "
                   "one map only, not with --vary)")
@click.option("--store", type=OutputPath("store"), default=None,
              help="Zarr store: created, or resumed when it exists with the same settings")
@backend_options
@json_option
@csv_option
@plot_option
@force_option
def basins(**kw: Any) -> None:
    """Basins of attraction: every initial state of a grid simulated and matched to the
    attractor its tail settles on (periodic gaits by their cycle, aperiodic ones by
    recurrence, each failure status a class of its own).

    \b
    rimless basins --slope 0.13 --c 2 --fix th1=-0.27 \\
        --axis th1dot=3:5.5:0.1 --axis th2dot=-20:-2:0.5 --plot basins.png
    rimless basins --slope 0.13 --c 2 --axis initial_rate=3:7:0.05
    rimless basins --slope 0.13 --fix th1=-0.27 --fix th2dot=-12 \\
        --axis th1dot=3:5.5:0.1 --vary c=1.8:2.6:0.1 --plot fractions.png
    """
    from rimless.experiments.paper.basins import SETTLE
    from rimless.sweeps.basins import MATCH_TOL, basin_fractions, settle
    from rimless.sweeps.basins import basins as basin_map
    from rimless.sweeps.engine import BackendError
    from rimless.sweeps.grid import parse_values

    spec, params = params_from(kw)
    grid = _grid(spec, kw["axes"], kw["fixed"])
    t_end, solver, period = analysis_from(kw, spec)
    refuse_backend_conflicts(kw)
    if kw["chunk_points"] < 1:
        raise ParameterError(f"chunk_points: expected an integer >= 1, received "
                             f"{kw['chunk_points']!r}")
    if kw["match_tol"] is not None:  # before any work (it was checked after computing)
        from rimless.sweeps.basins import check_match_tol

        check_match_tol(kw["match_tol"])
    settle_t = kw["settle"]
    if settle_t is not None and (not math.isfinite(settle_t) or settle_t < 0):
        raise ParameterError(f"--settle: expected a finite number of seconds >= 0, received "
                             f"{settle_t!r}")
    if settle_t and (kw["vary"] or not kw["shoot"]):
        raise ParameterError(f"--settle: expected with --shoot and without --vary, received "
                             f"--settle {settle_t:g} with "
                             + ("--vary" if kw["vary"] else "--no-shoot"))
    if settle_t is None:
        settle_t = SETTLE if kw["shoot"] and not kw["vary"] else 0.0
    backend = "dask" if (kw["scheduler"] or kw["dask_workers"]) else "local"
    common = dict(model=spec, t_end=t_end, solver=solver, period=period,
                  match_tol=MATCH_TOL if kw["match_tol"] is None else kw["match_tol"],
                  store=kw["store"], backend=backend, scheduler=kw["scheduler"],
                  dask_workers=kw["dask_workers"], workers=kw["workers"],
                  chunk_points=kw["chunk_points"], progress=not kw["as_json"])
    vary = None
    if kw["vary"]:
        (name, text), = _pairs((kw["vary"],), "--vary")
        refuse_varied_and_fixed("--vary", name)
        values = parse_values(name, text, type(params))
        for v in values:
            params.replace(**{name: v})  # every value valid before any work
        vary = (name, values)
    t0 = time.perf_counter()
    try:
        if vary is None:
            ds = basin_map(params, grid, confirm=kw["shoot"], **common)
            if settle_t > 0:
                ds = settle(ds, params, settle_t, model=spec, solver=solver,
                            workers=kw["workers"])
        else:
            ds = basin_fractions(params, vary[0], vary[1], grid, **common)
    except KeyboardInterrupt as exc:
        click.echo("interrupted; run the same command again to resume"
                   + ("" if kw["store"] else " (with --store to keep the results)"), err=True)
        raise SystemExit(getattr(exc, "exit_code", 130)) from None
    except BackendError as exc:
        raise AnalysisFailed(str(exc)) from None
    seconds = time.perf_counter() - t0
    if vary is None:
        _report_map(spec, params, ds, seconds, kw)
    else:
        _report_fractions(params, vary[0], ds, seconds, kw)


def _attractor_rows(spec, ds) -> list[dict[str, Any]]:
    keys = section_keys(spec.section_names)
    rows = []
    for a in range(ds.sizes["attractor"]):
        p = int(ds["attractor_period"].values[a])
        cyc = ds["cycle"].values[a, :p] if p else np.empty((0, len(keys)))
        rows.append({"name": str(ds["name"].values[a]), "kind": str(ds["kind"].values[a]),
                     "period": p or None, "status": str(ds["attractor_status"].values[a]),
                     "count": int(ds["count"].values[a]),
                     "fraction": float(ds["fraction"].values[a]),
                     "fraction_se": float(ds["fraction_se"].values[a]),
                     "state": (dict(zip(keys, map(float, cyc[0]))) if p else None),
                     "cycle": cyc.tolist(),
                     "spectral_radius": float(ds["spectral_radius"].values[a]),
                     "stable": {1: True, 0: False}.get(int(ds["stable"].values[a]))})
    return rows


def _report_map(spec, params, ds, seconds: float, kw) -> None:
    dims = list(ds["label"].dims)
    rows = _attractor_rows(spec, ds)
    out = {"model": spec.name, "params": params.to_dict(),
           "grid": {d: ds[d].values.tolist() for d in dims},
           "fixed": json.loads(ds.attrs["fixed"]), "points": int(ds["label"].size),
           "seconds": seconds, "attractors": rows, "store": kw["store"],
           "settled": int(ds.attrs.get("settled", 0)),
           "settle_t_end": ds.attrs.get("settle_t_end")}
    if kw["csv_path"]:
        names = ds["name"].values
        flat = ds[["label", "status", "period"]].to_dataframe().reset_index()
        flat["attractor"] = names[flat["label"].to_numpy()]
        write_csv(kw["csv_path"], flat.to_dict("records"))
    if kw["plot"]:
        from rimless.plotting.basins import plot_basins

        plot_basins(ds, kw["plot"])
    if kw["as_json"]:
        click.echo(json.dumps(jsonable(out)))
        return
    shape = " x ".join(f"{d} {ds.sizes[d]}" for d in dims)
    click.echo(f"{out['points']} initial states ({shape}) in {seconds:.1f} s")
    for r in rows:
        mu = (f", |mu| max {r['spectral_radius']:.4f}" if np.isfinite(r["spectral_radius"])
              else "")
        st = ("" if r["state"] is None else " at " + ", ".join(
            f"{k} {v:.6g}" for k, v in r["state"].items()))
        click.echo(f"  {r['name']}: {100 * r['fraction']:.1f} % ({r['count']}){mu}{st}")
    for f in ("csv_path", "plot"):
        if kw[f]:
            click.echo(f"wrote {kw[f]}")


def _report_fractions(params, name: str, ds, seconds: float, kw) -> None:
    classes = [str(c) for c in ds["class"].values]
    vals = ds[name].values.tolist()
    rows = [{name: v, "class": c, "fraction": float(ds["fraction"].values[i, j]),
             "count": int(ds["count"].values[i, j]),
             "attractors": int(ds["attractors"].values[i, j])}
            for i, v in enumerate(vals) for j, c in enumerate(classes)]
    write_csv(kw["csv_path"], rows)
    if kw["plot"]:
        from rimless.plotting.basins import plot_basin_fractions

        plot_basin_fractions(ds, kw["plot"])
    if kw["as_json"]:
        click.echo(json.dumps(jsonable({"params": params.to_dict(), "param": name,
                                        "values": vals, "classes": classes,
                                        "points_per_value": ds.attrs["points_per_value"],
                                        "seconds": seconds, "rows": rows,
                                        "store": kw["store"]})))
        return
    click.echo(f"{len(vals)} values of {name} x {ds.attrs['points_per_value']} initial states "
               f"in {seconds:.1f} s")
    for i, v in enumerate(vals):
        parts = [f"{c} {100 * ds['fraction'].values[i, j]:.1f} %"
                 + (f" ({int(ds['attractors'].values[i, j])} attractors)"
                    if ds["attractors"].values[i, j] > 1 else "")
                 for j, c in enumerate(classes) if ds["count"].values[i, j] > 0]
        click.echo(f"  {name} {v:g}: " + ", ".join(parts))
    for f in ("csv_path", "plot"):
        if kw[f]:
            click.echo(f"wrote {kw[f]}")
