"""The physical contact of the compliant wheel (issue 11): flight phases, touchdowns and
Coulomb friction (``contact = "flight"``, ``mu``), on both engines.

What is checked against something independent:
- where the ground never has to pull, the flight contact is the paper's model, to 1e-10;
- the energy budget of every step, each term from its own source (the state's energy,
  the impacts' kinetic losses, the damper's and the friction's power integrated along the
  run); without damping a step conserves T + V_g + V_s up to its touchdown losses;
- the sliding flow equals the sticking flow on the cone's boundary (|lam_t| = mu lam_n),
  where the two laws coincide;
- a touchdown's velocity jump is an impulse through the contact (J^T Lam, Lam_n >= 0)
  that leaves no contact velocity;
- the compiled engine against the scipy reference on a gait with flight.
"""

import math

import numpy as np
import pytest
from compliant_oracle import CompliantWheel, touchdown_impulse
from scipy.optimize import brentq

import rimless
from rimless import Params, SolverOptions, Status
from rimless.hybrid.compiled import engine
from rimless.hybrid.spec import EventKind
from rimless.models.compliant import _generated as gen
from rimless.models.compliant import kernels as K
from rimless.models.compliant import model as M
from rimless.models.compliant.kernels import radius
from rimless.models.compliant.model import SPEC

TIGHT = SolverOptions(rtol=1e-10, atol=1e-10)
FLIGHT = Params(slope=0.18, contact="flight")


def _budget_residual(steps, k):
    """E(y-) - E(start) + every loss of step k [J] (0 when the budget closes)."""
    return (steps["stance_energy_change"][k] + steps["damping_loss"][k]
            + steps["touchdown_loss"][k] + steps["friction_work"][k] + steps["kink_loss"][k])


# ---- the contract ------------------------------------------------------------------------
def test_modes_and_fail_statuses():
    assert SPEC.modes == ("stance", "flight", "slide", "double", "double_flight",
                          "double_slide", "kink")
    assert (K.MODE_STANCE, K.MODE_FLIGHT, K.MODE_SLIDE, K.MODE_DOUBLE, K.MODE_DOUBLE_FLIGHT,
            K.MODE_DOUBLE_SLIDE, K.MODE_KINK) == (0, 1, 2, 3, 4, 5, 6)
    expected = {"fell_back": M.FELL_BACK, "scuff": M.SCUFFING, "lift_off": M.LIFT_OFF,
                "impact_pulls": M.IMPACT_PULLS, "singular": M.SINGULAR,
                "painleve": M.PAINLEVE, "in_ground": M.SCUFFING}
    # the engines' status codes of the FAIL events (the table they are built with) decode
    # to the model's own declared statuses, the very objects a result carries
    codes, kinds = SPEC.event_table("status"), SPEC.event_table("kind")
    fails = {e.name: SPEC.status_of(codes[i]) for i, e in enumerate(SPEC.events)
             if kinds[i] == EventKind.FAIL}
    assert fails == expected and all(fails[n] is s for n, s in expected.items())
    assert not set(map(str, SPEC.statuses)) & {s.value for s in Status}  # none the engine's
    for name in ("flight_time", "touchdowns", "heel_strike_in_flight", "slip_distance",
                 "friction_work", "touchdown_loss", "damping_loss"):
        assert name in SPEC.record_names
    assert len(SPEC.records) == K.N_REC and len(SPEC.events) == K.N_EVENTS


@pytest.mark.parametrize("kw, field", [
    (dict(mu=0.5), "mu"),                               # friction needs the flight contact
    (dict(contact="flight", mu=0.0), "mu"),
    (dict(contact="flight", mu=-1.0), "mu"),
    (dict(contact="flight", mu=math.nan), "mu"),
    (dict(contact="flight", mu=True), "mu"),
    (dict(contact="flight", mu="1"), "mu"),
    (dict(contact="flight", ankle="locked"), "ankle"),
    (dict(contact="flight", foot_mass=0.0), "foot_mass"),
    (dict(contact="flight", foot_position=0.0), "foot_mass"),
    (dict(contact="sticky"), "contact"),
    (dict(trailing="glued"), "trailing"),
])
def test_contact_params_refused(kw, field):
    with pytest.raises(rimless.ParameterError, match=f"^{field}: expected"):
        Params(**kw)


