"""The Dormand-Prince 5(4) method of the compiled engine: a TEMPLATE part, never imported.

``rimless.hybrid.compiled`` appends this text after ``_loop.py`` for a run with
``SolverOptions(method="RK45")`` (the default, the paper's: scipy's RK45 step by step). It
defines what the loop asks of a method: ``N_K`` rows of stages (``K_FSAL`` the last, the
next step's first), the dense output's shape (``Q_ROWS`` x ``Q_COLS``), ``_INIT_EXP`` (1 /
(the error estimator's order + 1), for the initial step), ``dense_eval``,
``dense_coefficients`` and ``attempt_step``. ``_dop853.py`` defines the same names.
"""
# ruff: noqa: F821, PLR1730
# (N, NERR, _fma, flow_hot, ... come from _loop.py, before this text in the generated module)

import math

import numba
import numpy as np

N_K = 7            # the stages; the 7th at the step's end (FSAL)
K_FSAL = 6
Q_ROWS, Q_COLS = N, 4  # scipy's RkDenseOutput Q (N x 4)
_INIT_EXP = 1 / 5  # select_initial_step for the error estimator's order 4

# Dormand-Prince 5(4) tableau and scipy's quartic dense output (the optimum c6 variant).
_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
    [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]])  # = b: FSAL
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


@numba.njit(inline="always", **_OPTS)
def dense_eval(t, t_old, hstep, y_old, Q, out):
    """scipy's RkDenseOutput: y = h Q [x, x^2, x^3, x^4] + y_old, x = (t - t_old)/h."""
    xx = (t - t_old) / hstep
    p0 = xx
    p1 = p0 * xx
    p2 = p1 * xx
    p3 = p2 * xx
    for i in range(N):
        out[i] = hstep * (Q[i, 0] * p0 + Q[i, 1] * p1 + Q[i, 2] * p2 + Q[i, 3] * p3) \
            + y_old[i]


@numba.njit(inline="always", **_OPTS)
def dense_coefficients(mode, KS, Q, y_old, y_new, hs, p, work, aux, ybuf):
    """Q = K^T P: the interpolant's coefficients from the seven stages (the other arguments,
    which DOP853's extra stages need, are not used)."""
    for i in range(N):
        for c in range(4):
            acc = 0.0
            for s in range(7):
                acc += KS[s, i] * _P[s, c]
            Q[i, c] = acc


# The stage sums, written out per stage: each is straight-line code over the components
# (a loop over the stages j with a bound that varies stored every partial sum back into
# an array). Each component adds in scipy's order (K^T a, j ascending), the tableau's zero
# entries left out (K_j * 0 adds a zero), each multiply-add fused (_fma): 4% of a run.
_A10 = _A[1, 0]
_A20, _A21 = _A[2, 0], _A[2, 1]
_A30, _A31, _A32 = _A[3, 0], _A[3, 1], _A[3, 2]
_A40, _A41, _A42, _A43 = _A[4, 0], _A[4, 1], _A[4, 2], _A[4, 3]
_A50, _A51, _A52, _A53, _A54 = _A[5, 0], _A[5, 1], _A[5, 2], _A[5, 3], _A[5, 4]
_A60, _A61, _A62, _A63, _A64, _A65 = _A[6, 0], _A[6, 1], _A[6, 2], _A[6, 3], _A[6, 4], \
    _A[6, 5]
_E0, _E1, _E2, _E3, _E4, _E5, _E6 = _E[0], _E[1], _E[2], _E[3], _E[4], _E[5], _E[6]


@numba.njit(inline="always", **_OPTS)
def stage_state(s, y, KS, h, out):
    """out = y + h sum_j a_sj K_j, the state of stage s (1..6) of the step from y."""
    if s == 1:
        for i in range(N):
            out[i] = _fma(KS[0, i] * _A10, h, y[i])
    elif s == 2:
        for i in range(N):
            out[i] = _fma(_fma(KS[1, i], _A21, KS[0, i] * _A20), h, y[i])
    elif s == 3:
        for i in range(N):
            acc = _fma(KS[1, i], _A31, KS[0, i] * _A30)
            out[i] = _fma(_fma(KS[2, i], _A32, acc), h, y[i])
    elif s == 4:
        for i in range(N):
            acc = _fma(KS[2, i], _A42, _fma(KS[1, i], _A41, KS[0, i] * _A40))
            out[i] = _fma(_fma(KS[3, i], _A43, acc), h, y[i])
    elif s == 5:
        for i in range(N):
            acc = _fma(KS[2, i], _A52, _fma(KS[1, i], _A51, KS[0, i] * _A50))
            acc = _fma(KS[4, i], _A54, _fma(KS[3, i], _A53, acc))
            out[i] = _fma(acc, h, y[i])
    else:
        for i in range(N):
            acc = _fma(KS[3, i], _A63, _fma(KS[2, i], _A62, KS[0, i] * _A60))
            acc = _fma(KS[5, i], _A65, _fma(KS[4, i], _A64, acc))
            out[i] = _fma(acc, h, y[i])


