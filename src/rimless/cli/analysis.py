"""``rimless orbit``, ``continue`` and ``bifurcation``: periodic orbits, their
continuation, and brute-force bifurcation diagrams, for any model."""

from __future__ import annotations

import json
from typing import Any

import click
import numpy as np

from rimless.cli._common import (
    AnalysisFailed,
    Progress,
    analysis_from,
    analysis_options,
    check_period,
    complex_list,
    csv_option,
    force_option,
    jacobian_option,
    json_option,
    jsonable,
    n_last_option,
    plot_option,
    refuse_varied_and_fixed,
    section_dict,
    section_keys,
    start_from,
    start_option,
    write_csv,
    write_frame,
)
from rimless.cli._models import model_command, params_from
from rimless.hybrid.params import ParameterError


def _check_param(params, name: str) -> None:
    """``name`` is a field of the model's params."""
    names = type(params).field_names()
    if name not in names:
        raise ParameterError(f"param: expected one of {', '.join(names)}, received {name!r}")


def _guess_from(m, param: str, value: float, period: int, start):
    """Newton's guess at ``param`` = ``value`` from ``--start``: the last section of the
    brute-force run from there (``StepMap.guess``); None (the analysis's own default,
    the run from the model's start) without --start. MapFailure: AnalysisFailed."""
    from rimless.analysis import MapFailure

    if start is None:
        return None
    try:
        return m.with_param(param, value).guess(period, start=start)[0]
    except MapFailure as exc:
        raise AnalysisFailed(f"the walker failed from --start: {exc.status.value} "
                             f"({exc.reason})") from None


def _check_range(params, name: str, start: float, stop: float) -> None:
    """A known parameter whose both ends are valid: checked before any work starts."""
    _check_param(params, name)
    params.replace(**{name: start})
    params.replace(**{name: stop})


@model_command()
@click.option("--period", type=int, default=None, callback=check_period,
              help="period p of the orbit, at most 10^4, p steps per map evaluation "
                   "(default: the period the brute-force run settles on)")
@start_option("where the brute-force run starts")
@analysis_options(confirm=None)
@jacobian_option
@json_option
@csv_option
@force_option
def orbit(**kw: Any) -> None:
    """Periodic orbit by Newton shooting, its Floquet multipliers and stability.

    Newton starts from the last step of a brute-force run (--t-end, the model's duration
    by default, extended while its tail contracts) from the model's start or --start;
    without --period, the period is the one that run has or converges to. Exit 1, with
    the reason, when there is none or Newton does not converge."""
    from rimless.analysis import StepMap, find_orbit

    spec, params = params_from(kw)
    keys = section_keys(spec.section_names)
    start = start_from(kw, spec)
    t_end, solver, period = analysis_from(kw, spec)
    m = StepMap(params, spec, jacobian_method=kw["jacobian_method"])
    out: dict[str, Any] = {"period": kw["period"], "coords": list(keys),
                           "fixed_point": None, "multipliers": [], "stable": False,
                           "jacobian": m.jacobian_method, "jacobian_note": m.jacobian_note,
                           "params": params.to_dict()}
    run = m.brute_force(t_end, solver, period, start=start)
    gait = run.gait
    out["brute_force"] = (f"{run.status.value}: " + (run.reason if gait.kind == "failed"
                                                      else gait.describe(run.t_final)))
    p = kw["period"] or gait.candidate
    if run.steps.n == 0 or (gait.kind == "failed" and kw["period"] is None):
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
                       multipliers=complex_list(o.multipliers), stable=o.stable,
                       spectral_radius=o.spectral_radius, minimal_period=o.minimal_period,
                       orbit=None if o.orbit is None else o.orbit.tolist())
    _orbit_csv(kw["csv_path"], out)
    if kw["as_json"]:
        click.echo(json.dumps(jsonable(out)))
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
    write_csv(path, [{"period": out["period"], "orbit_point": j,
                      **section_dict(out["coords"], pt), "stable": out["stable"],
                      "spectral_radius": out["spectral_radius"], **multiplier_columns(mu)}
                     for j, pt in enumerate(out.get("orbit") or [out["fixed_point"]])])


