"""The simplest walking model (Garcia et al. 1998) as a plug-in model: ``SPEC``.

The physics (derivation, heel-strike arming, impact map) is in ``kernels``. The Poincare
section is just after a heel strike, where phi = 2 theta and phidot = (1 - cos 2 theta)
thetadot, so (theta, thetadot) are its free coordinates.
"""

from __future__ import annotations

import math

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
from rimless.models.simplest.params import SimplestParams

__all__ = ["FELL_BACK", "FELL_FORWARD", "SPEC", "THETA_START", "SimplestParams", "gait_start",
           "geometry", "initial_state", "retilt", "state_from_section"]

# The stance angle of the default start [rad]: Garcia et al.'s step size on shallow slopes
# (theta* = 0.2003 at gamma = 0.009), inside the basin of the long-period gait there.
THETA_START = 0.2


def state_from_section(p: SimplestParams, s: np.ndarray) -> np.ndarray:
    """The post-heel-strike state (theta, 2 theta, thetadot, (1 - cos 2 theta) thetadot)
    of the section point s = (theta [rad], thetadot [1/sqrt(l/g)])."""
    th, thd = float(s[0]), float(s[1])
    return np.array([th, 2.0 * th, thd, (1.0 - math.cos(2.0 * th)) * thd])


def retilt(p: SimplestParams, s: np.ndarray, old: np.ndarray, new: np.ndarray) -> np.ndarray:
    """Post-heel-strike states relative to the segment of slope ``new``
    (``TerrainSpec.retilt``) of the section points s, each relative to the slope ``old``.

    The legs' angles about the vertical (theta - gamma for the stance leg, and phi between
    the legs) and every rate are kept (point feet: changing the ground ahead changes
    nothing now), so theta = theta+ + new - old, phi = 2 theta+ (the strike happened on
    the old segment) and the rates of ``state_from_section`` (math.cos as there, so that
    old == new gives its states bit for bit).
    """
    s = np.asarray(s, dtype=float).reshape(-1, 2)
    th, thd = s[:, 0], s[:, 1]
    d = np.asarray(new, dtype=float) - np.asarray(old, dtype=float)
    phd = np.array([1.0 - math.cos(2.0 * x) for x in th]) * thd
    return np.column_stack((th + d, 2.0 * th, thd, phd))


def initial_state(p: SimplestParams, initial_rate: float) -> np.ndarray:
    """A start just after a heel strike at theta = ``THETA_START`` walking forward at
    ``initial_rate`` = -thetadot [1/sqrt(l/g)] (forward is decreasing theta)."""
    return state_from_section(p, np.array([THETA_START, -float(initial_rate)]))


# The model's own failures (its FAIL events name them).
FELL_BACK = ModelStatus("fell_back", "the walker fell back (the hip reached the ground behind "
                                     "the stance foot)")
FELL_FORWARD = ModelStatus("fell_forward", "the walker fell forward (the hip reached the "
                                           "ground before a heel strike)")

# The period-1 gait (theta*, thetadot*) as series in c = gamma^(1/3), c, c^3, c^5, c^7
# (Garcia et al.'s scaling, theta* ~ gamma^(1/3)): least squares over the fixed points found
# by Newton (to 1e-12) at 60 slopes from gamma = 0.0002 to 0.0195, within 2.2e-8 of them.
_GAIT_THETA = (0.97095579, -0.18650296, 0.06095966, -0.07497598)
_GAIT_THETADOT = (-1.0148461, 1.2578929, -0.15078287, 0.10109262)


def gait_start(p: SimplestParams) -> np.ndarray:
    """The section point (theta, thetadot) of the period-1 gait at the slope gamma, within
    ~1e-7 of it for gamma in (0, 0.0195] (``_GAIT_THETA``): the analyses' start. Past the
    period doublings (gamma > 0.0151) that orbit is unstable and its neighbourhood is
    where the chaotic walking stays, a basin too thin for the fixed start of
    ``initial_state``. At gamma <= 0 (no passive gait) the start of ``initial_state``."""
    if not p.gamma > 0:
        return np.array([THETA_START, -SPEC.initial_rate])
    c = p.gamma ** (1.0 / 3.0)
    powers = [c ** (2 * k + 1) for k in range(len(_GAIT_THETA))]
    return np.array([sum(a * x for a, x in zip(_GAIT_THETA, powers)),
                     sum(a * x for a, x in zip(_GAIT_THETADOT, powers))])


