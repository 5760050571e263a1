"""``--model NAME`` (or ``--model package.module:ATTRIBUTE``, a ModelSpec defined
anywhere) and each model's parameters as options, generated from the fields of its params
dataclass (name, type, default, and the help and unit from its docstring or the field's
``metadata``), so the command line cannot drift from the model.

A command built with ``ModelCommand`` reads ``--model`` from its arguments before it
parses them and offers that model's fields only; another model's field is accepted by
the parser (hidden) only to be refused with a message naming both models. Options made
with ``model_default`` take their default from the model's ``ModelSpec`` (its durations,
in its own time unit), shown in ``--help``.
"""

from __future__ import annotations

import copy
import dataclasses
import os
import re
import sys
import types
import typing
from collections.abc import Callable
from typing import Any, Literal

import click

from rimless.hybrid.params import ParameterError
from rimless.models import ALIASES
from rimless.models import DEFAULT as DEFAULT_MODEL

_META = "rimless.model"  # ctx.meta key: the model the arguments name
_OTHER = "other_model__"  # parameter-name prefix of another model's (hidden) options


def _registry() -> dict[str, Any]:
    """name -> ModelSpec of every model of the registry (``rimless.models``) that has one."""
    import rimless.models as models

    specs = {}
    for name in models.available():
        try:
            specs[name] = models.get(name)
        except ParameterError:  # a model folder not yet on the one engine: not offered
            pass
    return specs


def is_path(name: str) -> bool:
    """Whether ``--model``'s value is an import path ``package.module:ATTRIBUTE``."""
    return ":" in name


def model_spec(name: str):
    """The ModelSpec of model ``name`` (a registered name, or ``package.module:ATTRIBUTE``
    imported with the working folder on the import path, as ``python -m`` has it);
    ParameterError naming the models there are, or what the path gave."""
    if is_path(name):
        from rimless.models import load

        if os.getcwd() not in sys.path and "" not in sys.path:
            sys.path.append(os.getcwd())
        return load(name)
    reg = _registry()
    if name not in reg:
        raise ParameterError(f"model: expected one of {', '.join(reg)} or "
                             f"package.module:ATTRIBUTE, received {name!r}")
    return reg[name]


def spec_value(spec: Any, key: str, fallback: Any) -> Any:
    """The model's declared default ``key`` (a ``ModelSpec`` field: ``t_end``,
    ``time_unit`` ...), or ``fallback`` where the spec has none."""
    value = getattr(spec, key, None)
    return fallback if value is None else value


class _ModelChoice(click.Choice):
    """The registered names (listed as a choice) or any ``package.module:ATTRIBUTE``."""

    def convert(self, value: Any, param: Any, ctx: Any) -> Any:
        if isinstance(value, str) and is_path(value):
            return value  # resolved (and checked) by get_params, before parsing
        value = ALIASES.get(value, value) if isinstance(value, str) else value
        if value not in self.choices:
            self.fail(f"expected one of {', '.join(map(str, self.choices))} or "
                      f"package.module:ATTRIBUTE, received {value!r}", param, ctx)
        return super().convert(value, param, ctx)


