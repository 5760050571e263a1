"""The race: rimless against heyoka (Taylor method, LLVM) and diffrax at matched accuracy.

    NUMBA_NUM_THREADS=2 .venv/bin/python benchmarks/race.py [--quick] [--figure PATH]
        [--models simplest,rigid,compass] [--no-diffrax] [--json PATH]

(``NUMBA_NUM_THREADS`` the cores the batch's second row may use: every other figure runs on
one thread.)

Needs the ``bench`` extra (``pip install -e .[bench]``: heyoka, jax, diffrax; never
imported by the package).

Three walkers: the simplest walker (Garcia et al.: slope 0.009, the model's start), the
rigid rimless wheel (its defaults, 5 rad/s) and the compass gait (Goswami et al.: the
model's defaults and start, near its period-1 gait). One walk of ``STEPS`` steps, its error
the time of the last heel strike against a tight reference (heyoka at tol 1e-16, checked
against rimless DOP853 at 1e-13: every strike's time and pre-impact state, ``_agree``), its
cost the CPU time (``time.process_time``, the minimum over repeats) of the integration
alone: rimless the compiled ``run``; heyoka the hybrid loop below, its per-event Python
included, as a user of it would write it (LLVM compilation excluded: the integrators are
built before the clock starts). For each integrator a sweep of tolerances gives its
work-precision curve (CPU time against error); the table compares them at matched accuracy
(the CPU time each needs to reach an error of ``TARGET``, interpolated on its curve,
log-log).

The batch: ``BATCH`` walks from spread starts (the rate +-1 %), at the tolerance each
integrator needs for ``TARGET`` on the single walk (the largest of its sweep below it),
its error the largest over the batch against heyoka at 1e-16 (scalar): rimless's
``run_batch`` on one thread and on every core (``numba.set_num_threads``: CPU and wall
time, the cores shared with whatever else runs, the load printed); heyoka's scalar loop
(one walk after the other) and its SIMD batch integrator (``taylor_adaptive_batch``,
``heyoka.recommended_simd_size()`` lanes; each lane's hybrid loop in the terminal events'
callbacks, which apply the resets in place and switch the lane's mode through a runtime
parameter of the guard); diffrax (``--no-diffrax`` skips it): ``jax.vmap`` over the
batch of one jitted walk (``lax.fori_loop`` over the events, each a ``diffeqsolve`` with
``diffrax.Event`` and a root finder, Dopri8 / Tsit5), on CPU, compile excluded.

The equations are written here again in each tool's expression language: the simplest
walker's and the rigid wheel's from the kernels' docstrings (``rimless/models/<m>/
kernels.py``), the compass gait's from Goswami et al.'s published form (M(q) q'' + N(q, q')
q' + g(q) = 0 and the impact Q+(alpha) q'+ = Q-(alpha) q'- in the legs' angles from the
vertical, theta_ns and theta_s), not from rimless's kernels: the agreement check tests the
transcription before any timing.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

STEPS = 100
BATCH = 1000
TARGET = 1e-9  # the matched accuracy of the table [the model's time unit]
MODELS = ("simplest", "rigid", "compass")


def _cpu(f, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.process_time()
        f()
        best = min(best, time.process_time() - t0)
    return best


def _cpu_wall(f) -> tuple[float, float]:
    t0, w0 = time.process_time(), time.perf_counter()
    f()
    return time.process_time() - t0, time.perf_counter() - w0


# ---- rimless -----------------------------------------------------------------------------
def rimless_walker(name: str, method: str, tol: float):
    """(spec, params, walk: y0 -> the last strike time, batch: (Y0, threads) -> the last
    strike times, trace: y0 -> (strike times, pre-impact states)) on the compiled engine."""
    import numba

    from rimless import models
    from rimless.hybrid import compiled
    from rimless.hybrid.fast import pack_solver
    from rimless.hybrid.options import PeriodOptions, SolverOptions

    spec = models.get(name)
    params = spec.params_type()
    # no step cap (the simplest walker declares none; the rigid wheel's and the compass
    # gait's 1 ms lifted: at these tolerances the error control alone is the accuracy
    # asked for, and heyoka has no cap either)
    solver = SolverOptions(rtol=tol, atol=tol, method=method, max_steps=STEPS,
                           max_step_time=1e3, max_step=math.inf)
    S = pack_solver(solver, PeriodOptions(transient=1e9, confirm=False), 1e9, None)
    eng = compiled.engine(spec, method)
    p = params.vector()

    def run(y0):
        out = eng.run(p, S, y0, 0)
        assert out[0] == 0 and out[4] == STEPS, out[:5]
        return out[5]

    def walk(y0):
        return run(y0)[STEPS - 1, eng.G_T]

    def trace(y0):
        g = run(y0)
        return g[:STEPS, eng.G_T], g[:STEPS, eng.G_YM:eng.G_YM + len(y0)]

    def batch(Y0, threads: int = 1):
        n = len(Y0)
        PP = np.repeat(p[None, :], n, axis=0)
        scal = np.full((n, eng.NSC), np.nan)
        last = np.full((n, 1, eng.NLF), np.nan)
        numba.set_num_threads(threads)
        eng.run_batch(PP, S, Y0, np.zeros(n, dtype=np.int64), 1, scal, last)
        numba.set_num_threads(1)
        assert np.all(scal[:, eng.SC_N] == STEPS)
        return last[:, 0, eng.LF_T]

    return spec, params, walk, batch, trace


# ---- the walkers in heyoka's expression language -----------------------------------------
@dataclass
class HyModel:
    """One walker for heyoka: its variables and flow, its guards (``arm`` falling arms the
    heel strike, ``strike`` falling is it, ``disarm`` rising disarms it; no ``arm``: one
    mode, the strike always armed), the impact map on a state column and the maps between
    rimless's state and this one."""

    vars: list
    rhs: list
    strike: object
    reset: Callable[[np.ndarray], np.ndarray]
    arm: object = None
    disarm: object = None
    to_hy: Callable[[np.ndarray], np.ndarray] = lambda y: y
    from_hy: Callable[[np.ndarray], np.ndarray] = lambda y: y


