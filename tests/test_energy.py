"""Energy: conservation without damping, the damping loss, the per-step budget, drift."""

import math

import numpy as np
import pytest
from compliant_oracle import CompliantWheel
from scipy.integrate import simpson

import rimless
from rimless import Params, SolverOptions
from rimless.models.compliant import _generated as gen
from rimless.models.compliant.kernels import radius

from conftest import step_samples

TIGHT = SolverOptions(rtol=1e-11, atol=1e-11)


def _stance_energy(model, ys):
    return np.array([sum(model.energy(y)) for y in ys])


def _kinetic_swing(model, ys):
    """Energy exchanged in a step: the range of the kinetic energy over the stance [J]."""
    T = np.array([model.energy(y)[0] for y in ys])
    return T.max() - T.min()


@pytest.mark.parametrize("engine", ["fast", "scipy"])
def test_energy_conserved_without_damping(engine):
    """c = 0: T + V_g + V_s is constant along a stance. Error relative to the energy the
    step exchanges (kinetic swing ~0.8 J), not to the total (the gravity datum drifts)."""
    p = Params(c=0.0)
    # Undamped, the new stance foot compresses so fast that the hub sinks and the trailing
    # foot scuffs at the start of the third step; two complete stances are checked.
    res = rimless.simulate(p, t_end=0.8, solver=TIGHT, dense=2e-4, engine=engine)
    model = CompliantWheel(p)
    assert res.steps.n >= 2
    for k in range(2):
        _, ys = step_samples(res, k)
        E = _stance_energy(model, ys)
        assert np.abs(E - E[0]).max() / _kinetic_swing(model, ys) < 1e-8


@pytest.mark.parametrize("engine", ["fast", "scipy"])
def test_damping_loss_equals_integrated_dissipation(engine):
    """c > 0: E(start) - E(end) of each stance equals the integral of c |b| thdot^2.
    Simpson on a 0.1 ms grid: quadrature error ~ h^4 |D''''| ~ 1e-13 J, integration 1e-11."""
    p = Params(c=5.0)
    res = rimless.simulate(p, t_end=0.8, solver=TIGHT, dense=1e-4, engine=engine)
    model = CompliantWheel(p)
    for k in range(3):
        ts, ys = step_samples(res, k)
        E = _stance_energy(model, ys)
        D = np.array([model.dissipation_rate(y) for y in ys])
        loss = simpson(D, x=ts)
        assert loss > 1e-3
        assert (E[0] - E[-1]) - loss == pytest.approx(0.0, abs=1e-8 * _kinetic_swing(model, ys))


def _kinetic(M, qd):
    return 0.5 * qd @ M @ qd


@pytest.mark.parametrize("impact_mass,impact_velocity", [
    ("pre", "old"), ("post", "rigid"), ("post", "old"), ("pre", "rigid")])
def test_step_energy_budget_closes(impact_mass, impact_velocity):
    """E(y+_k) - E(y+_{k-1}) = -D_k + dT_in - L_k + dT_out + dV_rel - V_s(y-_k), with
    D_k the quadrature of the damper power over the stance, L_k = 1/2 dv^T M dv (Carnot's
    loss of a plastic impact, dv = qd_in - qd+), dT_in the change of kinetic energy when the
    impact sees its own M and pre-velocity, dT_out the relabel's kinetic change, dV_rel its
    gravity change, and V_s(y-) the spring energy of the old foot that is discarded."""
    p = Params(impact_mass=impact_mass, impact_velocity=impact_velocity)
    res = rimless.simulate(p, t_end=1.0, solver=TIGHT, dense=1e-4)
    model = CompliantWheel(p)
    s = res.steps
    assert s.n >= 4
    for k in range(1, 4):
        ts, ys = step_samples(res, k)
        D = simpson([model.dissipation_rate(y) for y in ys], x=ts)
        y_prev, ym, yp = s.y_plus[k - 1], s.y_minus[k], s.y_plus[k]
        M_imp, J_I, q_new = model.impact_matrices(ym)
        qd_in = model.impact_velocity_in(ym)
        dv = qd_in - yp[4:]
        # Carnot's form is >= 0 by construction; the engine's record, E_in - E_out with the
        # impact's M, equals it only if the impact is plastic (qd+ the M-projection).
        L = _kinetic(M_imp, dv)
        assert s.impact_loss[k] > 0 and s.impact_loss[k] == pytest.approx(L, rel=1e-9)
        T_m, Vg_m, Vs_m = model.energy(ym)
        T_p, Vg_p, Vs_p = model.energy(yp)
        assert Vs_p == pytest.approx(0.0, abs=1e-20)  # the new foot starts at rd
        dT_in = _kinetic(M_imp, qd_in) - T_m
        dT_out = T_p - _kinetic(M_imp, yp[4:])
        dV_rel = Vg_p - Vg_m
        lhs = sum(model.energy(yp)) - sum(model.energy(y_prev))
        rhs = -D + dT_in - L + dT_out + dV_rel - Vs_m
        assert lhs == pytest.approx(rhs, abs=1e-8 * _kinetic_swing(model, ys))


