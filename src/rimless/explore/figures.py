"""The page's figures as plain Plotly figure dicts (no plotting library is imported: the
page's Plotly.js draws them, and the export writes them with Plotly's own HTML writer).

Each builder takes an ``Analysis`` (``rimless.explore.compute``) and never returns an
empty figure: where there is nothing to draw it says why, in the figure.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["message_figure", "walker_figure", "walker_frames", "series_figure",
           "return_map_figure", "multipliers_figure", "diagram_figure", "CLASS_COLOURS"]

FONT = {"size": 11}
MARGIN = {"l": 50, "r": 10, "t": 30, "b": 40}
CLASS_COLOURS = {"period-1": "#1f77b4", "period-2": "#ff7f0e", "period-3": "#2ca02c",
                 "period-4": "#d62728", "aperiodic": "#9467bd", "not_converged": "#8c564b",
                 "too_short": "#bcbd22"}
OTHER_PERIOD, FAILED = "#e377c2", "#7f7f7f"
# At most this many samples per time series (SVG, not WebGL: a browser without a GPU draws
# it at once; 3000 samples of a 30 s run are 10 ms apart, 20 per step of the wheel).
SERIES_POINTS = 3000


SIGNIFICANT = 6  # digits sent to the page: far below a pixel, and a third of the JSON


def _list(a: Any, significant: int = SIGNIFICANT) -> list:
    """Numbers as JSON, rounded to ``significant`` digits of the largest (NaN and inf as
    null, which Plotly leaves out)."""
    v = np.asarray(a, dtype=float).ravel()
    finite = np.isfinite(v)
    if not finite.any():
        return [None] * v.size
    top = float(np.max(np.abs(v[finite])))
    decimals = significant - (int(math.floor(math.log10(top))) + 1 if top > 0 else 0)
    r = np.round(np.where(finite, v, 0.0), decimals)
    return [float(x) if ok else None for x, ok in zip(r.tolist(), finite.tolist())]


def colour(klass: str) -> str:
    if klass in CLASS_COLOURS:
        return CLASS_COLOURS[klass]
    return OTHER_PERIOD if klass.startswith("period-") else FAILED


def message_figure(title: str, text: str) -> dict[str, Any]:
    """A figure that says ``text`` (no data): what a panel shows in place of its plot."""
    return {"data": [], "layout": {
        "title": {"text": title, "font": FONT}, "margin": MARGIN, "font": FONT,
        "xaxis": {"visible": False}, "yaxis": {"visible": False},
        "annotations": [{"text": text, "showarrow": False, "xref": "paper", "yref": "paper",
                         "x": 0.5, "y": 0.5, "font": {"size": 12, "color": "#a00"}}]}}


def _title(res: Any, what: str) -> str:
    return f"{what}: {res.status}" if not res.ok else what


def walker_frames(res: Any) -> dict[str, Any] | None:
    """The animation's frames as the page's player reads them: per frame the ground, the
    polylines (one trace, separated by nulls) and the one-point polylines (dots), the
    view's centre and the time; ``half``: the view's half width."""
    if not res.frames:
        return None
    out = []
    half = 0.0
    for f in res.frames:
        lines = f["lines"]
        lx: list = []
        ly: list = []
        px: list = []
        py: list = []
        for name, v in lines.items():
            if name == "ground":
                continue
            if len(v) == 1:
                px += _list(v[:, 0])
                py += _list(v[:, 1])
            else:
                lx += _list(v[:, 0]) + [None]
                ly += _list(v[:, 1]) + [None]
        ground = lines.get("ground", np.empty((0, 2)))
        pts = np.vstack([v for n, v in lines.items() if n != "ground"] or [np.zeros((1, 2))])
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        c = pts.mean(axis=0) if len(pts) else np.zeros(2)
        half = max(half, float(np.max(np.abs(pts - c))) if len(pts) else 1.0)
        out.append({"gx": _list(ground[:, 0]), "gy": _list(ground[:, 1]), "lx": lx, "ly": ly,
                    "px": px, "py": py, "cx": float(c[0]), "cy": float(c[1]),
                    "t": round(f["t"], 4)})
    return {"n": len(out), "frames": out, "half": 1.6 * max(half, 1e-9)}


def walker_figure(res: Any, frames: dict[str, Any] | None, time_unit: str) -> dict[str, Any]:
    """The walker at the first frame (the page plays the rest from ``walker_frames``)."""
    if frames is None:
        why = res.frames_note or f"{res.status}: {res.reason}"
        return message_figure("the walker", why)
    f, h = frames["frames"][0], frames["half"]
    return {"data": [
        {"type": "scatter", "x": f["gx"], "y": f["gy"], "mode": "lines", "name": "ground",
         "line": {"color": "saddlebrown", "width": 3}, "hoverinfo": "skip"},
        {"type": "scatter", "x": f["lx"], "y": f["ly"], "mode": "lines", "name": "walker",
         "line": {"color": "#333", "width": 2}, "hoverinfo": "skip"},
        {"type": "scatter", "x": f["px"], "y": f["py"], "mode": "markers", "name": "joints",
         "marker": {"color": "#111", "size": 9}, "hoverinfo": "skip"}],
        "layout": {
            "title": {"text": _title(res, "the walker"), "font": FONT}, "margin": MARGIN,
            "showlegend": False, "font": FONT,
            "xaxis": {"range": [f["cx"] - 1.6 * h, f["cx"] + 1.6 * h], "visible": False},
            "yaxis": {"range": [f["cy"] - h, f["cy"] + h], "visible": False,
                      "scaleanchor": "x", "scaleratio": 1},
            "annotations": [{"text": f"t = {f['t']:.2f} {time_unit}", "showarrow": False,
                             "xref": "paper", "yref": "paper", "x": 0.02, "y": 0.98,
                             "xanchor": "left"}]}}


def series_figure(res: Any, spec: Any, states: tuple[str, ...], transient: float = 0.0
                  ) -> dict[str, Any]:
    """The chosen state coordinates against time, one panel each, the transient shaded."""
    if res.t is None or res.y is None or not len(res.t):
        return message_figure("time series", f"{res.status}: {res.reason}")
    names = list(spec.state_names)
    chosen = [s for s in states if s in names] or names[:1]
    n = len(chosen)
    gap = 0.06
    h = (1.0 - gap * (n - 1)) / n
    data: list[dict[str, Any]] = []
    layout: dict[str, Any] = {"title": {"text": _title(res, "time series"), "font": FONT},
                        "margin": MARGIN, "showlegend": False, "font": FONT,
                        "xaxis": {"title": {"text": f"t [{spec.time_unit}]"}}}
    stride = max(1, len(res.t) // SERIES_POINTS)
    t = _list(res.t[::stride])
    for i, name in enumerate(chosen):
        ax = "" if i == 0 else str(i + 1)
        unit = spec.state_units.get(name, "")
        data.append({"type": "scatter", "x": t, "y": _list(res.y[::stride, names.index(name)]),
                     "mode": "lines", "name": name, "xaxis": "x", "yaxis": f"y{ax}",
                     "line": {"width": 1}})
        top = 1.0 - i * (h + gap)
        layout[f"yaxis{ax}"] = {"domain": [max(top - h, 0.0), top],
                                "title": {"text": f"{name} [{unit}]" if unit else name}}
    layout["xaxis"]["anchor"] = f"y{n if n > 1 else ''}"  # the time axis under the last
    layout["shapes"] = [{"type": "rect", "xref": "x", "yref": "paper", "x0": 0,
                         "x1": min(transient, res.t_final), "y0": 0,
                         "y1": 1, "fillcolor": "#ddd", "opacity": 0.4, "line": {"width": 0}}]
    return {"data": data, "layout": layout}


def return_map_figure(res: Any, spec: Any, coord: str, transient: float = 0.0
                      ) -> dict[str, Any]:
    """s_k against s_{k+1} of section coordinate ``coord``, the steps after the transient
    dark, the diagonal, and the periodic orbit's points (its fixed point for period 1)."""
    j = list(spec.section_names).index(coord) if coord in spec.section_names else 0
    name = spec.section_names[j] + "+"
    s = res.sections
    if s is None or s.shape[0] < 2:
        return message_figure(f"return map of {name}",
                              f"fewer than two steps ({res.status}: {res.reason})")
    x, y = s[:-1, j], s[1:, j]
    late = np.asarray(res.step_t[1:] >= transient)
    finite = np.isfinite(np.r_[x, y])
    lo, hi = (float(np.min(np.r_[x, y][finite])), float(np.max(np.r_[x, y][finite]))) \
        if finite.any() else (0.0, 1.0)
    pad = 0.05 * (hi - lo or 1.0)
    data = [
        {"type": "scatter", "x": [lo - pad, hi + pad], "y": [lo - pad, hi + pad],
         "mode": "lines", "name": "s_{k+1} = s_k", "line": {"dash": "dash", "color": "#999"}},
        {"type": "scatter", "x": _list(x[~late]), "y": _list(y[~late]), "mode": "markers",
         "name": "transient", "marker": {"color": "#bbb", "size": 5}},
        {"type": "scatter", "x": _list(x[late]), "y": _list(y[late]), "mode": "markers",
         "name": "after the transient", "marker": {"color": "#1f77b4", "size": 6}}]
    if res.orbit is not None:
        o = res.orbit[:, j]
        nxt = np.roll(o, -1)
        data.append({"type": "scatter", "x": _list(o), "y": _list(nxt), "mode": "markers",
                     "name": "fixed point" if len(o) == 1 else f"period-{len(o)} orbit",
                     "marker": {"color": "#d62728", "size": 12, "symbol": "x"}})
    return {"data": data, "layout": {
        "title": {"text": _title(res, f"return map of {name}"), "font": FONT},
        "margin": MARGIN, "font": FONT, "legend": {"x": 0.01, "y": 0.99, "font": {"size": 9}},
        "xaxis": {"title": {"text": f"{name} at step k"}},
        "yaxis": {"title": {"text": f"{name} at step k+1"}}}}


