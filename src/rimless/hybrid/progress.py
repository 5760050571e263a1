"""Progress bars on stderr: tqdm on a terminal, one plain line per update elsewhere.

Every long computation of the package reports through ``bar`` (a tqdm bar): on a terminal
the usual redrawn bar, and where stderr is not a terminal (a log file, a CI job, a pipe)
a line per update at most every ``LINE_INTERVAL`` seconds, so that a log shows progress
without carriage returns. ``ticking`` keeps a bar's elapsed time moving while the work
inside it reports nothing of its own.
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["LINE_INTERVAL", "bar", "ticking"]

# [s] the shortest time between two lines in line mode: a 3-minute stage writes some 20
# lines, not one per point (RIMLESS_PROGRESS_INTERVAL overrides it).
LINE_INTERVAL = 10.0


def _interval() -> float:
    try:
        v = float(os.environ.get("RIMLESS_PROGRESS_INTERVAL", LINE_INTERVAL))
    except ValueError:
        return LINE_INTERVAL
    return v if v >= 0 else LINE_INTERVAL


def _is_terminal(fp: Any) -> bool:
    try:
        return bool(fp.isatty())
    except (AttributeError, ValueError):
        return False


def bar(*args: Any, lines: bool | None = None, **kw: Any):
    """A tqdm bar (the arguments of ``tqdm``), on stderr unless ``file=`` says otherwise.

    ``lines``: one plain line per update (at most every ``LINE_INTERVAL`` s, and the final
    state when it closes) instead of a redrawn bar; default: when the bar's file is not a
    terminal.
    """
    from tqdm.std import tqdm

    fp = kw.get("file") or sys.stderr
    if lines is None:
        lines = not _is_terminal(fp)
    if not lines:
        return tqdm(*args, **kw)

    class LineBar(tqdm):
        """A tqdm bar that writes a line per refresh and never a carriage return."""

        _last = ""

        def display(self, msg: str | None = None, pos: int | None = None) -> bool:
            text = (self.__str__() if msg is None else msg).strip()
            if text and text != self._last:
                self.fp.write(text + "\n")
                self.fp.flush()
                self._last = text
            return True

    kw["file"] = _Lines(fp)
    kw.setdefault("mininterval", _interval())
    kw.setdefault("maxinterval", max(kw["mininterval"], 10.0))
    kw.setdefault("ascii", True)
    kw.pop("position", None)
    return LineBar(*args, **kw)


class _Lines:
    """A file that passes on whole lines only: tqdm's own bare newlines and carriage
    returns (when a bar closes) are dropped."""

    def __init__(self, fp: Any):
        self.fp = fp

    def write(self, text: str) -> int:
        return self.fp.write(text) if text.strip() else 0

    def flush(self) -> None:
        self.fp.flush()

    def isatty(self) -> bool:
        return False


@contextmanager
def ticking(b: Any, interval: float | None = None) -> Iterator[Any]:
    """Refresh the bar ``b`` every ``interval`` seconds while the block runs.

    Its elapsed time moves although nothing updates it (default: every second on a
    terminal, ``LINE_INTERVAL`` in line mode); nothing for a disabled bar.
    """
    if getattr(b, "disable", True):
        yield b
        return
    every = interval if interval is not None else (
        _interval() if type(b).__name__ == "LineBar" else 1.0)
    stop = threading.Event()

    def run() -> None:
        while not stop.wait(every):
            b.refresh()

    t = threading.Thread(target=run, name="rimless-progress", daemon=True)
    t.start()
    try:
        yield b
    finally:
        stop.set()
        t.join()
