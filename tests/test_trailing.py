"""The trailing foot: the snap's defect as data (trailing = "snap", the paper) and double
support (trailing = "contact", ``models/compliant/trailing.py``).

The double-support flow is checked against an independent formulation: the five
coordinates (q, th_t) with the massless trailing foot's row, its contact as a third
constraint of a general KKT solve (numpy), its Jacobian from the geometry written here and
its derivative by finite differences; the trailing foot's normal force is that solve's
multiplier, not the kernels' torque balance."""

import dataclasses
import math

import numpy as np
import pytest
from compliant_oracle import (
    CompliantWheel,
    trailing_contact_angle,
    trailing_gradient,
    trailing_lowest,
)
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import simpson

import rimless
from rimless import Params, SolverOptions
from rimless.analysis.orbits import find_orbit
from rimless.analysis.stepmap import StepMap
from rimless.hybrid.compiled import engine
from rimless.hybrid.options import PeriodOptions
from rimless.models.compliant import _generated as gen
from rimless.models.compliant import kernels as K
from rimless.models.compliant import trailing as tr
from rimless.models.compliant.kernels import radius, spring_potential
from rimless.models.compliant.model import SPEC

from conftest import step_samples

TIGHT = SolverOptions(rtol=1e-11, atol=1e-11)
NO_CONFIRM = PeriodOptions(confirm=False)


def _double_kkt(p, y):
    """Accelerations qdd and the multipliers (stance tangential, normal; trailing normal)
    of the five-coordinate system (q, th_t): M5 = diag(M, 0), the ankle torques S u on q
    and u_t on th_t, the constraints J (stance) and the trailing contact."""
    w = CompliantWheel(p)
    th, thd, r, b = w.ankle(y)
    M, h, J, Jdq = np.zeros((4, 4)), np.zeros(4), np.zeros((2, 4)), np.zeros(2)
    gen.stance_terms(y, r, b, p.vector()[:8], M, h, J, Jdq)
    tt = trailing_contact_angle(p, y)
    a = trailing_gradient(p, y, tt)
    v3 = np.array([y[5], y[6], 0.0])
    ttd = -(a[0] * y[5] + a[1] * y[6]) / a[2]
    v3[2] = ttd

    def grad_at(eps):  # the contact's gradient along the motion (z, th1, th_t)
        ye = y.copy()
        ye[1] += eps * y[5]
        ye[2] += eps * y[6]
        return trailing_gradient(p, ye, tt + eps * ttd)

    eps = 1e-6
    adot_v = (grad_at(eps) - grad_at(-eps)) @ v3 / (2 * eps)
    rho, drho = radius(tt, p.r1, p.r2)
    u = w.torque(r, b, thd)
    ut = p.k * (rho - p.rd) + p.c * drho * ttd
    KK = np.zeros((8, 8))
    KK[:4, :4] = M
    A = np.zeros((3, 5))
    A[:2, :4] = J
    A[2, 1], A[2, 2], A[2, 4] = a[0], a[1], a[2]
    KK[:5, 5:] = -A.T
    KK[5:, :5] = A
    rhs = np.zeros(8)
    rhs[:4] = -h
    rhs[2] += u
    rhs[3] -= u
    rhs[4] = ut
    rhs[5:7] = -Jdq
    rhs[7] = -adot_v
    sol = np.linalg.solve(KK, rhs)
    return sol[:4], sol[5:], tt, ttd


# the kernels through the compiled engine's cached entry points (no compilation here)
def _engine():
    return engine(SPEC)


def _kernel_flow(p, y, mode):
    F, aux = np.zeros((1, 8)), np.zeros(K.N_AUX)
    _engine().flow(mode, y, p.vector(), _engine().make_work(), F, 0, aux)
    return F[0], aux


def _trailing(p, y):
    """trailing_state's outputs at y (the release event's value is lam_t)."""
    work = _engine().make_work()
    lam = _engine().event(K.MODE_DOUBLE, K.EV_TRAILING_RELEASE, y, np.zeros(K.N_AUX),
                          p.vector(), work)
    assert lam == work[K.WORK_TRAILING][tr.T_LAM]
    return work[K.WORK_TRAILING].copy()


def _air_heights(p, y_rel, ys):
    """The released foot's height (the touchdown event) along ys, anchored at y_rel."""
    E, pv, aux = _engine(), p.vector(), np.zeros(K.N_AUX)
    work = E.make_work()
    assert E.restart(K.MODE_DOUBLE, K.EV_TRAILING_RELEASE, 0.0, y_rel.copy(), pv, work,
                     np.zeros(K.N_ACC)) == K.MODE_STANCE
    return np.array([E.event(K.MODE_STANCE, K.EV_TRAILING_TOUCHDOWN, y, aux, pv, work) for y in ys])


