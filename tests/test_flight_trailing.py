"""Flight and sliding with the trailing foot as a contact (``contact="flight"``,
``trailing="contact"``; issue 24, item 3): modes ``double_flight`` and ``double_slide``.

What is checked against something independent:
- the flows of the two new modes equal a general KKT solve of the five coordinates
  (q, th_t) written here (numpy), the stance foot free (double_flight) or sliding with
  Coulomb's force (double_slide), the trailing foot's contact a constraint whose
  multiplier is its normal force (not the kernels' torque balance);
- a touchdown of the stance foot while the trailing foot is on the ground is an impulse
  through the stance foot's contact alone (the massless trailing foot takes none):
  qd+ - qd- = M^-1 J^T Lam, J qd+ = 0;
- without damping the energy of every step closes on its touchdown, friction and kink
  losses; no foot is inside the ground at any sample;
- the compiled engine against the scipy reference.
"""

import math

import numpy as np
import pytest
from compliant_oracle import (
    CompliantWheel,
    touchdown_impulse,
    trailing_contact_angle,
    trailing_gradient,
)

import rimless
from rimless import Params, SolverOptions, Status
from rimless.hybrid.compiled import engine
from rimless.models.compliant import _generated as gen
from rimless.models.compliant import kernels as K
from rimless.models.compliant.kernels import foot_height, radius
from rimless.models.compliant.model import SPEC

from conftest import step_samples

TIGHT = SolverOptions(rtol=1e-10, atol=1e-10)
BOTH = Params(slope=0.18, contact="flight", trailing="contact")


def _five_kkt(p, y, stance):
    """Accelerations qdd and multipliers of the five coordinates (q, th_t): M5 = diag(M, 0),
    torques S u on q and u_t on th_t, the trailing contact a constraint, and the stance
    foot ``"free"`` (no constraint) or sliding in the direction s = +-1
    (``("slide", s)``: J_n qdd = -Jdot_n qd with the force (J_n - mu s J_t)^T lam_n).
    Returns (qdd, [lam_n (sliding only),] lam_trailing)."""
    w = CompliantWheel(p)
    th, thd, r, b = w.ankle(y)
    M, h, J, Jdq = np.zeros((4, 4)), np.zeros(4), np.zeros((2, 4)), np.zeros(2)
    gen.stance_terms(y, r, b, p.vector()[:8], M, h, J, Jdq)
    tt = trailing_contact_angle(p, y)
    a = trailing_gradient(p, y, tt)
    ttd = -(a[0] * y[5] + a[1] * y[6]) / a[2]
    v3 = np.array([y[5], y[6], ttd])

    def grad_at(eps):
        ye = y.copy()
        ye[1] += eps * y[5]
        ye[2] += eps * y[6]
        return trailing_gradient(p, ye, tt + eps * ttd)

    eps = 1e-6
    adot_v = (grad_at(eps) - grad_at(-eps)) @ v3 / (2 * eps)
    rho, drho = radius(tt, p.r1, p.r2)
    u = w.torque(r, b, thd)
    ut = p.k * (rho - p.rd) + p.c * drho * ttd
    rows = [np.r_[0.0, a[0], a[1], 0.0, a[2]]]  # the trailing contact on (q, th_t)
    forces = [rows[0]]
    rhs_c = [-adot_v]
    if stance != "free":
        s = stance[1]
        rows.insert(0, np.r_[J[1], 0.0])
        forces.insert(0, np.r_[J[1] - p.mu * s * J[0], 0.0])
        rhs_c.insert(0, -Jdq[1])
    A, W = np.array(rows), np.array(forces)
    n = len(rows)
    KK = np.zeros((5 + n, 5 + n))
    KK[:4, :4] = M
    KK[:5, 5:] = -W.T
    KK[5:, :5] = A
    rhs = np.zeros(5 + n)
    rhs[:4] = -h
    rhs[2] += u
    rhs[3] -= u
    rhs[4] = ut
    rhs[5:] = rhs_c
    sol = np.linalg.solve(KK, rhs)
    return sol[:4], sol[5:]


def _kernel_flow(p, y, mode, sign=0.0):
    E = engine(SPEC)
    F, aux, work = np.zeros((1, 8)), np.zeros(K.N_AUX), E.make_work()
    work[K.W_CONTACT][K.C_SIGN] = sign
    E.flow(mode, y, p.vector(), work, F, 0, aux)
    return F[0], aux, work[K.WORK_TRAILING].copy()


@pytest.fixture(scope="module")
def run_both():
    """Table I, slope 0.18, flight and trailing contact, 1 s sampled every 0.1 ms."""
    return rimless.simulate(BOTH, 1.0, dense=1e-4)