def _constraint_residuals(model, ys):
    p = model.params
    J = np.zeros((2, 4))
    gap, vel = [], []
    for y in ys:
        th = y[2] - y[3] - math.pi / 2
        r, b = radius(th, p.r1, p.r2)
        gap.append(y[1] - p.l * math.cos(y[2]) - r * math.cos(y[3]) - r)
        gen.contact_jacobian(y[:4], r, b, model.pvec, J)
        vel.append(np.abs(J @ y[4:]).max())
    return np.abs(gap), np.array(vel)


def test_constraint_drift_bounded_over_30s(run_018):
    """The contact is enforced at acceleration level, so the residuals are integration
    error. Each impact re-zeroes them (the new contact is located by the guard), so they
    cannot accumulate across steps: within one step of ~205 accepted RK45 steps of 1 ms the
    local error (O(h^5) ~ 1e-13 here, far below the tolerance because max_step binds) sums
    to ~2e-11. Bounds with margin 500: gap 1e-8 m (4e-8 l), rate 1e-7 m/s (1e-7 of |v|)."""
    model = CompliantWheel(run_018.params)
    traj = run_018.trajectory
    gap, vel = _constraint_residuals(model, traj.y)
    assert traj.t[-1] > 29.9
    assert gap.max() < 1e-8
    assert vel.max() < 1e-7
    # No secular growth: the last third of the run drifts no more than the first third.
    first, last = traj.t < 10.0, traj.t > 20.0
    assert gap[last].max() <= 2 * gap[first].max() + 1e-14


def test_contact_velocity_zero_after_every_impact(run_018):
    """J(q+) qd+ = 0 to rounding after every impact (the impulse enforces it)."""
    model = CompliantWheel(run_018.params)
    p = run_018.params
    J = np.zeros((2, 4))
    for yp in run_018.steps.y_plus:
        gen.contact_jacobian(yp[:4], p.rd, p.b, model.pvec, J)
        assert np.abs(J @ yp[4:]).max() < 1e-13
        assert model.ankle(yp)[2] == pytest.approx(p.rd, rel=1e-14)


# ---- kinks of the radius law (docs/model.md, "Kinks") ------------------------------------
KINKY = dict(rd=0.0495, slope=0.15)  # the ankle crosses th = 0 in most steps