def test_contact_params_accepted():
    assert Params().contact == "bilateral" and Params().mu == math.inf
    assert Params().trailing == "snap"
    Params(contact="flight", mu=0.8)
    Params(contact="flight", foot_mass=0.0, foot_inertia=1e-4, wheel_inertia=1e-3)


# ---- no flight: the paper's model --------------------------------------------------------
@pytest.mark.parametrize("slope", [0.09, 0.12, 0.15])
def test_no_flight_in_the_gaits_where_the_ground_pushes(slope):
    """Table I, slopes 0.09-0.15: on the steady gait the normal force stays positive, so the
    flight contact's gait is the bilateral model's, to 1e-10 (the same arithmetic once no
    flight occurs: the step maps are bit-identical there). The paper's start is not: right
    after the first heel strike the ground would pull, and the wheel flies in the first
    steps of every slope here, converging to the same gait."""
    from rimless.analysis.orbits import find_orbit
    from rimless.analysis.stepmap import StepMap

    a = rimless.simulate(Params(slope=slope), t_end=30.0)
    b = rimless.simulate(Params(slope=slope, contact="flight"), t_end=30.0)
    assert a.status is b.status is Status.OK and a.period == b.period == 1
    assert b.steps["touchdowns"][:3].sum() >= 1  # the transient flies
    tail = slice(-20, None)
    assert np.all(b.steps["flight_time"][tail] == 0) and np.all(b.steps["touchdowns"][tail] == 0)
    assert np.all(b.steps["normal_force_min"][tail] > 0)
    # x is the distance walked: the transient's differs
    assert np.abs(a.steps.y_plus[tail, 1:] - b.steps.y_plus[tail, 1:]).max() <= 1e-10
    for name in ("step_period", "step_speed", "impact_loss"):
        assert np.abs(a.steps[name][tail] - b.steps[name][tail]).max() <= 1e-10
    oa = find_orbit(StepMap(Params(slope=slope)), a.steps.section[-1])
    ob = find_orbit(StepMap(Params(slope=slope, contact="flight")), a.steps.section[-1])
    assert np.abs(oa.fixed_point - ob.fixed_point).max() <= 1e-10
    assert np.abs(oa.multipliers - ob.multipliers).max() <= 1e-10


# ---- flight ------------------------------------------------------------------------------
def test_flight_gait_at_018():
    """Table I, slope 0.18: where the paper's ground pulls, the wheel flies for part of every
    step and touches down once, then walks a period-1 gait (Newton on the step map)."""
    from rimless.analysis.orbits import find_orbit
    from rimless.analysis.stepmap import StepMap

    res = rimless.simulate(FLIGHT, t_end=30.0)
    assert res.status is Status.OK and res.period == 1
    st = res.steps
    assert np.all(st["flight_time"][-10:] > 0.01) and np.all(st["touchdowns"][-10:] == 1)
    assert not st["heel_strike_in_flight"][-10:].any()
    orbit = find_orbit(StepMap(FLIGHT), st.section[-1])
    assert np.abs(orbit.fixed_point - st.section[-1]).max() < 1e-5
    assert np.all(np.abs(orbit.multipliers) < 1)


