"""The generic compiled hybrid engine: a TEMPLATE, never imported as it stands.

``rimless.hybrid.compiled`` writes, per model, a module made of a generated header
(``import <the model's kernels> as M``, the status and event-kind codes ``ST_*`` and
``EV_*``, the engine's layouts ``S_*``, ``END_*``, ``SC_*``, ``G_*`` from
``rimless.hybrid._layout``, and the model's tables from its ModelSpec) followed by this
text, and imports that. The model is reached only as ``M.<name>`` (the contract of
docs/adding-a-model.md); nothing here knows any model.

The Runge-Kutta method is the text ``rimless.hybrid.compiled`` appends after this one
(``methods.fragment``: ``_rk45.py``, scipy's RK45 step by step, or ``_dop853.py``, scipy's
DOP853): its stages, error norm, step-size controller and dense output (``attempt_step``,
``dense_coefficients``, ``dense_eval``, the shapes ``N_K``, ``Q_ROWS`` x ``Q_COLS``). This
text is the rest: scipy's initial-step selection, a fresh initial step at every solve start
(after a reset or a restart); events detected by a sign change with direction and located
with Brent's method (xtol = rtol = 4 eps, as solve_ivp) on the method's dense-output
interpolant; markers noted, the first terminal event of a step ends the solve. A hybrid
step is a sequence of solves ended by RESTART events, then a STEP event (the reset), a FAIL
event, or the step's time bound.

Nothing is allocated inside the integration loop: all work arrays are made once per run;
the record buffers grow by doubling when full. Only the events a model arms with these
parameters (``M.event_enabled``) are evaluated, and a flow-reading event at an accepted
point reads the FSAL stage's aux (no extra flow call). At an accepted point the events are
evaluated by ``crossings_hot``, and at a solve's start by ``events_start``, which
``rimless.hybrid.compiled`` generates after this text from the model's event table (one
block per event, its index a constant).
"""
# ruff: noqa: F821, FURB136, PLR1730, C408
# (M, the ST_* and EV_<kind> codes and the tables come from the generated header; the conditional
# expressions are Python's min/max on purpose: scipy's handling of NaN)

import math

import numba
import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

N = M.N_STATE
# the components the step-size control and the initial step see: all of them, unless the
# model says fewer (a tangent model, rimless.hybrid.tangent: its variational columns ride
# on the base model's steps, so that its trajectory is the base model's, bit for bit)
NERR = getattr(M, "N_ERR", N)
NEV = EV_KIND.shape[0]
NAUX = M.N_AUX
NACC = M.N_ACC
NREC = N_REC  # len(ModelSpec.records), from the header
# Generic per-step columns G_<record> (the header's, from rimless.hybrid._layout), y- from
# G_YM, y+ from G_YP (the model's own records go to a table of NREC columns).
G_YP = G_YM + N
NG = G_YM + 2 * N
_SQRT_N = math.sqrt(float(NERR))

_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_EPS = float(np.finfo(float).eps)

_OPTS = dict(cache=CACHE, error_model="numpy", nogil=True)


def _strip(builder, typ, val):
    """val (an array, or a tuple holding arrays) with no meminfo and no parent."""
    if isinstance(typ, types.Array):
        for field in (0, 1):  # meminfo, parent
            val = builder.insert_value(
                val, cgutils.get_null_value(builder.extract_value(val, field).type), field)
        return val
    if isinstance(typ, types.BaseTuple):
        for i, t in enumerate(typ):
            val = builder.insert_value(val, _strip(builder, t, builder.extract_value(val, i)),
                                       i)
    return val


@intrinsic
def _borrowed(typingctx, x):
    """A borrowed view of an array (or of the arrays of a tuple): the same data, no meminfo,
    so that numba's reference counting of it is a null test. The caller keeps the owner
    alive (``_keep``) while the view is in use, and never returns the view."""
    def codegen(context, builder, signature, args):
        return _strip(builder, signature.args[0], args[0])
    return x(x), codegen


