"""The trailing foot in contact (``Params.trailing = "contact"``): double support.

After a heel strike the old stance foot becomes the trailing foot, on the leg at
phi = th1 + alpha. The paper snaps it to its designed shape (radius rd), which puts it
inside the ground (``trailing = "snap"``). Here it stays on the ground, in the shape it had
at the impact, until the ground stops pushing on it.

The trailing foot is massless (docs/model.md: only the stance foot carries mf) and its
contact is frictionless (it may slide: a massless foot can carry no tangential force that
its ankle torque does not balance; a sticking trailing foot would close a kinematic loop
and need an impulse at both feet at every heel strike, a different model). Its ankle angle
th_t (radius rho = r(th_t), Eq. 4) is then no state of its own: the contact fixes it.

Contact (the lowest point of the foot circle on the ground), with psi = phi - pi/2 - th_t
the foot's angle, so that cos(psi) = sin(phi - th_t):

    G(q, th_t) = z - l cos(phi) - rho(th_t) (1 + sin(phi - th_t)) = 0.

Its partial derivatives (rho' = dr/dth on the current piece, 0 on the clamped ones):

    G_th = rho cos(phi - th_t) - rho' (1 + sin(phi - th_t)),   G_z = 1,
    G_th1 = l sin(phi) - rho cos(phi - th_t),                  G_x = G_th2 = 0,

so th_t(q) is the root of G (Newton from th_d) and d th_t/dt = -(zd + G_th1 th1d) / G_th.
With (q, th_t) as coordinates the ankle torque u_t = k (rho - rd) + c rho' d th_t/dt
(Eq. 14, the stance law) acts on th_t alone, and the foot has no inertia, so its row of the
equations of motion is the torque balance 0 = u_t + lam_t G_th: the trailing foot's normal
ground force is

    lam_t = -u_t / G_th,

and on the hub it acts as the generalized force Q = lam_t grad_q G = lam_t (0, 1, G_th1, 0).
Its power Q . qd = u_t d th_t/dt = -dV_s(th_t)/dt - c |rho'| (d th_t/dt)^2, so the wheel's
energy T + V_g + V_s(stance) + V_s(th_t) is conserved with c = 0 and the trailing damper
dissipates c |rho'| (d th_t/dt)^2 >= 0 otherwise.

The trailing foot is released where lam_t falls through 0 (event ``trailing_release``):
there u_t = 0, the torque-free state of a massless foot in the air, so its shape is
continuous. In the air it relaxes (``air_height``); where it touches the ground again
(event ``trailing_touchdown``) it is in double support again, without an impact (it has
no mass) and with lam_t > 0 (it came down faster than the contact lets it: the damper
pushes). A heel strike in double support releases the old trailing foot (it becomes the
leg th1 + 2 alpha) with its spring energy V_s(th_t), as the literal impact discards the
stance foot's (docs/model.md); the new trailing foot, the old stance foot, starts on the
ground in its shape at the impact, in double support if lam_t > 0 there.
"""

from __future__ import annotations

import math

# The radius law and the parameter layout, which kernels.py (the importer of this module)
# takes from there too.
import rimless.models.compliant.layout as _k
from rimless.hybrid.jit import kernel

# trailing_state's outputs: th_t, rho, rho', G_th, G_th1, d th_t/dt, u_t, lam_t
T_TH, T_RHO, T_DRHO, T_GTH, T_GTH1, T_THD, T_U, T_LAM = range(8)
N_T = 8


@kernel
def contact_angle(z, th1, P):
    """The trailing foot's ankle angle th_t with G(q, th_t) = 0 (module docstring):
    Newton from th_d, at most 40 iterations; NaN if it does not converge."""
    phi = th1 + P[_k.P_ALPHA]
    ha = z - P[5] * math.cos(phi)
    th = P[_k.P_THD]
    for _ in range(40):
        rho, drho = _k._radius(th, P[_k.P_R1], P[_k.P_R2])
        s, c = math.sin(phi - th), math.cos(phi - th)
        g = ha - rho * (1.0 + s)
        gth = rho * c - drho * (1.0 + s)
        if gth == 0.0:
            return math.nan
        step = g / gth
        th -= step
        if abs(step) <= 1e-15 * (1.0 + abs(th)):
            return th
    return math.nan


