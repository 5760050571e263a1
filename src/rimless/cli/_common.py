"""What every command shares: exit codes, output paths checked at parse time, the gait
and integrator options, JSON and CSV helpers."""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click
import numpy as np

from rimless.cli._models import ModelDefault, spec_value
from rimless.hybrid.options import MAX_N_LAST, MAX_PERIOD
from rimless.hybrid.params import ParameterError

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130

# Post-impact values kept per parameter value: two periods of the longest period looked
# for (p_max = 8), on every command that keeps them.
N_LAST = 16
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
        try:
            return self._convert(value, param, ctx)
        except OSError as exc:  # a name too long, a loop of links, a folder not readable
            self.fail(f"{str(value)[:80]!r}: {exc.strerror or type(exc).__name__}", param, ctx)

    def _convert(self, value: Any, param, ctx) -> str:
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
        try:
            os.stat(path, follow_symlinks=False)
        except FileNotFoundError:
            pass
        except OSError as exc:  # a name too long, a loop of links, ...
            self.fail(f"{str(value)[:80]!r}: {exc.strerror or type(exc).__name__}", param, ctx)
        if self.kind == "file":
            # the name must also leave room for the temporary file written beside it
            try:
                name_max = os.pathconf(path.absolute().parent, "PC_NAME_MAX")
            except (OSError, ValueError):
                name_max = 255
            if len(os.fsencode(path.name)) > name_max:
                self.fail(f"{str(value)[:80]!r}...: expected a file name of at most "
                          f"{name_max} bytes, received {len(os.fsencode(path.name))}",
                          param, ctx)
            from rimless._outputs import claim


            claim(path, replace=force)  # written atomically, refused if it appears meanwhile
        elif self.kind == "store":
            from rimless.sweeps.engine import _check_store_name

            _check_store_name(path)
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


def jacobian_option(f: Callable) -> Callable:
    """``--jacobian``: how the step map's Jacobians are made (``StepMap.jacobian_method``)."""
    from rimless.analysis.stepmap import JACOBIAN_METHODS

    return click.option("--jacobian", "jacobian_method", type=click.Choice(JACOBIAN_METHODS),
                        default=JACOBIAN_METHODS[0], show_default=True,
                        help="the step map's Jacobians: auto (exact for the multipliers, "
                             "the bifurcation tests and the Lyapunov QR, central differences "
                             "for Newton's steps: chosen per use from measurements), "
                             "variational (exact: the variational equations and saltation "
                             "matrices) or differences")(f)


# Options of every command that classifies gaits: (option, key, type, default, help). The
# durations' defaults are the model's (``MODEL_DEFAULTS``: the ModelSpec fields of the same
# name; the values here are those of a spec that declares none, the compliant wheel's), in
# its time unit ({unit} in the help).
ANALYSIS_OPTIONS: list[tuple[str, str, Any, Any, str]] = [
    ("--t-end", "t_end", float, 30.0, "simulated time [{unit}]"),
    ("--transient", "transient", float, 20.0,
     "time discarded before the gait is classified [{unit}]"),
    ("--p-max", "p_max", int, 8, "largest period looked for"),
    ("--period-tol", "period_tol", float, 1e-6,
     "a period holds when |s_{k+p} - s_k| <= tol (1 + |s_k|) over the last 3 p-max steps"),
    ("--max-extension", "max_extension", float, 30.0,
     "most time run past --t-end while the tail still contracts [{unit}]"),
    ("--rtol", "rtol", float, 1e-6, "relative tolerance of the integrator"),
    ("--atol", "atol", float, 1e-6, "absolute tolerance of the integrator"),
    ("--max-step", "max_step", float, None,
     "largest integration step [{unit}] (default: the model's, ModelSpec.max_step: 1 ms for "
     "the compliant and rigid wheels and the compass gait, no cap for the simplest walker)"),
]
MODEL_DEFAULTS = ("t_end", "transient", "max_extension")