@pytest.mark.parametrize("mu, tol", [(math.inf, 2e-6), (0.6, 1e-5)])
def test_energy_budget_closes_with_flight(mu, tol):
    """Every step: E(y-) - E(start) = -(damping loss + touchdown loss + friction work + kink
    loss), with E = T + V_g + V_s (the oracle's, from the state alone), the touchdown loss
    from the impacts' kinetic energies and the damping and friction losses the records'
    trapezoidal integrals over the accepted points. The residual is the trapezoid's error,
    O(h^2): measured 2.6e-7 (no slip) and 2.1e-6 (mu = 0.6) of the step's losses at
    max_step = 5e-5 s, 16 times less than at 2e-4 s (checked here: a physics error would
    not shrink); the bounds leave a factor 5-8."""
    p = Params(slope=0.18, contact="flight", mu=mu)
    ratios = []
    for max_step in (2e-4, 5e-5):
        res = rimless.simulate(p, t_end=0.7, solver=SolverOptions(
            rtol=1e-10, atol=1e-10, max_step=max_step))
        st = res.steps
        assert res.status is Status.OK and st.n >= 3 and np.all(st["touchdowns"][1:] == 1)
        loss = st["damping_loss"] + st["touchdown_loss"] + st["friction_work"]
        ratios.append(max(abs(_budget_residual(st, k)) / loss[k] for k in range(st.n)))
    assert ratios[1] < tol
    assert ratios[0] / ratios[1] > 10  # h^2: 16
    if mu < math.inf:
        assert np.all(st["slip_distance"][1:] > 1e-4) and np.all(st["friction_work"] >= 0)
        # mu = 0.6: the heel strike's no-slip impulse leaves the cone; it ends sliding
        assert np.all(st["slip_velocity_plus"][1:] != 0)
    else:
        assert np.all(st["slip_velocity_plus"] == 0)
    model = CompliantWheel(p)
    assert st["stance_energy_change"][0] == pytest.approx(
        sum(model.energy(st.y_minus[0])) - sum(model.energy(res.y0)), abs=1e-12)


def test_flight_conserves_energy_without_damping():
    """c = 0: T + V_g + V_s is constant in stance and in flight, and drops at a touchdown by
    exactly the impact's kinetic loss; relative to the energy the step exchanges (its
    touchdown loss), to the integration tolerance."""
    p = Params(slope=0.18, contact="flight", c=0.0)
    res = rimless.simulate(p, t_end=0.45, solver=SolverOptions(rtol=1e-12, atol=1e-12),
                           dense=2e-4)
    st = res.steps
    flights = np.flatnonzero(st["touchdowns"] > 0)
    assert flights.size >= 1
    model = CompliantWheel(p)
    for k in flights:
        assert st["damping_loss"][k] == 0.0
        assert abs(_budget_residual(st, k)) < 1e-7 * st["touchdown_loss"][k]
    # along the samples of a flight (stance foot above the ground) E is constant
    ys = res.trajectory.y
    th = ys[:, 2] - ys[:, 3] - math.pi / 2
    r = np.array([radius(v, p.r1, p.r2)[0] for v in th])
    gap = ys[:, 1] - p.l * np.cos(ys[:, 2]) - r * np.cos(ys[:, 3]) - r
    air = gap > 1e-7
    assert air.sum() > 20
    E = np.array([sum(model.energy(y)) for y in ys[air]])
    run = np.flatnonzero(np.diff(np.flatnonzero(air)) > 1)  # the first flight only
    first = E[: run[0] + 1] if run.size else E
    swing = np.ptp([model.energy(y)[0] for y in ys[air]])
    assert np.ptp(first) < 1e-9 * swing


