"""Exact step-map Jacobians (rimless.hybrid.tangent): the variational equations with the
saltation matrix at every reset and RESTART map, against the closed form of the rigid
wheel, the model's analytic flow Jacobian against the differences of its flow, and
converged finite differences of the map on orbits of two models (one with flight, whose
lift-off and touchdown are RESTART maps, the touchdown a velocity jump; one crossing a kink
of the foot's radius law every step, where the flow jumps)."""

import dataclasses

import numpy as np
import pytest

from rimless import Params, RigidParams
from rimless.analysis import MapFailure, StepMap, find_orbit
from rimless.analysis.stepmap import ANALYSIS_SOLVER
from rimless.hybrid.params import ParameterError
from rimless.hybrid.tangent import tangent_spec
from rimless.models import get
from rimless.models.simplest.params import SimplestParams

# Converged finite differences: the map integrated to 1e-12 (so that its integration error
# over a stencil step, ~1e-12 / h, is ~1e-9 at h = 3e-4 and smooth in s), the fourth-order
# stencil (truncation ~h^4 |P^(5)| ~ 1e-14 |P^(5)|). Measured against the variational
# Jacobian at these orbits: multipliers within 1e-9 (compliant, slope 0.18), 6e-10
# (simplest walker, gamma 0.009, with h = 3e-5: its map is far more curved, the h = 3e-4
# truncation is 7e-6 there). Bound: 1e-8, the figure.
TIGHT = dataclasses.replace(ANALYSIS_SOLVER, rtol=1e-12, atol=1e-12)
# Across a kink (located, then the kink map) the differences of the map need 1e-13: at
# 1e-12 their multipliers still scatter by 2e-8 .. 3e-7 between steps 1e-3 and 1e-4, while
# the variational Jacobian moves by 2e-10 from 1e-10 to 1e-13. Even at 1e-13 the map
# itself is noisy there: 5e-11 in th2dot (the residual of a quadratic fit over 41 points
# 1e-7 apart; the same on the engine before and after the guard and scuff were rewritten
# from the trig cache), which the differences divide by the step: one step's multipliers
# scatter by up to 1.4e-8 (h = 8e-4 .. 1.2e-3, on this orbit and on orbits moved by 1e-9),
# and moved by 5e-8 at h = 3e-4 when only the last bits of the guard changed (re-measured
# on the engine before that change: 1.3e-9, 7.8e-9, 1.8e-8 at h = 1e-3, 3e-4, 1e-4 against
# the variational multipliers, not the 5e-9 scatter once noted here). The kink
# orbit's reference is therefore the mean of the differences at five steps (KINK_STEPS):
# their noise is independent, their fourth-order truncation (h^4 |P^(5)|) far below it;
# measured 5e-10 .. 3e-9 from the variational multipliers on those orbits.
KINK_STEPS = (0.8e-3, 0.9e-3, 1e-3, 1.1e-3, 1.2e-3)
TIGHTER = dataclasses.replace(ANALYSIS_SOLVER, rtol=1e-13, atol=1e-13)
AGREE = 1e-8


def _mu(D):
    return np.sort_complex(np.linalg.eigvals(D))


def _orbit(params, model, period, guess=None):
    m = StepMap(params, model)
    g = m.guess(period)[0] if guess is None else np.asarray(guess, float)
    orb = find_orbit(m, g, period)
    assert orb.converged and orb.minimal_period == period, orb.reason
    return orb


def _converged_fd(params, model, s, period, h, solver=TIGHT):
    """Fourth-order differences of the map at step h, or their mean over the steps of a
    tuple h (KINK_STEPS)."""
    m = StepMap(params, model, solver, "differences")
    steps = h if isinstance(h, tuple) else (h,)
    return np.mean([m.jacobian(s, period, h=x, order=4) for x in steps], axis=0)


def test_rigid_wheel_multiplier_is_the_closed_form():
    """w -> eta sqrt(w^2 + K): dP/dw = eta^2 at the fixed point (rimless.models.rigid),
    from the variational equations with the model's analytic flow Jacobian and with the
    differences of its flow. The map is integrated to 1e-10 relative: the multiplier of
    the integrated map differs from the closed form by about that."""
    p = RigidParams(slope=0.18, rg=0.1)
    w = np.sqrt(p.eta ** 2 * p.K / (1 - p.eta ** 2))
    m = StepMap(p, "rigid", jacobian_method="variational")
    for how in ("analytic", "differences"):
        D = _jacobian_with(m, np.array([w]), 1, how)
        assert D.shape == (1, 1)
        assert D[0, 0] == pytest.approx(p.eta ** 2, abs=1e-9)
    assert np.array_equal(m.jacobian(np.array([w])), _jacobian_with(m, np.array([w]), 1,
                                                                     "analytic"))


