"""Command line: ``rimless simulate`` (more commands build on the same option groups)."""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import time
from pathlib import Path
from typing import Any, Callable

import click
import numpy as np

from .params import ANKLE, CONTACT, IMPACT_MASS, IMPACT_VELOCITY, STABILISATION, ParameterError, Params

__all__ = ["main", "cli"]

_DEFAULTS = Params()

# (option, Params field, click type, help). Option names equal the field names.
_MODEL_OPTIONS: list[tuple[str, str, Any, str]] = [
    ("--slope", "slope", float, "slope angle phi [rad]"),
    ("--m", "m", float, "hub mass [kg]"),
    ("--l", "l", float, "leg length [m]"),
    ("--r1", "r1", float, "largest foot radius [m]"),
    ("--r2", "r2", float, "smallest foot radius [m]"),
    ("--rd", "rd", float, "designed foot radius r_d [m]"),
    ("--k", "k", float, "compliance stiffness [N/m]"),
    ("--c", "c", float, "compliance viscosity [N s/m]"),
    ("--legs", "legs", int, "number of legs N"),
    ("--g", "g", float, "gravitational acceleration [m/s^2]"),
    ("--wheel-inertia", "wheel_inertia", float, "wheel inertia about the hub [kg m^2]"),
    ("--foot-mass", "foot_mass", float, "stance-foot mass [kg] (default m/8)"),
    ("--foot-position", "foot_position", float,
     "foot mass position, fraction ankle -> foot centre [-]"),
    ("--foot-inertia", "foot_inertia", float, "foot inertia about its mass point [kg m^2]"),
    ("--impact-mass", "impact_mass", click.Choice(IMPACT_MASS), "mass matrix of the impact"),
    ("--impact-velocity", "impact_velocity", click.Choice(IMPACT_VELOCITY),
     "new foot's pre-impact rate"),
    ("--ankle", "ankle", click.Choice(ANKLE), "compliant ankle or rigid arc foot"),
    ("--contact", "contact", click.Choice(CONTACT), "bilateral (paper) or unilateral contact"),
    ("--stabilisation", "stabilisation", click.Choice(STABILISATION),
     "constraint-drift stabilisation"),
    ("--baumgarte-rate", "baumgarte_rate", float, "Baumgarte rate [1/s]"),
]


def model_options(f: Callable) -> Callable:
    """Add every model parameter and option as ``--name`` (defaults from ``Params``)."""
    f = click.option("--kink-events/--no-kink-events", "kink_events",
                     default=_DEFAULTS.kink_events, show_default=True,
                     help="restart the integrator where the ankle crosses 0 or pi")(f)
    for opt, name, typ, hlp in reversed(_MODEL_OPTIONS):
        default = getattr(_DEFAULTS, name)
        f = click.option(opt, name, type=typ, default=default, show_default=default is not None,
                         help=hlp)(f)
    return f


def params_from(kw: dict[str, Any]) -> Params:
    """Pop the model options out of the command's keyword arguments into ``Params``."""
    names = [name for _, name, _, _ in _MODEL_OPTIONS] + ["kink_events"]
    return Params(**{n: kw.pop(n) for n in names})


