"""The compliant-foot rimless wheel's physics, written once (the engine contract).

Every function here is compiled by numba (``rimless.hybrid.jit.kernel``) and called by the
generic engine (``rimless.hybrid._loop``) as ``M.<name>``; the plain-Python helpers
``radius`` (``layout.py``), ``spring_potential`` and ``foot_height`` are shared with the
numpy test oracle (``tests/compliant_oracle.py``, outside the package). The stance terms
are the generated functions of ``_generated`` (one source of truth), with the parameters as
runtime inputs, so nothing recompiles when a parameter changes.

State y = [x, z, th1, th2, xdot, zdot, th1dot, th2dot] in the slope frame (x downhill, z up)
(``SPEC.state_names``; the code below writes the rates xd, zd, th1d, th2d for short).
Modes (fixed indices, ``SPEC.modes``): 0 stance (single support, sticking), 1 flight,
2 slide (single support, sliding), 3 double (double support with the trailing foot), 4 kink
(stance with the ankle held at a kink of the radius law: ``kink_flow``, ``kink_torque``). The
contact modes (flight, slide, touchdown; ``contact = "flight"``, finite ``mu``) are the
functions ``flight_flow``, ``slide_flow``, ``lift_off``, ``touchdown``, ``start_slide``,
``end_slide`` and ``contact_mode``; their equations are in ``docs/model.md``.
Mode 3 (double) is the trailing foot in contact (``trailing.py``; only with
``Params.trailing = "contact"``), and with the flight contact modes 4 (double_flight) and
5 (double_slide): flight and slide with the trailing foot's force.
Runtime parameters ``p``: layout ``P_*`` (``Params.vector``; declared in ``model.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from rimless.hybrid.jit import kernel
from rimless.models.compliant import _generated as _gen
from rimless.models.compliant import trailing as _tr

# the radius law, which trailing.py shares (the parameter layout P_* is _contract's)
from rimless.models.compliant.layout import _radius
from rimless.models.compliant.layout import radius as radius  # (re-exported: kernels.radius)

_HALF_PI = 0.5 * math.pi
# Constant arguments of the called (not inlined) kernels: numba compiles a called kernel
# once per signature, and a literal 0 or True is a signature of its own (Literal[int](0)),
# so each would compile another copy; these globals type as plain int64 and bool.
_ROW0 = np.int64(0)
_TRUE, _FALSE = np.bool_(True), np.bool_(False)

# ---- the runtime parameter vector (Params.vector): its slots P_* are declared in model.py
# (SPEC.parameters) and generated into _contract (0..7 are the generated functions' vector,
# _generated.PARAM_NAMES)

# ---- modes (SPEC.modes) ------------------------------------------------------------------
MODE_STANCE, MODE_FLIGHT, MODE_SLIDE, MODE_DOUBLE = 0, 1, 2, 3
# the trailing foot on the ground with the stance foot in the air or sliding (contact =
# "flight" with trailing = "contact"): the base mode + MODE_DOUBLE (``base_mode``)
MODE_DOUBLE_FLIGHT, MODE_DOUBLE_SLIDE = 4, 5
# stance with the ankle held at a kink of Eq. 4 (``kink_flow``; docs/model.md, "Kinks"):
# single support only (a touchdown of the trailing foot lets the ankle go first)
MODE_KINK = 6
# The free (flight) and sliding dynamics end with status ``singular`` where the reduced
# angle block of M loses all but this fraction of its diagonal's product (det / (S00 S11),
# 1 for orthogonal columns): the ankle's accelerations then grow as 1/det and the run would
# stall or go non-finite; 1e-6 leaves 3 decades before the integrator's own failure.
SINGULAR_TOL = 1e-6

N_STATE = 8
N_AUX = 2  # the ground force (tangential, normal) [N]

# ---- events and records: declared in model.py (SPEC.events, SPEC.records); their
# positions EV_<EVENT> and R_<RECORD> are the generated _contract's
from rimless.models.compliant._contract import *  # noqa: E402

# ---- per-step accumulators: their slots A_* are declared in model.py (SPEC.accumulators,
# which says what each holds) and generated into _contract

# ---- the contact state of a run (work[W_CONTACT]): a pending failure (its event, 0 for
# none, and th1 where it arose), the sliding direction s = sign(v_slip) of the slide mode
C_PULL, C_PULL_TH1, C_SIGN = 0, 1, 2
# ... and, set from the mode by every map that starts (restart, reset, step_begin), whether
# the trailing foot is on the ground (1.0) while the map decides the stance foot's mode: the
# sticking and sliding forces then include its force, and ``enter`` returns the mode with it
C_TRAIL = 3
# and the piece of Eq. 4 a solve integrates (``piece_radius``; 0: the piece of th)
C_PIECE = 4
# ---- the work arrays (make_work's tuple, in this order; numba folds these global indices
# as it folds literals, so work[W_CONTACT] costs what work[9] did): the stance terms M, h,
# J, Jdq; the impulse KKT system K and its solution x; a second mass matrix Mo; the radius
# inertia wm; tmp4; the contact state (C_*: the only entries that live across calls, one
# run's); a flow row; two 4-vectors and a force pair (contact modes); the trailing foot's
# scratch and anchor (trailing.py); the trig cache (``trig``, ``velocity_scale``)
(W_M, W_H, W_J, W_JDQ, W_KKT, W_KKT_X, W_MO, W_WM, W_TMP4, W_CONTACT, W_ROW, W_V4A, W_V4B,
 W_FORCE, W_TRAILING, W_TRIG) = range(16)
WORK_TRAILING, WORK_TRIG = W_TRAILING, W_TRIG  # (the names tests and trailing.py read)


# ---- plain functions, shared with the numpy oracle ---------------------------------------
def spring_potential(th: float, r1: float, r2: float, rd: float, k: float) -> float:
    """V_s [J]: k (r - rd)^2 / (2|b|) on the linear piece, continued linearly (constant
    torque k (r_clamp - rd)) on the clamped pieces, so that -dV_s/dth is the spring torque
    and V_s is continuous at the kinks."""
    b = (r2 - r1) / math.pi
    kb = k / (2.0 * abs(b))
    if th <= 0.0:
        return kb * (r1 - rd) ** 2 - k * (r1 - rd) * th
    if th > math.pi:
        return kb * (r2 - rd) ** 2 - k * (r2 - rd) * (th - math.pi)
    return kb * (r1 + b * th - rd) ** 2


def foot_height(z: float, th_leg: float, l: float, rd: float, th_d: float) -> float:
    """Height of the lowest point of a foot in its designed shape on the leg at th_leg [m].

    Centre = ankle - rd (sin th2d, cos th2d) with th2d = th_leg - pi/2 - th_d, so the lowest
    point is z - l cos(th_leg) - rd sin(th_leg - th_d) - rd.
    """
    return z - l * math.cos(th_leg) - rd * math.sin(th_leg - th_d) - rd


# ---- compiled terms ----------------------------------------------------------------------
# A plain generated function computes cos/sin and calls its ``_trig`` variant, a plain
# function too: registered, the call compiles to the variant inlined (the same code as one
# body, no call in the hot path).
for _f in (_gen.stance_terms_trig, _gen.contact_jacobian_trig, _gen.potential_gradient_trig):
    register_jitable(inline="always")(_f)
# the stance flow inlines the trig variant; the other modes (flight, slide, double) call
# stance_terms, one compiled copy (each inlined copy is typed and lowered again: about 2 s
# of a cold compile)
stance_terms = kernel(_gen.stance_terms)
_stance_terms_trig = kernel(_gen.stance_terms_trig, inline=True)
mass_matrix = kernel(_gen.mass_matrix)
contact_jacobian = kernel(_gen.contact_jacobian)
# where the engine notes every accepted point (note_constraint), from the trig cache
_contact_jacobian_trig = kernel(_gen.contact_jacobian_trig, inline=True)
potential = kernel(_gen.potential)
potential_gradient = kernel(_gen.potential_gradient)
_potential_gradient_trig = kernel(_gen.potential_gradient_trig)
radius_inertia = kernel(_gen.radius_inertia)
_spring_potential = kernel(spring_potential)
_foot_height = kernel(foot_height, inline=True)


@kernel(inline=True)
def is_double(mode):
    """Whether the trailing foot is on the ground in the mode (double, double_flight,
    double_slide; never in the kink mode, which is single support)."""
    return MODE_DOUBLE <= mode <= MODE_DOUBLE_SLIDE


@kernel(inline=True)
def base_mode(mode):
    """The stance foot's mode of a mode: double -> stance, double_flight -> flight,
    double_slide -> slide (the trailing foot's contact left out); the others themselves."""
    return mode - MODE_DOUBLE if is_double(mode) else mode


@kernel(inline=True)
def with_trailing(mode, on):
    """The mode with the trailing foot on the ground (``on``) or not, from a base mode."""
    return mode + MODE_DOUBLE if on else mode


@kernel
def make_work():
    """M, h, J, Jdq (stance terms), K, x (impulse KKT system), Mo (a second mass matrix),
    wm (radius inertia), tmp4; the contact state (``C_*``: the only entries that live
    across calls, one run's), a flow row, two 4-vectors and a force pair (contact modes);
    the trailing foot's scratch and anchor (trailing.py); the trig cache (``trig``,
    ``velocity_scale``; its keys NaN: empty)."""
    return (np.zeros((4, 4)), np.zeros(4), np.zeros((2, 4)), np.zeros(2), np.zeros((7, 7)),
            np.zeros(7), np.zeros((4, 4)), np.zeros(5), np.zeros(4), np.zeros(5),
            np.zeros((1, 8)), np.zeros(4), np.zeros(4), np.zeros(2), np.zeros(_tr.N_W),
            np.full(10, np.nan))


@kernel(inline=True)
def trig_fill(y, tc):
    """(cos th1, sin th1, cos th2, sin th2) at y, stored in the trig cache tc = [th1, th2,
    the four] (work[WORK_TRIG]). Branch-free: the stance flow calls it at every stage (a
    branch there makes numba count the references of every array the flow uses after it,
    where they are not borrowed: 3x the bare right-hand side's cost)."""
    c1, s1, c2, s2 = math.cos(y[2]), math.sin(y[2]), math.cos(y[3]), math.sin(y[3])
    tc[0], tc[1], tc[2], tc[3], tc[4], tc[5] = y[2], y[3], c1, s1, c2, s2
    return c1, s1, c2, s2


@kernel(inline=True)
def trig(y, tc):
    """(cos th1, sin th1, cos th2, sin th2) at y, from the trig cache tc (``trig_fill``) when
    it holds these exact angles, else computed (and stored): the events and notes at an
    accepted point (the FSAL stage's y_new, whose stance flow filled it) read it instead of
    computing them again. Keyed on the exact angles, so a hit returns the very values a
    computation would."""
    if tc[0] != y[2] or tc[1] != y[3]:
        trig_fill(y, tc)
    return tc[2], tc[3], tc[4], tc[5]


@kernel(inline=True)
def velocity_scale(P, tc):
    """sqrt(g l) [m/s], kept in the trig cache tc[6:10] (keyed on l, gx, gz: once a run)."""
    if tc[6] != P[5] or tc[7] != P[6] or tc[8] != P[7]:
        tc[6], tc[7], tc[8] = P[5], P[6], P[7]
        tc[9] = math.sqrt(math.sqrt(P[6] * P[6] + P[7] * P[7]) * P[5])
    return tc[9]


@kernel
def gauss_solve(K, x, n):
    """Solve K x = rhs in place (x holds rhs on entry), partial pivoting. K is destroyed.
    Returns False for a singular matrix."""
    for c in range(n):
        piv = c
        best = abs(K[c, c])
        for r in range(c + 1, n):
            v = abs(K[r, c])
            if v > best:
                best, piv = v, r
        if best == 0.0:
            return False
        if piv != c:
            for j in range(c, n):
                K[c, j], K[piv, j] = K[piv, j], K[c, j]
            x[c], x[piv] = x[piv], x[c]
        inv = 1.0 / K[c, c]
        for r in range(c + 1, n):
            f = K[r, c] * inv
            if f != 0.0:
                for j in range(c + 1, n):
                    K[r, j] -= f * K[c, j]
                x[r] -= f * x[c]
    for c in range(n - 1, -1, -1):
        s = x[c]
        for j in range(c + 1, n):
            s -= K[c, j] * x[j]
        x[c] = s / K[c, c]
    return True


@kernel(inline=True)
def piece_of(y):
    """The piece of Eq. 4 the ankle angle of y is on: 1 (th <= 0, r1), 2 (linear), 3
    (th > pi, r2), as ``C_PIECE`` holds it."""
    th = y[2] - y[3] - _HALF_PI
    return 1.0 if th <= 0.0 else (3.0 if th > math.pi else 2.0)


@kernel(inline=True)
def solve_piece(y, P):
    """The piece a solve from y integrates (``C_PIECE``): y's own (``piece_of``) where the
    kinks are located and mapped; 0 (the piece of th at every evaluation, so that the flow
    jumps across a kink, as ode45 would) with ``kink_events = False`` or a locked ankle."""
    if P[P_KINKS] == 0.0 or P[P_LOCKED] != 0.0:
        return 0.0
    return piece_of(y)


@kernel(inline=True)
def piece_radius(th, pc, P):
    """(r, dr/dth) of Eq. 4 on the piece pc that the solve integrates (work[W_CONTACT]
    [C_PIECE], set at every solve's start from its state: ``piece_of``), continued past the
    piece's ends: r1, r1 + b th or r2; pc = 0: the piece of th (``radius``). Within a solve
    the flow is then smooth across a kink: the integrator's stages beyond it, and the
    dense output that locates it, follow the old piece's flow, not a jump of M and J that
    would spoil the located state's velocity (by about h times the jump of qdd: the
    contact velocity checks failed there); the kink map moves it onto the new piece."""
    if pc == 0.0:
        return _radius(th, P[P_R1], P[P_R2])
    if pc == 1.0:
        return P[P_R1], 0.0
    if pc == 3.0:
        return P[P_R2], 0.0
    return P[P_R1] + P[P_B] * th, P[P_B]


@kernel(inline=True)
def stance(y, P, pc, M, h, J, Jdq, F, row, lam, tc):
    """Stance accelerations qdd and ground force lam = (tangential, normal).

    The KKT system [M, -A^T; A, 0][qdd; lam] = [S u - h; -Adot qd] (A = J, plus the row
    S^T = [0, 0, 1, -1] with a locked ankle; u = k (r - rd) + c b thdot, Eq. 14), solved by
    hand through its structure: the contact Jacobian is J = [I2 | G] (the contact moves with
    the hub), so qdd_xz = -G a - c with a = (th1dd, th2dd) and c = Jdq (+ Baumgarte terms
    beta J qd, 2 beta J_n qd + beta^2 gap); rows x, z of the equations of motion give
    lam = (M qdd + h)_xz, and the angle rows minus G^T times them leave
    (R_a - R_xz G) a = G^T h_xz - h_a + (S u)_a + R_xz c, R = M_a - G^T M_xz (2 x 2).
    A locked ankle adds a1 - a2 = -c3; summing the angle rows removes its reaction.
    The accelerations go to F[row, 4:8] (a row index, not a row view: creating views on
    the hot path costs more than the solve). Returns False for a singular system. The
    angles' cos/sin are left in the trig cache tc (``trig_fill``). The radius law on the
    piece pc (``piece_radius``)."""
    th = y[2] - y[3] - _HALF_PI
    r, b = piece_radius(th, pc, P)
    _stance_terms_trig(trig_fill(y, tc), y, r, b, P, M, h, J, Jdq)
    return stance_solve(y, P, th, r, b, M, h, J, Jdq, F, row, lam)


# ``stance`` where a mode switch needs its force (contact_mode, start_slide): called, one
# compiled copy (inlined, each caller would type and lower the whole stance solve again)
_stance_cold = kernel(getattr(stance, "py_func", stance))  # (plain: interpreted)


@kernel(inline=True)
def stance_solve(y, P, th, r, b, M, h, J, Jdq, F, row, lam):
    """``stance``'s solve, from the terms M, h, J, Jdq at y (ankle angle th, radius r,
    dr/dth b); a generalized force Q on the wheel enters as h - Q (double support)."""
    thd = y[6] - y[7]
    locked = P[P_LOCKED] != 0.0
    c0, c1, c3 = Jdq[0], Jdq[1], 0.0
    if P[P_BAUMGARTE] != 0.0:
        beta = P[P_BETA]
        v0 = J[0, 0] * y[4] + J[0, 1] * y[5] + J[0, 2] * y[6] + J[0, 3] * y[7]
        v1 = J[1, 0] * y[4] + J[1, 1] * y[5] + J[1, 2] * y[6] + J[1, 3] * y[7]
        gap = y[1] - P[5] * math.cos(y[2]) - r * math.cos(y[3]) - r
        c0 += beta * v0
        c1 += 2.0 * beta * v1 + beta * beta * gap
        if locked:
            c3 = 2.0 * beta * thd + beta * beta * (th - P[P_THD])
    u = 0.0 if locked else P[P_K] * (r - P[P_RD]) + P[P_C] * b * thd
    g00, g01, g10, g11 = J[0, 2], J[0, 3], J[1, 2], J[1, 3]
    # R = M_a - G^T M_xz, rows a = (2, 3), all four columns
    R00 = M[2, 0] - (g00 * M[0, 0] + g10 * M[1, 0])
    R01 = M[2, 1] - (g00 * M[0, 1] + g10 * M[1, 1])
    R02 = M[2, 2] - (g00 * M[0, 2] + g10 * M[1, 2])
    R03 = M[2, 3] - (g00 * M[0, 3] + g10 * M[1, 3])
    R10 = M[3, 0] - (g01 * M[0, 0] + g11 * M[1, 0])
    R11 = M[3, 1] - (g01 * M[0, 1] + g11 * M[1, 1])
    R12 = M[3, 2] - (g01 * M[0, 2] + g11 * M[1, 2])
    R13 = M[3, 3] - (g01 * M[0, 3] + g11 * M[1, 3])
    # reduced matrix A = R_a - R_xz G and right-hand side
    A00 = R02 - (R00 * g00 + R01 * g10)
    A01 = R03 - (R00 * g01 + R01 * g11)
    A10 = R12 - (R10 * g00 + R11 * g10)
    A11 = R13 - (R10 * g01 + R11 * g11)
    b0 = g00 * h[0] + g10 * h[1] - h[2] + u + R00 * c0 + R01 * c1
    b1 = g01 * h[0] + g11 * h[1] - h[3] - u + R10 * c0 + R11 * c1
    if locked:
        # a2 = a1 + c3; the sum of the two rows has no lock reaction
        den = A00 + A01 + A10 + A11
        ok = den != 0.0
        a1 = (b0 + b1 - (A01 + A11) * c3) / den
        a2 = a1 + c3
    else:
        det = A00 * A11 - A01 * A10
        ok = det != 0.0
        a1 = (b0 * A11 - b1 * A01) / det
        a2 = (A00 * b1 - A10 * b0) / det
    if not ok:
        for i in range(4):
            F[row, 4 + i] = np.nan
        lam[0] = np.nan
        lam[1] = np.nan
        return False
    xdd = -(g00 * a1 + g01 * a2) - c0
    zdd = -(g10 * a1 + g11 * a2) - c1
    F[row, 4] = xdd
    F[row, 5] = zdd
    F[row, 6] = a1
    F[row, 7] = a2
    lam[0] = M[0, 0] * xdd + M[0, 1] * zdd + M[0, 2] * a1 + M[0, 3] * a2 + h[0]
    lam[1] = M[1, 0] * xdd + M[1, 1] * zdd + M[1, 2] * a1 + M[1, 3] * a2 + h[1]
    return True


@kernel(inline=True)
def double_flow(y, P, pc, M, h, J, Jdq, W, F, row, lam):
    """Double support: the stance with the trailing foot's generalized force
    Q = lam_t (0, 1, G_th1, 0) (trailing.py) on the wheel; lam = the stance foot's force."""
    th = y[2] - y[3] - _HALF_PI
    r, b = piece_radius(th, pc, P)
    stance_terms(y, r, b, P, M, h, J, Jdq)
    found = _tr.trailing_state(y, P, W)
    h[1] -= W[_tr.T_LAM]
    h[2] -= W[_tr.T_LAM] * W[_tr.T_GTH1]
    return stance_solve(y, P, th, r, b, M, h, J, Jdq, F, row, lam) and found


@kernel(inline=True)
def flow(mode, y, p, work, F, row, aux):
    """Flow F[row] = [qd, qdd] of the mode: stance (``stance``), flight (``flight_flow``)
    slide (``slide_flow``), double support (``double_flow``), flight and slide with the
    trailing foot's force where it is on the ground (double_flight, double_slide), or the
    ankle held at a kink (``kink_flow``); aux = the (stance foot's) ground force (0 in
    flight)."""
    M, h, J, Jdq, cs, qa, qb, W, tc = (work[W_M], work[W_H], work[W_J], work[W_JDQ],
                                       work[W_CONTACT], work[W_V4A], work[W_V4B], work[W_TRAILING],
                                       work[W_TRIG])  # first: see jit.kernel
    pc = cs[C_PIECE]
    if mode == MODE_FLIGHT or mode == MODE_DOUBLE_FLIGHT:
        ok = flight_flow(y, p, pc, M, h, J, Jdq, qa, F, row, aux, W,
                         mode == MODE_DOUBLE_FLIGHT) > 0.0
    elif mode == MODE_SLIDE or mode == MODE_DOUBLE_SLIDE:
        cond, mob = slide_flow(y, p, pc, cs[C_SIGN], M, h, J, Jdq, qa, qb, F, row, aux, W,
                               mode == MODE_DOUBLE_SLIDE)
        ok = cond > 0.0 and mob != 0.0
    elif mode == MODE_DOUBLE:
        ok = double_flow(y, p, pc, M, h, J, Jdq, W, F, row, aux)
    elif mode == MODE_KINK:
        ok = kink_flow(y, p, M, h, J, Jdq, work[W_KKT], work[W_KKT_X], F, row, aux)
    else:
        ok = stance(y, p, pc, M, h, J, Jdq, F, row, aux, tc)
    for i in range(4):
        F[row, i] = y[4 + i]
    return ok


# Where the trailing foot's height is within this of 0 [m], ``scuff_value`` computes it
# with cos/sin of th1 - th_d called afresh (far above the angle sums' rounding, 1e-16 m)
SCUFF_EXACT = 1e-9


@kernel(inline=True)
def _trailing_height(z, c1, s1, cd, sd, P):
    """``foot_height`` of the trailing leg (th1 + alpha) from cos/sin of th1 and of
    th1 - th_d, by the angle sums."""
    ca, sa, rd = P[P_CA], P[P_SA], P[P_RD]
    return z - P[5] * (c1 * ca - s1 * sa) - rd * (sd * ca + cd * sa) - rd


@kernel(inline=True)
def scuff_value(y, P, tc):
    """min of foot_height over the trailing leg (th1 + alpha) and legs th1 - j alpha,
    j = 2 .. N-2: the angle sums are expanded so that th1's cos/sin from the trig cache tc
    serve every leg, with cos/sin(th1 - th_d) by the angle difference; of the legs j, the
    two end ones when the lowest direction is within alpha of th1's (the nearest to the
    ground, below), else all by rotation recurrence. The trailing foot's height within
    SCUFF_EXACT of 0 is computed from cos/sin(th1 - th_d) themselves, as before the
    expansion: at the start of a step it is 0 up to rounding, and the rounding decides
    whether EV_SCUFF fires there. The rule
    (EV_SCUFF falls through 0): a designed foot that reaches the ground from above scuffs;
    with trailing = "snap" the trailing foot starts every step inside the ground
    (trailing_penetration) and scuffs only once it has come out and goes back in; with
    trailing = "contact" it is left out (it is a contact: EV_TRAILING_RELEASE,
    EV_TRAILING_TOUCHDOWN; docs/model.md, "The trailing foot"). A leg j that starts a step
    inside the ground is EV_IN_GROUND's (``step_begin``)."""
    c1, s1 = trig(y, tc)[:2]
    cd = c1 * P[P_CTD] + s1 * P[P_STD]
    sd = s1 * P[P_CTD] - c1 * P[P_STD]
    g = _trailing_height(y[1], c1, s1, cd, sd, P)
    if abs(g) < SCUFF_EXACT:
        g = _trailing_height(y[1], c1, s1, math.cos(y[2] - P[P_THD]),
                             math.sin(y[2] - P[P_THD]), P)
    if P[P_TRAILING] != 0.0:  # the trailing foot is a contact (EV_TRAIL_*), never a scuff
        g = np.inf
    return min(g, _legs_height(y[1], c1, s1, cd, sd, P))


@kernel(inline=True)
def _legs_height(z, c1, s1, cd, sd, P):
    """min of foot_height over the legs th1 - j alpha, j = 2 .. N-2 (``scuff_value``), from
    cos/sin of th1 (c1, s1) and of th1 - th_d (cd, sd); inf for N < 4 (no such leg)."""
    l, rd = P[5], P[P_RD]
    ca, sa = P[P_CA], P[P_SA]
    g = np.inf
    # leg th1 - j alpha: l cos(.) + rd sin(. - th_d) = cj u + sj v, with cj, sj = cos, sin
    # (j alpha) and u, v the terms of th1 itself (u = l c1 + rd sd, v = l s1 - rd cd): two
    # products a leg, not four
    u, v, z0 = l * c1 + rd * sd, l * s1 - rd * cd, z - rd
    legs = int(P[P_LEGS])
    if legs >= 4 and u > 0.0 and u * sa >= abs(v) * ca:
        # (u, v) = R (cos psi, sin psi) with |psi| <= alpha: cj u + sj v = R cos(j alpha -
        # psi) is largest (the foot lowest) at the leg angle nearest psi, and of the legs
        # j alpha in [2 alpha, 2 pi - 2 alpha] those are the ends j = 2 and N - 2 (the
        # others are >= 3 alpha - |psi| away, the ends 2 alpha -+ psi): two legs, not N - 3
        c2, s2 = ca * ca - sa * sa, sa * ca + ca * sa
        g = min(g, z0 - (c2 * u + s2 * v))
        if legs > 4:  # cos, sin((N - 2) alpha) = cos 2 alpha, -sin 2 alpha
            g = min(g, z0 - (c2 * u - s2 * v))
        return g
    cj, sj = ca, sa
    for _ in range(2, legs - 1):  # legs th1 - j alpha, j = 2 .. N-2
        cj, sj = cj * ca - sj * sa, sj * ca + cj * sa
        g = min(g, z0 - (cj * u + sj * v))
    return g


@kernel
def others_height(y, P, tc):
    """min of foot_height over the legs th1 - j alpha, j = 2 .. N-2 (the scuff's legs but
    the trailing one) at y [m]: where it is negative at a step's start, a designed foot is
    already inside the ground, where the scuff's crossing from above cannot find it
    (``step_begin`` arms EV_IN_GROUND)."""
    c1, s1 = trig(y, tc)[:2]
    cd = c1 * P[P_CTD] + s1 * P[P_STD]
    sd = s1 * P[P_CTD] - c1 * P[P_STD]
    return _legs_height(y[1], c1, s1, cd, sd, P)


@kernel(inline=True)
def guard_value(y, P, tc):
    """``foot_height`` of the next leg (th_leg = th1 - alpha) from th1's cos/sin in the trig
    cache tc: cos(th1 - alpha) = c1 cos(alpha) + s1 sin(alpha) and sin(th1 - alpha - th_d) =
    s1 cos(alpha + th_d) - c1 sin(alpha + th_d). At an accepted point the FSAL stage's flow
    has filled the cache, so the guard, evaluated at every accepted point, calls no cos or
    sin (its two calls of the C library were 2 ns of a right-hand side's 34 ns over the
    bare flow in a run); it differs from ``foot_height`` by rounding only
    (tests/test_event_values.py)."""
    c1, s1 = trig(y, tc)[:2]
    return y[1] - P[5] * (c1 * P[P_CA] + s1 * P[P_SA]) \
        - P[P_RD] * (s1 * P[P_CAD] - c1 * P[P_SAD]) - P[P_RD]


@kernel(inline=True)
def event(mode, i, y, aux, p, work):
    """Value of event i at y: the heel-strike guard (height of the next foot, leg th1 -
    alpha), th1dot (falling back), the lowest other foot (scuffing), th1, the ankle rate,
    dV_g/dt, the normal force (aux) and th - 0, th - pi (the kinks of Eq. 4); the contact
    modes' events: the normal force (lift-off), a pending pulling impulse (``pull``), the
    stance foot's gap (touchdown), the friction cone's margin mu lam_n - |lam_t|, s v_slip
    (the slip stops) and the conditioning of the free or sliding dynamics; the trailing
    foot's normal force in double support and its height in the air (trailing.py)."""
    tmp4, J, Mo, cs, F, qa, qb, lam, W, tc = (work[W_TMP4], work[W_J], work[W_MO], work[W_CONTACT],
                                              work[W_ROW], work[W_V4A], work[W_V4B], work[W_FORCE],
                                              work[W_TRAILING], work[W_TRIG])
    # (the work arrays first: see jit.kernel)
    if i == EV_HEEL_STRIKE:
        return guard_value(y, p, tc)
    if i == EV_FELL_BACK:
        return y[6]
    if i == EV_SCUFF:
        return scuff_value(y, p, tc)
    if i == EV_TH1_ZERO:
        return y[2]
    if i == EV_ANKLE_RATE:
        return y[6] - y[7]
    if i == EV_PE_RATE:
        r, b = _radius(y[2] - y[3] - _HALF_PI, p[P_R1], p[P_R2])
        _potential_gradient_trig(trig(y, tc), r, b, p, tmp4)
        return tmp4[0] * y[4] + tmp4[1] * y[5] + tmp4[2] * y[6] + tmp4[3] * y[7]
    if i == EV_LIFT_OFF or i == EV_LIFT_OFF_FLIGHT:
        return aux[1]
    if i == EV_TRAILING_RELEASE:
        _tr.trailing_state(y, p, W)
        return W[_tr.T_LAM]
    if i == EV_TRAILING_TOUCHDOWN:
        return _tr.air_height(y, p, W)
    if i == EV_IN_GROUND:  # armed by step_begin (``pending``), else never
        return -abs(y[2] - cs[C_PULL_TH1]) if cs[C_PULL] == i else 1.0
    if i == EV_KINK_RELEASE_LO or i == EV_KINK_RELEASE_HI:
        return kink_release_value(i, y, p, work[W_M], work[W_H], J, work[W_JDQ], work[W_KKT],
                                  work[W_KKT_X])
    if i >= EV_IMPACT_PULLS:
        return contact_event(mode, i, y, aux, p, Mo, J, cs, F, qa, qb, lam, W)
    at = 0.0 if i == EV_KINK_0 else math.pi
    return y[2] - y[3] - _HALF_PI - at


@kernel
def contact_event(mode, i, y, aux, p, M, J, cs, F, qa, qb, lam, W):
    """The contact modes' event values (``event``), off the default's hot path."""
    if cs[C_PULL] != 0.0:  # a pending failure (``pending``): it fires, nothing else does
        return -abs(y[2] - cs[C_PULL_TH1]) if cs[C_PULL] == i else 1.0
    if i == EV_IMPACT_PULLS:
        return 1.0
    if i == EV_TOUCHDOWN:
        r = _radius(y[2] - y[3] - _HALF_PI, p[P_R1], p[P_R2])[0]
        return contact_gap(y, r, p)
    if i == EV_SLIP:
        return p[P_MU] * aux[1] - abs(aux[0])
    if i == EV_STICK:
        return cs[C_SIGN] * slip_velocity(y, p, J)
    # EV_SINGULAR, EV_PAINLEVE: the conditioning of M, the slide's normal mobility, less
    # their tolerance
    h, Jdq = qb, lam  # scratch: only the returned measures are read
    trail = is_double(mode)
    if base_mode(mode) == MODE_SLIDE:
        cond, mob = slide_flow(y, p, cs[C_PIECE], cs[C_SIGN], M, h, J, Jdq, qa, qb, F, _ROW0,
                               lam, W, trail)
        if i == EV_PAINLEVE:
            return mob - SINGULAR_TOL
    else:
        cond = flight_flow(y, p, cs[C_PIECE], M, h, J, Jdq, qa, F, _ROW0, lam, W, trail)
    return cond - SINGULAR_TOL


@kernel(inline=True)
def event_enabled(mode, i, p):
    """Lift-off only with unilateral contact; the kinks only with kink events and a free
    ankle, in every mode but the ankle held at a kink (mode kink), whose releases only
    there; the contact modes' events where they apply (flight
    contact: lift-off from stance or slide, touchdown and conditioning in flight, the cone
    in stance with a finite mu, the slip's end and conditioning in slide); the trailing
    foot's release in double support, its touchdown in the air (single support with
    trailing = "contact"). The ankle rate's marker (an interior extremum of r) only with a
    free ankle: a locked ankle's rate is 0 up to rounding, whose sign changes made it fire
    at accepted points all along the step (14% of a run) and pick t2 by rounding."""
    if i == EV_LIFT_OFF:
        return p[P_UNILATERAL] != 0.0
    if i == EV_IN_GROUND:
        return True
    if i == EV_ANKLE_RATE:
        return p[P_LOCKED] == 0.0 and mode != MODE_KINK
    if i == EV_TRAILING_RELEASE:
        return is_double(mode)
    if i == EV_TRAILING_TOUCHDOWN:
        return not is_double(mode) and p[P_TRAILING] != 0.0
    b = base_mode(mode)  # the stance foot's contact (the double modes' too; kink: itself)
    if i == EV_KINK_0 or i == EV_KINK_PI:
        return p[P_KINKS] != 0.0 and p[P_LOCKED] == 0.0 and mode != MODE_KINK
    if i == EV_KINK_RELEASE_LO or i == EV_KINK_RELEASE_HI:
        return mode == MODE_KINK
    if i < EV_LIFT_OFF_FLIGHT:
        return True
    if p[P_FLIGHT] == 0.0:
        return False
    if i == EV_LIFT_OFF_FLIGHT:
        return b == MODE_STANCE or b == MODE_SLIDE or mode == MODE_KINK
    if i == EV_IMPACT_PULLS:
        return True
    if i == EV_TOUCHDOWN:
        return b == MODE_FLIGHT
    if i == EV_SLIP:
        return (b == MODE_STANCE or mode == MODE_KINK) and p[P_MU] < np.inf
    if i == EV_STICK or i == EV_PAINLEVE:
        return b == MODE_SLIDE
    if i == EV_SETTLE:
        return True
    return b == MODE_FLIGHT or b == MODE_SLIDE  # EV_SINGULAR


@kernel
def move_to_side(y, at, above):
    """Move th2 by as few ulps as needed for the ankle angle th = th1 - th2 - pi/2 to lie
    strictly above/below ``at`` (at most 64 ulps, and never for a NaN angle)."""
    for _ in range(64):
        th = y[2] - y[3] - _HALF_PI
        if (th > at) if above else (th < at):
            break
        y[3] = np.nextafter(y[3], -np.inf if above else np.inf)


@kernel(inline=True)
def on_root(mode, i, y, p):
    """A located kink: on the side of the kink it was reached from (the old piece)."""
    if i == EV_KINK_0 or i == EV_KINK_PI:
        move_to_side(y, 0.0 if i == EV_KINK_0 else math.pi, not (y[6] - y[7] > 0.0))


@kernel
def kinetic(M, qd):
    s = 0.0
    for i in range(4):
        for j in range(4):
            s += qd[i] * M[i, j] * qd[j]
    return 0.5 * s


@kernel(inline=True)
def impulse_system(M, J, K, x, qd, w, lock):
    """Fill the impulse KKT system shared by heel strike and the kink map:
    K = [M, -J^T (, -S); J (; S^T), 0] and x = [M qd + w; 0] with S = [0, 0, 1, -1]^T,
    the row S^T qd+ = 0 only when ``lock``. Returns the size n of the system."""
    n = 7 if lock else 6
    for i in range(n):
        for j in range(n):
            K[i, j] = 0.0
    for i in range(4):
        for j in range(4):
            K[i, j] = M[i, j]
        for j in range(2):
            K[i, 4 + j] = -J[j, i]
            K[4 + j, i] = J[j, i]
        x[i] = M[i, 0] * qd[0] + M[i, 1] * qd[1] + M[i, 2] * qd[2] + M[i, 3] * qd[3] + w[i]
    x[4] = 0.0
    x[5] = 0.0
    if lock:
        K[2, 6], K[3, 6], K[6, 2], K[6, 3] = -1.0, 1.0, 1.0, -1.0
        x[6] = 0.0
    return n


@kernel
def impact(ym, P, M, J, K, x, yp):
    """Heel strike (Eqs. 15-19): the impulse KKT [M, -A^T; A, 0][qd+; Lam] = [M qd_in; 0]
    (A = J_I of the new foot at rd, plus the ankle lock), then relabel q+ = [x, z,
    th1 - alpha, th1 - alpha - pi/2 - th_d]. M at the pre- or post-impact configuration,
    qd_in with th2dot- or th1dot- (``impact_mass``, ``impact_velocity``). Returns the
    kinetic loss measured with the impact's M [J]."""
    alpha = P[P_ALPHA]
    yp[0] = ym[0]
    yp[1] = ym[1]
    yp[2] = ym[2] - alpha
    yp[3] = ym[2] - alpha - _HALF_PI - P[P_THD]
    contact_jacobian(yp[:4], P[P_RD], P[P_B], P, J)
    if P[P_POST] != 0.0:
        mass_matrix(yp[:4], P[P_RD], P[P_B], P, M)
    else:
        r, b = _radius(ym[2] - ym[3] - _HALF_PI, P[P_R1], P[P_R2])
        mass_matrix(ym[:4], r, b, P, M)
    qin0, qin1, qin2 = ym[4], ym[5], ym[6]
    qin3 = ym[6] if P[P_RIGID] != 0.0 else ym[7]
    qin = (qin0, qin1, qin2, qin3)
    n = impulse_system(M, J, K, x, qin, (0.0, 0.0, 0.0, 0.0), P[P_LOCKED] != 0.0)
    ok = gauss_solve(K, x, n)
    for i in range(4):
        yp[4 + i] = x[i] if ok else np.nan
    e_in = 0.0
    e_out = 0.0
    for i in range(4):
        for j in range(4):
            e_in += qin[i] * M[i, j] * qin[j]
            e_out += yp[4 + i] * M[i, j] * yp[4 + j]
    return 0.5 * (e_in - e_out)


@kernel
def kink_system(M, J, K, x, qd, w, nc, ms, lock):
    """Fill the impulse KKT system of a kink map with nc contact rows: 2 sticking (``J``,
    as ``impulse_system``), 1 sliding (the row J_n, its impulse along the Coulomb direction
    (J_n - ms J_t)^T, ms = mu s) or 0 (flight), and the row S^T qd+ = 0 when ``lock``;
    x = [M qd + w; 0]. Returns the size n of the system."""
    if nc == 2:
        return impulse_system(M, J, K, x, qd, w, lock)
    n = 4 + nc + (1 if lock else 0)
    for i in range(n):
        for j in range(n):
            K[i, j] = 0.0
    for i in range(4):
        for j in range(4):
            K[i, j] = M[i, j]
        x[i] = M[i, 0] * qd[0] + M[i, 1] * qd[1] + M[i, 2] * qd[2] + M[i, 3] * qd[3] + w[i]
        if nc == 1:
            K[i, 4] = -(J[1, i] - ms * J[0, i])
            K[4, i] = J[1, i]
    for i in range(4, n):
        x[i] = 0.0
    if lock:
        L = 4 + nc
        K[2, L], K[3, L], K[L, 2], K[L, 3] = -1.0, 1.0, 1.0, -1.0
    return n


@kernel
def kink_map(y, at, P, M, J, K, x, wm, Mo, nc, ms):
    """The velocity jump where the ankle angle crosses the kink ``at`` (0 or pi) of Eq. 4,
    in place on y (moved to the old side first): with the radius as a fifth coordinate, the
    impulse KKT [M(b_n), -A^T (, -S); A (; S^T), 0][qd+; Lam] =
    [M(b_n) qd- + (b_o - b_n) thd- (w + b_n mu S); 0], A the nc contact rows of the mode
    (``kink_system``: 2 on the ground sticking, J_n with the Coulomb impulse sliding, none
    in flight), the row S^T qd+ = 0 only when thdot would reverse (docs/model.md,
    "Kinks"); then onto the new side. Returns (the kinetic loss T(b_o, qd-) - T(b_n, qd+)
    [J], whether the ankle stopped); the impulses stay in x[4:]."""
    thd = y[6] - y[7]
    above = thd > 0.0
    if thd == 0.0:
        return 0.0, False
    r_k = P[P_R1] if at == 0.0 else P[P_R2]
    b_n = P[P_B] if (at == 0.0) == above else 0.0
    b_o = P[P_B] - b_n
    mass_matrix(y, r_k, b_o, P, Mo)
    mass_matrix(y, r_k, b_n, P, M)
    contact_jacobian(y, r_k, b_n, P, J)
    radius_inertia(y, r_k, P, wm)
    e_in = kinetic(Mo, y[4:])
    sc = (b_o - b_n) * thd
    # momentum correction (b_o - b_n) thd- (w + b_n mu S)
    corr = (sc * wm[0], sc * wm[1], sc * (wm[2] + b_n * wm[4]),
            sc * (wm[3] - b_n * wm[4]))
    qd = (y[4], y[5], y[6], y[7])
    stopped = False
    for lock in (False, True):
        n = kink_system(M, J, K, x, qd, corr, nc, ms, lock)
        ok = gauss_solve(K, x, np.int64(n))
        if not ok:
            for i in range(4):
                x[i] = np.nan
            break
        stopped = lock
        if (x[2] - x[3]) * thd >= 0.0:
            break
    for i in range(4):
        y[4 + i] = x[i]
    move_to_side(y, at, above)
    return e_in - kinetic(M, y[4:]), stopped


@kernel
def kink_solve(y, P, at, b, M, h, J, Jdq, K, x):
    """The motion with the ankle held at the kink ``at`` (0 or pi), written with the terms
    of the piece of slope b (0 or Eq. 4's b) at the kink's radius r_k: the stance KKT with
    the lock row, [M, -J^T, -S; J, 0, 0; S^T, 0, 0][qdd; lam; sig] = [S u - h; -Jdq; 0]
    (u = k (r_k - rd) + c b thdot; with Baumgarte stabilisation its contact terms), into
    x = [qdd; lam_t, lam_n; sig]: sig [N m] is the torque the kink exerts on the ankle
    (on th = th1 - th2 - pi/2, through S). With the radius as a fifth coordinate the held
    motion does not depend on b (S^T qd = 0, so rdot = b thdot = 0 on either piece), but
    its torque does: sig_b = sig_0 + b nu, nu the radius's reaction (docs/model.md,
    "Kinks"). Returns False for a singular system."""
    r_k = P[P_R1] if at == 0.0 else P[P_R2]
    stance_terms(y, r_k, b, P, M, h, J, Jdq)
    thd = y[6] - y[7]
    u = P[P_K] * (r_k - P[P_RD]) + P[P_C] * b * thd
    n = impulse_system(M, J, K, x, (0.0, 0.0, 0.0, 0.0), (-h[0], -h[1], -h[2] + u, -h[3] - u),
                       _TRUE)
    c0, c1, c3 = Jdq[0], Jdq[1], 0.0
    if P[P_BAUMGARTE] != 0.0:
        beta = P[P_BETA]
        v0 = J[0, 0] * y[4] + J[0, 1] * y[5] + J[0, 2] * y[6] + J[0, 3] * y[7]
        v1 = J[1, 0] * y[4] + J[1, 1] * y[5] + J[1, 2] * y[6] + J[1, 3] * y[7]
        gap = y[1] - P[5] * math.cos(y[2]) - r_k * math.cos(y[3]) - r_k
        c0 += beta * v0
        c1 += 2.0 * beta * v1 + beta * beta * gap
        c3 = 2.0 * beta * thd + beta * beta * (y[2] - y[3] - _HALF_PI - at)
    x[4], x[5], x[6] = -c0, -c1, -c3
    return gauss_solve(K, x, np.int64(n))


@kernel(inline=True)
def kink_at(y):
    """The kink the held ankle is at: 0 or pi (th is within ulps of one of them)."""
    return 0.0 if y[2] - y[3] - _HALF_PI < _HALF_PI else math.pi


@kernel(inline=True)
def kink_slopes(at, P):
    """(dr/dth below the kink, above it): (0, b) at 0, (b, 0) at pi (Eq. 4)."""
    return (0.0, P[P_B]) if at == 0.0 else (P[P_B], 0.0)


@kernel
def kink_flow(y, P, M, h, J, Jdq, K, x, F, row, lam):
    """Mode kink: the ankle held at its kink (``kink_solve`` with the terms of the piece
    above it); lam = the ground force. Returns False for a singular system."""
    at = kink_at(y)
    ok = kink_solve(y, P, at, kink_slopes(at, P)[1], M, h, J, Jdq, K, x)
    for i in range(4):
        F[row, 4 + i] = x[i]
    lam[0] = x[4]
    lam[1] = x[5]
    return ok


@kernel
def kink_torque(y, P, above, M, h, J, Jdq, K, x):
    """The held ankle's kink torque sig in the terms of the piece below (``above`` False)
    or above the kink (``kink_solve``) [N m]. The piece below is open (the ankle, let go,
    would move into it: its free th acceleration < 0) exactly where sig_below > 0, the
    piece above where sig_above < 0: with the contact eliminated, thdd_free = -D sig with
    D = S^T (M^-1 - M^-1 J^T (J M^-1 J^T)^-1 J M^-1) S > 0 on each piece."""
    at = kink_at(y)
    bl, bh = kink_slopes(at, P)
    if not kink_solve(y, P, at, bh if above else bl, M, h, J, Jdq, K, x):
        return np.nan
    return x[6]


@kernel
def kink_release_value(i, y, P, M, h, J, Jdq, K, x):
    """The releases of a held ankle (mode kink): -sig_below (EV_KINK_RELEASE_LO) and
    sig_above (EV_KINK_RELEASE_HI), both > 0 while the kink holds the ankle (``kink_torque``)
    and falling through 0 where the piece below or above opens."""
    if i == EV_KINK_RELEASE_LO:
        return -kink_torque(y, P, _FALSE, M, h, J, Jdq, K, x)
    return kink_torque(y, P, _TRUE, M, h, J, Jdq, K, x)


@kernel
def kink_side(y, P, M, h, J, Jdq, K, x, new_above):
    """Where a stopped ankle goes (the complementarity of docs/model.md, "Kinks"): 0 held
    (both pieces closed: sig_below <= 0 <= sig_above), -1 below, +1 above (the open one),
    and into the piece it was crossing into (``new_above``) where both are open."""
    lo_open = kink_torque(y, P, _FALSE, M, h, J, Jdq, K, x) > 0.0
    hi_open = kink_torque(y, P, _TRUE, M, h, J, Jdq, K, x) < 0.0
    if lo_open and hi_open:
        return 1 if new_above else -1
    if hi_open:
        return 1
    if lo_open:
        return -1
    return 0


@kernel
def kink_release(t, y, P, work, acc, side):
    """Let a held ankle go (mode kink -> stance): onto the side ``side`` (-1 below, +1
    above; 0: the open piece's, ``kink_side``, the piece above where neither is open, as
    where a lift-off, a slip or the trailing foot's touchdown ends the hold), by ulps;
    nothing jumps (S^T qd = 0 is admissible on both pieces). Its hold time into acc."""
    at = kink_at(y)
    if side == 0:
        side = kink_side(y, P, work[W_M], work[W_H], work[W_J], work[W_JDQ], work[W_KKT],
                         work[W_KKT_X], _TRUE)
    move_to_side(y, at, side >= 0)
    acc[A_KST] += t - acc[A_KS0]
    acc[A_KS0] = np.nan


# ---- contact modes: flight, slide, touchdown (contact = "flight"; docs/model.md) ----------
@kernel(inline=True)
def contact_gap(y, r, P):
    """Height of the stance foot's lowest point (its current shape, radius r) [m]:
    z - l cos th1 - r cos th2 - r."""
    return y[1] - P[5] * math.cos(y[2]) - r * math.cos(y[3]) - r


@kernel(inline=True)
def free_accel(M, f0, f1, f2, f3, out):
    """Solve M a = f (4x4, symmetric) into out by its blocks: with A = M_xz (2x2), B the
    hub-angle coupling and C the angle block, the Schur complement Sc = C - B^T A^-1 B gives
    a_ang = Sc^-1 (f_ang - B^T A^-1 f_xz) and a_xz = A^-1 (f_xz - B a_ang). Returns
    det(Sc) / (Sc00 Sc11), in (0, 1] for a regular M (0: singular, out NaN)."""
    da = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    if not da > 0.0:
        for i in range(4):
            out[i] = np.nan
        return 0.0
    # A^-1 B (columns 2, 3) and A^-1 f_xz
    p00 = (M[1, 1] * M[0, 2] - M[0, 1] * M[1, 2]) / da
    p10 = (M[0, 0] * M[1, 2] - M[1, 0] * M[0, 2]) / da
    p01 = (M[1, 1] * M[0, 3] - M[0, 1] * M[1, 3]) / da
    p11 = (M[0, 0] * M[1, 3] - M[1, 0] * M[0, 3]) / da
    q0 = (M[1, 1] * f0 - M[0, 1] * f1) / da
    q1 = (M[0, 0] * f1 - M[1, 0] * f0) / da
    s00 = M[2, 2] - (M[2, 0] * p00 + M[2, 1] * p10)
    s01 = M[2, 3] - (M[2, 0] * p01 + M[2, 1] * p11)
    s10 = M[3, 2] - (M[3, 0] * p00 + M[3, 1] * p10)
    s11 = M[3, 3] - (M[3, 0] * p01 + M[3, 1] * p11)
    g0 = f2 - (M[2, 0] * q0 + M[2, 1] * q1)
    g1 = f3 - (M[3, 0] * q0 + M[3, 1] * q1)
    det = s00 * s11 - s01 * s10
    scale = s00 * s11
    if not (det > 0.0 and scale > 0.0):
        for i in range(4):
            out[i] = np.nan
        return 0.0
    a2 = (g0 * s11 - s01 * g1) / det
    a3 = (s00 * g1 - s10 * g0) / det
    out[0] = q0 - (p00 * a2 + p01 * a3)
    out[1] = q1 - (p10 * a2 + p11 * a3)
    out[2] = a2
    out[3] = a3
    return det / scale


@kernel(inline=True)
def applied(y, P, h, r, b):
    """The applied generalized force S u - h as four numbers (u = k (r - rd) + c b thdot,
    Eq. 14, S = [0, 0, 1, -1]^T)."""
    u = P[P_K] * (r - P[P_RD]) + P[P_C] * b * (y[6] - y[7])
    return -h[0], -h[1], -h[2] + u, -h[3] - u


@kernel(inline=True)
def trailing_force(y, P, W, h):
    """The trailing foot on the ground: its generalized force Q = lam_t (0, 1, G_th1, 0)
    (trailing.py) into h as h - Q (NaN where its contact shape is not found)."""
    _tr.trailing_state(y, P, W)
    h[1] -= W[_tr.T_LAM]
    h[2] -= W[_tr.T_LAM] * W[_tr.T_GTH1]


# flight_flow and slide_flow are called, not inlined: ``flow`` is inlined into the engine's
# stage loop, and their bodies there would enlarge the default (stance) path.
@kernel
def flight_flow(y, P, pc, M, h, J, Jdq, qa, F, row, lam, W, trail):
    """Flight: M(q) qdd = S u - h(q, qd), no ground force on the stance foot (lam = 0), on
    the piece pc of Eq. 4 (``piece_radius``); with ``trail`` the trailing foot's force Q
    (``trailing_force``). Returns the conditioning det(Sc)/(Sc00 Sc11) of ``free_accel``
    (0 and a NaN row: singular)."""
    r, b = piece_radius(y[2] - y[3] - _HALF_PI, pc, P)
    stance_terms(y, r, b, P, M, h, J, Jdq)
    if trail:
        trailing_force(y, P, W, h)
    f0, f1, f2, f3 = applied(y, P, h, r, b)
    cond = free_accel(M, f0, f1, f2, f3, qa)
    for i in range(4):
        F[row, 4 + i] = qa[i]
    lam[0] = 0.0
    lam[1] = 0.0
    return cond


@kernel
def slide_flow(y, P, pc, s, M, h, J, Jdq, qa, qb, F, row, lam, W, trail):
    """Sliding contact: only the normal constraint, J_n qdd = -Jdot_n qd, and the Coulomb
    force lam_t = -mu s lam_n (s = sign v_slip, v_slip = J_t qd):
    M qdd - (J_n - mu s J_t)^T lam_n = S u - h. With qa = M^-1 (S u - h) and
    qb = M^-1 w, w = (J_n - mu s J_t)^T: lam_n = -(Jdot_n qd + J_n qa) / (J_n qb) and
    qdd = qa + lam_n qb. Returns min(conditioning of M, J_n qb / J_n M^-1 J_n^T): the
    second is the sliding contact's normal "mobility"; at <= 0 the normal force is not
    determined by the motion (Painleve), which this model does not cover. With ``trail``
    the trailing foot's force Q is on the wheel too (``trailing_force``). On the piece pc
    of Eq. 4 (``piece_radius``). Returns (conditioning of M, mobility)."""
    r, b = piece_radius(y[2] - y[3] - _HALF_PI, pc, P)
    stance_terms(y, r, b, P, M, h, J, Jdq)
    if trail:
        trailing_force(y, P, W, h)
    f0, f1, f2, f3 = applied(y, P, h, r, b)
    cond = free_accel(M, f0, f1, f2, f3, qa)
    ms = P[P_MU] * s
    # M^-1 J_n^T first (the scale of the mobility), then M^-1 w
    free_accel(M, J[1, 0], J[1, 1], J[1, 2], J[1, 3], qb)
    wn = J[1, 0] * qb[0] + J[1, 1] * qb[1] + J[1, 2] * qb[2] + J[1, 3] * qb[3]
    free_accel(M, J[1, 0] - ms * J[0, 0], J[1, 1] - ms * J[0, 1], J[1, 2] - ms * J[0, 2],
               J[1, 3] - ms * J[0, 3], qb)
    den = J[1, 0] * qb[0] + J[1, 1] * qb[1] + J[1, 2] * qb[2] + J[1, 3] * qb[3]
    num = Jdq[1] + J[1, 0] * qa[0] + J[1, 1] * qa[1] + J[1, 2] * qa[2] + J[1, 3] * qa[3]
    ln = -num / den
    for i in range(4):
        F[row, 4 + i] = qa[i] + ln * qb[i]
    lam[0] = -ms * ln
    lam[1] = ln
    return cond, den / wn


@kernel(inline=True)
def slip_velocity(y, P, J):
    """Tangential velocity of the stance foot's contact point, v_slip = J_t qd [m/s]."""
    r, b = _radius(y[2] - y[3] - _HALF_PI, P[P_R1], P[P_R2])
    contact_jacobian(y, r, b, P, J)
    return J[0, 0] * y[4] + J[0, 1] * y[5] + J[0, 2] * y[6] + J[0, 3] * y[7]


@kernel
def project_contact(y, P, J, tangential):
    """Put a state that is on the ground up to drift exactly on it: z such that the gap is
    >= 0 by at most a few ulps, zd (and xd when ``tangential``) from J qd = 0 (J = [I2 | G],
    so the hub's rates are -G (th1d, th2d))."""
    r, b = _radius(y[2] - y[3] - _HALF_PI, P[P_R1], P[P_R2])
    y[1] -= contact_gap(y, r, P)
    for _ in range(64):
        if contact_gap(y, r, P) >= 0.0:
            break
        y[1] = np.nextafter(y[1], np.inf)
    contact_jacobian(y, r, b, P, J)
    y[5] = -(J[1, 2] * y[6] + J[1, 3] * y[7])
    if tangential:
        y[4] = -(J[0, 2] * y[6] + J[0, 3] * y[7])


# double_flow where a mode switch needs its force (sticking_force): called, one copy
_double_cold = kernel(getattr(double_flow, "py_func", double_flow))


@kernel
def sticking_force(y, P, work):
    """The sticking stance foot's force at y into work[W_FORCE] (its accelerations into
    work[W_ROW][0]): ``stance``, or ``double_flow`` where the trailing foot is on the ground
    (work[W_CONTACT][C_TRAIL])."""
    M, h, J, Jdq, cs, F, lam, tc, W = (work[W_M], work[W_H], work[W_J], work[W_JDQ],
                                       work[W_CONTACT], work[W_ROW], work[W_FORCE],
                                       work[W_TRIG], work[W_TRAILING])
    if cs[C_TRAIL] != 0.0:
        _double_cold(y, P, 0.0, M, h, J, Jdq, W, F, _ROW0, lam)
    else:
        _stance_cold(y, P, 0.0, M, h, J, Jdq, F, _ROW0, lam, tc)


@kernel
def contact_mode(y, P, work):
    """The mode a state on the ground with no contact velocity starts in: stance when the
    sticking force pushes and lies in the friction cone (|lam_t| <= mu lam_n), else slide
    in the direction s = -sign(lam_t) the sticking force could not hold, else flight
    (lam_n < 0 sticking, or sliding). Sets the slide direction (work[W_CONTACT][C_SIGN])."""
    cs, lam = work[W_CONTACT], work[W_FORCE]
    sticking_force(y, P, work)
    if not lam[1] >= 0.0:
        return MODE_FLIGHT
    if abs(lam[0]) <= P[P_MU] * lam[1]:
        return MODE_STANCE
    cs[C_SIGN] = -1.0 if lam[0] > 0.0 else 1.0
    return sliding_or_flight(y, P, work, _TRUE)


@kernel
def pending(event, y, work):
    """A pending event: ``event`` (the FAILs EV_IMPACT_PULLS, EV_PAINLEVE, EV_IN_GROUND, the
    RESTART EV_SETTLE)
    fires at the next solve's start (its value is -|th1 - th1 there|, 0 at the start, < 0
    once it moves), so that a map (restart, reset) can end the run with that event's status
    and reason, and a step that starts in stance where the ground cannot hold the foot can
    switch mode at once."""
    cs = work[W_CONTACT]
    cs[C_PULL] = event
    cs[C_PULL_TH1] = y[2]


@kernel
def enter(mode, t, y, P, work, acc, from_rest):
    """Enter ``mode`` from the ground at time t: flight notes the lift-off time and starts
    on the ground exactly (``project_contact``); a slide from rest (``from_rest``: no slip
    velocity up to drift) starts with none, put on the side of its direction s by ulps so
    that the ``stick`` event starts at 0+. Returns the mode entered: the base ``mode``, or
    its double variant where the trailing foot is on the ground (C_TRAIL)."""
    J, cs = work[W_J], work[W_CONTACT]
    if mode == MODE_FLIGHT:
        acc[A_TLIFT] = t
        project_contact(y, P, J, _FALSE)
    elif mode == MODE_SLIDE:
        project_contact(y, P, J, from_rest)
        if from_rest:
            for _ in range(64):
                if cs[C_SIGN] * slip_velocity(y, P, J) >= 0.0:
                    break
                y[4] = np.nextafter(y[4], cs[C_SIGN] * np.inf)
    return with_trailing(mode, cs[C_TRAIL] != 0.0)


@kernel
def sliding_impulse(M, J, s, mu, mw):
    """mw = M^-1 (J_n - mu s J_t)^T, the velocity change per unit normal impulse of a
    sliding impact in the direction s; returns its normal and tangential rates
    (J_n mw, J_t mw)."""
    ms = mu * s
    free_accel(M, J[1, 0] - ms * J[0, 0], J[1, 1] - ms * J[0, 1], J[1, 2] - ms * J[0, 2],
               J[1, 3] - ms * J[0, 3], mw)
    return (J[1, 0] * mw[0] + J[1, 1] * mw[1] + J[1, 2] * mw[2] + J[1, 3] * mw[3],
            J[0, 0] * mw[0] + J[0, 1] * mw[1] + J[0, 2] * mw[2] + J[0, 3] * mw[3])


@kernel
def sticking_impulse(M, J, K, x, v):
    """The no-slip plastic impact from velocity v: the impulse KKT (``impulse_system``),
    x = [qd+; Lam_t; Lam_n]. Returns False for a singular system."""
    n = impulse_system(M, J, K, x, v, (0.0, 0.0, 0.0, 0.0), _FALSE)
    return gauss_solve(K, x, np.int64(n))  # (n folds to a literal 6: another copy)


@kernel
def impact_with_friction(M, J, K, x, qin, mu, out, mw):
    """The plastic impact of the foot with Jacobian J from velocity qin, into out.

    No slip first (``sticking_impulse``): accepted when its impulse Lam = (Lam_t, Lam_n) lies
    in the cone |Lam_t| <= mu Lam_n, or for any Lam when mu = inf. Else Routh's sliding
    impact, the normal impulse P as the impact's clock: sliding in s = sign(v_t-) (or
    -sign(Lam_t) without slip), qd(P) = qd- + P M^-1 (J_n - mu s J_t)^T, until the normal
    velocity J_n qd reaches 0 (plastic); if the slip v_t = J_t qd stops first, from there
    the no-slip impact if its impulse is in the cone, else sliding in the other direction.
    Returns (total normal impulse, s): s = 0 when the impact ends sticking; the impulse is
    < 0 for a pulling impact and NaN where sliding has no positive normal rate (Painleve)."""
    if not sticking_impulse(M, J, K, x, qin):
        for i in range(4):
            out[i] = np.nan
        return np.nan, 0.0
    lt, ln = x[4], x[5]
    if not mu < np.inf or (ln >= 0.0 and abs(lt) <= mu * ln):
        for i in range(4):
            out[i] = x[i]
        return ln, 0.0
    vt = 0.0
    for i in range(4):
        out[i] = qin[i]
        vt += J[0, i] * qin[i]
    s = (1.0 if vt > 0.0 else -1.0) if vt != 0.0 else (-1.0 if lt > 0.0 else 1.0)
    total = 0.0
    for phase in range(2):
        rn, rt = sliding_impulse(M, J, s, mu, mw)
        if not rn > 0.0:
            return np.nan, s
        vn = J[1, 0] * out[0] + J[1, 1] * out[1] + J[1, 2] * out[2] + J[1, 3] * out[3]
        vt = J[0, 0] * out[0] + J[0, 1] * out[1] + J[0, 2] * out[2] + J[0, 3] * out[3]
        pn = -vn / rn
        if phase == 1 or s * (vt + rt * pn) >= 0.0:
            break
        # the slip stops at P1 = -vt / rt, before the compression ends
        p1 = -vt / rt
        for i in range(4):
            out[i] += p1 * mw[i]
        total += p1
        # (a tuple, as in the first call: one compiled copy of sticking_impulse)
        if not sticking_impulse(M, J, K, x, (out[0], out[1], out[2], out[3])):
            return np.nan, s
        if x[5] >= 0.0 and abs(x[4]) <= mu * x[5]:
            for i in range(4):
                out[i] = x[i]
            return total + x[5], 0.0
        s = -1.0 if x[4] > 0.0 else 1.0
    for i in range(4):
        out[i] += pn * mw[i]
    return total + pn, s


@kernel
def lift_off(t, y, P, work, acc):
    """The normal force reached 0 (EV_LIFT_OFF_FLIGHT): into flight, the state unchanged (up to
    ``project_contact``'s drift correction)."""
    return enter(np.int64(MODE_FLIGHT), t, y, P, work, acc, _FALSE)


@kernel
def touchdown(t, y, P, work, acc):
    """The stance foot's lowest point reached the ground in flight (EV_TOUCHDOWN): the plastic
    impact at the current configuration (``impact_with_friction``), its kinetic loss into
    touchdown_loss, then the mode the ground allows (``contact_mode``). A pulling normal
    impulse leaves the state as it is and ends the run (impact_pulls)."""
    M, J, K, x, cs, qa, qb = (work[W_M], work[W_J], work[W_KKT], work[W_KKT_X], work[W_CONTACT],
                              work[W_V4A], work[W_V4B])
    th = y[2] - y[3] - _HALF_PI
    r, b = _radius(th, P[P_R1], P[P_R2])
    mass_matrix(y, r, b, P, M)
    contact_jacobian(y, r, b, P, J)
    qin = (y[4], y[5], y[6], y[7])
    ln, s = impact_with_friction(M, J, K, x, qin, P[P_MU], qa, qb)
    if not ln >= 0.0:
        pending(np.int64(EV_IMPACT_PULLS if ln < 0.0 else EV_PAINLEVE), y, work)
        return with_trailing(np.int64(MODE_FLIGHT), cs[C_TRAIL] != 0.0)
    e_in = kinetic(M, y[4:])
    for i in range(4):
        y[4 + i] = qa[i]
    acc[A_TDLOSS] += e_in - kinetic(M, y[4:])
    acc[A_NTOUCH] += 1.0
    acc[A_FLIGHT] += t - acc[A_TLIFT]
    if s != 0.0:
        cs[C_SIGN] = s
        return enter(sliding_or_flight(y, P, work, _FALSE), t, y, P, work, acc, _FALSE)
    return enter(contact_mode(y, P, work), t, y, P, work, acc, _TRUE)


@kernel
def slip_acceleration(y, J, Jdq, F):
    """d/dt v_slip = J_t qdd + Jdot_t qd at y, for the accelerations in F[0, 4:8]."""
    return (J[0, 0] * F[0, 4] + J[0, 1] * F[0, 5] + J[0, 2] * F[0, 6] + J[0, 3] * F[0, 7]
            + Jdq[0])


@kernel
def sliding_or_flight(y, P, work, from_rest):
    """Slide in the direction work[W_CONTACT][C_SIGN] when its normal force pushes, else flight. A
    slide from rest (``from_rest``) must accelerate the slip in its own direction
    (s dv_slip/dt > 0), else the other direction is tried; a slide with neither, or whose
    normal mobility is not positive (Painleve), is flight where the free motion lifts the
    foot off, else ends the run (``pending``)."""
    M, h, J, Jdq, cs, F, qa, qb, lam, W = (work[W_M], work[W_H], work[W_J], work[W_JDQ],
                                           work[W_CONTACT], work[W_ROW], work[W_V4A],
                                           work[W_V4B], work[W_FORCE], work[W_TRAILING])
    trail = cs[C_TRAIL] != 0.0
    mob = slide_flow(y, P, 0.0, cs[C_SIGN], M, h, J, Jdq, qa, qb, F, _ROW0, lam, W, trail)[1]
    if from_rest and cs[C_SIGN] * slip_acceleration(y, J, Jdq, F) < 0.0:
        cs[C_SIGN] = -cs[C_SIGN]
        mob = slide_flow(y, P, 0.0, cs[C_SIGN], M, h, J, Jdq, qa, qb, F, _ROW0, lam, W,
                         trail)[1]
        if cs[C_SIGN] * slip_acceleration(y, J, Jdq, F) < 0.0:
            mob = 0.0
    if not mob > SINGULAR_TOL:
        # Painleve: no slide is determined. Where the free motion lifts the foot off (its
        # normal acceleration J_n qdd_free + Jdot_n qd >= 0), flight is consistent (and a
        # slide, if any, is the other of two solutions): the compliant contact lifts off
        # there, its slide lasting O(1/kp) (benchmarks/painleve_penalty.py). Otherwise
        # neither flight nor a slide nor the stick is consistent: the run ends painleve.
        flight_flow(y, P, 0.0, M, h, J, Jdq, qa, F, _ROW0, lam, W, trail)
        a_n = J[1, 0] * F[0, 4] + J[1, 1] * F[0, 5] + J[1, 2] * F[0, 6] + J[1, 3] * F[0, 7] \
            + Jdq[1]
        if a_n >= 0.0:
            return MODE_FLIGHT
        pending(np.int64(EV_PAINLEVE), y, work)
        return MODE_SLIDE
    return MODE_SLIDE if lam[1] >= 0.0 else MODE_FLIGHT


@kernel
def start_slide(t, y, P, work, acc):
    """The sticking force reached the friction cone (EV_SLIP): slide in the direction
    s = -sign(lam_t) it cannot hold (or fly). Never back to stance here: at the located
    point the cone's margin is 0 up to rounding, and a stance restart could fire again at
    once."""
    J, cs, lam = work[W_J], work[W_CONTACT], work[W_FORCE]
    project_contact(y, P, J, _TRUE)
    sticking_force(y, P, work)
    cs[C_SIGN] = -1.0 if lam[0] > 0.0 else 1.0
    return enter(sliding_or_flight(y, P, work, _FALSE), t, y, P, work, acc, _TRUE)


@kernel
def end_slide(t, y, P, work, acc):
    """The slip velocity reached 0 (EV_STICK): stick when the sticking force is in the cone,
    else slide on in the direction it cannot hold (or fly)."""
    project_contact(y, P, work[W_J], _TRUE)
    return enter(contact_mode(y, P, work), t, y, P, work, acc, _TRUE)


@kernel
def restart(mode, i, t, y, p, work, acc):
    """A RESTART event's map (``restart_map``); the next solve integrates the piece of
    Eq. 4 its state is on (``piece_radius``)."""
    mode_next = restart_map(mode, i, t, y, p, work, acc)
    work[W_CONTACT][C_PIECE] = solve_piece(y, p)
    return mode_next


@kernel
def restart_map(mode, i, t, y, p, work, acc):
    """A kink (``kink_crossing``) or the release of a held ankle (``kink_release``); the
    contact modes' switches
    (``lift_off``, ``touchdown``, ``start_slide``, ``end_slide``); the trailing foot's
    release (anchored for its relaxation in the air, trailing.release) and touchdown (a
    massless foot: no impact): its contact time into acc."""
    W = work[W_TRAILING]
    work[W_CONTACT][C_TRAIL] = 1.0 if is_double(mode) else 0.0
    if i == EV_KINK_RELEASE_LO or i == EV_KINK_RELEASE_HI:
        kink_release(t, y, p, work, acc, np.int64(-1 if i == EV_KINK_RELEASE_LO else 1))
        return MODE_STANCE
    if mode == MODE_KINK and i != EV_SETTLE:
        # a lift-off, a slip or the trailing foot's touchdown ends the hold first
        kink_release(t, y, p, work, acc, np.int64(0))
    if i == EV_TRAILING_RELEASE:
        # its force fell to 0 continuously: the stance foot's mode goes on without it
        _tr.release(y, p, W)
        acc[A_TCT] += t - acc[A_TC0]
        acc[A_TC0] = np.nan
        return base_mode(mode)
    if i == EV_TRAILING_TOUCHDOWN:
        acc[A_TC0] = t
        if t > acc[A_T0]:  # (not the contact of a step started released: see step_begin)
            acc[A_TTD] += 1.0
        # its spring, relaxing in the air, outside the wheel's energy, joins it again
        acc[A_ETD] += _spring_potential(_tr.contact_angle(y[1], y[2], p), p[P_R1], p[P_R2],
                                        p[P_RD], p[P_K])
        return trailing_touchdown(mode, t, y, p, work, acc)
    if i == EV_LIFT_OFF_FLIGHT:
        return lift_off(t, y, p, work, acc)
    if i == EV_TOUCHDOWN:
        return touchdown(t, y, p, work, acc)
    if i == EV_SLIP:
        return start_slide(t, y, p, work, acc)
    if i == EV_STICK:
        return end_slide(t, y, p, work, acc)
    if i == EV_SETTLE:
        work[W_CONTACT][C_PULL] = 0.0
        return enter(contact_mode(y, p, work), t, y, p, work, acc, _TRUE)
    return kink_crossing(mode, i, t, y, p, work, acc)


@kernel
def kink_crossing(mode, i, t, y, p, work, acc):
    """The ankle crossed a kink (EV_KINK_0, EV_KINK_PI): the kink map with the mode's contact
    rows (``kink_map``), its loss and count into acc. A stopped ankle on the ground
    (stance) is held where both pieces are closed (mode kink: ``kink_side``), else goes
    into the open one. In flight and slide a stopped ankle goes on into the new piece (its
    flow decides); a slide's kink impulse that would pull leaves the ground (the flight
    map instead), one that would reverse the slip ends it sticking (the sticking map, then
    the mode the ground allows, ``contact_mode``)."""
    M, J, K, x, Mo, wm, cs = (work[W_M], work[W_J], work[W_KKT], work[W_KKT_X], work[W_MO],
                              work[W_WM], work[W_CONTACT])
    at = 0.0 if i == EV_KINK_0 else math.pi
    new_above = y[6] - y[7] > 0.0
    b = base_mode(mode)  # the stance foot's contact (the trailing foot's force is no impulse)
    nc = 0 if b == MODE_FLIGHT else (1 if b == MODE_SLIDE else 2)
    ms = p[P_MU] * cs[C_SIGN] if b == MODE_SLIDE else 0.0
    y0 = (y[4], y[5], y[6], y[7], y[2], y[3])
    loss, stopped = kink_map(y, at, p, M, J, K, x, wm, Mo, np.int64(nc), ms)
    mode_next = mode
    if b == MODE_SLIDE:
        pull = not x[4] >= 0.0
        reverse = cs[C_SIGN] * slip_velocity(y, p, J) < 0.0
        if pull or reverse:
            for j in range(4):
                y[4 + j] = y0[j]
            y[2], y[3] = y0[4], y0[5]
            loss, stopped = kink_map(y, at, p, M, J, K, x, wm, Mo, np.int64(0 if pull else 2),
                                     0.0)
            if pull:
                acc[A_TLIFT] = t
                mode_next = with_trailing(np.int64(MODE_FLIGHT), is_double(mode))
            else:
                mode_next = enter(contact_mode(y, p, work), t, y, p, work, acc, _TRUE)
    acc[A_KLOSS] += loss
    acc[A_NKINK] += 1.0
    if stopped and mode == MODE_STANCE:
        side = kink_side(y, p, M, work[W_H], J, work[W_JDQ], K, x, new_above)
        if side == 0:
            acc[A_KS0] = t
            return MODE_KINK
        move_to_side(y, at, side > 0)
    return mode_next


@kernel
def trailing_touchdown(mode, t, y, P, work, acc):
    """The mode after the trailing foot touched down (no impact: it is massless). Without
    flight contact, double support. With it, its force joins the wheel's, so the stance
    foot's mode is decided again with it: sticking, sliding or in the air, each with the
    trailing foot on the ground (its force is positive there and may lift the stance foot
    or push it out of the cone)."""
    if P[P_FLIGHT] == 0.0:
        return MODE_DOUBLE
    work[W_CONTACT][C_TRAIL] = 1.0
    b = base_mode(mode)
    if b == MODE_STANCE:
        return enter(contact_mode(y, P, work), t, y, P, work, acc, _TRUE)
    if b == MODE_SLIDE:
        return enter(sliding_or_flight(y, P, work, _FALSE), t, y, P, work, acc, _FALSE)
    return MODE_DOUBLE_FLIGHT


@kernel
def reset(mode, i, t, ym, p, work, acc, yp):
    """Heel strike (``impact``); its loss into acc. With flight contact: a heel strike in
    flight closes the flight time; an impulse outside the friction cone is the sliding
    impact (``impact_with_friction``), a pulling one ends the run at the next step's start
    (impact_pulls); the next step starts in the mode the ground allows (``contact_mode``).
    With trailing = "contact" the next step begins in double support when the ground
    pushes on the new trailing foot (the old stance foot, on the ground in its shape at
    the impact), else with it released; with flight contact the stance foot's mode is then
    decided with the trailing foot's force, and after a heel strike in flight the old
    stance foot is released in the air in its shape (``trailing.release_at``)."""
    M, J, K, x, W, cs = (work[W_M], work[W_J], work[W_KKT], work[W_KKT_X], work[W_TRAILING],
                         work[W_CONTACT])
    acc[A_LOSS] = impact(ym, p, M, J, K, x, yp)
    cs[C_TRAIL] = 0.0
    if p[P_TRAILING] != 0.0:
        if base_mode(mode) == MODE_FLIGHT:
            # a heel strike in flight: the old stance foot is in the air, in its shape
            _tr.release_at(yp, p, W, ym[2] - ym[3] - _HALF_PI)
        else:
            _tr.trailing_state(yp, p, W)
            # (a contact shape not found: the flow says non_finite)
            cs[C_TRAIL] = 0.0 if W[_tr.T_LAM] <= 0.0 else 1.0
        if p[P_FLIGHT] == 0.0:
            return MODE_DOUBLE if cs[C_TRAIL] != 0.0 else MODE_STANCE
    if p[P_FLIGHT] == 0.0:
        return MODE_STANCE
    return heel_strike_contact(mode, t, ym, p, work, acc, yp)


@kernel
def heel_strike_contact(mode, t, ym, P, work, acc, yp):
    """The contact part of ``reset`` (flight contact). ``impact`` left its M, J_I and
    solution (x = [qd+; Lam]) in work; a lock row (locked ankle) is refused by Params."""
    M, J, K, x, cs, qa, qb = (work[W_M], work[W_J], work[W_KKT], work[W_KKT_X], work[W_CONTACT],
                              work[W_V4A], work[W_V4B])
    if base_mode(mode) == MODE_FLIGHT:
        acc[A_FLIGHT] += t - acc[A_TLIFT]
        acc[A_HSF] = 1.0
    rest = True
    mu = P[P_MU]
    if mu < np.inf and not (x[5] >= 0.0 and abs(x[4]) <= mu * x[5]):
        qin = (ym[4], ym[5], ym[6], ym[6] if P[P_RIGID] != 0.0 else ym[7])
        ln, s = impact_with_friction(M, J, K, x, qin, mu, qa, qb)
        e_in = 0.0
        e_out = 0.0
        for i in range(4):
            yp[4 + i] = qa[i]
            for j in range(4):
                e_in += qin[i] * M[i, j] * qin[j]
                e_out += qa[i] * M[i, j] * qa[j]
        acc[A_LOSS] = 0.5 * (e_in - e_out)
        if not ln >= 0.0:
            pending(np.int64(EV_IMPACT_PULLS if ln < 0.0 else EV_PAINLEVE), yp, work)
            return MODE_STANCE
        if s == 0.0:
            mode_next = contact_mode(yp, P, work)
        else:
            cs[C_SIGN] = s
            rest = False
            mode_next = sliding_or_flight(yp, P, work, _FALSE)
    elif not x[5] >= 0.0:
        pending(np.int64(EV_IMPACT_PULLS), yp, work)
        return MODE_STANCE
    else:
        mode_next = contact_mode(yp, P, work)
    mode_next = enter(mode_next, t, yp, P, work, acc, rest)
    # a sliding heel strike leaves a slip velocity that the section (th1, th1d, th2d)
    # does not hold: the record says so
    acc[A_VPLUS] = slip_velocity(yp, P, J) if base_mode(mode_next) == MODE_SLIDE else 0.0
    return mode_next


@kernel
def stance_energy(y, P, M):
    """T + V_g + V_s of a stance state on its own piece [J]."""
    th = y[2] - y[3] - _HALF_PI
    r, b = _radius(th, P[P_R1], P[P_R2])
    mass_matrix(y, r, b, P, M)
    return kinetic(M, y[4:]) + potential(y, r, P) + _spring_potential(
        th, P[P_R1], P[P_R2], P[P_RD], P[P_K])


@kernel
def wheel_energy(mode, y, P, M, W):
    """``stance_energy``, plus in double support the trailing foot's spring V_s(th_t) [J]."""
    e = stance_energy(y, P, M)
    if is_double(mode):
        th = _tr.contact_angle(y[1], y[2], P)
        e += _spring_potential(th, P[P_R1], P[P_R2], P[P_RD], P[P_K])
    return e


@kernel
def step_begin(mode, t, y, p, work, acc):
    """The step's extremes, its start energy E0 and scale E_ref = T + (m + mf) g l, and the
    step start as the first candidate of t2 and t_pe_peak."""
    Mo = work[W_MO]
    # the step's heel strike came in flight (read before the step's records are reset):
    # the reset released the trailing foot in the air already
    struck_in_flight = acc[A_HSF] == 1.0
    work[W_CONTACT][C_TRAIL] = 1.0 if is_double(mode) else 0.0
    acc[A_RMIN] = acc[A_THMIN] = acc[A_NMIN] = np.inf
    acc[A_RMAX] = acc[A_THMAX] = acc[A_FRIC] = -np.inf
    acc[A_GAP] = acc[A_VEL] = acc[A_VELR] = 0.0
    acc[A_E_START] = wheel_energy(mode, y, p, Mo, work[W_TRAILING])
    acc[A_E_REF] = kinetic(Mo, y[4:]) + (p[0] + p[1]) * math.sqrt(p[6] * p[6] + p[7] * p[7]) \
        * p[5]
    acc[A_NKINK] = 0.0
    acc[A_KLOSS] = 0.0
    acc[A_T1] = np.nan
    r0 = _radius(y[2] - y[3] - _HALF_PI, p[P_R1], p[P_R2])[0]
    acc[A_BEST_R], acc[A_BEST_R_T], acc[A_BEST_R_IDX] = r0, t, 0.0
    acc[A_BEST_V] = potential(y, r0, p)
    acc[A_BEST_V_T] = t
    acc[A_TLIFT] = t
    acc[A_FLIGHT] = acc[A_NTOUCH] = acc[A_HSF] = acc[A_SLIP] = acc[A_FWORK] = 0.0
    acc[A_TDLOSS] = acc[A_DAMP] = acc[A_VPLUS] = 0.0
    acc[A_TPREV] = t
    acc[A_PDAMP] = acc[A_PSLIP] = acc[A_PFRIC] = 0.0
    # a stance start (the paper's, a step map's section state) that the ground cannot hold
    if p[P_FLIGHT] != 0.0 and base_mode(mode) == MODE_STANCE \
            and work[W_CONTACT][C_PULL] == 0.0 and contact_mode(y, p, work) != MODE_STANCE:
        pending(np.int64(EV_SETTLE), y, work)
    # a designed foot (legs th1 - j alpha, j = 2 .. N-2) inside the ground already: the
    # scuff finds only a crossing from above, and within the step the feet move
    # continuously, so this check and the scuff see every accepted point; it ends the run
    # (scuffing) at the step's start, unless a failure is pending already
    cp = work[W_CONTACT][C_PULL]
    if (cp == 0.0 or cp == EV_SETTLE) and others_height(y, p, work[W_TRIG]) < 0.0:
        pending(np.int64(EV_IN_GROUND), y, work)
    # the trailing foot: the snap's defect (its designed shape's depth), its contact
    acc[A_TPEN] = max(0.0, -_foot_height(y[1], y[2] + p[P_ALPHA], p[5], p[P_RD], p[P_THD]))
    acc[A_TCT] = acc[A_TTD] = acc[A_ETD] = 0.0
    acc[A_TC0] = t if is_double(mode) else np.nan
    acc[A_T0] = t
    acc[A_KST] = 0.0
    acc[A_KS0] = np.nan
    work[W_CONTACT][C_PIECE] = solve_piece(y, p)
    if not is_double(mode) and p[P_TRAILING] != 0.0 and not struck_in_flight:
        # released at the step's start, in its contact shape (a run's first step, or the
        # ground pulled at the heel strike): where the ground pushes, the foot touches down
        # at once (its air height falls through 0 at the start) and the step is the one a
        # heel strike in double support begins
        _tr.release(y, p, work[W_TRAILING])


@kernel(inline=True)
def note_shape(y, P, acc):
    """Fold the ankle angle and radius at y into the step's extremes; returns (r, dr/dth)."""
    th = y[2] - y[3] - _HALF_PI
    rr, b = _radius(th, P[P_R1], P[P_R2])
    acc[A_RMIN] = min(acc[A_RMIN], rr)
    acc[A_RMAX] = max(acc[A_RMAX], rr)
    acc[A_THMIN] = min(acc[A_THMIN], th)
    acc[A_THMAX] = max(acc[A_THMAX], th)
    return rr, b


@kernel(inline=True)
def note_constraint(y, r, b, P, J, tc, acc, projected):
    """Fold the contact residuals at an accepted point (radius r, dr/dth b) into the step's
    maxima: |gap| and |J qd| / (l |th1d| + sqrt(g l)); at a located point that a map
    projects next the velocity is the interpolant's: it counts a tenth, and not in the
    absolute maximum. (The angles' cos/sin from the trig cache tc; gap and J before any
    store into acc. The relative gap is max |gap| / l, ``step_check``: a rounded division
    by l > 0 is monotone, so it is the maximum of |gap| / l, without a division per point.)"""
    tr = trig(y, tc)
    gap = abs(y[1] - P[5] * tr[0] - r * tr[2] - r)
    _contact_jacobian_trig(tr, r, b, P, J)
    acc[A_GAP] = max(acc[A_GAP], gap)
    v = 0.0
    for i in range(2):
        vi = abs(J[i, 0] * y[4] + J[i, 1] * y[5] + J[i, 2] * y[6] + J[i, 3] * y[7])
        v = max(v, vi)
    rel = v / (P[5] * abs(y[6]) + velocity_scale(P, tc))
    if projected:
        acc[A_VELR] = max(acc[A_VELR], 0.1 * rel)
    else:
        acc[A_VEL] = max(acc[A_VEL], v)
        acc[A_VELR] = max(acc[A_VELR], rel)


@kernel
def note_free_constraint(mode, y, r, b, P, J, tc, acc, projected):
    """The constraint residuals where the stance foot is not held sticking: sliding, the
    gap |gap| and the normal contact velocity |J_n qd| (the one row that holds), in flight
    the depth -gap of the foot below the ground where it is below (the touchdown event
    stops the flight at 0; a foot found inside the ground is a failure). Folded as
    ``note_constraint`` folds them."""
    tr = trig(y, tc)
    gap = y[1] - P[5] * tr[0] - r * tr[2] - r
    if base_mode(mode) == MODE_FLIGHT:
        acc[A_GAP] = max(acc[A_GAP], -gap)
        return
    acc[A_GAP] = max(acc[A_GAP], abs(gap))
    _contact_jacobian_trig(tr, r, b, P, J)
    v = abs(J[1, 0] * y[4] + J[1, 1] * y[5] + J[1, 2] * y[6] + J[1, 3] * y[7])
    rel = v / (P[5] * abs(y[6]) + velocity_scale(P, tc))
    if projected:
        acc[A_VELR] = max(acc[A_VELR], 0.1 * rel)
    else:
        acc[A_VEL] = max(acc[A_VEL], v)
        acc[A_VELR] = max(acc[A_VELR], rel)


@kernel(inline=True)
def note_point(mode, t, y, aux, p, work, acc, projected):
    """An accepted point: its shape, its ground force (min normal, max |tangential/normal|)
    and its constraint residuals."""
    J, tc = work[W_J], work[W_TRIG]  # first: see rimless.hybrid.jit.kernel
    r, b = note_shape(y, p, acc)
    if mode == MODE_STANCE or mode == MODE_DOUBLE or mode == MODE_KINK:  # sticking
        acc[A_NMIN] = min(acc[A_NMIN], aux[1])
        fr = abs(aux[0] / aux[1])
        if fr > acc[A_FRIC]:
            acc[A_FRIC] = fr
        note_constraint(y, r, b, p, J, tc, acc, projected)
    else:
        note_free_constraint(mode, y, r, b, p, J, tc, acc, projected)
    note_contact(mode, t, y, aux, b, p, J, acc)


@kernel(inline=True)
def note_contact(mode, t, y, aux, b, p, J, acc):
    """The contact modes' integrals, by the trapezoidal rule over the accepted points
    (a restart's two points at one time add nothing; b = dr/dth at y): damping loss
    int c |b| thdot^2 dt, slip distance int |v_slip| dt and friction work
    int mu lam_n |v_slip| dt (slide only); the normal force's minimum in slide."""
    thd = y[6] - y[7]
    pd = 0.0 if p[P_LOCKED] != 0.0 else p[P_C] * abs(b) * thd * thd
    ps, pf = 0.0, 0.0
    if mode == MODE_SLIDE or mode == MODE_DOUBLE_SLIDE:
        ps = abs(slip_velocity(y, p, J))
        pf = p[P_MU] * max(aux[1], 0.0) * ps  # lam_n < 0 only by rounding at a lift-off
        acc[A_NMIN] = min(acc[A_NMIN], aux[1])
    dt = 0.5 * (t - acc[A_TPREV])
    acc[A_DAMP] += dt * (pd + acc[A_PDAMP])
    acc[A_SLIP] += dt * (ps + acc[A_PSLIP])
    acc[A_FWORK] += dt * (pf + acc[A_PFRIC])
    acc[A_TPREV], acc[A_PDAMP], acc[A_PSLIP], acc[A_PFRIC] = t, pd, ps, pf


@kernel
def note_marker(mode, i, t, y, p, work, acc):
    """t1 (the first upward th1 = 0), an interior extremum of r (ankle rate 0) and a peak of
    the gravity potential (dV_g/dt = 0 from above)."""
    if i == EV_TH1_ZERO:
        if acc[A_T1] != acc[A_T1]:
            acc[A_T1] = t
    elif i == EV_ANKLE_RATE:
        rr = note_shape(y, p, acc)[0]
        if rr > acc[A_BEST_R]:
            acc[A_BEST_R], acc[A_BEST_R_T], acc[A_BEST_R_IDX] = rr, t, 1.0
    else:  # EV_PE_RATE
        rr = _radius(y[2] - y[3] - _HALF_PI, p[P_R1], p[P_R2])[0]
        v = potential(y, rr, p)
        if v > acc[A_BEST_V]:
            acc[A_BEST_V], acc[A_BEST_V_T] = v, t


@kernel
def step_check(mode, t, y, p, work, acc, constraint_tol, energy_tol):
    """0: the contact gap exceeded constraint_tol l; 1: the contact velocity exceeded
    constraint_tol (l |th1dot| + sqrt(g l)); 2: E(end) - E(start) > energy_tol E_ref (E with
    the trailing foot's spring while it is on the ground, less what its touchdowns brought
    in); -1."""
    if acc[A_GAP] / p[5] > constraint_tol:
        return 0
    if acc[A_VELR] > constraint_tol:
        return 1
    if wheel_energy(mode, y, p, work[W_MO], work[W_TRAILING]) - acc[A_E_START] - acc[A_ETD] > \
            energy_tol * acc[A_E_REF]:
        return 2
    return -1


@kernel
def step_end(mode, t, ym, yp, p, work, acc, rec, row):
    """The step's records (SPEC.records). The impact point is the last candidate for the
    maxima of r (t2, flagged ``t2_boundary`` when a boundary wins) and of V_g (t_pe_peak);
    stance_energy_change = E(y-) - E(step start) [J]."""
    rr = _radius(ym[2] - ym[3] - _HALF_PI, p[P_R1], p[P_R2])[0]
    if rr > acc[A_BEST_R]:
        acc[A_BEST_R], acc[A_BEST_R_T], acc[A_BEST_R_IDX] = rr, t, 2.0
    vv = potential(ym, rr, p)
    if vv > acc[A_BEST_V]:
        acc[A_BEST_V], acc[A_BEST_V_T] = vv, t
    rec[row, R_R_MIN] = acc[A_RMIN]
    rec[row, R_R_MAX] = acc[A_RMAX]
    rec[row, R_TH_MIN] = acc[A_THMIN]
    rec[row, R_TH_MAX] = acc[A_THMAX]
    rec[row, R_OFF_LINEAR] = 1.0 if (acc[A_THMIN] <= 0.0 or acc[A_THMAX] > math.pi) else 0.0
    rec[row, R_NORMAL_FORCE_MIN] = acc[A_NMIN]
    rec[row, R_FRICTION_RATIO_MAX] = acc[A_FRIC]
    rec[row, R_T1] = acc[A_T1]
    rec[row, R_T2] = acc[A_BEST_R_T]
    rec[row, R_T2_BOUNDARY] = 1.0 if acc[A_BEST_R_IDX] != 1.0 else 0.0
    rec[row, R_T_PE_PEAK] = acc[A_BEST_V_T]
    rec[row, R_IMPACT_LOSS] = acc[A_LOSS]
    rec[row, R_KINKS] = acc[A_NKINK]
    rec[row, R_KINK_LOSS] = acc[A_KLOSS]
    rec[row, R_CONSTRAINT_GAP_MAX] = acc[A_GAP]
    rec[row, R_CONSTRAINT_VELOCITY_MAX] = acc[A_VEL]
    rec[row, R_STANCE_ENERGY_CHANGE] = (wheel_energy(mode, ym, p, work[W_MO], work[W_TRAILING])
                                        - acc[A_E_START])
    tc = acc[A_TCT]
    if acc[A_TC0] == acc[A_TC0]:  # the heel strike came in double support
        tc += t - acc[A_TC0]
    rec[row, R_TRAILING_CONTACT_TIME] = tc
    # (the heel strike came with the ankle held at a kink: its hold so far)
    rec[row, R_KINK_HOLD_TIME] = acc[A_KST] + (t - acc[A_KS0] if mode == MODE_KINK else 0.0)
    rec[row, R_TRAILING_PENETRATION] = acc[A_TPEN]
    rec[row, R_TRAILING_TOUCHDOWNS] = acc[A_TTD]
    rec[row, R_FLIGHT_TIME] = acc[A_FLIGHT]
    rec[row, R_TOUCHDOWNS] = acc[A_NTOUCH]
    rec[row, R_HEEL_STRIKE_IN_FLIGHT] = acc[A_HSF]
    rec[row, R_SLIP_DISTANCE] = acc[A_SLIP]
    rec[row, R_FRICTION_WORK] = acc[A_FWORK]
    rec[row, R_TOUCHDOWN_LOSS] = acc[A_TDLOSS]
    rec[row, R_DAMPING_LOSS] = acc[A_DAMP]
    rec[row, R_SLIP_VELOCITY_PLUS] = acc[A_VPLUS]


@kernel(inline=True)
def step_length(y_start, ym, p):
    """Distance walked along the slope [m]: the hub's x."""
    return ym[0] - y_start[0]
