"""What the penalty contact does where the event model ends ``painleve`` (issue 24 item 4).

    python benchmarks/painleve_penalty.py [--quick]

At Table I, slope 0.18, ``contact = "flight"``, mu = 1.5 the event model ends ``painleve``:
where the sticking force leaves the friction cone, forward sliding has a normal mobility
J_n M^-1 (J_n - mu s J_t)^T <= 0, and the rigid contact's normal force is not determined.
The penalty model (``tests/compliant_penalty.py``, no events) runs the same wheel from the
same state, the event model's state a little before that point (``LEAD`` s), at kp = 1e5 ..
8e5 N/m (doubling; --quick: to 4e5), mu = 1.5. Printed per kp over the window
[t_P, t_P + WINDOW]: the largest slip speed |v_t| [m/s], the largest normal force f_n [N]
and its ratio to the weight, the largest penetration -g [m], the time with |f_t| = mu f_n
(the contact on the cone, sliding), the time with no force (flight), and where the penalty
run is at the end of the window against the event model without slip (mu = inf) and with
slip stopped (each as th1dot [rad/s]). What converges as kp grows is what the rigid limit
does; a force or a slip speed that grows with kp is what it cannot represent.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

import rimless
from rimless import Params, PeriodOptions, SolverOptions

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from compliant_penalty import contact_kinematics, penalty_simulate  # noqa: E402

from rimless.models.compliant.kernels import radius  # noqa: E402

TIGHT = SolverOptions(rtol=1e-11, atol=1e-11)
NO_CONFIRM = PeriodOptions(confirm=False)
MU = 1.5
# [s] where the sticking force leaves the cone and forward sliding is Painleve's (the event
# model ended ``painleve`` there before the lift-off resolution, at 3896145: t = 0.216518 s)
T_P = 0.216518
LEAD = 2e-3     # [s] the penalty run starts this long before the event model's painleve
WINDOW = 20e-3  # [s] the window after it


def contact_state(p, Y, kp, cp, kt, ct):
    th = Y[2] - Y[3] - 0.5 * math.pi
    r, b = radius(th, p.r1, p.r2)
    g, Jn, Jt = contact_kinematics(Y, r, b, p.l)
    qd = Y[4:8]
    gd, vt = float(Jn @ qd), float(Jt @ qd)
    fn = max(0.0, -kp * g - cp * gd) if g < 0 else 0.0
    trial = -kt * Y[8] - ct * vt
    ft = min(max(trial, -MU * fn), MU * fn)
    return g, vt, fn, ft


def main(quick: bool) -> None:
    p = Params(slope=0.18, contact="flight", mu=MU, impact_mass="post",
               impact_velocity="rigid")
    ev = rimless.simulate(p, 1.0, solver=TIGHT, period=NO_CONFIRM, dense=1e-4)
    print(f"event model, mu = {MU}, 1 s: {ev.status.value}: {ev.reason}")
    t_p = T_P
    tr = ev.trajectory
    i0 = int(np.searchsorted(tr.t, t_p - LEAD))
    t0, y0 = float(tr.t[i0]), tr.y[i0].copy()
    # the event model from y0 (the Painleve lift-off at t_p): the state at the window's end
    rs = rimless.simulate(p, t_p - t0 + WINDOW, solver=TIGHT, period=NO_CONFIRM, y0=y0,
                          dense=1e-4)
    rs_end = rs.trajectory.y[-1]
    ref = rs_end[6]
    print(f"start t0 = {t0:.6f} s (the Painleve point at {t_p:.6f} s); the event model from "
          f"there: {rs.status.value}, th1dot at the window's end {ref:.6f} rad/s")
    weight = (p.m + p.mf) * p.g
    kps = [1e5, 2e5, 4e5] if quick else [1e5, 2e5, 4e5, 8e5]
    print("\n  kp [N/m]  max|v_t| [m/s]  max f_n [N]  f_n/weight  max pen. [m]  "
          "sliding [ms]  flight [ms]  th1dot(end)  kp*(th1dot - event)  wall [s]")
    ends = []
    for kp in kps:
        cp, kt = 1e-2 * kp, kp
        ct = 1e-2 * kt
        w0 = time.perf_counter()
        res = penalty_simulate(p, y0, WINDOW + LEAD, kp=kp, mu=MU, max_step=2e-5)
        wall = time.perf_counter() - w0
        ts = np.linspace(LEAD, LEAD + WINDOW, 4001)
        Ys = res.state_at(ts)
        rows = np.array([contact_state(p, Y, kp, cp, kt, ct) for Y in Ys])
        g, vt, fn, ft = rows.T
        dt = ts[1] - ts[0]
        on_cone = (fn > 0) & (np.abs(np.abs(ft) - MU * fn) <= 1e-9 * (1 + MU * fn))
        ends.append(Ys[-1, 6])
        touch = fn > 0
        vmax = np.abs(vt[touch]).max() if touch.any() else 0.0
        print(f"  {kp:8.3g}  {vmax:14.4g}  {fn.max():11.4g}  "
              f"{fn.max() / weight:10.3g}  {max(0.0, -g.min()):12.4g}  "
              f"{1e3 * dt * on_cone.sum():12.3f}  {1e3 * dt * (fn == 0).sum():11.3f}  "
              f"{Ys[-1, 6]:11.6f}  {kp * (Ys[-1, 6] - ref):19.4f}  {wall:8.1f}   "
              f"({res.status.value})")
    for a, b in zip(ends, ends[1:]):
        print(f"  Richardson 2 x(2 kp) - x(kp) - event: {2 * b - a - ref:.3g} rad/s")


if __name__ == "__main__":
    main("--quick" in sys.argv)
