"""Parameter sweeps.

All cores by default, a Dask cluster when asked, an incremental Zarr store that survives
interruption and detects damage.

The grid is cut into blocks aligned with the Zarr chunks (no two tasks ever write one
chunk). Each task simulates its block with the fast batch function, from the paper's
initial condition at every point, so a point's result does not depend on the grid or the
order of the tasks. Results are written block by block, and each point's ``checksum`` (a
hash of its index and of every other variable) last: a block counts as done only when every
point's checksum matches its data. A sweep killed at any moment and started again with the
same arguments computes only the blocks not done; a block whose data no longer match
(a chunk deleted, truncated or altered) is named on loading and recomputed on resuming.

One writer at a time: a sweep holds a lock on the file ``.S.lock`` beside its store ``S``
(it records the holder's process id), and a second writer is refused. A new store is built
in a hidden folder ``.S.creating-XXXX`` of the program's own (marked by a file inside it)
and renamed into place, so nothing the program did not create is ever deleted.
"""

from __future__ import annotations

import datetime as _dt
import glob
import hashlib
import itertools
import json
import math
import os
import re
import secrets
import shutil
import signal
import tempfile
import threading
import time
import warnings
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from rimless.analysis.confirmed import simulate_batch
from rimless.hybrid.batch import batch_units
from rimless.hybrid.cluster import BackendError, check_backend, dask_client
from rimless.hybrid.feasibility import column_attrs as feasibility_attrs
from rimless.hybrid.options import MAX_N_LAST, PeriodOptions, SolverOptions
from rimless.hybrid.params import ParameterError, bounded_int, flag, real_in, short_repr
from rimless.hybrid.scheduler import check_scheduler
from rimless.sweeps.grid import grid_params

__all__ = ["run_sweep", "load_sweep", "sweep_status", "SweepSpec", "Schema", "status_codes",
           "StoreDamageWarning", "Terminated", "BackendError", "store_lock"]

# Points per block (one task, one Zarr chunk): a block's batch is held in memory whole.
MAX_CHUNK_POINTS = 1_000_000



def status_codes(model: Any) -> list[str]:
    """The status names of a store of ``model`` (a ModelSpec), in the order of its codes.

    The engine's outcomes, then the model's own (``ModelSpec.status_codes``).
    """
    return [str(s) for s in model.status_codes]


REASON_WIDTH = 96
# What every store holds whatever the model (the verdict per point; the gait classifier's
# kind, ``failed`` for a failed run, the tail's contraction factor, and the shooting
# confirmation, -1 where it was not run, with the slowest multiplier), before the model's
# own columns. ``period`` 0: no period (or a failed run).
GENERIC: dict[str, npt.DTypeLike] = {
    "status": np.int8, "reason": f"<U{REASON_WIDTH}", "done": np.int8, "period": np.int16,
    "gait_class": "<U16", "contraction": np.float64, "confirmed": np.int8,
    "multiplier_re": np.float64, "multiplier_im": np.float64, "multiplier_abs": np.float64}
_CONFIRM = ("confirmed", "multiplier_re", "multiplier_im", "multiplier_abs")
_SCHEMA_ATTR = "variables"  # the store attribute that lists its Schema
# Means over the gait's period: a point that failed (status not ok) has no gait, so they are
# NaN there (its extremes over its last steps and its last steps themselves are data it
# has, and stay).
GAIT_ONLY = ("step_period_mean", "step_speed_mean")
# The store's own bookkeeping beside the results (documented in each one's attributes and
# in the dataset's ``bookkeeping``): a done flag and a checksum per point.
BOOKKEEPING = ("done", "checksum")
# The store attribute with the checksum of every other attribute and of every array's
# metadata (dtype, shape, chunks, fill value, compressor, attributes): an edited spec,
# status list, fill value, chunking or dtype is damage, named before any chunk is read.
_META_ATTR = "metadata_checksums"
_LONG_NAMES = {
    "status": "how the run ended (flag_meanings: the status names by code)",
    "reason": "why the run ended, in a sentence",
    "done": "1 where the point is computed and its data match its checksum (bookkeeping)",
    "period": "period of the gait in steps (0: none <= p_max, or a failed run)",
    "gait_class": "gait class: periodic, aperiodic, not_converged, too_short or failed",
    "contraction": "fitted contraction factor per step of the tail (NaN: none contracts)",
    "confirmed": "the period confirmed by shooting (1), not confirmed (0), not run (-1)",
    "multiplier_re": "real part of the slowest Floquet multiplier of the confirmed orbit",
    "multiplier_im": "imaginary part of the slowest Floquet multiplier",
    "multiplier_abs": "modulus of the slowest Floquet multiplier",
    "t_final": "time the run ended",
    "n_steps": "completed steps",
    "step_period_mean": "mean step period over the gait's last period (NaN: a failed run)",
    "step_speed_mean": "mean walking speed over the gait's last period (NaN: a failed run)",
    "wall_time": "wall-clock time of the point's run",
    "step_period": "step period",
    "step_speed": "mean speed of the step (step length / step period)",
    "checksum": "blake2b checksum of the point's data (0: not done; bookkeeping)",
}


def _units(model: Any) -> dict[str, str]:
    """The unit of each of a store's variables, name -> unit.

    The batch's (``batch_units``, from the model's declaration) and its feasibility
    columns'.
    """
    units = batch_units(model)
    units.update({k: a["units"] for k, a in feasibility_attrs(model).items()})
    return units


def _long_names(model: Any) -> dict[str, str]:
    """A ``long_name`` for every variable a store of ``model`` can hold.

    The generic ones (``_LONG_NAMES``), the section's post-impact coordinates, and the
    model's summaries and last-step fields from its records' descriptions.
    """
    out = dict(_LONG_NAMES)
    rec = {r.name: r.description or r.name.replace("_", " ") for r in model.records}
    for name in model.section_names:
        out[f"{name}_plus"] = f"post-impact {name} (the section coordinate)"
    for col, name, how, over in model.batch_summaries:
        where = "the last steps" if over == "last" else "the whole run"
        out[col] = (f"{'smallest' if how == 'min' else 'largest'} over {where} of: "
                    f"{rec.get(name, name)}")
    for entry in model.batch_last:
        if isinstance(entry, str):
            out[entry] = rec.get(entry, entry)
        else:
            out[entry[0]] = f"{entry[1]} - {entry[2]} ({rec.get(entry[1], entry[1])}, " \
                            f"minus {rec.get(entry[2], entry[2])})"
    return out


