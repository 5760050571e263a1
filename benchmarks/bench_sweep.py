"""Sweep throughput and footprint (not a timed test).

    .venv/bin/python benchmarks/bench_sweep.py [--points 2000]

A slope x k grid of about 2,000 points (30 s of walking each, the paper's start): the local
backend on all cores and on one core, a 2-worker Dask LocalCluster, the per-task overhead
for two task sizes, the store size and peak memory, and the projection to 100,000 points.
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time
from pathlib import Path

import numpy as np

from rimless import run_sweep


def _du(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=2000)
    args = ap.parse_args(argv)
    ks = [300.0, 500.0, 800.0, 1200.0]
    n_slope = args.points // len(ks)
    grid = {"slope": list(np.round(np.linspace(0.05, 0.35, n_slope), 6)), "k": ks}
    n = n_slope * len(ks)
    run_sweep({"slope": grid["slope"][:4], "k": ks[:1]}, t_end=30.0)  # warm-up
    out = {}
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        run_sweep(grid, t_end=30.0, store=Path(d) / "all.zarr")
        out["local_all"] = time.perf_counter() - t0
        size = _du(Path(d) / "all.zarr")
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        t0 = time.perf_counter()
        run_sweep(grid, t_end=30.0, store=Path(d) / "one.zarr", workers=1)
        out["local_one"] = time.perf_counter() - t0
        sub = {"slope": grid["slope"][:128], "k": ks[:1]}
        for cp in (16, 256):
            t0 = time.perf_counter()
            run_sweep(sub, t_end=30.0, store=Path(d) / f"c{cp}.zarr", chunk_points=cp)
            out[f"chunk_{cp}"] = time.perf_counter() - t0
        from distributed import LocalCluster

        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address="127.0.0.1:0") as cluster:
            run_sweep({"slope": grid["slope"][:8], "k": ks[:1]}, t_end=30.0, backend="dask",
                      scheduler=cluster.scheduler_address, chunk_points=4)  # warm workers
            t0 = time.perf_counter()
            run_sweep(grid, t_end=30.0, store=Path(d) / "dask.zarr", backend="dask",
                      scheduler=cluster.scheduler_address)
            out["dask"] = time.perf_counter() - t0
    cores = os.cpu_count() or 1
    print(f"{n} points (slope {n_slope} x k {len(ks)}), 30 s of walking each:")
    print(f"  local, all {cores} cores : {out['local_all']:6.1f} s  "
          f"({n / out['local_all']:6.1f} points/s)")
    print(f"  local, 1 core      : {out['local_one']:6.1f} s  "
          f"({n / out['local_one']:6.1f} points/s)"
          f"  -> speed-up {out['local_one'] / out['local_all']:.2f}x")
    print(f"  Dask LocalCluster, 2 workers: {out['dask']:6.1f} s  (overhead against local "
          f"{100 * (out['dask'] / out['local_all'] - 1):+.1f} %)")
    print(f"  128 points with tasks of 16 / 256 points: {out['chunk_16']:.2f} / "
          f"{out['chunk_256']:.2f} s  (per-task overhead "
          f"{(out['chunk_16'] - out['chunk_256']) / (128 / 16 - 1) * 1e3:.0f} ms)")
    print(f"  store {size / 2**20:.2f} MB ({size / n:.0f} bytes/point); peak RSS {rss:.0f} MB")
    per_core = out["local_one"] / n
    print(f"  projected 100,000 points: {per_core * 1e5 / 3600:.2f} core-hours "
          f"({per_core * 1e5 / cores / 60:.0f} min on {cores} cores), store "
          f"{size / n * 1e5 / 2**20:.0f} MB")


if __name__ == "__main__":
    main()