def multipliers_figure(res: Any) -> dict[str, Any]:
    """The Floquet multipliers of the periodic orbit in the complex plane, on the unit
    circle's picture."""
    a = np.linspace(0.0, 2 * math.pi, 181)
    circle = {"type": "scatter", "x": _list(np.cos(a)), "y": _list(np.sin(a)), "mode": "lines",
              "name": "|mu| = 1", "line": {"color": "#999"}, "hoverinfo": "skip"}
    mu = np.asarray(res.multipliers, dtype=complex)
    r = max(1.2, 1.1 * float(np.max(np.abs(mu)))) if mu.size else 1.2
    layout = {"title": {"text": "multipliers" if mu.size else "multipliers: none",
                        "font": FONT}, "margin": MARGIN, "showlegend": False, "font": FONT,
              "xaxis": {"range": [-r, r], "title": {"text": "Re mu"}, "zeroline": True},
              "yaxis": {"range": [-r, r], "title": {"text": "Im mu"}, "scaleanchor": "x",
                        "scaleratio": 1}}
    data = [circle]
    if mu.size:
        data.append({"type": "scatter", "x": _list(mu.real), "y": _list(mu.imag),
                     "mode": "markers", "name": "mu",
                     "marker": {"size": 10, "color": ["#d62728" if abs(m) >= 1 else "#1f77b4"
                                                      for m in mu]},
                     "text": [f"|mu| = {abs(m):.4g}" for m in mu]})
    else:
        layout["annotations"] = [{"text": res.orbit_note or "no periodic orbit",
                                  "showarrow": False, "xref": "paper", "yref": "paper",
                                  "x": 0.5, "y": 0.5, "font": {"color": "#a00"}}]
    return {"data": data, "layout": layout}


