"""Parameter sweeps: all cores by default, a Dask cluster when asked, an incremental Zarr
store that survives interruption.

The grid is cut into blocks aligned with the Zarr chunks (no two tasks ever write one
chunk). Each task simulates its block with the fast batch function, from the paper's
initial condition at every point, so a point's result does not depend on the grid or the
order of the tasks. Results are written block by block; a block's ``done`` flag is written
after its data, so a sweep killed at any moment and started again with the same arguments
computes only the blocks not yet marked done.
"""

from __future__ import annotations

import datetime as _dt
import itertools
import json
import math
import os
import shutil
import subprocess
import warnings
from dataclasses import asdict
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..params import ParameterError, Params
from ..sim.batch import simulate_batch
from ..sim.options import PeriodOptions, SolverOptions
from ..status import Status
from .grid import grid_params

__all__ = ["run_sweep", "load_sweep", "sweep_status", "SweepSpec", "STATUS_CODES"]

STATUS_CODES = [s.value for s in Status]
SCALARS = {"period": np.int16, "step_period_mean": np.float64, "step_speed_mean": np.float64,
           "normal_force_min": np.float64, "friction_ratio_max": np.float64,
           "wall_time": np.float64, "t_final": np.float64, "n_steps": np.int32}
LAST = ("th1_plus", "th1dot_plus", "th2dot_plus", "step_period", "step_speed")
REASON_WIDTH = 96
VARIABLES = ("status", "reason", "done", *SCALARS, *LAST)  # every variable of a store


class SweepSpec:
    """Everything that determines the results: grid, fixed parameters, settings."""

    def __init__(self, dims: Mapping[str, list], fixed: Mapping[str, Any], t_end: float,
                 n_last: int, solver: SolverOptions, period: PeriodOptions,
                 chunk_points: int = 256):
        if not dims:
            raise ParameterError("grid: expected at least one dimension with several values, "
                                 "received none")
        if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
            raise ParameterError(f"t_end: expected a finite number > 0 [s], received {t_end!r}")
        if not isinstance(n_last, int) or n_last < 1:
            raise ParameterError(f"n_last: expected an integer >= 1, received {n_last!r}")
        if not isinstance(chunk_points, int) or chunk_points < 1:
            raise ParameterError(f"chunk_points: expected an integer >= 1, received "
                                 f"{chunk_points!r}")
        self.dims = {k: list(v) for k, v in dims.items()}
        self.fixed = dict(fixed)
        self.t_end, self.n_last = float(t_end), n_last
        self.solver, self.period = solver, period
        self.points = grid_params(self.dims, self.fixed)  # validates every point
        self.shape = tuple(len(v) for v in self.dims.values())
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
        ranges = [range(0, n, c) for n, c in zip(self.shape, self.chunks)]
        return [tuple(slice(a, min(a + c, n)) for a, c, n in zip(start, self.chunks, self.shape))
                for start in itertools.product(*ranges)]

    def key(self) -> dict[str, Any]:
        base = Params(**self.fixed).to_dict()
        for d in self.dims:
            base.pop(d)
        return {"dims": list(self.dims), "grid": self.dims, "fixed": base, "t_end": self.t_end, "n_last": self.n_last,
                "solver": asdict(self.solver), "period": asdict(self.period),
                "chunks": list(self.chunks)}

    def block_points(self, block: tuple[slice, ...]) -> list[Params]:
        idx = np.arange(int(np.prod(self.shape))).reshape(self.shape)[block].ravel()
        return [self.points[i] for i in idx]


def compute_block(points: list[Params], t_end: float, n_last: int, solver: SolverOptions,
                  period: PeriodOptions, workers: int | None = None) -> dict[str, np.ndarray]:
    """One task: the block's points on the fast batch function, as flat arrays."""
    df = simulate_batch(points, t_end, solver=solver, period=period, n_last=n_last,
                        workers=workers)
    out = {"status": np.array([STATUS_CODES.index(s) for s in df.status], dtype=np.int8),
           "reason": df.reason.to_numpy().astype(f"<U{REASON_WIDTH}")}
    per = df.period.to_numpy(dtype=float, na_value=0.0)
    out["period"] = per.astype(np.int16)
    for k in SCALARS:
        if k != "period":
            out[k] = df[k].to_numpy().astype(SCALARS[k])
    for k in LAST:
        out[k] = np.stack([df[f"{k}_{j}"].to_numpy() for j in range(n_last)], axis=1)
    return out


def _git_revision() -> str:
    try:
        here = Path(__file__).resolve().parent
        return subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                              text=True, timeout=5).stdout.strip() or "unknown"
    except Exception:  # noqa: BLE001 - metadata only
        return "unknown"