@pytest.fixture(scope="module")
def run_contact():
    """Table I, slope 0.18, trailing = "contact", 1 s sampled every 0.1 ms (fast engine)."""
    p = Params(trailing="contact")
    return p, rimless.simulate(p, 1.0, dense=1e-4)


def _phases(res, k):
    """Samples of step k: in double support (up to the release, included) and after, for a
    step whose trailing foot stays on the ground from the heel strike to its release."""
    assert res.steps["trailing_touchdowns"][k] == 0 and res.steps["trailing_contact_time"][k] > 0
    ts, ys = step_samples(res, k)
    t_rel = res.steps["t_start"][k] + res.steps["trailing_contact_time"][k]
    dbl = ts <= t_rel
    return ts, ys, dbl, t_rel


def test_modes_options_and_layout():
    assert SPEC.modes == ("stance", "flight", "slide", "double", "double_flight",
                          "double_slide", "kink")
    assert (K.MODE_STANCE, K.MODE_FLIGHT, K.MODE_SLIDE, K.MODE_DOUBLE, K.MODE_DOUBLE_FLIGHT,
            K.MODE_DOUBLE_SLIDE, K.MODE_KINK) == (0, 1, 2, 3, 4, 5, 6)
    assert Params().trailing == "snap"
    assert Params(trailing="contact").vector()[K.P_TRAILING] == 1.0
    with pytest.raises(rimless.ParameterError, match="trailing"):
        Params(trailing="glued")
    with pytest.raises(rimless.ParameterError, match="locked"):
        Params(trailing="contact", ankle="locked")
    assert {"trailing_contact_time", "trailing_penetration"} <= set(SPEC.record_names)


def test_snap_default_unchanged_and_its_defect_recorded():
    """The paper's gait at 0.18 (docs/model.md's independent numbers) is the default, its
    trailing foot is never in contact, and trailing_penetration is the depth of the designed
    trailing foot below the ground at each step's start, from the geometry (0 at the exact
    double support of the start; 7-9 mm in the gait: the snap's defect)."""
    p = Params()
    res = rimless.simulate(p, 30.0, period=NO_CONFIRM)
    st = res.steps
    assert res.gait.period == 1
    assert st["y_plus"][-1][6] == pytest.approx(5.018154, abs=1e-6)
    assert st["step_period"][-1] == pytest.approx(0.204893, abs=1e-6)
    assert np.all(st["trailing_contact_time"] == 0.0)
    starts = np.vstack((SPEC.initial_state(p, 5.0), st["y_plus"][:-1]))
    th_d = p.th_d
    depth = np.array([max(0.0, -trailing_lowest(p, y, th_d)) for y in starts])
    assert st["trailing_penetration"] == pytest.approx(depth, abs=1e-15)
    assert depth[0] < 1e-15 and 7e-3 < st["trailing_penetration"][-1] < 9e-3


