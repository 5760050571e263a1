"""Exact (variational) against finite-difference step-map Jacobians (not a timed test).

    NUMBA_NUM_THREADS=2 .venv/bin/python benchmarks/bench_jacobian.py [--repeat 20] [--json F]

On five orbits of two models (the simplest walker at gamma 0.009; the compliant wheel at
Table I, slope 0.18; its period-2 gait at slope 0.13, c 2.5; the physical wheel with flight
at slope 0.18; a gait crossing a kink of the radius law every step), in one run: the time
of one D P^p by the tangent engine (``StepMap.variational``: one serial run) and by central
differences (``jacobian`` with ``jacobian_method="differences"``: order 2, as Newton uses
it, and order 4, as the Floquet multipliers use it; the stencil as one parallel batch on
numba's threads), best of ``--repeat`` in wall time and in CPU time (the CPU of every
thread: a difference batch on two threads costs its CPU twice over its wall time), engines
compiled and warm first, and their ratios; and the agreement of the multipliers with
converged finite differences (the map integrated to 1e-12, 1e-13 across the kink, fourth-
order stencil, step ``h_conv``, or the mean over a tuple of steps at the kink, where the
map's own noise needs it) and with the default differences (1e-10, h = 1e-4, order
4). A busy machine inflates the times: the ratios of one run are what to compare.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time

import numba
import numpy as np

from rimless import Params
from rimless.analysis import StepMap, find_orbit
from rimless.analysis.stepmap import ANALYSIS_SOLVER
from rimless.models.simplest.params import SimplestParams

TIGHT = dataclasses.replace(ANALYSIS_SOLVER, rtol=1e-12, atol=1e-12)
CASES = [  # label, params, model, period, guess, converged-difference step
    ("simplest gamma 0.009", SimplestParams(gamma=0.009), "simplest", 1, [0.2, -0.2], 3e-5),
    ("compliant slope 0.18", Params(), "compliant", 1, None, 3e-4),
    ("compliant slope 0.13 c 2.5 (P2)", Params(slope=0.13, c=2.5), "compliant", 2, None,
     3e-4),
    ("compliant flight slope 0.18", Params(contact="flight"), "compliant", 1, None, 3e-4),
    ("compliant kink each step (rd 0.0499, slope 0.2)", Params(rd=0.0499, slope=0.2),
     "compliant", 1, None, (0.8e-3, 0.9e-3, 1e-3, 1.1e-3, 1.2e-3)),  # tests/test_tangent.py
]
# the converged differences' tolerance: 1e-12, and 1e-13 across a kink (tests/test_tangent.py)
TIGHTER = dataclasses.replace(ANALYSIS_SOLVER, rtol=1e-13, atol=1e-13)


def best(f, repeat: int) -> tuple[float, float]:
    """(best wall time, best CPU time of this process: every thread's) of f [s]."""
    wall = cpu = np.inf
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        f()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu


def mu(D: np.ndarray) -> np.ndarray:
    return np.sort_complex(np.linalg.eigvals(D))


def case(label, params, model, period, guess, h_conv, repeat) -> dict:
    mv = StepMap(params, model, jacobian_method="variational")
    md = StepMap(params, model, jacobian_method="differences")
    g = mv.guess(period)[0] if guess is None else np.asarray(guess, float)
    orb = find_orbit(mv, g, period)
    assert orb.converged, orb.reason
    s = orb.fixed_point
    Dv = mv.jacobian(s, period)
    D2 = md.jacobian(s, period)
    D4 = md.jacobian(s, period, order=4)
    tight = TIGHTER if "kink" in label else TIGHT
    mc = StepMap(params, model, tight, "differences")
    steps = h_conv if isinstance(h_conv, tuple) else (h_conv,)  # a tuple: their mean
    Dc = np.mean([mc.jacobian(s, period, h=h, order=4) for h in steps], axis=0)
    (tv, cv), (t2, c2), (t4, c4) = (best(lambda: mv.jacobian(s, period), repeat),
                                    best(lambda: md.jacobian(s, period), repeat),
                                    best(lambda: md.jacobian(s, period, order=4), repeat))
    return dict(case=label, period=period, multipliers=[str(m) for m in mu(Dv)],
                t_variational=tv, t_differences2=t2, t_differences4=t4,
                cpu_variational=cv, cpu_differences2=c2, cpu_differences4=c4,
                speedup_vs_order2=t2 / tv, speedup_vs_order4=t4 / tv,
                cpu_ratio_vs_order2=c2 / cv, cpu_ratio_vs_order4=c4 / cv,
                mu_vs_converged=float(np.max(np.abs(mu(Dv) - mu(Dc)))),
                D_vs_converged=float(np.max(np.abs(Dv - Dc)) / np.max(np.abs(Dv))),
                mu_vs_default_order4=float(np.max(np.abs(mu(Dv) - mu(D4)))),
                mu_vs_default_order2=float(np.max(np.abs(mu(Dv) - mu(D2)))))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--json", default=None, help="write the rows to this file")
    a = ap.parse_args()
    rows = []
    print(f"numba threads: {numba.get_num_threads()}")
    for c in CASES:
        r = case(*c, a.repeat)
        rows.append(r)
        print(f"{r['case']}: variational {1e3 * r['t_variational']:.2f} ms, differences "
              f"{1e3 * r['t_differences2']:.2f} ms (order 2) / "
              f"{1e3 * r['t_differences4']:.2f} ms (order 4): "
              f"{r['speedup_vs_order2']:.2f}x / {r['speedup_vs_order4']:.2f}x wall, "
              f"{r['cpu_ratio_vs_order2']:.2f}x / {r['cpu_ratio_vs_order4']:.2f}x CPU "
              f"({1e3 * r['cpu_variational']:.2f} ms variational); "
              f"|mu - mu_converged| {r['mu_vs_converged']:.1e}, relative |D - D_converged| "
              f"{r['D_vs_converged']:.1e}; |mu - mu_default_fd| "
              f"{r['mu_vs_default_order4']:.1e} (order 4), "
              f"{r['mu_vs_default_order2']:.1e} (order 2)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