@pytest.mark.parametrize("engine", ["fast", "scipy"])
def test_energy_balance_closes_across_kinks_without_damping(engine):
    """c = 0: within a stance only the kink maps change T + V_g + V_s, so, from the states
    alone, E(y-_k) - E(y+_{k-1}) + kink_loss_k = 0, with every kink_loss >= 0 (energy never
    grows). At rtol = 1e-11 the integration error over a step is ~1e-10 of the ~1 J the
    step exchanges (E_ref); the bound 1e-8 E_ref leaves a factor 30 over the largest seen,
    and is ~10^5 times below the growth without the kink map."""
    p = Params(c=0.0, **KINKY)
    res = rimless.simulate(p, 0.6, solver=TIGHT, engine=engine)
    model = CompliantWheel(p)
    s = res.steps
    assert s.n >= 2 and s.kinks.sum() >= 1
    starts = np.vstack((res.y0, s.y_plus[:-1]))
    for k in range(s.n):
        e_ref = model.energy_scale(starts[k])
        de = sum(model.energy(s.y_minus[k])) - sum(model.energy(starts[k]))
        assert s.kink_loss[k] >= 0.0
        assert de + s.kink_loss[k] == pytest.approx(0.0, abs=1e-8 * e_ref)
        assert s.stance_energy_change[k] == pytest.approx(de, abs=1e-12 * e_ref)
    assert s.kink_loss[s.kinks > 0].min() > 1e-4  # the kinks do dissipate


@pytest.mark.parametrize("engine", ["fast", "scipy"])
def test_contact_stays_at_roundoff_across_kinks(engine):
    """The kink map puts the velocities on the new piece's constraint, so the gap and the
    contact velocity stay at the integration error (rtol 1e-11) across kinks, checked on the
    dense samples (quartic interpolant: its error at 1e-11 is ~1e-10 in the velocity)."""
    p = Params(**KINKY)
    res = rimless.simulate(p, 1.5, solver=TIGHT, engine=engine, dense=5e-4)
    assert res.ok and res.steps.kinks.sum() >= 4
    gap, vel = _constraint_residuals(CompliantWheel(p), res.trajectory.y)
    assert gap.max() < 1e-11
    assert vel.max() < 1e-8
    assert res.steps.constraint_gap_max.max() < 1e-11
    assert res.steps.constraint_velocity_max.max() < 1e-10


@pytest.mark.parametrize("engine", ["fast", "scipy"])
def test_without_the_kink_map_the_drift_is_reported(engine):
    """kink_events=False integrates across the jump of J (as ode45 would): the foot drifts
    and the run must end with constraint_error, never ok. (This fails if the option were
    ignored, since the default applies the kink map and walks on.)"""
    p = Params(**KINKY)
    assert rimless.simulate(p, 3.0, engine=engine).ok
    bad = rimless.simulate(p.replace(kink_events=False), 3.0, engine=engine)
    assert bad.status is rimless.Status.CONSTRAINT_ERROR
    assert "contact" in bad.reason and "in the step ending at t" in bad.reason
    # With a stiff spring and c = 0, integrating across creates energy (+0.7 J in a step):
    # with the gap and velocity checks switched off, the energy check must catch it.
    stiff = p.replace(k=2000.0, c=0.0)
    assert rimless.simulate(stiff, 2.0, engine=engine).steps.stance_energy_change.max() < 1e-5
    loose = rimless.simulate(stiff.replace(kink_events=False), 2.0, engine=engine,
                             solver=SolverOptions(constraint_tol=1.0))
    assert loose.status is rimless.Status.CONSTRAINT_ERROR
    assert "stance energy grew" in loose.reason


# ---- Baumgarte stabilisation (docs/model.md) ---------------------------------------------
def _contact_signed(model, ys):
    """(normal gap [m], tangential and normal contact velocity J qd [m/s]) at each state."""
    p = model.params
    J = np.zeros((2, 4))
    out = []
    for y in ys:
        r, b = radius(y[2] - y[3] - math.pi / 2, p.r1, p.r2)
        gen.contact_jacobian(y[:4], r, b, model.pvec, J)
        out.append((y[1] - p.l * math.cos(y[2]) - r * math.cos(y[3]) - r, *(J @ y[4:])))
    return np.array(out)