def _fill(dtype: Any, name: str) -> Any:
    """What a point holds before it is computed (and when it is not verified)."""
    kind = np.dtype(dtype).kind
    return (np.nan if kind == "f" else "" if kind == "U" else
            0 if name in ("done", "checksum") else -1)


@dataclass(frozen=True)
class Schema:
    """The variables of a store, in the order its checksums hash them (``checksum`` last).

    ``GENERIC``, then every other column of the summary of the ``BatchResult``
    ``simulate_batch`` returns for the model (its summaries such as the compliant wheel's
    ``normal_force_min``), then its per-step ``fields``, each stored as ``<name>`` over
    ``last``, so that the store holds what the model's batch gives, not a list kept here.
    """

    dtypes: dict[str, str]
    last: tuple[str, ...]

    @classmethod
    def from_result(cls, res) -> Schema:
        """The variables of a store of batches like ``res`` (a ``BatchResult``)."""
        dtypes = {k: np.dtype(t).str for k, t in GENERIC.items()}
        for col in res.summary.columns:
            if col in dtypes or col in res.params:
                continue
            kind = res.summary[col].dtype.kind
            if kind in "biuf":  # bool (flags) and integer as int8/int32, -1 when absent
                dtypes[col] = np.dtype(np.int8 if kind == "b" else np.int32 if kind in "iu"
                                       else np.float64).str
        dtypes.update({k: np.dtype(np.float64).str for k in res.fields})
        dtypes["checksum"] = np.dtype(np.uint64).str
        return cls(dtypes, tuple(res.fields))

    @classmethod
    def from_attrs(cls, attrs: Mapping[str, Any]) -> Schema | None:
        """The schema a store's attributes record, or None where they hold none."""
        try:
            d = json.loads(attrs[_SCHEMA_ATTR])
            return cls(dict(d["dtypes"]), tuple(d["last"]))
        except (KeyError, TypeError, ValueError):
            return None

    @classmethod
    def of_store(cls, attrs: Mapping[str, Any]) -> Schema:
        """The Schema of a store ``_open_checked`` accepted (it refuses one without)."""
        schema = cls.from_attrs(attrs)
        assert schema is not None, "_open_checked refuses a store without its variables list"
        return schema

    def to_attr(self) -> str:
        """The schema as the JSON text a store's attributes keep."""
        return json.dumps({"dtypes": self.dtypes, "last": list(self.last)})

    @property
    def hashed(self) -> tuple[str, ...]:
        """What a point's checksum covers, in this order."""
        return tuple(k for k in self.dtypes if k != "checksum")

    def fill(self, name: str) -> Any:
        """The fill value of the variable ``name``."""
        return _fill(self.dtypes[name], name)


_PARTIAL_MARK = "rimless-partial"  # inside a folder the program is building a store in
_LOCK_TEXT = "rimless sweep lock"
# Test-only hook: "SIGINT:3" makes a sweep send itself SIGINT after its 3rd block is written,
# so that a test's kill always lands mid-sweep, at a known block.
_TEST_SIGNAL = "RIMLESS_TEST_SIGNAL_AFTER_BLOCK"


class StoreDamageWarning(UserWarning):
    """Blocks of a sweep store whose data do not match their checksums."""


class Terminated(KeyboardInterrupt):
    """SIGTERM during a sweep, handled like Ctrl-C.

    The store stays resumable, a temporary store is removed; the command-line exit status is
    128 + 15.
    """

    exit_code = 128 + signal.SIGTERM


