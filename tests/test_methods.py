"""The Runge-Kutta methods (rimless.hybrid.methods): DOP853's tableau, both engines in parity
with it, its event location and dense output against independent references, the per-model
max_step, and the one-pass Lyapunov blocks."""

import math
from dataclasses import replace
from fractions import Fraction

import numpy as np
import pytest

from rimless import models
from rimless.analysis.orbits import lyapunov_blocks, lyapunov_exponent
from rimless.analysis.stepmap import ANALYSIS_SOLVER, CONFIRM_SOLVER, StepMap
from rimless.hybrid import methods
from rimless.hybrid.fast import run_fast
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.params import ParameterError
from rimless.hybrid.reference import run_reference
from rimless.hybrid.simulate import simulate
from rimless.hybrid.status import Status

NO_CONFIRM = PeriodOptions(confirm=False)
SIMPLEST = models.get("simplest")
RIGID = models.get("rigid")
COMPLIANT = models.get("compliant")


def _dense(rows: dict, n: int) -> np.ndarray:
    v = np.zeros(n)
    for j, a in rows.items():
        v[j] = a
    return v


def test_dop853_tableau_meets_the_order_conditions_of_its_quadrature():
    """The weights b integrate t^(q-1) exactly on the nodes c to order 8 (sum_j b_j c_j^(q-1)
    = 1/q, q = 1..8, to a few units of rounding: a typo in any weight or node breaks it far
    above 1e-14), each stage's weights sum to its node (an autonomous flow never reads c, so
    this is what ties the rows to the nodes), and the order-5 and order-3 error weights
    annihilate polynomials to their orders (sum_j e_j c_j^(q-1) = 0: the difference of two
    quadratures exact to that order)."""
    c = np.array(methods.C)
    b = _dense(methods.B, 12)
    for q in range(1, 9):
        assert abs(float(b @ c[:12] ** (q - 1)) - float(Fraction(1, q))) < 1e-14, q
    for s, row in methods.A.items():
        assert abs(sum(row.values()) - c[s]) < 1e-14, s
    for e, order in ((methods.E5, 5), (methods.E3, 3)):
        ev = _dense(e, 13)
        cc = np.append(c[:12], 1.0)
        for q in range(1, order + 1):
            assert abs(float(ev @ cc ** (q - 1))) < 1e-13, (order, q)


def test_dop853_tableau_is_scipys():
    """The transcribed coefficients are scipy's table (an independent transcription of the
    same published numbers), entry by entry, zeros included."""
    from scipy.integrate._ivp import dop853_coefficients as ref

    for s in list(range(1, 12)) + [13, 14, 15]:
        np.testing.assert_array_equal(_dense(methods.A[s], 16), ref.A[s])
    np.testing.assert_array_equal(_dense(methods.B, 12), ref.B)
    np.testing.assert_array_equal(_dense(methods.E5, 13), ref.E5)
    np.testing.assert_array_equal(_dense(methods.E3, 13), ref.E3)
    for r in range(4):
        np.testing.assert_array_equal(_dense(methods.D[r], 16), ref.D[r])
    np.testing.assert_allclose(methods.C, ref.C, rtol=0, atol=1e-16)


def test_method_is_validated():
    with pytest.raises(ParameterError, match="method"):
        SolverOptions(method="RK4")
    assert SolverOptions().method == "RK45"  # the paper's, simulate's default
    assert ANALYSIS_SOLVER.method == "DOP853"
    assert CONFIRM_SOLVER.method == "RK45" and CONFIRM_SOLVER.rtol == ANALYSIS_SOLVER.rtol


# no step cap (the simplest walker declares none; the rigid wheel's 1 ms lifted)
TIGHT = SolverOptions(rtol=1e-10, atol=1e-10, method="DOP853", max_step=math.inf)


@pytest.mark.parametrize("spec,rate,t_end", [(SIMPLEST, 0.2, 150.0), (RIGID, 5.0, 6.0)],
                         ids=["simplest", "rigid"])