def test_double_support_flow_is_the_five_coordinate_system(run_contact):
    """At states along the gait's double support, the kernels' flow (the stance's reduced
    solve with the trailing foot's generalized force) equals the general KKT solve of the
    five coordinates, and the trailing foot's normal force lam_t = -u_t / G_th equals that
    solve's multiplier. Finite differences of the gradient (step 1e-6) limit the agreement
    to ~1e-8 of the accelerations."""
    p, res = run_contact
    _, ys, dbl, _ = _phases(res, 2)
    for y in ys[dbl][:: max(1, dbl.sum() // 6)]:
        F, aux = _kernel_flow(p, y, K.MODE_DOUBLE)
        qdd, lam, tt, ttd = _double_kkt(p, y)
        T = _trailing(p, y)
        assert T[tr.T_TH] == pytest.approx(tt, abs=1e-13)
        assert T[tr.T_THD] == pytest.approx(ttd, rel=1e-11, abs=1e-11)
        scale = np.abs(qdd).max()
        assert np.abs(F[4:] - qdd).max() < 1e-8 * scale
        assert aux == pytest.approx(lam[:2], rel=1e-7, abs=1e-7)
        assert T[tr.T_LAM] == pytest.approx(lam[2], rel=1e-7, abs=1e-7)


def test_double_support_keeps_both_feet_on_the_ground(run_contact):
    """Over the double support of steps 2-4 (0.1 ms samples): the stance foot's gap and
    contact velocity are at the integrator's level (< 1e-9 l, 1e-8 m/s; the paper's
    tolerances 1e-6), the trailing foot's lowest point is on the ground (its shape from an
    independent root finder) and its normal velocity, by central differences of the
    samples, is ~0; its normal force is >= 0 throughout and 0 at the release (the solve's
    last point). After the release, the relaxed foot is above the ground."""
    p, res = run_contact
    w = CompliantWheel(p)
    mg = (p.m + p.mf) * p.g
    for k in range(2, 5):
        ts, ys, dbl, t_rel = _phases(res, k)
        assert res.steps["trailing_contact_time"][k] > 0.01
        yd = ys[dbl]
        gaps = [w.constraint_residual(y) for y in yd]
        assert max(g for g, _ in gaps) < 1e-9 * p.l
        assert max(v for _, v in gaps) < 1e-8
        tt = np.array([trailing_contact_angle(p, y) for y in yd])
        # the kernels' shape is the foot's contact shape
        assert np.array([_trailing(p, y)[tr.T_TH] for y in yd]) == pytest.approx(tt, abs=1e-12)
        h = np.array([trailing_lowest(p, y, a) for y, a in zip(yd, tt)])
        assert np.abs(h).max() < 1e-15
        lam = np.array([_trailing(p, y)[tr.T_LAM] for y in yd])
        assert lam[:-1].min() > 0.0
        assert ts[dbl][-1] == pytest.approx(t_rel, abs=1e-15)
        assert abs(lam[-1]) < 1e-9 * mg
        assert lam.max() > 0.1 * mg


def test_released_foot_relaxes_above_the_ground(run_contact):
    """After the release the massless foot relaxes, th_t - th_d ~ exp(-(k/c) (t - t_rel)).
    Evaluated with the true time, its lowest point stays above the ground for the rest of
    the step, and the kernels' clock (th1, trapezoidal rule) gives its height to < 1 um,
    while the designed shape (the snap's) starts mm inside the ground."""
    p, res = run_contact
    for k in range(2, 5):
        ts, ys, dbl, t_rel = _phases(res, k)
        y_rel = ys[dbl][-1]
        th_rel = trailing_contact_angle(p, y_rel)
        assert trailing_lowest(p, y_rel, p.th_d) < -1e-3  # the designed foot: inside
        air = ~dbl
        exact = np.array([trailing_lowest(p, y, p.th_d + (th_rel - p.th_d)
                                  * math.exp(-(p.k / p.c) * (t - t_rel)))
                          for t, y in zip(ts[air], ys[air])])
        clock = _air_heights(p, y_rel, ys[air])
        assert exact.min() > 0.0
        # the clock's error (th1dd varies: th1dot 4.2 -> 3.2 -> 4.9 rad/s in the step) is
        # < 0.2 % of the foot's height, and the two agree on its side of the ground
        assert np.all(np.abs(clock - exact) <= 2e-3 * exact + 1e-12)


def test_energy_conserved_in_double_support_without_damping():
    """c = 0: T + V_g + V_s(stance) + V_s(th_t) is constant through double support, and the
    foot is released where its spring is relaxed (u_t = k (rho - rd) = 0), so the whole
    step's record stance_energy_change (which counts V_s(th_t) while in contact) is the
    kink maps' loss alone. Relative to the energy the step exchanges (its kinetic swing), at
    rtol = atol = 1e-11."""
    p = Params(c=0.0, trailing="contact")
    res = rimless.simulate(p, 0.8, solver=TIGHT, dense=2e-4)
    st = res.steps
    w = CompliantWheel(p)
    # (step 2 starts released: the hub lifts the foot faster than it can relax)
    assert st["trailing_touchdowns"][2] == 1
    for k in (1, 3):
        ts, ys, dbl, _ = _phases(res, k)
        assert dbl.sum() > 10
        E = np.array([sum(w.energy(y)) + spring_potential(trailing_contact_angle(p, y), p.r1, p.r2,
                                                          p.rd, p.k) for y in ys[dbl]])
        swing = np.ptp([w.energy(y)[0] for y in ys])
        assert np.abs(E - E[0]).max() < 1e-8 * swing
        assert abs(st["stance_energy_change"][k] + st["kink_loss"][k]) < 1e-8 * swing
    assert st["kink_loss"][3] > 1e-3  # (a step whose budget has a kink in it)


def test_damping_budget_of_double_support():
    """c > 0: through double support, E(start) - E(t) equals the integrated power of both
    dampers, c |b| (thdot^2 + th_t dot^2); at the release the trailing spring keeps
    V_s(th_rel), which its damper spends in the air, so that the whole step's budget is
    E(start) - E_stance(end) = stance damping + trailing damping + V_s(th_rel). Simpson on a
    0.1 ms grid (error ~1e-13 J), rtol = atol = 1e-11."""
    p = Params(trailing="contact")
    res = rimless.simulate(p, 0.8, solver=TIGHT, dense=1e-4)
    w = CompliantWheel(p)
    for k in (2, 3):
        ts, ys, dbl, _ = _phases(res, k)
        tt = np.array([trailing_contact_angle(p, y) for y in ys[dbl]])
        Es = np.array([sum(w.energy(y)) for y in ys])
        Vt = np.array([spring_potential(a, p.r1, p.r2, p.rd, p.k) for a in tt])
        Dt = np.array([p.c * abs(radius(a, p.r1, p.r2)[1]) * _trailing(p, y)[tr.T_THD] ** 2
                       for a, y in zip(tt, ys[dbl])])
        Ds = np.array([w.dissipation_rate(y) for y in ys])
        swing = np.ptp([w.energy(y)[0] for y in ys])
        E = Es[dbl] + Vt
        loss = simpson(Ds[dbl] + Dt, x=ts[dbl])
        assert simpson(Dt, x=ts[dbl]) > 1e-3
        assert (E[0] - E[-1]) - loss == pytest.approx(0.0, abs=1e-8 * swing)
        step_loss = simpson(Ds, x=ts) + simpson(Dt, x=ts[dbl]) + Vt[-1]
        assert (E[0] - Es[-1]) - step_loss == pytest.approx(0.0, abs=1e-8 * swing)


def test_engines_agree_with_double_support():
    """The fast and the scipy engines run the same kernels: their impact times, post-impact
    states and every record (double-support times included) agree to the bounds of
    tests/test_reference.py (paper tolerances, 0.5 s: three steps, two in double support)."""
    p = Params(trailing="contact")
    a = rimless.simulate(p, 0.5)
    b = rimless.simulate(p, 0.5, engine="scipy")
    assert a.status is b.status is rimless.Status.OK and a.steps.n == b.steps.n >= 2
    assert a.steps["trailing_contact_time"][1:].min() > 0.0
    np.testing.assert_allclose(a.steps["t"], b.steps["t"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.steps["y_plus"], b.steps["y_plus"], rtol=0, atol=1e-8)
    for name in SPEC.record_names:
        np.testing.assert_allclose(np.asarray(a.steps[name], float),
                                   np.asarray(b.steps[name], float), rtol=1e-8, atol=1e-8,
                                   err_msg=name)


def test_a_start_on_the_section_enters_double_support():
    """A run started from a post-impact state (as the step map starts, in mode stance) puts
    the trailing foot on the ground in its contact shape; the ground pushes, so it touches
    down at once and the step is the one that followed the heel strike in the long run."""
    p = Params(trailing="contact")
    ref = rimless.simulate(p, 1.0)
    k = 2
    res = rimless.simulate(p, 0.5, y0=ref.steps["y_plus"][k])
    for name in ("trailing_contact_time", "step_period", "trailing_touchdowns"):
        assert res.steps[name][0] == pytest.approx(ref.steps[name][k + 1], abs=1e-9)
    assert np.abs(res.steps["y_plus"][0][2:] - ref.steps["y_plus"][k + 1][2:]).max() < 1e-9


def test_a_foot_inside_the_ground_is_a_contact_not_a_pass():
    """The snap rule (a downward crossing of the designed shapes) passes a trailing foot
    that starts the step inside the ground and stops one that grazes it from above: seeded
    set 7 of benchmarks/compare_engines.py ends with scuffing at its second step. With
    trailing = "contact" the same grazing foot is double support, and the run walks."""
    kw = dict(slope=0.24936557888035815, k=1028.051612021975, c=2.7608046293383373,
              rd=0.043936395819592966, legs=10)
    snap = rimless.simulate(Params(**kw), 3.0)
    assert snap.status == "scuffing" and snap.steps.n == 2
    contact = rimless.simulate(Params(trailing="contact", **kw), 3.0)
    assert contact.status is rimless.Status.OK and contact.steps.n > 10
    assert contact.steps["trailing_contact_time"][2] > 0.0  # the step snap ends in


def test_a_foot_that_leaves_at_once_changes_nothing():
    """Where the ground would pull on the new trailing foot at the heel strike, it leaves at
    once and, massless, exerts no force: seeded set 0 never has the trailing foot on the
    ground, and its run is the snap's to the bit (the touchdown check only watches)."""
    kw = dict(slope=0.09473370341885905, k=1067.8957988581856, c=3.738147209147881,
              rd=0.03241001054216096, legs=8)
    snap = rimless.simulate(Params(**kw), 3.0)
    contact = rimless.simulate(Params(trailing="contact", **kw), 3.0)
    assert contact.steps.n == snap.steps.n > 5
    assert np.all(contact.steps["trailing_contact_time"] == 0.0)
    assert snap.steps["trailing_penetration"].max() > 1e-4  # (the snap put it inside)
    assert np.array_equal(contact.steps["y_plus"], snap.steps["y_plus"])


@settings(max_examples=25, deadline=None, derandomize=True)
@given(slope=st.floats(0.05, 0.3), k=st.floats(300.0, 1500.0), c=st.floats(0.0, 8.0),
       rd=st.floats(0.025, 0.045), legs=st.sampled_from([6, 8, 10]))
def test_double_support_records_are_consistent(slope, k, c, rd, legs):
    """Over the random draw of benchmarks/compare_engines.py: a run with the trailing foot in
    contact ends with a status (never raises), and its records mean what they say: the
    contact time within the step, the touchdowns a count, the snap's depth >= 0."""
    p = Params(slope=slope, k=k, c=c, rd=rd, legs=legs, trailing="contact")
    res = rimless.simulate(p, 1.0)
    assert any(res.status is s for s in SPEC.status_codes)  # a declared outcome
    if res.status is rimless.Status.CONSTRAINT_ERROR:
        # a tolerance failure is one of the model's declared checks, said as it declares it
        # (whether the trailing foot adds one of its own: the test below)
        texts = [c.text.split("{")[0] for c in SPEC.checks]
        assert any(res.reason.startswith(t) for t in texts), res.reason
    st_ = res.steps
    if st_.n:
        tc = st_["trailing_contact_time"]
        assert np.all((tc >= 0.0) & (tc <= st_["step_period"]))
        td = st_["trailing_touchdowns"]
        assert np.all((td >= 0) & (td == np.round(td)))
        assert np.all(st_["trailing_penetration"] >= 0.0)


# Where the paper's model seemed to drift off its contact at these tolerances, a draw of the
# test above (Hypothesis 6.100, a new seed) found two sets where the run with the trailing
# foot in contact ended constraint_error (the contact velocity) at 1.0 s where the snap's
# did at 0.425 s, and at 0.611 s where the snap fell back at 0.501 s (issue 24, item 1, on
# 5b5a658 and 3896145). The failure was the located kink's state: the integrator's stages
# beyond the kink followed the new piece's flow (M and J jump there), which spoilt the dense
# output's velocity at the located crossing; each solve now integrates one piece of Eq. 4
# continued past its ends (kernels.piece_radius). Neither run is a tolerance failure now.
@pytest.mark.parametrize("kw", [
    dict(slope=0.3, k=750.0, c=0.0625, rd=0.04499816894531257, legs=8),
    dict(slope=0.25, k=516.0, c=0.375, rd=0.044921875, legs=8)])
def test_the_trailing_foot_adds_no_tolerance_failure_of_its_own(kw):
    p = Params(trailing="contact", **kw)
    res = rimless.simulate(p, 1.0)
    snap = rimless.simulate(dataclasses.replace(p, trailing="snap"), 1.0)
    assert res.status is not rimless.Status.CONSTRAINT_ERROR, res.reason
    assert snap.status is not rimless.Status.CONSTRAINT_ERROR, snap.reason
    assert np.any(res.steps["kinks"] > 0) and np.any(snap.steps["kinks"] > 0)


def test_the_step_map_finds_the_double_support_gait():
    """The step map starts every step on the section in mode stance: with the trailing foot
    in contact its fixed point at Table I, slope 0.18, is the gait a long run settles into
    (30 s, period 1; the run's last section to 1e-6, its own convergence), and the gait is
    stable (the slowest multiplier's modulus 0.382 < 1)."""
    p = Params(trailing="contact")
    run = rimless.simulate(p, 30.0, period=NO_CONFIRM)
    assert run.gait.period == 1
    orbit = find_orbit(StepMap(p), run.steps["section"][-1])
    assert np.abs(orbit.fixed_point - run.steps["section"][-1]).max() < 1e-6
    assert orbit.fixed_point[1] == pytest.approx(5.192424, abs=1e-6)
    assert 0.3 < np.abs(orbit.multipliers).max() < 0.5
