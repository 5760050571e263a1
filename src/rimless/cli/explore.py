"""``rimless explore``: the explorer's page on a local server (``rimless.explore``)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import click

from rimless.cli._models import DEFAULT_MODEL, field_help, model_spec
from rimless.hybrid.params import ParameterError
from rimless.models import ALIASES


def _describe(cls: type, f: Any) -> tuple[str, str]:
    """A field's unit and help as the command line's options show them."""
    from rimless.cli._models import _doc_entries

    unit = f.metadata.get("unit", _doc_entries(cls).get(f.name, ("", ""))[0])
    return unit, field_help(cls, f)


@click.command()
@click.option("--model", "model", default=DEFAULT_MODEL, show_default=True,
              help="the model: a registered name (compliant, rigid, simplest, compass) or "
                   "package.module:ATTRIBUTE naming a ModelSpec")
@click.option("--port", type=click.IntRange(0, 65535), default=8050, show_default=True,
              help="the local port (0: a free one, printed)")
@click.option("--no-browser", is_flag=True, help="do not open the page in a browser")
@click.option("--out", "out_dir", default=".", show_default=True,
              help="the existing folder that 'export' writes into")
def explore(model: str, port: int, no_browser: bool, out_dir: str) -> None:
    """Serve the explorer on http://127.0.0.1:PORT/ (this machine only) until Ctrl-C or
    SIGTERM: a control per parameter of the model, and the walker, its time series, the
    return map with the fixed point, the gait's class, period, multipliers and
    feasibility, and a brute-force diagram, updated as a control moves. The page's state
    is in its URL; 'export' writes the figures (HTML) and a JSON of the parameters and
    results into --out and prints the equivalent command lines. Needs the 'explore'
    extra (Dash)."""
    if not Path(out_dir).is_dir() or not os.access(out_dir, os.W_OK):
        raise ParameterError(f"out: expected an existing, writable folder, received "
                             f"{out_dir!r}")
    from rimless._optional import require

    require("dash", "explore")
    from rimless.explore import controls_for
    from rimless.explore.app import serve

    model = ALIASES.get(model, model)
    spec = model_spec(model)  # (a ParameterError naming the models there are)
    try:
        serve(spec, controls_for(spec, _describe), port=port, open_browser=not no_browser,
              model_arg=model, out_dir=out_dir)
    except OSError as exc:  # the port taken, or not ours to bind
        raise ParameterError(f"port: expected a free local port, received {port} "
                             f"({exc.strerror or exc})") from None