def _template(spec: SweepSpec):
    """Fill-value dataset over the whole grid (broadcast views: no memory per point;
    Zarr does not write chunks that only hold the fill value)."""
    import xarray as xr

    from .. import __version__

    dims = list(spec.dims)
    shape = spec.shape
    coords = {d: np.asarray(v) for d, v in spec.dims.items()}
    coords["last"] = np.arange(spec.n_last)
    data = {
        "status": (dims, np.broadcast_to(np.int8(-1), shape)),
        "reason": (dims, np.broadcast_to(np.array("", dtype=f"<U{REASON_WIDTH}"), shape)),
        "done": (dims, np.broadcast_to(np.int8(0), shape)),
    }
    for k, t in SCALARS.items():
        fill = np.nan if np.dtype(t).kind == "f" else -1
        data[k] = (dims, np.broadcast_to(np.asarray(fill, dtype=t), shape))
    for k in LAST:
        data[k] = (dims + ["last"], np.broadcast_to(np.float64(np.nan), shape + (spec.n_last,)))
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update({
        "title": "rimless parameter sweep",
        "spec": json.dumps(spec.key(), sort_keys=True),
        "status_codes": json.dumps(STATUS_CODES),
        "rimless_version": __version__, "git_revision": _git_revision(),
        "start_time": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "units": json.dumps({"step_period_mean": "s", "step_speed_mean": "m/s",
                             "normal_force_min": "N", "wall_time": "s", "t_final": "s",
                             "th1_plus": "rad", "th1dot_plus": "rad/s",
                             "th2dot_plus": "rad/s", "step_period": "s", "step_speed": "m/s"}),
        "period_note": "0: no period <= p_max (or a failed run); last: oldest first",
    })
    ds["status"].attrs["flag_meanings"] = " ".join(STATUS_CODES)
    ds["status"].attrs["flag_values"] = list(range(len(STATUS_CODES)))
    enc = {}
    for name, var in ds.data_vars.items():
        enc[name] = {"chunks": spec.chunks + ((spec.n_last,) if "last" in var.dims else ())}
    return ds, enc


def _open(path):
    import xarray as xr

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*[Cc]onsolidated metadata.*")
        return xr.open_zarr(path, consolidated=False)


def _write_block(path, spec: SweepSpec, block, res: dict[str, np.ndarray]) -> None:
    import xarray as xr

    dims = list(spec.dims)
    bshape = tuple(s.stop - s.start for s in block)
    data = {}
    for k, v in res.items():
        if k in LAST:
            data[k] = (dims + ["last"], v.reshape(bshape + (spec.n_last,)))
        else:
            data[k] = (dims, v.reshape(bshape))
    region = dict(zip(dims, block))
    region_last = dict(region, last=slice(0, spec.n_last))
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*[Cc]onsolidated metadata.*")
        ds = xr.Dataset(data)
        ds[[k for k in ds.data_vars if k not in LAST]].to_zarr(
            path, region=region, consolidated=False)
        ds[list(LAST)].to_zarr(path, region=region_last, consolidated=False)
        # the done flag last: a block counts only when all its data is on disk
        xr.Dataset({"done": (dims, np.ones(bshape, dtype=np.int8))}).to_zarr(
            path, region=region, consolidated=False)


def _prepare_store(path, spec: SweepSpec) -> np.ndarray:
    """Create the store, or reopen it after checking it was made by the same spec;
    returns the done mask."""
    path = Path(path)
    if path.exists():
        try:
            ds = _open(path)
        except Exception as exc:  # noqa: BLE001
            raise ParameterError(f"store {str(path)!r}: exists but is not a readable sweep "
                                 f"store ({exc}); choose another --store") from None
        stored = ds.attrs.get("spec")
        new = json.dumps(spec.key(), sort_keys=True)
        if stored != new:
            a, b = json.loads(stored or "{}"), json.loads(new)
            diff = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
            raise ParameterError(
                f"store {str(path)!r} holds a sweep with other settings (differs in: "
                f"{', '.join(diff)}); nothing was overwritten. Use a new --store, or the "
                "same arguments to resume")
        missing = [v for v in VARIABLES if v not in ds.data_vars]
        if missing:
            raise ParameterError(f"store {str(path)!r} is incomplete (no {', '.join(missing)}); "
                                 "it was not made by this version of rimless sweep; nothing "
                                 "was overwritten, choose another --store")
        return ds["done"].values.astype(bool)
    tmpl, enc = _template(spec)
    # Build the empty store beside its final place and rename it in: a sweep killed while
    # the store is being created leaves no half-made store behind.
    partial = path.with_name(path.name + ".creating")
    if partial.exists():
        shutil.rmtree(partial)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*[Cc]onsolidated metadata.*")
        tmpl.to_zarr(partial, mode="w-", encoding=enc, consolidated=False, zarr_format=2)
    os.replace(partial, path)
    return np.zeros(spec.shape, dtype=bool)


