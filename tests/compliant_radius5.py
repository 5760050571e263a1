"""A TEST ORACLE: the stance of the compliant wheel with the foot radius as a fifth
coordinate, held to the radius law (Eq. 4) by a stiff penalty instead of the engine's
piecewise reduction, its kink maps and its hold at a kink.

Q = (x, z, th1, th2, r). The kinetic energy T5 = 1/2 Qd^T M5 Qd with
M5 = [[M0, w], [w^T, mu]] (M0 = the generated M at b = 0, (w, mu) = ``radius_inertia``:
the one source the two share, tested on its own against M(b) = E_b^T M5 E_b); the Coriolis
and gravity terms h5 from M5 and the generated potential by central differences (not the
generated h); the rolling contact J5 Qd = 0 (bilateral, as the paper's) from the generated
J(b) = J5[:, :4] + b J5[:, 4] S^T; the ankle torque u = k (r - rd) + c rdot on
S = (0, 0, 1, -1, 0); and the penalty force -(kr g + cr gdot) grad g on the radius law's
residual g = r - R(th), grad g = (-R'(th) S, 1): a bead held to a bent wire by a stiff
spring. At a corner of the wire that the applied forces press the bead into (the event
model's hold) the bead stays within O(1/kr) of the corner and leaves it where the forces
let it; the event model's complementarity is the limit kr -> inf. Used only by
tests/test_kinks.py; no engine imports it.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from rimless.models.compliant import _generated as gen
from rimless.models.compliant.layout import radius
from rimless.models.compliant.params import Params

_S = np.array([0.0, 0.0, 1.0, -1.0])
_H = 1e-6  # central-difference step of M5 and V [m, rad]: truncation ~1e-12, rounding ~1e-10


def mass5(Q: np.ndarray, P: np.ndarray) -> np.ndarray:
    M = np.zeros((4, 4))
    gen.mass_matrix(Q[:4], Q[4], 0.0, P, M)
    wm = np.zeros(5)
    gen.radius_inertia(Q[:4], Q[4], P, wm)
    M5 = np.zeros((5, 5))
    M5[:4, :4] = M
    M5[:4, 4] = M5[4, :4] = wm[:4]
    M5[4, 4] = wm[4]
    return M5


def jac5(Q: np.ndarray, P: np.ndarray) -> np.ndarray:
    J0, J1 = np.zeros((2, 4)), np.zeros((2, 4))
    gen.contact_jacobian(Q[:4], Q[4], 0.0, P, J0)
    gen.contact_jacobian(Q[:4], Q[4], 1.0, P, J1)
    return np.hstack([J0, (J1 - J0)[:, 2:3]])


def rhs(t: float, Y: np.ndarray, p: Params, P: np.ndarray, kr: float, cr: float) -> np.ndarray:
    Q, Qd = Y[:5], Y[5:]
    M5 = mass5(Q, P)
    # h5_i = sum_jk (dM_ij/dQ_k - 1/2 dM_jk/dQ_i) Qd_j Qd_k + dV/dQ_i
    dM = np.zeros((5, 5, 5))
    dV = np.zeros(5)
    for k in range(5):
        e = np.zeros(5)
        e[k] = _H
        dM[:, :, k] = (mass5(Q + e, P) - mass5(Q - e, P)) / (2 * _H)
        dV[k] = (gen.potential(Q + e, Q[4] + e[4], P) - gen.potential(Q - e, Q[4] - e[4], P)) \
            / (2 * _H)
    h5 = np.einsum("ijk,j,k->i", dM, Qd, Qd) - 0.5 * np.einsum("jki,j,k->i", dM, Qd, Qd) + dV
    th = Q[2] - Q[3] - 0.5 * math.pi
    thd = Qd[2] - Qd[3]
    R, Rp = radius(th, p.r1, p.r2)
    u = p.k * (Q[4] - p.rd) + p.c * Qd[4]
    g, gd = Q[4] - R, Qd[4] - Rp * thd
    fp = -(kr * g + cr * gd)
    F = np.zeros(5)
    F[:4] = _S * (u - fp * Rp)
    F[4] = fp
    J5 = jac5(Q, P)
    Jd = (jac5(Q + _H * Qd, P) - jac5(Q - _H * Qd, P)) / (2 * _H)
    K = np.zeros((7, 7))
    K[:5, :5] = M5
    K[:5, 5:] = -J5.T
    K[5:, :5] = J5
    sol = np.linalg.solve(K, np.concatenate([F - h5, -Jd @ Qd]))
    return np.concatenate([Qd, sol[:5]])


def held_run(p: Params, y0: np.ndarray, t_span: float, kr: float, t_eval: np.ndarray):
    """From an event-model state y0 (8 numbers, the radius at R(th), its rate R' thdot)
    integrate the 5-coordinate penalty model for t_span [s]; states (len(t_eval) x 10) at
    t_eval (relative to the start). Critical damping of the radius mode,
    cr = 2 sqrt(kr mu), so that the penalty's own oscillation dies within a few
    sqrt(mu / kr)."""
    P = p.vector()[:8]
    th = y0[2] - y0[3] - 0.5 * math.pi
    R, Rp = radius(th, p.r1, p.r2)
    Y0 = np.concatenate([y0[:4], [R], y0[4:], [Rp * (y0[6] - y0[7])]])
    mu = mass5(Y0[:5], P)[4, 4]
    cr = 2.0 * math.sqrt(kr * mu)
    sol = solve_ivp(rhs, (0.0, t_span), Y0, method="Radau", rtol=1e-9, atol=1e-11,
                    args=(p, P, kr, cr), t_eval=t_eval)
    assert sol.success, sol.message
    return sol.y.T