def _jsonable(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return _jsonable(v.tolist())
    if isinstance(v, (np.bool_, bool)):
        return bool(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    return v


_STEP_KEYS = ("t", "th1dot_plus", "step_period", "step_length", "step_speed", "r_min", "r_max",
              "normal_force_min", "friction_ratio_max", "off_linear", "t1", "t2",
              "t2_boundary", "t_pe_peak", "impact_loss")


def result_to_dict(res) -> dict[str, Any]:
    """The JSON form of a simulation result (NaN becomes null)."""
    s = res.steps
    cols = {k: (s.th1dot_plus if k == "th1dot_plus" else s[k]) for k in _STEP_KEYS}
    steps = [{k: cols[k][i] for k in _STEP_KEYS} for i in range(s.n)]
    return _jsonable({
        "status": res.status.value, "reason": res.reason, "period": res.period,
        "period_reason": res.period_reason, "engine": res.engine, "t_final": res.t_final,
        "params": res.params.to_dict(), "solver": dataclasses.asdict(res.solver), "steps": steps,
    })


def _summary(res) -> str:
    s = res.steps
    lines = [f"status           {res.status.value}  ({res.reason})",
             f"period           {res.period if res.period else 'none'}  ({res.period_reason})"]
    if s.n:
        p = res.period or 1
        lines += [
            f"steps            {s.n}",
            f"step period      {res.last_period_mean('step_period'):.6f} s"
            + ("  (mean over the period)" if p > 1 else ""),
            f"step speed       {res.last_period_mean('step_speed'):.6f} m/s",
            f"radius range     [{s.r_min[-p:].min():.6f}, {s.r_max[-p:].max():.6f}] m",
            f"min normal force {s.normal_force_min[-p:].min():.6f} N"
            + ("  (the ground pulls on the foot)" if s.normal_force_min[-p:].min() < 0 else ""),
            "last th1dot+     " + " ".join(f"{v:.6f}" for v in s.th1dot_plus[-max(p, 4):])
            + " rad/s",
        ]
    return "\n".join(lines)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="rimless")
def cli() -> None:
    """Passive dynamic walking of a rimless wheel with compliant feet."""


@cli.command()
@model_options
@click.option("--t-end", type=float, default=30.0, show_default=True,
              help="simulated time [s]")
@click.option("--transient", type=float, default=20.0, show_default=True,
              help="time discarded before period detection [s]")
@click.option("--p-max", type=int, default=8, show_default=True, help="largest period looked for")
@click.option("--initial-rate", type=float, default=5.0, show_default=True,
              help="initial th1dot of the double-support start [rad/s]")
@click.option("--rtol", type=float, default=1e-6, show_default=True, help="relative tolerance")
@click.option("--atol", type=float, default=1e-6, show_default=True, help="absolute tolerance")
@click.option("--max-step", type=float, default=1e-3, show_default=True,
              help="largest integration step [s]")
@click.option("--engine", type=click.Choice(["fast", "scipy"]), default="fast",
              show_default=True, help="integrator: fast (compiled) or scipy (reference path)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def simulate(**kw: Any) -> None:
    """Simulate from the paper's double-support start and summarise the gait."""
    from .sim.api import simulate as run
    from .sim.options import PeriodOptions, SolverOptions

    params = params_from(kw)
    solver = SolverOptions(rtol=kw["rtol"], atol=kw["atol"], max_step=kw["max_step"])
    period = PeriodOptions(transient=kw["transient"], p_max=kw["p_max"])
    res = run(params, kw["t_end"], engine=kw["engine"], solver=solver, period=period,
              initial_rate=kw["initial_rate"])
    if kw["as_json"]:
        click.echo(json.dumps(result_to_dict(res)))
    else:
        click.echo(_summary(res))


def _check_range(params: Params, name: str, start: float, stop: float) -> None:
    """A known parameter whose both ends are valid: checked before any work starts."""
    if name not in Params.field_names():
        raise ParameterError(f"param: expected one of {', '.join(Params.field_names())}, "
                             f"received {name!r}")
    params.replace(**{name: start})
    params.replace(**{name: stop})


def _complex_list(mu) -> list[list[float]]:
    return [[float(np.real(m)), float(np.imag(m))] for m in mu]


@cli.command()
@model_options
@click.option("--period", type=int, default=None,
              help="period p of the orbit (default: the period a 30 s simulation detects, or 1)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def orbit(**kw: Any) -> None:
    """Periodic orbit by Newton shooting, its Floquet multipliers and stability."""
    from .gait import CompliantStepMap, find_orbit
    from .gait.stepmap import MapFailure

    params = params_from(kw)
    if kw["period"] is not None and kw["period"] < 1:
        raise ParameterError(f"period: expected an integer >= 1, received {kw['period']!r}")
    m = CompliantStepMap(params)
    try:
        guess, detected = m.guess(kw["period"])
    except MapFailure as exc:
        out = {"status": "no_start", "reason": exc.reason, "period": kw["period"],
               "fixed_point": None, "multipliers": [], "stable": False}
    else:
        p = kw["period"] or detected or 1
        o = find_orbit(m, guess, p)
        out = {"status": o.status, "reason": o.reason, "period": p,
               "coords": list(m.coords), "fixed_point": o.fixed_point.tolist(),
               "multipliers": _complex_list(o.multipliers), "stable": o.stable,
               "spectral_radius": o.spectral_radius, "newton_residuals": list(o.residuals),
               "orbit": None if o.orbit is None else o.orbit.tolist(),
               "params": params.to_dict()}
    if kw["as_json"]:
        click.echo(json.dumps(_jsonable(out)))
        return
    click.echo(f"status        {out['status']}  ({out['reason']})")
    if out.get("fixed_point") is not None:
        click.echo(f"period        {out['period']}")
        click.echo("fixed point   " + ", ".join(f"{c} = {v:.8f}" for c, v in
                                                zip(out["coords"], out["fixed_point"])))
        click.echo("multipliers   " + ", ".join(
            f"{re:.6f}{im:+.6f}j" if abs(im) > 0 else f"{re:.6f}" for re, im in out["multipliers"]))
        click.echo(f"stable        {'yes' if out['stable'] else 'no'} (spectral radius "
                   f"{out['spectral_radius']:.6f})")


@cli.command(name="continue")
@model_options
@click.option("--param", required=True, help="parameter to continue in (slope, k, c, rd, ...)")
@click.option("--from", "start", type=float, required=True, help="first value")
@click.option("--to", "stop", type=float, required=True, help="last value")
@click.option("--period", type=int, default=1, show_default=True, help="period of the orbit")
@click.option("--max-points", type=int, default=200, show_default=True,
              help="most points per branch")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option("--plot", type=click.Path(dir_okay=False), help="write the branch figure here")
def continue_(**kw: Any) -> None:
    """Pseudo-arclength continuation of a periodic orbit, with its bifurcation points."""
    from .gait import CompliantStepMap, continue_orbit

    params = params_from(kw)
    _check_range(params, kw["param"], kw["start"], kw["stop"])
    br = continue_orbit(CompliantStepMap(params), kw["param"], kw["start"], kw["stop"],
                        period=kw["period"], max_points=kw["max_points"])
    if kw["plot"]:
        from .plots import plot_branch
        plot_branch(br, kw["plot"])
    points, bifs = [], []
    for bi, b in enumerate(br.all_branches()):
        for pt in b.points:
            points.append({"branch": bi, "period": pt.period, "value": pt.value,
                           kw["param"]: pt.value, "state": pt.state.tolist(),
                           "multipliers": _complex_list(pt.multipliers), "stable": pt.stable})
        for x in b.bifurcations:
            bifs.append({"branch": bi, "type": x.type, "value": x.value, "period": x.period,
                         "state": x.state.tolist(), "multipliers": _complex_list(x.multipliers)})
    out = {"param": kw["param"], "status": br.status, "reason": br.reason, "points": points,
           "bifurcations": bifs, "params": params.to_dict()}
    if kw["as_json"]:
        click.echo(json.dumps(_jsonable(out)))
        return
    click.echo(f"{'branch':>6} {'period':>6} {kw['param']:>12} {'th1dot+':>12} "
               f"{'|mu|max':>10} stable")
    for pt in points:
        rho = max(np.hypot(*m) for m in pt["multipliers"])
        click.echo(f"{pt['branch']:>6} {pt['period']:>6} {pt['value']:>12.6f} "
                   f"{pt['state'][1]:>12.6f} {rho:>10.6f} {'yes' if pt['stable'] else 'no'}")
    for b in bifs:
        click.echo(f"{b['type']} of the period-{b['period']} branch at "
                   f"{kw['param']} = {b['value']:.8g}")


@cli.command()
@model_options
@click.option("--param", required=True, help="parameter to sweep (slope, k, c, rd, ...)")
@click.option("--from", "start", type=float, required=True, help="first value")
@click.option("--to", "stop", type=float, required=True, help="last value")
@click.option("--num", type=int, default=101, show_default=True, help="number of values")
@click.option("--t-end", type=float, default=30.0, show_default=True, help="simulated time [s]")
@click.option("--n-last", type=int, default=16, show_default=True,
              help="post-impact values kept per value")
@click.option("--mode", type=click.Choice(["restart", "carry"]), default="restart",
              show_default=True, help="restart from the paper's start, or carry the last state")
@click.option("--direction", type=click.Choice(["forward", "backward", "both"]),
              default="forward", show_default=True, help="sweep direction(s) with --mode carry")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option("--plot", type=click.Path(dir_okay=False), help="write the diagram here")
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False), help="write the table here")
def bifurcation(**kw: Any) -> None:
    """Brute-force bifurcation diagram, as in the paper."""
    from .gait import bifurcation_diagram

    params = params_from(kw)
    if kw["num"] < 1:
        raise ParameterError(f"num: expected an integer >= 1, received {kw['num']!r}")
    if kw["num"] > 1 and kw["start"] == kw["stop"]:
        raise ParameterError(f"--from/--to: expected two different values for --num "
                             f"{kw['num']}, received {kw['start']!r} twice")
    _check_range(params, kw["param"], kw["start"], kw["stop"])
    values = np.linspace(kw["start"], kw["stop"], kw["num"])
    df = bifurcation_diagram(kw["param"], values, base=params, t_end=kw["t_end"],
                             n_last=kw["n_last"], mode=kw["mode"], direction=kw["direction"],
                             progress=not kw["as_json"])
    if kw["plot"]:
        from .plots import plot_bifurcation
        plot_bifurcation(df, kw["param"], kw["plot"])
    if kw["csv_path"]:
        df.to_csv(kw["csv_path"], index=False)
    n = kw["n_last"]
    rows = [{"value": float(r[kw["param"]]), "sweep": r["sweep"], "class": r["class"],
             "status": r["status"],
             "period": None if r["class"] in ("none",) or not r["class"].startswith("period")
             else int(r["period"]),
             "th1dot_plus": [r[f"th1dot_plus_{j}"] for j in range(n)],
             "step_period": [r[f"step_period_{j}"] for j in range(n)],
             "t1_minus_t2": [r[f"t1_minus_t2_{j}"] for j in range(n)]}
            for _, r in df.iterrows()]
    if kw["as_json"]:
        click.echo(json.dumps(_jsonable({"param": kw["param"], "values": rows,
                                         "params": params.to_dict()})))
        return
    counts = df["class"].value_counts()
    click.echo(f"{len(df)} values of {kw['param']} in [{kw['start']:g}, {kw['stop']:g}]: "
               + ", ".join(f"{k} {v}" for k, v in counts.items()))
    for r in rows:
        click.echo(f"{r['value']:>10.5f} {r['sweep']:>8} {r['class']:>10}  th1dot+ "
                   + " ".join(f"{v:.4f}" for v in r["th1dot_plus"][-4:]))


@cli.command()
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="paper",
              show_default=True, help="output folder (figures, data, report)")