def analysis_options(confirm: bool | None, t_end: bool = True, merge: bool = False):
    """Add the gait-classification and integrator options (``ANALYSIS_OPTIONS``) and, when
    ``confirm`` is not None, ``--confirm/--no-confirm`` with that default. ``t_end``: also
    ``--t-end``. ``merge``: defaults None (the command merges them with other settings; the
    help still shows the default). The durations default to the model's
    (``MODEL_DEFAULTS``, filled by ``ModelCommand``)."""
    def deco(f: Callable) -> Callable:
        if confirm is not None:
            f = click.option("--confirm/--no-confirm", "confirm",
                             default=None if merge else confirm, show_default=not merge,
                             help="confirm the period by shooting (Newton on P^p)"
                             + (f" ({'confirm' if confirm else 'no-confirm'})" if merge
                                else ""))(f)
        for opt, key, typ, default, hlp in reversed(ANALYSIS_OPTIONS):
            if key == "t_end" and not t_end:
                continue
            spec_key = key if key in MODEL_DEFAULTS else None
            f = click.option(opt, key, cls=ModelDefault, spec_key=spec_key, merged=merge,
                             fallback=default,
                             type=typ, default=None if merge else default,
                             show_default=not merge,
                             help=hlp + (f" ({default:g})" if merge and spec_key is None
                                         and default is not None else ""))(f)
        return f
    return deco


def analysis_from(kw: dict[str, Any], spec: Any = None):
    """Pop the analysis options out of ``kw``: (t_end, SolverOptions, PeriodOptions); a
    missing or None value takes its default: the model's (``spec``) for the durations."""
    from rimless.hybrid.options import PeriodOptions, SolverOptions

    v = {key: kw.pop(key, None) for _, key, _, _, _ in ANALYSIS_OPTIONS}
    v = {k: ((spec_value(spec, k, d) if k in MODEL_DEFAULTS else d) if v[k] is None
             else v[k]) for _, k, _, d, _ in ANALYSIS_OPTIONS}
    solver = SolverOptions(rtol=v["rtol"], atol=v["atol"], max_step=v["max_step"])
    period = PeriodOptions(transient=v["transient"], p_max=v["p_max"], tol=v["period_tol"],
                           max_extension=v["max_extension"], confirm=kw.pop("confirm", None))
    return v["t_end"], solver, period


def start_option(what: str, default: str = "the model's start") -> Callable:
    """``--start S1,S2,...``: a section point in the model's coordinates (``start_from``);
    ``what`` says what starts there, ``default`` where it starts without it."""
    return click.option(
        "--start", "start_point", cls=ModelDefault, metavar="{coords}", default=None,
        help=f"{what}: a section point, comma-separated in the model's section coordinates "
             f"({{coords}}) [default: {default}]")


def start_from(kw: dict[str, Any], spec: Any) -> np.ndarray | None:
    """Pop ``--start`` out of ``kw``: the section point (None when not given); a
    ParameterError unless it is one finite number per section coordinate."""
    text = kw.pop("start_point", None)
    if text is None:
        return None
    names = tuple(spec.section_names)
    try:
        s = np.array([float(v) for v in str(text).split(",")])
    except ValueError:
        s = np.empty(0)
    if s.shape != (len(names),) or not np.all(np.isfinite(s)):
        raise ParameterError(f"start: expected {len(names)} comma-separated finite numbers "
                             f"({', '.join(names)}), received {text!r:.80}")
    return s