def test_dop853_engines_agree(spec, rate, t_end):
    """Both engines with DOP853 at rtol = atol = 1e-10 (no step cap): the same steps,
    impact times to 1e-10 and post-impact states to 1e-10 (the same controller and
    interpolant; what is left is the rounding of scipy's dot products, which the controller
    amplifies to ~1e-12 over these runs), the same number of steps."""
    params = spec.params_type()
    y0 = spec.initial_state(params, rate)
    ref = run_reference(spec, params, y0, t_end, TIGHT, NO_CONFIRM)
    fast = run_fast(spec, params, y0, t_end, TIGHT, NO_CONFIRM, None)
    assert ref.status is fast.status is Status.OK
    assert ref.steps.n == fast.steps.n >= 10
    np.testing.assert_allclose(ref.steps.t, fast.steps.t, rtol=0, atol=1e-10)
    np.testing.assert_allclose(ref.steps.y_plus, fast.steps.y_plus, rtol=0, atol=1e-10)


@pytest.mark.parametrize("spec,rate,t_end", [(SIMPLEST, 0.2, 150.0), (RIGID, 5.0, 6.0)],
                         ids=["simplest", "rigid"])
def test_dop853_locates_events_as_accurately_as_a_tight_reference(spec, rate, t_end):
    """The impact times of DOP853 at 1e-10 against RK45 at 1e-13 (an independent method and
    interpolant at a tolerance 1000 times tighter) are as accurate as RK45's at 1e-10,
    today's event location (within 3 times its error: measured 0.67x on the simplest
    walker's 38 steps, whose unstable stance amplifies any error to 5e-8, and 1.15x on the
    rigid wheel's 26, 6e-10; an interpolant or root finder of lower order would be
    orders of magnitude off), and within 1e-7 and 3e-9 of the reference."""
    params = spec.params_type()
    y0 = spec.initial_state(params, rate)
    free = SolverOptions(max_step=math.inf)
    ref = run_fast(spec, params, y0, t_end, replace(free, rtol=1e-13, atol=1e-13), NO_CONFIRM,
                   None)
    dop = run_fast(spec, params, y0, t_end, TIGHT, NO_CONFIRM, None)
    rk = run_fast(spec, params, y0, t_end, replace(free, rtol=1e-10, atol=1e-10), NO_CONFIRM,
                  None)
    assert ref.steps.n == dop.steps.n == rk.steps.n
    err_dop = np.max(np.abs(dop.steps.t - ref.steps.t))
    err_rk = np.max(np.abs(rk.steps.t - ref.steps.t))
    assert err_dop < 3 * err_rk
    assert err_dop < (1e-7 if spec is SIMPLEST else 3e-9)


def test_dop853_dense_output_is_order_seven_accurate():
    """Samples of DOP853's dense output (``dense=``) against RK45's at 1e-13 on the simplest
    walker's first five steps: within 2e-8 everywhere (the impact times' own error there,
    5e-9, amplified by the unstable stance: the interpolant adds nothing visible), and the
    engines' samples agree with each other (scipy's own Dop853DenseOutput) to 1e-10."""
    spec = SIMPLEST
    params = spec.params_type()
    y0 = spec.initial_state(params, 0.2)
    once = PeriodOptions(confirm=False, transient=100.0)  # 20 time units, never extended
    ref = run_fast(spec, params, y0, 20.0, SolverOptions(rtol=1e-13, atol=1e-13), once, 0.05)
    dop = run_fast(spec, params, y0, 20.0, TIGHT, once, 0.05)
    sci = run_reference(spec, params, y0, 20.0, TIGHT, once, 0.05)
    assert ref.trajectory is not None and dop.trajectory is not None
    assert sci.trajectory is not None
    assert dop.trajectory.t.shape == ref.trajectory.t.shape == sci.trajectory.t.shape
    np.testing.assert_allclose(dop.trajectory.t, ref.trajectory.t, rtol=0, atol=2e-8)
    np.testing.assert_allclose(dop.trajectory.y, ref.trajectory.y, rtol=0, atol=2e-8)
    np.testing.assert_allclose(dop.trajectory.y, sci.trajectory.y, rtol=0, atol=1e-10)