def test_touchdown_is_an_impulse_through_the_contact():
    """The touchdown map on a state of the 0.18 gait's flight, its foot moved onto the ground
    and given a downward velocity: qd+ - qd- = M^-1 J^T Lam with Lam_n >= 0 (least squares
    residual at round-off), J qd+ = 0, loss = T- - T+ > 0, the stance mode after."""
    eng = engine(SPEC)
    P = FLIGHT.vector()
    res = rimless.simulate(FLIGHT, t_end=0.45, dense=1e-3)
    y = res.trajectory.y[np.searchsorted(res.trajectory.t, 0.35)].copy()
    th = y[2] - y[3] - math.pi / 2
    r, b = radius(th, FLIGHT.r1, FLIGHT.r2)
    y[1] -= y[1] - FLIGHT.l * math.cos(y[2]) - r * math.cos(y[3]) - r  # on the ground
    y[5] -= 0.3  # the hub falls
    J = np.zeros((2, 4))
    M = np.zeros((4, 4))
    gen.contact_jacobian(y[:4], r, b, P[:8], J)
    gen.mass_matrix(y[:4], r, b, P[:8], M)
    work = eng.make_work()
    acc = np.zeros(K.N_ACC)
    y1 = y.copy()
    mode = eng.restart(K.MODE_FLIGHT, K.EV_TOUCHDOWN, 0.35, y1, P, work, acc)
    assert mode in (K.MODE_STANCE, K.MODE_FLIGHT)
    assert np.abs(J @ y1[4:]).max() < 1e-12
    lam, residual, loss = touchdown_impulse(J, M, y[4:], y1[4:])
    assert residual < 1e-12
    assert lam[1] > 0
    assert acc[K.A_TDLOSS] == pytest.approx(loss, rel=1e-12)
    assert acc[K.A_TDLOSS] > 0 and acc[K.A_NTOUCH] == 1


def test_pulling_touchdown_is_refused_unless_friction_slides():
    """A foot that reaches the ground slowly (v_n = -0.01 m/s) while sliding fast along it:
    stopping the slip through the coupling J_t M^-1 J_n^T needs a pulling normal impulse
    for one slip direction. With mu = inf the map leaves the state as it is and arms the
    impact_pulls failure (its event is 0 at the state: it fires at the next solve's start);
    with mu = 0.5 Routh's sliding impact pushes (Lam_n > 0), ends on J_n qd+ = 0 and slides
    on, losing kinetic energy."""
    eng = engine(SPEC)
    res = rimless.simulate(Params(slope=0.18), t_end=0.3, dense=1e-3)
    y0 = res.trajectory.y[np.searchsorted(res.trajectory.t, 0.2)].copy()
    th = y0[2] - y0[3] - math.pi / 2
    r, b = radius(th, FLIGHT.r1, FLIGHT.r2)
    J = np.zeros((2, 4))
    gen.contact_jacobian(y0[:4], r, b, FLIGHT.vector()[:8], J)
    pulled = []
    for vt in (-3.0, 3.0):
        y = y0.copy()
        y[4] += vt
        y[5] -= 0.01
        work = eng.make_work()
        acc = np.zeros(K.N_ACC)
        y1 = y.copy()
        P = FLIGHT.vector()
        mode = eng.restart(K.MODE_FLIGHT, K.EV_TOUCHDOWN, 0.2, y1, P, work, acc)
        if work[9][K.C_PULL] == K.EV_IMPACT_PULLS:
            pulled.append(vt)
            assert mode == K.MODE_FLIGHT and np.array_equal(y1, y) and acc[K.A_NTOUCH] == 0
            assert eng.event(mode, K.EV_IMPACT_PULLS, y1, np.zeros(2), P, work) == 0.0
            Pf = Params(slope=0.18, contact="flight", mu=0.5).vector()
            work = eng.make_work()
            acc = np.zeros(K.N_ACC)
            y2 = y.copy()
            mode = eng.restart(K.MODE_FLIGHT, K.EV_TOUCHDOWN, 0.2, y2, Pf, work, acc)
            assert work[9][K.C_PULL] == 0 and mode == K.MODE_SLIDE
            assert abs(J[1] @ y2[4:]) < 1e-12 and abs(J[0] @ y2[4:]) > 0.1
            assert acc[K.A_TDLOSS] > 0
    assert len(pulled) == 1