@numba.njit(inline="always", **_OPTS)
def error_sum(KS, i):
    """sum_j e_j K_j[i], the error estimate of component i over h."""
    acc = _fma(KS[3, i], _E3, _fma(KS[2, i], _E2, KS[0, i] * _E0))
    return _fma(KS[6, i], _E6, _fma(KS[5, i], _E5, _fma(KS[4, i], _E4, acc)))


@numba.njit(inline="always", **_OPTS)
def attempt_step(mode, t, t_stop, h_abs, attempts, ms_lo, ms_hi, min_step, y, y_new, y_stage,
                 KS, p, work, aux_new, rtol, atol, max_step, err_bound, max_substeps):
    """One Runge-Kutta step from (t, y) (scipy's RK45.step): attempts of shrinking size
    until one is accepted; KS[0] is the flow at y. Its end goes to y_new (the stages to KS,
    the last stage's aux to aux_new). Returns (ST_OK, t_new, the step h, the next step size,
    attempts, and min_step (10 spacings of numbers at t) with its binade [ms_lo, ms_hi)), or
    ST_SOLVER_FAILED (the step size fell below min_step) or ST_STALLED (the step's attempts
    ran past max_substeps) in the first place."""
    if not (ms_lo <= t < ms_hi):
        # the spacing of numbers is constant on [2^(k-1), 2^k): once per binade
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        ms_lo, ms_hi = binade(t)
    if h_abs > max_step:
        h_try = max_step
    elif h_abs < min_step:
        h_try = min_step
    else:
        h_try = h_abs
    rejected = False
    while True:
        if not h_try >= min_step:  # (also a NaN step size)
            return ST_SOLVER_FAILED, t, 0.0, h_try, attempts, ms_lo, ms_hi, min_step
        attempts += 1.0
        if attempts > max_substeps:
            return ST_STALLED, t, 0.0, h_try, attempts, ms_lo, ms_hi, min_step
        t_new = t + h_try
        if t_new - t_stop > 0:
            t_new = t_stop
        hs = t_new - t
        h_try = abs(hs)
        # stages 2..7, the 7th at y_new (b = the last row of _A; one call site, so LLVM
        # inlines the model's flow once here)
        for s in range(1, 7):
            y_s = y_new if s == 6 else y_stage
            stage_state(s, y, KS, hs, y_s)
            flow_hot(mode, y_s, p, work, KS, s, aux_new)
        if h_try >= 0.97 * max_step:
            # the usual capped step, decided without a division or a root: the scale is
            # >= atol, so the norm's squared sum is at most sum (e_i h)^2 / atol^2; below
            # 0.19 NERR (0.2 less a margin far above rounding) the norm is below 0.4473,
            # where the branch below gives _MAX_FACTOR (or 1 after a rejection): the same
            # step sizes
            ub = 0.0
            for i in range(NERR):
                v = error_sum(KS, i) * hs
                ub += v * v
            if ub < err_bound:
                h_try *= 1.0 if rejected else _MAX_FACTOR
                return ST_OK, t_new, hs, h_try, attempts, ms_lo, ms_hi, min_step
        err = 0.0
        for i in range(NERR):
            sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
            v = error_sum(KS, i) * hs / sc
            err += v * v
        err_norm = math.sqrt(err) / _SQRT_N
        if err_norm < 1:
            if err_norm == 0:
                factor = _MAX_FACTOR
            elif err_norm < 0.5 and h_try >= 0.97 * max_step:
                # 0.9 err^-0.2 > 1.0338: the next step is above 1.0028 max_step, which
                # caps it, so its exact size needs no power (one per step: 5% of a run);
                # rejected, both give 1
                factor = _MAX_FACTOR
            else:
                factor = min(_MAX_FACTOR, _SAFETY * err_norm ** -0.2)
            if rejected:
                factor = min(1.0, factor)
            h_try *= factor
            return ST_OK, t_new, hs, h_try, attempts, ms_lo, ms_hi, min_step
        # Python's max, as scipy: a NaN error norm shrinks by 0.2
        factor = _SAFETY * err_norm ** -0.2
        h_try *= factor if factor > _MIN_FACTOR else _MIN_FACTOR
        rejected = True
