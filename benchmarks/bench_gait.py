"""Gait-analysis speed (not a timed test).

    .venv/bin/python benchmarks/bench_gait.py

With each Jacobian method (exact, the default, and central differences): one period-1 orbit
with its multipliers (Newton from the brute-force guess perturbed by 1e-2, then the Floquet
Jacobian), and a 200-point continuation (Table I, slope 0.13,
continuation in c from 5 down to 1 with a small maximum step so that it takes 200 points).
"""

from __future__ import annotations

import time

import numpy as np

from rimless import Params
from rimless.analysis import CompliantStepMap, continue_orbit, find_orbit
from rimless.analysis.stepmap import JACOBIAN_METHODS


def main():
    for method in JACOBIAN_METHODS:
        m = CompliantStepMap(Params(slope=0.13), jacobian_method=method)
        g, _ = m.guess()
        find_orbit(m, g, 1)  # warm-up (kernel loaded)
        times = []
        for _ in range(10):
            t0 = time.perf_counter()
            o = find_orbit(m, g + 1e-2, 1)
            times.append(time.perf_counter() - t0)
        print(f"[{method}] period-1 orbit with multipliers: {min(times) * 1e3:.1f} ms "
              f"(median {np.median(times) * 1e3:.1f} ms), {len(o.residuals) - 1} Newton "
              f"iterations, multipliers {np.round(o.multipliers.real, 6)}")
        t0 = time.perf_counter()
        br = continue_orbit(m, "c", 5.0, 1.0, ds=0.02, ds_max=0.02, max_points=200,
                            switch=False)
        dt = time.perf_counter() - t0
        n = len(br.points)
        print(f"[{method}] continuation: {n} points in {dt:.2f} s "
              f"({dt / n * 1e3:.1f} ms per point), {br.reason}; bifurcations: "
              + ", ".join(f"{b.type} at c = {b.value:.6f}" for b in br.bifurcations))

if __name__ == "__main__":
    main()