def diagram_figure(snapshot: dict[str, Any] | None, param: str, coord: str, value: float,
                   unit: str = "", span: tuple[float, float] | None = None) -> dict[str, Any]:
    """The brute-force diagram so far: the last post-impact values of ``coord`` per value,
    a strip of the classes along the bottom (each value's square; a click on either sets
    the parameter), and a vertical line at the current ``value``; ``span``: the range
    shown before any value is done."""
    label = f"{param} [{unit}]" if unit else param
    shapes = [{"type": "line", "xref": "x", "yref": "paper", "x0": value, "x1": value,
               "y0": 0, "y1": 1, "line": {"color": "#d62728", "width": 2}}]
    layout: dict[str, Any] = {"title": {"text": f"brute-force diagram in {param}", "font": FONT},
              "margin": MARGIN, "font": FONT, "showlegend": False, "shapes": shapes,
              "hovermode": "closest", "clickmode": "event",
              "xaxis": {"title": {"text": label}},
              "yaxis": {"title": {"text": f"{coord}+"}, "domain": [0.12, 1.0]},
              "yaxis2": {"domain": [0.0, 0.07], "visible": False, "range": [-1, 1]}}
    if not snapshot or not snapshot.get("points"):
        layout["annotations"] = [{"text": "press 'run diagram'" if not snapshot else
                                  f"{snapshot['state']}: no value done yet",
                                  "showarrow": False, "xref": "paper", "yref": "paper",
                                  "x": 0.5, "y": 0.5}]
        if span is not None and all(map(math.isfinite, span)) and span[0] != span[1]:
            layout["xaxis"]["range"] = sorted(span)
        return {"data": [], "layout": layout}
    xs, ys, strip_x, strip_c, strip_t = [], [], [], [], []
    for v, klass, last in snapshot["points"]:
        for y in last:
            if y is not None and math.isfinite(y):
                xs.append(v)
                ys.append(y)
        strip_x.append(v)
        strip_c.append(colour(klass))
        strip_t.append(f"{param} = {v:.6g}: {klass}")
    data = [{"type": "scatter", "x": xs, "y": ys, "mode": "markers", "name": "last steps",
             "marker": {"size": 4, "color": "#222"}},
            {"type": "scatter", "x": strip_x, "y": [0.0] * len(strip_x), "yaxis": "y2",
             "mode": "markers", "name": "class", "text": strip_t, "hoverinfo": "text",
             "marker": {"symbol": "square", "size": 12, "color": strip_c}}]
    return {"data": data, "layout": layout}
