"""The race: rimless against heyoka (Taylor method, LLVM) at matched accuracy.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/race.py [--quick] [--figure PATH]

Needs the ``bench`` extra (``pip install -e .[bench]``: heyoka; never imported by the
package). diffrax is not raced here (jax was not installed: see the README's table).

For the simplest walker (Garcia et al.: slope 0.009, the model's start) and the rigid
rimless wheel (its defaults, 5 rad/s): one walk of ``STEPS`` steps, its error the time of
the last heel strike against a tight reference (heyoka at tol 1e-16, checked against
rimless DOP853 at 1e-13), its cost the CPU time (``time.process_time``, the minimum over
repeats) of the integration alone (rimless: the compiled ``run``; heyoka: the hybrid loop
below, its per-step Python included, as a user of it would write it). For each
integrator a sweep of tolerances gives its work-precision curve (CPU time against error);
the table compares them at matched accuracy (the CPU time each needs to reach an error of
``TARGET``, interpolated on its curve, log-log). The batch: ``BATCH`` walks from spread
starts, on one thread for both (rimless: ``run_batch``; heyoka: one scalar walk after
the other: its SIMD batch mode would need the hybrid loop per lane).

Both walkers' equations are written here again in heyoka's expression language from the
kernels' docstrings (``rimless/models/<m>/kernels.py``); the test of the transcription is
the error column (both converge to the same strike times).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

STEPS = 100
BATCH = 1000
TARGET = 1e-9  # the matched accuracy of the table [time unit]


def _cpu(f, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.process_time()
        f()
        best = min(best, time.process_time() - t0)
    return best


# ---- rimless -----------------------------------------------------------------------------
def rimless_walker(name: str, method: str, tol: float):
    """A function (y0 -> the last strike time) on the compiled engine, and the batch's."""
    import numba

    from rimless import models
    from rimless.hybrid import compiled
    from rimless.hybrid.fast import pack_solver
    from rimless.hybrid.options import PeriodOptions, SolverOptions

    spec = models.get(name)
    params = spec.params_type()
    # no step cap (the simplest walker declares none; the rigid wheel's 1 ms lifted: at
    # these tolerances the error control alone is the accuracy asked for)
    solver = SolverOptions(rtol=tol, atol=tol, method=method, max_steps=STEPS,
                           max_step_time=1e3, max_step=math.inf)
    S = pack_solver(solver, PeriodOptions(transient=1e9, confirm=False), 1e9, None)
    eng = compiled.engine(spec, method)
    p = params.vector()

    def walk(y0):
        out = eng.run(p, S, y0, 0)
        assert out[0] == 0 and out[4] == STEPS, out[:5]
        return out[5][STEPS - 1, eng.G_T]

    def batch(Y0):
        n = len(Y0)
        PP = np.repeat(p[None, :], n, axis=0)
        scal = np.full((n, eng.NSC), np.nan)
        last = np.full((n, 1, eng.NLF), np.nan)
        numba.set_num_threads(1)
        eng.run_batch(PP, S, Y0, np.zeros(n, dtype=np.int64), 1, scal, last)
        assert np.all(scal[:, eng.SC_N] == STEPS)
        return last[:, 0, eng.LF_T]

    return spec, params, walk, batch


# ---- heyoka ------------------------------------------------------------------------------
def heyoka_walker(name: str, params, tol: float):
    """The same hybrid walk on heyoka: terminal events for the guards, the resets in
    Python between propagations."""
    import heyoka as hy

    neg = hy.event_direction.negative
    if name == "simplest":
        th, ph, thd, phd = hy.make_vars("th", "ph", "thd", "phd")
        gam = float(params.gamma)
        s = hy.sin(th - gam)
        sys = [(th, thd), (ph, phd), (thd, s),
               (phd, hy.sin(ph) * (thd * thd - hy.cos(th - gam)) + s)]
        # early: until theta = 0 (downward); late: until the heel strike 2 theta - phi = 0
        early = hy.taylor_adaptive(sys, [0.0] * 4, tol=tol,
                                   t_events=[hy.t_event(th, direction=neg)])
        late = hy.taylor_adaptive(sys, [0.0] * 4, tol=tol,
                                  t_events=[hy.t_event(2.0 * th - ph, direction=neg)])

        def walk(y0):
            y, t = np.array(y0, dtype=float), 0.0
            for _ in range(STEPS):
                for ta in (early, late):
                    ta.time = t
                    ta.state[:] = y
                    oc = ta.propagate_until(t + 1e3)[0]
                    assert int(oc) == -1, oc  # the terminal event 0
                    t, y = ta.time, ta.state.copy()
                c2 = math.cos(2.0 * y[0])
                y = np.array([-y[0], -2.0 * y[0], c2 * y[2], c2 * (1.0 - c2) * y[2]])
            return t
        return walk
    if name == "rigid":
        xc, th, thd = hy.make_vars("xc", "th", "thd")
        v = params.vector()
        from rimless.models.rigid import kernels as K

        w2, slope, l, alpha = v[K.P_W2], v[K.P_SLOPE], v[K.P_L], v[K.P_ALPHA]
        eta, chord = v[K.P_ETA], v[K.P_CHORD]
        sys = [(xc, 0.0 * thd), (th, thd), (thd, w2 * hy.sin(th + slope))]
        ta = hy.taylor_adaptive(sys, [0.0] * 3, tol=tol, t_events=[
            hy.t_event(l * hy.cos(th) - l * hy.cos(th - alpha), direction=neg)])

        def walk(y0):
            y, t = np.array(y0, dtype=float), 0.0
            for _ in range(STEPS):
                ta.time = t
                ta.state[:] = y
                oc = ta.propagate_until(t + 1e3)[0]
                assert int(oc) == -1, oc
                t, y = ta.time, ta.state.copy()
                y = np.array([y[0] + chord, y[1] - alpha, eta * y[2]])
            return t
        return walk
    raise ValueError(name)


