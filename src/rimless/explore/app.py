"""The explorer's page (Dash) and its server (werkzeug, on 127.0.0.1 only).

Dash serves its JavaScript and CSS from the installed packages (``serve_locally``): the
page loads nothing from the network. The controls write the page's state (the parameters
and settings) into a store and the URL; the analysis of that state fills every panel in
one callback; the diagram runs as a background job (``compute.DiagramJob``) that the page
polls.
"""

from __future__ import annotations

import dataclasses
import json
import math
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Any

from rimless.explore.compute import Cache, DiagramJob, Jobs
from rimless.explore.controls import (
    Control,
    Settings,
    clamp,
    default_settings,
    query_from_state,
    settings_from,
    state_from_query,
)
from rimless.explore.figures import (
    diagram_figure,
    message_figure,
    multipliers_figure,
    return_map_figure,
    series_figure,
    walker_figure,
    walker_frames,
)

__all__ = ["build_app", "serve", "cli_commands", "export"]

ROLES = ("slider", "num", "choice", "flag", "entry")
BOX = {"border": "1px solid #ddd", "borderRadius": "4px", "padding": "4px",
       "background": "white"}
GRAPH = {"height": "300px"}
# The animation's frame interval: 20 frames per second (compute.FPS), played by a timer of
# the page's own (a Dash interval would send every frame through Dash's renderer: with it
# a control's change took about twice as long to reach the panels).
WALKER_TICK_MS = 50


def _fmt(v: float) -> str:
    if not math.isfinite(v):
        return "inf" if v > 0 else "-inf"
    return "0" if abs(v) < 1e-20 else f"{v:.6g}"


def _control_row(c: Control) -> Any:
    from dash import dcc, html

    title = f"{c.help}" + (f"; accepted: [{_fmt(c.lo)}, {_fmt(c.hi)}]"
                           if c.kind in ("float", "int") else "")
    label = html.Label(c.label, title=title, style={"fontWeight": "bold", "fontSize": "12px"})
    body: Any
    if c.kind in ("float", "int"):
        body = html.Div([
            html.Div(dcc.Slider(id={"role": "slider", "name": c.name}, min=c.view_lo,
                                max=c.view_hi, step=c.step, value=c.default, marks=None,
                                allow_direct_input=False, updatemode="mouseup",
                                tooltip={"always_visible": False}),
                     style={"flex": "1"}),
            dcc.Input(id={"role": "num", "name": c.name}, type="number", value=c.default,
                      min=None if math.isinf(c.lo) else c.lo,
                      max=None if math.isinf(c.hi) else c.hi, step="any", debounce=True,
                      style={"width": "85px"})], style={"display": "flex", "gap": "4px"})
    elif c.kind == "choice":
        body = dcc.Dropdown(id={"role": "choice", "name": c.name},
                            options=[{"label": x, "value": x} for x in c.choices],
                            value=c.default, clearable=False)
    elif c.kind == "flag":
        body = dcc.Checklist(id={"role": "flag", "name": c.name},
                             options=[{"label": " on", "value": "on"}],
                             value=["on"] if c.default else [])
    else:
        body = dcc.Input(id={"role": "entry", "name": c.name}, type="text",
                         value="None" if c.default is None else str(c.default), debounce=True,
                         style={"width": "120px"})
    return html.Div([label, body], id=f"control-{c.name}", style={"marginBottom": "6px"})


def _panel(name: str, *children: Any, width: str = "49%") -> Any:
    from dash import html

    return html.Div(list(children), id=f"panel-{name}",
                    style={**BOX, "width": width, "boxSizing": "border-box"})


