"""Shared fixtures: the expensive 30 s reference runs are computed once per session."""

import numpy as np
import pytest

import rimless

np.seterr(divide="raise", over="raise", invalid="raise")  # an overflow or 0/0 is a bug

# Fixtures whose first use costs 30-100 s (30 s reference runs on the scipy engine, the whole
# quick paper run): a test that uses one is slow, so `pytest -m "not slow"` stays a quick
# loop; the full run (plain `pytest`) runs them all.
SLOW_FIXTURES = frozenset({"run_018", "run_013", "paper_dir"})


def pytest_collection_modifyitems(config, items):
    for item in items:
        if SLOW_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)


@pytest.fixture(scope="session")
def run_018():
    """Table I, slope 0.18, 30 s, paper solver settings, sampled every 1 ms (reference)."""
    return rimless.simulate(rimless.Params(slope=0.18), t_end=30.0, dense=1e-3,
                            engine="scipy")


@pytest.fixture(scope="session")
def run_013():
    """Table I, slope 0.13, 30 s, paper solver settings (reference path)."""
    return rimless.simulate(rimless.Params(slope=0.13), t_end=30.0, engine="scipy")


def step_samples(res, k):
    """Trajectory samples of step k (post-impact start .. pre-impact end)."""
    sel = res.trajectory.step == k
    return res.trajectory.t[sel], res.trajectory.y[sel]
