"""The scipy reference engine on the model kernels: every registered model agrees with the
compiled engine, the rigid wheel with its closed form, and failures read the same."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rimless import models
from rimless.hybrid import reasons
from rimless.hybrid.fast import run_fast
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.reference import run_reference
from rimless.hybrid.status import Status
from rimless.models.rigid.params import RigidParams

RIGID = models.get("rigid")
NO_CONFIRM = PeriodOptions(confirm=False)


def _registered():
    """Every registered model whose folder is present (simplest lands separately)."""
    return [models.get(name) for name in models.available()]


def _both(spec, params, y0, t_end, solver=SolverOptions(), period=NO_CONFIRM, dense=None):
    return (run_reference(spec, params, y0, t_end, solver, period, dense),
            run_fast(spec, params, y0, t_end, solver, period, dense))


# A start of each model that walks (the rate's meaning and scale are the model's own).
START_RATE = {"compliant": 5.0, "rigid": 5.0, "simplest": 0.2}


@pytest.mark.parametrize("spec", _registered(), ids=lambda s: s.name)
def test_every_model_agrees_across_engines(spec):
    """The issue's cross-engine bounds: impact times to 1e-9 s, post-impact states and model
    records to 1e-8 (both engines run the same kernels, the same RK45 controller and the
    same event location; what is left is the rounding of scipy's own arithmetic). Eight
    steps of each model's default walker, max_step 0.01 so that a slow walker (the
    simplest, strides of ~4 time units) stays cheap on the scipy side."""
    params = spec.params_type()
    y0 = spec.initial_state(params, START_RATE.get(spec.name, 5.0))
    ref, fast = _both(spec, params, y0, 100.0, SolverOptions(max_steps=8, max_step=0.01))
    assert ref.status is fast.status is Status.OK and ref.reason == fast.reason
    assert ref.steps.n == fast.steps.n == 8
    np.testing.assert_allclose(ref.steps.t, fast.steps.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(ref.steps.y_plus, fast.steps.y_plus, rtol=0, atol=1e-8)
    np.testing.assert_allclose(ref.steps.section, ref.steps.y_plus[:, list(spec.section)])
    # records to 1e-8, relative for large ones: a ratio of forces (the friction ratio
    # near a small normal force) amplifies the rounding of its terms
    for name in spec.records + ("step_length", "step_speed"):
        np.testing.assert_allclose(np.asarray(ref.steps[name], float),
                                   np.asarray(fast.steps[name], float), rtol=1e-8, atol=1e-8,
                                   err_msg=name)


def test_rigid_stride_is_the_closed_form():
    """One stride of the rigid wheel: w+ = eta sqrt(w^2 + K) (rimless.models.rigid.model),
    at rtol = atol = 1e-12 (RK45's error over one stride is ~1e-13 here)."""
    p = RigidParams(slope=0.2, rg=0.05)
    solver = SolverOptions(rtol=1e-12, atol=1e-12, max_steps=1)
    for w in (2.0, 3.0, 5.0):
        r = run_reference(RIGID, p, RIGID.state_from_section(p, np.array([w])), 10.0, solver,
                          PeriodOptions(transient=10.0))
        assert r.steps.n == 1 and r.reason == reasons.budget(1, r.steps.t[0])
        assert r.steps.section[0, 0] == pytest.approx(p.eta * math.sqrt(w * w + p.K), abs=1e-11)
        # the hub walks one leg chord per stride (from th = -alpha/2 to alpha/2)
        assert r.steps.step_length[0] == pytest.approx(2 * p.l * math.sin(p.alpha / 2),
                                                       abs=1e-11)


@pytest.mark.parametrize("case", ["fell_back", "bad_start", "non_finite", "stalled",
                                  "no_impact"])
def test_rigid_failures_read_the_same_on_both_engines(case):
    p = RigidParams()
    y0 = RIGID.initial_state(p, 5.0)
    solver = SolverOptions()
    if case == "fell_back":      # too slow to pass over the top: it rolls back
        y0 = RIGID.initial_state(p, 0.1)
    elif case == "bad_start":    # the next leg already below the ground
        y0 = np.array([0.0, p.alpha, 1.0])
    elif case == "non_finite":
        y0 = np.array([0.0, math.nan, 1.0])
    elif case == "stalled":      # a budget of 3 integration steps for a whole stride
        solver = SolverOptions(max_substeps=3)
    else:                        # a stride longer than max_step_time
        solver = SolverOptions(max_step_time=0.01)
    ref, fast = _both(RIGID, p, y0, 3.0, solver)
    assert ref.status is fast.status is Status(case)
    assert ref.reason == fast.reason
    assert ref.t_final == pytest.approx(fast.t_final, abs=1e-9)
    if case == "fell_back":
        assert ref.reason.startswith(RIGID.events[1].reason)
    if case == "bad_start":
        g = p.l * math.cos(p.alpha) - p.l  # the guard at th = alpha
        assert ref.reason == reasons.bad_start(g)


def test_rigid_dense_trajectory_and_period():
    """Dense samples follow the flow's energy integral between strikes, and the walker
    settles on the period-1 gait of the closed form."""
    p = RigidParams(rg=0.1)
    r = run_reference(RIGID, p, RIGID.initial_state(p, 5.0), 12.0,
                      period=PeriodOptions(transient=5.0), dense_dt=0.01)
    assert r.status is Status.OK and r.period == 1
    w_star = math.sqrt(p.eta ** 2 * p.K / (1 - p.eta ** 2))
    assert r.steps.section[-1, 0] == pytest.approx(w_star, abs=1e-6)
    tr = r.trajectory
    # energy per unit I_c: thd^2 / 2 + w2 cos(th + phi) is constant within a stride
    w2 = p.g * p.l / (p.l ** 2 + p.rg ** 2)
    e = 0.5 * tr.y[:, 2] ** 2 + w2 * np.cos(tr.y[:, 1] + p.slope)
    k = tr.step == 20
    assert k.sum() > 10 and np.ptp(e[k]) < 1e-6


@settings(max_examples=25, deadline=None)
@given(slope=st.floats(0.02, 0.5), rg=st.floats(0.0, 0.3), legs=st.integers(3, 30),
       w=st.floats(0.5, 8.0))
def test_rigid_stride_map_is_the_closed_form_on_both_engines(slope, rg, legs, w):
    """Invariant over the parameter space: one stride from thd+ = w is eta sqrt(w^2 + K) on
    both engines (rtol = atol = 1e-12; the error of a stride is ~1e-13 of w), or, when
    w^2 is below the energy needed to pass over the top, w^2 < w2 (1 - cos(alpha/2 - phi))
    2 (rolling back), fell_back on both."""
    p = RigidParams(slope=slope, rg=rg, legs=legs)
    solver = SolverOptions(rtol=1e-12, atol=1e-12, max_steps=1, max_step_time=50.0)
    y0 = RIGID.state_from_section(p, np.array([w]))
    ref, fast = _both(RIGID, p, y0, 100.0, solver, PeriodOptions(transient=100.0))
    assert ref.status is fast.status
    w2 = p.g * p.l / (p.l ** 2 + p.rg ** 2)
    barrier = 2 * w2 * (1 - math.cos(p.alpha / 2 - p.slope)) if p.alpha / 2 > p.slope else 0.0
    if ref.status is Status.FELL_BACK:
        assert w * w < barrier * (1 + 1e-9)
        return
    assert ref.status is Status.OK and w * w > barrier * (1 - 1e-9)
    exact = p.eta * math.sqrt(w * w + p.K)
    for r in (ref, fast):
        assert r.steps.section[0, 0] == pytest.approx(exact, rel=1e-10, abs=1e-11)
