"""``rimless simulate``: summary, JSON, and agreement with the API."""

import json

import pytest

import rimless
from rimless.cli import main


def test_simulate_summary(capsys):
    assert main(["simulate", "--slope", "0.18", "--t-end", "30"]) == 0
    out = capsys.readouterr().out
    for word in ("status", "period", "step period", "step speed", "radius range",
                 "min normal force", "last th1dot+"):
        assert word in out
    assert "ok" in out and "5.018154" in out and "0.204893" in out


def test_simulate_json_matches_api(capsys):
    args = ["simulate", "--slope", "0.2", "--k", "800", "--c", "4", "--rd", "0.04",
            "--t-end", "3", "--json"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    d = json.loads(out)
    assert {"status", "reason", "period", "params", "steps"} <= set(d)
    assert d["status"] == "ok" and d["period"] is None  # 3 s is inside the transient
    assert d["params"]["k"] == 800 and d["params"]["foot_mass"] == 0.25
    assert set(rimless.Params.field_names()) <= set(d["params"])
    res = rimless.simulate(rimless.Params(slope=0.2, k=800, c=4, rd=0.04), 3.0)
    assert len(d["steps"]) == res.steps.n > 5
    keys = {"t", "th1dot_plus", "step_period", "step_speed", "r_min", "r_max",
            "normal_force_min"}
    for i, step in enumerate(d["steps"]):
        assert keys <= set(step)
        assert step["t"] == res.steps.t[i]
        assert step["th1dot_plus"] == res.steps.th1dot_plus[i]
        assert step["normal_force_min"] == res.steps.normal_force_min[i]


def test_simulate_json_period_and_options(capsys):
    assert main(["simulate", "--t-end", "30", "--json", "--impact-mass", "post",
                 "--impact-velocity", "rigid"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert isinstance(d["period"], int)
    assert d["params"]["impact_mass"] == "post" and d["params"]["impact_velocity"] == "rigid"


def test_failure_is_a_status_not_an_error(capsys):
    assert main(["simulate", "--slope", "0.02", "--initial-rate", "0.8", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "fell_back" and d["period"] is None


@pytest.mark.parametrize("argv", [["--help"], ["simulate", "--help"]])
def test_help(argv, capsys):
    assert main(argv) == 0
    assert "Usage" in capsys.readouterr().out
