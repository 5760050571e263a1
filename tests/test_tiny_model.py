"""The engine knows no model: a bouncing ball defined in this file (its params, kernels and
ModelSpec) runs on the compiled engine, alone and in a batch, and matches its closed form.

The ball (height z, velocity v) falls under gravity g from rest at h0; at the floor z = 0
(STEP, downwards) v+ = -e v-. The apex (v = 0 downwards) is a MARKER recorded per step.
Without the floor the ball falls to z = -1 m, a FAIL event. Closed form: impact k at
t_k = t_0 + (2 v_0 / g) (e + ... + e^k), t_0 = sqrt(2 h0 / g), v_0 = sqrt(2 g h0), with
speed v_0 e^k; apex of step k at h0 e^(2k). RK45 integrates a quadratic exactly and its
quartic interpolant reproduces it, so what remains is rounding: the roots are located to
4 eps relative (Brent), which over the ~10 impacts here stays below 1e-13 s; 1e-11 s
and 1e-11 m leave room for that and would catch any mistake in events, resets or records.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest
from toy_kernels import apex_begin as step_begin  # noqa: F401 (the engine reads M.<name>)
from toy_kernels import apex_marker as note_marker  # noqa: F401
from toy_kernels import make_work, note_point, on_root  # noqa: F401
from toy_kernels import no_check as step_check  # noqa: F401
from toy_kernels import no_length as step_length  # noqa: F401
from toy_kernels import same_mode as restart  # noqa: F401

import rimless
from rimless.hybrid.batch import simulate_batch
from rimless.hybrid.jit import kernel
from rimless.hybrid.params import ParamsBase, finite_real
from rimless.hybrid.spec import EventKind, EventSpec, ModelSpec
from rimless.hybrid.status import ModelStatus


@dataclass(frozen=True)
class BallParams(ParamsBase):
    """h0 [m]: drop height; e [-]: restitution; g [m/s^2]; floor: whether there is one."""

    h0: float = 1.0
    e: float = 0.8
    g: float = 9.81
    floor: bool = True

    MODEL: ClassVar[str] = "ball"

    def __post_init__(self) -> None:
        for name in ("h0", "e", "g"):
            finite_real(name, getattr(self, name))

    def vector(self) -> np.ndarray:
        return np.array([self.g, self.e, 1.0 if self.floor else 0.0])


# ---- the kernels (the engine contract) --------------------------------------------------
N_STATE, N_AUX, N_ACC = 2, 1, 2


@kernel
def flow(mode, y, p, work, F, row, aux):
    F[row, 0] = y[1]
    F[row, 1] = -p[0]
    aux[0] = 0.0
    return True


@kernel
def event(mode, i, y, aux, p, work):
    if i == 0:
        return y[0]
    if i == 1:
        return y[1]
    return y[0] + 1.0


@kernel
def event_enabled(mode, i, p):
    return i == 1 or (i == 0) == (p[2] != 0.0)


@kernel
def reset(mode, i, t, ym, p, work, acc, yp):
    yp[0] = 0.0
    yp[1] = -p[1] * ym[1]
    acc[1] = -ym[1]
    return mode


@kernel
def step_end(mode, t, ym, yp, p, work, acc, rec, row):
    rec[row, 0] = acc[0]
    rec[row, 1] = acc[1]


def _initial_state(p: BallParams, rate: float) -> np.ndarray:
    return np.array([p.h0, 0.0])


SANK = ModelStatus("sank", "the ball fell through where the floor would be")

SPEC = ModelSpec(
    name="ball", params_type=BallParams, kernels=__name__, state_names=("z", "v"),
    section=(1,), section_names=("v",), modes=("flight",),
    events=(EventSpec("floor", EventKind.STEP, -1), EventSpec("apex", EventKind.MARKER, -1),
            EventSpec("sank", EventKind.FAIL, -1, status="sank", reason="the ball sank")),
    statuses=(SANK,),
    records=("apex", "impact_speed"), checks=(), sources=("toy_kernels.py",),
    initial_state=_initial_state, state_from_section=lambda p, s: np.array([0.0, s[0]]),
    batch_summaries=(("apex_min", "apex", "min", "all"),
                     ("speed_max", "impact_speed", "max", "last")),
    batch_last=("apex",))


def _closed_form(p: BallParams, n: int):
    v0 = math.sqrt(2 * p.g * p.h0)
    k = np.arange(n)
    t = math.sqrt(2 * p.h0 / p.g) + 2 * v0 / p.g * np.array(
        [sum(p.e ** j for j in range(1, i + 1)) for i in k])
    return t, v0 * p.e ** k, p.h0 * p.e ** (2 * k)


def test_the_ball_bounces_as_its_closed_form():
    p = BallParams(e=0.9)  # impacts accumulate at 8.58 s: 11 of them before 6 s
    r = rimless.simulate(p, 6.0, model=SPEC, engine="fast")
    assert r.status is rimless.Status.OK and r.engine == "fast"
    n = r.steps.n
    assert n == 11
    t, speed, apex = _closed_form(p, n)
    np.testing.assert_allclose(r.steps.t, t, rtol=0, atol=1e-11)
    np.testing.assert_allclose(r.steps.impact_speed, speed, rtol=0, atol=1e-11)
    np.testing.assert_allclose(r.steps.apex, apex, rtol=0, atol=1e-11)
    np.testing.assert_allclose(r.steps.section[:, 0], p.e * speed, rtol=0, atol=1e-11)
    np.testing.assert_array_equal(r.steps.y_plus[:, 0], 0.0)
    np.testing.assert_allclose(r.steps.step_period[1:], np.diff(t), rtol=0, atol=1e-11)


def test_a_fail_event_ends_the_run_with_its_reason():
    p = BallParams(floor=False)
    r = rimless.simulate(p, 5.0, model=SPEC)
    t_fail = math.sqrt(2 * (p.h0 + 1.0) / p.g)
    assert r.status is SANK and r.status == "sank" and r.steps.n == 0
    assert r.t_final == pytest.approx(t_fail, abs=1e-12)
    assert r.reason == f"the ball sank at t = {t_fail:.6g} s"


def test_the_ball_in_a_batch():
    pts = [BallParams(e=0.9), BallParams(e=0.85, h0=0.5), BallParams(floor=False)]
    res = simulate_batch(pts, 3.0, n_last=3, model=SPEC)
    df = res.summary
    assert list(df.status) == ["ok", "ok", "sank"]
    for i, p in enumerate(pts[:2]):
        n = int(df.n_steps[i])
        _, speed, apex = _closed_form(p, n)
        assert df.apex_min[i] == pytest.approx(apex[-1], abs=1e-11)
        assert df.speed_max[i] == pytest.approx(speed[-3], abs=1e-11)
        np.testing.assert_allclose(res.field("apex")[i], apex[-3:],
                                   rtol=0, atol=1e-11)
        np.testing.assert_allclose(res.field("v_plus")[i],
                                   p.e * speed[-3:], rtol=0, atol=1e-11)
    assert math.isnan(df.apex_min[2])