def jsonable(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return jsonable(v.tolist())
    if isinstance(v, (np.bool_, bool)):
        return bool(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    return v


def section_keys(names) -> tuple[str, ...]:
    """JSON keys and CSV columns of the post-impact section: ``<coordinate>_plus``."""
    return tuple(f"{n}_plus" for n in names)


def section_dict(keys, state) -> dict[str, float]:
    """A post-impact section point as {key: value}."""
    return {k: float(v) for k, v in zip(keys, state)}


def write_csv(path: str | None, rows: list[dict[str, Any]]) -> None:
    """The rows as a CSV table (columns in first-seen order; blank where a row has none)."""
    if not path:
        return
    import pandas as pd

    write_frame(path, pd.DataFrame(rows))


def write_frame(path: str | None, frame: Any) -> None:
    """A DataFrame as a CSV table, written atomically (``rimless._outputs``)."""
    if not path:
        return
    from rimless._outputs import atomic_output

    with atomic_output(path) as tmp:
        frame.to_csv(tmp, index=False)


def complex_list(mu) -> list[list[float]]:
    return [[float(np.real(m)), float(np.imag(m))] for m in mu]


def check_period(ctx, param, value: int | None) -> int | None:
    """The period of an orbit: 1 .. MAX_PERIOD (each map evaluation integrates p steps)."""
    if value is not None and not 1 <= value <= MAX_PERIOD:
        raise ParameterError(f"period: expected an integer >= 1 and <= {MAX_PERIOD}, "
                             f"received {value!r}")
    return value


class Progress:
    """A tqdm bar on stderr, opened at the first update: a command refused by the
    analysis's own checks prints its one error line and nothing else."""

    def __init__(self, desc: str, unit: str = "pt"):
        self.desc, self.unit = desc, unit
        self.bar: Any = None  # a tqdm bar once opened (tqdm publishes no types)

    def update(self, n: int = 1) -> None:
        if self.bar is None:
            from rimless.hybrid.progress import bar as tqdm

            self.bar = tqdm(desc=self.desc, unit=self.unit)
        self.bar.update(n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def check_n_last(ctx, param, value: int | None) -> int | None:
    """Post-impact values kept per point: 1 .. MAX_N_LAST."""
    if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                              or not 1 <= value <= MAX_N_LAST):
        raise ParameterError(f"n_last: expected an integer >= 1 and <= {MAX_N_LAST}, "
                             f"received {value!r}")
    return value


def n_last_option(f: Callable) -> Callable:
    return click.option("--n-last", type=int, default=N_LAST, show_default=True,
                        callback=check_n_last,
                        help=f"post-impact values kept per point (at most {MAX_N_LAST}, "
                             "far beyond any period)")(f)


def one_line(text: Any) -> str:
    return " ".join(str(text).split())


def given(name: str) -> bool:
    """Whether the option with key ``name`` was typed (command line or environment), not
    left at its default."""
    from click.core import ParameterSource

    ctx = click.get_current_context(silent=True)
    if ctx is None or name not in ctx.params:
        return False
    return ctx.get_parameter_source(name) in (ParameterSource.COMMANDLINE,
                                              ParameterSource.ENVIRONMENT)


def refuse_varied_and_fixed(option: str, name: str) -> None:
    """ParameterError when the parameter ``name`` varied by ``option`` was also given a
    value of its own (``--param slope --slope 0.2``: the value was ignored silently)."""
    if isinstance(name, str) and given(name):
        raise ParameterError(f"{option} {name} and --{name.replace('_', '-')}: expected one "
                             f"of them (the varied parameter takes the values of its range), "
                             f"received both")


def refuse_backend_conflicts(kw: dict[str, Any]) -> None:
    """--scheduler, --dask-workers and --workers: at most one backend's options."""
    if kw.get("scheduler") and kw.get("dask_workers"):
        raise ParameterError("--scheduler and --dask-workers: expected one of them, received "
                             "both")
    if kw.get("workers") is not None and (kw.get("scheduler") or kw.get("dask_workers")):
        other = "--scheduler" if kw.get("scheduler") else "--dask-workers"
        raise ParameterError(f"--workers and {other}: expected one of them (--workers sets the "
                             "local backend's threads; a Dask worker runs one thread), "
                             "received both")