def hy_model(name: str, params) -> HyModel:
    import heyoka as hy

    if name == "simplest":
        # kernels' docstring: theta'' = sin(theta - gamma), phi'' = sin(phi) (thetadot^2 -
        # cos(theta - gamma)) + sin(theta - gamma); arming theta, strike 2 theta - phi
        th, ph, thd, phd = hy.make_vars("th", "ph", "thd", "phd")
        gam = float(params.gamma)
        s = hy.sin(th - gam)

        def reset(y):
            c2 = math.cos(2.0 * y[0])
            return np.array([-y[0], -2.0 * y[0], c2 * y[2], c2 * (1.0 - c2) * y[2]])
        return HyModel([th, ph, thd, phd],
                       [thd, phd, s, hy.sin(ph) * (thd * thd - hy.cos(th - gam)) + s],
                       2.0 * th - ph, reset, arm=th)
    if name == "rigid":
        # kernels' docstring: xc' = 0, th'' = w2 sin(th + slope); the next spoke's contact
        # l cos th - l cos(th - alpha) = 0 falling; the impact thd+ = eta thd-
        from rimless.models.rigid import kernels as K

        xc, th, thd = hy.make_vars("xc", "th", "thd")
        v = params.vector()
        w2, slope, l, alpha = v[K.P_W2], v[K.P_SLOPE], v[K.P_L], v[K.P_ALPHA]
        eta, chord = v[K.P_ETA], v[K.P_CHORD]

        def reset(y):
            return np.array([y[0] + chord, y[1] - alpha, eta * y[2]])
        return HyModel([xc, th, thd], [0.0 * thd, thd, w2 * hy.sin(th + slope)],
                       l * hy.cos(th) - l * hy.cos(th - alpha), reset)
    if name == "compass":
        return _goswami(params)
    raise ValueError(name)


