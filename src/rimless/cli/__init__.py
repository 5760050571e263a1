"""Command line: ``rimless simulate``, ``orbit``, ``continue``, ``bifurcation``, ``sweep``,
``plot-sweep``, ``paper`` and ``animate``, on shared option groups.

Everything the user typed is checked while the command line is parsed (output paths
included), so bad input fails in about a second, before the compiled engine is loaded and
before any computation."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

import click
import numpy as np

from rimless.hybrid.params import ParameterError
from rimless.models.compliant.params import ANKLE, CONTACT, IMPACT_MASS, IMPACT_VELOCITY, STABILISATION, Params
from rimless.hybrid.options import MAX_PERIOD

__all__ = ["main", "cli", "EXIT_OK", "EXIT_FAILED", "EXIT_BAD_INPUT"]

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130

# The post-impact section, one name everywhere (JSON keys, CSV columns).
SECTION = ("th1_plus", "th1dot_plus", "th2dot_plus")
# Post-impact values kept per parameter value: two periods of the longest period looked
# for (p_max = 8), on every command that keeps them.
N_LAST = 16
# n_last values are kept per point in some 8 columns of 8 B each: more than 10^4 steps is
# far beyond any period (p_max 8) and only costs memory (0.6 MB per point).
MAX_N_LAST = 10_000
# The animation simulates start + seconds and draws one frame every 1/fps s: 10^5 frames
# are over an hour of animation at 25 fps and hours of drawing.
MAX_FRAMES = 100_000
MAX_ANIMATION_TIME = 3600.0  # [s] simulated before and during the animation
PLOT_SUFFIXES = (".png", ".pdf", ".svg")
PAPER_MARKER = "run.json"  # written last by ``rimless paper`` into its output folder


class AnalysisFailed(click.ClickException):
    """The analysis ran but gave no answer (Newton did not converge, a continuation
    stopped at its first point): one line on stderr, exit code 1."""

    exit_code = EXIT_FAILED


def _first_existing(path: Path) -> Path:
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _check_writable_folder(folder: Path) -> str | None:
    """Why files cannot be created in ``folder`` (None if they can); creates nothing that
    stays (an anonymous temporary file)."""
    if not folder.exists():
        above = _first_existing(folder)
        if above.exists() and not above.is_dir():
            return f"{str(above)!r} is a file, not a folder"
        return f"the folder {str(folder)!r} does not exist (rimless creates no folders)"
    if not folder.is_dir():
        return f"{str(folder)!r} is a file, not a folder"
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        return f"cannot write into {str(folder)!r} ({exc.strerror or type(exc).__name__})"
    return None


class OutputPath(click.ParamType):
    """An output path, checked when the command line is parsed.

    ``kind="file"``: a file with one of ``suffixes`` in an existing, writable folder; an
    existing file is replaced only with ``--force``. ``kind="store"``: a sweep store (a
    folder), resumed when it exists. ``kind="folder"``: the paper's output folder; an
    existing one is refreshed when it holds an earlier ``rimless paper`` output (its
    ``run.json``) or is empty, otherwise only with ``--force``.
    """

    name = "path"

    def __init__(self, kind: str = "file", suffixes: tuple[str, ...] = ()):
        self.kind, self.suffixes = kind, suffixes

    def convert(self, value: Any, param, ctx) -> str:
        path = Path(os.fspath(value))
        force = bool(ctx and ctx.params.get("force"))
        if str(value) == "":
            self.fail("expected a path, received ''", param, ctx)
        if self.suffixes and path.suffix.lower() not in self.suffixes:
            names = ", ".join(self.suffixes[:-1]) + " or " if len(self.suffixes) > 1 else ""
            self.fail(f"expected a {names}{self.suffixes[-1]} file, received {str(value)!r}",
                      param, ctx)
        why = _check_writable_folder(path.absolute().parent)
        if why:
            self.fail(f"{str(value)!r}: {why}", param, ctx)
        if path.exists() or path.is_symlink():
            if self.kind == "file":
                if path.is_dir():
                    self.fail(f"{str(value)!r} is a folder, expected a file name", param, ctx)
                if not force:
                    self.fail(f"{str(value)!r} exists; pass --force to overwrite it",
                              param, ctx)
            elif not path.is_dir():
                self.fail(f"{str(value)!r} is a file, expected a folder", param, ctx)
            elif (self.kind == "folder" and not force and any(path.iterdir())
                  and not (path / PAPER_MARKER).is_file()):
                self.fail(f"{str(value)!r} is a folder with other files (no {PAPER_MARKER} "
                          "of an earlier rimless paper); pass --force to write into it",
                          param, ctx)
        return str(value)


def force_option(f: Callable) -> Callable:
    """``--force``, parsed before the output paths that consult it."""
    return click.option("--force", is_flag=True, is_eager=True,
                        help="overwrite existing output files")(f)


def plot_option(f: Callable) -> Callable:
    return click.option("--plot", type=OutputPath("file", PLOT_SUFFIXES),
                        help="write the figure here (.png, .pdf or .svg)")(f)


def csv_option(f: Callable) -> Callable:
    return click.option("--csv", "csv_path", type=OutputPath("file", (".csv",)),
                        help="write the table here (.csv)")(f)


def json_option(f: Callable) -> Callable:
    return click.option("--json", "as_json", is_flag=True, help="print one JSON object")(f)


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


# Options of every command that classifies gaits: (option, key, type, default, help).
_ANALYSIS_OPTIONS: list[tuple[str, str, Any, Any, str]] = [
    ("--t-end", "t_end", float, 30.0, "simulated time [s]"),
    ("--transient", "transient", float, 20.0, "time discarded before the gait is classified [s]"),
    ("--p-max", "p_max", int, 8, "largest period looked for"),
    ("--period-tol", "period_tol", float, 1e-6,
     "a period holds when |s_{k+p} - s_k| <= tol (1 + |s_k|) over the last 3 p-max steps"),
    ("--max-extension", "max_extension", float, 30.0,
     "most time run past --t-end while the tail still contracts [s]"),
    ("--rtol", "rtol", float, 1e-6, "relative tolerance of the integrator"),
    ("--atol", "atol", float, 1e-6, "absolute tolerance of the integrator"),
    ("--max-step", "max_step", float, 1e-3, "largest integration step [s]"),
]


def analysis_options(confirm: bool | None, t_end: bool = True, merge: bool = False):
    """Add the gait-classification and integrator options (``_ANALYSIS_OPTIONS``) and, when
    ``confirm`` is not None, ``--confirm/--no-confirm`` with that default. ``t_end``: also
    ``--t-end``. ``merge``: defaults None (the command merges them with other settings; the
    help still shows the default)."""
    def deco(f: Callable) -> Callable:
        if confirm is not None:
            f = click.option("--confirm/--no-confirm", "confirm",
                             default=None if merge else confirm, show_default=not merge,
                             help="confirm the period by shooting (Newton on P^p)"
                             + (f" ({'confirm' if confirm else 'no-confirm'})" if merge
                                else ""))(f)
        for opt, key, typ, default, hlp in reversed(_ANALYSIS_OPTIONS):
            if key == "t_end" and not t_end:
                continue
            f = click.option(opt, key, type=typ, default=None if merge else default,
                             show_default=not merge,
                             help=hlp + (f" ({default:g})" if merge else ""))(f)
        return f
    return deco


def analysis_from(kw: dict[str, Any]):
    """Pop the analysis options out of ``kw``: (t_end, SolverOptions, PeriodOptions); a
    missing or None value takes its default."""
    from rimless.hybrid.options import PeriodOptions, SolverOptions

    v = {key: kw.pop(key, None) for _, key, _, _, _ in _ANALYSIS_OPTIONS}
    v = {k: (d if v[k] is None else v[k]) for _, k, _, d, _ in _ANALYSIS_OPTIONS}
    solver = SolverOptions(rtol=v["rtol"], atol=v["atol"], max_step=v["max_step"])
    period = PeriodOptions(transient=v["transient"], p_max=v["p_max"], tol=v["period_tol"],
                           max_extension=v["max_extension"], confirm=kw.pop("confirm", None))
    return v["t_end"], solver, period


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


_STEP_KEYS = ("t", *SECTION, "step_period", "step_length", "step_speed", "r_min", "r_max",
              "normal_force_min", "friction_ratio_max", "off_linear", "t1", "t2",
              "t2_boundary", "t_pe_peak", "impact_loss")


def _gait_dict(g) -> dict[str, Any] | None:
    """A GaitClass as JSON (the multiplier as [re, im])."""
    if g is None:
        return None
    d = dataclasses.asdict(g)
    d["multiplier"] = None if g.multiplier is None else [g.multiplier.real, g.multiplier.imag]
    return d


def result_to_dict(res) -> dict[str, Any]:
    """The JSON form of a simulation result (NaN becomes null); each step carries the
    post-impact section (``th1_plus`` [rad], ``th1dot_plus``, ``th2dot_plus`` [rad/s])."""
    s = res.steps
    cols = {k: s[k] for k in _STEP_KEYS if k not in SECTION}
    cols.update({k: s.section[:, j] for j, k in enumerate(SECTION)})
    steps = [{k: cols[k][i] for k in _STEP_KEYS} for i in range(s.n)]
    return _jsonable({
        "status": res.status.value, "reason": res.reason, "period": res.period,
        "period_reason": res.period_reason, "engine": res.engine, "t_final": res.t_final,
        "gait": _gait_dict(res.gait),
        "params": res.params.to_dict(), "solver": dataclasses.asdict(res.solver), "steps": steps,
    })


def _section(state) -> dict[str, float]:
    """A post-impact section point as {th1_plus, th1dot_plus, th2dot_plus}."""
    return {k: float(v) for k, v in zip(SECTION, state)}


def _write_csv(path: str | None, rows: list[dict[str, Any]]) -> None:
    """The rows as a CSV table (columns in first-seen order; blank where a row has none)."""
    if not path:
        return
    import pandas as pd

    pd.DataFrame(rows).to_csv(path, index=False)


def _summary(res) -> str:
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
            f"step speed       {res.last_period_mean('step_speed'):.6f} m/s" + over,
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
    """Passive dynamic walking of a rimless wheel with compliant feet.

    \b
    Exit codes:
      0    done; a walker that falls or scuffs is a result, printed with its status
      1    the analysis failed (Newton did not converge, a continuation stopped at
           its first point) or an unexpected error; one line on stderr
      2    bad input; one line on stderr, before any computation
      130  interrupted
    Output paths are checked before any computation; an existing output file is
    replaced only with --force; no folder is created but the one named by sweep
    --store or paper --out.
    """


@cli.command()
@model_options
@analysis_options(confirm=True)
@click.option("--initial-rate", type=float, default=5.0, show_default=True,
              help="initial th1dot of the double-support start [rad/s]")
@click.option("--engine", type=click.Choice(["fast", "scipy"]), default="fast",
              show_default=True, help="integrator: fast (compiled) or scipy (reference path)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def simulate(**kw: Any) -> None:
    """Simulate from the paper's double-support start and summarise the gait."""
    from rimless.hybrid.simulate import simulate as run

    params = params_from(kw)
    t_end, solver, period = analysis_from(kw)
    res = run(params, t_end, engine=kw["engine"], solver=solver, period=period,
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


def _check_period(ctx, param, value: int | None) -> int | None:
    """The period of an orbit: 1 .. MAX_PERIOD (each map evaluation integrates p steps)."""
    if value is not None and not 1 <= value <= MAX_PERIOD:
        raise ParameterError(f"period: expected an integer >= 1 and <= {MAX_PERIOD}, "
                             f"received {value!r}")
    return value


@cli.command()
@model_options
@click.option("--period", type=int, default=None, callback=_check_period,
              help="period p of the orbit, at most 10^4, p steps per map evaluation "
                   "(default: the period the brute-force run settles on)")
@analysis_options(confirm=None)
@json_option
@csv_option
@force_option
def orbit(**kw: Any) -> None:
    """Periodic orbit by Newton shooting, its Floquet multipliers and stability.

    Without --period, the period is the one the brute-force run (--t-end, extended while
    its tail contracts) has or converges to. Exit 1, with the reason, when there is none
    or Newton does not converge."""
    from rimless.analysis import CompliantStepMap, find_orbit

    params = params_from(kw)
    t_end, solver, period = analysis_from(kw)
    m = CompliantStepMap(params)
    out: dict[str, Any] = {"period": kw["period"], "coords": list(SECTION),
                           "fixed_point": None, "multipliers": [], "stable": False,
                           "params": params.to_dict()}
    run = m.brute_force(t_end, solver, period)
    gait = run.gait
    out["brute_force"] = (f"{run.status.value}: " + (gait.describe(run.t_final) if gait
                                                      else run.reason))
    p = kw["period"] or (gait.candidate if gait else None)
    if run.steps.n == 0 or (gait is None and kw["period"] is None):
        out.update(status="no_start", reason=f"the brute-force run failed ({run.reason})"
                   + ("; give --period to search from its last step" if run.steps.n else ""))
    elif p is None:
        out.update(status="no_period", reason=f"the brute-force run settles on no period "
                   f"({gait.describe(run.t_final)}); give --period")
    else:
        o = find_orbit(m, run.steps.section[-1], p)
        out.update(status=o.status, reason=o.reason, period=p,
                   newton_residuals=list(o.residuals))
        if o.converged:
            out.update(fixed_point=o.fixed_point.tolist(),
                       multipliers=_complex_list(o.multipliers), stable=o.stable,
                       spectral_radius=o.spectral_radius, minimal_period=o.minimal_period,
                       orbit=None if o.orbit is None else o.orbit.tolist())
    _orbit_csv(kw["csv_path"], out)
    if kw["as_json"]:
        click.echo(json.dumps(_jsonable(out)))
    else:
        click.echo(f"status        {out['status']}  ({out['reason']})")
        if out["fixed_point"] is not None:
            click.echo(f"period        {out['period']}")
            for j, pt in enumerate(out["orbit"] or [out["fixed_point"]]):
                click.echo(("fixed point   " if j == 0 else "              ")
                           + ", ".join(f"{c} = {v:.8f}" for c, v in zip(out["coords"], pt)))
            click.echo("multipliers   " + ", ".join(
                f"{re:.6f}{im:+.6f}j" if abs(im) > 0 else f"{re:.6f}"
                for re, im in out["multipliers"]))
            click.echo(f"stable        {'yes' if out['stable'] else 'no'} (spectral radius "
                       f"{out['spectral_radius']:.6f})")
    if out["status"] != "converged":
        raise AnalysisFailed(f"no periodic orbit: {out['status']} ({out['reason']})")


def _orbit_csv(path: str | None, out: dict[str, Any]) -> None:
    """``orbit --csv``: one row per point of a converged orbit (orbit_point 0 .. p-1), with
    the section and the multipliers as mu<j>_re, _im, _abs; no file when there is no orbit."""
    if not path or out["status"] != "converged":
        return
    from rimless.analysis.orbits import multiplier_columns

    mu = [complex(re, im) for re, im in out["multipliers"]]
    _write_csv(path, [{"period": out["period"], "orbit_point": j, **_section(pt),
                       "stable": out["stable"], "spectral_radius": out["spectral_radius"],
                       **multiplier_columns(mu)}
                      for j, pt in enumerate(out.get("orbit") or [out["fixed_point"]])])


class _Progress:
    """A tqdm bar on stderr, opened at the first update: a command refused by the
    analysis's own checks prints its one error line and nothing else."""

    def __init__(self, desc: str, unit: str = "pt"):
        self.desc, self.unit, self.bar = desc, unit, None

    def update(self, n: int = 1) -> None:
        if self.bar is None:
            from tqdm.auto import tqdm

            self.bar = tqdm(desc=self.desc, unit=self.unit)
        self.bar.update(n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


@cli.command(name="continue")
@model_options
@click.option("--param", required=True, help="parameter to continue in (slope, k, c, rd, ...)")
@click.option("--from", "start", type=float, required=True, help="first value")
@click.option("--to", "stop", type=float, required=True, help="last value")
@click.option("--period", type=int, default=1, show_default=True, callback=_check_period,
              help="period of the orbit (at most 10^4)")
@click.option("--max-points", type=int, default=200, show_default=True,
              help="most points per branch")
@json_option
@csv_option
@plot_option
@force_option
def continue_(**kw: Any) -> None:
    """Pseudo-arclength continuation of a periodic orbit, with its bifurcation points.

    The table (--csv) has one row per point of every orbit on the branch (orbit_point
    0 .. p-1) and one per bifurcation point (kind fold or period-doubling), with the
    section th1_plus, th1dot_plus, th2dot_plus and the multipliers mu1 (largest) ...
    as _re, _im and _abs columns. Exit code 1 when the branch stops at its first point.
    """
    from rimless.analysis import CompliantStepMap, continue_orbit
    from rimless.analysis.orbits import multiplier_columns

    params = params_from(kw)
    param = kw["param"]
    _check_range(params, param, kw["start"], kw["stop"])
    bar = None if kw["as_json"] else _Progress(f"continuation in {param}")
    try:
        br = continue_orbit(CompliantStepMap(params), param, kw["start"], kw["stop"],
                            period=kw["period"], max_points=kw["max_points"],
                            progress=None if bar is None else bar.update)
    finally:
        if bar is not None:
            bar.close()
    points, bifs, rows = [], [], []
    for bi, b in enumerate(br.all_branches()):
        for pt in b.points:
            orbit_pts = pt.orbit if pt.orbit is not None else pt.state[None, :]
            points.append({"branch": bi, "period": pt.period, "value": pt.value,
                           param: pt.value, **_section(pt.state), "state": pt.state.tolist(),
                           "orbit": [_section(o) for o in orbit_pts],
                           "multipliers": _complex_list(pt.multipliers), "stable": pt.stable})
            rows += [{"branch": bi, "kind": "point", "period": pt.period, param: pt.value,
                      "orbit_point": j, **_section(o), "stable": pt.stable,
                      "spectral_radius": float(np.max(np.abs(pt.multipliers))),
                      **multiplier_columns(pt.multipliers)} for j, o in enumerate(orbit_pts)]
        for x in b.bifurcations:
            bifs.append({"branch": bi, "type": x.type, "value": x.value, "period": x.period,
                         **_section(x.state), "state": x.state.tolist(),
                         "multipliers": _complex_list(x.multipliers)})
            rows.append({"branch": bi, "kind": x.type, "period": x.period, param: x.value,
                         "orbit_point": 0, **_section(x.state),
                         "spectral_radius": float(np.max(np.abs(x.multipliers))),
                         **multiplier_columns(x.multipliers)})
    _write_csv(kw["csv_path"], rows)
    out = {"param": param, "status": br.status, "reason": br.reason, "points": points,
           "bifurcations": bifs, "params": params.to_dict()}
    if kw["as_json"]:
        click.echo(json.dumps(_jsonable(out)))
    else:
        if points:
            click.echo(f"{'branch':>6} {'period':>6} {param:>12} {'th1dot_plus':>12} "
                       f"{'|mu1|':>10} stable")
        for pt in points:
            rho = max(np.hypot(*m) for m in pt["multipliers"])
            click.echo(f"{pt['branch']:>6} {pt['period']:>6} {pt['value']:>12.6f} "
                       f"{pt['th1dot_plus']:>12.6f} {rho:>10.6f} "
                       f"{'yes' if pt['stable'] else 'no'}")
        for b in bifs:
            click.echo(f"{b['type']} of the period-{b['period']} branch at "
                       f"{param} = {b['value']:.8g}")
        click.echo(f"stopped: {br.status} ({br.reason})")
    if kw["plot"] and points:
        from rimless.plotting.figures import plot_branch
        plot_branch(br, kw["plot"])
    if br.status == "no_start" or len(br.points) < 2:
        raise AnalysisFailed(f"the continuation stopped at its first point: {br.reason}")


def _check_n_last(ctx, param, value: int | None) -> int | None:
    """Post-impact values kept per point: 1 .. MAX_N_LAST."""
    if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                              or not 1 <= value <= MAX_N_LAST):
        raise ParameterError(f"n_last: expected an integer >= 1 and <= {MAX_N_LAST}, "
                             f"received {value!r}")
    return value


def n_last_option(f: Callable) -> Callable:
    return click.option("--n-last", type=int, default=N_LAST, show_default=True,
                        callback=_check_n_last,
                        help=f"post-impact values kept per point (at most {MAX_N_LAST}, "
                             "far beyond any period)")(f)


def _diagram_values(param: str, spec: str | None, start: float | None, stop: float | None,
                    num: int) -> list:
    """The values of a one-parameter diagram: ``--values SPEC`` (the grid syntax of
    ``sweep``) or ``--from``/``--to``/``--num`` (evenly spaced, both ends included)."""
    from rimless.sweeps.grid import MAX_VALUES, parse_values

    if spec is not None:
        if start is not None or stop is not None:
            raise ParameterError("--values and --from/--to: expected one of them, "
                                 "received both")
        values = parse_values(param, spec)
        if any(isinstance(v, (str, bool)) for v in values):
            raise ParameterError(f"param: expected a numeric parameter for a diagram, received "
                                 f"{param!r} with values {values!r}")
        return sorted(values)
    if start is None or stop is None:
        raise ParameterError("values: expected --values SPEC or both --from and --to, "
                             "received neither")
    if not 1 <= num <= MAX_VALUES:
        raise ParameterError(f"num: expected an integer >= 1 and <= {MAX_VALUES}, "
                             f"received {num!r}")
    if num > 1 and start == stop:
        raise ParameterError(f"--from/--to: expected two different values for --num "
                             f"{num}, received {start!r} twice")
    return np.linspace(start, stop, num).tolist()


@cli.command()
@model_options
@click.option("--param", required=True, help="parameter to sweep (slope, k, c, rd, ...)")
@click.option("--values", "spec", metavar="SPEC", default=None,
              help="values: start:stop:step (stop included within round-off) or v1,v2,...")
@click.option("--from", "start", type=float, default=None, help="first value (with --to)")
@click.option("--to", "stop", type=float, default=None, help="last value (with --from)")
@click.option("--num", type=int, default=101, show_default=True,
              help="number of values from --from to --to")
@analysis_options(confirm=False)
@n_last_option
@click.option("--mode", type=click.Choice(["restart", "carry"]), default="restart",
              show_default=True, help="restart from the paper's start, or carry the last state")
@click.option("--direction", type=click.Choice(["forward", "backward", "both"]),
              default="forward", show_default=True, help="sweep direction(s) with --mode carry")
@json_option
@csv_option
@plot_option
@force_option
def bifurcation(**kw: Any) -> None:
    """Brute-force bifurcation diagram, as in the paper.

    The values are --values SPEC (as in sweep: start:stop:step or v1,v2,...) or
    --from/--to/--num; at most 10^6. The table (--csv) has one row per value and sweep
    direction: the parameters, status, class, and the last n_last post-impact values
    th1_plus_j, th1dot_plus_j, th2dot_plus_j (j = 0 oldest) and the step times.
    """
    from rimless.analysis import bifurcation_diagram

    params = params_from(kw)
    param = kw["param"]
    if param not in Params.field_names():
        raise ParameterError(f"param: expected one of {', '.join(Params.field_names())}, "
                             f"received {param!r}")
    values = _diagram_values(param, kw["spec"], kw["start"], kw["stop"], kw["num"])
    _check_range(params, param, min(values), max(values))
    t_end, solver, period = analysis_from(kw)
    df = bifurcation_diagram(param, values, base=params, t_end=t_end,
                             n_last=kw["n_last"], mode=kw["mode"], direction=kw["direction"],
                             solver=solver, period=period, progress=not kw["as_json"])
    if kw["csv_path"]:
        df.to_csv(kw["csv_path"], index=False)
    n = kw["n_last"]
    rows = [{"value": float(r[param]), "sweep": r["sweep"], "class": r["class"],
             "status": r["status"],
             "period": int(r["period"]) if str(r["class"]).startswith("period-") else None,
             **{k: [r[f"{k}_{j}"] for j in range(n)] for k in SECTION},
             "step_period": [r[f"step_period_{j}"] for j in range(n)],
             "t1_minus_t2": [r[f"t1_minus_t2_{j}"] for j in range(n)]}
            for _, r in df.iterrows()]
    if kw["as_json"]:
        click.echo(json.dumps(_jsonable({"param": param, "values": rows,
                                         "params": params.to_dict()})))
    else:
        counts = df["class"].value_counts()
        click.echo(f"{len(df)} values of {param} in [{min(values):g}, {max(values):g}]: "
                   + ", ".join(f"{k} {v}" for k, v in counts.items()))
        for r in rows:
            click.echo(f"{r['value']:>10.5f} {r['sweep']:>8} {r['class']:>13}  th1dot_plus "
                       + " ".join(f"{v:.4f}" for v in r["th1dot_plus"][-4:]))
    if kw["plot"]:
        from rimless.plotting.figures import plot_bifurcation
        plot_bifurcation(df, param, kw["plot"])


@cli.command()
@click.option("--out", "out_dir", type=OutputPath("folder"), default="paper",
              show_default=True,
              help="output folder (figures, data, report); an existing one is refreshed "
                   f"when it is empty or holds an earlier paper's {PAPER_MARKER}, otherwise "
                   "only with --force")
@click.option("--quick", is_flag=True, help="slope step 0.01 instead of 0.001 (for tests)")
@analysis_options(confirm=False, t_end=False)
@force_option
def paper(out_dir: str, quick: bool, force: bool, **kw: Any) -> None:
    """Regenerate every figure of the paper, the analyses beyond it and the claims report.

    The gait options apply to every brute-force run (each keeps its own duration)."""
    from rimless.experiments.paper.run import run_paper

    _, solver, period = analysis_from(kw)
    o = run_paper(out_dir, quick=quick, progress=True, period=period, solver=solver)
    click.echo(f"wrote {len(o.files)} files to {out_dir}/ in {o.timings['total']:.1f} s; "
               f"open {out_dir}/report.html")


def _check_animation(kw: dict[str, Any]) -> None:
    """Sizes of an animation, before it simulates anything (bounds: MAX_FRAMES,
    MAX_ANIMATION_TIME)."""
    sec, fps, start = kw["seconds"], kw["fps"], kw["start"]
    if not (math.isfinite(sec) and sec > 0) or not (math.isfinite(start) and start >= 0):
        return  # animate() states the expected ranges
    if sec * fps > MAX_FRAMES:
        raise ParameterError(f"seconds: {sec:g} s at {fps} fps is {sec * fps:.3g} frames, "
                             f"expected at most {MAX_FRAMES}")
    if start + sec > MAX_ANIMATION_TIME:
        raise ParameterError(f"start + seconds: expected at most {MAX_ANIMATION_TIME:g} s of "
                             f"simulated time, received {start + sec:g} s")


@cli.command()
@model_options
@click.option("--out", type=OutputPath("file", (".gif", ".mp4")), default="walk.gif",
              show_default=True,
              help="output file: .gif (Pillow) or .mp4 (ffmpeg from imageio-ffmpeg)")
@click.option("--seconds", type=float, default=4.0, show_default=True,
              help=f"length of the animation [s] (played in real time; at most "
                   f"{MAX_FRAMES} frames, hours of drawing)")
@click.option("--fps", type=int, default=25, show_default=True, help="frames per second")
@click.option("--start", type=float, default=0.0, show_default=True,
              help=f"simulated time of the first frame [s] (start + seconds at most "
                   f"{MAX_ANIMATION_TIME:g} s)")
@force_option
def animate(**kw: Any) -> None:
    """Animate the walker (all legs and feet, the slope, the contact point, the time)."""
    from rimless.plotting.animation import animate as run

    params = params_from(kw)
    _check_animation(kw)
    path = run(params, kw["out"], seconds=kw["seconds"], fps=kw["fps"], start=kw["start"])
    click.echo(f"wrote {path}")


SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss")
SCHEDULER_TIMEOUT = 5.0  # [s] to reach the scheduler before anything is computed


def _check_scheduler(ctx, param, value: str | None) -> str | None:
    """A Dask scheduler address (tcp://HOST:PORT) that accepts a connection within
    SCHEDULER_TIMEOUT."""
    if value is None:
        return None
    import socket
    from urllib.parse import urlsplit

    u = urlsplit(value if "://" in value else f"tcp://{value}")
    try:
        port = u.port
    except ValueError:
        port = None
    if u.scheme not in SCHEDULER_SCHEMES or not u.hostname or port is None:
        raise ParameterError(f"scheduler: expected an address like tcp://HOST:PORT "
                             f"(schemes {', '.join(SCHEDULER_SCHEMES)}), received {value!r}")
    try:
        socket.create_connection((u.hostname, port), timeout=SCHEDULER_TIMEOUT).close()
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise ParameterError(f"scheduler {value!r}: no Dask scheduler reachable at "
                             f"{u.hostname}:{port} within {SCHEDULER_TIMEOUT:g} s "
                             f"({why})") from None
    return value


def _check_dask_workers(ctx, param, value: int | None) -> int | None:
    """A local cluster's processes: beyond 4 per core they add memory (~0.2 GB each) and
    no speed to a CPU-bound sweep (``--dask-workers 100000`` would start 10^5 processes)."""
    most = 4 * (os.cpu_count() or 1)
    if value is not None and not 1 <= value <= most:
        raise ParameterError(f"dask_workers: expected an integer >= 1 and <= {most} (4 per "
                             f"core), received {value!r}")
    return value


# [settings] keys of a grid file, and the sweep options that override them
_SETTINGS = ("n_last", "confirm") + tuple(key for _, key, _, _, _ in _ANALYSIS_OPTIONS)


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
@analysis_options(confirm=False, merge=True)
@click.option("--n-last", type=int, default=None, callback=_check_n_last,
              help=f"last steps kept per point ({N_LAST}; at most {MAX_N_LAST}, far "
                   "beyond any period)")
@click.option("--store", type=OutputPath("store"),
              help="Zarr store (a folder): created, or resumed when it exists with the same "
                   "settings")
@click.option("--chunk-points", type=int, default=256, show_default=True,
              help="points per task (and per Zarr chunk)")
@click.option("--workers", type=int, default=None, help="threads of the local backend (all)")
@click.option("--scheduler", default=None, callback=_check_scheduler,
              help="address tcp://HOST:PORT of an existing Dask scheduler")
@click.option("--dask-workers", type=int, default=None, callback=_check_dask_workers,
              help="start a local Dask cluster with this many worker processes (at most "
                   "4 per core)")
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
    _check_n_last(None, None, settings.get("n_last"))
    dims, fixed = parse_grid(specs)
    t_end, solver, period = analysis_from(dict(settings))
    if kw["scheduler"] and kw["dask_workers"]:
        raise ParameterError("--scheduler and --dask-workers: expected one of them, received both")
    backend = "dask" if (kw["scheduler"] or kw["dask_workers"]) else "local"
    t0 = time.perf_counter()
    try:
        ds = run_sweep(dims, fixed=fixed, t_end=t_end,
                       n_last=int(settings.get("n_last", N_LAST)), solver=solver, period=period,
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


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def main(argv: list[str] | None = None) -> int:
    """Entry point. Exit codes: 0 done, 1 the analysis failed or an unexpected error, 2 bad
    input, 130 interrupted; every error is one line on stderr, never a traceback (set
    RIMLESS_TRACEBACK=1 to see one for an unexpected error)."""
    try:
        cli.main(args=argv, prog_name="rimless", standalone_mode=False)
    except (ParameterError, click.UsageError) as exc:
        msg = exc.format_message() if isinstance(exc, click.ClickException) else str(exc)
        click.echo(f"error: {_one_line(msg)}", err=True)
        return EXIT_BAD_INPUT
    except (click.exceptions.Abort, KeyboardInterrupt):
        click.echo("aborted", err=True)
        return EXIT_INTERRUPTED
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except click.ClickException as exc:
        click.echo(f"error: {_one_line(exc.format_message())}", err=True)
        return exc.exit_code
    except MemoryError:
        click.echo("error: out of memory: a size beyond this machine that no check refused "
                   "(please report it)", err=True)
        return EXIT_FAILED
    except Exception as exc:  # noqa: BLE001 - reported in one line, exit 1
        if os.environ.get("RIMLESS_TRACEBACK"):
            raise
        click.echo(f"error: unexpected {type(exc).__name__}: {_one_line(exc) or '-'} "
                   "(a bug: please report it; RIMLESS_TRACEBACK=1 shows where)", err=True)
        return EXIT_FAILED
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