@intrinsic
def _fma(typingctx, a, b, c):
    """a b + c with one rounding (llvm.fma: IEEE fusedMultiplyAdd, the same bits whatever
    code surrounds it; a fastmath "contract" flag instead lets LLVM pick which product of a
    sum to fuse, and two compilations of one function could round differently)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, [context.cast(builder, v, t, types.float64)
                                 for v, t in zip(args, signature.args)])
    return sig, codegen


@intrinsic
def _keep(typingctx, x):
    """A use of x (it stays alive up to here)."""
    def codegen(context, builder, signature, args):
        return context.get_dummy_value()
    return types.none(x), codegen


# The model's hot functions (inline="always" in the model: inlined into these by numba)
# are typed and lowered once each, in the *_hot functions; LLVM inlines those (forceinline:
# "alwaysinline") where the loop calls them on every step, so the hot path has no call
# overhead and numba does not compile a second copy of them into ``run`` (a cold compile
# is mostly numba's typing and lowering, not LLVM). The model's per-step kernels are called
# through such copies too (``_hot_of``); the flow off the RK loop (a solve's start, a root)
# goes through ``flow_call`` (not inlined: one more copy of the flow would add LLVM time,
# and the call is a small part of a step).
_HOT = dict(_OPTS, forceinline=True)


@numba.njit(**_HOT)
def flow_hot(mode, y, p, work, F, row, aux):
    return M.flow(mode, y, p, work, F, row, aux)


@numba.njit(**_HOT)
def event_hot(mode, e, y, aux, p, work):
    return M.event(mode, e, y, aux, p, work)


@numba.njit(**_HOT)
def note_hot(mode, t, y, aux, p, work, acc, projected):
    M.note_point(mode, t, y, aux, p, work, acc, projected)


def _hot_of(kernel):
    """A copy of the model's kernel compiled to be inlined by LLVM (``_HOT``). The per-step
    calls of ``run`` go through these: an out-of-line call passes the work tuple's arrays
    as some hundred flattened arguments (about 250 instructions a call), and some 15 such
    calls a hybrid step took 14% of a run with 16 legs (75 against 64 ns a right-hand
    side), 6% at the benchmark's 8 legs. Python callers use the same copies (below), so
    each is typed and lowered once."""
    return numba.njit(**_HOT)(getattr(kernel, "py_func", kernel))


step_begin_hot = _hot_of(M.step_begin)
step_check_hot = _hot_of(M.step_check)
step_end_hot = _hot_of(M.step_end)
reset_hot = _hot_of(M.reset)
note_marker_hot = _hot_of(M.note_marker)
on_root_hot = _hot_of(M.on_root)


@numba.njit(**_OPTS)
def flow_call(mode, y, p, work, F, row, aux):
    # np.int64: called with a literal row, flow_hot would be compiled a second time
    return flow_hot(mode, y, p, work, F, np.int64(row), aux)


@numba.njit(**_OPTS)
def event_call(mode, e, y, aux, p, work):
    return event_hot(mode, e, y, aux, p, work)


@numba.njit(**_HOT)
def event_at(mode, e, y, p, work, F1, aux):
    """Value of event e at y, after a flow evaluation when the event reads aux. Inlined
    with the event (event_hot) where it is called: Brent's method calls it ~10 times a
    root, a few roots a step, and through two calls out of line (each passing the work
    arrays) a run took 6% longer (slope 0.18; 8% with 10 legs, whose steps are shorter)."""
    if EV_NEEDS_FLOW[e]:
        flow_call(mode, y, p, work, F1, 0, aux)
    return event_hot(mode, e, y, aux, p, work)


@numba.njit(inline="always", **_OPTS)
def binade(t):
    """[2^(k-1), 2^k) holding t > 0, where the spacing of numbers is that at t; an empty
    interval for t = 0 or a t not finite."""
    if t > 0.0 and t < np.inf:
        e = math.frexp(t)[1]
        if e < 1024:  # (the top binade: nextafter of the largest number is inf)
            return math.ldexp(0.5, e), math.ldexp(1.0, e)
    return 1.0, 0.0


@numba.njit(**_OPTS)
def rms_norm(v):
    s = 0.0
    for i in range(NERR):
        s += v[i] * v[i]
    return math.sqrt(s) / _SQRT_N


@numba.njit(**_HOT)
def brent_event(mode, e, a, b, fa, fb, t_old, hstep, y_old, Q, p, work, F1, aux, ybuf):
    """Root of event e on the dense output in [a, b] (fa, fb its values at the ends):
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
        fcur = event_at(mode, e, ybuf, p, work, F1, aux)
    return xcur


@numba.njit(**_HOT)
def select_initial_step(mode, t0, y0, F0, t_bound, max_step, rtol, atol, p, work, aux, y1,
                        F1, tmp):
    """scipy.integrate._ivp.common.select_initial_step, direction +1, for the method's
    error estimator order (_INIT_EXP = 1 / (order + 1))."""
    interval = abs(t_bound - t0)
    if interval == 0.0:
        return 0.0
    for i in range(NERR):
        tmp[i] = y0[i] / (atol + abs(y0[i]) * rtol)
    d0 = rms_norm(tmp)
    for i in range(NERR):
        tmp[i] = F0[0, i] / (atol + abs(y0[i]) * rtol)
    d1 = rms_norm(tmp)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    # Python's min/max (scipy's): the first argument wins unless another compares
    # smaller/larger, so a NaN argument after the first is passed over.
    h0 = interval if interval < h0 else h0
    for i in range(N):
        y1[i] = y0[i] + h0 * F0[0, i]
    flow_call(mode, y1, p, work, F1, 0, aux)
    for i in range(NERR):
        tmp[i] = (F1[0, i] - F0[0, i]) / (atol + abs(y0[i]) * rtol)
    d2 = rms_norm(tmp) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = h0 * 1e-3 if h0 * 1e-3 > 1e-6 else 1e-6
    else:
        h1 = (0.01 / (d2 if d2 > d1 else d1)) ** _INIT_EXP
    out = 100 * h0
    for v in (h1, interval, max_step):
        if v < out:
            out = v
    return out