def _at_target(curve: list[tuple[float, float]]) -> float:
    """The CPU time at error TARGET, log-log interpolated on (error, time) points."""
    pts = sorted(curve)
    le = np.log([e for e, _ in pts])
    lt = np.log([c for _, c in pts])
    x = math.log(TARGET)
    if not le[0] <= x <= le[-1]:
        return math.nan
    return float(np.exp(np.interp(x, le, lt)))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--figure", default="benchmarks/race_work_precision.png")
    args = ap.parse_args()
    import heyoka

    rep = 3 if args.quick else 7
    tols = {"RK45": [1e-8, 1e-9, 1e-10, 1e-11, 1e-12],
            "DOP853": [1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13],
            "heyoka": [1e-8, 1e-10, 1e-12, 1e-14]}
    curves: dict[str, dict[str, list]] = {}
    rows = []
    print(f"heyoka {heyoka.__version__}; {STEPS} steps a walk, {BATCH} walks a batch; CPU "
          f"time, min of {rep}; one thread")
    for name in ("simplest", "rigid"):
        spec, params, _, _ = rimless_walker(name, "DOP853", 1e-10)
        y0 = spec.initial_state(params, spec.initial_rate)
        t_ref = heyoka_walker(name, params, 1e-16)(y0)
        _, _, w13, _ = rimless_walker(name, "DOP853", 1e-13)
        print(f"{name}: reference strike {STEPS} at {t_ref!r} (rimless DOP853 1e-13: "
              f"{w13(y0) - t_ref:+.2e})")
        curves[name] = {}
        for who, ts in tols.items():
            pts = []
            for tol in ts:
                if who == "heyoka":
                    walk = heyoka_walker(name, params, tol)
                else:
                    _, _, walk, _ = rimless_walker(name, who, tol)
                err = abs(walk(y0) - t_ref)
                cpu = _cpu(lambda walk=walk, y0=y0: walk(y0), rep)
                pts.append((max(err, 1e-16), cpu))
                print(f"  {who:7s} tol {tol:.0e}: error {err:.2e}, {cpu * 1e3:8.3f} ms a walk")
            curves[name][who] = pts
        at = {who: _at_target(pts) for who, pts in curves[name].items()}
        # the batch at the tolerance each needs for TARGET on the walk (the smallest of its
        # sweep whose error is below TARGET)
        rng = np.random.default_rng(0)
        s0 = y0.copy()
        Y0 = np.repeat(s0[None, :], BATCH, axis=0)
        rate = 2  # the rate's slot (thetadot, thd)
        Y0[:, rate] *= 1.0 + 0.01 * rng.uniform(-1, 1, BATCH)
        batch = {}
        for who in ("DOP853", "heyoka"):
            ok = [tol for tol, (e, _) in zip(tols[who], curves[name][who]) if e < TARGET]
            tol = max(ok)
            if who == "heyoka":
                walk = heyoka_walker(name, params, tol)
                batch[who] = (tol, _cpu(lambda walk=walk, Y0=Y0: [walk(y) for y in Y0], 1))
            else:
                _, _, _, run_b = rimless_walker(name, who, tol)
                run_b(Y0[:2])
                batch[who] = (tol, _cpu(lambda run_b=run_b, Y0=Y0: run_b(Y0), 2))
        rows.append((name, at, batch))
    print(f"\nat matched accuracy (error {TARGET:.0e} of strike {STEPS}), CPU time:")
    print("| walker | rimless RK45 | rimless DOP853 | heyoka | DOP853 / heyoka | "
          f"batch of {BATCH}: rimless DOP853 | heyoka (scalar, serial) | ratio |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, at, batch in rows:
        (td, cd), (th, ch) = batch["DOP853"], batch["heyoka"]
        print(f"| {name} | {at['RK45'] * 1e3:.3f} ms | {at['DOP853'] * 1e3:.3f} ms | "
              f"{at['heyoka'] * 1e3:.3f} ms | {at['DOP853'] / at['heyoka']:.2f} | "
              f"{cd:.3f} s (tol {td:.0e}) | {ch:.3f} s (tol {th:.0e}) | {cd / ch:.2f} |")
    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, len(curves), figsize=(5 * len(curves), 4))
        for ax, (name, cs) in zip(np.atleast_1d(axes), curves.items()):
            for who, pts in cs.items():
                e, c = zip(*sorted(pts))
                ax.loglog(e, np.array(c) * 1e3, "o-", label=who if who == "heyoka"
                          else f"rimless {who}")
            ax.axvline(TARGET, color="0.7", lw=0.8)
            ax.set_xlabel(f"error of strike {STEPS} [time unit]")
            ax.set_ylabel("CPU time per walk [ms]")
            ax.set_title(f"{name}: {STEPS} steps")
            ax.legend()
        fig.tight_layout()
        fig.savefig(args.figure, dpi=110)
        print(f"wrote {args.figure}")


if __name__ == "__main__":
    main()
