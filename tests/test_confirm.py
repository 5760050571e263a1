"""Shooting confirmation accepts only the orbit the simulated tail approaches, on a section
that holds the simulated state (issue 24, item 2; ``confirm_gait``, docs/model.md "Gait
classes", step 6)."""

import dataclasses
import json
import math

import numpy as np
import pytest
from toy_maps import ToyMap, ToyParams

import rimless
from rimless import GaitClass, Params, PeriodOptions
from rimless.analysis import StepMap, confirm_gait, find_orbit
from rimless.analysis import orbits as orbits_module
from rimless.analysis.orbits import SECTION_FACTOR, TAIL_TOL, tail_distance, tail_tolerance
from rimless.cli import main
from rimless.models.rigid.params import RigidParams
from rimless.models.simplest.params import SimplestParams

SLIDING = Params(slope=0.18, contact="flight", mu=0.6)  # every heel strike ends sliding
NOT_CONFIRMED = "not confirmed: the section does not hold the simulated state"
ANOTHER = "not confirmed: Newton converged to another orbit"


def _rel(a, b):
    return float(np.max(np.abs(np.asarray(a) - b) / (1 + np.abs(b))))


# ---- (a) a sliding heel strike: the section cannot hold the gait -----------------------------
@pytest.fixture(scope="module")
def sliding():
    return rimless.simulate(SLIDING)


def test_a_sliding_gait_is_not_confirmed_by_another_orbit(sliding):
    """The run walks a period-1 gait whose heel strikes all end sliding (the slip velocity
    the section (th1, th1dot, th2dot) drops); the step map from those sections is another
    system, whose fixed point (th1dot+ 2.3485, docs/model.md) is not the gait (3.4817).
    Before issue 24 this was "period 1 (confirmed; slowest multiplier 0.2297)"."""
    g, s = sliding.gait, sliding.steps
    assert sliding.ok and g.kind == "periodic" and g.period == 1
    assert np.all(s.slip_velocity_plus[-24:] > 0.1)  # 0.487 m/s at every heel strike
    assert s.th1dot_plus[-1] == pytest.approx(3.4817, abs=1e-4)
    assert g.confirmed is False and g.multiplier is None
    assert NOT_CONFIRMED in g.reason and "sliding" in g.reason
    assert sliding.period_reason == g.reason and sliding.period == 1
    assert g.describe() == "period 1 (not confirmed)"
    # the orbit Newton would have confirmed: the step map's, far from the tail
    orb = find_orbit(StepMap(SLIDING), s.section[-1], 1)
    assert orb.converged and orb.fixed_point[1] == pytest.approx(2.3485, abs=1e-4)
    assert tail_distance(orb.orbit, s.section) > 0.1


