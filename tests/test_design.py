"""Inverse gait design (analysis.design, rimless design)."""

import json

import numpy as np
import pytest

import rimless
from rimless import Params, SolverOptions
from rimless.analysis import StepMap
from rimless.analysis.design import design_gait, parse_target
from rimless.cli import main


@pytest.fixture(scope="module")
def speed_one():
    return design_gait(StepMap(Params()), "speed", 1.0, "slope", 0.15, 0.2)


def test_speed_target_is_met_by_an_independent_simulation(speed_one):
    """The slope found for 1 m/s, simulated from the paper's start (not the orbit) at
    the analysis tolerances: its gait settles on period 1 and walks at 1 m/s to the
    settling's and the integration's error (the slowest multiplier 0.40: after 30 s,
    ~150 steps, the transient is below 1e-50; the integration at 1e-10: 1e-8)."""
    d = speed_one
    assert d.status == "found" and len(d.solutions) == 1
    sol = d.best
    assert sol.stable and abs(sol.achieved - 1.0) < 1e-10
    assert 0.15 < sol.value < 0.18  # slower than Table I's 1.036 m/s at slope 0.18
    r = rimless.simulate(Params(slope=sol.value), 30.0,
                         solver=SolverOptions(rtol=1e-10, atol=1e-10))
    assert r.gait.period == 1
    assert r.steps.step_speed[-1] == pytest.approx(1.0, abs=1e-8)
    np.testing.assert_allclose(r.steps.section[-1], sol.orbit.fixed_point, atol=1e-8)


def test_design_meets_the_independent_implementation(capsys):
    """MODEL.md's independent implementation: 1.036436 m/s at slope 0.18 (Table I). The
    speed's 7 digits (+-5e-7) over d speed / d slope ~ 2.5 m/s per rad: 2e-7 in slope;
    1e-6 here. Through the CLI."""
    assert main(["design", "--target", "speed=1.036436", "--vary", "slope", "--from", "0.17",
                 "--to", "0.19", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "found" and len(d["solutions"]) == 1
    s = d["solutions"][0]
    assert s["slope"] == pytest.approx(0.18, abs=1e-6) and s["stable"] is True
    assert len(s["multipliers"]) == 3 and s["spectral_radius"] < 1


def test_unreachable_target_and_bad_input(capsys):
    d = design_gait(StepMap(Params()), "speed", 5.0, "slope", 0.17, 0.19)
    assert d.status == "not_reached" and not d.solutions
    lo, hi = d.measure_range
    assert lo < 1.036436 < hi < 5.0 and "ranges over" in d.reason
    with pytest.raises(rimless.ParameterError, match="target: expected NAME=VALUE"):
        parse_target("speed")
    with pytest.raises(rimless.ParameterError, match="target: expected NAME=VALUE"):
        parse_target("height=1")
    with pytest.raises(rimless.ParameterError, match="quantity: expected one of speed"):
        design_gait(StepMap(Params()), "sped", 1.0, "slope", 0.15, 0.2)
    assert main(["design", "--target", "speed=1", "--vary", "bogus"]) == 2
    assert "param: expected one of" in capsys.readouterr().err