def _engines_agree(p, t_end, n_min):
    """Fast and scipy engines at rtol = atol = 1e-10 (as for the default model): both ok,
    the same steps (at least ``n_min``), impact times to 1e-9 s, post-impact states to
    1e-8. Returns both results."""
    a = rimless.simulate(p, t_end=t_end, solver=TIGHT)
    b = rimless.simulate(p, t_end=t_end, solver=TIGHT, engine="scipy")
    assert a.status is b.status is Status.OK and a.steps.n == b.steps.n >= n_min
    assert np.abs(a.steps.t - b.steps.t).max() < 1e-9
    assert np.abs(a.steps.y_plus - b.steps.y_plus).max() < 1e-8
    return a, b


def test_engines_agree_with_flight():
    """Fast and scipy engines on a run with flights and touchdowns (``_engines_agree``),
    flight times to 1e-9 s, the same touchdowns."""
    a, b = _engines_agree(FLIGHT, 0.7, 3)
    assert np.abs(a.steps["flight_time"] - b.steps["flight_time"]).max() < 1e-9
    assert np.array_equal(a.steps["touchdowns"], b.steps["touchdowns"])


def test_singular_free_dynamics_detected():
    """M(q) is singular where the foot centre's distance from the hub,
    d(th) = sqrt(l^2 + r^2 - 2 l r sin th), is stationary in the ankle angle (the foot mass
    then has no radial inertia in th); the flight's conditioning event is negative there
    and positive at the designed shape."""
    p = FLIGHT
    P = p.vector()
    eng = engine(SPEC)

    def dd(th):
        r, b = radius(th, p.r1, p.r2)
        return r * b - p.l * (b * math.sin(th) + r * math.cos(th))

    th_s = brentq(dd, 0.5, 2.0)
    work = eng.make_work()
    aux = np.zeros(2)
    values = []
    for th in (th_s, p.th_d):
        y = np.array([0.0, 0.3, 0.1, 0.1 - th - math.pi / 2, 1.0, 0.0, 5.0, 4.0])
        values.append(eng.event(K.MODE_FLIGHT, K.EV_SINGULAR, y, aux, P, work))
    assert values[0] < 0 < values[1]


# ---- friction ----------------------------------------------------------------------------
def test_slide_flow_equals_stance_on_the_cone():
    """On the friction cone's boundary (mu = |lam_t / lam_n| of the sticking force) the
    sliding law with s = -sign(lam_t) gives the sticking accelerations and force."""
    eng = engine(SPEC)
    res = rimless.simulate(Params(slope=0.18), t_end=0.3, dense=1e-3)
    y = res.trajectory.y[np.searchsorted(res.trajectory.t, 0.21)].copy()
    work = eng.make_work()
    F0, F1 = np.zeros((1, 8)), np.zeros((1, 8))
    a0, a1 = np.zeros(2), np.zeros(2)
    eng.flow(K.MODE_STANCE, y, Params(slope=0.18).vector(), work, F0, 0, a0)
    mu = abs(a0[0] / a0[1])
    work[9][K.C_SIGN] = -np.sign(a0[0])
    eng.flow(K.MODE_SLIDE, y, Params(slope=0.18, contact="flight", mu=mu).vector(), work,
             F1, 0, a1)
    assert np.abs(F1 - F0).max() < 1e-9 * np.abs(F0).max()
    assert np.abs(a1 - a0).max() < 1e-10 * np.abs(a0).max()


def test_friction_mu_1_slips_within_the_cone():
    """mu = 1 at 0.18: the sticking force reaches the cone briefly in every step, the foot
    slips (~1 um), friction_work >= 0, and the friction demand in stance never exceeds mu
    (the slip event holds it on the cone)."""
    p = Params(slope=0.18, contact="flight", mu=1.0)
    res = rimless.simulate(p, t_end=2.0, solver=TIGHT)
    st = res.steps
    assert res.status is Status.OK and st.n >= 8
    assert np.all(st["slip_distance"][1:] > 0) and np.all(st["friction_work"] >= 0)
    assert np.all(st["friction_ratio_max"] <= 1.0 + 1e-9)
    assert np.all(st["touchdowns"][1:] == 1)