class SweepSpec:
    """Everything that determines the results: grid, fixed parameters, settings."""

    def __init__(self, dims: Mapping[str, list], fixed: Mapping[str, Any], t_end: float,
                 n_last: int, solver: SolverOptions, period: PeriodOptions,
                 chunk_points: int = 256, base: Any = None, model: Any = None,
                 initial: Any = None):
        if not isinstance(dims, Mapping) or not isinstance(fixed, Mapping):
            raise ParameterError(f"grid and fixed: expected mappings {{name: values}} and "
                                 f"{{name: value}}, received {short_repr(dims)} and "
                                 f"{short_repr(fixed)}")
        for name, vals in dims.items():
            if isinstance(vals, (str, bytes)) or not hasattr(vals, "__len__") or not len(vals):
                raise ParameterError(f"grid {name}: expected a non-empty sequence of values, "
                                     f"received {short_repr(vals)}")
        if initial is not None and not all(hasattr(initial, a)
                                           for a in ("dims", "key", "states")):
            raise ParameterError(f"initial: expected a BasinGrid (rimless.sweeps.basins) or "
                                 f"None, received {short_repr(initial)}")
        if not dims and initial is None:
            raise ParameterError("grid: expected at least one dimension with several values, "
                                 "received none")
        t_end = real_in("t_end", t_end, 0, lo_open=True, unit=" [the model's time unit]")
        n_last = bounded_int("n_last", n_last, 1, MAX_N_LAST)
        chunk_points = bounded_int("chunk_points", chunk_points, 1, MAX_CHUNK_POINTS)
        for name, v in (("solver", solver), ("period", period)):
            want = SolverOptions if name == "solver" else PeriodOptions
            if not isinstance(v, want):
                raise ParameterError(f"{name}: expected a {want.__name__}, received "
                                     f"{short_repr(v)}")
        # ``initial``: initial-state dimensions after the parameter ones (a basin map,
        # ``rimless.sweeps.basins.BasinGrid``): ``dims`` {name: values}, ``key()`` (its
        # JSON for the store's spec) and ``states(model, params, coords) -> y0 rows``.
        self.initial = initial
        self.param_dims = {k: list(v) for k, v in dims.items()}
        init_dims = {} if initial is None else {k: list(v) for k, v in initial.dims.items()}
        clash = sorted(set(init_dims) & set(self.param_dims))
        if clash:
            raise ParameterError(f"grid: expected initial-state dimensions apart from the "
                                 f"parameter ones, received {clash} in both")
        self.dims = dict(self.param_dims, **init_dims)
        self.fixed = dict(fixed)
        self.t_end, self.n_last = float(t_end), n_last
        self.solver, self.period = solver, period
        from rimless import models

        # the model: ``model`` (a name or a ModelSpec), else the one ``base`` belongs to
        self.model = models.get(model if model is not None else
                                base if base is not None else models.DEFAULT)
        base = self.model.params_type() if base is None else base
        # one per parameter point (validated); every initial state of it shares it
        self.points = grid_params(self.param_dims, self.fixed, base)
        self.base = base.replace(**self.fixed)
        self.shape = tuple(len(v) for v in self.dims.values())
        self._init_shape = tuple(len(v) for v in init_dims.values())
        self._n_init = math.prod(self._init_shape)
        self.chunks = self._chunk_shape(chunk_points)

    def _chunk_shape(self, target: int) -> tuple[int, ...]:
        """Blocks of about ``target`` points: whole trailing dimensions first."""
        chunks = [1] * len(self.shape)
        left = target
        for i in range(len(self.shape) - 1, -1, -1):
            chunks[i] = max(1, min(self.shape[i], left))
            left = max(1, left // chunks[i])
        return tuple(chunks)

    def blocks(self) -> list[tuple[slice, ...]]:
        """The grid's blocks (one Zarr chunk each), in C order."""
        return _blocks(self.shape, self.chunks)

    def key(self) -> dict[str, Any]:
        """What determines the results, as the store's ``spec`` attribute records it."""
        base = self.base.to_dict()
        for d in self.param_dims:
            base.pop(d)
        key = {"model": self.model.name, "dims": list(self.dims), "grid": self.dims,
               "fixed": base, "t_end": self.t_end, "n_last": self.n_last,
               "solver": asdict(self.solver), "period": asdict(self.period),
               "chunks": list(self.chunks)}
        if self.initial is not None:
            key["initial"] = self.initial.key()
        return key

    def block_points(self, block: tuple[slice, ...]) -> list:
        """The params of the block's points, in grid order."""
        return [self.points[i // self._n_init] for i in _flat_index(self.shape, block)]

    def block_y0(self, block: tuple[slice, ...]) -> np.ndarray | None:
        """The initial states of the block's points (None: the model's initial_state)."""
        if self.initial is None:
            return None
        idx = _flat_index(self.shape, block)
        sub = np.unravel_index(idx % self._n_init, self._init_shape)
        coords = {d: np.asarray(v, dtype=float)[j]
                  for (d, v), j in zip(self.initial.dims.items(), sub)}
        return self.initial.states(self.model, self.block_points(block), coords)


def _blocks(shape: tuple[int, ...], chunks: tuple[int, ...]) -> list[tuple[slice, ...]]:
    """The grid's blocks (one Zarr chunk each), in C order: block i is the i-th chunk."""
    ranges = [range(0, n, c) for n, c in zip(shape, chunks)]
    return [tuple(slice(a, min(a + c, n)) for a, c, n in zip(start, chunks, shape))
            for start in itertools.product(*ranges)]


def _flat_index(shape: tuple[int, ...], block: tuple[slice, ...]) -> np.ndarray:
    """Flat (C-order) grid index of every point of ``block``, in the block's C order."""
    axes = np.meshgrid(*[np.arange(s.start, s.stop) for s in block], indexing="ij")
    return np.ravel_multi_index(axes, shape).ravel()


def compute_block(points: list, t_end: float, n_last: int, solver: SolverOptions,
                  period: PeriodOptions, workers: int | None = None, model: Any = None,
                  y0: np.ndarray | None = None):
    """One task: the block's points of ``model`` (a ModelSpec) on the fast batch function.

    ``simulate_batch``'s ``BatchResult``, from ``y0`` (rows) when given.
    """
    return simulate_batch(points, t_end, model=model, solver=solver, period=period,
                          n_last=n_last, workers=workers, y0=y0)


def block_arrays(res, schema: Schema, codes: list[str]) -> dict[str, np.ndarray]:
    """The batch result ``res`` (a ``BatchResult``) as the flat arrays of the store's variables.

    A confirmation not run: its fill values; ``codes``: the store's status names
    (``status_codes``).
    """
    df = res.summary
    out = {"status": np.array([codes.index(s) for s in df.status], dtype=np.int8),
           "reason": df.reason.to_numpy().astype(f"<U{REASON_WIDTH}"),
           "period": df.period.to_numpy(dtype=float, na_value=0.0).astype(np.int16)}
    n = len(df)
    failed = out["status"] != codes.index("ok")
    for k, t in schema.dtypes.items():
        if k in out or k in ("done", "checksum"):
            continue
        if k in schema.last:
            out[k] = res.field(k)
        elif k not in df:  # confirmation not run
            out[k] = np.full(n, schema.fill(k), dtype=t)
        elif k in _CONFIRM or np.dtype(t).kind in "iu":
            out[k] = df[k].to_numpy(dtype=float, na_value=-1).astype(t)
        else:
            out[k] = np.asarray(df[k]).astype(t)
        if k in GAIT_ONLY:  # a failed point has no gait to average over
            out[k] = np.where(failed, np.nan, out[k])
    return out


def _template(spec: SweepSpec, schema: Schema):
    """Fill-value dataset over the whole grid.

    Broadcast views: no memory per point; Zarr does not write chunks that only hold the fill
    value.
    """
    import xarray as xr

    from rimless._version import __version__
    from rimless.provenance import git_revision

    dims = list(spec.dims)
    codes = status_codes(spec.model)
    coords = {d: np.asarray(v) for d, v in spec.dims.items()}
    coords["last"] = np.arange(spec.n_last)
    data = {}
    for k, t in schema.dtypes.items():
        last = k in schema.last
        data[k] = (dims + ["last"] if last else dims,
                   np.broadcast_to(np.asarray(schema.fill(k), dtype=t),
                                   spec.shape + ((spec.n_last,) if last else ())))
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update({
        "title": "rimless parameter sweep",
        "spec": json.dumps(spec.key(), sort_keys=True),
        "status_codes": json.dumps(codes),
        _SCHEMA_ATTR: schema.to_attr(),
        "rimless_version": __version__, "git_revision": git_revision(),
        "start_time": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "units": json.dumps({k: u for k, u in _units(spec.model).items()
                             if k in schema.dtypes}),
        "period_note": "0: no period <= p_max (or a failed run); last: oldest first",
    })
    for k, a in feasibility_attrs(spec.model).items():  # the verdict's columns, CF style
        if k in ds:
            ds[k].attrs.update(a)
    ds["status"].attrs["flag_meanings"] = " ".join(codes)
    ds["status"].attrs["flag_values"] = list(range(len(codes)))
    ds["checksum"].attrs["description"] = (
        "blake2b (8 bytes) of the point's flat grid index and of its bytes of "
        + ", ".join(schema.hashed) + "; 0: not done")
    # CF attributes per variable: units (the model's declaration; "1" for a flag, a count
    # or a number without one) and long_name; the text variables carry no units
    units, names = _units(spec.model), _long_names(spec.model)
    for key, var in ds.data_vars.items():
        vn = str(key)
        var.attrs.setdefault("long_name", names.get(vn, vn.replace("_", " ")))
        if var.dtype.kind != "U" and "flag_meanings" not in var.attrs:  # CF: flags none
            var.attrs.setdefault("units", units.get(vn, "1"))
    for gname in GAIT_ONLY:
        if gname in ds:
            ds[gname].attrs["comment"] = "NaN where the point failed (status not ok)"
    for d in spec.dims:  # a grid dimension: a parameter, or a basin map's coordinate
        ds[d].attrs["long_name"] = (f"initial {d}" if d not in spec.param_dims
                                    else f"the parameter {d}")
        unit = _param_unit(spec.model, d)
        if unit:
            ds[d].attrs["units"] = unit
    ds["last"].attrs["long_name"] = "the last n_last steps of each point, oldest first"
    ds.attrs["bookkeeping"] = (
        "done and checksum are the sweep's own bookkeeping, not results: done is 1 where "
        "the point is computed and its data match its checksum (load_sweep sets it); "
        "checksum covers the point's data. metadata_checksums covers every other "
        "attribute and every array's metadata.")
    enc = {}
    for name, var in ds.data_vars.items():
        enc[name] = {"chunks": spec.chunks + ((spec.n_last,) if "last" in var.dims else ())}
    return ds, enc


def _param_unit(model: Any, name: str) -> str:
    """The unit of the dimension ``name`` where the model declares one.

    An initial-state coordinate of a basin map (``ModelSpec.state_units``); "" otherwise.
    """
    return dict(model.state_units).get(name, "")


def _point_checksums(index: np.ndarray, arrays: Mapping[str, np.ndarray],
                     hashed: tuple[str, ...]) -> np.ndarray:
    """The checksum of every point.

    Blake2b (8 bytes) of its flat grid index and of its little-endian bytes of every
    variable in ``hashed`` (row i of each array is point i); never 0, which marks a point
    not done.
    """
    n = len(index)
    cols = [np.asarray(index, dtype="<i8").reshape(n, 1).view(np.uint8)]
    for k in hashed:
        a = np.asarray(arrays[k])
        a = np.ascontiguousarray(a.astype(a.dtype.newbyteorder("<"), copy=False))
        cols.append(a.reshape(n, -1).view(np.uint8))
    rows = np.concatenate(cols, axis=1)
    out = np.frombuffer(b"".join(hashlib.blake2b(r, digest_size=8).digest() for r in rows),
                        dtype="<u8").astype(np.uint64)
    out[out == 0] = 1
    return out


def _read_json(f: Path) -> Any:
    with open(f, encoding="utf-8") as fh:
        return json.load(fh)


def _metadata(path: Path) -> dict[str, Any]:
    """The store's metadata as its files hold them (Zarr format 2).

    ``attr:<key>`` for each root attribute (but ``metadata_checksums``), ``array:<name>``
    for each array (its ``.zarray``: dtype, shape, chunks, fill value, compressor; and its
    ``.zattrs``).
    """
    out: dict[str, Any] = {}
    root = _read_json(path / ".zattrs") if (path / ".zattrs").is_file() else {}
    for k, v in root.items():
        if k != _META_ATTR:
            out[f"attr:{k}"] = v
    for d in sorted(p for p in path.iterdir() if (p / ".zarray").is_file()):
        attrs = _read_json(d / ".zattrs") if (d / ".zattrs").is_file() else {}
        out[f"array:{d.name}"] = {".zarray": _read_json(d / ".zarray"), ".zattrs": attrs}
    return out


def _digest(v: Any) -> str:
    text = json.dumps(v, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.blake2b(text.encode(), digest_size=8).hexdigest()


def _seal(path: Path) -> None:
    """Record the checksum of every metadata item (``_metadata``) in the store's attributes.

    Then consolidate its metadata (``.zmetadata``: ``xarray.open_zarr`` opens it without a
    warning).
    """
    import zarr

    sums = {k: _digest(v) for k, v in _metadata(path).items()}
    group = zarr.open_group(str(path), mode="r+", zarr_format=2)
    group.attrs[_META_ATTR] = json.dumps(sums, sort_keys=True)
    zarr.consolidate_metadata(str(path), zarr_format=2)


def _check_metadata(path: Path) -> None:
    """Refuse a store whose metadata differ from what the sweep recorded (``_seal``).

    Every root attribute and every array's dtype, shape, chunks, fill value and attributes
    against its checksum, and the consolidated copy (``.zmetadata``) against the files; a
    store made before the checksums (no ``.zmetadata``, no ``metadata_checksums``) is read
    as before. Reads no chunk: a changed dtype or chunking is named, not decoded.
    """
    def damaged(what: str) -> ParameterError:
        return ParameterError(f"store {str(path)!r} is damaged: {what} differ from what the "
                              "sweep wrote; nothing was changed, choose another --store (or "
                              "run the sweep again into a new one)")

    try:
        root = _read_json(path / ".zattrs") if (path / ".zattrs").is_file() else {}
        meta = _metadata(path)
        consolidated = (_read_json(path / ".zmetadata")
                        if (path / ".zmetadata").is_file() else None)
    except (OSError, ValueError):
        raise ParameterError(f"store {str(path)!r}: not a readable sweep store (its "
                             "metadata cannot be read); nothing was changed") from None
    if not isinstance(root, dict):
        raise damaged("its attributes")
    if _META_ATTR not in root:
        if consolidated is not None and "spec" in root:
            raise damaged(f"its attributes (no {_META_ATTR})")
        return  # a store of an earlier rimless: no checksums to hold it to
    try:
        sums = json.loads(root[_META_ATTR])
        assert isinstance(sums, dict)
    except (TypeError, ValueError, AssertionError):
        raise damaged(f"its attributes ({_META_ATTR} unreadable)") from None
    gone = sorted(k[6:] for k in sums if k.startswith("array:") and k not in meta)
    if gone:
        raise ParameterError(f"store {str(path)!r} is incomplete (no {', '.join(gone)}): "
                             "damaged; nothing was changed, choose another --store")
    bad = sorted(k for k in set(sums) | set(meta)
                 if k not in sums or k not in meta or _digest(meta[k]) != sums[k])
    if bad:
        def name(k: str) -> str:
            kind, n = k.split(":", 1)
            return (f"the attribute {n!r}" if kind == "attr" else
                    f"the metadata of {n!r} (dtype, chunks, fill value or attributes)")
        raise damaged("its metadata (" + ", ".join(name(k) for k in bad[:4])
                      + (f" and {len(bad) - 4} more" if len(bad) > 4 else "") + ")")
    if consolidated is not None:
        cm = consolidated.get("metadata", {}) if isinstance(consolidated, dict) else {}
        files = {".zattrs": root, **{f"{k[6:]}/{f}": v[f] for k, v in meta.items()
                                      if k.startswith("array:") for f in v if v[f]}}
        if any(cm.get(k) != v for k, v in files.items()):
            raise damaged("its consolidated metadata (.zmetadata, what xarray.open_zarr "
                          "reads)")


def _open(path):
    import xarray as xr

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*[Cc]onsolidated metadata.*")
        return xr.open_zarr(path, consolidated=False)


def _open_checked(path: Path):
    """The store as a lazy dataset, after checking it is a complete rimless sweep store."""
    if not path.exists():
        raise ParameterError(f"store: expected an existing sweep store, received {str(path)!r}")
    if path.is_dir():
        _check_metadata(path)
    try:
        ds = _open(path)
    except Exception as exc:  # noqa: BLE001 - any unreadable folder
        raise ParameterError(f"store {str(path)!r}: not a readable sweep store "
                             f"({type(exc).__name__}); nothing was changed") from None
    if "spec" not in ds.attrs or "done" not in ds.data_vars:
        raise ParameterError(f"store {str(path)!r}: not a rimless sweep store; nothing was "
                             "changed")
    schema = Schema.from_attrs(ds.attrs)
    missing = ([v for v in schema.dtypes if v not in ds.data_vars] if schema
               else [f"its list of variables ({_SCHEMA_ATTR})"])
    if missing:
        raise ParameterError(f"store {str(path)!r} is incomplete (no {', '.join(missing)}): "
                             "made by another version of rimless sweep, or damaged; nothing "
                             "was changed, choose another --store")
    try:  # the checksums do not cover the coordinates: the spec does
        key = json.loads(ds.attrs["spec"])
        grid = dict(key["grid"], last=list(range(key["n_last"])))
        wrong = [d for d, v in grid.items() if ds[d].values.tolist() != v]
    except Exception:  # noqa: BLE001 - a damaged coordinate chunk or spec
        wrong = ["(unreadable)"]
    if wrong:
        raise ParameterError(f"store {str(path)!r} is damaged: its grid coordinates "
                             f"({', '.join(wrong)}) differ from the grid it was made for; "
                             "nothing was changed, choose another --store")
    return ds


def _write_block(path, spec: SweepSpec, schema: Schema, block, res) -> None:
    """Write one block's results (the ``BatchResult`` ``res``), its points' checksums last.

    They make the block done.
    """
    import xarray as xr

    dims = list(spec.dims)
    bshape = tuple(s.stop - s.start for s in block)
    flat = {k: np.asarray(v, dtype=schema.dtypes[k])
            for k, v in block_arrays(res, schema, status_codes(spec.model)).items()}
    flat["done"] = np.ones(len(flat["status"]), dtype=np.int8)
    flat["checksum"] = _point_checksums(_flat_index(spec.shape, block), flat, schema.hashed)
    data = {k: (dims + ["last"], v.reshape(bshape + (spec.n_last,))) if k in schema.last else
            (dims, v.reshape(bshape)) for k, v in flat.items()}
    region = dict(zip(dims, block))
    region_last = dict(region, last=slice(0, spec.n_last))
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*[Cc]onsolidated metadata.*")
        ds = xr.Dataset(data)
        ds[[k for k in ds.data_vars if k not in schema.last and k != "checksum"]].to_zarr(
            path, region=region, consolidated=False)
        ds[list(schema.last)].to_zarr(path, region=region_last, consolidated=False)
        ds[["checksum"]].to_zarr(path, region=region, consolidated=False)


def _read(arr, sub: tuple[slice, ...], chunks: tuple[int, ...], nb: list[int],
          bad: set[int]) -> np.ndarray:
    """``arr[sub]``, with zeros in the blocks of a chunk that cannot be read.

    When a chunk cannot be read, the read goes block by block, and the unreadable blocks'
    indices go to ``bad``.
    """
    try:
        return arr[sub]
    except Exception:  # noqa: BLE001 - a damaged chunk raises whatever its codec raises
        pass
    shape = tuple(s.stop - s.start for s in sub)
    out = np.zeros(shape + arr.shape[len(sub):], dtype=arr.dtype)
    for local in _blocks(shape, chunks):
        block = tuple(slice(s.start + o.start, s.stop + o.start) for s, o in zip(local, sub))
        try:
            out[local] = arr[block]
        except Exception:  # noqa: BLE001
            bad.add(int(np.ravel_multi_index([b.start // c for b, c in zip(block, chunks)],
                                             nb)))
    return out


def _verify(path: Path, shape: tuple[int, ...], chunks: tuple[int, ...],
            hashed: tuple[str, ...]):
    """Every point's data against its checksum.

    (done mask over the grid, sorted indices of the damaged blocks, the variables with an
    unreadable chunk). A block is done when all its points match, not yet computed when none
    of them has a checksum (a kill before its last write), damaged otherwise: a mismatch, or
    a chunk that cannot be read. Read in slabs of whole chunks of about 65536 points, so
    that memory stays bounded.
    """
    import zarr

    group = zarr.open_group(str(path), mode="r", zarr_format=2)
    nb = [-(-n // c) for n, c in zip(shape, chunks)]
    inner = int(np.prod(shape[1:], dtype=np.int64))
    step = chunks[0] * max(1, (1 << 16) // max(1, inner * chunks[0]))
    done = np.zeros(shape, dtype=bool)
    damaged: set[int] = set()
    unreadable_vars: set[str] = set()
    for a in range(0, shape[0], step):
        sub = (slice(a, min(a + step, shape[0])),) + tuple(slice(0, n) for n in shape[1:])
        sub_shape = tuple(s.stop - s.start for s in sub)
        n = int(np.prod(sub_shape))
        unreadable: set[int] = set()
        stored = _read(group["checksum"], sub, chunks, nb, unreadable).reshape(n)
        damaged |= unreadable  # a lost checksum chunk cannot vouch for its block
        bad: set[int] = set()
        data = {}
        for k in hashed:
            before = len(bad)
            data[k] = _read(group[k], sub, chunks, nb, bad).reshape(n, -1)
            if len(bad) > before:
                unreadable_vars.add(k)
        if unreadable:
            unreadable_vars.add("checksum")
        idx = np.indices(sub_shape).reshape(len(shape), n)
        idx[0] += a
        bid = np.ravel_multi_index([i // c for i, c in zip(idx, chunks)], nb)
        has = stored != 0
        match = np.zeros(n, dtype=bool)
        if has.any():
            sel = np.flatnonzero(has)
            match[sel] = _point_checksums(a * inner + sel, {k: v[sel] for k, v in
                                                            data.items()},
                                          hashed) == stored[sel]
        ids, pos, total = np.unique(bid, return_inverse=True, return_counts=True)
        n_has = np.bincount(pos, weights=has)
        n_match = np.bincount(pos, weights=match)
        ok = (n_match == total) & ~np.isin(ids, list(bad | unreadable))
        damaged |= {int(i) for i in ids[(n_has > 0) & ~ok]}
        done[sub] = np.isin(bid, ids[ok]).reshape(sub_shape)
    return done, sorted(damaged), unreadable_vars


def _name_blocks(ids: list[int], ds, chunks: tuple[int, ...], limit: int = 4) -> str:
    """``#i (dim a..b, ...)`` for the first few blocks of ``ids``."""
    dims = json.loads(ds.attrs["spec"])["dims"]
    nb = [-(-ds.sizes[d] // c) for d, c in zip(dims, chunks)]
    def fmt(x):
        return f"{x:g}" if isinstance(x, (float, np.floating)) else str(x)

    parts = []
    for i in ids[:limit]:
        where = []
        for d, j, c in zip(dims, np.unravel_index(i, nb), chunks):
            v = ds[d].values[j * c:(j + 1) * c]
            where.append(f"{d} {fmt(v[0])}" + (f"..{fmt(v[-1])}" if len(v) > 1 else ""))
        parts.append(f"#{i} ({', '.join(where)})")
    return "; ".join(parts) + (f" and {len(ids) - limit} more" if len(ids) > limit else "")


def _verify_store(path: Path, ds) -> tuple[np.ndarray, list[int], set[str], str]:
    """Verify an opened store.

    Returns (done mask, damaged block indices, variables with an unreadable chunk, a text
    naming the damaged blocks).
    """
    spec = json.loads(ds.attrs["spec"])
    shape = tuple(ds.sizes[d] for d in spec["dims"])
    chunks = tuple(spec["chunks"])
    done, damaged, unreadable = _verify(path, shape, chunks,
                                        Schema.of_store(ds.attrs).hashed)
    text = ""
    if damaged:
        text = (f"store {str(path)!r}: {len(damaged)} of "
                f"{math.prod(-(-n // c) for n, c in zip(shape, chunks))} "
                f"blocks damaged (data that do not match their checksums, or unreadable "
                f"chunks): {_name_blocks(damaged, ds, chunks)}")
    return done, damaged, unreadable, text


# what the store's name gets beside it: ".S.creating-XXXXXXXX" (the longest)
_PARTIAL_EXTRA = len(".") + len(".creating-") + 8


def _check_store_name(path: Path) -> None:
    """ParameterError unless the store's name leaves room for its lock and build folder.

    A name that fits but whose ``.S.creating-*`` does not failed after the first block was
    computed.
    """
    try:
        name_max = os.pathconf(path.absolute().parent, "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = 255
    n = len(os.fsencode(path.name))
    if n + _PARTIAL_EXTRA > name_max:
        raise ParameterError(f"store {str(path)[:80]!r}...: expected a name of at most "
                             f"{name_max - _PARTIAL_EXTRA} bytes (its lock and the folder it "
                             f"is built in are named after it), received {n}")


def _remove_partials(path: Path) -> None:
    """Remove what killed sweeps left of stores being created.

    Only folders that carry the program's mark (under the store's lock, so none is still
    being built).
    """
    for d in path.parent.glob(f".{glob.escape(path.name)}.creating-*"):
        mark = d / _PARTIAL_MARK
        try:
            ours = (d.is_dir() and not d.is_symlink() and mark.is_file()
                    and not mark.is_symlink() and mark.read_text().startswith(_PARTIAL_MARK))
        except OSError:
            ours = False
        if ours:
            shutil.rmtree(d, ignore_errors=True)


def _create_store(path: Path, spec: SweepSpec, schema: Schema) -> None:
    """Build the empty store in a hidden folder of the program's own and rename it into place.

    The folder has a fresh name and is marked inside: a sweep killed meanwhile leaves no
    half-made store.
    """
    _remove_partials(path)
    while True:
        partial = path.with_name(f".{path.name}.creating-{secrets.token_hex(4)}")
        try:
            partial.mkdir()
            break
        except FileExistsError:
            continue
    try:
        (partial / _PARTIAL_MARK).write_text(
            f"{_PARTIAL_MARK}: a sweep store being created by process {os.getpid()}\n")
        tmpl, enc = _template(spec, schema)
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*[Cc]onsolidated metadata.*")
            tmpl.to_zarr(partial / "store", mode="w-", encoding=enc, consolidated=False,
                         zarr_format=2)
        _seal(partial / "store")
        try:
            os.rename(partial / "store", path)
        except OSError:
            raise ParameterError(f"store {str(path)!r} appeared while it was being created; "
                                 "nothing was overwritten") from None
    finally:
        # a write still landing from zarr's own threads after a failure (a full disk)
        # can recreate files under the folder just removed: removed again until gone
        for _ in range(20):
            shutil.rmtree(partial, ignore_errors=True)
            if not os.path.lexists(partial):
                break
            time.sleep(0.05)


def _prepare_store(path: Path, spec: SweepSpec) -> tuple[np.ndarray, Schema]:
    """Reopen a store after checking it was made by the same spec and verifying its blocks.

    Damaged ones are recomputed; returns the done mask and the store's schema.
    """
    ds = _open_checked(path)
    stored = ds.attrs.get("spec")
    new = json.dumps(spec.key(), sort_keys=True)
    if stored != new:
        a, b = json.loads(stored or "{}"), json.loads(new)
        diff = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
        raise ParameterError(
            f"store {str(path)!r} holds a sweep with other settings (differs in: "
            f"{', '.join(diff)}); nothing was overwritten. Use a new --store, or the "
            "same arguments to resume")
    done, damaged, _, text = _verify_store(path, ds)
    if damaged:
        warnings.warn(f"{text}; recomputing them", StoreDamageWarning, stacklevel=3)
    return done, Schema.of_store(ds.attrs)


def _holder(lock_path: Path) -> str:
    """Who holds a lock, from the file its holder writes just after taking it."""
    for _ in range(20):
        try:
            m = re.search(r"process (\d+)", lock_path.read_text())
        except OSError:
            m = None
        if m:
            return f"process {m[1]}"
        time.sleep(0.05)  # taken this instant: its holder has not written yet
    return "another process"


@contextmanager
def store_lock(path: Path) -> Iterator[None]:
    """Hold the lock of store ``path`` (the file ``.S.lock`` beside it), or refuse.

    One writer at a time. The lock is the kernel's (flock, via filelock): it goes with its
    process, however that ends.
    """
    from filelock import FileLock, Timeout

    if not path.parent.is_dir():
        raise ParameterError(f"store {str(path)!r}: expected an existing folder to hold it, "
                             f"received {str(path.parent)!r}")
    lock_path = path.with_name(f".{path.name}.lock")
    try:
        ours = not os.path.lexists(lock_path) or (
            lock_path.is_file() and not lock_path.is_symlink()
            and lock_path.read_text()[:len(_LOCK_TEXT)] in ("", _LOCK_TEXT))
    except (OSError, UnicodeDecodeError):
        ours = False
    if not ours:
        raise ParameterError(f"store {str(path)!r}: {str(lock_path)!r} exists and is not a "
                             "lock of rimless; nothing was changed, choose another --store")
    lock = FileLock(str(lock_path))
    try:
        lock.acquire(timeout=0)
    except Timeout:
        raise ParameterError(f"store {str(path)!r} is in use by {_holder(lock_path)}; wait "
                             "for it to finish, or use another --store") from None
    except OSError as exc:
        raise ParameterError(f"store {str(path)!r}: cannot take its lock {str(lock_path)!r} "
                             f"({exc.strerror or exc})") from None
    try:
        fd = os.open(lock_path, os.O_WRONLY | os.O_TRUNC | getattr(os, "O_NOFOLLOW", 0))
        try:
            os.write(fd, f"{_LOCK_TEXT}\nprocess {os.getpid()}\n".encode())
        finally:
            os.close(fd)
        yield
    finally:
        lock.release()


@contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM raises ``Terminated`` (a KeyboardInterrupt) meanwhile, in the main thread."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise Terminated()

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)


def _test_signal() -> tuple[int, int] | None:
    spec = os.environ.get(_TEST_SIGNAL)
    if not spec:
        return None
    m = re.fullmatch(r"(SIG[A-Z]+):([0-9]+)", spec)
    if not m or not isinstance(getattr(signal, m[1], None), signal.Signals):
        raise ParameterError(f"{_TEST_SIGNAL}: expected SIGNAME:BLOCKS, received {spec!r}")
    return getattr(signal, m[1]), int(m[2])


def run_sweep(grid: Mapping[str, list], *, fixed: Mapping[str, Any] | None = None,
              base: Any = None, model: Any = None, t_end: float = 30.0, n_last: int = 8,
              solver: SolverOptions | None = None, period: PeriodOptions | None = None,
              store: str | Path | None = None,
              backend: str = "local", scheduler: str | None = None,
              dask_workers: int | None = None, chunk_points: int = 256,
              workers: int | None = None, progress: bool = False, initial: Any = None):
    """Simulate every point of ``grid`` into a resumable store.

    Parameters
    ----------
    grid : mapping
        ``{name: values}``: the grid's dimensions.
    fixed : mapping, optional
        ``{name: value}``: parameters fixed over the grid.
    base : params, optional
        The other parameters, of any model (their type names the model; default: the
        model's default params).
    model : str or ModelSpec, optional
        A registered name or a ``ModelSpec`` (a model defined outside the package); default
        the model of ``base``, else the compliant wheel.
    t_end : float
        The simulated time per point [the model's time unit].
    n_last : int
        The last steps kept per point.
    solver : SolverOptions, optional
        The integrator settings.
    period : PeriodOptions, optional
        The classification.
    store : str or path, optional
        A Zarr store the results go to block by block; a second call with the same
        arguments resumes (recomputing any block found damaged); a store in use by another
        sweep is refused. Without it a temporary store is used and removed, also after
        Ctrl-C or SIGTERM (both raise KeyboardInterrupt here; SIGTERM as ``Terminated``).
    backend : {"local", "dask"}
        ``"local"`` (numba threads on all cores, or ``workers``) or ``"dask"`` (an existing
        cluster at ``scheduler``, or a ``LocalCluster`` of ``dask_workers`` processes).
    scheduler : str, optional
        The address of a dask scheduler.
    dask_workers : int, optional
        The processes of a local dask cluster.
    chunk_points : int
        Points per block (one Zarr chunk).
    workers : int, optional
        Threads of the local backend.
    progress : bool
        Show a tqdm bar.
    initial : BasinGrid, optional
        Initial-state dimensions after the grid's (a ``BasinGrid`` of
        ``rimless.sweeps.basins``, which ``basins`` passes): every point then starts from
        the state its coordinates give instead of the model's initial condition; ``grid``
        may then be empty.

    Returns
    -------
    xarray.Dataset
        Over the grid dimensions (plus ``last``: the last ``n_last`` steps, oldest first),
        the variables of ``Schema``: the verdict per point and every column of the model's
        batch frame; the number of blocks computed in this call in
        ``ds.attrs["blocks_computed"]``.
    """
    check_backend(backend, scheduler, dask_workers, workers)
    flag("progress", progress)
    if store is not None and not isinstance(store, (str, os.PathLike)):
        raise ParameterError(f"store: expected a path or None, received {short_repr(store)}")
    spec = SweepSpec(grid, {} if fixed is None else fixed, t_end, n_last,
                     solver or SolverOptions(),
                     period or PeriodOptions(), chunk_points, base, model, initial)
    if store is not None:
        _check_store_name(Path(store))
    if scheduler is not None:  # the handshake, before any work
        check_scheduler(scheduler)
    hook = _test_signal()
    tmp = None
    if store is None:
        tmp = tempfile.mkdtemp(prefix="rimless-sweep-")
        path = Path(tmp) / "sweep.zarr"
    else:
        path = Path(store)
    if path.exists():
        _open_checked(path)  # not a store: refused before a lock file is made beside it
    try:
        with _sigterm_as_interrupt():
            with store_lock(path):
                first = None
                if path.exists():
                    done, schema = _prepare_store(path, spec)
                else:  # the first block's batch result gives the store's variables
                    b = spec.blocks()[0]
                    first = (b, compute_block(spec.block_points(b), spec.t_end, spec.n_last,
                                              spec.solver, spec.period, workers, spec.model,
                                              spec.block_y0(b)))
                    schema = Schema.from_result(first[1])
                    _create_store(path, spec, schema)
                    done = np.zeros(spec.shape, dtype=bool)
                todo = [b for b in spec.blocks() if not done[b].all()]
                _compute(spec, schema, path, todo, backend, scheduler, dask_workers, workers,
                         progress, hook, first)
            # reading the store back verifies every point's checksum: after the bar's 100 %,
            # seconds on a large store, on a bar of its own
            from rimless.hybrid.progress import bar, ticking

            check = bar(total=1, desc="sweep: verifying the store", disable=not progress,
                        leave=False, bar_format="{desc} {elapsed}")
            with ticking(check):
                ds = load_sweep(path)
                if tmp is not None:
                    ds = ds.load()
            check.close()
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    ds.attrs["blocks_computed"] = len(todo)
    return ds


def _compute(spec, schema, path, todo, backend, scheduler, dask_workers, workers, progress,
             hook, first=None):
    """Compute and write the blocks ``todo``.

    ``first``: (block, its batch result) already computed.
    """
    bar = None
    if progress:
        from rimless.hybrid.progress import bar as tqdm

        n_points = int(np.prod(spec.shape))
        bar = tqdm(total=n_points, initial=n_points - sum(
            int(np.prod([s.stop - s.start for s in b])) for b in todo), unit="pt",
            desc="sweep", smoothing=0.1)
    written = 0

    def finished(block, res):
        nonlocal written
        _write_block(path, spec, schema, block, res)
        if bar is not None:
            bar.update(int(np.prod([s.stop - s.start for s in block])))
        written += 1
        if hook is not None and written == hook[1]:
            os.kill(os.getpid(), hook[0])

    try:
        if first is not None:
            finished(*first)
            todo = [b for b in todo if b != first[0]]
        if backend == "local":
            for b in todo:
                finished(b, compute_block(spec.block_points(b), spec.t_end, spec.n_last,
                                          spec.solver, spec.period, workers, spec.model,
                                          spec.block_y0(b)))
        else:
            _run_dask(spec, todo, finished, scheduler, dask_workers)
    finally:
        if bar is not None:
            bar.close()


def _run_dask(spec, todo, finished, scheduler, dask_workers):
    from distributed import as_completed

    with dask_client(scheduler, dask_workers) as client:
        futs = {}
        for b in todo:
            f = client.submit(compute_block, spec.block_points(b), spec.t_end,
                              spec.n_last, spec.solver, spec.period, 1, spec.model,
                              spec.block_y0(b), pure=False)
            futs[f] = b
        for f in as_completed(futs):
            finished(futs[f], f.result())


def load_sweep(path: str | Path):
    """Open a sweep store as an ``xarray.Dataset``, lazily, after checking its checksums.

    Every point's data is checked against its checksum: ``done`` is 1 exactly at the
    verified points; every other point holds the fill values (NaN, -1, ""), so that nothing
    unverified reads as a result. Damaged blocks are named in a ``StoreDamageWarning`` (a
    resumed sweep recomputes them).

    Parameters
    ----------
    path : str or path
        The store.

    Returns
    -------
    xarray.Dataset
    """
    return _load(Path(path))[0]


def _load(path: Path, stacklevel: int = 3):
    """``load_sweep``, and the indices of the damaged blocks."""
    import xarray as xr

    ds = _open_checked(path)
    done, damaged, unreadable, text = _verify_store(path, ds)
    if damaged:
        warnings.warn(f"{text}; they read as not done, run the same sweep again to "
                      "recompute them", StoreDamageWarning, stacklevel=stacklevel)
    spec = json.loads(ds.attrs["spec"])
    dims, chunks = spec["dims"], tuple(spec["chunks"])
    if unreadable:  # read such a variable now, whole, without its unreadable chunks
        import zarr

        group = zarr.open_group(str(path), mode="r", zarr_format=2)
        whole = tuple(slice(0, ds.sizes[d]) for d in dims)
        nb = [-(-ds.sizes[d] // c) for d, c in zip(dims, chunks)]
        for k in unreadable:
            ds[k] = ds[k].copy(data=_read(group[k], whole, chunks, nb, set()))
    keep = xr.DataArray(done, dims=dims)
    if not done.all():
        with xr.set_options(keep_attrs=True):
            schema = Schema.of_store(ds.attrs)
            for k in schema.dtypes:
                if k != "done":
                    ds[k] = ds[k].where(keep, schema.fill(k))
    ds["done"] = keep.astype(np.int8)
    return ds, damaged


def sweep_status(path: str | Path) -> dict[str, Any]:
    """The progress of a sweep store.

    Parameters
    ----------
    path : str or path
        The store.

    Returns
    -------
    dict
        Points ``done`` (verified) of the ``total``, the counts per ``status`` and per
        ``period`` so far, the ``damaged_blocks`` (by index; a ``StoreDamageWarning`` names
        them), the sweep's ``spec`` and its times.
    """
    ds, damaged = _load(Path(path))
    done = ds["done"].values.astype(bool)
    st = ds["status"].values[done]
    per = ds["period"].values[done]
    codes = json.loads(ds.attrs["status_codes"])
    return {"done": int(done.sum()), "total": int(done.size),
            "status": {codes[c]: int((st == c).sum()) for c in np.unique(st)},
            "period": {("none" if p <= 0 else str(int(p))): int(((per == p) & (st == 0)).sum())
                       for p in np.unique(per[st == 0])} if (st == 0).any() else {},
            "damaged_blocks": damaged,
            "spec": json.loads(ds.attrs["spec"]), "start_time": ds.attrs.get("start_time"),
            "git_revision": ds.attrs.get("git_revision")}