def test_max_step_is_the_models():
    """SolverOptions().max_step is None, and each run takes its model's cap: the compliant
    wheel the paper's 1 ms (the rigid wheel and the compass gait, in seconds too, the same),
    the dimensionless simplest walker none (inf), in simulate, in batches and in the step
    map (ANALYSIS_SOLVER); a cap given explicitly wins."""
    assert SolverOptions().max_step is None
    assert COMPLIANT.max_step == RIGID.max_step == 1e-3 and SIMPLEST.max_step is None
    assert SolverOptions().for_model(COMPLIANT).max_step == 1e-3
    assert SolverOptions().for_model(SIMPLEST).max_step == math.inf
    assert SolverOptions(max_step=0.01).for_model(SIMPLEST).max_step == 0.01
    assert StepMap(model="simplest")._setup(1)[0].max_step == math.inf
    assert StepMap(model="compliant")._setup(1)[0].max_step == 1e-3
    p = SIMPLEST.params_type()
    res = simulate(p, 20.0, model=SIMPLEST, period=NO_CONFIRM)
    assert res.solver.max_step == math.inf
    # the engine really runs uncapped: the same records as an explicit inf, other than 1 ms
    free = simulate(p, 20.0, model=SIMPLEST, period=NO_CONFIRM,
                    solver=SolverOptions(max_step=math.inf))
    capped = simulate(p, 20.0, model=SIMPLEST, period=NO_CONFIRM,
                      solver=SolverOptions(max_step=1e-3))
    np.testing.assert_array_equal(res.steps.t, free.steps.t)
    assert not np.array_equal(res.steps.t, capped.steps.t)
    from rimless.hybrid.batch import simulate_batch

    b = simulate_batch([p], 20.0, model=SIMPLEST, n_last=1, period=NO_CONFIRM)
    assert float(b.summary["t_final"].iloc[0]) == res.t_final


def test_lyapunov_blocks_are_the_separate_estimates_bit_for_bit():
    """One pass over two blocks gives what two separate lyapunov_exponent calls give (the
    second with the first's steps as its transient), to the bit: the paper's scan's halves
    at (transient + 2 n) steps instead of (2 transient + 3 n)."""
    m = StepMap(model="simplest")
    s0, _ = m.guess()
    n, tr = 6, 4
    a = lyapunov_exponent(m, s0, n=n, transient=tr)
    b = lyapunov_exponent(m, s0, n=n, transient=tr + n)
    blocks = lyapunov_blocks(m, s0, n, 2, transient=tr)
    assert blocks[0] == a and blocks[1] == b


def test_params_vector_is_cached_and_copied():
    """vector() is computed once per object, and a caller writing into what it returned
    cannot change the object's parameters."""
    p = COMPLIANT.params_type()
    v = p.vector()
    v[:] = -1.0
    np.testing.assert_array_equal(p.vector(), COMPLIANT.params_type().vector())
    assert p.vector() is not p.vector()
    assert p == COMPLIANT.params_type() and hash(p) == hash(COMPLIANT.params_type())


def test_dop853_engines_agree_on_the_compliant_wheel():
    """The compliant wheel (Table I, slope 0.18, the paper's 1 ms cap) with DOP853 at 1e-10
    on both engines: impact times to 1e-9 s and post-impact states to 1e-8 over 3 s (the
    bounds of the RK45 parity tests, test_reference.py: the same kernels, controller and
    event location; what is left is scipy's rounding)."""
    params = COMPLIANT.params_type()
    y0 = COMPLIANT.initial_state(params, 5.0)
    solver = SolverOptions(rtol=1e-10, atol=1e-10, method="DOP853")
    ref = run_reference(COMPLIANT, params, y0, 3.0, solver, NO_CONFIRM)
    fast = run_fast(COMPLIANT, params, y0, 3.0, solver, NO_CONFIRM, None)
    assert ref.status is fast.status is Status.OK
    assert ref.steps.n == fast.steps.n >= 3
    assert fast.solver.max_step == 1e-3
    np.testing.assert_allclose(ref.steps.t, fast.steps.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(ref.steps.y_plus, fast.steps.y_plus, rtol=0, atol=1e-8)