@pytest.mark.parametrize("mu", [0.6, 1.0])
def test_engines_agree_with_friction(mu):
    """Both engines with slip, stick, flight and touchdowns (``_engines_agree``), slip
    distances to 1e-9 m."""
    a, b = _engines_agree(Params(slope=0.18, contact="flight", mu=mu), 0.5, 2)
    assert np.abs(a.steps["slip_distance"] - b.steps["slip_distance"]).max() < 1e-9


def test_painleve_is_a_status():
    """Painleve's inconsistent case (a slide with a non-positive normal mobility
    J_n M^-1 (J_n - mu s J_t)^T where the free motion presses the foot into the ground) ends
    the run with that status and its reason, on both engines at the same time: r_d 0.035,
    k 500, slope 0.35, mu 0.6 (the one such run of the report's physical-wheel grids,
    benchmarks/painleve_count.py)."""
    p = Params(rd=0.035, k=500.0, slope=0.35, contact="flight", mu=0.6)
    a = rimless.simulate(p, t_end=30.0)
    b = rimless.simulate(p, t_end=a.t_final + 0.01, engine="scipy")
    assert a.status is b.status is M.PAINLEVE
    assert "Painleve" in a.reason and a.reason == b.reason


def test_painleve_with_lift_off_flies():
    """mu = 1.5 at 0.18: where the sticking force leaves the cone (t = 0.2165 s), forward
    sliding has a negative normal mobility, but the free motion lifts the foot off: the
    wheel flies there (before the resolution the run ended painleve at that time), no slide
    happens, and both engines agree (``_engines_agree``)."""
    p = Params(slope=0.18, contact="flight", mu=1.5)
    a, b = _engines_agree(p, 0.45, 2)
    k = int(np.searchsorted(a.steps.t, 0.2165))
    assert a.steps.t_start[k] < 0.2165 < a.steps.t[k]
    assert a.steps["flight_time"][k] > 0.01 and a.steps["slip_distance"][k] == 0.0


def test_batch_summaries_of_the_contact():
    """simulate_batch (sweeps) carries the contact records over the last steps: the
    flight gait at 0.18 flies and touches down, the bounding gait at 0.30 strikes its heel
    in flight, mu = 0.6 slips; the bilateral model never flies."""
    from rimless.hybrid.batch import simulate_batch

    pts = [Params(slope=0.18), Params(slope=0.18, contact="flight"),
           Params(slope=0.30, contact="flight"), Params(slope=0.18, contact="flight", mu=0.6)]
    df = simulate_batch(pts, t_end=30.0, workers=1).summary
    assert list(df.status) == ["ok"] * 4
    assert df.flight_time_max[0] == 0 and df.flight_time_max[1:].min() > 0.01
    assert list(df.touchdowns_max) == [0, 1, 0, 1]
    assert list(df.bounding) == [0, 0, 1, 0]
    assert df.slip_distance_max[3] > 1e-3 and df.slip_distance_max[:3].max() == 0


def test_cli_flight_and_mu(capsys):
    import json

    from rimless.cli import main

    assert main(["simulate", "--contact", "flight", "--mu", "0.8", "--t-end", "1"]) == 0
    assert "status" in capsys.readouterr().out
    assert main(["simulate", "--contact", "flight", "--mu", "0.8", "--t-end", "1",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["params"]["contact"] == "flight" and d["params"]["mu"] == 0.8
    assert main(["simulate", "--contact", "flight", "--mu", "inf", "--t-end", "1",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["params"]["mu"] is None  # JSON has no infinity: the CLI writes null
    assert main(["simulate", "--contact", "glued"]) != 0
