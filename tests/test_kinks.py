"""The kinks of the radius law (Eq. 4) in every mode: the ankle held at a kink (mode kink,
the complementarity of docs/model.md, "Kinks"), and kinks crossed in flight and slide.

The parameter sets were found by seeded random draws (benchmarks-style, in this session):
each is the first of its draw with the behaviour the test needs (an ankle held at the kink
at pi; kinks crossed in flight; kinks crossed while sliding)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

import rimless
from rimless import Params
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.models.compliant.layout import radius

NO_CONFIRM = PeriodOptions(confirm=False)
# rd near r2: the designed ankle angle is near the kink at pi, and the stance ankle is held
# there for most of each step (c = 0: no damper, so every loss is a kink's or the impact's)
HELD = dict(slope=0.3158591449292248, rd=0.0012752699935600076, k=260.0999965801871, c=0.0,
            legs=6)
# flight contact, kinks crossed in the air (c = 0)
FLIGHT = dict(contact="flight", rd=0.0023581984392818806, legs=6, slope=0.23809027859269194,
              k=247.3233397513506, c=0.0)
# flight contact with friction mu = 0.3: kinks crossed while sliding and in flight
SLIDE = dict(contact="flight", mu=0.3, rd=0.04999654297354556, legs=6,
             slope=0.2877810848030385, k=620.230449915849, c=5.0)


def _budget(res):
    """E(y-) - E(start) + the recorded losses, per step [J] (docs/model.md, "Energy budget
    per mode"): 0 up to integration error when every loss is recorded."""
    s = res.steps
    return (s["stance_energy_change"] + s["kink_loss"] + s["damping_loss"]
            + s["touchdown_loss"] + s["friction_work"])


def _gap(p, y):
    """The stance foot's lowest point above the ground at states y (rows) [m], its shape r(th)
    from Eq. 4 directly (not the engine's kernels)."""
    th = y[:, 2] - y[:, 3] - 0.5 * math.pi
    r = np.array([radius(t, p.r1, p.r2)[0] for t in th])
    return y[:, 1] - p.l * np.cos(y[:, 2]) - r * np.cos(y[:, 3]) - r


def test_the_ankle_is_held_at_the_kink_and_released_with_the_energy_balanced():
    """c = 0: within each step E(y-) - E(start) = -kink_loss across the holds and releases
    (the hold's torque does no work: the ankle does not move). The ankle reaches the clamp at
    pi hard (kink losses up to 2.8 J of E_ref = (m + mf) g l = 5.5 J), so at the paper's
    rtol = 1e-6 the located crossing's interpolated velocity leaves 1.9e-5 J (3.4e-6 E_ref,
    measured) in the budget: held to 1e-5 E_ref (the energy check's own 1e-4 E_ref is 10 times
    that). At rtol = atol = 1e-10 it must vanish with the integration error: 1e-9 E_ref."""
    p = Params(**HELD)
    eref = (p.m + p.m / 8) * p.g * p.l
    res = rimless.simulate(p, 2.0, period=NO_CONFIRM)
    assert res.status is rimless.Status.OK, res.reason
    s = res.steps
    held = s["kink_hold_time"]
    # steps with a hold that ends before the heel strike: held, then released
    assert np.any((held > 0.01) & (held < s["step_period"] - 0.01))
    assert np.all(s["kink_loss"] >= 0.0)
    assert np.abs(_budget(res)).max() < 1e-5 * eref
    tight = rimless.simulate(p, 2.0, period=NO_CONFIRM,
                             solver=SolverOptions(rtol=1e-10, atol=1e-10))
    assert tight.status is rimless.Status.OK
    assert np.abs(_budget(tight)).max() < 1e-9 * eref


def test_the_held_motion_is_the_same_on_both_pieces():
    """A second formulation of the hold: written with the terms of the piece below the kink
    (b = b) or above it (b = 0) the held accelerations and the ground force are the same
    (the radius as a fifth coordinate: rdot = b thdot = 0 when held), only the kink torque
    differs (sig_b - sig_0 = b nu). Checked at held states of the run above; 1e-9 relative
    (a 7x7 solve's rounding times the system's condition, about 1e4)."""
    from rimless.models.compliant import kernels as K
    p = Params(**HELD)
    res = rimless.simulate(p, 0.6, period=NO_CONFIRM, dense=1e-3)
    P = p.vector()
    y = res.trajectory.y
    th = y[:, 2] - y[:, 3] - 0.5 * math.pi
    # (at rest at the kink: the located crossings are at pi too, moving)
    held = (np.abs(th - math.pi) < 1e-9) & (np.abs(y[:, 6] - y[:, 7]) < 1e-9)
    assert held.sum() > 20
    for yy in y[held][::5]:
        out = []
        for b in (p.b, 0.0):
            M, h, J, Jdq, KK, x = (np.zeros((4, 4)), np.zeros(4), np.zeros((2, 4)), np.zeros(2),
                                   np.zeros((7, 7)), np.zeros(7))
            assert K.kink_solve(np.ascontiguousarray(yy), P, math.pi, b, M, h, J, Jdq, KK, x)
            out.append(x.copy())
        scale = np.abs(out[0][:6]).max()
        assert np.abs(out[0][:6] - out[1][:6]).max() < 1e-9 * scale


def test_both_engines_agree_across_holds():
    """The compiled engine and the scipy reference: the same statuses, step counts, holds
    and sections, at rtol = atol = 1e-10 (the two locate events on different interpolants:
    1e-6 on the sections leaves room for that)."""
    p = Params(**HELD)
    opts = SolverOptions(rtol=1e-10, atol=1e-10)
    a = rimless.simulate(p, 1.0, period=NO_CONFIRM, solver=opts)
    b = rimless.simulate(p, 1.0, period=NO_CONFIRM, solver=opts, engine="scipy")
    assert a.status is b.status and a.steps.n == b.steps.n
    assert np.abs(a.steps["section"] - b.steps["section"]).max() < 1e-6
    assert np.abs(a.steps["kink_hold_time"] - b.steps["kink_hold_time"]).max() < 1e-6


def test_kinks_in_flight_keep_the_energy_budget():
    """c = 0, mu = inf, flight contact with a kink (pi) crossed in the air in the second step:
    the run walks and the budget closes. Before kinks were mapped in flight (M jumped under
    an unchanged velocity there) this run ended impact_pulls at that step's touchdown.
    Tolerance as for the hold at the paper's rtol (1e-5 E_ref; measured 1e-8 E_ref)."""
    p = Params(**FLIGHT)
    eref = (p.m + p.m / 8) * p.g * p.l
    res = rimless.simulate(p, 0.5, period=NO_CONFIRM)
    assert res.status is rimless.Status.OK, res.reason
    s = res.steps
    assert np.abs(_budget(res)).max() < 1e-5 * eref
    assert s["kinks"].sum() > 0 and s["flight_time"].sum() > 0


def test_kinks_while_sliding_keep_the_foot_on_the_ground():
    """mu = 0.3: kinks crossed while the foot slides (and in flight). The stance foot's
    height, measured from the dense output with Eq. 4 directly, never below the ground by
    more than the engine's gap tolerance (1e-5 l); the run is not a tolerance failure; the
    budget closes to energy_tol's 1e-4 E_ref (c = 5: the damper's and friction's trapezoidal
    integrals leave 2.5e-5 E_ref, measured). Before kinks were mapped in slide the normal
    row's jump left the foot moving into the ground: 5.9e-3 E_ref appeared unrecorded in
    the first step and the run ended constraint_error."""
    p = Params(**SLIDE)
    eref = (p.m + p.m / 8) * p.g * p.l
    res = rimless.simulate(p, 0.5, period=NO_CONFIRM, dense=2e-4)
    s = res.steps
    assert res.status is not rimless.Status.CONSTRAINT_ERROR, res.reason
    assert np.abs(_budget(res)).max() < 1e-4 * eref
    assert _gap(p, res.trajectory.y).min() > -1e-5 * p.l
    assert s["kinks"].sum() > 0 and s["slip_distance"].sum() > 0


def test_the_exact_jacobian_agrees_across_a_hold():
    """The step map through a kink crossing that stops the ankle, its hold and its release:
    the variational Jacobian (the tangent engine: the flow's differences inside the modes,
    the saltation matrices at the kink map and the release) against fourth-order
    differences of the map integrated to 1e-13, averaged over five steps as on the kink
    orbit of tests/test_tangent.py (whose noise figures apply: 1e-7 of the largest entry is
    that test's bound for the matrix)."""
    from rimless.analysis import StepMap
    from rimless.analysis.stepmap import ANALYSIS_SOLVER
    p = Params(**HELD)
    run = rimless.simulate(p, 2.0, period=NO_CONFIRM)
    s = run.steps["section"][-1]
    m = StepMap(p, "compliant")
    rec = m.iterate(s).records
    assert 0.0 < rec["kink_hold_time"][0] < rec["step_period"][0]
    _, D = m.variational(s)
    tighter = dataclasses.replace(ANALYSIS_SOLVER, rtol=1e-13, atol=1e-13)
    fd = StepMap(p, "compliant", tighter, "differences")
    Dfd = np.mean([fd.jacobian(s, 1, h=x, order=4)
                   for x in (0.8e-3, 0.9e-3, 1e-3, 1.1e-3, 1.2e-3)], axis=0)
    assert np.max(np.abs(D - Dfd)) < 1e-7 * np.max(np.abs(D))
