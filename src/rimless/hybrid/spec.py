"""What a model declares to the engines.

``ModelSpec`` with its ``EventSpec``, ``RecordSpec``, ``FeasibilitySpec`` and
``ModelStatus`` entries.

A model is one folder ``rimless/models/<name>/``: its params dataclass (``MODEL = name``,
``vector()``), its kernels module (the physics as numba-compilable functions, the contract
of ``docs/adding-a-model.md``) and a ``SPEC = ModelSpec(...)`` that declares the rest as
data: its events (kind, direction, the status a FAIL event ends with), its records (unit,
description), its own failure statuses. The engines read those tables from the spec; the
kernels' index constants (``EV_<EVENT>``, ``R_<RECORD>``) are generated from it
(``rimless.hybrid.contract``), and ``check_model`` checks the kernels against it once, when
an engine is built.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import IntEnum
from types import ModuleType
from typing import Any

import numpy as np

from rimless.hybrid.params import ParamsBase
from rimless.hybrid.status import ModelStatus, Outcome, Status

__all__ = ["CheckSpec", "EventKind", "EventSpec", "FeasibilitySpec", "ModelSpec", "RecordSpec",
           "TerrainSpec", "resolve"]

# A batch_last entry: a record name, or (column name, record a, record b) for a - b.
LastField = str | tuple[str, str, str]


class EventKind(IntEnum):
    """What the engine does when an event fires (its value is the engine's code)."""

    MARKER = 0   # noted (``note_marker``); the solve goes on
    STEP = 1     # the step ends: ``reset`` maps y- to y+ (a heel strike)
    FAIL = 2     # the run ends with the event's ``status``
    RESTART = 3  # the solve ends and ``restart`` switches the mode (no step ends)


@dataclass(frozen=True)
class EventSpec:
    """One event of a model.

    The root of the kernels' ``event(mode, i, ...)`` with ``i = EV_<NAME>`` (generated from
    the position in ``ModelSpec.events``).

    Parameters
    ----------
    name : str
        A lower-case identifier; the kernels' index constant is ``EV_<NAME>``.
    kind : EventKind
        What the engine does when it fires.
    direction : int
        -1: fires where the value falls through 0, +1: where it rises, 0: either.
    status : str
        A FAIL event's outcome: the name of one of ``ModelSpec.statuses``. Empty otherwise.
    reason : str
        The text a FAIL event ends a run with ("the walker fell back"; the time is
        appended).
    needs_flow : bool
        The value reads the flow's outputs (``aux``), so the engine evaluates the flow first.
    start_check : bool
        Checked at every step's start: a value not positive there ends the run
        ``bad_start`` (the step's guard armed on the wrong side).
    """

    name: str
    kind: EventKind = EventKind.MARKER
    direction: int = -1
    status: str = ""
    reason: str = ""
    needs_flow: bool = False
    start_check: bool = False

    def __post_init__(self) -> None:
        _identifier("EventSpec name", self.name)
        object.__setattr__(self, "kind", EventKind(self.kind))
        if self.direction not in (-1, 0, 1):
            raise ValueError(f"EventSpec {self.name!r} direction: expected -1, 0 or 1, "
                             f"received {self.direction!r}")
        if (self.kind is EventKind.FAIL) != bool(self.status):
            raise ValueError(f"EventSpec {self.name!r}: a FAIL event names the status it "
                             f"ends with, and only a FAIL event does (kind "
                             f"{self.kind.name}, status {self.status!r})")


@dataclass(frozen=True)
class RecordSpec:
    """One per-step record of a model (a column the kernels' ``step_end`` writes at ``R_<NAME>``).

    Parameters
    ----------
    name : str
        A lower-case identifier: the column's name in every layer.
    unit : str
        Its unit ("m", "rad/s", "J"; "1" for a dimensionless number or a count).
    description : str
        What it is, in a line.
    discrete : bool
        Part of a step's combinatorial signature (a count or flag whose change makes the
        step map non-smooth: kink crossings, touchdowns); the continuations watch it.
    flag : bool
        A 0/1 flag, returned as bool.
    """

    name: str
    unit: str = ""
    description: str = ""
    discrete: bool = False
    flag: bool = False

    def __post_init__(self) -> None:
        _identifier("RecordSpec name", self.name)


@dataclass(frozen=True)
class CheckSpec:
    """One tolerance check of a model's ``step_check`` (its result i is check i).

    Parameters
    ----------
    text : str
        What failed, with ``{tol:g}`` for the tolerance ("the contact gap exceeded
        {tol:g} l").
    tolerance : str
        Which solver tolerance it uses: "constraint" (``SolverOptions.constraint_tol``) or
        "energy" (``SolverOptions.energy_tol``).
    """

    text: str
    tolerance: str = "constraint"

    def __post_init__(self) -> None:
        if self.tolerance not in ("constraint", "energy"):
            raise ValueError(f"CheckSpec tolerance: expected 'constraint' or 'energy', "
                             f"received {self.tolerance!r}")

    def format(self, **values: Any) -> str:
        """The text with its placeholders filled in (``tol``)."""
        return self.text.format(**values)

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class FeasibilitySpec:
    """One physical feasibility check of a model's results, evaluated on its per-step records.

    The check reads one record over the gait's steps (``rimless.hybrid.feasibility``: the
    last period of a periodic gait, else the classifier's window of last steps; a batch, the
    summary of the record over its last ``n_last`` steps) and compares its extreme with a
    bound: ``bound="min"``, the smallest value must be at least ``threshold``; ``"max"``,
    the largest at most ``threshold``. A value on the threshold passes.

    Parameters
    ----------
    name : str
        A lower-case identifier (the batch frame's ``feasibility_<name>`` columns).
    record : str
        The per-step record it reads (one of ``ModelSpec.records``).
    bound : {"min", "max"}
        "min": ``min(record) >= threshold`` is feasible; "max": ``max(record) <=
        threshold``.
    threshold : float or callable
        The bound, or ``threshold(params) -> float`` where it depends on the parameters
        (the model's units of the record).
    failure : str
        What a failed check means, in a few words ("the ground pulls").
    description : str
        What it checks and where the threshold comes from, in a sentence or two.
    unit : str
        The unit of the value and threshold (default: the record's unit).
    applies : callable, optional
        ``applies(params) -> bool``: whether the check applies at these parameters (None:
        always); one that does not apply is left out of the verdict.
    rtol : float
        A relative tolerance: a value within ``rtol * |threshold|`` beyond the threshold
        passes (the precision to which the model enforces the bound itself; 0 by default).
    """

    name: str
    record: str
    bound: str
    threshold: float | Callable[[Any], float]
    failure: str
    description: str = ""
    unit: str = ""
    applies: Callable[[Any], bool] | None = None
    rtol: float = 0.0

    def __post_init__(self) -> None:
        _identifier("FeasibilitySpec name", self.name)
        _identifier("FeasibilitySpec record", self.record)
        if self.bound not in ("min", "max"):
            raise ValueError(f"FeasibilitySpec {self.name!r} bound: expected 'min' or 'max', "
                             f"received {self.bound!r}")
        if not (isinstance(self.rtol, (int, float)) and self.rtol >= 0):
            raise ValueError(f"FeasibilitySpec {self.name!r} rtol: expected a number >= 0, "
                             f"received {self.rtol!r}")

    def threshold_at(self, params: Any) -> float:
        """The threshold at ``params``."""
        t = self.threshold
        return float(t(params) if callable(t) else t)

    def applies_at(self, params: Any) -> bool:
        """Whether the check applies at ``params``."""
        return True if self.applies is None else bool(self.applies(params))

    def passes(self, value: float, threshold: float) -> bool:
        """Whether ``value`` keeps the bound ``threshold`` (within ``rtol``)."""
        slack = self.rtol * abs(threshold)
        return bool(value >= threshold - slack if self.bound == "min"
                    else value <= threshold + slack)


@dataclass(frozen=True)
class TerrainSpec:
    """How a model walks on segment terrain (``rimless.analysis.terrain``).

    On segment terrain the ground between two consecutive footholds is a straight segment
    of its own slope. A model's state is written relative to its ground (angles from the
    slope normal, gravity tilted by the slope), so where the segment changes the state is
    re-expressed relative to the new one: ``retilt``. A step on the segment of slope
    ``new`` is then an ordinary step of the model with its slope parameter set to ``new``,
    from the re-tilted state (docs/model.md, "Segment terrain").

    Parameters
    ----------
    slope : str
        The name of the params field that is the slope [rad] (``slope``, ``gamma``).
    retilt : callable
        ``retilt(params, sections, old, new) -> states``: for m post-impact section points
        (m x dim, each relative to the segment of slope ``old[i]`` [rad], on which its heel
        strike happened) the full states (m x N_STATE) of the same configuration and
        velocities relative to the segment of slope ``new[i]``, the start of the step on
        it. With ``old == new`` it must equal ``state_from_section`` bit for bit (the
        terrain of zero roughness is the model's slope).
    description : str
        What ``retilt`` keeps and what it changes, in a sentence (point feet: angles about
        the vertical are kept, exactly).
    """

    slope: str
    retilt: Callable[[Any, np.ndarray, np.ndarray, np.ndarray], np.ndarray]
    description: str = ""

    def __post_init__(self) -> None:
        _identifier("TerrainSpec slope", self.slope)


def _identifier(what: str, name: Any) -> None:
    if not isinstance(name, str) or not name.isidentifier() or name != name.lower():
        raise ValueError(f"{what}: expected a lower-case identifier, received {name!r:.60}")


@dataclass(frozen=True, eq=False, kw_only=True)
class ModelSpec:
    """The declaration of a model, compared by identity.

    Everything the engines and the layers above read, as data; the kernels module holds only
    the physics (``docs/adding-a-model.md``).

    Parameters
    ----------
    name : str
        The model's name (the registry's, ``params_type.MODEL``).
    params_type : type
        Its frozen params dataclass (a ``ParamsBase``).
    kernels : str
        The import path of its kernels module (importable by name from a file, so that the
        compiled engine is cached).
    state_names : tuple of str
        The state's coordinates, N_STATE of them.
    section_names : tuple of str
        The section coordinates: names of the state (the post-impact state's coordinates
        the step map iterates).
    section : tuple of int, optional
        Their indices in the state; by default found by name (``state_names``), which is
        how a model should declare them (a section coordinate outside the state needs
        its index, and ``check_model`` then checks the names agree).
    modes : tuple of str
        The names of its modes (mode index = position).
    events : tuple of EventSpec
        Its events (event index = position; the kernels' ``EV_<NAME>``).
    records : tuple of RecordSpec
        Its per-step records (column = position; ``R_<NAME>``); a plain name stands for
        ``RecordSpec(name)``.
    checks : tuple of CheckSpec
        Each of ``step_check``'s results: its text (with ``{tol:g}``) and which tolerance
        it uses; a plain text stands for ``CheckSpec(text)``.
    initial_state : callable
        ``initial_state(params, initial_rate) -> y0``, the default start of ``simulate``.
    state_from_section : callable
        ``state_from_section(params, s) -> y``, the post-impact state of a section point.
    batch_summaries : tuple
        (column, record, "min"|"max", "last"|"all") columns of a batch.
    batch_last : tuple
        The per-step fields a batch keeps for the last steps (besides the section, step
        period and speed): a record name, or (column, a, b) for a - b.
    sources : tuple of str
        Files (relative to the kernels module's folder) the kernels compile code from,
        hashed into the engine's cache key (the kernels file itself always is, and so is
        the generated ``_contract.py`` beside it).
    initial_rate : float
        The default of ``initial_state``'s rate (the model's units), used by every entry
        point when none is given.
    tangent_limit : callable, optional
        ``tangent_limit(params)``: why the tangent model (``rimless.hybrid.tangent``) cannot
        differentiate the map at these parameters, or None when it can (no function: always
        can); the step map then uses finite differences and says why.
    statuses : tuple of ModelStatus
        The model's own failure outcomes, which its FAIL events name.
    feasibility : tuple of FeasibilitySpec
        The physical feasibility checks of its results (``SimResult.feasibility``, a
        batch's ``feasible`` and ``feasibility_<name>`` columns): each reads one record,
        which ``batch_summaries`` must summarise over the last steps with the check's
        bound (``min`` or ``max``).
    parameters : tuple of str
        The names of the slots of the runtime parameter vector ``params.vector()`` (the
        kernels' ``P_<NAME>``, in this order), generated into ``_contract.py`` with
        ``N_P``.
    accumulators : tuple of str
        The names of the per-step accumulator slots (``A_<NAME>``, ``N_ACC``).
    state_units : mapping of str to str
        The unit of each state coordinate by its name (``{"th1dot": "rad/s"}``): the units
        of the section's ``<name>_plus`` in every table and store.
    time_unit, length_unit : str
        The units of its times and lengths, as the outputs print them.
    t_end : float
        The duration of a brute-force run (enough steps for the gait classification: 24
        after the transient) [time_unit].
    transient : float
        The time discarded before the gait is classified [time_unit].
    max_extension : float
        The most time run past ``t_end`` while the tail still contracts [time_unit].
    max_step : float, optional
        The model's default cap on the integration step (``SolverOptions.max_step`` None
        takes it) [time_unit]: by default the paper's 1 ms (what every model ran with
        before issue 27); None: no cap (the step-size control alone), right for a smooth
        flow on the model's own time scale (the dimensionless simplest walker declares
        it).
    animation : float
        The length of an animation [time_unit].
    start_section : callable, optional
        ``start_section(params) -> s``: a section point on or near the model's gait at these
        parameters, the start of the analyses' brute-force runs (orbit searches,
        continuation, Lyapunov exponents); None: the section of ``initial_state`` at
        ``initial_rate``.
    geometry : callable, optional
        ``geometry(params, y, walked) -> {name: (n, 2) array}``: the walker's drawing in
        state y as named polylines on the page (x right, y up, in ``length_unit``; n = 1 is
        a point, ``"ground"`` the ground), ``walked`` the distance along the slope walked
        before this step (where a model whose state holds no position puts its stance foot);
        None: ``rimless animate`` refuses it.
    terrain : TerrainSpec, optional
        How its state meets a change of the ground's slope between footholds (segment
        terrain: ``rimless.analysis.terrain``, the MFPT and the gait sensitivity norm);
        None: the terrain analyses refuse the model.

    Notes
    -----
    The defaults from ``time_unit`` on fit the model: the command line and the analyses
    take them wherever the caller gives none.
    """

    name: str
    params_type: type[ParamsBase]
    kernels: str
    state_names: tuple[str, ...]
    section: tuple[int, ...] = ()
    section_names: tuple[str, ...]
    modes: tuple[str, ...]
    events: tuple[EventSpec, ...]
    records: tuple[RecordSpec, ...]
    checks: tuple[CheckSpec, ...]
    initial_state: Callable[[Any, float], np.ndarray]
    state_from_section: Callable[[Any, np.ndarray], np.ndarray]
    batch_summaries: tuple[tuple[str, str, str, str], ...] = ()
    batch_last: tuple[LastField, ...] = ()
    sources: tuple[str, ...] = ()
    initial_rate: float = 5.0
    tangent_limit: Callable[[Any], str | None] | None = None
    statuses: tuple[ModelStatus, ...] = ()
    feasibility: tuple[FeasibilitySpec, ...] = ()
    parameters: tuple[str, ...] = ()
    accumulators: tuple[str, ...] = ()
    state_units: Mapping[str, str] = field(default_factory=dict)

    # defaults that fit the model (the docstring's last paragraph)
    time_unit: str = "s"
    length_unit: str = "m"
    t_end: float = 30.0
    transient: float = 20.0
    max_extension: float = 30.0
    max_step: float | None = 1e-3
    animation: float = 4.0
    start_section: Callable[[Any], np.ndarray] | None = None
    geometry: Callable[[Any, np.ndarray, float], dict[str, np.ndarray]] | None = None
    terrain: TerrainSpec | None = None

    def __post_init__(self) -> None:
        # a plain record name is RecordSpec(name); a status given by name, ModelStatus(name)
        object.__setattr__(self, "records", tuple(
            r if isinstance(r, RecordSpec) else RecordSpec(r) for r in self.records))
        object.__setattr__(self, "statuses", tuple(
            s if isinstance(s, ModelStatus) else ModelStatus(s) for s in self.statuses))
        object.__setattr__(self, "events", tuple(self.events))
        if not self.section:  # the section's coordinates by name: their indices follow
            missing = [n for n in self.section_names if n not in self.state_names]
            if missing:
                raise ValueError(f"ModelSpec section_names: expected names of the state "
                                 f"({', '.join(self.state_names)}), received "
                                 f"{', '.join(map(repr, missing))}")
            object.__setattr__(self, "section", tuple(
                self.state_names.index(n) for n in self.section_names))
        object.__setattr__(self, "feasibility", tuple(self.feasibility))
        object.__setattr__(self, "checks", tuple(
            c if isinstance(c, CheckSpec) else CheckSpec(c) for c in self.checks))
        for what in ("parameters", "accumulators"):
            names = tuple(getattr(self, what))
            for n in names:
                if not isinstance(n, str) or not n.isidentifier():
                    raise ValueError(f"ModelSpec {what}: expected identifiers, received "
                                     f"{n!r:.60}")
            object.__setattr__(self, what, names)

    @property
    def record_names(self) -> tuple[str, ...]:
        """The model's record names, in column order."""
        return tuple(r.name for r in self.records)

    @property
    def bool_records(self) -> tuple[str, ...]:
        """The records that are 0/1 flags (returned as bool)."""
        return tuple(r.name for r in self.records if r.flag)

    @property
    def discrete_records(self) -> tuple[str, ...]:
        """The records of a step's combinatorial signature (``RecordSpec.discrete``)."""
        return tuple(r.name for r in self.records if r.discrete)

    @property
    def record_units(self) -> dict[str, str]:
        """The unit of every record that declares one, name -> unit."""
        return {r.name: r.unit for r in self.records if r.unit}

    def record(self, name: str) -> RecordSpec:
        """The declaration of record ``name``."""
        for r in self.records:
            if r.name == name:
                return r
        raise KeyError(f"model {self.name!r} has no record {name!r}; its records: "
                       f"{', '.join(self.record_names)}")

    def feasibility_column(self, check: FeasibilitySpec) -> str | None:
        """The batch column that gives ``check``'s value, or None where there is none.

        The first ``batch_summaries`` entry that summarises the check's record over the
        last steps with the check's bound (``min`` or ``max``).
        """
        return next((col for col, rec, how, over in self.batch_summaries
                     if rec == check.record and how == check.bound and over == "last"), None)

    @property
    def status_codes(self) -> tuple[Outcome, ...]:
        """Every outcome of a run of this model, in the order of the engines' codes.

        The engine's own (``Status``), then the model's (``statuses``).
        """
        return tuple(Status) + self.statuses

    def status_of(self, code: int) -> Outcome:
        """The outcome of an engine's status code."""
        return self.status_codes[int(code)]

    def status(self, name: str) -> Outcome:
        """The outcome named ``name`` (the engine's or the model's)."""
        for s in self.status_codes:
            if s == name:
                return s
        raise KeyError(f"model {self.name!r} has no status {name!r}; its outcomes: "
                       f"{', '.join(self.status_codes)}")

    def kernel_module(self) -> ModuleType:
        """The kernels module (imported)."""
        return importlib.import_module(self.kernels)

    @property
    def last_fields(self) -> tuple[str, ...]:
        """The names of a batch's per-step fields of the last steps, in order."""
        return tuple(f"{n}_plus" for n in self.section_names) + (
            "step_period", "step_speed") + tuple(
            e if isinstance(e, str) else e[0] for e in self.batch_last)

    @property
    def step_event(self) -> str:
        """The name(s) of the model's step-ending (STEP) events, for reason texts."""
        return "/".join(e.name for e in self.events if e.kind is EventKind.STEP) or "step"

    @property
    def start_event(self) -> str:
        """The name of the first event checked at every step's start (``start_check``)."""
        return next((e.name for e in self.events if e.start_check), self.step_event)

    def event_table(self, field: str) -> np.ndarray:
        """One column of the event table, in event order, as the engines read it.

        ``kind`` (EventKind codes), ``direction``, ``status`` (status codes, 0 for none),
        ``needs_flow`` or ``start_check``.
        """
        if field == "kind":
            return np.array([int(e.kind) for e in self.events], dtype=np.int64)
        if field == "direction":
            return np.array([float(e.direction) for e in self.events], dtype=np.float64)
        if field == "status":
            codes = [str(c) for c in self.status_codes]
            return np.array([codes.index(e.status) if e.status else 0 for e in self.events],
                            dtype=np.int64)
        if field in ("needs_flow", "start_check"):
            return np.array([bool(getattr(e, field)) for e in self.events], dtype=np.bool_)
        raise ValueError(f"event_table: expected kind|direction|status|needs_flow|"
                         f"start_check, received {field!r}")

    def check_tol(self, check: int, constraint_tol: float, energy_tol: float) -> float:
        """The tolerance check ``check`` of ``step_check`` uses."""
        return energy_tol if self.checks[check].tolerance == "energy" else constraint_tol


def resolve(model: Any = None) -> ModelSpec:
    """The ModelSpec of ``model``.

    A ModelSpec, a registered name, a params object or class (its ``MODEL``), or None for
    the default model. The registry (``rimless.models``) is found by name at run time: the
    engine package has no import of any model.
    """
    if isinstance(model, ModelSpec):
        return model
    registry = importlib.import_module("rimless.models")
    return registry.get(registry.DEFAULT if model is None else model)