def build_app(spec: Any, controls: tuple[Control, ...], model_arg: str | None = None,
              out_dir: str | Path = ".") -> Any:
    """The Dash app of the explorer for ``spec`` with ``controls`` (``controls_for``);
    ``model_arg``: how the command line names the model (for the printed commands);
    ``out_dir``: where "export" writes."""
    from dash import ALL, Dash, Input, Output, State, ctx, dcc, html, no_update

    defaults = default_settings(spec, controls)
    numeric = [c for c in controls if c.kind in ("float", "int")]
    by_role = {r: [c for c in controls if _role(c) == r] for r in ROLES}
    by_role["num"] = numeric
    cache, jobs = Cache(), Jobs()

    def decode(stored: dict[str, Any]) -> dict[str, Any]:
        """The parameters from the page's store (an entry's text read as its value)."""
        return {c.name: clamp(c, stored.get(c.name, c.default))[0] if c.kind == "entry"
                else stored.get(c.name, c.default) for c in controls}
    app = Dash(__name__, serve_locally=True, title=f"rimless explore: {spec.name}",
               update_title=None, compress=False)
    app.server.config["rimless_jobs"] = jobs  # (the server cancels them when it stops)
    numbers = [c for c in controls if c.kind in ("float", "int")]
    others = [c for c in controls if c.kind not in ("float", "int")]
    settings_box = html.Div([
        html.Div([html.Label(f"t_end [{spec.time_unit}]", style={"fontSize": "12px"}),
                  dcc.Input(id="set-t_end", type="number", value=defaults.t_end, min=0,
                            step="any", debounce=True, style={"width": "80px"}),
                  html.Label(f" transient [{spec.time_unit}]", style={"fontSize": "12px"}),
                  dcc.Input(id="set-transient", type="number", value=defaults.transient,
                            min=0, step="any", debounce=True, style={"width": "80px"})]),
        html.Label("time series of", style={"fontSize": "12px"}),
        dcc.Dropdown(id="set-states", options=list(spec.state_names),
                     value=list(defaults.states), multi=True, clearable=False),
        html.Label("return map and diagram of", style={"fontSize": "12px"}),
        dcc.Dropdown(id="set-coord", options=list(spec.section_names), value=defaults.coord,
                     clearable=False)], style={"marginTop": "8px"})
    diagram_bar = html.Div([
        dcc.Dropdown(id="set-dparam", options=[c.name for c in numeric],
                     value=defaults.dparam, clearable=False, style={"width": "130px"}),
        html.Span(" from "),
        dcc.Input(id="set-dfrom", type="number", value=defaults.dfrom, step="any",
                  debounce=True, style={"width": "75px"}),
        html.Span(" to "),
        dcc.Input(id="set-dto", type="number", value=defaults.dto, step="any",
                  debounce=True, style={"width": "75px"}),
        html.Span(" values "),
        dcc.Input(id="set-dnum", type="number", value=defaults.dnum, min=2, max=1000,
                  step=1, debounce=True, style={"width": "60px"}),
        html.Button("run diagram", id="diagram-run", n_clicks=0),
        html.Button("cancel", id="diagram-cancel", n_clicks=0),
        html.Progress(id="diagram-progress", value="0", max="1", style={"width": "120px"}),
        html.Span("", id="diagram-status", style={"fontSize": "12px"})],
        style={"display": "flex", "gap": "4px", "alignItems": "center", "flexWrap": "wrap"})
    app.layout = html.Div([
        dcc.Location(id="url", refresh=False),
        dcc.Store(id="state"), dcc.Store(id="frames"), dcc.Store(id="job"),
        dcc.Interval(id="poll", interval=300, disabled=True),
        html.Div(id="clock", style={"display": "none"}),
        html.H3(f"rimless explore: the {spec.name} model", style={"margin": "4px"}),
        html.Div([
            html.Div([*[_control_row(c) for c in numbers],
                      html.Details([html.Summary("options"),
                                    *[_control_row(c) for c in others]],
                                   open=bool(others) and not numbers),
                      settings_box,
                      html.Div([html.Button("export", id="export", n_clicks=0)],
                               style={"marginTop": "8px"}),
                      html.Pre("", id="export-msg", style={"whiteSpace": "pre-wrap",
                                                           "fontSize": "11px"})],
                     style={"width": "300px", "flex": "none", "padding": "4px"}),
            html.Div([
                html.Div([
                    html.Div("", id="notes", style={"color": "#a60", "fontSize": "12px"}),
                    html.Div([html.B("class "), html.Span("", id="klass"),
                              html.B("  period "), html.Span("", id="period"),
                              html.B("  status "), html.Span("", id="run-status")]),
                    html.Div("", id="gait-text", style={"fontSize": "12px"}),
                    html.Div("", id="mults-text", style={"fontSize": "12px"}),
                    html.Div([html.B("feasibility "), html.Span("", id="feasibility")],
                             style={"fontSize": "12px"}),
                    html.Div("", id="updated", style={"fontSize": "10px", "color": "#888"})],
                    id="panel-gait", style={**BOX, "width": "100%"}),
                _panel("walker", dcc.Graph(id="walker", style=GRAPH,
                                           config={"displayModeBar": False})),
                _panel("series", dcc.Graph(id="series", style=GRAPH)),
                _panel("returnmap", dcc.Graph(id="returnmap", style=GRAPH)),
                _panel("multipliers", dcc.Graph(id="multipliers", style=GRAPH)),
                _panel("diagram", diagram_bar, dcc.Graph(id="diagram", style=GRAPH),
                       width="100%")],
                style={"display": "flex", "flexWrap": "wrap", "gap": "6px", "flex": "1"})],
            style={"display": "flex", "gap": "6px"})],
        style={"fontFamily": "sans-serif", "background": "#f6f6f6"})

    PANELS = [Output("frames", "data"), Output("walker", "figure"),
              Output("series", "figure"), Output("returnmap", "figure"),
              Output("multipliers", "figure"), Output("klass", "children"),
              Output("period", "children"), Output("run-status", "children"),
              Output("gait-text", "children"), Output("mults-text", "children"),
              Output("feasibility", "children"), Output("updated", "children")]
    role_inputs = [Input({"role": r, "name": ALL}, "value") for r in ROLES]
    role_outputs = [Output({"role": r, "name": ALL}, "value") for r in ROLES]
    set_ids = ("t_end", "transient", "states", "coord", "dparam", "dfrom", "dto", "dnum")

    @app.callback(
        [*role_outputs, *[Output(f"set-{k}", "value") for k in set_ids],
         Output("url", "search"), Output("state", "data"), Output("notes", "children"),
         *PANELS],
        [*role_inputs, *[Input(f"set-{k}", "value") for k in set_ids],
         Input("url", "search"), Input("diagram", "clickData")],
        State("state", "data"))
    def on_control(*args: Any) -> Any:
        n = len(ROLES)
        role_vals = dict(zip(ROLES, args[:n]))
        set_vals = dict(zip(set_ids, args[n:n + len(set_ids)]))
        search, click = args[n + len(set_ids)], args[n + len(set_ids) + 1]
        trig = ctx.triggered_id
        notes: list[str] = []
        if trig is None or trig == "url":
            values, settings, notes = state_from_query(spec, controls, search or "")
        else:
            raw: dict[str, Any] = {}
            previous = (args[-1] or {}).get("values", {})
            for r in ("num", "choice", "flag", "entry"):
                for c, v in zip(by_role[r], role_vals[r] or []):
                    raw[c.name] = bool(v) if r == "flag" else v
                    if r == "num" and v is None:
                        # the browser refuses an entry beyond the input's min and max (or
                        # not a number): the value stays
                        raw[c.name] = previous.get(c.name, c.default)
                        notes.append(f"{c.name}: expected a number in [{_fmt(c.lo)}, "
                                     f"{_fmt(c.hi)}]; kept {raw[c.name]}")
            if isinstance(trig, dict) and trig.get("role") == "slider":
                # a number's entry is its value, unless its slider moved
                for c, v in zip(by_role["slider"], role_vals["slider"] or []):
                    if c.name == trig.get("name"):
                        raw[c.name] = v
            if trig == "set-dparam":  # a new diagram parameter: over its slider's range
                d = next((c for c in numeric if c.name == set_vals["dparam"]), None)
                if d is not None:
                    set_vals["dfrom"], set_vals["dto"] = d.view_lo, d.view_hi
            settings, more = settings_from(spec, controls, set_vals)
            notes += more
            if trig == "diagram" and click and click.get("points"):
                raw[settings.dparam] = click["points"][0].get("x")
            values = {}
            for c in controls:
                values[c.name], note = clamp(c, raw.get(c.name, c.default))
                if note:
                    notes.append(note)
        # only the controls whose value changes are written back (each one written is
        # drawn again in the page)
        outs: list[Any] = []
        for r in ROLES:
            outs.append([no_update if _same(shown, old) else shown
                         for shown, old in zip((_shown(c, values[c.name], r)
                                                for c in by_role[r]), role_vals[r] or [])])
        for k in set_ids:
            v = list(getattr(settings, k)) if k == "states" else getattr(settings, k)
            outs.append(no_update if _same(v, set_vals[k]) else v)
        query = query_from_state(controls, values, settings, defaults)
        # (JSON has no inf: a non-finite number travels as its text)
        stored = {k: repr(v) if isinstance(v, float) and not math.isfinite(v) else v
                  for k, v in values.items()}
        state = {"values": stored, "settings": dataclasses.asdict(settings), "query": query}
        # the panels in the same answer: one round trip from a control to the page; not
        # sent again where only the diagram's settings changed
        before = args[-1]
        same = before is not None and _shown_key(before) == _shown_key(state)
        return (*outs, query, state, "; ".join(notes),
                *((no_update,) * len(PANELS) if same else panels(state)))

    def panels(state: Any) -> tuple:
        """Every panel's content for the page's state (one analysis, cached)."""
        tick = time.perf_counter()
        figs: tuple[Any, ...]
        s = Settings(**{**state["settings"], "states": tuple(state["settings"]["states"])})
        try:
            res = cache.get(spec, decode(state["values"]), s.t_end, s.transient)
            frames = walker_frames(res)
            figs = (walker_figure(res, frames, spec.time_unit),
                    series_figure(res, spec, s.states, s.transient),
                    return_map_figure(res, spec, s.coord, s.transient),
                    multipliers_figure(res))
        except Exception as exc:  # noqa: BLE001 - the page shows it, never a blank panel
            why = f"the explorer failed: {type(exc).__name__}: {' '.join(str(exc).split())}"
            figs = tuple(message_figure(t, why) for t in
                         ("the walker", "time series", "return map", "multipliers"))
            return (None, *figs, "error", "-", "error", why, "", "", _stamp(state, tick))
        mults = ", ".join(f"{m.real:.4g}{m.imag:+.4g}j (|mu| {abs(m):.4g})" if m.imag
                          else f"{m.real:.4g}" for m in res.multipliers)
        return (frames, *figs, res.klass, str(res.period or "-"),
                f"{res.status} ({res.reason})", f"gait: {res.gait}",
                f"multipliers: {mults}" if mults else res.orbit_note,
                ("feasible" if res.feasible else "infeasible: " + res.feasibility
                 .removeprefix("infeasible: ")) if res.feasible is not None
                else res.feasibility,
                _stamp(state, tick))

    app.clientside_callback(
        """
        function(frames) {
            if (window.rimlessWalker) { clearInterval(window.rimlessWalker); }
            if (!frames || !frames.n) { return ''; }
            let i = 0;
            window.rimlessWalker = setInterval(function() {
                const el = document.querySelector('#walker .js-plotly-plot');
                if (document.hidden || !window.Plotly || !el || !el.data
                    || el.data.length < 3) { return; }
                const f = frames.frames[i % frames.n], h = frames.half;
                i += 1;
                window.Plotly.update(el, {x: [f.gx, f.lx, f.px], y: [f.gy, f.ly, f.py]},
                    {'xaxis.range': [f.cx - 1.6 * h, f.cx + 1.6 * h],
                     'yaxis.range': [f.cy - h, f.cy + h],
                     'annotations[0].text': 't = ' + f.t.toFixed(2)}, [0, 1, 2]);
            }, TICK);
            return '';
        }
        """.replace("TICK", str(WALKER_TICK_MS)),
        Output("clock", "children"), Input("frames", "data"))

    @app.callback(Output("job", "data"),
                  [Input("diagram-run", "n_clicks"), Input("diagram-cancel", "n_clicks")],
                  [State("state", "data"), State("job", "data")],
                  prevent_initial_call=True)
    def on_diagram_button(run: int, cancel: int, state: Any, job_id: Any) -> Any:
        if ctx.triggered_id == "diagram-cancel":
            job = jobs.get(job_id)
            if job is not None:
                job.cancel()
            return job_id
        if not state:
            return no_update
        s = state["settings"]
        n = int(s["dnum"])
        a, b = float(s["dfrom"]), float(s["dto"])
        c = next(c for c in controls if c.name == s["dparam"])
        # evenly spaced, rounded to 12 digits (a click puts the value in the URL as it is)
        grid = sorted({clamp(c, float(f"{a + (b - a) * i / (n - 1):.12g}"))[0]
                       for i in range(n)})
        job = DiagramJob(spec, decode(state["values"]), s["dparam"], grid, s["coord"], s["t_end"],
                         s["transient"])
        return jobs.start(job).id

    @app.callback(
        [Output("diagram", "figure"), Output("diagram-progress", "value"),
         Output("diagram-progress", "max"), Output("diagram-status", "children"),
         Output("poll", "disabled")],
        [Input("poll", "n_intervals"), Input("job", "data"), Input("state", "data")])
    def on_poll(_n: Any, job_id: Any, state: Any) -> Any:
        if not state:
            return (no_update,) * 5
        s = state["settings"]
        job = jobs.get(job_id)
        snap = job.snapshot() if job is not None else None
        param = snap["param"] if snap else s["dparam"]
        c = next((c for c in controls if c.name == param), None)
        value = float(state["values"].get(param, math.nan))
        fig = diagram_figure(snap, param, snap["coord"] if snap else s["coord"], value,
                             c.unit if c else "", (float(s["dfrom"]), float(s["dto"])))
        if snap is None:
            return fig, "0", "1", "", True
        text = {"running": f"running: {snap['done']} of {snap['total']} values",
                "done": f"done: {snap['total']} values in {snap['elapsed']:.1f} s",
                "cancelled": snap["reason"],
                "failed": f"failed: {snap['reason']}"}[snap["state"]]
        return (fig, str(snap["done"]), str(max(snap["total"], 1)), text,
                snap["state"] != "running")

    @app.callback(Output("export-msg", "children"), Input("export", "n_clicks"),
                  [State("state", "data"), State("job", "data")], prevent_initial_call=True)
    def on_export(_n: int, state: Any, job_id: Any) -> Any:
        if not state:
            return "nothing to export yet"
        try:
            job = jobs.get(job_id)
            paths, commands = export(spec, {**state, "values": decode(state["values"])},
                                     cache, job, out_dir, model_arg, controls)
        except Exception as exc:  # noqa: BLE001 - shown in the page
            return f"export failed: {type(exc).__name__}: {' '.join(str(exc).split())}"
        for line in commands:
            print(line, flush=True)
        return "wrote " + ", ".join(map(str, paths)) + "\n" + "\n".join(commands)

    return app