@click.option("--quick", is_flag=True, help="slope step 0.01 instead of 0.001 (for tests)")
def paper(out_dir: str, quick: bool) -> None:
    """Regenerate every figure of the paper, the analyses beyond it and the claims report."""
    from .experiments.paper import run_paper

    o = run_paper(out_dir, quick=quick, progress=True)
    click.echo(f"wrote {len(o.files)} files to {out_dir}/ in {o.timings['total']:.1f} s; "
               f"open {out_dir}/report.html")


@cli.command()
@model_options
@click.option("--out", type=click.Path(dir_okay=False), default="walk.gif", show_default=True,
              help="output file: .gif (Pillow) or .mp4 (ffmpeg from imageio-ffmpeg)")
@click.option("--seconds", type=float, default=4.0, show_default=True,
              help="length of the animation [s] (played in real time)")
@click.option("--fps", type=int, default=25, show_default=True, help="frames per second")
@click.option("--start", type=float, default=0.0, show_default=True,
              help="simulated time of the first frame [s]")
def animate(**kw: Any) -> None:
    """Animate the walker (all legs and feet, the slope, the contact point, the time)."""
    from .animation import animate as run

    params = params_from(kw)
    path = run(params, kw["out"], seconds=kw["seconds"], fps=kw["fps"], start=kw["start"])
    click.echo(f"wrote {path}")