def test_simplest_walker_variational_agrees_with_converged_differences():
    """Garcia's gait at gamma = 0.009: the analytic flow Jacobian and the differences of
    the flow give the same D P (two derivations of A(x)), and both give the multipliers of
    the converged finite differences of the map."""
    p = SimplestParams(gamma=0.009)
    orb = _orbit(p, "simplest", 1, [0.2, -0.2])
    s = orb.fixed_point
    m = StepMap(p, "simplest")
    _, D = m.variational(s)
    Dd = _jacobian_with(m, s, 1, "differences")
    # both are the integrated variational equations; the flow differences (second order,
    # step eps^(1/3) = 6e-6 relative) carry ~4e-11 of relative error per evaluation
    assert np.max(np.abs(D - Dd)) < 1e-9 * np.max(np.abs(D))
    Dfd = _converged_fd(p, "simplest", s, 1, 3e-5)
    assert np.max(np.abs(_mu(D) - _mu(Dfd))) < AGREE
    assert abs(abs(_mu(D)[0]) - 0.589) < 5e-4  # Garcia's complex pair, |mu| about 0.59


def _jacobian_with(m, s, n, how):
    """D P^n by the tangent engine whose flow derivative is ``how``."""
    from rimless.hybrid.fast import pack_solver
    from rimless.hybrid.tangent import variational_run

    solver, period, bound = m._setup(n)
    eng, out = variational_run(m.spec, m.params, m.full_state(s), m.section_tangent(s),
                               pack_solver(solver, period, bound, None), how,
                               method=solver.method)  # the map's own method
    grec, k = out[5], out[4]
    nb = len(m.spec.state_names)
    z = grec[k - 1, eng.G_YP:eng.G_YP + nb * (1 + m.dim)]
    return z[nb:].reshape(m.dim, nb).T[list(m.spec.section), :]


@pytest.mark.parametrize("kw, period, h, solver", [
    (dict(), 1, 3e-4, TIGHT),                     # Table I, slope 0.18
    (dict(slope=0.13, c=2.5), 2, 3e-4, TIGHT),    # the period-2 gait of Fig. 4's panel
    (dict(contact="flight"), 1, 3e-4, TIGHT),     # the physical wheel: flight each step
    (dict(rd=0.0499, slope=0.2), 1, KINK_STEPS, TIGHTER),  # a kink of the radius law each step
])
def test_compliant_variational_agrees_with_converged_differences(kw, period, h, solver):
    p = Params(**kw)
    orb = _orbit(p, "compliant", period)
    s = orb.fixed_point
    m = StepMap(p, "compliant")
    Ps, D = m.variational(s, period)
    # the tangent engine's trajectory is the map's own, bit for bit (only x enters its
    # step-size control)
    assert np.array_equal(Ps, m(s, period))
    Dfd = _converged_fd(p, "compliant", s, period, h, solver)
    assert np.max(np.abs(_mu(D) - _mu(Dfd))) < AGREE
    # and the matrix itself, relative to its largest entry
    assert np.max(np.abs(D - Dfd)) < 1e-7 * np.max(np.abs(D))
    rec = m.iterate(s).records
    if kw.get("contact") == "flight":
        assert rec["flight_time"][0] > 0 and rec["touchdowns"][0] == 1  # restarts crossed
    if "rd" in kw:
        # the kink map (a RESTART with a velocity jump) and a flow that jumps there: the
        # stencil of the flow straddles it right after the restart (the one-sided rule)
        assert rec["kinks"][0] == 1 and rec["kink_loss"][0] > 0