@kernel
def trailing_state(y, P, out):
    """The trailing foot in contact at state y: out[T_*] = th_t, rho, rho', G_th, G_th1,
    d th_t/dt, u_t, lam_t (module docstring). Returns False where th_t was not found."""
    th = contact_angle(y[1], y[2], P)
    phi = y[2] + P[_k.P_ALPHA]
    rho, drho = _k._radius(th, P[_k.P_R1], P[_k.P_R2])
    s, c = math.sin(phi - th), math.cos(phi - th)
    gth = rho * c - drho * (1.0 + s)
    gth1 = P[5] * math.sin(phi) - rho * c
    thd = -(y[5] + gth1 * y[6]) / gth
    u = P[_k.P_K] * (rho - P[_k.P_RD]) + P[_k.P_C] * drho * thd
    out[T_TH], out[T_RHO], out[T_DRHO], out[T_GTH] = th, rho, drho, gth
    out[T_GTH1], out[T_THD], out[T_U], out[T_LAM] = gth1, thd, u, -u / gth
    return th == th


# The released foot. In the air the massless foot carries no torque, u_t = 0: on the linear
# piece rho - rd = b (th_t - th_d), so k (th_t - th_d) + c d th_t/dt = 0 and it relaxes to
# its designed shape, th_t = th_d + (th_rel - th_d) exp(-(k/c) tau), tau the time since the
# release (c/k = 10 ms at Table I). The engine's events see the state, not the time: tau is
# measured on the state's own clock th1 (increasing in a step: th1dot > 0, else fell_back)
# by the trapezoidal rule tau = 2 (th1 - th1_rel) / (th1d_rel + th1d), exact for a constant
# th1dd; at Table I its error is < 0.2 % of the foot's height (tests/test_trailing.py,
# docs/model.md, "The trailing foot").
# The anchor lives in the work array W (W[:N_T] is trailing_state's scratch):
W_TH1, W_W1, W_THREL, W_GRES = N_T, N_T + 1, N_T + 2, N_T + 3
N_W = N_T + 4


@kernel(inline=True)
def lowest_point(y, P, th):
    """Height [m] of the trailing foot's lowest point at ankle angle th: G(q, th)."""
    phi = y[2] + P[_k.P_ALPHA]
    rho = _k._radius(th, P[_k.P_R1], P[_k.P_R2])[0]
    return y[1] - P[5] * math.cos(phi) - rho * (1.0 + math.sin(phi - th))


@kernel
def air_height(y, P, W):
    """Height [m] of the released trailing foot's lowest point in its relaxed shape (above),
    th_t = th_rel + (th_rel - th_d) expm1(-(k/c) tau) (= th_rel at the anchor, to the bit),
    less the contact's rounding residual at the anchor W[W_GRES]. With c = 0 the foot takes
    its designed shape at once; with k = 0 it keeps its shape."""
    th_d, k, c = P[_k.P_THD], P[_k.P_K], P[_k.P_C]
    if c == 0.0:
        th = th_d
    elif k == 0.0:
        th = W[W_THREL]
    else:
        den = W[W_W1] + y[6]
        tau = 2.0 * (y[2] - W[W_TH1]) / den if den > 0.0 else math.inf
        th = W[W_THREL] + (W[W_THREL] - th_d) * math.expm1(-(k / c) * tau)
    return lowest_point(y, P, th) - W[W_GRES]


@kernel
def release_at(y, P, W, th):
    """Anchor the released foot at state y in the shape th where it is in the air already
    (the old stance foot after a heel strike in flight): its height is its lowest point's
    own (no contact residual)."""
    W[W_TH1], W[W_W1] = y[2], y[6]
    W[W_THREL], W[W_GRES] = th, 0.0


@kernel
def release(y, P, W):
    """Anchor the released foot at state y: its shape the contact's, its clock th1. A foot
    that cannot reach the ground in any shape (a start with the hub lifted) is in the air
    in its designed shape."""
    W[W_TH1], W[W_W1] = y[2], y[6]
    th = contact_angle(y[1], y[2], P)
    if th == th:
        W[W_THREL], W[W_GRES] = th, lowest_point(y, P, th)
    else:
        W[W_THREL], W[W_GRES] = P[_k.P_THD], 0.0
