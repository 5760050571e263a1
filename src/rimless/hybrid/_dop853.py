"""The Dormand-Prince 8(5,3) method of the compiled engine: a TEMPLATE part, never imported.

``rimless.hybrid.compiled`` appends this text, then the stage sums that
``rimless.hybrid.methods`` generates from the tableau (``stage_state``,
``extra_state``, ``err5_sum``,
``err3_sum``, ``dense_rows``), after ``_loop.py`` for a run with
``SolverOptions(method="DOP853")``: scipy's DOP853 step by step. It defines the names
``_rk45.py`` defines (the loop's view of a method).
"""
# ruff: noqa: F821, PLR1730
# (N, NERR, _fma, flow_hot, ... come from _loop.py, the stage sums from methods.py)

import math

import numba
import numpy as np

N_K = 16           # 12 stages, the 13th at the step's end (FSAL), 3 for the dense output
K_FSAL = 12
Q_ROWS, Q_COLS = 7, N  # scipy's Dop853DenseOutput F (7 x N)
_INIT_EXP = 1 / 8  # select_initial_step for the error estimator's order 7
_ERR_EXP = -1 / 8  # the step-size controller's exponent, -1 / (7 + 1)


@numba.njit(inline="always", **_OPTS)
def dense_eval(t, t_old, hstep, y_old, Q, out):
    """scipy's Dop853DenseOutput, x = (t - t_old)/h:
    y = y_old + x (F0 + (1-x) (F1 + x (F2 + (1-x) (F3 + x (F4 + (1-x) (F5 + x F6)))))),
    evaluated from the inside out as scipy does."""
    x = (t - t_old) / hstep
    x1 = 1 - x
    for i in range(N):
        acc = Q[6, i] * x
        acc = (acc + Q[5, i]) * x1
        acc = (acc + Q[4, i]) * x
        acc = (acc + Q[3, i]) * x1
        acc = (acc + Q[2, i]) * x
        acc = (acc + Q[1, i]) * x1
        acc = (acc + Q[0, i]) * x
        out[i] = acc + y_old[i]


@numba.njit(inline="always", **_OPTS)
def dense_coefficients(mode, KS, Q, y_old, y_new, hs, p, work, aux, ybuf):
    """The order-7 interpolant of the accepted step [t_old, t_old + hs] from y_old to y_new
    (scipy's DOP853._dense_output_impl): the stages 13..15 (three flows, ybuf and aux their
    scratch), then F0 = dy, F1 = h f_old - dy, F2 = 2 dy - h (f_new + f_old), F3..6 = h D K."""
    for s in range(13, 16):
        extra_state(s, y_old, KS, hs, ybuf)
        flow_call(mode, ybuf, p, work, KS, s, aux)
    for i in range(N):
        dy = y_new[i] - y_old[i]
        f_old, f_new = KS[0, i], KS[K_FSAL, i]
        Q[0, i] = dy
        Q[1, i] = hs * f_old - dy
        Q[2, i] = 2 * dy - hs * (f_new + f_old)
    dense_rows(KS, hs, Q)


@numba.njit(inline="always", **_OPTS)
def attempt_step(mode, t, t_stop, h_abs, attempts, ms_lo, ms_hi, min_step, y, y_new, y_stage,
                 KS, p, work, aux_new, rtol, atol, max_step, err_bound, max_substeps):
    """One DOP853 step from (t, y) (scipy's RungeKutta._step_impl with DOP853's error
    norm): attempts of shrinking size until one is accepted; KS[0] is the flow at y. The
    same returns as RK45's ``attempt_step`` (err_bound is not used)."""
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
        # stages 1..12, the 12th (weights b) at y_new; one call site of the flow
        for s in range(1, 13):
            y_s = y_new if s == 12 else y_stage
            stage_state(s, y, KS, hs, y_s)
            flow_hot(mode, y_s, p, work, KS, s, aux_new)
        # |h| |E5|^2 / sqrt((|E5|^2 + 0.01 |E3|^2) n), each error over its scale
        e5 = 0.0
        e3 = 0.0
        for i in range(NERR):
            sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
            v5 = err5_sum(KS, i) / sc
            v3 = err3_sum(KS, i) / sc
            e5 += v5 * v5
            e3 += v3 * v3
        if e5 == 0.0 and e3 == 0.0:
            err_norm = 0.0
        else:
            err_norm = h_try * e5 / math.sqrt((e5 + 0.01 * e3) * NERR)
        if err_norm < 1:
            if err_norm == 0:
                factor = _MAX_FACTOR
            else:
                factor = min(_MAX_FACTOR, _SAFETY * err_norm ** _ERR_EXP)
            if rejected:
                factor = min(1.0, factor)
            h_try *= factor
            return ST_OK, t_new, hs, h_try, attempts, ms_lo, ms_hi, min_step
        # Python's max, as scipy: a NaN error norm shrinks by 0.2
        factor = _SAFETY * err_norm ** _ERR_EXP
        h_try *= factor if factor > _MIN_FACTOR else _MIN_FACTOR
        rejected = True
