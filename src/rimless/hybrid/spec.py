"""The small interface every hybrid model offers to the simulator.

A model is a flow (the continuous stance dynamics), a guard (impact when it crosses zero
downwards), a reset (the impact map plus relabelling), a section (the free coordinates on
the post-impact Poincare section) and a list of events. The simulator knows nothing else
about it, so the compliant wheel and the rigid rimless wheel run on the same integrator.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Any, Callable, Mapping, Protocol, Sequence

import numpy as np

from rimless.hybrid.status import Status

__all__ = ["EventKind", "Event", "HybridModel"]


class EventKind(Enum):
    FAILURE = "failure"   # terminal: the run ends with ``Event.status``
    MARKER = "marker"     # recorded, integration goes on (phase times, extrema)
    RESTART = "restart"   # terminal for the integrator only: restart there (kinks)


@dataclass(frozen=True)
class Event:
    """A scalar function g(t, y) whose zero crossing in ``direction`` matters.

    ``direction``: +1 upward crossings only, -1 downward only, 0 both (scipy's convention).
    """

    name: str
    fn: Callable[[float, np.ndarray], float]
    direction: float
    kind: EventKind
    status: Status | None = None
    reason: str = ""


class HybridModel(Protocol):
    """What the simulator needs of a model."""

    name: str
    params: Any
    state_dim: int
    section_names: tuple[str, ...]
    record_names: tuple[str, ...]
    events: Sequence[Event]

    def initial_state(self, **kwargs: Any) -> np.ndarray: ...
    def flow(self, t: float, y: np.ndarray) -> np.ndarray: ...
    def guard(self, t: float, y: np.ndarray) -> float: ...
    def reset(self, y: np.ndarray) -> np.ndarray: ...
    def section(self, y: np.ndarray) -> np.ndarray: ...
    def progress(self, y: np.ndarray) -> float: ...

    def at_restart(self, name: str, y: np.ndarray) -> tuple[np.ndarray, float]:
        """At the RESTART event ``name``: the state to restart from and the kinetic energy
        the map dissipates [J]. Needed only by models with RESTART events."""
        ...

    def step_check(self, ys: np.ndarray, solver: Any, projected: np.ndarray) -> int:
        """Index of the first tolerance check the accepted points ``ys`` of a step fail
        (``rimless.hybrid.reasons.CONSTRAINT_CHECKS``), or -1; ``projected`` marks the points
        that a map (kink, impact) projects next."""
        ...

    def summarize_step(self, t: np.ndarray, y: np.ndarray,
                       markers: Mapping[str, tuple[np.ndarray, np.ndarray]],
                       y_minus: np.ndarray, y_plus: np.ndarray,
                       restarts: Sequence[float] = (),
                       projected: np.ndarray | None = None) -> dict[str, float]:
        """Model-specific per-step records from the accepted points ``(t, y)`` of the step
        (impact included), the marker crossings ``name -> (times, states)``, the losses
        of the step's restart maps and the mask of the points a map projects next."""
        ...


# ---- the model contract (docs: /work/prompts/contract.md) --------------------------------
@dataclass(frozen=True)
class EventSpec:
    name: str
    reason: str = ""          # FAIL events: the reason text ("the wheel fell back")


@dataclass(frozen=True)
class ModelSpec:
    """The Python-side description of a model whose physics is its kernels module."""

    name: str
    params_type: type
    kernels: str
    state_names: tuple[str, ...]
    section: tuple[int, ...]
    section_names: tuple[str, ...]
    modes: tuple[str, ...]
    events: tuple[EventSpec, ...]
    records: tuple[str, ...]
    bool_records: tuple[str, ...]
    checks: tuple[str, ...]
    initial_state: Callable[[Any, float], np.ndarray]
    state_from_section: Callable[[Any, np.ndarray], np.ndarray]
    batch_summaries: tuple[tuple[str, str, str, str], ...] = ()
    batch_last: tuple[str, ...] = ()
    sources: tuple[str, ...] = ()

    def kernel_module(self):
        import importlib

        return importlib.import_module(self.kernels)
