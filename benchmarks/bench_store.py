"""Cost of the sweep store itself, without simulating (not a timed test).

    .venv/bin/python benchmarks/bench_store.py [--slopes 8192]

A slope x k grid (4 k values) of synthetic results in blocks of 256 points: the time to
create the empty store, to write one block (data, then the points' checksums), and to
load the store (which verifies every point's checksum against its data).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.sweeps import engine


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--slopes", type=int, default=8192)
    args = ap.parse_args(argv)
    spec = engine.SweepSpec({"slope": list(np.linspace(0.05, 0.35, args.slopes)),
                             "k": [300.0, 500.0, 800.0, 1200.0]}, {}, 30.0, 8,
                            SolverOptions(), PeriodOptions(), 256)
    rng = np.random.default_rng(0)
    n_points, blocks = args.slopes * 4, spec.blocks()
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "s.zarr"
        t0 = time.perf_counter()
        engine._prepare_store(path, spec)
        create = time.perf_counter() - t0
        t0 = time.perf_counter()
        for b in blocks:
            n = int(np.prod([s.stop - s.start for s in b]))
            res = {"status": np.zeros(n, np.int8), "reason": np.full(n, "", dtype="<U96"),
                   "period": np.ones(n, np.int16)}
            for k, t in engine.SCALARS.items():
                if k != "period":
                    res[k] = rng.random(n).astype(t)
            for k in engine.LAST:
                res[k] = rng.random((n, 8))
            engine._write_block(path, spec, b, res)
        write = (time.perf_counter() - t0) / len(blocks)
        t0 = time.perf_counter()
        ds = engine.load_sweep(path)
        load = time.perf_counter() - t0
        assert int(ds.done.sum()) == n_points
    print(f"{n_points} points, {len(blocks)} blocks: create {create:.2f} s, "
          f"write {1e3 * write:.1f} ms per block, load {load:.2f} s "
          f"({n_points / load:,.0f} points/s)")


if __name__ == "__main__":
    main()