# The growers copy by loops: a slice assignment would compile numba's shape-mismatch
# error (its message formatting: about 4 s of a cold compile).
@numba.njit(**_OPTS)
def _grow(a, n_used, size):
    out = np.empty((size, a.shape[1]))
    for i in range(n_used):
        for j in range(a.shape[1]):
            out[i, j] = a[i, j]
    return out


@numba.njit(**_OPTS)
def _grow1(a, n_used, size):
    out = np.empty(size)
    for i in range(n_used):
        out[i] = a[i]
    return out


@numba.njit(**_OPTS)
def reserve_samples(s_t, s_y, s_k, ns, need):
    """The sample buffers with room for ``need`` more samples (grown at least twofold).
    The run reserves a solve's samples at its start, so that the buffers are not
    reassigned inside the integration loop: a reassigned array there is reference
    counted (two atomic operations each) on every Runge-Kutta step, dense output or not."""
    if ns + need > s_t.shape[0]:
        size = max(2 * s_t.shape[0], ns + need)
        s_y = _grow(s_y, ns, size)
        s_t = _grow1(s_t, ns, size)
        s_k = _grow1(s_k, ns, size)
    return s_t, s_y, s_k


@numba.njit(**_OPTS)
def push_sample(s_t, s_y, s_k, ns, t, y, k):
    """Append a dense sample (into the room ``reserve_samples`` made)."""
    s_t[ns] = t
    for i in range(N):
        s_y[ns, i] = y[i]
    s_k[ns] = k
    return ns + 1


@numba.njit(**_HOT)
def start_ok(mode, y, p, work, F1, aux):
    """No EV_START_CHECK event is <= 0 at y."""
    for e in range(NEV):
        if EV_START_CHECK[e] and event_at(mode, e, y, p, work, F1, aux) <= 0.0:
            return False
    return True


@numba.njit(**_OPTS)
def first_start_value(mode, y, p):
    """The value of the first EV_START_CHECK event at y (the bad-start reason quotes it)."""
    work = M.make_work()
    F1 = np.zeros((1, N))
    aux = np.zeros(NAUX)
    for e in range(NEV):
        if EV_START_CHECK[e]:
            return event_at(mode, e, y, p, work, F1, aux)
    return np.nan


# ---- the hybrid loop ---------------------------------------------------------------------
# ``run`` is the hybrid state machine over the helpers below, in the order and under the names
# of the reference engine's loop (rimless.hybrid.reference), so that the two read side by
# side. The reference's solve_ivp does per solve what ``run`` does per Runge-Kutta step
# (attempt a step, locate the events on it, sample and note it). Each part is called from
# one place and inlined by numba (inline="always"): ``run`` compiles to the function it was
# when written out in one piece (the same records bit for bit, its instructions within 1%),
# for about 4 s more CPU of a cold compile (9%, the inlining's copies of the parts). As _HOT
# copies instead, each part was typed and lowered as a function of its own and optimised by
# LLVM once more inlined into ``run`` (the flows it inlines, twice): about 8 s more.
#
#   this engine                  reference engine               what
#   run                          run_reference                  the steps, until t_end, a
#                                                               failure or the step budget
#     begin_step                 _begin_step                    a step's start: step_begin,
#                                                               its budget of attempts
#     (loop of solves)           _integrate_step                solves until a STEP or FAIL
#                                                               event or t_stop, a RESTART
#                                                               event's map between them
#       start_solve              _start_solve                   a fresh integrator: the flow
#                                                               finite, the start noted, the
#                                                               first step, the armed events
#       (loop of RK steps)       solve_ivp
#         attempt_step           RK45.step (scipy)              one step, scipy's controller
#         locate_events          solve_ivp's event handling,    the crossed events, located
#                                then _locate_events            (Brent), in time order; the
#                                                               first terminal one
#         emit_samples           _emit_samples                  the dense samples
#         note_points            _note_points                   the markers and the accepted
#                                                               point to the kernels
#       (the terminal event)     (the end of _integrate_step)   RESTART: restart, a fresh
#                                                               solve; STEP: the step ends;
#                                                               FAIL: the run ends
#     (step_check, t_stop)       (the same, in run_reference)   the step's checks; no step-
#                                                               ending event by t_stop
#     close_step                 _close_step                    the reset and the records
#     start_status               _Kernels.bad_start             y+ finite and a valid start
K_RUNNING, K_STEP, K_FAILURE, K_END = 0, 1, 2, 3  # how a step's solves ended (reference: kind)


