"""MFPT maps over parameters: a resumable store of mean first-passage times.

``run_mfpt_map(grid, base, slope_sd, store)`` computes the MFPT on segment terrain
(``rimless.analysis.terrain.mfpt``) at every point of the Cartesian grid and keeps each
point's result in the folder ``store`` as it is done: ``spec.json`` (the grid, the base
parameters, the terrain and the method's settings) and ``points/<index>.json`` (the
point's parameters and result, with a SHA-256 checksum of both). A map interrupted at any
moment and started again with the same arguments computes only the points without a
valid file; a file whose checksum does not match (truncated, altered) is named in a
warning on loading and recomputed on resuming. A store made with other arguments is
refused (``ParameterError``), never overwritten. Each point's terrain depends only on the
seed, so a point's result does not depend on the grid or on the order of the points.
The terrain's roughness (``slope_sd``, ``height_sd``) is in ``spec.json``; how the points
are computed (threads, Dask) is not, as it does not change a result.

One writer at a time: a map holds the sweeps' lock (``rimless.sweeps.engine.store_lock``:
the file ``.S.lock`` beside the store ``S``, the kernel's flock, with the holder's process
id) while it writes, and a second writer is refused in one line naming the holder.
"""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from rimless.analysis.terrain import MFPT_METHODS, NoGait, mfpt
from rimless.hybrid.batch import grid_points
from rimless.hybrid.params import ParameterError
from rimless.hybrid.spec import resolve
from rimless.sweeps.engine import store_lock

__all__ = ["run_mfpt_map", "load_mfpt_map", "MfptStoreWarning"]


class MfptStoreWarning(UserWarning):
    """A point's file of an MFPT store is damaged (it is recomputed on resuming)."""


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, default=float, allow_nan=True)


def _checksum(index: int, params: dict, result: dict) -> str:
    return hashlib.sha256(_canonical([index, params, result]).encode()).hexdigest()


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _read_point(path: Path) -> dict | None:
    try:
        d = json.loads(path.read_text())
        ok = d["checksum"] == _checksum(d["index"], d["params"], d["result"])
    except (OSError, ValueError, KeyError, TypeError):
        ok, d = False, None
    if not ok:
        warnings.warn(f"MFPT store: {path} is damaged (checksum or format); the point is "
                      f"recomputed on resuming", MfptStoreWarning, stacklevel=3)
        return None
    return d


# mfpt's keywords that say how, not what, it computes (the result is the same): not part of
# the map's identity, so a map may be resumed on another backend
_HOW = ("workers", "backend", "scheduler", "dask_workers", "chunk_walkers")


def run_mfpt_map(grid: Mapping[str, Iterable[Any]], base: Any, slope_sd: float,
                 store: str | Path, *, method: str = "montecarlo", model: Any = None,
                 height_sd: float = 0.0, progress: bool = False, **kw: Any):
    """The MFPT at every grid point, kept in (and resumed from) the folder ``store``.

    Parameters
    ----------
    grid : mapping
        Parameter name -> values (``grid_points``: the last name fastest).
    base : params
        The other parameters (its slope is the terrain's mean).
    slope_sd : float
        The terrain's slope standard deviation [rad].
    store : path
        The store's folder (created; an existing one must hold the same map). Refused
        (``ParameterError``, one line) while another process writes it.
    height_sd : float
        The footholds' height standard deviation [length unit] (Monte Carlo only;
        ``rimless.analysis.terrain.SegmentTerrain``).
    method : {"montecarlo", "markov"}
        How each point's MFPT is computed; ``kw`` its settings (``n_walkers``,
        ``max_steps``, ``seed``, ``mesh``, ...), JSON-serialisable.

    Returns
    -------
    pandas.DataFrame
        ``load_mfpt_map(store)``: one row per point.
    """
    spec = resolve(model if model is not None else base)
    if method not in MFPT_METHODS:
        raise ParameterError(f"method: expected one of {'|'.join(MFPT_METHODS)}, received "
                             f"{method!r}")
    grid = {k: [float(v) if not isinstance(v, (str, bool)) else v for v in vals]
            for k, vals in grid.items()}
    points = grid_points(grid, base, model=spec)
    head = {"model": spec.name, "grid": grid, "base": base.to_dict(),
            "slope_sd": float(slope_sd), "height_sd": float(height_sd), "method": method,
            "settings": {k: v for k, v in kw.items() if k not in _HOW}}
    if height_sd:
        kw["height_sd"] = height_sd
    root = Path(store)
    with store_lock(root):
        _check_or_create(root, head)
        _compute_points(root, points, slope_sd, method, spec, progress, kw)
    return load_mfpt_map(root)


