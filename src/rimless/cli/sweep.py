"""``rimless sweep`` (any model's parameters over a grid, into a Zarr store) and
``rimless plot-sweep``."""

from __future__ import annotations

import json
import os
import time
from typing import Any

import click
import numpy as np

from rimless.cli._common import (
    ANALYSIS_OPTIONS,
    MAX_N_LAST,
    N_LAST,
    PLOT_SUFFIXES,
    AnalysisFailed,
    OutputPath,
    analysis_from,
    analysis_options,
    check_n_last,
    force_option,
    given,
    refuse_backend_conflicts,
)
from rimless.cli._models import grid_options, model_command, take_model
from rimless.hybrid.params import ParameterError


def _check_scheduler(ctx, param, value: str | None) -> str | None:
    """A Dask scheduler address that answers a Dask handshake (``check_scheduler``)."""
    if value is None:
        return None
    from rimless.hybrid.scheduler import check_scheduler

    return check_scheduler(value)


def _check_dask_workers(ctx, param, value: int | None) -> int | None:
    """A local cluster's processes: beyond 4 per core they add memory (~0.2 GB each) and
    no speed to a CPU-bound sweep (``--dask-workers 100000`` would start 10^5 processes)."""
    most = 4 * (os.cpu_count() or 1)
    if value is not None and not 1 <= value <= most:
        raise ParameterError(f"dask_workers: expected an integer >= 1 and <= {most} (4 per "
                             f"core), received {value!r}")
    return value


def dask_options(f):
    """The Dask backend's options (a sweep, a basin map, the terrain Monte Carlo):
    --scheduler, --dask-workers (``refuse_backend_conflicts`` checks them together)."""
    for opt in reversed((
            click.option("--scheduler", default=None, callback=_check_scheduler,
                         help="address tcp://HOST:PORT of an existing Dask scheduler"),
            click.option("--dask-workers", type=int, default=None,
                         callback=_check_dask_workers,
                         help="start a local Dask cluster with this many worker processes "
                              "(at most 4 per core)"))):
        f = opt(f)
    return f


def backend_options(f):
    """The sweep engine's backend options (a sweep, a basin map): --chunk-points,
    --workers, then ``dask_options``."""
    f = dask_options(f)
    for opt in reversed((
            click.option("--chunk-points", type=int, default=256, show_default=True,
                         help="points per task (and per Zarr chunk)"),
            click.option("--workers", type=int, default=None,
                         help="threads of the local backend (all)"))):
        f = opt(f)
    return f


# [settings] keys of a grid file, and the sweep options that override them
_SETTINGS = ("n_last", "confirm") + tuple(key for _, key, _, _, _ in ANALYSIS_OPTIONS)


@model_command(fields=grid_options)
@click.option("--grid", "grid_file", type=click.Path(dir_okay=False),
              help="TOML file with [grid] (name = spec) and optional [settings]")
@analysis_options(confirm=False, merge=True)
@click.option("--n-last", type=int, default=None, callback=check_n_last,
              help=f"last steps kept per point ({N_LAST}; at most {MAX_N_LAST}, far "
                   "beyond any period)")
@click.option("--store", type=OutputPath("store"),
              help="Zarr store (a folder): created, or resumed when it exists with the same "
                   "settings")
@backend_options
@click.option("--status", "status_store", type=click.Path(file_okay=False), default=None,
              help="only print how many points of STORE are done")
