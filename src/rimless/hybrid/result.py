"""Result objects.

Per-step records as arrays, an optional sampled trajectory, the feasibility verdict; a
batch's summary per point with its last steps as one array.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rimless.hybrid.status import Outcome, Status

__all__ = ["BatchResult", "Feasibility", "FeasibilityCheck", "SimResult", "StepRecords",
           "Trajectory"]

# Records every engine gives for every step (model-specific ones are appended).
GENERIC_RECORDS = ("t", "t_start", "step_period", "step_length", "step_speed")


class StepRecords(Mapping[str, np.ndarray]):
    """One array per record, one entry per completed step (``records.t``, ``records["t"]``).

    ``t`` is the time of the reset that ends the step, ``y_minus``/``y_plus`` the states
    before and after it (n x N_STATE, named ``state_names``), ``section`` the post-reset
    section coordinates (named ``section_names``). Each state's column is a record of its
    own, ``<state>_minus`` and ``<state>_plus`` (``records.th1dot_plus``), under the names
    the DataFrame of ``to_pandas`` gives it; ``keys()`` lists them with the rest.
    """

    def __init__(self, data: Mapping[str, np.ndarray], state_names: tuple[str, ...] = (),
                 section_names: tuple[str, ...] = ()):
        self._data = {k: np.asarray(v) for k, v in data.items()}
        self.state_names, self.section_names = tuple(state_names), tuple(section_names)
        # <state>_minus / _plus -> (the array, its column), for the states the data has
        cols = {}
        for key, suffix in (("y_minus", "minus"), ("y_plus", "plus")):
            if key in self._data and self._data[key].ndim == 2:
                for i, nm in enumerate(self.state_names[:self._data[key].shape[1]]):
                    cols[f"{nm}_{suffix}"] = (key, i)
        for i, nm in enumerate(self.section_names):  # a section not among the states
            if "section" in self._data and f"{nm}_plus" not in cols:
                cols[f"{nm}_plus"] = ("section", i)
        self._columns = {k: v for k, v in cols.items() if k not in self._data}

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    def __getitem__(self, key: str) -> np.ndarray:
        data = self.__dict__["_data"]
        if key in data:
            return data[key]
        src, i = self.__dict__["_columns"][key]
        return data[src][:, i]

    def __iter__(self) -> Iterator[str]:
        yield from self._data
        yield from self._columns

    def __len__(self) -> int:
        return len(self._data) + len(self._columns)

    @property
    def n(self) -> int:
        """Number of completed steps."""
        return int(self._data["t"].shape[0])

    def __repr__(self) -> str:
        names = list(self)
        more = f", ... {len(names) - 5} more" if len(names) > 5 else ""
        n = self.n if "t" in self._data else 0
        return f"StepRecords({n} steps: {', '.join(names[:5])}{more})"

    def to_pandas(self):
        """A DataFrame with one row per step; state arrays split into named columns."""
        import pandas as pd

        names = self.state_names
        cols: dict[str, Any] = {}
        for k, v in self._data.items():
            if v.ndim == 2:
                if k == "section":
                    continue  # a copy of columns of y_plus
                suffix = "minus" if k == "y_minus" else "plus"
                for i in range(v.shape[1]):
                    nm = names[i] if i < len(names) else f"y{i}"
                    cols[f"{nm}_{suffix}"] = v[:, i]
            else:
                cols[k] = v
        return pd.DataFrame(cols)


@dataclass(frozen=True)
class Trajectory:
    """A sampled trajectory, its columns named by the model's state names.

    An impact appears as two samples at the same time: the pre-impact state closes step k,
    the post-impact state opens step k + 1. A state's column by name: ``traj["th1"]`` or
    ``traj.th1``; as a table ``to_pandas()``, as a dataset with units ``to_xarray()``.

    Attributes
    ----------
    t : ndarray
        The sample times [``time_unit``].
    y : ndarray
        The states (n x N_STATE), column j named ``names[j]``.
    step : ndarray
        The index of the step each sample belongs to (the step ending at impact k has
        index k).
    names : tuple of str
        The state names (``ModelSpec.state_names``); ``y0``, ``y1`` ... where not given.
    units : mapping of str to str
        The unit of each state by name (``ModelSpec.state_units``).
    time_unit : str
        The unit of ``t`` (``ModelSpec.time_unit``).
    """

    t: np.ndarray
    y: np.ndarray
    step: np.ndarray
    names: tuple[str, ...] = ()
    units: Mapping[str, str] = field(default_factory=dict)
    time_unit: str = "s"

    def __post_init__(self) -> None:
        width = self.y.shape[1] if self.y.ndim == 2 else 0
        names = tuple(self.names)[:width]
        names += tuple(f"y{j}" for j in range(len(names), width))
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "units", dict(self.units))

    def __repr__(self) -> str:
        span = f", t = {self.t[0]:.6g} .. {self.t[-1]:.6g}" if len(self.t) else ""
        return f"Trajectory({len(self.t)} samples{span})"

    @property
    def columns(self) -> tuple[str, ...]:
        """The columns of ``to_pandas``: ``t``, ``step``, then the states by name."""
        return ("t", "step", *self.names)

    def __getitem__(self, name: str) -> np.ndarray:
        """The column ``name``: ``t``, ``step`` or a state (``traj["th1dot"]``)."""
        if name in ("t", "step"):
            return getattr(self, name)
        try:
            return self.y[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"{name!r}: expected one of {', '.join(self.columns)}") from None

    def __getattr__(self, name: str) -> np.ndarray:
        if name.startswith("_") or name not in self.__dict__.get("names", ()):
            raise AttributeError(name)
        return self[name]

    def unit(self, name: str) -> str:
        """The unit of the column ``name`` ("" for ``step`` and a state without one)."""
        return self.time_unit if name == "t" else "" if name == "step" else \
            self.units.get(name, "")

    def to_pandas(self):
        """A DataFrame, one row per sample: ``t``, ``step`` and one column per state.

        The units by column in ``df.attrs["units"]`` (pandas keeps no units of its own).
        """
        import pandas as pd

        df = pd.DataFrame({"t": self.t, "step": self.step,
                           **{n: self.y[:, j] for j, n in enumerate(self.names)}})
        df.attrs["units"] = {c: self.unit(c) for c in self.columns if self.unit(c)}
        return df

    def to_xarray(self):
        """An ``xarray.Dataset`` over ``sample``: each state a variable with its ``units``.

        ``t`` (with its units) and ``step`` are coordinates over ``sample`` (``t`` is not
        a dimension of its own: an impact gives two samples at one time).
        """
        from rimless._optional import require

        xr = require("xarray", "sweeps")
        ds = xr.Dataset({n: ("sample", self.y[:, j]) for j, n in enumerate(self.names)},
                        coords={"t": ("sample", self.t), "step": ("sample", self.step)})
        ds["t"].attrs.update(units=self.time_unit, long_name="time")
        ds["step"].attrs["long_name"] = "index of the step the sample belongs to"
        for n in self.names:
            ds[n].attrs["long_name"] = n
            if self.units.get(n):
                ds[n].attrs["units"] = self.units[n]
        ds.attrs["note"] = ("an impact is two samples at one time: the pre-impact state "
                            "closes step k, the post-impact state opens step k + 1")
        return ds


def _num(v: float) -> str:
    return f"{v:.3g}"


@dataclass(frozen=True)
class FeasibilityCheck:
    """One feasibility check of a result: a record's extreme against its bound.

    Attributes
    ----------
    name : str
        The check's name (its ``FeasibilitySpec``).
    record : str
        The record it reads.
    value : float
        The record's smallest (``bound="min"``) or largest (``"max"``) value over the
        verdict's steps.
    threshold : float
        The bound it is held to.
    bound : str
        "min": feasible when ``value >= threshold``; "max": when ``value <= threshold``.
    unit : str
        The unit of value and threshold.
    ok : bool
        Whether the value keeps the bound.
    failure : str
        What a failed check means ("the ground pulls").
    description : str
        What it checks and where its threshold comes from.
    """

    name: str
    record: str
    value: float
    threshold: float
    bound: str
    unit: str
    ok: bool
    failure: str = ""
    description: str = ""

    def describe(self) -> str:
        """The check in words.

        A failed one with what it means, "the ground pulls (normal force min -0.857 N < 0
        N)"; one that holds as its comparison, "normal force min 3.2 N >= 0 N".
        """
        unit = f" {self.unit}" if self.unit and self.unit != "1" else ""
        rel = (">=" if self.bound == "min" else "<=") if self.ok else (
            "<" if self.bound == "min" else ">")
        cmp = (f"{self.record.replace('_', ' ')} {_num(self.value)}{unit} {rel} "
               f"{_num(self.threshold)}{unit}")
        return cmp if self.ok else f"{self.failure} ({cmp})"

    def to_dict(self) -> dict[str, Any]:
        """The check as plain values (the CLI's JSON)."""
        return {"name": self.name, "record": self.record, "value": float(self.value),
                "threshold": float(self.threshold), "bound": self.bound, "unit": self.unit,
                "ok": bool(self.ok), "failure": self.failure,
                "description": self.description}


@dataclass(frozen=True)
class Feasibility:
    """The physical feasibility verdict of a result: the model's checks that apply.

    Attributes
    ----------
    checks : tuple of FeasibilityCheck
        The checks that apply at the result's parameters, in the model's order.
    steps : int
        How many of the last steps the checks read (the last period of a periodic gait,
        else the classifier's window; fewer when the run had fewer).
    """

    checks: tuple[FeasibilityCheck, ...]
    steps: int

    @property
    def feasible(self) -> bool:
        """Whether every check holds (True when none applies)."""
        return all(c.ok for c in self.checks)

    @property
    def failed(self) -> tuple[FeasibilityCheck, ...]:
        """The checks that do not hold."""
        return tuple(c for c in self.checks if not c.ok)

    def __getitem__(self, name: str) -> FeasibilityCheck:
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(f"no feasibility check {name!r} applies here; those that do: "
                       f"{', '.join(c.name for c in self.checks) or 'none'}")

    def __contains__(self, name: object) -> bool:
        return any(c.name == name for c in self.checks)

    def describe(self) -> str:
        """One line: "feasible" or "infeasible: the ground pulls (normal force min ...), ..."."""
        if not self.checks:
            return "feasible (no check applies)"
        if self.feasible:
            return "feasible"
        return "infeasible: " + ", ".join(c.describe() for c in self.failed)

    def to_dict(self) -> dict[str, Any]:
        """The verdict as plain values (the CLI's JSON)."""
        return {"feasible": self.feasible, "steps": self.steps,
                "checks": [c.to_dict() for c in self.checks]}

    def __repr__(self) -> str:
        return f"Feasibility({self.describe()})"


@dataclass(frozen=True)
class SimResult:
    """The outcome of ``simulate``.

    Attributes
    ----------
    status : Status or ModelStatus
        How the run ended: one of the engine's outcomes or one of its model's.
    reason : str
        Why, in a sentence (with the time of a failure).
    period : int or None
        The gait's period (None unless periodic); ``period_reason`` says why.
    params
        The parameters simulated.
    steps : StepRecords
        The per-step records.
    y0 : ndarray
        The initial state.
    t_final : float
        The time the run ended [the model's time unit].
    engine : str
        ``"fast"`` or ``"scipy"``.
    solver : SolverOptions
        The integrator settings used.
    trajectory : Trajectory or None
        The dense samples, when asked for.
    wall_time : float
        The run's wall-clock time [s].
    gait : GaitClass
        The gait class (kind ``failed`` when the walker fell or the run failed).
    feasibility : Feasibility or None
        The physical feasibility verdict of the gait's steps (``simulate`` sets it; None for
        a model that declares no checks, or a run without a completed step).
    """

    status: Outcome
    reason: str
    period: int | None
    period_reason: str
    params: Any
    steps: StepRecords
    y0: np.ndarray
    t_final: float
    engine: str
    solver: Any = None
    trajectory: Trajectory | None = None
    wall_time: float = field(default=0.0, compare=False)
    gait: Any = None
    feasibility: Feasibility | None = None

    @property
    def ok(self) -> bool:
        """Whether the walker walked until the requested end (``status`` is ``ok``)."""
        return self.status is Status.OK

    def __repr__(self) -> str:
        model = getattr(type(self.params), "MODEL", None)
        head = f"model={model!r}, " if model else ""
        return (f"SimResult({head}status={str(self.status)!r}, period={self.period}, "
                f"steps={self.steps.n}, t_final={round(float(self.t_final), 6)}, "
                f"engine={self.engine!r})")

    def last_period_mean(self, name: str) -> float:
        """Mean of a record over the last ``period`` steps.

        Over the detected period, or the last step's value when there is no period.
        """
        v = self.steps[name]
        if v.shape[0] == 0:
            return float("nan")
        p = self.period or 1
        return float(np.mean(v[-p:]))


@dataclass(frozen=True, eq=False)
class BatchResult:
    """Outcome of ``simulate_batch``.

    One row per point, and the points' last steps as one typed array.

    ``summary``: a ``pandas.DataFrame``, one row per point in order, of the per-point scalar
    columns (the parameters, ``params`` names them, then ``status``, ``reason``, ``period``,
    ``gait_class``, ... as ``simulate_batch`` documents; an analysis may add its own, e.g.
    a diagram's ``class`` and ``sweep``: ``with_columns``). ``last``: points x ``n_last`` x
    fields floats, the per-step ``fields`` (``ModelSpec.last_fields``) of each point's last
    ``n_last`` steps, oldest first, NaN where a run had fewer. ``units``: the unit of each
    column and field that has one (the generic times and speeds in the model's
    ``time_unit`` and ``length_unit``, the model's records from ``ModelSpec.record_units``).
    ``model``: the model's name.

    ``to_pandas()`` is the flat table (``<field>_<j>`` columns after the summary's),
    ``to_xarray()`` the dataset over (``point``, ``last``) with each variable's units;
    ``field(name)`` one field's points x n_last array; ``select``, ``with_columns`` and
    ``concat`` make new results.
    """

    summary: Any
    last: np.ndarray
    fields: tuple[str, ...]
    params: tuple[str, ...] = ()
    units: Mapping[str, str] = field(default_factory=dict)
    model: str = ""

    def __post_init__(self) -> None:
        last = np.asarray(self.last, dtype=float)
        object.__setattr__(self, "last", last)
        object.__setattr__(self, "fields", tuple(self.fields))
        object.__setattr__(self, "params", tuple(self.params))
        object.__setattr__(self, "units", dict(self.units))
        if last.ndim != 3 or last.shape[0] != len(self.summary) \
                or last.shape[2] != len(self.fields):
            raise ValueError(f"last: expected shape ({len(self.summary)}, n_last, "
                             f"{len(self.fields)}) (points, steps, fields), received "
                             f"{last.shape}")
        if len(set(self.fields)) != len(self.fields):
            raise ValueError(f"fields: expected distinct names, received {self.fields}")

    def __len__(self) -> int:
        return int(self.last.shape[0])

    def __repr__(self) -> str:
        return (f"BatchResult(model={self.model!r}, points={len(self)}, n_last={self.n_last}, "
                f"columns={list(self.summary.columns)}, fields={list(self.fields)})")

    @property
    def n_last(self) -> int:
        """The number of last steps kept per point."""
        return int(self.last.shape[1])

    def field(self, name: str) -> np.ndarray:
        """The per-step field ``name`` of the last steps: points x n_last (oldest first)."""
        try:
            return self.last[:, :, self.fields.index(name)]
        except ValueError:
            raise KeyError(f"{name!r}: expected one of the fields "
                           f"{', '.join(self.fields)}") from None

    def fields_of(self, names: Sequence[str]) -> np.ndarray:
        """The fields ``names`` of the last steps: points x n_last x len(names)."""
        for n in names:
            if n not in self.fields:
                raise KeyError(f"{n!r}: expected one of the fields {', '.join(self.fields)}")
        return self.last[:, :, [self.fields.index(n) for n in names]]

    def select(self, rows: Any) -> BatchResult:
        """The points ``rows`` (a boolean mask, indices or a slice), in that order."""
        idx = np.arange(len(self))[rows] if isinstance(rows, slice) else np.asarray(rows)
        if idx.dtype == bool:
            if idx.shape != (len(self),):
                raise ValueError(f"rows: expected a mask of {len(self)} points, received "
                                 f"shape {idx.shape}")
            idx = np.flatnonzero(idx)
        idx = idx.astype(np.int64).reshape(-1)
        return dataclasses.replace(self, summary=self.summary.iloc[idx].reset_index(drop=True),
                                   last=self.last[idx])

    def with_columns(self, columns: Mapping[str, Any]) -> BatchResult:
        """A copy with the summary's columns ``columns`` added or replaced.

        ``columns``: name -> a value, or one value per point.
        """
        summary = self.summary.copy()
        for k, v in columns.items():
            if k in self.fields:
                raise ValueError(f"columns: {k!r} is a per-step field of the result")
            summary[k] = v
        return dataclasses.replace(self, summary=summary)

    @classmethod
    def concat(cls, results: Sequence[BatchResult]) -> BatchResult:
        """The points of ``results`` one after the other.

        Results of one model, with the same fields and n_last.
        """
        import pandas as pd

        results = list(results)
        if not results:
            raise ValueError("results: expected at least one BatchResult, received none")
        first = results[0]
        for r in results[1:]:
            if r.fields != first.fields or r.n_last != first.n_last:
                raise ValueError(f"results: expected the fields {first.fields} over "
                                 f"{first.n_last} steps in every result, received "
                                 f"{r.fields} over {r.n_last}")
        return dataclasses.replace(
            first, summary=pd.concat([r.summary for r in results], ignore_index=True),
            last=np.concatenate([r.last for r in results], axis=0))

    def to_pandas(self):
        """One table, a row per point.

        The summary's columns, then for each field and j = 0 .. n_last-1 (oldest first) the
        column ``<field>_<j>`` (the table ``simulate_batch`` returned before it returned
        this).
        """
        import pandas as pd

        cols = {f"{name}_{j}": self.last[:, j, c]
                for c, name in enumerate(self.fields) for j in range(self.n_last)}
        return pd.concat([self.summary.reset_index(drop=True),
                          pd.DataFrame(cols, index=pd.RangeIndex(len(self)))], axis=1)

    @classmethod
    def from_pandas(cls, frame, fields: Sequence[str], n_last: int, *,
                    params: Sequence[str] = (), units: Mapping[str, str] | None = None,
                    model: str = "") -> BatchResult:
        """The inverse of ``to_pandas``.

        The table ``frame`` (a DataFrame, e.g. read back from a CSV file) whose columns
        ``<field>_<j>`` (every one of ``fields``, j = 0 .. ``n_last``-1) are the last steps
        and every other column the summary.
        """
        names = [f"{f}_{j}" for f in fields for j in range(n_last)]
        missing = [c for c in names if c not in frame.columns]
        if missing:
            raise KeyError(f"frame: expected the columns {', '.join(missing[:4])}"
                           f"{' ...' if len(missing) > 4 else ''}")
        last = np.stack([np.stack([frame[f"{f}_{j}"].to_numpy(dtype=float)
                                   for j in range(n_last)], axis=1) for f in fields],
                        axis=2).reshape(len(frame), n_last, len(fields))
        summary = frame[[c for c in frame.columns if c not in set(names)]]
        return cls(summary.reset_index(drop=True), last, tuple(fields), tuple(params),
                   units or {}, model)

    def to_xarray(self):
        """An ``xarray.Dataset`` over ``point`` (and ``last``, oldest first, for the fields).

        The parameters as coordinates over ``point``, every other summary column and every
        field a variable, with its ``units`` attribute where it has one. Missing values of
        the nullable columns as the sweep stores hold them: ``period`` (and any integer
        column) 0, a flag such as ``confirmed`` -1 (int8).
        """
        import pandas as pd

        from rimless._optional import require

        xr = require("xarray", "sweeps")
        n = len(self)
        coords: dict[str, Any] = {"point": np.arange(n), "last": np.arange(self.n_last)}
        data: dict[str, Any] = {}
        for col in self.summary.columns:
            s = self.summary[col]
            if isinstance(s.dtype, pd.BooleanDtype):
                v = s.to_numpy(dtype=float, na_value=-1.0).astype(np.int8)
            elif pd.api.types.is_extension_array_dtype(s.dtype) and s.dtype.kind in "iu":
                v = s.to_numpy(dtype=float, na_value=0.0).astype(np.int64)
            elif s.dtype == object:
                v = s.to_numpy().astype(str)
            else:
                v = s.to_numpy()
            if col in self.params:
                coords[col] = ("point", v)
            else:
                data[col] = ("point", v)
        for c, name in enumerate(self.fields):
            data[name] = (("point", "last"), self.last[:, :, c])
        ds = xr.Dataset(data, coords=coords)
        for k, u in self.units.items():
            if k in ds.variables:
                ds[k].attrs["units"] = u
        ds.attrs.update({"model": self.model,
                         "last_note": "the last n_last steps of each point, oldest first; "
                                      "NaN where a run had fewer"})
        return ds