def _check_or_create(root: Path, head: dict) -> None:
    """Create the store with its spec, or check an existing one holds the same map."""
    spec_file = root / "spec.json"
    if spec_file.exists():
        old = json.loads(spec_file.read_text())
        old.setdefault("height_sd", 0.0)  # a map made before foothold heights: none
        if _canonical(old) != _canonical(json.loads(_canonical(head))):
            raise ParameterError(f"store: {root} holds another MFPT map (its spec.json "
                                 f"differs); expected a new folder or the same arguments")
    else:
        (root / "points").mkdir(parents=True, exist_ok=True)
        _write_atomic(spec_file, _canonical(head))
    (root / "points").mkdir(exist_ok=True)


def _compute_points(root: Path, points: list, slope_sd: float, method: str, spec: Any,
                    progress: bool, kw: dict) -> None:
    """Every point without a valid file, computed and written as it is done."""
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(points), unit="point", desc="MFPT map")
    try:
        for i, p in enumerate(points):
            path = root / "points" / f"{i:06d}.json"
            if not (path.exists() and _read_point(path) is not None):
                try:
                    r = mfpt(p, slope_sd, method, model=spec, **kw).to_dict()
                except NoGait as exc:  # a point without a gait is a result of the map
                    r = {"mfpt": None, "stderr": None, "method": method,
                         "reached_cap": False, "no_gait": str(exc)}
                pd_ = p.to_dict()
                _write_atomic(path, _canonical({"index": i, "params": pd_, "result": r,
                                                "checksum": _checksum(i, pd_, r)}))
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()


def load_mfpt_map(store: str | Path):
    """The store's points as a DataFrame, one row per point done.

    The parameters, then ``mfpt``, ``stderr``, ``method``, ``n_failed`` (Monte Carlo),
    ``lambda_2`` (Markov chain), ``reached_cap``, the ``failures`` per status (a JSON
    text) and ``no_gait`` (why a point had no flat-slope gait to start from, else "");
    points not done (or damaged) are missing. ``attrs``: the map's ``model``, terrain
    (``slope_sd`` [rad], ``height_sd`` [length unit]) and ``method``.
    """
    import pandas as pd

    root = Path(store)
    if not (root / "spec.json").exists():
        raise ParameterError(f"store: expected an MFPT store (a folder with spec.json), "
                             f"received {str(root)!r}")
    rows = []
    for path in sorted((root / "points").glob("*.json")):
        d = _read_point(path)
        if d is None:
            continue
        r = d["result"]
        row = dict(d["params"])
        row.update(index=d["index"], mfpt=r["mfpt"], stderr=r["stderr"], method=r["method"],
                   reached_cap=r["reached_cap"], n_failed=r.get("n_failed"),
                   lambda_2=r.get("lambda_2"), failures=json.dumps(r.get("failures", {})),
                   no_gait=r.get("no_gait", ""))
        rows.append(row)
    df = pd.DataFrame(rows)
    head = json.loads((root / "spec.json").read_text())
    head.setdefault("height_sd", 0.0)  # a map made before foothold heights: none
    df.attrs.update({k: head.get(k) for k in ("model", "slope_sd", "height_sd", "method")})
    return df