@numba.njit(inline="always", **_OPTS)
def all_finite(v):
    finite = True
    for i in range(N):
        if not math.isfinite(v[i]):
            finite = False
    return finite


@numba.njit(**_HOT)
def start_status(mode, y, p, work, F1, aux):
    """ST_OK where a step may start at y: y finite (else ST_NON_FINITE) and no
    EV_START_CHECK event <= 0 there (else ST_BAD_START)."""
    if not all_finite(y):
        return ST_NON_FINITE
    if not start_ok(mode, y, p, work, F1, aux):
        return ST_BAD_START
    return ST_OK


@numba.njit(inline="always", **_OPTS)
def begin_step(mode, t, y, p, work, acc, y_step0):
    """A step's start (the reference's ``_begin_step``): its start state kept (for its
    length), the model's accumulators begun (``step_begin``). Returns the step's start
    time and its integration steps attempted so far (none: the budget, across restarts,
    is SolverOptions.max_substeps)."""
    for i in range(N):
        y_step0[i] = y[i]
    step_begin_hot(mode, t, y, p, work, acc)
    return t, 0.0


@numba.njit(inline="always", **_OPTS)
def start_solve(mode, t, y, t_stop, p, work, aux, aux_new, acc, KS, y_new, F1, tmp, rtol, atol,
                max_step, armed_mask, g, not_projected):
    """A fresh integrator from (t, y) in ``mode`` (the reference's ``_start_solve`` and the
    start of its solve_ivp): the first stage (the flow at y, its aux), the start noted
    (``note_point``), the first step size (``select_initial_step``), the armed events and
    their values at y. Returns (False, 0) where the flow at y is not finite (a NaN first step
    size would make the step loop retry forever), else (True, the first step size)."""
    flow_call(mode, y, p, work, KS, 0, aux)
    if not all_finite(KS[0]):
        return False, 0.0
    note_hot(mode, t, y, aux, p, work, acc, not_projected)
    h_abs = select_initial_step(mode, t, y, KS, t_stop, max_step, rtol, atol, p, work, aux_new,
                                y_new, F1, tmp)
    # the armed events and their values (a flow-reading one reads the start's aux)
    events_start(mode, y, aux, p, work, armed_mask, g)
    return True, h_abs


@numba.njit(inline="always", **_OPTS)
def locate_events(mode, t_old, t_new, hs, y, y_new, aux_new, KS, Q, p, work, F1, aux, ybuf,
                  y_ev, armed_mask, g, g_new, active, roots, order):
    """The events on the accepted step [t_old, t_new] from y (solve_ivp's event handling,
    then the reference's ``_locate_events``): the armed events' values at y_new (aux_new:
    the last stage's, FSAL) into g_new; those that crossed since g, in their direction, into
    active, each located on the dense output (Brent's method) into roots, in time order
    (``order``, in active and roots). Returns (na, n_marks, term_t, term_e): na events
    crossed; the first terminal one in time order is term_e at term_t, its located state
    (after ``on_root``) in y_ev (-1 and inf without one), and the n_marks markers before it
    in time order are noted (``note_points``). Q holds the dense output where na > 0."""
    na = crossings_hot(mode, y_new, aux_new, p, work, armed_mask, g, g_new, active)
    if na > 0:
        dense_coefficients(mode, KS, Q, y, y_new, hs, p, work, aux, ybuf)
        for a in range(na):
            e = active[a]
            roots[a] = brent_event(mode, e, t_old, t_new, g[e], g_new[e], t_old, hs, y, Q, p,
                                   work, F1, aux, ybuf)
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
            if EV_KIND[e] != EV_MARKER:
                te = roots[order[a]]
                dense_eval(te, t_old, hs, y, Q, y_ev)
                on_root_hot(mode, e, y_ev, p)  # the located point, e.g. on its old side
                return na, a, te, e
    return na, na, np.inf, -1