def _goswami(params) -> HyModel:
    """The compass gait in Goswami, Thuilot and Espiau's form (INRIA RR-2996, 1996; IJRR
    17(12), 1998): q = (theta_ns, theta_s), the swing and stance legs' angles from the
    vertical (counter-clockwise), M(q) q'' + N(q, q') q' + g(q) = 0 with

        M = [[m b^2, -m l b cos(ts - tns)], [-m l b cos(ts - tns), (mH + m) l^2 + m a^2]],
        N = [[0, m l b sin(ts - tns) ts'], [-m l b sin(ts - tns) tns', 0]],
        g = [m b g sin(tns), -(mH l + m a + m l) g sin(ts)],

    the heel strike where ts + tns = -2 gamma (falling), the legs swapped (q+ = (ts-, tns-))
    and Q+(alpha) q'+ = Q-(alpha) q'-, alpha the half inter-leg angle (cos 2 alpha =
    cos(tns - ts)):

        Q- = [[-m a b, -m a b + (mH l^2 + 2 m a l) cos 2 alpha], [0, -m a b]],
        Q+ = [[m b (b - l cos 2 alpha), m l (l - b cos 2 alpha) + m a^2 + mH l^2],
              [m b^2, -m b l cos 2 alpha]].

    rimless's state (theta, phi, thetadot, phidot) is theta = ts + gamma (the stance leg
    from the slope normal), phi = ts - tns; the strike is armed once theta falls through 0
    (as in the model) and disarmed if it rises back."""
    import heyoka as hy

    a, b, m, mh, g = (float(v) for v in (params.a, params.b, params.m, params.mH, params.g))
    gam = float(params.gamma)
    l = a + b
    tns, ts, tnsd, tsd = hy.make_vars("tns", "ts", "tnsd", "tsd")
    c, s = hy.cos(ts - tns), hy.sin(ts - tns)
    m11, m12, m22 = m * b * b, -m * l * b * c, (mh + m) * l * l + m * a * a
    r1 = -(m * l * b * s * tsd * tsd) - m * b * g * hy.sin(tns)
    r2 = m * l * b * s * tnsd * tnsd + (mh * l + m * a + m * l) * g * hy.sin(ts)
    det = m11 * m22 - m12 * m12
    rhs = [tnsd, tsd, (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det]

    def reset(y):
        c2 = math.cos(y[0] - y[1])
        qm = np.array([[-m * a * b, -m * a * b + (mh * l * l + 2 * m * a * l) * c2],
                       [0.0, -m * a * b]])
        qp = np.array([[m * b * (b - l * c2), m * l * (l - b * c2) + m * a * a + mh * l * l],
                       [m * b * b, -m * b * l * c2]])
        qd = np.linalg.solve(qp, qm @ y[2:4])
        return np.array([y[1], y[0], qd[0], qd[1]])

    def to_hy(y):
        th, ph, thd, phd = y
        return np.array([th - ph - gam, th - gam, thd - phd, thd])

    def from_hy(y):
        return np.array([y[1] + gam, y[1] - y[0], y[3], y[3] - y[2]])

    return HyModel([tns, ts, tnsd, tsd], rhs, ts + tns + 2.0 * gam, reset,
                   arm=ts + gam, disarm=ts + gam, to_hy=to_hy, from_hy=from_hy)


# ---- heyoka: the scalar loop (terminal events, resets between propagations) ---------------
def heyoka_walker(name: str, params, tol: float, trace: bool = False):
    """The hybrid walk on heyoka's scalar integrator: one integrator per mode, its guards
    terminal events, the resets in Python between propagations. y0 (rimless's state) ->
    the last strike time, or with ``trace`` (strike times, pre-impact states)."""
    import heyoka as hy

    hm = hy_model(name, params)
    neg, pos = hy.event_direction.negative, hy.event_direction.positive
    sys = list(zip(hm.vars, hm.rhs))
    n = len(hm.vars)
    if hm.arm is None:
        modes = [hy.taylor_adaptive(sys, [0.0] * n, tol=tol,
                                    t_events=[hy.t_event(hm.strike, direction=neg)])]
    else:
        late = [hy.t_event(hm.strike, direction=neg)]
        if hm.disarm is not None:
            late.append(hy.t_event(hm.disarm, direction=pos))
        modes = [hy.taylor_adaptive(sys, [0.0] * n, tol=tol,
                                    t_events=[hy.t_event(hm.arm, direction=neg)]),
                 hy.taylor_adaptive(sys, [0.0] * n, tol=tol, t_events=late)]

    def walk(y0):
        y, t, mode, k = hm.to_hy(np.asarray(y0, dtype=float)), 0.0, 0, 0
        ts, ys = [], []
        while k < STEPS:
            ta = modes[mode]
            ta.time = t
            ta.state[:] = y
            oc = int(ta.propagate_until(t + 1e3)[0])
            t, y = ta.time, ta.state.copy()
            if len(modes) == 2 and mode == 0:
                assert oc == -1, oc  # armed
                mode = 1
                continue
            if oc == -2:  # rose back through the normal: disarmed
                mode = 0
                continue
            assert oc == -1, oc  # the heel strike
            if trace:
                ts.append(t)
                ys.append(hm.from_hy(y))
            y, mode, k = hm.reset(y), 0, k + 1
        return (np.array(ts), np.array(ys)) if trace else t
    return walk


# ---- heyoka: one integrator, the hybrid loop in the events' callbacks ---------------------
def _guards(hm: HyModel, batch: bool):
    """The terminal events of the one-integrator form: event 0 the active guard, par[0]
    the lane's mode (1 before arming: the arming guard; 0 after: the heel strike; the blend
    is exact at 0 and 1), event 1 the disarming guard (rising: it cannot fire before
    arming, theta being above 0 there and event 0 firing first)."""
    import heyoka as hy

    ev = hy.t_event_batch if batch else hy.t_event
    neg, pos = hy.event_direction.negative, hy.event_direction.positive
    g0 = hm.strike if hm.arm is None else hy.par[0] * hm.arm + (1.0 - hy.par[0]) * hm.strike
    return ev, g0, neg, pos


def heyoka_callbacks(name: str, params, tol: float):
    """The hybrid walk on one scalar integrator, its events handled in their callbacks (the
    batch integrator's form below, on one lane): y0 (rimless's state) -> the last strike
    time, in one ``propagate_until`` (the last strike's callback stops it)."""
    import heyoka as hy

    hm = hy_model(name, params)
    two_modes = hm.arm is not None
    ev, g0, neg, pos = _guards(hm, False)
    k = [0]

    def on_guard(ta, d_sgn):
        par = ta.pars
        if two_modes and par[0] == 1.0:
            par[0] = 0.0  # armed
            return True
        st = ta.state
        st[:] = hm.reset(st)
        if two_modes:
            par[0] = 1.0
        k[0] += 1
        return k[0] < STEPS

    def on_disarm(ta, d_sgn):
        ta.pars[0] = 1.0
        return True

    events = [ev(g0, direction=neg, callback=on_guard)]
    if hm.disarm is not None:
        events.append(ev(hm.disarm, direction=pos, callback=on_disarm))
    ta = hy.taylor_adaptive(list(zip(hm.vars, hm.rhs)), [0.0] * len(hm.vars), tol=tol,
                            t_events=events, **({"pars": [1.0]} if two_modes else {}))

    def walk(y0):
        ta.time = 0.0
        ta.state[:] = hm.to_hy(np.asarray(y0, dtype=float))
        if two_modes:
            ta.pars[0] = 1.0
        k[0] = 0
        res = ta.propagate_until(1e9)
        assert int(res[0]) == -1 and k[0] == STEPS, (res[0], k[0])  # the last strike
        walk.nsteps = int(res[3])  # type: ignore[attr-defined]  # Taylor steps, this walk
        return ta.time
    walk.order = ta.order  # type: ignore[attr-defined]
    return walk


def heyoka_batch(name: str, params, tol: float):
    """Y0 (rimless's states, one a row) -> the last strike times, on heyoka's SIMD batch
    integrator (``recommended_simd_size`` lanes): each lane's events handled in its
    callbacks (the reset applied to the lane's column in place, the mode switched in its
    par[0]); a lane's last strike stops the propagation and the lane is held at its time
    (its final time) while the others go on."""
    import heyoka as hy

    hm = hy_model(name, params)
    lanes = hy.recommended_simd_size()
    n = len(hm.vars)
    steps = np.zeros(lanes, dtype=np.int64)
    t_last = np.zeros(lanes)
    two_modes = hm.arm is not None
    ev, g0, neg, pos = _guards(hm, True)

    def on_guard(ta, d_sgn, i):
        par = ta.pars
        if two_modes and par[0, i] == 1.0:
            par[0, i] = 0.0  # armed
            return True
        st = ta.state
        st[:, i] = hm.reset(st[:, i])
        if two_modes:
            par[0, i] = 1.0
        steps[i] += 1
        if steps[i] == STEPS:
            t_last[i] = ta.time[i]
            return False
        return True

    def on_disarm(ta, d_sgn, i):
        assert ta.pars[0, i] == 0.0
        ta.pars[0, i] = 1.0
        return True

    events = [ev(g0, direction=neg, callback=on_guard)]
    if hm.disarm is not None:
        events.append(ev(hm.disarm, direction=pos, callback=on_disarm))
    ta = hy.taylor_adaptive_batch(list(zip(hm.vars, hm.rhs)), np.zeros((n, lanes)), tol=tol,
                                  t_events=events,
                                  **({"pars": np.ones((1, lanes))} if two_modes else {}))

    def batch(Y0):
        Y0 = np.asarray(Y0, dtype=float)
        out = np.empty(len(Y0))
        for j in range(0, len(Y0), lanes):
            rows = Y0[j:j + lanes]
            k = len(rows)
            if k < lanes:  # the last chunk padded with its last row
                rows = np.vstack([rows, np.repeat(rows[-1:], lanes - k, axis=0)])
            ta.set_time(np.zeros(lanes))
            ta.state[:] = np.column_stack([hm.to_hy(y) for y in rows])
            if two_modes:
                ta.pars[0, :] = 1.0
            steps[:] = 0
            while np.any(steps < STEPS):
                ta.propagate_until(np.where(steps < STEPS, ta.time + 1e3, ta.time))
            out[j:j + k] = t_last[:k]
        return out
    return batch


# ---- diffrax -------------------------------------------------------------------------------
def diffrax_batch(name: str, params, tol: float, solver: str):
    """Y0 -> the last strike times with diffrax under ``jax.vmap`` (CPU, float64): one
    jitted walk, ``lax.fori_loop`` over its 2 STEPS (or STEPS) guard crossings, each a
    ``diffeqsolve`` to the active guard's root (``diffrax.Event``, a Newton root finder at
    the tolerance), the mode and the reset applied between them. Returns (the function,
    its compile time [s CPU])."""
    import jax

    jax.config.update("jax_enable_x64", True)
    import diffrax as dfx
    import jax.numpy as jnp
    import optimistix as optx

    if name == "simplest":
        gam = float(params.gamma)

        def f(t, y, mode):
            s = jnp.sin(y[0] - gam)
            return jnp.stack([y[2], y[3], s,
                              jnp.sin(y[1]) * (y[2] ** 2 - jnp.cos(y[0] - gam)) + s])

        def guard(t, y, args, **kw):
            # mode 0: theta (arming), mode 1: 2 theta - phi (the strike); both falling,
            # and both are above 0 at the start of their mode's segment
            mode = args
            return jnp.where(mode == 0, y[0], 2.0 * y[0] - y[1])

        def jump(y, mode):
            c2 = jnp.cos(2.0 * y[0])
            yr = jnp.stack([-y[0], -2.0 * y[0], c2 * y[2], c2 * (1.0 - c2) * y[2]])
            return jnp.where(mode == 0, y, yr), 1 - mode
        n_events = 2 * STEPS
    elif name == "rigid":
        from rimless.models.rigid import kernels as K

        v = params.vector()
        w2, slope, l, alpha = v[K.P_W2], v[K.P_SLOPE], v[K.P_L], v[K.P_ALPHA]
        eta, chord = v[K.P_ETA], v[K.P_CHORD]

        def f(t, y, mode):
            return jnp.stack([0.0 * y[2], y[2], w2 * jnp.sin(y[1] + slope)])

        def guard(t, y, args, **kw):
            return l * jnp.cos(y[1]) - l * jnp.cos(y[1] - alpha)

        def jump(y, mode):
            return jnp.stack([y[0] + chord, y[1] - alpha, eta * y[2]]), mode
        n_events = STEPS
    elif name == "compass":
        # Goswami et al.'s form (``_goswami``) in jax, state (tns, ts, tnsd, tsd); the
        # disarming guard left out (it never fires on these walks: the heyoka loop
        # asserts each strike's event, and the error check compares every walk)
        a, b, m, mh, g = (float(v) for v in (params.a, params.b, params.m, params.mH,
                                             params.g))
        gam = float(params.gamma)
        l = a + b

        def f(t, y, mode):
            c, s = jnp.cos(y[1] - y[0]), jnp.sin(y[1] - y[0])
            m11, m12, m22 = m * b * b, -m * l * b * c, (mh + m) * l * l + m * a * a
            r1 = -(m * l * b * s * y[3] ** 2) - m * b * g * jnp.sin(y[0])
            r2 = m * l * b * s * y[2] ** 2 + (mh * l + m * a + m * l) * g * jnp.sin(y[1])
            det = m11 * m22 - m12 * m12
            return jnp.stack([y[2], y[3], (m22 * r1 - m12 * r2) / det,
                              (m11 * r2 - m12 * r1) / det])

        def guard(t, y, args, **kw):
            return jnp.where(args == 0, y[1] + gam, y[1] + y[0] + 2.0 * gam)

        def jump(y, mode):
            c2 = jnp.cos(y[0] - y[1])
            qm = jnp.array([[-m * a * b, -m * a * b + (mh * l * l + 2 * m * a * l) * c2],
                            [0.0, -m * a * b]])
            qp = jnp.array([[m * b * (b - l * c2), m * l * (l - b * c2) + m * a * a
                             + mh * l * l], [m * b * b, -m * b * l * c2]])
            qd = jnp.linalg.solve(qp, qm @ y[2:4])
            yr = jnp.stack([y[1], y[0], qd[0], qd[1]])
            return jnp.where(mode == 0, y, yr), 1 - mode
        n_events = 2 * STEPS
    else:
        raise ValueError(name)

    method = {"Dopri8": dfx.Dopri8, "Tsit5": dfx.Tsit5}[solver]()
    # the root finder on the event time: at 1e-14 Newton stalls short of convergence on some
    # roots (its max_steps, measured on the simplest walker: 98 of 3,200 segments)
    root = optx.Newton(rtol=1e-13, atol=1e-13)
    event = dfx.Event(guard, root_finder=root)
    ctrl = dfx.PIDController(rtol=tol, atol=tol)
    term = dfx.ODETerm(f)

    def walk(y0):
        def body(i, c):
            t, y, mode, hits = c
            sol = dfx.diffeqsolve(term, method, t, t + 1e3, 1e-3, y, args=mode,
                                  stepsize_controller=ctrl, event=event, max_steps=100000,
                                  saveat=dfx.SaveAt(t1=True), throw=False)
            y1, mode1 = jump(sol.ys[-1], mode)
            hit = sol.result == dfx.RESULTS.event_occurred
            return sol.ts[-1], y1, mode1, hits + hit.astype(jnp.int64)
        t, y, mode, hits = jax.lax.fori_loop(0, n_events, body,
                                             (jnp.float64(0.0), y0, 0, jnp.int64(0)))
        return t, hits

    run = jax.jit(jax.vmap(walk))
    to_hy = _goswami(params).to_hy if name == "compass" else (lambda y: y)

    def batch(Y0):
        t, hits = run(jnp.asarray(np.array([to_hy(y) for y in Y0])))
        t = np.asarray(t.block_until_ready())
        assert np.all(np.asarray(hits) == n_events), hits  # every segment ended on its guard
        return t

    return batch


# ---- the race ------------------------------------------------------------------------------
def _at_target(curve: list[tuple[float, float]]) -> tuple[float, str]:
    """The CPU time at error TARGET, log-log interpolated on the curve's front (the points
    no other point beats in both error and time: a method's error is not monotone in its
    tolerance, and a costlier, less accurate point is not on the way to TARGET), and
    "" or "<=" where every point is more accurate (the cheapest one's time: a bound), or
    (NaN, "") where none reaches it."""
    pts = sorted(pt for pt in curve
                 if not any(o[0] <= pt[0] and o[1] < pt[1] for o in curve))
    le = np.log([e for e, _ in pts])
    lt = np.log([c for _, c in pts])
    x = math.log(TARGET)
    if x > le[-1]:
        return float(min(c for _, c in pts)), "<="
    if x < le[0]:
        return math.nan, ""
    return float(np.exp(np.interp(x, le, lt))), ""


def _fmt(v: tuple[float, str]) -> str:
    return f"{v[1]}{v[0] * 1e3:.3f} ms" if math.isfinite(v[0]) else "not reached"


def _agree(name, params, spec, y0) -> tuple[float, float]:
    """The transcription check: heyoka at 1e-16 against rimless DOP853 at 1e-13, every
    strike of the walk: (largest |strike time| difference, largest pre-impact state
    difference). Raises when above 1e-8 (DOP853 at 1e-13 reaches the 100th strike within
    about 1e-10 on these walkers: the README's table; a wrong term in either transcription
    moves the first strike by far more)."""
    t_h, y_h = heyoka_walker(name, params, 1e-16, trace=True)(y0)
    _, _, _, _, tr = rimless_walker(name, "DOP853", 1e-13)
    t_r, y_r = tr(y0)
    dt, dy = float(np.max(np.abs(t_h - t_r))), float(np.max(np.abs(y_h - y_r)))
    assert dt < 1e-8 and dy < 1e-8, (name, dt, dy)
    return dt, dy


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--figure", default="benchmarks/race_work_precision.png")
    ap.add_argument("--models", default=",".join(MODELS))
    ap.add_argument("--no-diffrax", action="store_true")
    ap.add_argument("--json", default=None, help="write the curves and batches here")
    args = ap.parse_args()
    import heyoka

    names = args.models.split(",")
    rep = 3 if args.quick else 7
    tols = {"RK45": [1e-8, 1e-9, 1e-10, 1e-11, 1e-12],
            # half decades where the batch's tolerance is picked (the largest below TARGET
            # on the walk: a coarse grid would hand one of them accuracy it was not asked)
            "DOP853": [1e-8, 1e-9, 1e-10, 3e-11, 1e-11, 3e-12, 1e-12, 3e-13, 1e-13],
            "heyoka": [10.0 ** -k for k in range(4, 15)],
            "heyoka callbacks": [10.0 ** -k for k in range(4, 15)]}
    cores = os.cpu_count() or 1
    curves: dict[str, dict[str, list]] = {}
    rows = []
    print(f"heyoka {heyoka.__version__} ({heyoka.recommended_simd_size()} SIMD lanes); "
          f"{STEPS} steps a walk, {BATCH} walks a batch; CPU time, min of {rep}; "
          f"{cores} cores; load {os.getloadavg()[0]:.1f}")
    for name in names:
        spec, params, _, _, _ = rimless_walker(name, "DOP853", 1e-10)
        y0 = spec.initial_state(params, spec.initial_rate)
        t_ref = heyoka_walker(name, params, 1e-16)(y0)
        dt, dy = _agree(name, params, spec, y0)
        print(f"{name}: reference strike {STEPS} at {t_ref!r}; heyoka 1e-16 against rimless "
              f"DOP853 1e-13 over the {STEPS} strikes: times within {dt:.1e}, pre-impact "
              f"states within {dy:.1e}")
        curves[name] = {}
        for who, ts in tols.items():
            pts = []
            for tol in ts:
                if who == "heyoka":
                    walk = heyoka_walker(name, params, tol)
                elif who == "heyoka callbacks":
                    walk = heyoka_callbacks(name, params, tol)
                else:
                    _, _, walk, _, _ = rimless_walker(name, who, tol)
                err = abs(walk(y0) - t_ref)
                cpu = _cpu(lambda walk=walk, y0=y0: walk(y0), rep)
                pts.append((max(err, 1e-16), cpu))
                print(f"  {who:16s} tol {tol:.0e}: error {err:.2e}, {cpu * 1e3:8.3f} ms a walk",
                      flush=True)
            curves[name][who] = pts
        at = {who: _at_target(pts) for who, pts in curves[name].items()}
        # the batch at the tolerance each needs for TARGET on the walk (the largest of its
        # sweep whose error is below TARGET); its error the largest over the batch
        rng = np.random.default_rng(0)
        Y0 = np.repeat(y0[None, :], BATCH, axis=0)
        rate = 2  # the rate's slot (thetadot, thd)
        Y0[:, rate] *= 1.0 + 0.01 * rng.uniform(-1, 1, BATCH)
        ref_walk = heyoka_walker(name, params, 1e-16)
        T_ref = np.array([ref_walk(y) for y in Y0])
        tol_for = {who: max(tol for tol, (e, _) in zip(tols[who], curves[name][who])
                            if e < TARGET) for who in ("DOP853", "heyoka")}
        batch: dict[str, tuple] = {}
        _, _, _, run_b, _ = rimless_walker(name, "DOP853", tol_for["DOP853"])
        run_b(Y0[:2])
        for threads in (1, cores):
            T = run_b(Y0, threads)
            cw = [_cpu_wall(lambda f=run_b, Y=Y0, k=threads: f(Y, k)) for _ in range(2)]
            batch[f"rimless DOP853, {threads} thread{'s' if threads > 1 else ''}"] = (
                tol_for["DOP853"], min(c for c, _ in cw), min(w for _, w in cw),
                float(np.max(np.abs(T - T_ref))))
        cb = heyoka_callbacks(name, params, tol_for["heyoka"])
        cb(y0)
        print(f"  heyoka at tol {tol_for['heyoka']:.0e}: order {cb.order}, {cb.nsteps} Taylor "
              f"steps a walk ({2 * STEPS if name != 'rigid' else STEPS} events)")
        walk = heyoka_walker(name, params, tol_for["heyoka"])
        T = np.array([walk(y) for y in Y0])
        c, w = _cpu_wall(lambda f=walk, Y=Y0: [f(y) for y in Y])
        batch["heyoka scalar loop"] = (tol_for["heyoka"], c, w,
                                       float(np.max(np.abs(T - T_ref))))
        hb = heyoka_batch(name, params, tol_for["heyoka"])
        T = hb(Y0)
        cw = [_cpu_wall(lambda f=hb, Y=Y0: f(Y)) for _ in range(2)]
        batch[f"heyoka batch ({heyoka.recommended_simd_size()} lanes)"] = (
            tol_for["heyoka"], min(c for c, _ in cw), min(w for _, w in cw),
            float(np.max(np.abs(T - T_ref))))
        if not args.no_diffrax:
            try:
                # its tolerance: the largest of 1e-11..1e-14 whose largest error on the
                # batch's first 16 walks is below TARGET (its error control is not
                # rimless's: the same tol is not the same accuracy)
                for tol in (1e-11, 1e-12, 1e-13, 1e-14):
                    c0 = time.process_time()
                    db = diffrax_batch(name, params, tol, "Dopri8")
                    e16 = float(np.max(np.abs(db(Y0[:16]) - T_ref[:16])))
                    comp = time.process_time() - c0  # the jit of the vmapped walk
                    print(f"  diffrax Dopri8 tol {tol:.0e}: error {e16:.1e} (16 walks), "
                          f"compile and run {comp:.1f} s CPU", flush=True)
                    if e16 < TARGET:
                        break
                T = db(Y0)
                c, w = _cpu_wall(lambda f=db, Y=Y0: f(Y))
                batch["diffrax Dopri8 (vmap)"] = (tol, c, w, float(np.max(np.abs(T - T_ref))))
            except ImportError as exc:
                print(f"  diffrax not raced: {exc}")
        for who, (tol, c, w, e) in batch.items():
            print(f"  batch {who:28s} tol {tol:.0e}: {c:7.3f} s CPU, {w:7.3f} s wall, "
                  f"largest error {e:.1e}", flush=True)
        rows.append((name, at, batch))
    print(f"\nat matched accuracy (error {TARGET:.0e} of strike {STEPS}), CPU time a walk "
          "(<=: every point of the curve is more accurate, its cheapest):")
    print("| walker | rimless RK45 | rimless DOP853 | heyoka (loop) | heyoka (callbacks) | "
          "DOP853 / faster heyoka |")
    print("| --- | --- | --- | --- | --- | --- |")
    for name, at, _ in rows:
        best = min(at["heyoka"][0], at["heyoka callbacks"][0])
        print(f"| {name} | {_fmt(at['RK45'])} | {_fmt(at['DOP853'])} | {_fmt(at['heyoka'])} | "
              f"{_fmt(at['heyoka callbacks'])} | {at['DOP853'][0] / best:.2f} |")
    print(f"\n{BATCH} walks (CPU s / wall s, tol, largest error over the batch):")
    for name, _, batch in rows:
        print(f"{name}: " + "; ".join(f"{who} {c:.3f} / {w:.3f} (tol {tol:.0e}, {e:.0e})"
                                      for who, (tol, c, w, e) in batch.items()))
    if args.json:
        import json

        with open(args.json, "w") as fh:
            json.dump({"curves": curves, "batches": {n: b for n, _, b in rows}}, fh, indent=1)
    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, len(curves), figsize=(5 * len(curves), 4))
        marks = iter("s^vDPX*")
        for ax, (name, cs), (_, _, batch) in zip(np.atleast_1d(axes), curves.items(), rows):
            for who, pts in cs.items():
                e, c = zip(*pts)  # in the sweep's order (tolerance falling)
                ax.loglog(e, np.array(c) * 1e3, "o-", label=who if who.startswith("heyoka")
                          else f"rimless {who}")
            for who, (_, c, _, e) in batch.items():  # the batch's CPU time per walk
                ax.loglog([max(e, 1e-16)], [c / BATCH * 1e3], next(marks, "o"), ms=8,
                          mfc="none", label=f"batch/{BATCH}: {who}")
            marks = iter("s^vDPX*")
            ax.axvline(TARGET, color="0.7", lw=0.8)
            ax.set_xlabel(f"error of strike {STEPS} [time unit]")
            ax.set_ylabel("CPU time per walk [ms]")
            ax.set_title(f"{name}: {STEPS} steps")
            ax.legend(fontsize=6)
        fig.tight_layout()
        fig.savefig(args.figure, dpi=110)
        print(f"wrote {args.figure}")


if __name__ == "__main__":
    main()