@model_command(name="continue")
@click.option("--param", required=True, help="parameter to continue in (slope, k, c, rd, ...)")
@click.option("--from", "start", type=float, required=True, help="first value")
@click.option("--to", "stop", type=float, required=True, help="last value")
@click.option("--period", type=int, default=1, show_default=True, callback=check_period,
              help="period of the orbit (at most 10^4)")
@click.option("--max-points", type=int, default=200, show_default=True,
              help="most points per branch")
@start_option("where the brute-force run at --from starts (Newton from its last step)")
@jacobian_option
@json_option
@csv_option
@plot_option
@force_option
def continue_(**kw: Any) -> None:
    """Pseudo-arclength continuation of a periodic orbit, with its bifurcation points.

    The table (--csv) has one row per point of every orbit on the branch (orbit_point
    0 .. p-1) and one per bifurcation point (kind fold, period-doubling,
    neimark-sacker, or nonsmooth: where the step's events change), with the
    section (the model's coordinates + _plus; the compliant wheel: th1_plus, th1dot_plus,
    th2dot_plus) and the multipliers mu1 (largest) ...
    as _re, _im and _abs columns. Exit code 1 when the branch stops at its first point.
    """
    from rimless.analysis import StepMap, continue_orbit
    from rimless.analysis.orbits import multiplier_columns

    spec, params = params_from(kw)
    keys = section_keys(spec.section_names)
    j = min(1, len(keys) - 1)  # the coordinate shown, as in the paper's branches: th1dot+
    param = kw["param"]
    refuse_varied_and_fixed("--param", param)
    _check_range(params, param, kw["start"], kw["stop"])
    m = StepMap(params, spec, jacobian_method=kw["jacobian_method"])
    guess = _guess_from(m, param, kw["start"], kw["period"], start_from(kw, spec))
    bar = None if kw["as_json"] else Progress(f"continuation in {param}")
    try:
        br = continue_orbit(m, param, kw["start"], kw["stop"], guess=guess,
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
                           param: pt.value, **section_dict(keys, pt.state),
                           "state": pt.state.tolist(),
                           "orbit": [section_dict(keys, o) for o in orbit_pts],
                           "multipliers": complex_list(pt.multipliers), "stable": pt.stable})
            rows += [{"branch": bi, "kind": "point", "period": pt.period, param: pt.value,
                      "orbit_point": j, **section_dict(keys, o), "stable": pt.stable,
                      "spectral_radius": float(np.max(np.abs(pt.multipliers))),
                      **multiplier_columns(pt.multipliers)} for j, o in enumerate(orbit_pts)]
        for x in b.bifurcations:
            bifs.append({"branch": bi, "type": x.type, "value": x.value, "period": x.period,
                         "bracket": x.bracket, "note": x.note,
                         **section_dict(keys, x.state), "state": x.state.tolist(),
                         "multipliers": complex_list(x.multipliers)})
            rows.append({"branch": bi, "kind": x.type, "period": x.period, param: x.value,
                         "orbit_point": 0, **section_dict(keys, x.state),
                         "spectral_radius": float(np.max(np.abs(x.multipliers))),
                         **multiplier_columns(x.multipliers)})
    write_csv(kw["csv_path"], rows)
    out = {"param": param, "status": br.status, "reason": br.reason, "points": points,
           "bifurcations": bifs, "params": params.to_dict()}
    if kw["as_json"]:
        click.echo(json.dumps(jsonable(out)))
    else:
        if points:
            click.echo(f"{'branch':>6} {'period':>6} {param:>12} {keys[j]:>12} "
                       f"{'|mu1|':>10} stable")
        for row in points:
            rho = max(np.hypot(*m) for m in row["multipliers"])
            click.echo(f"{row['branch']:>6} {row['period']:>6} {row['value']:>12.6f} "
                       f"{row[keys[j]]:>12.6f} {rho:>10.6f} "
                       f"{'yes' if row['stable'] else 'no'}")
        for bif in bifs:
            click.echo(f"{bif['type']} of the period-{bif['period']} branch at "
                       f"{param} = {bif['value']:.8g}")
        click.echo(f"stopped: {br.status} ({br.reason})")
    if kw["plot"] and points:
        from rimless.plotting.figures import plot_branch
        plot_branch(br, kw["plot"], coord=j, coord_name=spec.section_names[j])
    if br.status == "no_start" or len(br.points) < 2:
        raise AnalysisFailed(f"the continuation stopped at its first point: {br.reason}")