def test_jacobian_methods_and_errors():
    """"auto" (the default): exact where order 4 is asked for (the multipliers), the
    order-2 difference batch otherwise (Newton's steps, the Lyapunov QR)."""
    m = StepMap(SimplestParams(gamma=0.009), "simplest")
    assert m.jacobian_method == "auto" and m.exact(4) and not m.exact(2)
    assert m.with_param("gamma", 0.01).jacobian_method == "auto"
    s = np.array([0.2003109, -0.1998325])
    v = StepMap(SimplestParams(gamma=0.009), "simplest", jacobian_method="variational")
    assert np.array_equal(m.jacobian(s, order=4), v.jacobian(s))
    assert np.array_equal(m.jacobian(s), d_map(m).jacobian(s))
    m = StepMap(SimplestParams(), "simplest", jacobian_method="variational")
    assert m.with_param("gamma", 0.01).jacobian_method == "variational"
    d = StepMap(SimplestParams(), "simplest", jacobian_method="differences")
    assert d.with_param("gamma", 0.01).jacobian_method == "differences"
    with pytest.raises(ParameterError, match="jacobian_method: expected one of"):
        StepMap(SimplestParams(), "simplest", jacobian_method="exact")
    with pytest.raises(ParameterError, match="declares no flow_jacobian"):
        tangent_spec(get("compliant"), "analytic")
    with pytest.raises(ParameterError, match="flow_derivative: expected one of"):
        tangent_spec(get("simplest"), "symbolic")
    # a start that falls: the map's own status and reason
    with pytest.raises(MapFailure) as exc:
        m.variational(np.array([0.2, 0.5]))
    plain = m.iterate(np.array([0.2, 0.5]))
    assert exc.value.status == plain.status and exc.value.reason == plain.reason


def d_map(m):
    return StepMap(m.params, m.spec, m.solver, "differences")


def test_jacobians_rows_match_single_jacobians():
    m = StepMap(SimplestParams(gamma=0.009), "simplest", jacobian_method="variational")
    starts = np.array([[0.2, -0.2], [0.201, -0.199], [0.199, -0.2005]])
    qs = [m.params, m.params.replace(gamma=0.0095), m.params]
    J = m.jacobians(starts, params=qs)
    for s, q, Jk in zip(starts, qs, J, strict=True):
        assert np.array_equal(Jk, m.with_params(q).jacobian(s))


def test_cli_orbit_jacobian_option(capsys):
    """``--jacobian``: both methods give Garcia's gait and its multipliers (to the
    differences' accuracy), and the JSON says which was used; a wrong name is refused."""
    import json

    from rimless.cli import main

    outs = {}
    for how in ("variational", "differences"):
        assert main(["orbit", "--model", "simplest", "--gamma", "0.009", "--t-end", "150",
                     "--jacobian", how, "--json"]) == 0
        outs[how] = json.loads(capsys.readouterr().out)
        assert outs[how]["jacobian"] == how
    mv, md = (np.sort_complex([complex(re, im) for re, im in outs[k]["multipliers"]])
              for k in ("variational", "differences"))
    # the differences' multipliers (fourth order, h = 1e-4) are within 1e-7 here
    assert np.max(np.abs(mv - md)) < 1e-6
    assert outs["variational"]["jacobian_note"] is None
    assert main(["orbit", "--model", "simplest", "--gamma", "0.009", "--t-end", "150",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["jacobian"] == "auto"
    assert main(["orbit", "--model", "simplest", "--jacobian", "exact"]) == 2
    assert "exact" in capsys.readouterr().err


def test_parameters_the_tangent_model_cannot_differentiate_fall_back_to_differences():
    """trailing = "contact": the trailing foot's touchdown event reads an anchor set from
    the state in work, which the variational equations do not see (the compliant model's
    ``tangent_limit``): the map says so and uses differences, whose Jacobian it then is."""
    p = Params(trailing="contact")
    m = StepMap(p)
    assert m.jacobian_requested == "auto" and m.jacobian_method == "differences"
    assert "trailing='contact'" in m.jacobian_note
    assert m.with_param("slope", 0.17).jacobian_method == "differences"
    assert StepMap(Params()).jacobian_note is None
    s = m.guess()[0]
    assert np.array_equal(m.jacobian(s), StepMap(p, jacobian_method="differences")
                          .jacobian(s))


def test_non_finite_columns_are_a_map_failure_of_their_own():
    """A tangent run stopped by its columns while the map itself is fine: NON_FINITE with
    its own reason, not the map's ok."""
    from rimless.hybrid.status import Status

    m = StepMap(SimplestParams(gamma=0.009), "simplest")
    s = np.array([0.2003109, -0.1998325])
    m.section_tangent = lambda s: np.full((4, 2), np.nan)  # type: ignore[method-assign]
    with pytest.raises(MapFailure) as exc:
        m.variational(s)
    assert exc.value.status is Status.NON_FINITE
    assert "variational equations turned non-finite" in exc.value.reason
