"""Closed-form limits reached through the simulator: the rigid arc foot and the classic
rimless wheel (its point-foot limit).

Rigid arc foot (ankle locked at th_d, radius R = rd). The foot centres sit at distance
d = sqrt(l^2 + R^2 - 2 l R sin th_d) from the hub on a regular N-gon. Every step starts
and ends in the same symmetric double support, so th1+ = delta - alpha/2 and
th1- = delta + alpha/2 with delta = atan2(R cos th_d, l - R sin th_d). From one double
support to the next the hub moves by the arc rolled, R alpha, plus the chord between
neighbouring centres, 2 d sin(alpha/2) (both centres at height R, the chord is level):
    step length = 2 d sin(alpha/2) + R alpha.
Impact: the impulse acts at the new contact point C', so angular momentum about C' is
conserved. Before, the body rolls about the old contact C with rate w-; after, about C'
with w+. For point masses m_i at P_i plus rotational inertia I (wheel + foot):
    w+/w- = (sum m_i (P_i - C').(P_i - C) + I) / (sum m_i |P_i - C'|^2 + I).
With the literal impact (M at q-) the foot mass sits on the old foot; with ``post`` it sits
on the new foot (``rigid`` or ``old`` coincide when the ankle is locked).

Point-foot limit (R -> 0, mf -> 0, Iw = m rg^2): w+/w- = eta = (cos a + rg^2/l^2)/(1 +
rg^2/l^2); over a stance from th1 = -a/2 to a/2 energy gives
w-^2 = w+^2 + K, K = 4 g l sin(phi) sin(a/2) / (l^2 + rg^2), so the stride map is
w_{k+1}^2 = eta^2 (w_k^2 + K) with fixed point w*^2 = eta^2 K / (1 - eta^2).
"""

import math

import numpy as np
import pytest

import rimless
from rimless import Params, SolverOptions


def _points(p, y, th1):
    """Hub, foot-mass position, contact point of the locked foot on leg ``th1``."""
    x, z = y[0], y[1]
    ankle = np.array([x - p.l * math.sin(th1), z - p.l * math.cos(th1)])
    th2 = th1 - math.pi / 2 - p.th_d
    centre = ankle - p.rd * np.array([math.sin(th2), math.cos(th2)])
    foot = ankle + p.foot_position * (centre - ankle)
    return np.array([x, z]), foot, centre - np.array([0.0, p.rd])


def _arc_ratio(p, y_minus):
    th1 = y_minus[2]
    H, F_old, C_old = _points(p, y_minus, th1)
    _, F_new, C_new = _points(p, y_minus, th1 - p.alpha)
    F = F_old if p.impact_mass == "pre" else F_new
    inertia = p.wheel_inertia + p.foot_inertia
    num = p.m * (H - C_new) @ (H - C_old) + p.mf * (F - C_new) @ (F - C_old) + inertia
    den = p.m * (H - C_new) @ (H - C_new) + p.mf * (F - C_new) @ (F - C_new) + inertia
    return num / den


@pytest.mark.parametrize("engine", ["fast", "scipy"])
@pytest.mark.parametrize("impact_mass,impact_velocity", [("pre", "old"), ("post", "rigid")])
@pytest.mark.parametrize("rd,slope", [(0.045, 0.18), (0.025, 0.1)])
def test_rigid_arc_foot(impact_mass, impact_velocity, rd, slope, engine):
    p = Params(ankle="locked", rd=rd, slope=slope, impact_mass=impact_mass,
               impact_velocity=impact_velocity, wheel_inertia=0.002, foot_position=0.7)
    res = rimless.simulate(p, t_end=3.0, solver=SolverOptions(rtol=1e-10, atol=1e-10),
                           engine=engine)
    s = res.steps
    assert res.ok and s.n >= 8
    R, a = p.rd, p.alpha
    d = math.sqrt(p.l ** 2 + R ** 2 - 2 * p.l * R * math.sin(p.th_d))
    delta = math.atan2(R * math.cos(p.th_d), p.l - R * math.sin(p.th_d))
    np.testing.assert_allclose(s.step_length[1:], 2 * d * math.sin(a / 2) + R * a, rtol=1e-9)
    np.testing.assert_allclose(s.y_minus[:, 2], delta + a / 2, atol=1e-10)
    np.testing.assert_allclose(s.y_plus[:, 2], delta - a / 2, atol=1e-10)
    ratios = s.y_plus[:, 6] / s.y_minus[:, 6]
    expected = np.array([_arc_ratio(p, ym) for ym in s.y_minus])
    np.testing.assert_allclose(ratios, expected, rtol=1e-9)
    # r is constant: t2 is a step boundary (the ankle rate, 0 up to rounding, locates no
    # extremum; its sign changes once picked t2 by rounding)
    assert s.t2_boundary.all()
    # The two impact readings differ measurably, so the check tells them apart.
    other = p.replace(impact_mass="post" if impact_mass == "pre" else "pre")
    assert abs(_arc_ratio(other, s.y_minus[-1]) - expected[-1]) > 1e-3


@pytest.mark.parametrize("engine", ["fast", "scipy"])
def test_point_foot_limit_is_the_classic_rimless_wheel(engine):
    l, m, rg2 = 0.25, 2.0, 0.2 * 0.25 ** 2
    phi = 0.18
    p = Params(ankle="locked", slope=phi, r1=1e-6, r2=1e-8, rd=5e-7, foot_mass=0.0,
               wheel_inertia=m * rg2, l=l, m=m)
    res = rimless.simulate(p, t_end=8.0, solver=SolverOptions(rtol=1e-11, atol=1e-11),
                           engine=engine)
    s = res.steps
    assert res.ok and s.n > 20
    a = p.alpha
    eta = (math.cos(a) + rg2 / l ** 2) / (1 + rg2 / l ** 2)
    K = 4 * p.g * l * math.sin(phi) * math.sin(a / 2) / (l ** 2 + rg2)
    # The foot radius 5e-7 m shifts everything by O(R/l) = 2e-6.
    np.testing.assert_allclose(s.y_plus[:, 6] / s.y_minus[:, 6], eta, rtol=1e-5)
    w = s.th1dot_plus
    np.testing.assert_allclose(w[1:] ** 2, eta ** 2 * (w[:-1] ** 2 + K), rtol=1e-5)
    w_star = math.sqrt(eta ** 2 * K / (1 - eta ** 2))
    assert w[-1] == pytest.approx(w_star, rel=1e-5)
    assert abs(w[0] - w_star) > 0.1  # it started away from the fixed point