def test_the_combination_walks():
    """`rimless simulate --slope 0.18 --contact flight --trailing contact` walks: 30 s from
    the paper's start, ok, period 1; every step of the gait has its trailing foot on the
    ground after the heel strike, then a flight and a touchdown of the stance foot."""
    r = rimless.simulate(BOTH, 30.0)
    st = r.steps
    assert r.status is Status.OK and r.gait.period == 1
    last = slice(-24, None)
    assert np.all(st["trailing_contact_time"][last] > 1e-3)
    assert np.all(st["flight_time"][last] > 1e-3) and np.all(st["touchdowns"][last] == 1)
    # the trailing foot's push speeds the gait up against flight with the snap (measured:
    # 5.1219 rad/s with the snap, 5.3318 here; docs/model.md)
    assert st.th1dot_plus[-1] > 5.2


def test_cli_walks(capsys):
    import json

    from rimless.cli import main
    assert main(["simulate", "--slope", "0.18", "--contact", "flight", "--trailing",
                 "contact", "--t-end", "5", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["params"]["trailing"] == "contact" and d["params"]["contact"] == "flight"
    assert d["status"] == "ok"


@pytest.mark.parametrize("mode", ["double_flight", "double_slide"])
def test_flows_are_the_five_coordinate_system(run_both, mode):
    """At states of the gait's double support, the kernels' double_flight flow (flight with
    the trailing foot's force) and double_slide flow (mu = 0.6, both directions) equal the
    general five-coordinate KKT solve, and the trailing foot's normal force equals its
    multiplier. Finite differences of the contact gradient (step 1e-6) limit the agreement
    to ~1e-8 of the accelerations (as in tests/test_trailing.py)."""
    res = run_both
    k = 3
    assert res.steps["trailing_touchdowns"][k] == 0
    ts, ys = step_samples(res, k)
    dbl = ts < res.steps["t_start"][k] + res.steps["trailing_contact_time"][k]
    assert dbl.sum() > 20
    for y in ys[dbl][:: max(1, dbl.sum() // 5)]:
        if mode == "double_flight":
            cases = [(BOTH, K.MODE_DOUBLE_FLIGHT, 0.0, "free")]
        else:
            pm = Params(slope=0.18, contact="flight", trailing="contact", mu=0.6)
            cases = [(pm, K.MODE_DOUBLE_SLIDE, s, ("slide", s)) for s in (1.0, -1.0)]
        for p, m, s, stance in cases:
            F, aux, T = _kernel_flow(p, y, m, s)
            qdd, lam = _five_kkt(p, y, stance)
            scale = np.abs(qdd).max()
            assert np.abs(F[4:] - qdd).max() < 1e-8 * scale
            assert T[K._tr.T_LAM] == pytest.approx(lam[-1], rel=1e-7, abs=1e-7)
            if stance != "free":
                assert aux[1] == pytest.approx(lam[0], rel=1e-7, abs=1e-7)
                assert aux[0] == pytest.approx(-p.mu * s * lam[0], rel=1e-7, abs=1e-7)
            else:
                assert aux[0] == aux[1] == 0.0


def test_mode_switches_of_the_trailing_foot(run_both):
    """The trailing foot's release leaves the stance foot's mode (its force is 0 there:
    nothing jumps); its touchdown in flight is double_flight; a touchdown of the stance
    foot in double_flight is an impulse through the stance foot's contact alone
    (qd+ - qd- = M^-1 J^T Lam, least squares residual at round-off), leaves no contact
    velocity, and keeps the trailing foot on the ground."""
    E, P = engine(SPEC), BOTH.vector()
    res = run_both
    k = 3
    ts, ys = step_samples(res, k)
    y = ys[np.searchsorted(ts, res.steps["t_start"][k] + 0.005)].copy()
    acc = np.zeros(K.N_ACC)
    assert E.restart(K.MODE_DOUBLE_FLIGHT, K.EV_TRAILING_RELEASE, 0.0, y.copy(), P,
                     E.make_work(), acc) == K.MODE_FLIGHT
    assert E.restart(K.MODE_DOUBLE_SLIDE, K.EV_TRAILING_RELEASE, 0.0, y.copy(), P,
                     E.make_work(), acc) == K.MODE_SLIDE
    acc[K.A_T0] = -1.0
    assert E.restart(K.MODE_FLIGHT, K.EV_TRAILING_TOUCHDOWN, 0.0, y.copy(), P,
                     E.make_work(), acc) == K.MODE_DOUBLE_FLIGHT
    # the stance foot on the ground, falling onto it
    th = y[2] - y[3] - math.pi / 2
    r, b = radius(th, BOTH.r1, BOTH.r2)
    y[1] -= y[1] - BOTH.l * math.cos(y[2]) - r * math.cos(y[3]) - r
    y[5] -= 0.3
    J, M = np.zeros((2, 4)), np.zeros((4, 4))
    gen.contact_jacobian(y[:4], r, b, P[:8], J)
    gen.mass_matrix(y[:4], r, b, P[:8], M)
    acc = np.zeros(K.N_ACC)
    y1 = y.copy()
    mode = E.restart(K.MODE_DOUBLE_FLIGHT, K.EV_TOUCHDOWN, 0.0, y1, P, E.make_work(), acc)
    assert mode in (K.MODE_DOUBLE, K.MODE_DOUBLE_FLIGHT)
    assert np.abs(J @ y1[4:]).max() < 1e-12
    lam, residual, loss = touchdown_impulse(J, M, y[4:], y1[4:])
    assert residual < 1e-12
    assert lam[1] > 0
    assert acc[K.A_TDLOSS] == pytest.approx(loss, rel=1e-12)


def test_energy_budget_without_damping():
    """c = 0: every step's E(y-) - E(start) (E with the trailing spring while its foot is on
    the ground) is minus its touchdown, friction and kink losses: the trailing foot's
    touchdowns bring no spring energy in (with c = 0 it is in its designed shape in the
    air, relaxed) and nothing else dissipates. Relative to the step's touchdown loss, at
    rtol = atol = 1e-12 (the no-trailing test's bound, tests/test_contact.py)."""
    # (without damping the wheel falls back in its third step: two steps, the second with
    # the trailing foot on the ground, a flight and a touchdown; measured residual 2.4e-11
    # of the touchdown loss, the snap's 2.5e-11)
    p = Params(slope=0.18, contact="flight", trailing="contact", c=0.0)
    res = rimless.simulate(p, 0.8, solver=SolverOptions(rtol=1e-12, atol=1e-12))
    st = res.steps
    assert st.n >= 2
    flights = np.flatnonzero(st["touchdowns"] > 0)
    assert flights.size >= 1 and np.all(st["trailing_contact_time"][flights] > 1e-3)
    for k in flights:
        assert st["damping_loss"][k] == 0.0
        resid = (st["stance_energy_change"][k] + st["touchdown_loss"][k]
                 + st["friction_work"][k] + st["kink_loss"][k])
        assert abs(resid) < 1e-7 * st["touchdown_loss"][k]


def test_no_foot_inside_the_ground(run_both):
    """At every sample: the stance foot (its current shape) is not below the ground beyond
    the engine's gap tolerance (constraint_tol l = 2.5 um; it is held there to ~1e-9 l in
    contact and flies above it), and neither is any designed foot of the legs
    j = 2 .. N-2."""
    p, tr = BOTH, run_both.trajectory
    th = tr.y[:, 2] - tr.y[:, 3] - math.pi / 2
    r = np.array([radius(v, p.r1, p.r2)[0] for v in th])
    gap = tr.y[:, 1] - p.l * np.cos(tr.y[:, 2]) - r * np.cos(tr.y[:, 3]) - r
    assert gap.min() > -1e-5 * p.l
    assert gap.max() > 1e-4  # (it flies)
    others = [min(foot_height(y[1], y[2] - j * p.alpha, p.l, p.rd, p.th_d)
                  for j in range(2, p.legs - 1)) for y in tr.y]
    assert min(others) > 0.0


@pytest.mark.parametrize("kw, t_end", [(dict(), 0.6), (dict(mu=0.6), 0.5),
                                       (dict(slope=0.25, mu=0.3), 0.6)])
def test_engines_agree(kw, t_end):
    """The fast and scipy engines at rtol = atol = 1e-10: the same steps, impact times to
    1e-9 s, post-impact states to 1e-8, every record to 1e-7 (tests/test_contact.py's
    bounds). The last case has heel strikes in flight and a touchdown of the released
    trailing foot."""
    p = Params(contact="flight", trailing="contact", **{"slope": 0.18, **kw})
    a = rimless.simulate(p, t_end=t_end, solver=TIGHT)
    b = rimless.simulate(p, t_end=t_end, solver=TIGHT, engine="scipy")
    assert a.status is b.status is Status.OK and a.steps.n == b.steps.n >= 2
    assert np.abs(a.steps.t - b.steps.t).max() < 1e-9
    assert np.abs(a.steps.y_plus - b.steps.y_plus).max() < 1e-8
    assert a.steps["trailing_contact_time"].max() > 0
    for name in SPEC.record_names:
        if name == "friction_ratio_max" and p.mu == math.inf:
            # no slip: the demand |lam_t / lam_n| diverges at the located lift-off, where
            # lam_n is 0 to rounding (1e13 on both engines): not a comparable number
            continue
        np.testing.assert_allclose(np.asarray(a.steps[name], float),
                                   np.asarray(b.steps[name], float), rtol=1e-7, atol=1e-7,
                                   err_msg=name)
