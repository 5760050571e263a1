"""Command line: ``rimless simulate`` (more commands build on the same option groups)."""

from __future__ import annotations

import dataclasses
import json
import math
import sys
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