@pytest.mark.parametrize("engine", ["fast", "scipy"])
@pytest.mark.parametrize("stabilisation", ["none", "baumgarte"])
def test_constraint_violation_evolves_as_the_stabilisation_says(engine, stabilisation):
    """Start off the constraint (gap g0 = 1e-5 m, contact velocity 1e-4 m/s in both rows)
    and follow the violation over 0.1 s of stance. The KKT solve enforces the acceleration
    rows exactly, so the violation obeys a linear ODE whatever the state does:
    without stabilisation g'' = 0 and v_t' = 0, so g = g0 + v_n0 t and v_t = v_t0;
    with Baumgarte (rate beta) g'' + 2 beta g' + beta^2 g = 0 and v_t' + beta v_t = 0, so
    g = (g0 + (v_n0 + beta g0) t) e^(-beta t), v_n = (v_n0 - beta (v_n0 + beta g0) t)
    e^(-beta t), v_t = v_t0 e^(-beta t). At rtol = 1e-11 the largest error seen is 3e-13
    (in the velocities); the bound 1e-10 is 1e-6 of the violation, while ignoring the
    option moves g(0.1 s) by 1.5e-5 m. (constraint_tol = 1 lets the run start off it.)"""
    p = Params(stabilisation=stabilisation)
    model = CompliantWheel(p)
    y0 = model.initial_state()
    y0[1] += 1e-5
    y0[4] += 1e-4
    y0[5] += 1e-4
    g0, vt0, vn0 = _contact_signed(model, [y0])[0]
    res = rimless.simulate(p, 0.1, y0=y0, engine=engine, dense=1e-3,
                           solver=SolverOptions(rtol=1e-11, atol=1e-11, constraint_tol=1.0))
    assert res.ok and res.steps.n == 0  # one stance, no impact
    t = res.trajectory.t - res.trajectory.t[0]
    if stabilisation == "none":
        decay, g, vn, vt = 1.0, g0 + vn0 * t, vn0 + 0 * t, vt0 + 0 * t
    else:
        beta = p.baumgarte_rate
        decay = np.exp(-beta * t)
        g = (g0 + (vn0 + beta * g0) * t) * decay
        vn = (vn0 - beta * (vn0 + beta * g0) * t) * decay
        vt = vt0 * decay
    got = _contact_signed(model, res.trajectory.y)
    np.testing.assert_allclose(got[:, 0], g, rtol=0, atol=1e-10)
    np.testing.assert_allclose(got[:, 1], vt, rtol=0, atol=1e-10)
    np.testing.assert_allclose(got[:, 2], vn, rtol=0, atol=1e-10)


def test_energy_budget_is_the_trapezoid_error():
    """The records' budget, E(y-) - E(start) = -(damping + touchdown + friction + kink
    losses), closes to the error of their trapezoidal loss integrals, O(max_step^2) and
    not set by rtol: the figures docs/model.md quotes (Energy budget per mode), the worst
    step of the first 0.7 s at Table I, slope 0.18 relative to its losses: 8.2e-5 at the
    paper's settings (max_step 1 ms), 3.3e-6 at 2e-4 s and 2.1e-7 at 5e-5 s with rtol =
    atol = 1e-10 (measured on this tree; the bounds leave a factor 1.5, and the ratio
    between 2e-4 s and 5e-5 s is the trapezoid's 16 within a factor 1.5)."""
    def worst(solver):
        st = rimless.simulate(Params(slope=0.18), 0.7, solver=solver).steps
        loss = (st["damping_loss"] + st["touchdown_loss"] + st["friction_work"]
                + st["kink_loss"])
        res = st["stance_energy_change"] + loss
        return float(np.max(np.abs(res) / loss))

    paper = worst(SolverOptions())
    coarse = worst(SolverOptions(rtol=1e-10, atol=1e-10, max_step=2e-4))
    fine = worst(SolverOptions(rtol=1e-10, atol=1e-10, max_step=5e-5))
    assert 8.2e-5 / 1.5 < paper < 8.2e-5 * 1.5
    assert 3.3e-6 / 1.5 < coarse < 3.3e-6 * 1.5
    assert 2.1e-7 / 1.5 < fine < 2.1e-7 * 1.5
    assert 16 / 1.5 < coarse / fine < 16 * 1.5
    # the tolerance alone does not close it: rtol 1e-10 at the paper's 1 ms step
    assert worst(SolverOptions(rtol=1e-10, atol=1e-10)) > 1e-5