def test_the_cli_says_why_the_sliding_gait_is_not_confirmed(capsys):
    args = ["simulate", "--slope", "0.18", "--contact", "flight", "--mu", "0.6"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "gait             period 1 (not confirmed)" in out and NOT_CONFIRMED in out
    assert main(args + ["--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["period"] == 1 and d["gait"]["confirmed"] is False
    assert NOT_CONFIRMED in d["gait"]["reason"] and d["period_reason"] == d["gait"]["reason"]
    assert d["gait"]["multiplier"] is None


def test_a_batch_does_not_confirm_the_sliding_gait():
    from rimless.analysis.confirmed import simulate_batch

    df = simulate_batch([SLIDING, Params()], 30.0, period=PeriodOptions(confirm=True)).summary
    assert list(df.gait_class) == ["periodic", "periodic"]
    assert not df.confirmed[0] and df.confirmed[1]
    assert np.isnan(df.multiplier_abs[0])


# ---- (b) the orbit must be the tail's ---------------------------------------------------------
@pytest.fixture(scope="module")
def paper_tail():
    r = rimless.simulate(Params(), period=PeriodOptions(confirm=False))
    assert r.gait.kind == "periodic" and r.gait.period == 1
    return r.gait, r.steps.section


def _shifted_find_orbit(offset):
    """find_orbit, its orbit moved by ``offset`` (1 + |s|) in th1dot: Newton 'converging'
    to an orbit that far from the one the tail approaches."""
    real = orbits_module.find_orbit

    def shifted(*args, **kw):
        orb = real(*args, **kw)
        d = np.zeros_like(orb.fixed_point)
        d[1] = offset * (1 + abs(orb.fixed_point[1]))
        return dataclasses.replace(orb, fixed_point=orb.fixed_point + d, orbit=orb.orbit + d)
    return shifted


@pytest.mark.parametrize("factor, accepted", [(0.0, True), (0.1, True), (10.0, False)])
def test_an_orbit_moved_away_from_the_tail_is_refused(paper_tail, monkeypatch, factor,
                                                      accepted):
    """The paper's converged tail lies ~1e-10 from its orbit; an orbit moved by 0.1 of the
    floor SECTION_FACTOR TAIL_TOL (1e-4) is still the tail's, one moved by 10 times it is
    another orbit, and its multiplier is not reported."""
    gait, sec = paper_tail
    monkeypatch.setattr(orbits_module, "find_orbit",
                        _shifted_find_orbit(factor * SECTION_FACTOR * TAIL_TOL))
    g = confirm_gait(StepMap(Params()), gait, sec)
    assert g.confirmed is accepted, g.reason
    if accepted:
        assert g.multiplier == pytest.approx(0.363972810, abs=1e-8)
    else:
        assert ANOTHER in g.reason and g.multiplier is None and g.kind == "periodic"


def test_tail_distance_and_tolerance(paper_tail):
    """The acceptance test itself: the tail's orbit is within the tolerance, the same orbit
    moved (every point) or a tail whose last points are displaced is not."""
    gait, sec = paper_tail
    orb = find_orbit(StepMap(Params()), sec[-1], 1)
    tol = tail_tolerance(sec, 1, orb.monodromy, gait.contraction, TAIL_TOL)
    assert tol == pytest.approx(SECTION_FACTOR * TAIL_TOL, rel=1e-3)  # converged: the floor
    assert tail_distance(orb.orbit, sec) < 1e-8
    moved = orb.orbit * (1 + 1e-3)
    assert tail_distance(moved, sec) > tol
    displaced = sec.copy()
    displaced[-3:, 1] += 1e-2
    assert tail_distance(orb.orbit, displaced) > tail_tolerance(
        displaced, 1, orb.monodromy, gait.contraction, TAIL_TOL)


@dataclasses.dataclass(frozen=True)
class SineParams(ToyParams):
    c: float = 0.02


# s -> s + c sin(pi s): stable fixed points at the odd integers (multiplier 1 - c pi =
# 0.937), unstable at the even ones. Near s = 1/2, where the map's slope is 1, Newton's step
# is huge: from a tail still approaching 1 it lands on another stable fixed point.
SINE = ToyMap(lambda s, c: s + c * np.sin(np.pi * s), 1, SineParams())


def _sine_tail(x0, n=4):
    tail = [np.array([x0])]
    for _ in range(n - 1):
        tail.append(SINE(tail[-1]))
    return np.array(tail)


def _slow_gait():
    return GaitClass("not_converged", None, 1 - 0.02 * math.pi, "a planted slow tail",
                     candidate=1)


def test_newton_landing_on_another_stable_orbit_is_refused():
    """A tail 0.45 .. 0.51 approaching 1 (the map reproduces it exactly): Newton converges
    to the stable fixed point 11, which before issue 24 was "confirmed"."""
    tail = _sine_tail(0.45)
    assert find_orbit(SINE, tail[-1], 1).fixed_point[0] == pytest.approx(11.0)
    g = confirm_gait(SINE, _slow_gait(), tail)
    assert g.confirmed is False and ANOTHER in g.reason and g.kind == "not_converged"


@pytest.mark.parametrize("x0", [0.6, 0.7, 0.9])
def test_newton_landing_on_the_tails_orbit_is_accepted(x0):
    """The same slow tails further on: Newton lands on 1, the tail's limit, though the tail
    is still up to 0.34 (1 + 1) away from it (its remaining distance e is part of the
    tolerance)."""
    g = confirm_gait(SINE, _slow_gait(), _sine_tail(x0))
    assert g.confirmed is True and g.kind == "periodic" and g.period == 1, g.reason
    assert g.multiplier.real == pytest.approx(1 - 0.02 * math.pi, abs=1e-6)


def test_a_tail_the_map_does_not_reproduce_is_refused():
    """Sections that are not a trajectory of the map (every second point moved): the
    section does not hold what was simulated, whatever Newton would find."""
    tail = _sine_tail(0.9, 6)
    tail[-2] += 0.01
    g = confirm_gait(SINE, _slow_gait(), tail)
    assert g.confirmed is False and NOT_CONFIRMED in g.reason


# ---- (c) the walkers' gaits are confirmed as before ---------------------------------------------
def test_the_paper_gait_is_confirmed_with_the_same_multiplier():
    """Table I, slope 0.18, bilateral contact: the multiplier before issue 24 was
    0.36397281001394244 (this test's run at commit 5b5a658); the exact Jacobian repeats it to
    rounding."""
    g = rimless.simulate(Params()).gait
    assert g.kind == "periodic" and g.period == 1 and g.confirmed is True
    assert g.multiplier == pytest.approx(0.36397281001394244, abs=1e-12)


def test_the_rigid_wheel_is_confirmed_with_its_closed_form_multiplier():
    """Multiplier eta^2 (docs/model.md; 0.49999999999350003 before issue 24)."""
    p = RigidParams()
    g = rimless.simulate(p).gait
    assert g.kind == "periodic" and g.period == 1 and g.confirmed is True
    assert g.multiplier.real == pytest.approx(p.eta ** 2, abs=3e-11)


def test_the_simplest_walker_is_confirmed_with_the_same_multipliers():
    """Garcia et al.'s gait at gamma = 0.009 (|mu| 0.5891, test_simplest.py): 200 s to fill
    the window. The reference multiplier -0.19009984112259692+0.5575987767049213j is the
    exact Jacobian's at the fixed point of the map integrated with DOP853 at rtol = atol =
    1e-13 (find_orbit to 1e-12; computed for issue 27). The confirmation shoots with RK45 at
    1e-10 and, since issue 27, the simplest walker's own step cap (none): 6e-9 from the
    reference (with the former 1 ms cap it was 5e-11: -0.1900998410822452+0.5575987767505514j,
    commit 5b5a658), within 1e-8."""
    g = rimless.simulate(SimplestParams(), 200.0).gait
    assert g.kind == "periodic" and g.period == 1 and g.confirmed is True
    assert g.multiplier == pytest.approx(-0.19009984112259692 + 0.5575987767049213j, abs=1e-8)