def _role(c: Control) -> str:
    return {"float": "slider", "int": "slider"}.get(c.kind, c.kind)


def _shown(c: Control, v: Any, role: str) -> Any:
    """A parameter's value as its control holds it."""
    if role == "flag":
        return ["on"] if v else []
    if role == "entry":
        return "None" if v is None else str(v)
    return v


def _shown_key(state: dict[str, Any]) -> tuple:
    """What the panels (all but the diagram) show of the page's state."""
    s = state["settings"]
    return (repr(sorted(state["values"].items())), s["t_end"], s["transient"],
            tuple(s["states"]), s["coord"])


def _same(a: Any, b: Any) -> bool:
    """Whether a control already shows ``a`` (holding ``b``)."""
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) \
            and not isinstance(a, bool) and not isinstance(b, bool):
        return float(a) == float(b)
    return bool(a == b) and type(a) is type(b)


def _stamp(state: Any, tick: float) -> str:
    return f"updated {state.get('query') or '(defaults)'} in " \
           f"{1e3 * (time.perf_counter() - tick):.0f} ms"


def _option(name: str) -> str:
    return "--" + name.replace("_", "-")


def cli_commands(spec: Any, controls: tuple[Control, ...], values: dict[str, Any],
                 settings: Settings, model_arg: str | None, job: Any = None,
                 t_final: float | None = None) -> list[str]:
    """The command lines that compute what the page shows: ``rimless simulate`` (the gait,
    its class and feasibility), ``rimless orbit`` (the orbit and multipliers, where there
    is a period), ``rimless animate`` where the model has a drawing, and ``rimless
    bifurcation`` of the diagram, with every parameter that is not its default;
    ``t_final``: where the run ended (the animation shows its last ModelSpec.animation)."""
    import shlex

    args = [] if model_arg in (None, "compliant") else ["--model", model_arg]
    for c in controls:
        v = values.get(c.name, c.default)
        if v == c.default or v is None:
            continue
        if c.kind == "flag":
            args.append(_option(c.name) if v else "--no-" + _option(c.name)[2:])
        else:
            args += [_option(c.name), repr(v) if isinstance(v, float) else str(v)]
    d = default_settings(spec, controls)
    run = []
    if settings.t_end != d.t_end:
        run += ["--t-end", repr(settings.t_end)]
    if settings.transient != d.transient:
        run += ["--transient", repr(settings.transient)]
    q = shlex.join
    out = [q(["rimless", "simulate", *args, *run])]
    if spec.geometry is not None:
        # the page plays the run's last ModelSpec.animation
        start = [] if t_final is None else \
            ["--start", f"{max(0.0, t_final - float(spec.animation)):.6g}"]
        out.append(q(["rimless", "animate", *args, *start, "--out", "walk.gif"]))
    if job is not None:
        i = args.index(_option(job.param)) if _option(job.param) in args else None
        dargs = args if i is None else args[:i] + args[i + 2:]  # --param sets it
        out.append(q(["rimless", "bifurcation", *dargs, "--param", job.param, "--values",
                      ",".join(repr(v) for v in job.grid), *run, "--plot",
                      "diagram.png"]))
    return out