def _sweep_options(f: Callable) -> Callable:
    """Every model parameter as a grid specification: a value, v1,v2,... or a:b:step."""
    for name in reversed(Params.field_names()):
        f = click.option(f"--{name.replace('_', '-')}", name, default=None, metavar="SPEC",
                         help=f"{name}: a value, a list v1,v2 or start:stop:step")(f)
    return f


@cli.command()
@_sweep_options
@click.option("--grid", "grid_file", type=click.Path(dir_okay=False),
              help="TOML file with [grid] (name = spec) and optional [settings]")
@click.option("--t-end", type=float, default=None, help="simulated time per point [s] (30)")
@click.option("--transient", type=float, default=None, help="transient [s] (20)")
@click.option("--n-last", type=int, default=None, help="last steps kept per point (8)")
@click.option("--rtol", type=float, default=None, help="relative tolerance (1e-6)")
@click.option("--atol", type=float, default=None, help="absolute tolerance (1e-6)")
@click.option("--max-step", type=float, default=None, help="largest step [s] (1e-3)")
@click.option("--store", type=click.Path(file_okay=False), help="Zarr store (resumable)")
@click.option("--chunk-points", type=int, default=256, show_default=True,
              help="points per task (and per Zarr chunk)")
@click.option("--workers", type=int, default=None, help="threads of the local backend (all)")
@click.option("--scheduler", default=None, help="address of an existing Dask scheduler")
@click.option("--dask-workers", type=int, default=None,
              help="start a local Dask cluster with this many worker processes")