def run_sweep(grid: Mapping[str, list], *, fixed: Mapping[str, Any] | None = None,
              t_end: float = 30.0, n_last: int = 8, solver: SolverOptions | None = None,
              period: PeriodOptions | None = None, store: str | Path | None = None,
              backend: str = "local", scheduler: str | None = None,
              dask_workers: int | None = None, chunk_points: int = 256,
              workers: int | None = None, progress: bool = False):
    """Simulate every point of ``grid`` (``{name: values}``) over the ``fixed`` parameters.

    ``backend``: ``"local"`` (numba threads on all cores, or ``workers``) or ``"dask"``
    (an existing cluster at ``scheduler``, or a ``LocalCluster`` of ``dask_workers``
    processes). With ``store`` the results go to a Zarr store block by block and a second
    call with the same arguments resumes. Returns the ``xarray.Dataset`` over the grid
    dimensions (plus ``last``: the last ``n_last`` steps, oldest first), and the number of
    blocks computed in this call in ``ds.attrs["blocks_computed"]``.
    """
    if backend not in ("local", "dask"):
        raise ParameterError(f"backend: expected local|dask, received {backend!r}")
    for name, v in (("workers", workers), ("dask_workers", dask_workers)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
            raise ParameterError(f"{name}: expected an integer >= 1, received {v!r}")
    spec = SweepSpec(grid, fixed or {}, t_end, n_last, solver or SolverOptions(),
                     period or PeriodOptions(), chunk_points)
    blocks = spec.blocks()
    if store is None:
        import tempfile

        tmpdir = tempfile.TemporaryDirectory()
        path = Path(tmpdir.name) / "sweep.zarr"
    else:
        tmpdir, path = None, Path(store)
    done = _prepare_store(path, spec)
    todo = [b for b in blocks if not done[b].all()]
    n_points = int(np.prod(spec.shape))
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n_points, initial=n_points - sum(
            int(np.prod([s.stop - s.start for s in b])) for b in todo), unit="pt",
            desc="sweep", smoothing=0.1)

    def finished(block, res):
        _write_block(path, spec, block, res)
        if bar is not None:
            bar.update(int(np.prod([s.stop - s.start for s in block])))

    try:
        if backend == "local":
            for b in todo:
                finished(b, compute_block(spec.block_points(b), spec.t_end, spec.n_last,
                                          spec.solver, spec.period, workers))
        else:
            _run_dask(spec, todo, finished, scheduler, dask_workers)
    finally:
        if bar is not None:
            bar.close()
    ds = load_sweep(path)
    if tmpdir is not None:
        ds = ds.load()
        tmpdir.cleanup()
    ds.attrs["blocks_computed"] = len(todo)
    return ds


def _run_dask(spec, todo, finished, scheduler, dask_workers):
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:  # pragma: no cover - optional extra
        raise ParameterError("backend dask: expected the optional dependency "
                             "'distributed' (pip install rimless[dask])") from None
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=dask_workers or 2, threads_per_worker=1,
                               processes=True, dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        futs = {}
        for b in todo:
            f = client.submit(compute_block, spec.block_points(b), spec.t_end, spec.n_last,
                              spec.solver, spec.period, 1, pure=False)
            futs[f] = b
        for f in as_completed(futs):
            finished(futs[f], f.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def load_sweep(path: str | Path):
    """Open a sweep store as an ``xarray.Dataset`` (lazily, chunk by chunk)."""
    path = Path(path)
    if not path.exists():
        raise ParameterError(f"store: expected an existing sweep store, received {str(path)!r}")
    try:
        ds = _open(path)
    except Exception as exc:  # noqa: BLE001 - any unreadable folder
        raise ParameterError(f"store {str(path)!r}: not a readable sweep store "
                             f"({type(exc).__name__})") from None
    if "spec" not in ds.attrs or "done" not in ds.data_vars:
        raise ParameterError(f"store {str(path)!r}: not a rimless sweep store")
    return ds


def sweep_status(path: str | Path) -> dict[str, Any]:
    """Points done of the total, and the counts per status and per period so far."""
    ds = load_sweep(path)
    done = ds["done"].values.astype(bool)
    st = ds["status"].values[done]
    per = ds["period"].values[done]
    codes = json.loads(ds.attrs["status_codes"])
    return {"done": int(done.sum()), "total": int(done.size),
            "status": {codes[c]: int((st == c).sum()) for c in np.unique(st)},
            "period": {("none" if p <= 0 else str(int(p))): int(((per == p) & (st == 0)).sum())
                       for p in np.unique(per[st == 0])} if (st == 0).any() else {},
            "spec": json.loads(ds.attrs["spec"]), "start_time": ds.attrs.get("start_time"),
            "git_revision": ds.attrs.get("git_revision")}