@numba.njit(inline="always", **_OPTS)
def emit_samples(mode, t_hi, t_old, hs, y, y_new, KS, Q, q_ready, tg, ig, dense_dt, ybuf, s_t,
                 s_y, s_k, ns, n, p, work, aux):
    """The dense samples of the accepted step from (t_old, y) below t_hi (its end, or its
    terminal event) on the grid tg + ig dense_dt (the reference's ``_emit_samples``), into
    the room ``reserve_samples`` made; Q is the dense output already where q_ready (else made
    here: ``dense_coefficients``, ybuf and aux its scratch). Returns
    (ns, ig): the samples written so far, and the grid's next index."""
    while True:
        ts_ = tg + ig * dense_dt
        if ts_ >= t_hi:
            break
        if not q_ready:
            dense_coefficients(mode, KS, Q, y, y_new, hs, p, work, aux, ybuf)
            q_ready = True
        dense_eval(ts_, t_old, hs, y, Q, ybuf)
        ns = push_sample(s_t, s_y, s_k, ns, ts_, ybuf, n)
        ig += 1
    return ns, ig


@numba.njit(inline="always", **_OPTS)
def note_points(mode, n_marks, term_e, term_t, t_old, t_new, hs, y, y_new, y_ev, KS, Q, g,
                g_new, aux, aux_new, F1, active, order, roots, ybuf, p, work, acc,
                not_projected):
    """The accepted point to the kernels, and the solve moved to it (the reference's
    ``_note_points``): the n_marks markers crossed before it, in time order
    (``note_marker``), then the point itself (``note_point``): the terminal event's located
    state (its flow's aux) where there is one, else the step's end (its
    last stage is the next step's first, FSAL; the events' values there are g_new). Returns
    its time."""
    for a in range(n_marks):
        e = active[order[a]]
        te = roots[order[a]]
        dense_eval(te, t_old, hs, y, Q, ybuf)
        note_marker_hot(mode, e, te, ybuf, p, work, acc)
    if term_e >= 0:
        for i in range(N):
            y[i] = y_ev[i]
        flow_call(mode, y, p, work, F1, 0, aux)
        # a reset or restart projects the velocity next: not checked as such
        note_hot(mode, term_t, y, aux, p, work, acc, EV_KIND[term_e] != EV_FAIL)
        return term_t
    for i in range(N):
        y[i] = y_new[i]
        KS[0, i] = KS[K_FSAL, i]  # FSAL
    for e in range(NEV):  # (an unarmed event's g is never read)
        g[e] = g_new[e]
    note_hot(mode, t_new, y, aux_new, p, work, acc, not_projected)
    return t_new


@numba.njit(inline="always", **_OPTS)
def close_step(mode, term_e, t, t_step0, y, y_step0, ym, yp, p, work, acc, grec, rec, n,
               want_dense, s_t, s_y, s_k, ns):
    """The reset that ends step n at (t, y) and its records (the reference's
    ``_close_step``): y- = y, the model's map to y+ (``reset``, by the STEP event term_e),
    y+'s sample, the generic records (row n of grec, both tables grown when full) and the
    model's (``step_end``); y becomes y+. Returns (the mode after the reset, grec, rec,
    ns)."""
    for i in range(N):
        ym[i] = y[i]
    mode_next = np.int64(reset_hot(mode, term_e, t, ym, p, work, acc, yp))
    if want_dense:
        ns = push_sample(s_t, s_y, s_k, ns, t, yp, n + 1)
    if n >= grec.shape[0]:
        grec = _grow(grec, n, 2 * n)
        rec = _grow(rec, n, 2 * n)
    length = M.step_length(y_step0, ym, p)
    grec[n, G_T] = t
    grec[n, G_T_START] = t_step0
    grec[n, G_STEP_PERIOD] = t - t_step0
    grec[n, G_STEP_LENGTH] = length
    grec[n, G_STEP_SPEED] = length / (t - t_step0)
    for i in range(N):
        grec[n, G_YM + i] = ym[i]
        grec[n, G_YP + i] = yp[i]
    step_end_hot(mode, t, ym, yp, p, work, acc, rec, n)
    for i in range(N):
        y[i] = yp[i]
    return mode_next, grec, rec, ns