@click.option("--status", "status_store", type=click.Path(file_okay=False), default=None,
              help="only print how many points of STORE are done")
@click.option("--json", "as_json", is_flag=True, help="print the summary as JSON")
def sweep(**kw: Any) -> None:
    """Sweep any parameters over a grid, on all cores or on Dask, into a Zarr store."""
    from .sweeps import load_grid_file, parse_grid, run_sweep, sweep_status

    if kw["status_store"]:
        st = sweep_status(kw["status_store"])
        if kw["as_json"]:
            click.echo(json.dumps(st))
        else:
            click.echo(f"{st['done']} of {st['total']} points done "
                       f"({100 * st['done'] / max(st['total'], 1):.1f} %); status: "
                       + (", ".join(f"{k} {v}" for k, v in st["status"].items()) or "-"))
        return
    specs = {n: kw[n] for n in Params.field_names() if kw[n] is not None}
    settings: dict[str, Any] = {}
    if kw["grid_file"]:
        data = load_grid_file(kw["grid_file"])
        for n, v in data["grid"].items():
            specs.setdefault(n, v)
        settings = dict(data.get("settings", {}))
        allowed = {"t_end", "transient", "n_last", "rtol", "atol", "max_step"}
        if set(settings) - allowed:
            raise ParameterError(f"grid file [settings]: expected keys among "
                                 f"{', '.join(sorted(allowed))}, received "
                                 f"{sorted(set(settings) - allowed)}")
    for k in ("t_end", "transient", "n_last", "rtol", "atol", "max_step"):
        if kw[k] is not None:
            settings[k] = kw[k]
    for k, v in settings.items():
        want_int = k == "n_last"
        if isinstance(v, bool) or not isinstance(v, int if want_int else (int, float)):
            raise ParameterError(f"{k}: expected {'an integer' if want_int else 'a number'}, "
                                 f"received {v!r}")
    from .sim.options import PeriodOptions, SolverOptions

    dims, fixed = parse_grid(specs)
    solver = SolverOptions(rtol=settings.get("rtol", 1e-6), atol=settings.get("atol", 1e-6),
                           max_step=settings.get("max_step", 1e-3))
    period = PeriodOptions(transient=settings.get("transient", 20.0))
    if kw["scheduler"] and kw["dask_workers"]:
        raise ParameterError("--scheduler and --dask-workers: expected one of them, received both")
    backend = "dask" if (kw["scheduler"] or kw["dask_workers"]) else "local"
    t0 = time.perf_counter()
    try:
        ds = run_sweep(dims, fixed=fixed, t_end=settings.get("t_end", 30.0),
                       n_last=int(settings.get("n_last", 8)), solver=solver, period=period,
                       store=kw["store"], backend=backend, scheduler=kw["scheduler"],
                       dask_workers=kw["dask_workers"], chunk_points=kw["chunk_points"],
                       workers=kw["workers"], progress=not kw["as_json"])
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM (exit_code 143)
        click.echo("interrupted; run the same command again to resume"
                   + ("" if kw["store"] else " (with --store to keep the results)"), err=True)
        raise SystemExit(getattr(exc, "exit_code", 130))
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
    click.echo(f"{summary['points']} points ({' x '.join(f'{d} {n}' for d, n in summary['dims'].items())}), "
               f"{summary['blocks_computed']} blocks computed in {summary['seconds']:.1f} s")
    click.echo("status: " + ", ".join(f"{k} {v}" for k, v in summary["status"].items()))
    click.echo("period (walking points): " + ", ".join(f"{k} {v}" for k, v in summary["period"].items()))
    if kw["store"]:
        click.echo(f"store: {kw['store']} (open with rimless.load_sweep or xarray.open_zarr)")


