"""Budgets that close to what is stated (issue 25, item 9).

- The energy budget of a step with sliding friction, at the default solver: the residual
  ``E(y-) - E(start) + losses`` against the figure ``docs/model.md`` states.
- A continuation never reports a bifurcation between points that are not orbits: the
  corrector accepts a residual up to 100 tol (1 + max|u|), and a "fold" was reported
  between two such points (residuals 270 tol, the multiplier jumping from 1.09 to 5.06).
"""

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest
from toy_maps import ToyMap, ToyParams

import rimless
from rimless import Params, continue_orbit
from rimless.analysis import continuation

DOCS = Path(__file__).resolve().parents[1] / "docs" / "model.md"


def _residual_ratio(st, k):
    loss = (st["damping_loss"][k] + st["touchdown_loss"][k] + st["friction_work"][k]
            + st["kink_loss"][k])
    res = (st["stance_energy_change"][k] + st["damping_loss"][k] + st["touchdown_loss"][k]
           + st["friction_work"][k] + st["kink_loss"][k])
    return abs(res) / loss


@pytest.mark.parametrize("mu, stated", [(math.inf, 2e-4), (0.6, 9e-4), (0.3, 9e-4)])
def test_friction_budget_at_default_solver_is_what_the_docs_state(mu, stated):
    """Slope 0.18 with flight and friction, the default solver (rtol 1e-6, max_step 1e-3):
    measured 1.1e-4 (no slip), 7.8e-4 (mu 0.6), 3.3e-4 (mu 0.3) of the step's loss at
    worst over 24 steps. The docs said "about 1e-4" for all; they now give these figures
    (and the bound here is the docs' upper figure for each case)."""
    res = rimless.simulate(Params(slope=0.18, contact="flight", mu=mu), 5.0)
    st = res.steps
    assert res.status.value == "ok" and st.n > 20
    worst = max(_residual_ratio(st, k) for k in range(1, st.n))
    assert worst < stated
    text = " ".join(DOCS.read_text().split())
    assert re.search(r"`3e-4` to `9e-4` with sliding", text)
    assert "about `1e-4` of the step's loss without sliding" in text


@dataclasses.dataclass(frozen=True)
class _P(ToyParams):
    lam: float = 0.0


def test_no_bifurcation_across_points_that_are_not_orbits(monkeypatch):
    """x -> x + lam - x^2 has its fold at lam = 0. A corrector that returns points off
    the branch near the fold (their parameter moved by 1e-6: residual 1e-6, 1000 tol)
    must not give a fold between them: the branch stops there and says why."""
    orig = continuation._correct

    def sloppy(prob, *a, **k):
        u, its = orig(prob, *a, **k)
        if prob.value(u) < 0.05:
            u = u.copy()
            u[-1] += 1e-6 / prob.scale[-1]
        return u, its

    monkeypatch.setattr(continuation, "_correct", sloppy)
    toy = ToyMap(lambda s, lam: s + lam - s * s, 1, _P(0.25))
    br = continue_orbit(toy, "lam", 0.25, -0.5, guess=np.array([0.5]))
    assert not br.bifurcations
    assert br.status == "stopped" and "not orbits" in br.reason


def test_the_guard_leaves_a_true_fold_alone():
    toy = ToyMap(lambda s, lam: s + lam - s * s, 1, _P(0.25))
    br = continue_orbit(toy, "lam", 0.25, -0.5, guess=np.array([0.5]))
    folds = [b for b in br.bifurcations if b.type == "fold"]
    assert len(folds) == 1 and folds[0].value == pytest.approx(0.0, abs=1e-7)
