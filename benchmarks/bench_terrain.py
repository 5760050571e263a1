"""MFPT cost on segment terrain, by each method (not a timed test).

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/bench_terrain.py [--quick]

The rigid rimless wheel (defaults, slope 0.10) and the compliant wheel (Table I, slope
0.18): the CPU time (``process_time``: on one numba thread it is the work, whatever else
runs on the machine) per walker-step of Monte Carlo at several sd (the batches shrink as
walkers fail, so the per-step cost grows at large sd, where few walk together), the
Markov chain's time per mesh node and per one-step simulation at several meshes (the
rigid wheel's chain: nodes = mesh x samples, simulations = nodes x samples + the
bisections), and each method's MFPT beside its cost. Wall times on a busy machine are
inflated; the CPU time is the measure.
"""

from __future__ import annotations

import argparse
import os
import time

from rimless import Params, RigidParams
from rimless.analysis.terrain import mfpt_markov, mfpt_montecarlo


def cpu(f):
    c0, w0 = time.process_time(), time.perf_counter()
    r = f()
    return r, time.process_time() - c0, time.perf_counter() - w0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer walkers, smaller meshes")
    a = ap.parse_args()
    print(f"load average at start: {os.getloadavg()[0]:.1f}")
    rig, comp = RigidParams(slope=0.10), Params(slope=0.18)
    mfpt_montecarlo(rig, 0.05, n_walkers=4, max_steps=5)  # warm-up: the engines loaded
    mfpt_montecarlo(comp, 0.05, n_walkers=4, max_steps=5)
    nw = 100 if a.quick else 400
    print("\nMonte Carlo (walkers, cap 20000 steps):")
    for name, p, sds, n in (("rigid", rig, (0.05, 0.03, 0.02), nw),
                            ("compliant", comp, (0.12, 0.10, 0.08), nw // 4)):
        for sd in sds:
            r, c, w = cpu(lambda p=p, sd=sd, n=n: mfpt_montecarlo(p, sd, n_walkers=n,
                                                                  max_steps=20_000))
            steps = r.details["steps_walked"]
            print(f"  {name:9s} sd {sd:<5g}: {r.describe():38s} {n} walkers, {steps} steps "
                  f"in {c:.2f} s CPU ({1e6 * c / steps:.1f} us per walker-step, "
                  f"{1e3 * c / n:.2f} ms per walker), {w:.1f} s wall")
    print("\nMarkov chain (rigid wheel, slope 0.10, sd 0.03; one level):")
    meshes = ((11, 11), (21, 21), (41, 41)) if a.quick else ((21, 21), (41, 41), (81, 41),
                                                             (81, 81))
    for mesh, q in meshes:
        r, c, w = cpu(lambda m=mesh, q=q: mfpt_markov(rig, 0.03, mesh=m, samples=q, levels=1))
        nodes = mesh * q
        sims = r.details["simulations"]
        print(f"  mesh {mesh:3d} x {q:3d} slopes: {r.describe():36s} {nodes} nodes, {sims} "
              f"one-step runs in {c:.2f} s CPU ({1e3 * c / nodes:.2f} ms per node, "
              f"{1e6 * c / sims:.1f} us per run), {w:.1f} s wall")
    print("\nMarkov chain against sd (rigid, mesh 41 x 41):")
    for sd in (0.05, 0.03, 0.02):
        r, c, w = cpu(lambda sd=sd: mfpt_markov(rig, sd, mesh=41, samples=41, levels=1))
        print(f"  sd {sd:<5g}: {r.describe():36s} {c:.2f} s CPU, "
              f"{r.details['simulations']} runs")


if __name__ == "__main__":
    main()