@numba.njit(**_OPTS)
def run(p, S, y_start, mode0):
    """Simulate one parameter set from (y_start, mode0). Returns (status, end, fail_event,
    t_final, n_steps, generic records (n x NG), model records (n x NREC), n_samples,
    sample_t, sample_y, sample_k, fail_t, mode)."""
    max_substeps = S[S_MAX_SUBSTEPS]
    c_tol, e_tol = S[S_CONSTRAINT_TOL], S[S_ENERGY_TOL]
    rtol, atol, max_step = S[S_RTOL], S[S_ATOL], S[S_MAX_STEP]
    # (0, the bound never taken, where atol^2 would lose digits to underflow)
    err_bound = 0.19 * NERR * atol * atol if atol > 1e-100 else 0.0
    t_end, transient = S[S_T_END], S[S_TRANSIENT]
    steps_needed = int(S[S_STEPS_NEEDED])
    max_steps = int(S[S_MAX_STEPS])
    dense_dt = S[S_DENSE_DT]
    want_dense = dense_dt > 0.0
    t_hard = t_end + (S[S_MAX_EXTENSION] if t_end > transient else 0.0)

    # work arrays, made once
    work = M.make_work()
    aux = np.zeros(NAUX)
    aux_new = np.zeros(NAUX)
    acc_m = np.zeros(NACC)
    tmp = np.zeros(N)
    KS = np.zeros((N_K, N))
    Q = np.zeros((Q_ROWS, Q_COLS))
    y = y_start.copy()
    y_new = np.zeros(N)
    y_stage = np.zeros(N)
    y_step0 = np.zeros(N)
    F1 = np.zeros((1, N))
    ybuf = np.zeros(N)
    y_ev = np.zeros(N)
    ym = np.zeros(N)
    yp = np.zeros(N)
    g = np.zeros(NEV)
    g_new = np.zeros(NEV)
    armed_mask = np.zeros(NEV, dtype=np.bool_)  # the armed events (crossings_hot)
    roots = np.zeros(NEV)
    order = np.zeros(NEV, dtype=np.int64)
    active = np.zeros(NEV, dtype=np.int64)

    grec = np.full((64, NG), np.nan)
    rec = np.full((64, max(NREC, 1)), np.nan)
    cap_s = 1024 if want_dense else 1
    s_t = np.zeros(cap_s)
    s_y = np.zeros((cap_s, N))
    s_k = np.zeros(cap_s)
    # np.int64: the counters' SSA versions before the loop would type Literal[int](0), and
    # push_sample and _grow compile twice
    ns = np.int64(0)

    mode = mode0
    end_reason, fail_event, fail_t = END_T_END, -1, 0.0
    t = 0.0
    n = np.int64(0)
    n_after = 0
    status = start_status(mode, y, p, work, F1, aux)
    if status != ST_OK:
        end = END_FAILED_START_NONFINITE if status == ST_NON_FINITE else END_T_END
        return (status, end, -1, t, 0, grec[:0], rec[:0], 0, s_t[:0], s_y[:0], s_k[:0], 0.0,
                mode)

    # The loop works on borrowed views of its arrays (no meminfo): numba then has no
    # reference count to update when an inlined kernel binds them (an atomic operation per
    # array per call, about half the run time). ``own`` keeps the arrays alive until the end.
    own = (work, aux, aux_new, acc_m, tmp, KS, Q, y, y_new, y_stage, y_step0, F1, ybuf,
           y_ev, ym, yp, g, g_new, armed_mask, roots, order, active)
    p, S, work = _borrowed(p), _borrowed(S), _borrowed(work)
    aux, aux_new, acc_m, tmp = _borrowed(aux), _borrowed(aux_new), _borrowed(acc_m), \
        _borrowed(tmp)
    KS, Q, y, y_new, y_stage = _borrowed(KS), _borrowed(Q), _borrowed(y), _borrowed(y_new), \
        _borrowed(y_stage)
    y_step0, F1, ybuf, y_ev = _borrowed(y_step0), _borrowed(F1), _borrowed(ybuf), \
        _borrowed(y_ev)
    ym, yp, g, g_new = _borrowed(ym), _borrowed(yp), _borrowed(g), _borrowed(g_new)
    armed_mask, roots, order, active = _borrowed(armed_mask), _borrowed(roots), \
        _borrowed(order), _borrowed(active)
    ms_lo, ms_hi, min_step = 1.0, 0.0, 0.0  # min_step's binade [ms_lo, ms_hi): none yet
    # False, typed bool: a literal False would compile note_point (and what it calls) twice
    not_projected = mode0 != mode0
    term_e = -1
    tg, ig = 0.0, np.int64(0)  # the dense grid: the next sample at tg + ig dense_dt
    while status == ST_OK:  # ---- the steps ------------------------------------------------
        if n >= max_steps:
            end_reason = END_BUDGET
            break
        # past t_end only while the period detection still lacks post-transient steps
        extend = t_end > transient and n_after < steps_needed
        t_goal = t_hard if extend else t_end
        if t >= t_goal:
            break
        t_stop = min(t_goal, t + S[S_MAX_STEP_TIME])
        t_step0, attempts = begin_step(mode, t, y, p, work, acc_m, y_step0)
        kind = K_RUNNING
        while True:  # ---- the step's solves, until a terminal event or t_stop -------------
            ok, h_abs = start_solve(mode, t, y, t_stop, p, work, aux, aux_new, acc_m, KS, y_new,
                                    F1, tmp, rtol, atol, max_step, armed_mask, g, not_projected)
            if not ok:
                kind = K_FAILURE
                status, end_reason, fail_t = ST_NON_FINITE, END_NONFINITE_RHS, t
                break
            if want_dense:
                tg, ig = math.ceil(t / dense_dt) * dense_dt, np.int64(0)
                # this solve's samples: those at tg + i dense_dt < t_stop (at most
                # (t_stop - tg) / dense_dt + 2 with rounding), its closing sample and the
                # reset's; 8 covers the last three with room to spare
                s_t, s_y, s_k = reserve_samples(s_t, s_y, s_k, ns,
                                                int(max(0.0, t_stop - tg) / dense_dt) + 8)
            while True:  # ---- the solve's Runge-Kutta steps --------------------------------
                if t == t_stop:
                    kind = K_END
                    break
                st, t_new, hs, h_abs, attempts, ms_lo, ms_hi, min_step = attempt_step(
                    mode, t, t_stop, h_abs, attempts, ms_lo, ms_hi, min_step, y, y_new, y_stage,
                    KS, p, work, aux_new, rtol, atol, max_step, err_bound, max_substeps)
                if st != ST_OK:
                    kind, status = K_FAILURE, st
                    if st == ST_STALLED:  # reported at the step's start (as the reference)
                        t = t_step0
                    fail_t = t
                    break
                na, n_marks, term_t, term_e = locate_events(
                    mode, t, t_new, hs, y, y_new, aux_new, KS, Q, p, work, F1, aux, ybuf, y_ev,
                    armed_mask, g, g_new, active, roots, order)
                if want_dense:
                    ns, ig = emit_samples(mode, term_t if term_e >= 0 else t_new, t, hs, y,
                                          y_new, KS, Q, na > 0, tg, ig, dense_dt, ybuf, s_t,
                                          s_y, s_k, ns, n, p, work, aux)
                t = note_points(mode, n_marks, term_e, term_t, t, t_new, hs, y, y_new, y_ev, KS,
                                Q, g, g_new, aux, aux_new, F1, active, order, roots, ybuf, p,
                                work, acc_m, not_projected)
                if term_e >= 0:  # a terminal event ends the solve (a RESTART: K_RUNNING)
                    if EV_KIND[term_e] == EV_STEP:
                        kind = K_STEP
                    elif EV_KIND[term_e] == EV_FAIL:
                        kind = K_FAILURE
                        status, fail_event, fail_t = EV_STATUS[term_e], term_e, t
                    break
                if not all_finite(y):
                    kind = K_FAILURE
                    status, fail_t = ST_NON_FINITE, t
                    break
            if want_dense and status != ST_STALLED:
                # every solve closes with its last point, as in the reference
                ns = push_sample(s_t, s_y, s_k, ns, t, y, n)
            if kind != K_RUNNING:
                break
            # a RESTART event: the model's map, then a fresh solve from (t, y) in the mode it
            # returns (np.int64: a model returning a constant mode would type it a literal,
            # and every function taking the mode would compile twice)
            mode = np.int64(M.restart(mode, term_e, t, y, p, work, acc_m))
        if kind == K_FAILURE:
            break
        check = step_check_hot(mode, t, y, p, work, acc_m, c_tol, e_tol)
        if check >= 0:
            status, end_reason, fail_t = ST_CONSTRAINT_ERROR, END_CHECK + check, t
        if kind == K_END:  # t_stop, and no step-ending event
            if t < t_goal:
                status = ST_NO_IMPACT
                fail_t = grec[n - 1, G_T] if n > 0 else 0.0
            elif t > t_end and status == ST_OK:
                end_reason = END_EXTENDED
            break
        mode, grec, rec, ns = close_step(mode, term_e, t, t_step0, y, y_step0, ym, yp, p, work,
                                         acc_m, grec, rec, n, want_dense, s_t, s_y, s_k, ns)
        n += 1
        if t >= transient:
            n_after += 1
        if status != ST_OK:  # the step failed its checks
            break
        status = start_status(mode, y, p, work, F1, aux)  # from y+
        if status != ST_OK:
            fail_t = t
    _keep(own)
    return (status, end_reason, fail_event, t, n, grec[:n], rec[:n], ns, s_t[:ns], s_y[:ns],
            s_k[:ns], fail_t, mode)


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


