"""The impact map: impulse KKT against the closed form of Eq. 19."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from rimless import Params
from rimless.models.compliant.kernels import radius
from rimless.models.compliant.oracle import CompliantWheel


@st.composite
def pre_impact(draw):
    p = Params(impact_mass=draw(st.sampled_from(["pre", "post"])),
               impact_velocity=draw(st.sampled_from(["old", "rigid"])),
               foot_position=draw(st.floats(0.2, 1.0)), wheel_inertia=draw(st.floats(0, 0.02)),
               slope=draw(st.floats(-0.2, 0.4)))
    th1 = draw(st.floats(0.3, 0.7))
    th = draw(st.floats(0.05, 1.0))
    th2 = th1 - th - math.pi / 2
    r, _ = radius(th, p.r1, p.r2)
    z = p.l * math.cos(th1) + r * math.cos(th2) + r
    qd = [draw(st.floats(-3, 3)) for _ in range(2)] + [draw(st.floats(0.5, 8)),
                                                        draw(st.floats(-5, 12))]
    return CompliantWheel(p), np.array([0.1, z, th1, th2, *qd])


@settings(max_examples=200, deadline=None)
@given(pre_impact())
def test_impulse_kkt_equals_eq19(case):
    """qd+ = (I - M^-1 J_I^T X_I^-1 J_I) qd_in, X_I = J_I M^-1 J_I^T (Eq. 19)."""
    model, y = case
    M, J_I, q_new = model.impact_matrices(y)
    qd_in = model.impact_velocity_in(y)
    Minv = np.linalg.inv(M)
    X = J_I @ Minv @ J_I.T
    closed = (np.eye(4) - Minv @ J_I.T @ np.linalg.inv(X) @ J_I) @ qd_in
    yp = model.reset(y)
    np.testing.assert_allclose(yp[4:], closed, rtol=1e-9, atol=1e-9 * np.abs(qd_in).max())
    np.testing.assert_array_equal(yp[:4], q_new)
    assert np.abs(J_I @ yp[4:]).max() < 1e-12 * (1 + np.abs(qd_in).max())
    # A plastic impact never creates kinetic energy (measured with the impact's M).
    assert model.impact_loss(y, yp) >= -1e-12