def _diagram_values(params, param: str, spec: str | None, start: float | None,
                    stop: float | None, num: int) -> list:
    """The values of a one-parameter diagram: ``--values SPEC`` (the grid syntax of
    ``sweep``) or ``--from``/``--to``/``--num`` (evenly spaced, both ends included)."""
    from rimless.sweeps.grid import MAX_VALUES, parse_values

    if spec is not None:
        if start is not None or stop is not None:
            raise ParameterError("--values and --from/--to: expected one of them, "
                                 "received both")
        values = parse_values(param, spec, type(params))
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


@model_command()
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
              show_default=True, help="restart from the model's start, or carry the last state")
@click.option("--direction", type=click.Choice(["forward", "backward", "both"]),
              default="forward", show_default=True,
              help="with --mode carry, the order the values are swept in: forward (from the "
                   "first value to the last), backward (from the last to the first) or both "
                   "(each, as two sweeps: coexisting gaits show as hysteresis)")
@json_option
@csv_option
@plot_option
@force_option
def bifurcation(**kw: Any) -> None:
    """Brute-force bifurcation diagram, as in the paper.

    The values are --values SPEC (as in sweep: start:stop:step or v1,v2,...) or
    --from/--to/--num; at most 10^6. The table (--csv) has one row per value and sweep
    direction: the parameters, status, class, and the last n_last post-impact values
    <coordinate>_plus_j (the compliant wheel: th1_plus_j, th1dot_plus_j, th2dot_plus_j;
    j = 0 oldest) and the step times.
    """
    from rimless.analysis import bifurcation_diagram

    spec, params = params_from(kw)
    keys = section_keys(spec.section_names)
    param = kw["param"]
    _check_param(params, param)
    refuse_varied_and_fixed("--param", param)
    values = _diagram_values(params, param, kw["spec"], kw["start"], kw["stop"], kw["num"])
    _check_range(params, param, min(values), max(values))
    t_end, solver, period = analysis_from(kw, spec)
    res = bifurcation_diagram(param, values, base=params, model=spec, t_end=t_end,
                              n_last=kw["n_last"], mode=kw["mode"], direction=kw["direction"],
                              solver=solver, period=period, progress=not kw["as_json"])
    if kw["csv_path"]:
        write_frame(kw["csv_path"], res.to_pandas())
    shown = keys[min(1, len(keys) - 1)]  # the paper's diagrams: th1dot+, a rate
    listed = list(keys) + [k for k in ("step_period", "t1_minus_t2") if k in res.fields]
    steps = res.fields_of(listed)  # values x n_last x listed
    rows = [{"value": float(r[param]), "sweep": r["sweep"], "class": r["class"],
             "status": r["status"],
             "period": int(r["period"]) if str(r["class"]).startswith("period-") else None,
             **{k: steps[i, :, c].tolist() for c, k in enumerate(listed)}}
            for i, (_, r) in enumerate(res.summary.iterrows())]
    if kw["as_json"]:
        click.echo(json.dumps(jsonable({"param": param, "values": rows,
                                         "params": params.to_dict()})))
    else:
        counts = res.summary["class"].value_counts()
        click.echo(f"{len(res)} values of {param} in [{min(values):g}, {max(values):g}]: "
                   + ", ".join(f"{k} {v}" for k, v in counts.items()))
        for r in rows:
            click.echo(f"{r['value']:>10.5f} {r['sweep']:>8} {r['class']:>13}  {shown} "
                       + " ".join(f"{v:.4f}" for v in r[shown][-4:]))
    if kw["plot"]:
        from rimless.plotting.figures import plot_bifurcation
        plot_bifurcation(res, param, kw["plot"], fields=(shown, "step_period"))


