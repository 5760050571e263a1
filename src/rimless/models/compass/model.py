"""The compass-gait walker (Goswami, Thuilot and Espiau 1996) as a plug-in model: ``SPEC``.

The physics (derivation, heel-strike arming, impact map) is in ``kernels``. The Poincare
section is just after a heel strike, where phi = 2 theta: the impact map fixes the
configuration by theta- alone (theta+ = -theta-, phi+ = -2 theta-), but both rates after it
depend on both rates before it (the swing leg has mass), so (theta, thetadot, phidot) are
its free coordinates, one more than the simplest walker's.
"""

from __future__ import annotations

import numpy as np

from rimless.hybrid.spec import (
    CheckSpec,
    EventKind,
    EventSpec,
    ModelSpec,
    RecordSpec,
    TerrainSpec,
)
from rimless.hybrid.status import ModelStatus
from rimless.models.compass.params import CompassParams

__all__ = ["FELL_BACK", "FELL_FORWARD", "SPEC", "THETA_START", "PHIDOT_RATIO", "CompassParams",
           "initial_state", "retilt", "state_from_section"]

# The default start, from the period-1 gait at the default parameters (find_orbit:
# theta* = 0.27103 rad, thetadot* = -1.09238 rad/s, phidot* = -0.71501 rad/s): its stance
# angle and its ratio phidot / thetadot, rounded. With initial_rate = 1.09 the default run
# starts within 1e-3 of the gait and settles on it.
THETA_START = 0.271
PHIDOT_RATIO = 0.6545


def state_from_section(p: CompassParams, s: np.ndarray) -> np.ndarray:
    """The post-heel-strike state (theta, 2 theta, thetadot, phidot) of the section point
    s = (theta [rad], thetadot [rad/s], phidot [rad/s])."""
    th, thd, phd = float(s[0]), float(s[1]), float(s[2])
    return np.array([th, 2.0 * th, thd, phd])


def retilt(p: CompassParams, s: np.ndarray, old: np.ndarray, new: np.ndarray) -> np.ndarray:
    """Post-heel-strike states relative to the segment of slope ``new``
    (``TerrainSpec.retilt``) of the section points s, each relative to the slope ``old``.

    The legs' angles about the vertical (theta - gamma for the stance leg, and phi between
    the legs) and every rate are kept (point feet: changing the ground ahead changes
    nothing now), so theta = theta+ + new - old, phi = 2 theta+ (the strike happened on
    the old segment) and the rates of ``state_from_section``.
    """
    s = np.asarray(s, dtype=float).reshape(-1, 3)
    th, thd = s[:, 0], s[:, 1]
    d = np.asarray(new, dtype=float) - np.asarray(old, dtype=float)
    return np.column_stack((th + d, 2.0 * th, thd, s[:, 2]))


def initial_state(p: CompassParams, initial_rate: float) -> np.ndarray:
    """A start just after a heel strike at theta = ``THETA_START`` walking forward at
    ``initial_rate`` = -thetadot [rad/s] (forward is decreasing theta), the swing leg at
    phidot = ``PHIDOT_RATIO`` thetadot (the default gait's ratio)."""
    thd = -float(initial_rate)
    return state_from_section(p, np.array([THETA_START, thd, PHIDOT_RATIO * thd]))


# The walker's own failures (its FAIL events name them): falling forward is not falling back.
FELL_BACK = ModelStatus("fell_back", "the walker fell back (the hip reached the ground behind "
                                     "the stance foot)")
FELL_FORWARD = ModelStatus("fell_forward", "the walker fell forward (the hip reached the "
                                           "ground before a heel strike)")

SPEC = ModelSpec(
    name="compass",
    params_type=CompassParams,
    kernels="rimless.models.compass.kernels",
    state_names=("theta", "phi", "thetadot", "phidot"),
    state_units={"theta": "rad", "phi": "rad", "thetadot": "rad/s", "phidot": "rad/s"},
    section_names=("theta", "thetadot", "phidot"),
    modes=("early", "late"),
    events=(
        # the heel strike, armed in the late mode only (the mid-stance root is not one)
        EventSpec("heel_strike", EventKind.STEP, -1),
        # theta = 0 crossed downward: arms the heel strike; a step must start with theta > 0
        EventSpec("passed_normal", EventKind.RESTART, -1, start_check=True),
        EventSpec("fell_back", EventKind.FAIL, -1, status="fell_back",
                  reason="the walker fell back: the hip reached the ground behind the stance "
                         "foot (theta = pi/2)"),
        EventSpec("fell_forward", EventKind.FAIL, -1, status="fell_forward",
                  reason="the walker fell forward: the hip reached the ground before a heel "
                         "strike (theta = -pi/2)"),
        # theta rising back through 0 (the massive swing leg pulled the stance leg back):
        # disarms the heel strike again
        EventSpec("back_past_normal", EventKind.RESTART, 1)),
    statuses=(FELL_BACK, FELL_FORWARD),
    records=(
        RecordSpec("energy", "J", "swing-phase energy at the strike"),
        RecordSpec("impact_loss", "J", "kinetic energy lost at the heel strike"),
        RecordSpec("energy_drift", "J", "largest |E - E0| over the step's accepted points "
                                        "(the integrator's error)")),
    checks=(CheckSpec("the swing-phase energy changed by more than {tol:g} E_ref", "energy"),),
    # the runtime vector (CompassParams.vector): the slope, g, the geometry and masses, and
    # the combinations the flow and the impact map use
    parameters=("gamma", "g", "a", "b", "l", "m", "mlb", "ml2", "mb2", "mab", "i11", "d0", "gk",
                "gmb", "himp", "weight"),
    accumulators=("e0", "eref", "drift"),
    initial_state=initial_state,
    # a start near the period-1 gait at the defaults (-thetadot* = 1.0924 rad/s)
    initial_rate=1.09,
    state_from_section=state_from_section,
    batch_summaries=(("energy_drift_max", "energy_drift", "max", "all"),),
    batch_last=("impact_loss",),
    sources=(),  # the kernels file is hashed always; it reads no other file
    terrain=TerrainSpec("gamma", retilt, "the legs' angles about the vertical and the rates "
                        "are kept (point feet: exact)"),
    # seconds, as the compliant wheel: the cap its default results were made with
    max_step=1e-3,
)