@cli.command(name="plot-sweep")
@click.argument("store", type=click.Path(file_okay=False, exists=True))
@click.option("--x", "xdim", required=True, help="dimension on the x axis")
@click.option("--y", "ydim", required=True, help="dimension on the y axis")
@click.option("--sel", multiple=True, help="DIM=VALUE for the other dimensions (nearest)")
@click.option("--out", default="sweep.png", show_default=True, type=click.Path(dir_okay=False))
def plot_sweep(store: str, xdim: str, ydim: str, sel: tuple[str, ...], out: str) -> None:
    """Heat maps of the period class and the speed over two dimensions of a sweep."""
    from .plots import plot_sweep_maps
    from .sweeps import load_sweep

    if Path(out).suffix.lower() not in (".png", ".pdf", ".svg"):
        raise ParameterError(f"--out: expected a .png, .pdf or .svg file, received {out!r}")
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
        try:
            picks[d] = float(v)
        except ValueError:
            raise ParameterError(f"--sel: expected a number for {d}, received {v!r}") from None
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


def main(argv: list[str] | None = None) -> int:
    """Entry point: bad input gives one line on stderr and exit code 2, no traceback."""
    try:
        cli.main(args=argv, prog_name="rimless", standalone_mode=False)
    except (ParameterError, click.UsageError) as exc:
        msg = exc.format_message() if isinstance(exc, click.ClickException) else str(exc)
        click.echo(f"error: {' '.join(msg.split())}", err=True)
        return 2
    except click.exceptions.Abort:
        click.echo("aborted", err=True)
        return 130
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except click.ClickException as exc:
        click.echo(f"error: {' '.join(exc.format_message().split())}", err=True)
        return exc.exit_code
    return 0


if __name__ == "__main__":
    sys.exit(main())