@model_command(name="continue2")
@click.option("--param", required=True, help="the first parameter (c, k, slope, ...)")
@click.option("--from", "start", type=float, required=True,
              help="the start's search: the branch is continued in --param from this value "
                   "to --to")
@click.option("--to", "stop", type=float, required=True,
              help="the end of the start's search: the first --kind point between --from and "
                   "here starts the curve")
@click.option("--param2", required=True, help="the second parameter")
@click.option("--from2", "lo2", type=float, required=True, help="one end of --param2's range")
@click.option("--to2", "hi2", type=float, required=True, help="the other end")
@click.option("--kind", type=click.Choice(["period-doubling", "fold"]),
              default="period-doubling", show_default=True,
              help="the curve's bifurcation: period-doubling (a multiplier at -1) or fold "
                   "(a multiplier at +1)")
@click.option("--period", type=int, default=1, show_default=True, callback=check_period,
              help="period of the orbit (at most 10^4)")
@click.option("--max-points", type=int, default=100, show_default=True,
              help="most points of the curve, both directions together")
@click.option("--ds", type=click.FloatRange(min=0, min_open=True), default=None,
              help="first arclength step, scaled (--param2's range counts 1)  [default: 1/40]")
@click.option("--ds-max", type=click.FloatRange(min=0, min_open=True), default=None,
              help="largest arclength step, scaled  [default: 1/15]")
@jacobian_option
@json_option
@csv_option
@plot_option
@force_option
def continue2(**kw: Any) -> None:
    """Two-parameter continuation of a period-doubling or fold point.

    The start is the first --kind point of the period --period branch continued in
    --param from --from to --to at the model's --param2 value; the curve is followed in
    both directions while --param2 stays within [--from2, --to2]. Codim-2 points on the
    way (fold-flip, 1:2 / 1:1 resonance, cusp, generalized flip, the map turning
    non-smooth) are listed, each located on the curve with its final bracket's half-width
    in both parameters (NaN / null where not located). The table (--csv) has one row per
    curve point: both parameters, the section point and the multipliers (mu1 largest,
    _re, _im, _abs); then one row per codim-2 point (its type in column codim2, the
    brackets in bracket_<param>, bracket_<param2>). Exit code 1 when no start is
    found."""
    from rimless.analysis import StepMap
    from rimless.analysis.continuation2 import continue_bifurcation

    spec, params = params_from(kw)
    keys = section_keys(spec.section_names)
    param, param2 = kw["param"], kw["param2"]
    refuse_varied_and_fixed("--param", param)
    # --param2's own option is meaningful: the start is found at that value of it
    _check_range(params, param, kw["start"], kw["stop"])
    _check_range(params, param2, kw["lo2"], kw["hi2"])
    bar = None if kw["as_json"] else Progress(f"continuing the {kw['kind']} in "
                                              f"({param}, {param2})")
    try:
        cv = continue_bifurcation(StepMap(params, spec, jacobian_method=kw["jacobian_method"]),
                                  kw["kind"], param, param2,
                                  (kw["lo2"], kw["hi2"]), search=(kw["start"], kw["stop"]),
                                  period=kw["period"], max_points=kw["max_points"],
                                  ds=kw["ds"], ds_max=kw["ds_max"],
                                  progress=None if bar is None else bar.update)
    finally:
        if bar is not None:
            bar.close()
    points = [{param: p.values[0], param2: p.values[1], "period": p.period,
               **section_dict(keys, p.state), "state": p.state.tolist(),
               "multipliers": complex_list(p.multipliers)} for p in cv.points]
    codim2 = [{"type": c.type, param: c.values[0], param2: c.values[1], "note": c.note,
               "multipliers": complex_list(c.multipliers), "located": c.located,
               "bracket": {param: c.bracket[0], param2: c.bracket[1]},
               **section_dict(keys, c.state), "state": c.state.tolist()}
              for c in cv.codim2]
    if kw["csv_path"] and cv.points:
        write_frame(kw["csv_path"], cv.to_pandas(codim2=True))
    out = {"kind": cv.kind, "param": param, "param2": param2, "period": cv.period,
           "status": cv.status, "reason": cv.reason, "points": points, "codim2": codim2,
           "params": params.to_dict()}
    if kw["as_json"]:
        click.echo(json.dumps(jsonable(out)))
    else:
        if points:
            click.echo(f"{param:>12} {param2:>12} {'|mu1|':>10}")
        for p in cv.points:
            click.echo(f"{p.values[0]:>12.6f} {p.values[1]:>12.6f} "
                       f"{float(np.max(np.abs(p.multipliers))):>10.6f}")
        for c in cv.codim2:
            where = (f"+- {c.bracket[0]:.2g}, +- {c.bracket[1]:.2g}" if c.located else
                     "not located" if c.type != "nonsmooth" else "between two curve points")
            click.echo(f"{c.type} at {param} = {c.values[0]:.10g}, {param2} = "
                       f"{c.values[1]:.10g} ({where}; {c.note})")
        click.echo(f"stopped: {cv.status} ({cv.reason})")
    if kw["plot"] and cv.points:
        from rimless.plotting.figures import plot_curves
        plot_curves([cv], kw["plot"])
    if cv.status == "no_start":
        raise AnalysisFailed(f"no start for the curve: {cv.reason}")


