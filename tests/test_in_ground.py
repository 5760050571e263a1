"""No designed foot inside the ground in a run reported ok (issue 25, item 1).

With more legs the snapped trailing foot (``trailing="snap"``, the paper's) is still inside
the ground at the next heel strike; it then is leg th1 - (N - 2) alpha, and the scuff event,
a crossing from above, never sees it: before the fix ``simulate(Params(legs=24), 5)`` walked
``ok`` with a foot 5.7 mm under the ground (40 legs: 12.0 mm). The oracle here is the plain
``foot_height`` of every leg j = 2 .. N-2 (no two-leg shortcut, no trig cache), evaluated on
the dense samples of the run and at every step start.
"""

import math

import numpy as np
import pytest

import rimless
from rimless import Params
from rimless.models.compliant.kernels import foot_height


def _lowest_other_foot(p: Params, y: np.ndarray) -> float:
    """The lowest designed foot of the legs th1 - j alpha, j = 2 .. N-2 [m]."""
    return min(foot_height(y[1], y[2] - j * p.alpha, p.l, p.rd, p.th_d)
               for j in range(2, p.legs - 1))


@pytest.mark.parametrize("engine", ["fast", "scipy"])
@pytest.mark.parametrize("legs", [24, 40])
def test_a_foot_left_in_the_ground_ends_the_run(legs, engine):
    """The old trailing foot, still in the ground when it becomes leg N-2, ends the run
    scuffing at that step's start; no step of the run started with a foot inside."""
    p = Params(legs=legs)
    r = rimless.simulate(p, 5.0, engine=engine)
    assert r.status == "scuffing", r.reason
    assert "inside the ground at the step's start" in r.reason
    starts = r.steps.y_plus
    # every completed step started with the other feet above the ground; the failing start
    # (the last y+) has one inside
    assert all(_lowest_other_foot(p, y) >= 0.0 for y in starts[:-1])
    assert _lowest_other_foot(p, starts[-1]) < 0.0
    assert r.t_final == pytest.approx(r.steps.t[-1], abs=1e-12)


@pytest.mark.parametrize("legs", [8, 12, 16, 24, 40])
def test_no_designed_foot_inside_the_ground_while_ok(legs):
    """At every dense sample (1 ms) of a run, whatever its status, the designed feet of the
    legs j = 2 .. N-2 are not inside the ground before the run's end (a failed run's last
    state is where it found the foot). The tolerance is the located event's: the scuff is
    located to 4 eps in time, at |dh/dt| < 10 m/s that is below 1e-14 m; 1e-12 m leaves
    that out."""
    p = Params(legs=legs)
    r = rimless.simulate(p, 5.0, dense=1e-3)
    tr = r.trajectory
    before = tr.t < r.t_final if r.status != "ok" else np.ones(len(tr.t), dtype=bool)
    heights = [_lowest_other_foot(p, y) for y in tr.y[before]]
    assert math.isfinite(min(heights))
    assert min(heights) >= -1e-12, (r.status, min(heights))