def export(spec: Any, state: dict[str, Any], cache: Cache, job: Any, out_dir: str | Path,
           model_arg: str | None, controls: tuple[Control, ...] | None = None
           ) -> tuple[list[Path], list[str]]:
    """Write the page's figures (one HTML file, Plotly.js inline: it opens offline) and a
    JSON of the parameters, settings, results, the diagram and the equivalent command
    lines into ``out_dir``: (paths written, command lines)."""
    import plotly.io as pio

    from rimless.explore.controls import controls_for

    controls = controls or controls_for(spec)
    s = Settings(**{**state["settings"], "states": tuple(state["settings"]["states"])})
    res = cache.get(spec, state["values"], s.t_end, s.transient)
    snap = job.snapshot() if job is not None else None
    commands = cli_commands(spec, controls, state["values"], s, model_arg, job, res.t_final)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    out = Path(out_dir)
    base = out / f"rimless-explore-{spec.name}-{stamp}"
    frames = walker_frames(res)
    figs = [walker_figure(res, frames, spec.time_unit),
            series_figure(res, spec, s.states, s.transient),
            return_map_figure(res, spec, s.coord, s.transient), multipliers_figure(res)]
    if snap is not None:
        c = next((c for c in controls if c.name == snap["param"]), None)
        figs.append(diagram_figure(snap, snap["param"], snap["coord"],
                                   float(state["values"].get(snap["param"], math.nan)),
                                   c.unit if c else ""))
    html_parts = [pio.to_html(f, include_plotlyjs=(i == 0), full_html=False)
                  for i, f in enumerate(figs)]
    html = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{base.name}</title>"
            f"</head><body><h3>rimless explore: {spec.name} {state.get('query', '')}</h3>"
            + "".join(html_parts) + "</body></html>")
    html_path, json_path = base.with_suffix(".html"), base.with_suffix(".json")
    html_path.write_text(html, encoding="utf-8")
    record = {"model": spec.name, "model_arg": model_arg, "params": state["values"],
              "settings": state["settings"], "query": state.get("query", ""),
              "results": res.summary(), "cli": commands,
              "diagram": None if snap is None else
              {"param": snap["param"], "coord": snap["coord"], "state": snap["state"],
               "values": [{"value": v, "class": k,
                           "last": [x if math.isfinite(x) else None for x in last]}
                          for v, k, last in snap["points"]]}}
    json_path.write_text(json.dumps(_clean(record), indent=1, allow_nan=False),
                         encoding="utf-8")
    return [html_path, json_path], commands