@model_command()
@click.option("--spectrum", is_flag=True,
              help="the whole spectrum by the QR method (default: the largest exponent "
                   "from two nearby trajectories)")
@click.option("--n", "n", type=click.IntRange(2, 10**7), default=1000, show_default=True,
              help="steps averaged")
@click.option("--transient", "skip", type=click.IntRange(0, 10**7), default=100,
              show_default=True, help="steps discarded first")
@start_option("the section point the steps start from",
              "the last step of the brute-force run from the model's start")
@jacobian_option
@json_option
def lyapunov(**kw: Any) -> None:
    """Lyapunov exponents of the step map [per step], from --start or the last section of
    a brute-force run (the model's duration) from the model's start (a point of its gait
    at these parameters where it declares one). With --spectrum: all of them (QR method
    on the step map's Jacobians), their batch-means standard errors and the Kaplan-Yorke
    dimension. Exit 1 when the walker falls on the way."""
    from rimless.analysis import MapFailure, StepMap, lyapunov_exponent
    from rimless.analysis.lyapunov import lyapunov_spectrum

    spec, params = params_from(kw)
    start = start_from(kw, spec)
    m = StepMap(params, spec, jacobian_method=kw["jacobian_method"])
    try:
        if start is None:
            start, _ = m.guess()
        if kw["spectrum"]:
            sp = lyapunov_spectrum(m, start, kw["n"], kw["skip"])
            out = {"method": "qr", "exponents": sp.exponents.tolist(),
                   "stderr": sp.stderr.tolist(), "kaplan_yorke": sp.kaplan_yorke}
        else:
            lam = lyapunov_exponent(m, start, kw["n"], kw["skip"])
            out = {"method": "two-trajectory", "exponents": [lam], "stderr": None,
                   "kaplan_yorke": None}
    except MapFailure as exc:
        raise AnalysisFailed(f"the walker failed on the way: {exc.status.value} "
                             f"({exc.reason})") from None
    out.update(n=kw["n"], transient=kw["skip"], start=start.tolist(),
               coords=list(m.coords), jacobian=m.jacobian_method,
               jacobian_note=m.jacobian_note,
               params=params.to_dict())
    if kw["as_json"]:
        click.echo(json.dumps(jsonable(out)))
    else:
        se = out["stderr"] or [None] * len(out["exponents"])
        for i, (x, e) in enumerate(zip(out["exponents"], se), start=1):
            click.echo(f"lambda{i}  {x:+.6f} per step" + (f"  (+- {e:.2g})" if e else ""))
        if kw["spectrum"]:
            click.echo(f"Kaplan-Yorke dimension {out['kaplan_yorke']:.4f}")


