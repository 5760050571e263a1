"""Compiled hybrid integrator (numba): the whole simulation loop in nopython code.

It mirrors the reference path step by step: scipy's RK45 (Dormand-Prince 5(4), RMS error
norm, the same step-size controller and initial-step selection, a fresh initial step after
every impact), events located with Brent's method on the same quartic dense-output
interpolant, the same impact map and the same per-step records. The stance terms are the
generated functions of ``rimless.models.compliant._generated`` (one source of truth), compiled here with
parameters as runtime inputs, so nothing recompiles when a parameter changes.

Nothing is allocated inside the integration loop: all work arrays are made once per run;
the record buffers grow by doubling when full.

On-disk cache: see ``_cache`` (a private folder keyed by a hash of every source).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

from rimless.models.compliant import _generated as _gen
from rimless.models.compliant import model as _compliant
from rimless.hybrid._cache import numba_cache


# ---- layout of the runtime inputs ------------------------------------------------------
# P: model parameters. 0..7 are the generated functions' vector (see PARAM_NAMES).
P_R1, P_R2, P_RD, P_K, P_C, P_ALPHA, P_B, P_THD, P_LEGS = 8, 9, 10, 11, 12, 13, 14, 15, 16
P_LOCKED, P_POST, P_RIGID, P_UNILATERAL, P_KINKS, P_BAUMGARTE, P_BETA = (
    17, 18, 19, 20, 21, 22, 23)
P_CA, P_SA = 24, 25  # cos(alpha), sin(alpha)
NP = 26
# S: solver settings.
S_RTOL, S_ATOL, S_MAX_STEP, S_MAX_STEP_TIME, S_MAX_STEPS, S_T_END, S_TRANSIENT, \
    S_STEPS_NEEDED, S_MAX_EXTENSION, S_DENSE_DT, S_MAX_SUBSTEPS, S_CONSTRAINT_TOL, \
    S_ENERGY_TOL = range(13)
NS = 13

# Status codes (order of rimless.hybrid.status.Status) and end codes: how an ``ok`` run ended, or
# the detail of a failure (a non-finite first derivative, which constraint check failed).
ST_OK, ST_FELL_BACK, ST_NO_IMPACT, ST_BAD_START, ST_SCUFFING, ST_NON_FINITE, ST_LIFT_OFF, \
    ST_SOLVER_FAILED, ST_CONSTRAINT_ERROR, ST_STALLED = range(10)
END_T_END, END_BUDGET, END_EXTENDED, END_FAILED_START_NONFINITE, END_NONFINITE_RHS, \
    END_CHECK = range(6)  # END_CHECK + i: check i of rimless.hybrid.reasons.CONSTRAINT_CHECKS

# Events, in the order of the reference path: the guard, then CompliantWheel.events.
EV_GUARD, EV_FELL, EV_SCUFF, EV_TH1, EV_ANKLE, EV_PE, EV_LIFT, EV_KINK0, EV_KINKPI = range(9)
NEV = 9
_EV_DIR = np.array([-1.0, -1.0, -1.0, 1.0, 0.0, -1.0, -1.0, 0.0, 0.0])
# 0 marker, 1 impact, 2 failure, 3 restart
_EV_KIND = np.array([1, 2, 2, 0, 0, 0, 2, 3, 3])
_EV_STATUS = np.array([0, ST_FELL_BACK, ST_SCUFFING, 0, 0, 0, ST_LIFT_OFF, 0, 0])

# Per-step record columns.
R_T, R_T_START, R_PERIOD, R_LENGTH, R_SPEED = 0, 1, 2, 3, 4
R_YM, R_YP = 5, 13
R_RMIN, R_RMAX, R_THMIN, R_THMAX, R_OFF, R_NMIN, R_FRIC, R_T1, R_T2, R_T2B, R_TPE, \
    R_LOSS, R_KINKS, R_KLOSS, R_GAP, R_VEL, R_DE = range(21, 38)
NREC = 38
RECORD_COLUMNS = {"t": R_T, "t_start": R_T_START, "step_period": R_PERIOD,
                  "step_length": R_LENGTH, "step_speed": R_SPEED, "r_min": R_RMIN,
                  "r_max": R_RMAX, "th_min": R_THMIN, "th_max": R_THMAX, "off_linear": R_OFF,
                  "normal_force_min": R_NMIN, "friction_ratio_max": R_FRIC, "t1": R_T1,
                  "t2": R_T2, "t2_boundary": R_T2B, "t_pe_peak": R_TPE, "impact_loss": R_LOSS,
                  "kinks": R_KINKS, "kink_loss": R_KLOSS, "constraint_gap_max": R_GAP,
                  "constraint_velocity_max": R_VEL, "stance_energy_change": R_DE}

# Dormand-Prince 5(4) tableau and scipy's quartic dense output (the optimum c6 variant).
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]])
_B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
_P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
     701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423]])
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_EPS = float(np.finfo(float).eps)
_HALF_PI = 0.5 * math.pi

with numba_cache() as CACHE_DIR:  # the keyed cache folder, or None: no caching
    def _jit(f):
        return numba.njit(cache=CACHE_DIR is not None, error_model="numpy", nogil=True)(f)

    def _jit_inline(f):
        # numba-level inlining: a call with many array arguments costs more than the small
        # functions on the hot path themselves.
        return numba.njit(cache=CACHE_DIR is not None, error_model="numpy", nogil=True,
                          inline="always")(f)

    stance_terms = _jit_inline(_gen.stance_terms)
    mass_matrix = _jit(_gen.mass_matrix)
    contact_jacobian = _jit(_gen.contact_jacobian)
    potential = _jit(_gen.potential)
    potential_gradient = _jit(_gen.potential_gradient)
    radius_inertia = _jit(_gen.radius_inertia)

    radius = _jit_inline(_compliant.radius)  # Eq. 4, the reference path's own function
    spring_potential = _jit(_compliant.spring_potential)

    @_jit_inline
    def foot_height(z, th_leg, P):
        """Lowest point of a designed-shape foot on the leg at th_leg [m]."""
        return z - P[5] * math.cos(th_leg) - P[P_RD] * math.sin(th_leg - P[P_THD]) - P[P_RD]

    @_jit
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

    @_jit_inline
    def stance(y, P, M, h, J, Jdq, F, row, lam):
        """Stance accelerations qdd and ground force lam = (tangential, normal).

        The same KKT system as the reference path, [M, -A^T; A, 0][qdd; lam] =
        [S u - h; -Adot qd], solved by hand through its structure: the contact Jacobian is
        J = [I2 | G] (the contact moves with the hub), so qdd_xz = -G a - c with
        a = (th1dd, th2dd) and c = Jdq (+ Baumgarte terms); rows x, z of the equations of
        motion give lam = (M qdd + h)_xz, and the angle rows minus G^T times them leave
        (R_a - R_xz G) a = G^T h_xz - h_a + (S u)_a + R_xz c, R = M_a - G^T M_xz (2 x 2).
        A locked ankle adds a1 - a2 = -c3; summing the angle rows removes its reaction.
        The accelerations go to F[row, 4:8] (a row index, not a row view: creating views on
        the hot path costs more than the solve). Returns False for a singular system."""
        th = y[2] - y[3] - _HALF_PI
        thd = y[6] - y[7]
        r, b = radius(th, P[P_R1], P[P_R2])
        stance_terms(y, r, b, P, M, h, J, Jdq)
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

    @_jit_inline
    def rhs(y, P, M, h, J, Jdq, lam, F, row):
        """Flow F[row] = [qd, qdd]; also leaves the ground force in lam."""
        stance(y, P, M, h, J, Jdq, F, row, lam)
        for i in range(4):
            F[row, i] = y[4 + i]

    @_jit_inline
    def scuff_value(y, P):
        """min of foot_height over the trailing leg (th1 + alpha) and legs th1 - j alpha,
        j = 2 .. N-2: the angle sums are expanded (leg angles by rotation recurrence) so that
        two trigonometric pairs serve every leg."""
        l, rd = P[5], P[P_RD]
        ca, sa = P[P_CA], P[P_SA]
        c1, s1 = math.cos(y[2]), math.sin(y[2])
        cd, sd = math.cos(y[2] - P[P_THD]), math.sin(y[2] - P[P_THD])
        g = y[1] - l * (c1 * ca - s1 * sa) - rd * (sd * ca + cd * sa) - rd
        cj, sj = ca, sa
        for j in range(2, int(P[P_LEGS]) - 1):
            cj, sj = cj * ca - sj * sa, sj * ca + cj * sa
            g = min(g, y[1] - l * (c1 * cj + s1 * sj) - rd * (sd * cj - cd * sj) - rd)
        return g

    @_jit_inline
    def event_value(i, y, P, tmp4):
        """Value of event i at state y (the reference path's functions). The lift-off event
        needs a stance solve and lives in ``lift_value``; keeping it out of this function
        keeps the per-step event evaluation small enough to inline."""
        if i == EV_GUARD:
            return foot_height(y[1], y[2] - P[P_ALPHA], P)
        if i == EV_FELL:
            return y[6]
        if i == EV_SCUFF:
            return scuff_value(y, P)
        if i == EV_TH1:
            return y[2]
        if i == EV_ANKLE:
            return y[6] - y[7]
        if i == EV_PE:
            r, b = radius(y[2] - y[3] - _HALF_PI, P[P_R1], P[P_R2])
            potential_gradient(y, r, b, P, tmp4)
            return tmp4[0] * y[4] + tmp4[1] * y[5] + tmp4[2] * y[6] + tmp4[3] * y[7]
        at = 0.0 if i == EV_KINK0 else math.pi
        return y[2] - y[3] - _HALF_PI - at

    @_jit
    def lift_value(y, P, M, h, J, Jdq, F1, lam):
        """Normal ground force at y (the unilateral-contact event)."""
        stance(y, P, M, h, J, Jdq, F1, 0, lam)
        return lam[1]

    @_jit
    def any_event(i, y, P, M, h, J, Jdq, F1, lam, tmp4):
        if i == EV_LIFT:
            return lift_value(y, P, M, h, J, Jdq, F1, lam)
        return event_value(i, y, P, tmp4)

    @_jit_inline
    def dense_eval(t, t_old, hstep, y_old, Q, out):
        """scipy's RkDenseOutput: y = h Q [x, x^2, x^3, x^4] + y_old, x = (t - t_old)/h."""
        xx = (t - t_old) / hstep
        p0 = xx
        p1 = p0 * xx
        p2 = p1 * xx
        p3 = p2 * xx
        for i in range(8):
            out[i] = hstep * (Q[i, 0] * p0 + Q[i, 1] * p1 + Q[i, 2] * p2 + Q[i, 3] * p3) \
                + y_old[i]

    @_jit
    def rms_norm(v, n):
        s = 0.0
        for i in range(n):
            s += v[i] * v[i]
        return math.sqrt(s) / math.sqrt(n)

    @_jit
    def brent_event(i, a, b, fa, fb, t_old, hstep, y_old, Q, P, M, h, J, Jdq, F1, lam,
                    tmp4, ybuf):
        """Root of event i on the dense output in [a, b] (fa, fb its values at the ends):
        Brent's method with xtol = rtol = 4 eps, as scipy's brentq in solve_ivp."""
        xtol = 4 * _EPS
        rtol = 4 * _EPS
        xpre, xcur, fpre, fcur = a, b, fa, fb
        xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
        if fpre == 0.0:
            return xpre
        if fcur == 0.0:
            return xcur
        for _ in range(100):
            if fpre != 0.0 and fcur != 0.0 and (math.copysign(1.0, fpre) != math.copysign(1.0, fcur)):
                xblk, fblk = xpre, fpre
                spre = scur = xcur - xpre
            if abs(fblk) < abs(fcur):
                xpre, xcur, xblk = xcur, xblk, xcur
                fpre, fcur, fblk = fcur, fblk, fcur
            delta = (xtol + rtol * abs(xcur)) / 2
            sbis = (xblk - xcur) / 2
            if fcur == 0.0 or abs(sbis) < delta:
                return xcur
            if abs(spre) > delta and abs(fcur) < abs(fpre):
                if xpre == xblk:
                    stry = -fcur * (xcur - xpre) / (fcur - fpre)
                else:
                    dpre = (fpre - fcur) / (xpre - xcur)
                    dblk = (fblk - fcur) / (xblk - xcur)
                    stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
                if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
                    spre, scur = scur, stry
                else:
                    spre, scur = sbis, sbis
            else:
                spre, scur = sbis, sbis
            xpre, fpre = xcur, fcur
            if abs(scur) > delta:
                xcur += scur
            else:
                xcur += delta if sbis > 0 else -delta
            dense_eval(xcur, t_old, hstep, y_old, Q, ybuf)
            fcur = any_event(i, ybuf, P, M, h, J, Jdq, F1, lam, tmp4)
        return xcur

    @_jit
    def kinetic(M, qd):
        s = 0.0
        for i in range(4):
            for j in range(4):
                s += qd[i] * M[i, j] * qd[j]
        return 0.5 * s

    @_jit_inline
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

    @_jit
    def impact(ym, P, M, J, K, x, yp):
        """Impulse KKT [M, -A^T; A, 0][qd+; Lam] = [M qd_in; 0] and relabel (Eqs. 15-19).
        Returns the kinetic loss measured with the impact's M."""
        alpha = P[P_ALPHA]
        yp[0] = ym[0]
        yp[1] = ym[1]
        yp[2] = ym[2] - alpha
        yp[3] = ym[2] - alpha - _HALF_PI - P[P_THD]
        contact_jacobian(yp[:4], P[P_RD], P[P_B], P, J)
        if P[P_POST] != 0.0:
            mass_matrix(yp[:4], P[P_RD], P[P_B], P, M)
        else:
            r, b = radius(ym[2] - ym[3] - _HALF_PI, P[P_R1], P[P_R2])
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

    @_jit
    def move_to_side(y, at, above):
        """Move th2 by as few ulps as needed for th to lie strictly above/below ``at``
        (CompliantWheel's _move_to_side; at most 64 ulps, and never for a NaN angle)."""
        for _ in range(64):
            th = y[2] - y[3] - _HALF_PI
            if (th > at) if above else (th < at):
                break
            y[3] = np.nextafter(y[3], -np.inf if above else np.inf)

    @_jit
    def kink_map(y, at, P, M, J, K, x, wm, Mo):
        """CompliantWheel.kink_map in place on y (moved to the old side first, which the
        caller records): impulse KKT [M(b_n), -J_n^T (, -S); J_n (; S^T), 0][qd+; Lam] =
        [M(b_n) qd- + (b_o - b_n) thd- (w + b_n mu S); 0], the row S^T qd+ = 0 only when
        thdot would reverse. Returns the kinetic loss T(b_o, qd-) - T(b_n, qd+) [J]."""
        thd = y[6] - y[7]
        above = thd > 0.0
        if thd == 0.0:
            return 0.0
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
        for lock in (False, True):
            n = impulse_system(M, J, K, x, qd, corr, lock)
            ok = gauss_solve(K, x, n)
            if not ok:
                for i in range(4):
                    x[i] = np.nan
                break
            if (x[2] - x[3]) * thd >= 0.0:
                break
        for i in range(4):
            y[4 + i] = x[i]
        move_to_side(y, at, above)
        return e_in - kinetic(M, y[4:])

    @_jit
    def stance_energy(y, P, M):
        """T + V_g + V_s of a stance state on its own piece [J] (CompliantWheel.energy)."""
        th = y[2] - y[3] - _HALF_PI
        r, b = radius(th, P[P_R1], P[P_R2])
        mass_matrix(y, r, b, P, M)
        return kinetic(M, y[4:]) + potential(y, r, P) + spring_potential(
            th, P[P_R1], P[P_R2], P[P_RD], P[P_K])

    @_jit
    def select_initial_step(t0, y0, F0, t_bound, max_step, rtol, atol, P, M, h, J, Jdq,
                            lam, y1, F1, tmp8):
        """scipy.integrate._ivp.common.select_initial_step for order 4, direction +1."""
        interval = abs(t_bound - t0)
        if interval == 0.0:
            return 0.0
        for i in range(8):
            tmp8[i] = y0[i] / (atol + abs(y0[i]) * rtol)
        d0 = rms_norm(tmp8, 8)
        for i in range(8):
            tmp8[i] = F0[0, i] / (atol + abs(y0[i]) * rtol)
        d1 = rms_norm(tmp8, 8)
        if d0 < 1e-5 or d1 < 1e-5:
            h0 = 1e-6
        else:
            h0 = 0.01 * d0 / d1
        # Python's min/max (scipy's): the first argument wins unless another compares
        # smaller/larger, so a NaN argument after the first is passed over.
        h0 = interval if interval < h0 else h0
        for i in range(8):
            y1[i] = y0[i] + h0 * F0[0, i]
        rhs(y1, P, M, h, J, Jdq, lam, F1, 0)
        for i in range(8):
            tmp8[i] = (F1[0, i] - F0[0, i]) / (atol + abs(y0[i]) * rtol)
        d2 = rms_norm(tmp8, 8) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = h0 * 1e-3 if h0 * 1e-3 > 1e-6 else 1e-6
        else:
            h1 = (0.01 / (d2 if d2 > d1 else d1)) ** (1 / 5)
        out = 100 * h0
        for v in (h1, interval, max_step):
            if v < out:
                out = v
        return out

    @_jit
    def _grow(a, n_used):
        out = np.empty((2 * a.shape[0], a.shape[1]))
        out[:n_used] = a[:n_used]
        return out

    @_jit
    def _grow1(a, n_used):
        out = np.empty(2 * a.shape[0])
        out[:n_used] = a[:n_used]
        return out

    # accumulators of a step's diagnostics: r_min, r_max, th_min, th_max, n_min, fric_max,
    # largest |gap| [m] and |J qd| [m/s], the same relative to their scales (step_check)
    A_RMIN, A_RMAX, A_THMIN, A_THMAX, A_NMIN, A_FRIC, A_GAP, A_VEL, A_GAPR, A_VELR = range(10)

    @_jit_inline
    def note_shape(y, P, dg):
        """Fold the ankle angle and radius at y into the step's extremes."""
        th = y[2] - y[3] - _HALF_PI
        rr = radius(th, P[P_R1], P[P_R2])[0]
        dg[A_RMIN] = min(dg[A_RMIN], rr)
        dg[A_RMAX] = max(dg[A_RMAX], rr)
        dg[A_THMIN] = min(dg[A_THMIN], th)
        dg[A_THMAX] = max(dg[A_THMAX], th)
        return rr

    @_jit
    def note_constraint(y, P, J, dg, projected):
        """Fold the contact residuals at an accepted point into the step's maxima (as
        CompliantWheel.constraint_residual / step_check): |gap| / l and |J qd| / (l |th1d|
        + sqrt(g l)); at a located point that a map projects next the velocity is the
        interpolant's: it counts a tenth, and not in the absolute maximum."""
        th = y[2] - y[3] - _HALF_PI
        r, b = radius(th, P[P_R1], P[P_R2])
        gap = abs(y[1] - P[5] * math.cos(y[2]) - r * math.cos(y[3]) - r)
        dg[A_GAP] = max(dg[A_GAP], gap)
        dg[A_GAPR] = max(dg[A_GAPR], gap / P[5])
        contact_jacobian(y, r, b, P, J)
        v = 0.0
        for i in range(2):
            vi = abs(J[i, 0] * y[4] + J[i, 1] * y[5] + J[i, 2] * y[6] + J[i, 3] * y[7])
            v = max(v, vi)
        grav = math.sqrt(P[6] * P[6] + P[7] * P[7])
        rel = v / (P[5] * abs(y[6]) + math.sqrt(grav * P[5]))
        if projected:
            dg[A_VELR] = max(dg[A_VELR], 0.1 * rel)
        else:
            dg[A_VEL] = max(dg[A_VEL], v)
            dg[A_VELR] = max(dg[A_VELR], rel)

    @_jit_inline
    def note_point(y, lam, P, dg, J, projected):
        """An accepted point: its shape, its ground force (min normal, max ratio) and its
        constraint residuals."""
        note_shape(y, P, dg)
        dg[A_NMIN] = min(dg[A_NMIN], lam[1])
        fr = abs(lam[0] / lam[1])
        if fr > dg[A_FRIC]:
            dg[A_FRIC] = fr
        note_constraint(y, P, J, dg, projected)

    @_jit
    def push_sample(s_t, s_y, s_k, ns, t, y, k):
        """Append a dense sample, growing the buffers by doubling when full."""
        if ns >= s_t.shape[0]:
            s_y = _grow(s_y, ns)
            s_t = _grow1(s_t, ns)
            s_k = _grow1(s_k, ns)
        s_t[ns] = t
        for i in range(8):
            s_y[ns, i] = y[i]
        s_k[ns] = k
        return s_t, s_y, s_k, ns + 1

    @_jit
    def run(P, S, y_start):
        """Simulate one parameter set. Returns (status, end, fail_event, t_final,
        n_steps, records, n_samples, sample_t, sample_y, sample_k, fail_t)."""
        max_substeps = S[S_MAX_SUBSTEPS]
        c_tol, e_tol = S[S_CONSTRAINT_TOL], S[S_ENERGY_TOL]
        rtol, atol, max_step = S[S_RTOL], S[S_ATOL], S[S_MAX_STEP]
        t_end, transient = S[S_T_END], S[S_TRANSIENT]
        steps_needed = int(S[S_STEPS_NEEDED])
        max_steps = int(S[S_MAX_STEPS])
        dense_dt = S[S_DENSE_DT]
        want_dense = dense_dt > 0.0
        t_hard = t_end + (S[S_MAX_EXTENSION] if t_end > transient else 0.0)

        # work arrays, made once
        M = np.zeros((4, 4))
        hh = np.zeros(4)
        J = np.zeros((2, 4))
        Jdq = np.zeros(2)
        K = np.zeros((7, 7))
        xk = np.zeros(7)
        Mo = np.zeros((4, 4))
        wm = np.zeros(5)
        lam = np.zeros(2)
        lam_new = np.zeros(2)
        tmp4 = np.zeros(4)
        tmp8 = np.zeros(8)
        KS = np.zeros((7, 8))
        Q = np.zeros((8, 4))
        y = y_start.copy()
        y_new = np.zeros(8)
        y_stage = np.zeros(8)
        y_old = np.zeros(8)
        F1 = np.zeros((1, 8))
        ybuf = np.zeros(8)
        y_ev = np.zeros(8)
        ym = np.zeros(8)
        yp = np.zeros(8)
        g = np.zeros(NEV)
        g_new = np.zeros(NEV)
        enabled = np.ones(NEV, dtype=np.bool_)
        enabled[EV_LIFT] = P[P_UNILATERAL] != 0.0
        enabled[EV_KINK0] = P[P_KINKS] != 0.0 and P[P_LOCKED] == 0.0
        enabled[EV_KINKPI] = enabled[EV_KINK0]
        dg = np.zeros(10)
        roots = np.zeros(NEV)
        order = np.zeros(NEV, dtype=np.int64)
        active = np.zeros(NEV, dtype=np.int64)

        rec = np.full((64, NREC), np.nan)
        cap_s = 1024 if want_dense else 1
        s_t = np.zeros(cap_s)
        s_y = np.zeros((cap_s, 8))
        s_k = np.zeros(cap_s)
        ns = 0

        status, end_reason, fail_event, fail_t = ST_OK, END_T_END, -1, 0.0
        t = 0.0
        n = 0
        n_after = 0
        for i in range(8):
            if not math.isfinite(y[i]):
                return (ST_NON_FINITE, END_FAILED_START_NONFINITE, -1, t, 0, rec[:0], 0,
                        s_t[:0], s_y[:0], s_k[:0], 0.0)
        if event_value(EV_GUARD, y, P, tmp4) <= 0.0:
            return (ST_BAD_START, END_T_END, -1, t, 0, rec[:0], 0, s_t[:0], s_y[:0], s_k[:0],
                    0.0)

        while status == ST_OK:
            if n >= max_steps:
                end_reason = END_BUDGET
                break
            extend = t_end > transient and n_after < steps_needed
            t_goal = t_hard if extend else t_end
            if t >= t_goal:
                break
            t_stop = min(t_goal, t + S[S_MAX_STEP_TIME])
            # ---- one step: solves until a terminal event (restarts at kinks) ----------
            t_step0 = t
            x_step0 = y[0]
            dg[A_RMIN] = dg[A_THMIN] = dg[A_NMIN] = np.inf
            dg[A_RMAX] = dg[A_THMAX] = dg[A_FRIC] = -np.inf
            dg[A_GAP] = dg[A_VEL] = dg[A_GAPR] = dg[A_VELR] = 0.0
            e_start = stance_energy(y, P, Mo)
            e_ref = kinetic(Mo, y[4:]) + (P[0] + P[1]) * math.sqrt(P[6] * P[6] + P[7] * P[7]) \
                * P[5]
            n_kinks, kink_loss, attempts = 0, 0.0, 0.0
            t1 = np.nan
            th0 = y[2] - y[3] - _HALF_PI
            r0 = radius(th0, P[P_R1], P[P_R2])[0]
            best_r, best_r_t, best_r_idx = r0, t, 0     # candidate 0: the step start
            best_v = potential(y, r0, P)
            best_v_t = t
            kind = 0  # 0 running, 1 impact, 2 failure, 3 end (t_stop)
            tg, ig, hs, t_old = 0.0, 0, 0.0, t
            while True:
                # fresh integrator from (t, y)
                rhs(y, P, M, hh, J, Jdq, lam, KS, 0)
                finite = True
                for i in range(8):
                    if not math.isfinite(KS[0, i]):
                        finite = False
                if not finite:
                    # a NaN first step size would make the step loop retry forever
                    kind = 2
                    status, end_reason, fail_t = ST_NON_FINITE, END_NONFINITE_RHS, t
                    break
                note_point(y, lam, P, dg, J, False)  # accepted point: the start of this solve
                if want_dense:
                    tg = math.ceil(t / dense_dt) * dense_dt
                    ig = 0
                h_abs = select_initial_step(t, y, KS, t_stop, max_step, rtol, atol, P, M, hh,
                                            J, Jdq, lam_new, y_new, F1, tmp8)
                for e in range(NEV):
                    if enabled[e]:
                        g[e] = any_event(e, y, P, M, hh, J, Jdq, F1, lam_new, tmp4)
                solve_done = False
                while not solve_done:
                    if t == t_stop:
                        kind = 3
                        break
                    # ---- RK45 step (scipy's controller) --------------------------------
                    min_step = 10 * abs(np.nextafter(t, np.inf) - t)
                    if h_abs > max_step:
                        h_try = max_step
                    elif h_abs < min_step:
                        h_try = min_step
                    else:
                        h_try = h_abs
                    accepted = False
                    rejected = False
                    failed = False
                    stalled = False
                    t_new = t
                    while not accepted:
                        if not h_try >= min_step:  # (also a NaN step size)
                            failed = True
                            break
                        attempts += 1.0
                        if attempts > max_substeps:
                            stalled = True
                            break
                        t_new = t + h_try
                        if t_new - t_stop > 0:
                            t_new = t_stop
                        hs = t_new - t
                        h_try = abs(hs)
                        for s in range(1, 6):
                            for i in range(8):
                                acc = 0.0
                                for j in range(s):
                                    acc += KS[j, i] * _A[s, j]
                                y_stage[i] = y[i] + acc * hs
                            rhs(y_stage, P, M, hh, J, Jdq, lam_new, KS, s)
                        for i in range(8):
                            acc = 0.0
                            for j in range(6):
                                acc += KS[j, i] * _B[j]
                            y_new[i] = y[i] + hs * acc
                        rhs(y_new, P, M, hh, J, Jdq, lam_new, KS, 6)
                        err = 0.0
                        for i in range(8):
                            acc = 0.0
                            for j in range(7):
                                acc += KS[j, i] * _E[j]
                            sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                            v = acc * hs / sc
                            err += v * v
                        err_norm = math.sqrt(err) / math.sqrt(8.0)
                        if err_norm < 1:
                            if err_norm == 0:
                                factor = _MAX_FACTOR
                            else:
                                factor = min(_MAX_FACTOR, _SAFETY * err_norm ** -0.2)
                            if rejected:
                                factor = min(1.0, factor)
                            h_try *= factor
                            accepted = True
                        else:
                            # Python's max, as scipy: a NaN error norm shrinks by 0.2
                            factor = _SAFETY * err_norm ** -0.2
                            h_try *= factor if factor > _MIN_FACTOR else _MIN_FACTOR
                            rejected = True
                    if stalled:  # reported at the step's start (the reference can't know t)
                        kind = 2
                        status, fail_t = ST_STALLED, t_step0
                        t = t_step0
                        break
                    if failed:
                        kind = 2
                        status, fail_t = ST_SOLVER_FAILED, t
                        break
                    h_abs = h_try
                    t_old = t
                    for i in range(8):
                        y_old[i] = y[i]
                    # ---- events on this step ----------------------------------------
                    na = 0
                    for e in range(NEV):
                        if not enabled[e]:
                            continue
                        if e == EV_LIFT:
                            # the FSAL stage already solved the stance at y_new
                            g_new[e] = lam_new[1]
                        else:
                            g_new[e] = event_value(e, y_new, P, tmp4)
                        up = g[e] <= 0 and g_new[e] >= 0
                        down = g[e] >= 0 and g_new[e] <= 0
                        d = _EV_DIR[e]
                        if (up and d > 0) or (down and d < 0) or ((up or down) and d == 0):
                            active[na] = e
                            na += 1
                    term_t = np.inf
                    term_e = -1
                    if na > 0:
                        for i in range(8):
                            for c in range(4):
                                acc = 0.0
                                for s in range(7):
                                    acc += KS[s, i] * _P[s, c]
                                Q[i, c] = acc
                        for a in range(na):
                            e = active[a]
                            roots[a] = brent_event(e, t_old, t_new, g[e], g_new[e], t_old, hs,
                                                   y_old, Q, P, M, hh, J, Jdq, F1, lam,
                                                   tmp4, ybuf)
                        # chronological order; stop at the first terminal event
                        for a in range(na):
                            order[a] = a
                        for a in range(1, na):  # insertion sort (na is tiny)
                            v = order[a]
                            b2 = a - 1
                            while b2 >= 0 and roots[order[b2]] > roots[v]:
                                order[b2 + 1] = order[b2]
                                b2 -= 1
                            order[b2 + 1] = v
                        for a in range(na):
                            e = active[order[a]]
                            te = roots[order[a]]
                            dense_eval(te, t_old, hs, y_old, Q, ybuf)
                            if _EV_KIND[e] == 0:  # marker
                                if e == EV_TH1:
                                    if t1 != t1:
                                        t1 = te
                                elif e == EV_ANKLE:
                                    rr = note_shape(ybuf, P, dg)
                                    if rr > best_r:
                                        best_r, best_r_t, best_r_idx = rr, te, 1
                                else:  # EV_PE
                                    rr = radius(ybuf[2] - ybuf[3] - _HALF_PI, P[P_R1],
                                                P[P_R2])[0]
                                    v = potential(ybuf, rr, P)
                                    if v > best_v:
                                        best_v, best_v_t = v, te
                            else:
                                term_t, term_e = te, e
                                for i in range(8):
                                    y_ev[i] = ybuf[i]
                                break
                    # ---- dense samples up to the end of this step (or the event) ------
                    t_hi = term_t if term_e >= 0 else t_new
                    if want_dense:
                        q_ready = na > 0
                        while True:
                            ts_ = tg + ig * dense_dt
                            if ts_ >= t_hi:
                                break
                            if not q_ready:
                                for i in range(8):
                                    for c in range(4):
                                        acc = 0.0
                                        for s in range(7):
                                            acc += KS[s, i] * _P[s, c]
                                        Q[i, c] = acc
                                q_ready = True
                            dense_eval(ts_, t_old, hs, y_old, Q, ybuf)
                            s_t, s_y, s_k, ns = push_sample(s_t, s_y, s_k, ns, ts_, ybuf, n)
                            ig += 1
                    if term_e >= 0:
                        # the located point is an accepted point of the solve
                        for i in range(8):
                            y[i] = y_ev[i]
                        t = term_t
                        kink_at = -1.0
                        if _EV_KIND[term_e] == 3:  # a kink: the located point on its old side
                            kink_at = 0.0 if term_e == EV_KINK0 else math.pi
                            move_to_side(y, kink_at, not (y[6] - y[7] > 0.0))
                        stance(y, P, M, hh, J, Jdq, F1, 0, lam)
                        # impacts and kinks project the velocity next: not checked here
                        note_point(y, lam, P, dg, J, _EV_KIND[term_e] != 2)
                        solve_done = True
                        if _EV_KIND[term_e] == 1:
                            kind = 1
                        elif _EV_KIND[term_e] == 2:
                            kind = 2
                            status, fail_event, fail_t = _EV_STATUS[term_e], term_e, t
                    else:
                        t = t_new
                        for i in range(8):
                            y[i] = y_new[i]
                            KS[0, i] = KS[6, i]  # FSAL
                        for e in range(NEV):
                            g[e] = g_new[e]
                        # ground force at the accepted point: from the last (FSAL) stage
                        note_point(y, lam_new, P, dg, J, False)
                        bad = False
                        for i in range(8):
                            if not math.isfinite(y[i]):
                                bad = True
                        if bad:
                            kind = 2
                            status, fail_t = ST_NON_FINITE, t
                            solve_done = True
                    if solve_done:
                        break
                if want_dense and status != ST_STALLED:
                    # every solve closes with its last point, as in the reference
                    s_t, s_y, s_k, ns = push_sample(s_t, s_y, s_k, ns, t, y, n)
                if kind == 1 or kind == 2 or kind == 3:
                    break
                if status != ST_OK:
                    break
                # restart at a kink (its dense sample was written above): the kink map,
                # then a fresh solve from (t, y)
                kink_loss += kink_map(y, kink_at, P, M, J, K, xk, wm, Mo)
                n_kinks += 1
            if kind == 2:
                break
            # the step's checks (CompliantWheel.step_check): gap, contact velocity, energy
            check = -1
            if dg[A_GAPR] > c_tol:
                check = 0
            elif dg[A_VELR] > c_tol:
                check = 1
            elif stance_energy(y, P, Mo) - e_start > e_tol * e_ref:
                check = 2
            if check >= 0:
                status, end_reason, fail_t = ST_CONSTRAINT_ERROR, END_CHECK + check, t
            if kind == 3:
                if t < t_goal:
                    status = ST_NO_IMPACT
                    fail_t = rec[n - 1, R_T] if n > 0 else 0.0
                elif t > t_end and status == ST_OK:
                    end_reason = END_EXTENDED
                break
            # ---- impact ----------------------------------------------------------------
            for i in range(8):
                ym[i] = y[i]
            loss = impact(ym, P, M, J, K, xk, yp)
            if want_dense:
                s_t, s_y, s_k, ns = push_sample(s_t, s_y, s_k, ns, t, yp, n + 1)
            if n >= rec.shape[0]:
                rec = _grow(rec, n)
            rec[n, R_T] = t
            rec[n, R_T_START] = t_step0
            rec[n, R_PERIOD] = t - t_step0
            rec[n, R_LENGTH] = ym[0] - x_step0
            rec[n, R_SPEED] = (ym[0] - x_step0) / (t - t_step0)
            for i in range(8):
                rec[n, R_YM + i] = ym[i]
                rec[n, R_YP + i] = yp[i]
            # the impact point is the last candidate for the maxima of r and V
            th = ym[2] - ym[3] - _HALF_PI
            rr = radius(th, P[P_R1], P[P_R2])[0]
            if rr > best_r:
                best_r, best_r_t, best_r_idx = rr, t, 2
            vv = potential(ym, rr, P)
            if vv > best_v:
                best_v, best_v_t = vv, t
            rec[n, R_RMIN] = dg[A_RMIN]
            rec[n, R_RMAX] = dg[A_RMAX]
            rec[n, R_THMIN] = dg[A_THMIN]
            rec[n, R_THMAX] = dg[A_THMAX]
            rec[n, R_OFF] = 1.0 if (dg[A_THMIN] <= 0.0 or dg[A_THMAX] > math.pi) else 0.0
            rec[n, R_NMIN] = dg[A_NMIN]
            rec[n, R_FRIC] = dg[A_FRIC]
            rec[n, R_T1] = t1
            rec[n, R_T2] = best_r_t
            rec[n, R_T2B] = 1.0 if best_r_idx != 1 else 0.0
            rec[n, R_TPE] = best_v_t
            rec[n, R_LOSS] = loss
            rec[n, R_KINKS] = n_kinks
            rec[n, R_KLOSS] = kink_loss
            rec[n, R_GAP] = dg[A_GAP]
            rec[n, R_VEL] = dg[A_VEL]
            rec[n, R_DE] = stance_energy(ym, P, Mo) - e_start
            n += 1
            if t >= transient:
                n_after += 1
            for i in range(8):
                y[i] = yp[i]
            if status != ST_OK:  # the step failed its checks
                break
            bad = False
            for i in range(8):
                if not math.isfinite(y[i]):
                    bad = True
            if bad:
                status, fail_t = ST_NON_FINITE, t
            elif event_value(EV_GUARD, y, P, tmp4) <= 0.0:
                status, fail_t = ST_BAD_START, t
        return (status, end_reason, fail_event, t, n, rec[:n], ns, s_t[:ns], s_y[:ns],
                s_k[:ns], fail_t)

    @intrinsic
    def _monotonic_ns(typingctx):
        """clock_gettime(CLOCK_MONOTONIC) called from compiled code. (An object-mode
        timer would take the GIL in every thread and turn a Ctrl-C into a SystemError;
        a symbol resolved by name, unlike a ctypes pointer, keeps the function cacheable.)"""
        def codegen(context, builder, signature, args):
            i64, i32 = ir.IntType(64), ir.IntType(32)
            ts_t = ir.LiteralStructType([i64, i64])  # struct timespec on 64-bit Linux
            ts = cgutils.alloca_once(builder, ts_t)
            fn = cgutils.get_or_insert_function(
                builder.module, ir.FunctionType(i32, [i32, ts_t.as_pointer()]), "clock_gettime")
            builder.call(fn, [ir.Constant(i32, 1), ts])
            sec = builder.load(cgutils.gep_inbounds(builder, ts, 0, 0))
            nsec = builder.load(cgutils.gep_inbounds(builder, ts, 0, 1))
            return builder.add(builder.mul(sec, ir.Constant(i64, 1_000_000_000)), nsec)
        return types.int64(), codegen

    @_jit
    def _now():
        return _monotonic_ns() * 1e-9

    @numba.njit(cache=CACHE_DIR is not None, error_model="numpy", parallel=True, nogil=True)
    def run_batch(PP, S, Y0, n_last, out_scalar, out_last):
        """Simulate every row of PP (in parallel over points) and keep only a summary; the
        gait is classified from out_last by rimless.hybrid.period.classify_gait.

        out_scalar[i] = status, end, t_final, n_steps, min normal force and max friction
        ratio over the last n_last steps, wall time [s], fail time, and over the completed
        steps the largest |gap| [m] and |J qd| [m/s] and whether any step left the linear
        piece.
        out_last[i, j, :] = (th1+, th1dot+, th2dot+, step period, step speed, t1 - t2,
        t_pe_peak - t2, t2_boundary, impact time) of the last out_last.shape[1] steps,
        oldest first, NaN-padded."""
        npts = PP.shape[0]
        n_keep = out_last.shape[1]
        for i in numba.prange(npts):
            w0 = _now()
            st, end, fe, tf, n, rec, _, _, _, _, ft = run(PP[i], S, Y0[i])
            out_scalar[i, 0] = st
            out_scalar[i, 1] = end
            out_scalar[i, 2] = tf
            out_scalar[i, 3] = n
            for j in range(n_keep):
                k = n - n_keep + j
                if k < 0:
                    for c in range(out_last.shape[2]):
                        out_last[i, j, c] = np.nan
                    continue
                out_last[i, j, 0] = rec[k, R_YP + 2]
                out_last[i, j, 1] = rec[k, R_YP + 6]
                out_last[i, j, 2] = rec[k, R_YP + 7]
                out_last[i, j, 3] = rec[k, R_PERIOD]
                out_last[i, j, 4] = rec[k, R_SPEED]
                out_last[i, j, 5] = rec[k, R_T1] - rec[k, R_T2]
                out_last[i, j, 6] = rec[k, R_TPE] - rec[k, R_T2]
                out_last[i, j, 7] = rec[k, R_T2B]
                out_last[i, j, 8] = rec[k, R_T]
            nm, fm = np.inf, -np.inf
            for k in range(max(n - n_last, 0), n):
                nm = min(nm, rec[k, R_NMIN])
                fm = max(fm, rec[k, R_FRIC])
            out_scalar[i, 4] = nm if n > 0 else np.nan
            out_scalar[i, 5] = fm if n > 0 else np.nan
            out_scalar[i, 7] = ft
            # constraint diagnostics over the completed steps
            gm, vm, off = 0.0, 0.0, 0.0
            for k in range(n):
                gm = max(gm, rec[k, R_GAP])
                vm = max(vm, rec[k, R_VEL])
                off = max(off, rec[k, R_OFF])
            out_scalar[i, 8] = gm if n > 0 else np.nan
            out_scalar[i, 9] = vm if n > 0 else np.nan
            out_scalar[i, 10] = off
            out_scalar[i, 6] = _now() - w0
