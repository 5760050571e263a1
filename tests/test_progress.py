"""Progress in every long stage (issue 26.5), and plain lines where stderr is not a
terminal: no carriage return in a log."""

import io
import time

from rimless.hybrid.progress import bar, ticking


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_lines_when_not_a_terminal(monkeypatch):
    monkeypatch.setenv("RIMLESS_PROGRESS_INTERVAL", "0")
    out = io.StringIO()
    b = bar(total=3, desc="work", unit="pt", file=out)
    for _ in range(3):
        b.update(1)
    b.close()
    text = out.getvalue()
    assert "\r" not in text
    lines = text.splitlines()
    assert len(lines) >= 2 and lines[-1].startswith("work: 100%") and "3/3" in lines[-1]


def test_a_redrawn_bar_on_a_terminal():
    out = _Tty()
    b = bar(total=2, desc="work", file=out)
    b.update(2)
    b.close()
    assert "\r" in out.getvalue()


def test_ticking_moves_the_clock_of_a_silent_stage(monkeypatch):
    """A stage bar that nothing updates still shows its time passing (the paper's Lyapunov
    stage showed 00:00 for 3 min 20 s)."""
    out = io.StringIO()
    b = bar(total=1, desc="stage", file=out, lines=True, mininterval=0,
            bar_format="{desc} {elapsed}")
    with ticking(b, interval=0.05):
        # a sleep, not a bound: the clock shown is a wall clock, and it must move while
        # nothing updates the bar (the lines written inside the block, before any update)
        time.sleep(1.5)
    during = out.getvalue()
    b.update(1)
    b.close()
    shown = [line.split()[-1] for line in during.splitlines()]
    assert "00:00" in shown and "00:01" in shown, shown


def test_ticking_a_disabled_bar_does_nothing():
    b = bar(total=1, disable=True)
    with ticking(b, interval=0.01):
        pass
    b.close()
