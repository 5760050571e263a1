"""``rimless warmup``: the engines a model's commands use, compiled (or loaded) ahead."""

import json
import subprocess
import sys

import pytest


@pytest.mark.parametrize("model", ["simplest", "compliant"])
def test_warmup_loads_what_the_commands_use(model, tmp_path):
    """After a warmup, the commands that use the walk, the batch and the step map (with its
    exact Jacobians where the model has them) compile nothing: no line on stderr. The
    session's warmup (tests/conftest.py) ran first, so this warmup itself loads: its
    summary, and no compile line."""
    run = [sys.executable, "-m", "rimless"]
    w = subprocess.run(run + ["warmup", "--model", model, "--json"], capture_output=True,
                       text=True, timeout=600, cwd=tmp_path)
    assert w.returncode == 0, w.stderr
    out = json.loads(w.stdout)
    assert out["model"] == model and set(out["cpu_seconds"]) == {"simulate", "batch",
                                                                 "step map"}
    assert "compiling" not in w.stderr, w.stderr
    for args in (["simulate", "--model", model, "--t-end", "2"],
                 ["orbit", "--model", model, "--json"]):
        r = subprocess.run(run + args, capture_output=True, text=True, timeout=600,
                           cwd=tmp_path)
        assert r.returncode in (0, 1), r.stderr  # (1: an orbit not found is a result too)
        assert "compiling" not in r.stderr, (args, r.stderr)


def test_warmup_help_names_the_engines():
    r = subprocess.run([sys.executable, "-m", "rimless", "warmup", "--help"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "--analysis / --no-analysis" in r.stdout
    assert "Compile (or load) the fast engines" in r.stdout