def _clean(v: Any) -> Any:
    """Strict JSON: a non-finite number as its text ("inf"), anything else unknown as text."""
    if isinstance(v, dict):
        return {str(k): _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return repr(v)
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    return str(v)


def serve(spec: Any, controls: tuple[Control, ...], port: int = 8050,
          open_browser: bool = True, model_arg: str | None = None,
          out_dir: str | Path = ".") -> None:
    """Serve the explorer on http://127.0.0.1:port/ (``port`` 0: a free one) until Ctrl-C
    or SIGTERM, then stop cleanly: the listening socket closed, the diagram jobs
    cancelled. Prints the address when it listens."""
    from werkzeug.serving import make_server

    app = build_app(spec, controls, model_arg=model_arg, out_dir=out_dir)
    server = make_server("127.0.0.1", port, app.server, threaded=True)
    url = f"http://127.0.0.1:{server.server_port}/"
    print(f"rimless explore: serving the {spec.name} model on {url} (Ctrl-C stops)",
          flush=True)

    def stop(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, stop)
    if open_browser:
        import webbrowser

        threading.Timer(0.5, webbrowser.open, args=(url,)).start()
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
        server.server_close()
        app.server.config["rimless_jobs"].cancel_all()
        print("rimless explore: stopped", file=sys.stderr, flush=True)
