"""The page's controls, generated from a model's params dataclass, and the page's state as a
URL query.

Every field of the params becomes one ``Control``: its kind from the annotation (a number
with a slider, an integer, a choice of a ``Literal``, a flag, or a free entry for a number
whose default is not a finite number, such as ``None`` or ``inf``), its help and unit from
the field's docstring entry or metadata (as the command line reads them: the caller passes
its reader, ``describe``, since this package sits beside ``rimless.cli``), and its bounds
from the params class itself: the validation in its ``__post_init__`` is the one statement
of what a value may be, so the bounds are found by asking it (``probe_bounds``: the largest
interval around the default that the class accepts, the other fields at their defaults),
not copied from its docstring.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal
from urllib.parse import parse_qsl, urlencode

from rimless.hybrid.params import ParameterError

__all__ = ["Control", "Settings", "controls_for", "probe_bounds", "state_from_query",
           "query_from_state", "clamp"]

KINDS = ("float", "int", "choice", "flag", "entry")
# A bound is searched up to this magnitude (beyond it the side counts as unbounded) and
# bisected to this relative width of the interval searched.
FAR = 1e9
BISECT = 80


@dataclass(frozen=True)
class Control:
    """One parameter's control.

    ``kind``: ``float`` and ``int`` (a slider over [view_lo, view_hi] and a number entry
    over [lo, hi]), ``choice`` (``choices``), ``flag`` (a bool) or ``entry`` (free text, a
    number or ``None``; for a field whose default is not a finite number). ``lo``, ``hi``:
    the values the params class accepts along this field (its other fields at their
    defaults; +-inf where unbounded); ``view_lo``, ``view_hi``, ``step``: the slider's
    range and step. ``unit`` and ``help`` as the command line shows them.
    """

    name: str
    kind: str
    default: Any
    unit: str = ""
    help: str = ""
    lo: float = -math.inf
    hi: float = math.inf
    view_lo: float = 0.0
    view_hi: float = 1.0
    step: float = 0.01
    choices: tuple[str, ...] = ()
    optional: bool = False

    @property
    def label(self) -> str:
        return self.name + (f" [{self.unit}]" if self.unit not in ("", "-") else "")


@dataclass(frozen=True)
class Settings:
    """The page's settings besides the parameters (all in the URL).

    ``t_end``, ``transient`` [the model's time unit]: the run and the time discarded
    before the gait is classified; ``states``: the state coordinates of the time series;
    ``coord``: the section coordinate of the return map and the diagram; ``dparam``,
    ``dfrom``, ``dto``, ``dnum``: the diagram's parameter, range and number of values.
    """

    t_end: float
    transient: float
    states: tuple[str, ...]
    coord: str
    dparam: str
    dfrom: float
    dto: float
    dnum: int


def _nice_step(width: float) -> float:
    """A step of 1, 2 or 5 times a power of ten, about a hundredth of ``width``."""
    if not width > 0 or not math.isfinite(width):
        return 0.01
    raw = width / 100.0
    e = 10.0 ** math.floor(math.log10(raw))
    return next(m * e for m in (1.0, 2.0, 5.0, 10.0) if m * e >= raw * 0.999)


def probe_bounds(cls: type, name: str, base: dict[str, Any], integer: bool = False
                 ) -> tuple[float, float]:
    """The interval of values of field ``name`` around ``base[name]`` that ``cls`` accepts
    (``cls(**base)`` with that field changed raises no ``ParameterError``), each side
    found by doubling the distance from the default up to ``FAR`` and then bisecting
    between the last accepted and the first refused value; a side with no refused value
    is unbounded (+-inf). Each returned bound is an accepted value (an open bound such as
    slope < pi/2 is approached from inside)."""
    x0 = float(base[name])

    def ok(v: float) -> bool:
        try:
            cls(**{**base, name: int(v) if integer else v})
        except (ParameterError, ValueError, TypeError, OverflowError):
            return False
        return True

    def side(sign: float) -> float:
        d = 1.0 if integer else max(abs(x0), 1e-3) * 1e-3
        good = x0
        while d <= FAR:
            v = x0 + sign * d
            if integer:
                v = float(round(v))
            if not ok(v):
                bad = v
                break
            good, d = v, d * 2
        else:
            return sign * math.inf
        for _ in range(BISECT):  # ok(good), not ok(bad)
            mid = 0.5 * (good + bad)
            if integer:
                mid = float(math.floor(mid) if sign > 0 else math.ceil(mid))
                if mid in (good, bad):
                    break
            elif mid in (good, bad):
                break
            good, bad = (mid, bad) if ok(mid) else (good, mid)
        return good

    return side(-1.0), side(1.0)


def _kind(hint: Any, default: Any) -> tuple[str, tuple[str, ...], bool]:
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    optional = (typing.get_origin(hint) in (typing.Union, types.UnionType)
                and len(args) == 1)
    if optional:
        hint = args[0]
    if typing.get_origin(hint) is Literal:
        return "choice", tuple(str(a) for a in typing.get_args(hint)), optional
    if hint is bool:
        return "flag", (), optional
    if hint in (int, float) and not optional and isinstance(default, (int, float)) \
            and math.isfinite(default):
        return ("int" if hint is int else "float"), (), optional
    return "entry", (), optional


Describe = Callable[[type, dataclasses.Field], tuple[str, str]]


def _plain(cls: type, f: dataclasses.Field) -> tuple[str, str]:
    """A field's (unit, help) from its ``metadata`` alone, else its name."""
    return f.metadata.get("unit", ""), f.metadata.get("help", f.name.replace("_", " "))


def controls_for(spec: Any, describe: Describe | None = None) -> tuple[Control, ...]:
    """One ``Control`` per field of ``spec.params_type``, in the field order.

    ``describe(cls, field) -> (unit, help)``: the field's unit and one line of help (the
    command line passes its own reader of the params' docstrings and metadata); by
    default the field's ``metadata`` (``unit``, ``help``) or its name.
    """
    cls = spec.params_type
    hints = typing.get_type_hints(cls)
    base = cls().to_dict()
    describe = describe or _plain
    out = []
    for f in dataclasses.fields(cls):
        default = base[f.name]
        kind, choices, optional = _kind(hints[f.name], default)
        unit, text = describe(cls, f)
        if kind not in ("float", "int"):
            out.append(Control(f.name, kind, default, unit, text, choices=choices,
                               optional=optional))
            continue
        lo, hi = probe_bounds(cls, f.name, base, integer=kind == "int")
        d = float(default)
        # the slider's range: from 0 (or the lower bound) to 3 times the default for a
        # positive default (mirrored for a negative one), +-1 about 0, within the bounds
        if d > 0:
            vlo, vhi = max(lo, 0.0), min(hi, 3.0 * d)
        elif d < 0:
            vlo, vhi = max(lo, 3.0 * d), min(hi, 0.0)
        else:
            vlo, vhi = max(lo, -1.0), min(hi, 1.0)
        if kind == "int":
            vlo, vhi = math.ceil(vlo), math.floor(max(vhi, d + 10))
            vhi = min(vhi, hi)
            step = 1.0
        else:
            step = _nice_step(vhi - vlo)
        out.append(Control(f.name, kind, default, unit, text, lo, hi, vlo, vhi, step))
    return tuple(out)


def clamp(c: Control, value: Any) -> tuple[Any, str]:
    """``value`` of control ``c`` as the params take it, kept within its bounds: (value,
    a note: empty, or what was changed and why). A value that cannot be read is the
    default, with a note."""
    if c.kind == "flag":
        return bool(value), ""
    if c.kind == "choice":
        if str(value) in c.choices:
            return str(value), ""
        return c.default, f"{c.name}: expected one of {', '.join(c.choices)}, received " \
                          f"{value!r:.40}; kept {c.default}"
    if c.kind == "entry":
        text = "" if value is None else str(value).strip()
        if text in ("", "None", "none") and c.optional:
            return None, ""
        try:
            v = float(text)
        except ValueError:
            return c.default, f"{c.name}: expected a number{' or None' if c.optional else ''}" \
                              f", received {text!r:.40}; kept {c.default}"
        return v, ""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return c.default, f"{c.name}: expected a number, received {value!r:.40}; kept " \
                          f"{c.default}"
    if not math.isfinite(v):
        return c.default, f"{c.name}: expected a finite number, received {value!r:.40}; " \
                          f"kept {c.default}"
    note = ""
    if v < c.lo or v > c.hi:
        w = min(max(v, c.lo), c.hi)
        note = f"{c.name}: {v:g} is outside [{c.lo:.6g}, {c.hi:.6g}]; set to {w:.6g}"
        v = w
    if c.kind == "int":
        v = int(round(v))
    return v, note


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return repr(v) if v != int(v) or abs(v) >= 1e15 else repr(v).rstrip("0").rstrip(".") \
            if "e" not in repr(v) else repr(v)
    return str(v)


def default_settings(spec: Any, controls: tuple[Control, ...]) -> Settings:
    """The page's settings at the model's defaults: its durations, the first two state
    coordinates of its section, the coordinate the command line's diagrams show (the
    second of the section where there is one, the first otherwise), and a diagram of 41
    values over the first numeric parameter's slider range."""
    sec = tuple(spec.section_names)
    coord = sec[min(1, len(sec) - 1)]
    numeric = [c for c in controls if c.kind == "float"] or \
        [c for c in controls if c.kind == "int"]
    d = numeric[0] if numeric else None
    return Settings(t_end=float(spec.t_end), transient=float(spec.transient),
                    states=sec[:2], coord=coord, dparam=d.name if d else "",
                    dfrom=float(d.view_lo) if d else 0.0,
                    dto=float(d.view_hi) if d else 1.0, dnum=41)


SETTING_KEYS = ("t_end", "transient", "states", "coord", "dparam", "dfrom", "dto", "dnum")


def state_from_query(spec: Any, controls: tuple[Control, ...], query: str
                     ) -> tuple[dict[str, Any], Settings, list[str]]:
    """The parameters and settings a URL query (``?slope=0.13&c=2.5&t_end=20``) names,
    missing ones at their defaults, every value kept within its bounds: (values, settings,
    notes on what was ignored or changed)."""
    values = {c.name: c.default for c in controls}
    by_name = {c.name: c for c in controls}
    s = dataclasses.asdict(default_settings(spec, controls))
    notes = []
    for key, text in parse_qsl(query.lstrip("?"), keep_blank_values=True):
        if key in by_name:
            c = by_name[key]
            raw: Any = text
            if c.kind == "flag":
                raw = text.lower() in ("1", "true", "yes", "on")
            values[key], note = clamp(c, raw)
            if note:
                notes.append(note)
        elif key in SETTING_KEYS:
            s[key] = text
        else:
            notes.append(f"the URL's {key!r} is not a parameter of the {spec.name} model "
                         "or a setting of the page; ignored")
    settings, more = settings_from(spec, controls, s)
    return values, settings, notes + more


def settings_from(spec: Any, controls: tuple[Control, ...], s: dict[str, Any]
                  ) -> tuple[Settings, list[str]]:
    """``Settings`` from loose values (the URL's text, the page's inputs): each one that
    cannot be read or is out of range is the default, with a note."""
    d = default_settings(spec, controls)
    notes = []
    names = set(spec.state_names)
    numeric = {c.name for c in controls if c.kind in ("float", "int")}

    def num(key: str, cast: Any, ok: Any, what: str, fallback: Any = None) -> Any:
        fallback = getattr(d, key) if fallback is None else fallback
        try:
            v = cast(float(s[key])) if cast is int else float(s[key])
        except (TypeError, ValueError, KeyError):
            v = None
        if v is None or not (math.isfinite(v) and ok(v)):
            if s.get(key) not in (None, "", getattr(d, key)):
                notes.append(f"{key}: expected {what}, received {s.get(key)!r:.40}; kept "
                             f"{fallback}")
            return fallback
        return v

    t_end = num("t_end", float, lambda v: 0 < v <= 1e5, "a time > 0")
    # the model's transient, or half the run where the run is shorter than that
    transient = num("transient", float, lambda v: 0 <= v < t_end, f"a time in [0, {t_end:g})",
                    d.transient if d.transient < t_end else t_end / 2)
    states = s.get("states", d.states)
    if isinstance(states, str):
        states = tuple(x for x in states.split(",") if x)
    states = tuple(x for x in states if x in names) or d.states
    coord = str(s["coord"]) if s.get("coord") in spec.section_names else d.coord
    dparam = str(s["dparam"]) if s.get("dparam") in numeric else d.dparam
    c = next((c for c in controls if c.name == dparam), None)
    lo, hi = (c.lo, c.hi) if c is not None else (-math.inf, math.inf)
    dfrom = num("dfrom", float, lambda v: lo <= v <= hi, f"a value in [{lo:.6g}, {hi:.6g}]")
    dto = num("dto", float, lambda v: lo <= v <= hi, f"a value in [{lo:.6g}, {hi:.6g}]")
    dnum = num("dnum", int, lambda v: 2 <= v <= 1000, "an integer in [2, 1000]")
    return Settings(t_end, transient, states, coord, dparam, dfrom, dto, int(dnum)), notes


def query_from_state(controls: tuple[Control, ...], values: dict[str, Any],
                     settings: Settings, defaults: Settings) -> str:
    """The URL query of the page's state: every parameter and setting that is not its
    default, so that a link reopens the same page (``state_from_query``)."""
    items = []
    for c in controls:
        v = values.get(c.name, c.default)
        if v != c.default:
            items.append((c.name, "None" if v is None else
                          ("1" if v is True else "0" if v is False else _fmt(v))))
    for key in SETTING_KEYS:
        v, d = getattr(settings, key), getattr(defaults, key)
        if v != d:
            items.append((key, ",".join(v) if isinstance(v, tuple) else _fmt(v)))
    return "?" + urlencode(items) if items else ""