class ModelDefault(click.Option):
    """An option whose default is the model's (``ModelSpec.<spec_key>``, e.g. its
    ``t_end``) and whose help's ``{unit}`` is the model's time unit: ``ModelCommand``
    fills both for the model the arguments name. ``merged``: the default stays None (the
    command merges it with other settings) and the help shows the model's value;
    ``fallback``: the default of a spec that declares none."""

    def __init__(self, *args: Any, spec_key: str | None = None, merged: bool = False,
                 fallback: Any = None, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.spec_key, self.merged, self.fallback = spec_key, merged, fallback
        self.help_template = self.help or ""
        self.metavar_template = self.metavar
        # outside a ModelCommand
        self.help = self.help_template.replace("{unit}", "s").replace("{coords}", "...")
        if self.metavar:
            self.metavar = self.metavar.replace("{coords}", "S1,S2,...")

    def for_model(self, spec: Any) -> ModelDefault:
        """A copy fitted to the model ``spec``."""
        opt = copy.copy(self)
        unit = spec_value(spec, "time_unit", "s")
        coords = ",".join(spec_value(spec, "section_names", ("...",)))
        opt.help = self.help_template.replace("{unit}", unit).replace("{coords}", coords)
        if self.metavar_template:
            opt.metavar = self.metavar_template.replace("{coords}", coords.upper())
        if self.spec_key is not None:
            value = spec_value(spec, self.spec_key, self.fallback)
            if self.merged:
                opt.help += f" (the model's: {value:g})"
            else:
                opt.default = value
        return opt


def option_name(field: str) -> str:
    return "--" + field.replace("_", "-")


def _first_clause(text: str, sentence: bool = False) -> str:
    """``text`` up to its first ", " or "; " outside brackets, or the end of its sentence
    (``sentence``: the end of its first sentence)."""
    depth = 0
    for i, ch in enumerate(text):
        depth += (ch in "([") - (ch in ")]")
        if not sentence and depth == 0 and text[i:i + 2] in (", ", "; ") and i:
            return text[:i]
        if depth == 0 and ch == "." and re.match(r"\.(\s+[A-Z`(]|\s*$)", text[i:]):
            return text[:i]
    return text


def _bullets(doc: str, names: list[str]) -> dict[str, str]:
    """``field -> text`` of the docstring's bullets that open with the field's name
    (``- ``name`` [unit]: text``, continued on the lines indented under it), whitespace
    joined: a field's own entry, never a mention of it inside another's."""
    out: dict[str, str] = {}
    current: str | None = None
    indent = 0
    for line in doc.splitlines():
        m = re.match(r"(\s*)- ``(\w+)``(.*)", line)
        if m and m.group(2) in names:
            current, indent = m.group(2), len(m.group(1))
            out.setdefault(current, "")
            out[current] = m.group(3) if not out[current] else out[current]
            continue
        if current is not None and line.strip() and len(line) - len(line.lstrip()) > indent:
            out[current] += " " + line.strip()
        else:
            current = None
    return {k: " ".join(v.split()) for k, v in out.items()}


def _doc_entries(cls: type) -> dict[str, tuple[str, str]]:
    """``field -> (unit, text)`` from the class docstring.

    A field's own bullet (``- ``slope`` [rad]: slope angle phi, in (-pi/2, pi/2). Default
    ..`` gives ``("rad", "slope angle phi, in (-pi/2, pi/2)")``, its first sentence; a
    field with choices, a ``Literal``, keeps the whole bullet, which explains each
    choice); else the first mention ````name```` of the field, an optional ``[unit]``
    after it, and the first clause after that. A clause that is only a bound (``hub mass
    ``m`` [kg] > 0``) takes the words before the name."""
    raw = cls.__doc__ or ""
    doc = " ".join(raw.split())
    names = [f.name for f in dataclasses.fields(cls)]
    hints = typing.get_type_hints(cls)
    choices = {n for n in names if Literal in (typing.get_origin(hints[n]),
                                               *map(typing.get_origin,
                                                    typing.get_args(hints[n])))}
    out: dict[str, tuple[str, str]] = {}
    for name, text in _bullets(raw, names).items():
        unit = re.match(r"\s*(?:\[([^\]]*)\])?\s*:?\s*", text)
        assert unit is not None, "every part of the pattern is optional: it matches any text"
        body = text[unit.end():].rstrip(" -,;")
        body = body if name in choices else _first_clause(body, sentence=True)
        out[name] = (unit.group(1) or "", body.replace("``", "").strip().rstrip("."))
    hits = list(re.finditer("``(" + "|".join(map(re.escape, names)) + ")``", doc))
    for i, m in enumerate(hits):
        if m.group(1) in out:
            continue
        text = doc[m.end():hits[i + 1].start() if i + 1 < len(hits) else len(doc)]
        unit = re.match(r"\s*(?:\[([^\]]*)\])?\s*:?\s*", text)
        assert unit is not None, "every part of the pattern is optional: it matches any text"
        text = _first_clause(text[unit.end():].rstrip(" -,;")).replace("``", "").strip()
        if not text or text[0] in "<>=":
            before = re.split(r"[,;:.]\s|\(|``", doc[:m.start()])[-1].strip(" -")
            text = f"{before or m.group(1)} {text}".strip()
        out[m.group(1)] = (unit.group(1) or "", text)
    return out


def field_help(cls: type, field: dataclasses.Field) -> str:
    """One line of help: the field's ``metadata["help"]`` (and ``["unit"]``), else its
    docstring entry, else its name; the unit appended as ``[unit]``."""
    unit, text = _doc_entries(cls).get(field.name, ("", ""))
    text = field.metadata.get("help", text) or field.name.replace("_", " ")
    unit = field.metadata.get("unit", unit)
    return text if unit in ("", "-") or f"[{unit}]" in text else f"{text} [{unit}]"


def _click_type(hint: Any) -> tuple[Any, bool]:
    """(click type, is a flag) of a field's annotation: float, int, str, bool (a flag),
    ``Literal[...]`` (a choice), each optionally ``| None``."""
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    if typing.get_origin(hint) in (typing.Union, types.UnionType) and len(args) == 1:
        hint = args[0]
    if typing.get_origin(hint) is Literal:
        return click.Choice([str(a) for a in typing.get_args(hint)]), False
    if hint in (float, int, str):
        return hint, False
    if hint is bool:
        return bool, True
    raise TypeError(f"a params field annotated {hint!r}: expected float, int, str, bool or "
                    "a Literal of strings (optionally | None)")


def value_options(cls: type) -> list[click.Option]:
    """Every field of ``cls`` as ``--name`` with its type and default."""
    hints = typing.get_type_hints(cls)
    opts = []
    for f in dataclasses.fields(cls):
        typ, flag = _click_type(hints[f.name])
        decl = option_name(f.name)
        if flag:
            decl += "/--no-" + decl[2:]
        opts.append(click.Option([decl, f.name], type=None if flag else typ,
                                 default=f.default,
                                 show_default=True if f.default is not None else "None",
                                 help=field_help(cls, f)))
    return opts


def grid_options(cls: type) -> list[click.Option]:
    """Every field of ``cls`` as ``--name SPEC``: a value, v1,v2,... or start:stop:step."""
    return [click.Option([option_name(f.name), f.name], default=None, metavar="SPEC",
                         help=f"{field_help(cls, f)}: a value, a list v1,v2 or "
                              "start:stop:step")
            for f in dataclasses.fields(cls)]


def _scan_model(args: list[str]) -> str:
    """The value of ``--model`` among raw arguments (the default when absent)."""
    name = DEFAULT_MODEL
    for i, a in enumerate(args):
        if a == "--":
            break
        if a == "--model" and i + 1 < len(args):
            name = args[i + 1]
        elif a.startswith("--model="):
            name = a.split("=", 1)[1]
    return ALIASES.get(name, name)


class ModelCommand(click.Command):
    """A command taking ``--model`` (one of ``models``, default all the registry has) and
    that model's parameters (``fields``: ``value_options`` or ``grid_options``), with every
    other model's parameters as hidden options that ``params_from`` refuses by name."""

    def __init__(self, *args: Any, fields: Callable[[type], list[click.Option]] = value_options,
                 models: tuple[str, ...] | None = None, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.fields, self.models = fields, models

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        ctx.meta[_META] = _scan_model(args)
        return super().parse_args(ctx, args)

    def get_params(self, ctx: click.Context) -> list[click.Parameter]:
        reg = _registry()
        names = [n for n in reg if self.models is None or n in self.models]
        model = click.Option(
            ["--model"], type=_ModelChoice(names), default=DEFAULT_MODEL, show_default=True,
            help=f"the walker: {', '.join(names)}, or package.module:ATTRIBUTE (a ModelSpec "
                 "defined anywhere, imported with the working folder on the path); its "
                 "parameters are the options listed with --model NAME --help")
        name = ctx.meta.get(_META, DEFAULT_MODEL)
        if is_path(name):
            spec = model_spec(name)  # a bad path: its one-line error, before any parsing
        else:
            name = name if name in names else DEFAULT_MODEL  # --model's Choice refuses it
            spec = reg[name]
        try:
            own = self.fields(spec.params_type)
        except TypeError as exc:  # a model from a path: its params are the user's input
            if not is_path(name):
                raise
            raise ParameterError(f"model {name}: {exc}") from None
        clash = {o.name for o in own} & {p.name for p in self.params}
        if clash:  # the field would take the command option's value
            raise TypeError(f"field {', '.join(sorted(clash))} of the {name} model: the "
                            f"{self.name} command has an option of that name")
        taken = {n for o in own for n in o.opts + o.secondary_opts}
        others: dict[str, click.Option] = {}
        for other, other_spec in reg.items():
            for o in self.fields(other_spec.params_type) if other_spec is not spec else ():
                if o.opts[0] not in taken and o.opts[0] not in others:
                    decl = "/".join(o.opts[:1] + o.secondary_opts[:1])
                    others[o.opts[0]] = click.Option(
                        [decl, f"{_OTHER}{other}__{o.name}"], default=None, hidden=True,
                        type=None if o.is_flag else click.STRING)
        mine = [p.for_model(spec) if isinstance(p, ModelDefault) else p
                for p in super().get_params(ctx)]
        return [model, *own, *mine, *others.values()]


def model_command(*args: Any, **kwargs: Any) -> Callable:
    """``click.command`` for a ``ModelCommand``."""
    return click.command(*args, cls=ModelCommand, **kwargs)


def take_model(kw: dict[str, Any]):
    """Pop ``--model`` (and the hidden options of the other models) out of the command's
    keyword arguments: its ModelSpec. An option of another model is a
    ParameterError naming both models."""
    name = kw.pop("model")
    spec = model_spec(name)
    name = getattr(spec, "name", name)
    cls = spec.params_type
    for key in [k for k in kw if k.startswith(_OTHER)]:
        value = kw.pop(key)
        if value is not None:
            owner, field = key[len(_OTHER):].split("__", 1)
            raise ParameterError(
                f"{option_name(field)}: expected an option of the {name} model "
                f"({', '.join(option_name(n) for n in cls.field_names())}), received a "
                f"parameter of the {owner} model")
    return spec


def params_from(kw: dict[str, Any]):
    """Pop ``--model`` and its options out of the command's keyword arguments: (ModelSpec,
    the model's params dataclass, validated there)."""
    spec = take_model(kw)
    cls = spec.params_type
    return spec, cls(**{n: kw.pop(n) for n in cls.field_names()})
