"""What a model declares to the engines: ``ModelSpec`` and its ``EventSpec`` entries.

A model is one folder ``rimless/models/<name>/``: its params dataclass (``MODEL = name``,
``vector()``), its kernels module (the physics as numba-compilable functions and the event
tables ``EV_*``, the contract of ``docs/adding-a-model.md``) and a ``SPEC = ModelSpec(...)``
naming them. The compiled engine reaches the model only through ``SPEC.kernels``.

``EventKind``, ``Event`` and ``HybridModel`` are the interface of the numpy models that the
scipy reference path (``rimless.hybrid.reference``) still runs on, until it calls the
kernels too.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from types import ModuleType
from typing import Any, Protocol, Union

import numpy as np

from rimless.hybrid.status import Status

__all__ = ["Event", "EventKind", "EventSpec", "HybridModel", "ModelSpec", "resolve"]

# A batch_last entry: a record name, or (column name, record a, record b) for a - b.
LastField = Union[str, tuple[str, str, str]]


@dataclass(frozen=True)
class EventSpec:
    """One event of a model, in the order of its kernels' ``EV_*`` arrays. ``reason``: the
    text a FAIL event ends a run with ("the walker fell back"; the time is appended)."""

    name: str
    reason: str = ""


@dataclass(frozen=True, eq=False)
class ModelSpec:
    """The Python-side description of a model (compared by identity).

    ``kernels``: import path of its kernels module. ``state_names``: len N_STATE.
    ``section``: the indices of y_plus that are the section coordinates, named
    ``section_names``. ``modes``: the names of its modes (mode index = position).
    ``events``: as the kernels' event tables. ``records``: the N_REC model record names in
    column order, ``bool_records`` the flags among them. ``checks``: the texts of
    ``step_check``'s results (with ``{tol:g}``), the first energy-like ones last
    (``check_tols`` says which tolerance each uses: "constraint" or "energy").
    ``initial_state(params, initial_rate) -> y0``; ``state_from_section(params, s) -> y``.
    ``batch_summaries``: (column, record, "min"|"max", "last"|"all") columns of a batch.
    ``batch_last``: the per-step fields a batch keeps for the last steps (besides the
    section, step period and speed): a record name, or (column, a, b) for a - b.
    ``sources``: files (relative to the kernels module's folder) the kernels compile code
    from, hashed into the engine's cache key (the kernels file itself always is).
    """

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
    batch_last: tuple[LastField, ...] = ()
    sources: tuple[str, ...] = ()
    check_tols: tuple[str, ...] = ()
    # The numpy model (HybridModel) the scipy reference path runs on, for a model that has
    # one, until that path calls the kernels (then this field goes).
    numpy_model: Callable[[Any], Any] | None = None

    def kernel_module(self) -> ModuleType:
        """The kernels module (imported)."""
        return importlib.import_module(self.kernels)

    @property
    def last_fields(self) -> tuple[str, ...]:
        """The names of a batch's per-step fields of the last steps, in order."""
        return tuple(f"{n}_plus" for n in self.section_names) + (
            "step_period", "step_speed") + tuple(
            e if isinstance(e, str) else e[0] for e in self.batch_last)

    def check_tol(self, check: int, constraint_tol: float, energy_tol: float) -> float:
        """The tolerance check ``check`` of ``step_check`` uses."""
        kind = self.check_tols[check] if check < len(self.check_tols) else "constraint"
        return energy_tol if kind == "energy" else constraint_tol


def resolve(model: Any = None) -> ModelSpec:
    """The ModelSpec of ``model``: a ModelSpec, a registered name, a params object or class
    (its ``MODEL``), or None for the default model. The registry (``rimless.models``) is
    found by name at run time: the engine package has no import of any model."""
    if isinstance(model, ModelSpec):
        return model
    registry = importlib.import_module("rimless.models")
    return registry.get(registry.DEFAULT if model is None else model)


class EventKind(Enum):
    FAILURE = "failure"   # terminal: the run ends with ``Event.status``
    MARKER = "marker"     # recorded, integration goes on (phase times, extrema)
    RESTART = "restart"   # terminal for the integrator only: restart there (kinks)


@dataclass(frozen=True)
class Event:
    """A scalar function g(t, y) whose zero crossing in ``direction`` matters (the
    reference path's numpy models). ``direction``: +1 upward crossings only, -1 downward
    only, 0 both (scipy's convention)."""

    name: str
    fn: Callable[[float, np.ndarray], float]
    direction: float
    kind: EventKind
    status: Status | None = None
    reason: str = ""


class HybridModel(Protocol):
    """What the reference path needs of a numpy model."""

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
        the map dissipates [J]."""
        ...

    def step_check(self, ys: np.ndarray, solver: Any, projected: np.ndarray) -> int:
        """Index of the first tolerance check the accepted points ``ys`` of a step fail,
        or -1; ``projected`` marks the points that a map projects next."""
        ...

    def summarize_step(self, t: np.ndarray, y: np.ndarray,
                       markers: Mapping[str, tuple[np.ndarray, np.ndarray]],
                       y_minus: np.ndarray, y_plus: np.ndarray,
                       restarts: Sequence[float] = (),
                       projected: np.ndarray | None = None) -> dict[str, float]:
        """Model-specific per-step records of one step."""
        ...
