"""The Painleve lift-off against the penalty contact (issue 24, item 4).

At Table I, slope 0.18, ``contact = "flight"``, mu = 1.5 the sticking force leaves the
friction cone at t = 0.2165 s where forward sliding has a negative normal mobility; the free
motion lifts the foot off there, and the event model flies (before, the run ended
``painleve``). The independent check: the penalty model (``tests/compliant_penalty.py``,
no events, no mode logic) from the event model's state 2 ms before that point. As its
stiffness doubles, its slide there shrinks as 1/kp and the wheel's rate 20 ms later
converges at first order to the event model's (``benchmarks/painleve_penalty.py`` prints
the figures for kp = 1e5 .. 8e5: kp times the error 440, 679, 864, 918).
"""

import math

import numpy as np
import pytest
from compliant_penalty import contact_kinematics, penalty_simulate

import rimless
from rimless import Params, PeriodOptions, SolverOptions
from rimless.models.compliant.kernels import radius

TIGHT = SolverOptions(rtol=1e-11, atol=1e-11)
T_P, LEAD, WINDOW, MU = 0.216518, 2e-3, 20e-3, 1.5


def _sliding_time(p, res, kp):
    """Time [s] in [T_P - LEAD, T_P - LEAD + WINDOW] with the contact on the cone
    |f_t| = mu f_n > 0 (the penalty's friction law, its default damping 1e-2 kp)."""
    ts = np.linspace(LEAD, LEAD + WINDOW, 4001)
    n = 0
    for Y in res.state_at(ts):
        th = Y[2] - Y[3] - 0.5 * math.pi
        r, b = radius(th, p.r1, p.r2)
        g, Jn, Jt = contact_kinematics(Y, r, b, p.l)
        fn = max(0.0, -kp * g - 1e-2 * kp * float(Jn @ Y[4:8])) if g < 0 else 0.0
        trial = -kp * Y[8] - 1e-2 * kp * float(Jt @ Y[4:8])
        n += fn > 0 and abs(trial) >= MU * fn
    return n * (ts[1] - ts[0])


def test_the_painleve_lift_off_is_the_penalty_limit():
    """Errors of th1dot at the window's end for kp = 2e5, 4e5, 8e5 N/m: the last ratio in
    [1.7, 2.3] (first order; measured 1.88), the Richardson value within a quarter of the
    error at 8e5 of the event model's (measured 1.35e-4 against 1.15e-3 rad/s), and the
    penalty's slide at the point shrinks with kp (measured 0.27, 0.135, 0.055 ms). The
    event model itself neither slides nor ends there."""
    p = Params(slope=0.18, contact="flight", mu=MU, impact_mass="post",
               impact_velocity="rigid")
    nc = PeriodOptions(confirm=False)
    ev = rimless.simulate(p, 0.4, solver=TIGHT, period=nc, dense=1e-4)
    assert ev.status == "ok"
    i0 = int(np.searchsorted(ev.trajectory.t, T_P - LEAD))
    t0, y0 = ev.trajectory.t[i0], ev.trajectory.y[i0].copy()
    rs = rimless.simulate(p, T_P - t0 + WINDOW, solver=TIGHT, period=nc, y0=y0, dense=1e-4)
    ref = rs.trajectory.y[-1, 6]
    assert rs.steps.n == 0 or rs.steps["slip_distance"][0] == 0.0
    errs, slides = [], []
    for kp in (2e5, 4e5, 8e5):
        res = penalty_simulate(p, y0, WINDOW + LEAD, kp=kp, mu=MU, max_step=2e-5)
        assert res.status == "ok"
        errs.append(res.state_at(np.array([LEAD + WINDOW]))[0, 6] - ref)
        slides.append(_sliding_time(p, res, kp))
    assert 1.7 <= errs[1] / errs[2] <= 2.3
    assert abs(2 * errs[2] - errs[1]) < 0.25 * abs(errs[2])
    assert slides[0] > slides[1] > slides[2] and slides[2] < 1e-4
    assert rs.trajectory.t[-1] == pytest.approx(T_P - t0 + WINDOW, abs=1e-12)