def geometry(p: SimplestParams, y: np.ndarray, walked: float) -> dict[str, np.ndarray]:
    """The drawing (``ModelSpec.geometry``): the stance foot at ``walked`` along the slope,
    the hip at (-sin theta, cos theta) from it, the swing foot at (sin(theta - phi),
    -cos(theta - phi)) from the hip (slope frame, x downhill; legs of length 1), turned
    onto the page (downhill to the right)."""
    th, ph = float(y[0]), float(y[1])
    cg, sg = math.cos(p.gamma), math.sin(p.gamma)
    x = np.array([walked - 3.0, walked + 3.0, walked, walked - math.sin(th),
                  walked - math.sin(th) + math.sin(th - ph)])
    z = np.array([0.0, 0.0, 0.0, math.cos(th), math.cos(th) - math.cos(th - ph)])
    page = np.column_stack((x * cg + z * sg, -x * sg + z * cg))
    return {"ground": page[0:2], "stance leg": page[2:4], "swing leg": page[3:5],
            "hip": page[3:4]}


SPEC = ModelSpec(
    name="simplest",
    params_type=SimplestParams,
    kernels="rimless.models.simplest.kernels",
    state_names=("theta", "phi", "thetadot", "phidot"),
    state_units={"theta": "rad", "phi": "rad", "thetadot": "1/sqrt(l/g)",
                 "phidot": "1/sqrt(l/g)"},
    section_names=("theta", "thetadot"),
    modes=("early", "late"),
    events=(
        # the heel strike, armed in the late mode only (kernels: the mid-stance root)
        EventSpec("heel_strike", EventKind.STEP, -1),
        # theta = 0 crossed downward: arms the heel strike; a step must start with theta > 0
        EventSpec("passed_normal", EventKind.RESTART, -1, start_check=True),
        EventSpec("fell_back", EventKind.FAIL, -1, status="fell_back",
                  reason="the walker fell back: the hip reached the ground behind the stance "
                         "foot (theta = pi/2)"),
        EventSpec("fell_forward", EventKind.FAIL, -1, status="fell_forward",
                  reason="the walker fell forward: the hip reached the ground before a heel "
                         "strike (theta = -pi/2)")),
    statuses=(FELL_BACK, FELL_FORWARD),
    records=(
        RecordSpec("energy", "M g l", "stance energy thetadot^2/2 + cos(theta - gamma) at the "
                                      "strike"),
        RecordSpec("impact_loss", "M g l", "kinetic energy lost at the heel strike"),
        RecordSpec("energy_drift", "M g l", "largest |E - E0| over the step's accepted points "
                                            "(the integrator's error)")),
    checks=(CheckSpec("the stance energy changed by more than {tol:g} E_ref", "energy"),),
    parameters=("gamma",),
    # the step's start energy, its scale and the largest |E - E0| seen [M g l]
    accumulators=("e0", "eref", "drift"),
    initial_state=initial_state,
    # a start near the long-period gait (Garcia's thetadot* = -0.1998 at gamma = 0.009)
    initial_rate=0.2,
    state_from_section=state_from_section,
    batch_summaries=(("energy_drift_max", "energy_drift", "max", "all"),),
    batch_last=("impact_loss",),
    sources=(),  # the kernels file is hashed always; it reads no other file
    # a step is ~3.9 time units (3.3-4.1 in the chaotic band): runs of ~75 steps, 25 transient
    # no step cap: the flow is smooth on its own time scale (issue 27: the step map was 35x
    # slower under the 1 ms cap inherited from the compliant wheel)
    max_step=None,
    time_unit="sqrt(l/g)", length_unit="l", t_end=300.0, transient=100.0, max_extension=300.0,
    animation=20.0, start_section=gait_start, geometry=geometry,
    terrain=TerrainSpec("gamma", retilt, "the legs' angles about the vertical and the rates "
                        "are kept (point feet: exact)"),
)