@model_command()
@click.option("--target", "target", required=True, metavar="NAME=VALUE",
              help="the gait's target: speed=V [m/s], step_period=T [s] or step_length=L [m]")
@click.option("--vary", required=True, help="the parameter to choose (slope, c, k, ...)")
@click.option("--from", "start", type=float, default=None,
              help="the branch is searched from here (default: half the model's value)")
@click.option("--to", "stop", type=float, default=None,
              help="to here (default: 1.5 times the model's value)")
@click.option("--period", type=int, default=1, show_default=True, callback=check_period,
              help="period of the gait (at most 10^4)")
@start_option("where the brute-force run at --from starts (Newton from its last step)")
@jacobian_option
@json_option
def design(**kw: Any) -> None:
    """Inverse gait design: the value of --vary that gives the target on a branch of
    period --period gaits (continuation over [--from, --to], then regula falsi on the
    branch, the orbit re-converged at every trial). Every solution is listed with its
    orbit, multipliers and stability, stable ones first. Exit 1 when none is found."""
    from rimless.analysis import StepMap
    from rimless.analysis.design import QUANTITIES, design_gait, parse_target

    spec, params = params_from(kw)
    keys = section_keys(spec.section_names)
    quantity, target = parse_target(kw["target"])
    vary = kw["vary"]
    _check_param(params, vary)
    if kw["start"] is not None and kw["stop"] is not None:
        # without --from/--to the range is 0.5-1.5 times --vary's own value
        refuse_varied_and_fixed("--vary", vary)
    v0 = float(getattr(params, vary))
    start = 0.5 * v0 if kw["start"] is None else kw["start"]
    stop = 1.5 * v0 if kw["stop"] is None else kw["stop"]
    _check_range(params, vary, start, stop)
    m = StepMap(params, spec, jacobian_method=kw["jacobian_method"])
    guess = _guess_from(m, vary, start, kw["period"], start_from(kw, spec))
    d = design_gait(m, quantity, target, vary, start, stop, period=kw["period"],
                    guess=guess)
    sols = [{"value": s.value, vary: s.value, "achieved": s.achieved, "stable": s.stable,
             "fixed_point": section_dict(keys, s.orbit.fixed_point),
             "orbit": [section_dict(keys, o) for o in
                       (s.orbit.orbit if s.orbit.orbit is not None else [s.orbit.fixed_point])],
             "multipliers": complex_list(s.orbit.multipliers),
             "spectral_radius": s.orbit.spectral_radius} for s in d.solutions]
    out = {"quantity": quantity, "unit": QUANTITIES[quantity], "target": target,
           "vary": vary, "from": start, "to": stop, "period": d.period, "status": d.status,
           "reason": d.reason, "measure_range": list(d.measure_range), "solutions": sols,
           "params": params.to_dict()}
    if kw["as_json"]:
        click.echo(json.dumps(jsonable(out)))
    else:
        click.echo(f"status  {d.status} ({d.reason})")
        for s in sols:
            click.echo(f"{vary} = {s['value']:.10g}: {quantity} {s['achieved']:.10g} "
                       f"{QUANTITIES[quantity]}, {'stable' if s['stable'] else 'unstable'} "
                       f"(spectral radius {s['spectral_radius']:.6f})")
    if not d.solutions:
        raise AnalysisFailed(f"no gait with {quantity} = {target:g}: {d.reason}")
