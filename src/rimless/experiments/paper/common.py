"""What the paper's run (``run.py``) and its sections (``physical.py``, ``report.py``) share:
the slope grids, the gait's class in the sweep vocabulary, the output folder and figure
saving. Here so that the sections import it, not the run that imports them (no cycle)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rimless.analysis.bifurcation import classify

__all__ = ["Outputs", "batch_classes", "gait_label", "grid", "save_fig"]


def grid(lo: float, hi: float, step: float) -> np.ndarray:
    """``lo`` to ``hi`` every ``step`` (both ends in), rounded to 1e-6."""
    n = int(round((hi - lo) / step)) + 1
    return np.round(np.linspace(lo, hi, n), 6)


def gait_label(res) -> str:
    """The class of one simulation in the sweep vocabulary (``period-p``, the walking class
    without a period, or the failure status)."""
    return classify(res.status.value, res.period, res.gait.kind)


def batch_classes(res) -> list[str]:
    """The ``class`` column of a ``simulate_batch`` result (from its summary's status,
    period and gait_class)."""
    s = res.summary
    return [classify(st, p, g) for st, p, g in zip(s.status, s.period, s.gait_class)]


@dataclass
class Outputs:
    out: Path
    files: list[str] = field(default_factory=list)
    numbers: dict[str, Any] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)

    def path(self, name: str) -> Path:
        self.files.append(name)
        return self.out / name


def save_fig(fig, o: Outputs, stem: str) -> None:
    """``fig`` as ``<stem>.png`` (200 dpi) and ``<stem>.pdf`` in ``o``."""
    from rimless.plotting.figures import save

    save(fig, o.path(f"{stem}.png"), dpi=200)
    save(fig, o.path(f"{stem}.pdf"))