@numba.njit(**_OPTS)
def _now():
    return _monotonic_ns() * 1e-9


# run_batch's scalar outputs (SC_*, the header's): from SC_SUM on, one per
# ModelSpec.batch_summaries entry (SUM_*)
NSC = SC_SUM + SUM_REC.shape[0]
# its per-step fields of the last steps: the section, step period and speed, the impact
# time, then one per ModelSpec.batch_last entry (LAST_*)
LF_PERIOD, LF_SPEED, LF_T = SECTION.shape[0], SECTION.shape[0] + 1, SECTION.shape[0] + 2
NLF = SECTION.shape[0] + 3 + LAST_A.shape[0]


@numba.njit(parallel=True, **_OPTS)
def run_batch(PP, S, Y0, MODE0, n_last, out_scalar, out_last):
    """Simulate every row of PP (in parallel over points) and keep only a summary.

    out_scalar[i] = status, end, t_final, n_steps, wall time [s], fail time, fail event,
    then the model's summaries (min or max of a record over the last n_last or all steps; NaN
    without a step). out_last[i, j, :] = the section, step period, step speed, impact time
    and the model's batch_last fields of the last out_last.shape[1] steps, oldest first,
    NaN-padded."""
    npts = PP.shape[0]
    n_keep = out_last.shape[1]
    nsec = SECTION.shape[0]
    for i in numba.prange(npts):
        w0 = _now()
        st, end, fe, tf, n, grec, rec, _, _, _, _, ft, _ = run(PP[i], S, Y0[i], MODE0[i])
        out_scalar[i, SC_STATUS] = st
        out_scalar[i, SC_END] = end
        out_scalar[i, SC_T_FINAL] = tf
        out_scalar[i, SC_N] = n
        out_scalar[i, SC_FAIL_T] = ft
        out_scalar[i, SC_FAIL_EVENT] = fe
        for j in range(n_keep):
            k = n - n_keep + j
            if k < 0:
                for c in range(out_last.shape[2]):
                    out_last[i, j, c] = np.nan
                continue
            for c in range(nsec):
                out_last[i, j, c] = grec[k, G_YP + SECTION[c]]
            out_last[i, j, LF_PERIOD] = grec[k, G_STEP_PERIOD]
            out_last[i, j, LF_SPEED] = grec[k, G_STEP_SPEED]
            out_last[i, j, LF_T] = grec[k, G_T]
            for c in range(LAST_A.shape[0]):
                v = rec[k, LAST_A[c]]
                if LAST_B[c] >= 0:
                    v = v - rec[k, LAST_B[c]]
                out_last[i, j, LF_T + 1 + c] = v
        for c in range(SUM_REC.shape[0]):
            lo = max(n - n_last, 0) if SUM_LAST[c] else 0
            v = np.inf if SUM_MIN[c] else -np.inf
            for k in range(lo, n):
                v = min(v, rec[k, SUM_REC[c]]) if SUM_MIN[c] else max(v, rec[k, SUM_REC[c]])
            out_scalar[i, SC_SUM + c] = v if n > 0 else np.nan
        out_scalar[i, SC_WALL] = _now() - w0


