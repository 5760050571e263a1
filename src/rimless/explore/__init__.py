"""The explorer: a local web page where a parameter moves and the gait, its step map and
its stability follow (``rimless explore``).

Built on Dash (the ``explore`` extra), imported only by this package, which sits at the
top layer beside ``rimless.cli``, ``rimless.plotting`` and ``rimless.experiments``:
``controls`` (the controls and the URL state, from a model's params), ``compute`` (one
analysed run, the background diagram), ``figures`` (the panels as Plotly figure dicts)
and ``app`` (the page and its server, on 127.0.0.1 only).
"""

from rimless.explore.controls import Control, controls_for

__all__ = ["Control", "controls_for", "serve"]


def serve(*args, **kwargs):
    """``rimless.explore.app.serve`` (imports Dash; the ``explore`` extra)."""
    from rimless._optional import require

    require("dash", "explore")
    from rimless.explore.app import serve as _serve

    return _serve(*args, **kwargs)
