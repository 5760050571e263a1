"""Shared fixtures: the expensive 30 s reference runs are computed once per session."""

import numpy as np
import pytest

import rimless

np.seterr(divide="raise", over="raise", invalid="raise")  # an overflow or 0/0 is a bug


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