# ---- cached entry points of the model's kernels, for Python callers (the scipy engine,
# the step map): compiled once per process per signature, loaded from this module's cache
@numba.njit(**_OPTS)
def make_work():
    return M.make_work()


flow = flow_call
event = event_call


@numba.njit(**_OPTS)
def reset(mode, i, t, ym, p, work, acc, yp):
    return reset_hot(mode, i, t, ym, p, work, acc, yp)


@numba.njit(**_OPTS)
def restart(mode, i, t, y, p, work, acc):
    return M.restart(mode, i, t, y, p, work, acc)


@numba.njit(**_OPTS)
def event_enabled(mode, i, p):
    return M.event_enabled(mode, i, p)


@numba.njit(**_OPTS)
def on_root(mode, i, y, p):
    on_root_hot(mode, i, y, p)


@numba.njit(**_OPTS)
def step_begin(mode, t, y, p, work, acc):
    step_begin_hot(mode, t, y, p, work, acc)


@numba.njit(**_OPTS)
def note_point(mode, t, y, aux, p, work, acc, projected):
    note_hot(mode, t, y, aux, p, work, acc, projected)


@numba.njit(**_OPTS)
def note_marker(mode, i, t, y, p, work, acc):
    note_marker_hot(mode, i, t, y, p, work, acc)


@numba.njit(**_OPTS)
def step_check(mode, t, y, p, work, acc, constraint_tol, energy_tol):
    return step_check_hot(mode, t, y, p, work, acc, constraint_tol, energy_tol)


@numba.njit(**_OPTS)
def step_end(mode, t, ym, yp, p, work, acc, rec, row):
    step_end_hot(mode, t, ym, yp, p, work, acc, rec, row)


@numba.njit(**_OPTS)
def step_length(y_start, ym, p):
    return M.step_length(y_start, ym, p)