@click.option("--json", "as_json", is_flag=True, help="print the summary as JSON")
def sweep(**kw: Any) -> None:
    """Sweep any parameters over a grid, on all cores or on Dask, into a Zarr store.

    Each parameter is a value, a list v1,v2,... or start:stop:step (stop included within
    round-off); at most 10^6 values per dimension and 10^6 points in all (every point is
    validated and held before the first simulation: split larger studies).
    """
    from rimless.sweeps import load_grid_file, parse_grid, run_sweep, sweep_status
    from rimless.sweeps.engine import BackendError

    if kw["status_store"]:
        others = sorted(k for k in kw if k not in ("status_store", "as_json") and given(k))
        if others:
            names = ", ".join("--" + k.replace("_", "-").replace("grid-file", "grid")
                              for k in others)
            raise ParameterError(f"--status: expected alone (with --json at most), received "
                                 f"--status with {names}")
        st = sweep_status(kw["status_store"])
        if kw["as_json"]:
            click.echo(json.dumps(st))
        else:
            click.echo(f"{st['done']} of {st['total']} points done "
                       f"({100 * st['done'] / max(st['total'], 1):.1f} %); status: "
                       + (", ".join(f"{k} {v}" for k, v in st["status"].items()) or "-"))
        return
    refuse_backend_conflicts(kw)
    model = take_model(kw)
    names = model.params_type.field_names()
    specs = {n: kw[n] for n in names if kw[n] is not None}
    settings: dict[str, Any] = {}
    if kw["grid_file"]:
        data = load_grid_file(kw["grid_file"])
        for n, v in data["grid"].items():
            specs.setdefault(n, v)
        settings = dict(data.get("settings", {}))
        allowed = set(_SETTINGS)
        if set(settings) - allowed:
            raise ParameterError(f"grid file [settings]: expected keys among "
                                 f"{', '.join(sorted(allowed))}, received "
                                 f"{sorted(set(settings) - allowed)}")
    for k in _SETTINGS:
        if kw[k] is not None:
            settings[k] = kw[k]
    for k, v in settings.items():
        want, what = ((bool, "true or false") if k == "confirm" else
                      (int, "an integer") if k in ("n_last", "p_max") else
                      ((int, float), "a number"))
        if (isinstance(v, bool) and want is not bool) or not isinstance(v, want):
            raise ParameterError(f"{k}: expected {what}, received {v!r}")
    check_n_last(None, None, settings.get("n_last"))
    dims, fixed = parse_grid(specs, model.params_type)
    t_end, solver, period = analysis_from(dict(settings), model)
    backend = "dask" if (kw["scheduler"] or kw["dask_workers"]) else "local"
    t0 = time.perf_counter()
    try:
        ds = run_sweep(dims, fixed=fixed, model=model, t_end=t_end,
                       n_last=int(settings.get("n_last", N_LAST)), solver=solver, period=period,
                       store=kw["store"], backend=backend, scheduler=kw["scheduler"],
                       dask_workers=kw["dask_workers"], chunk_points=kw["chunk_points"],
                       workers=kw["workers"], progress=not kw["as_json"])
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM (exit_code 143)
        click.echo("interrupted; run the same command again to resume"
                   + ("" if kw["store"] else " (with --store to keep the results)"), err=True)
        raise SystemExit(getattr(exc, "exit_code", 130)) from None
    except BackendError as exc:
        raise AnalysisFailed(str(exc)) from None
    codes = json.loads(ds.attrs["status_codes"])
    st = ds["status"].values.ravel()
    per = ds["period"].values.ravel()
    summary = {"points": int(st.size), "blocks_computed": int(ds.attrs["blocks_computed"]),
               "seconds": time.perf_counter() - t0, "dims": {d: len(v) for d, v in dims.items()},
               "status": {codes[c]: int((st == c).sum()) for c in np.unique(st)},
               "period": {("none" if p <= 0 else str(int(p))): int(((per == p) & (st == 0)).sum())
                          for p in np.unique(per[st == 0])}, "store": kw["store"]}
    if kw["as_json"]:
        click.echo(json.dumps(summary))
        return
    shape = " x ".join(f"{d} {n}" for d, n in summary["dims"].items())
    click.echo(f"{summary['points']} points ({shape}), {summary['blocks_computed']} blocks "
               f"computed in {summary['seconds']:.1f} s")
    click.echo("status: " + ", ".join(f"{k} {v}" for k, v in summary["status"].items()))
    click.echo("period (walking points): "
               + ", ".join(f"{k} {v}" for k, v in summary["period"].items()))
    if kw["store"]:
        click.echo(f"store: {kw['store']} (open with rimless.load_sweep or xarray.open_zarr)")


@click.command(name="plot-sweep")
@click.argument("store", type=click.Path(file_okay=False, exists=True))
@click.option("--x", "xdim", required=True, help="dimension on the x axis")
@click.option("--y", "ydim", required=True, help="dimension on the y axis")
@click.option("--sel", multiple=True,
              help="DIM=VALUE for each other dimension; VALUE must be one of the sweep's")
@click.option("--out", default="sweep.png", show_default=True,
              type=OutputPath("file", PLOT_SUFFIXES), help="figure (.png, .pdf or .svg)")
@force_option
def plot_sweep(store: str, xdim: str, ydim: str, sel: tuple[str, ...], out: str,
               force: bool) -> None:
    """Heat maps of the period class and the speed over two dimensions of a sweep."""
    from rimless.plotting.figures import plot_sweep_maps
    from rimless.sweeps import load_sweep
    from rimless.sweeps.select import exact_value

    if xdim == ydim:
        raise ParameterError(f"--x and --y: expected two different dimensions, received "
                             f"{xdim!r} twice")
    ds = load_sweep(store)
    picks = {}
    for item in sel:
        if "=" not in item:
            raise ParameterError(f"--sel: expected DIM=VALUE, received {item!r}")
        d, v = item.split("=", 1)
        if d not in ds.dims or d == "last":
            raise ParameterError(f"--sel: expected a grid dimension, received {d!r}")
        if d in (xdim, ydim):
            raise ParameterError(f"--sel: {d!r} is an axis of the plot; select other "
                                 "dimensions only")
        picks[d] = exact_value(ds, d, v)
    for d in (xdim, ydim):
        if d not in ds.dims or d == "last":
            raise ParameterError(f"--x/--y: expected grid dimensions among "
                                 f"{[k for k in ds.dims if k != 'last']}, received {d!r}")
    rest = [d for d in ds.dims if d not in (xdim, ydim, "last") and d not in picks]
    rest = [d for d in rest if ds.sizes[d] > 1]
    if rest:
        raise ParameterError(f"--sel: expected a value for every other dimension, missing "
                             f"{rest}")
    plot_sweep_maps(ds, xdim, ydim, picks, out)
    click.echo(f"wrote {out}")

