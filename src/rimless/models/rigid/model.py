"""The classic rigid rimless wheel with point feet, as a plug-in model (``SPEC``).

Closed-form stride map on the section thdot+ (energy over the stance from th = -alpha/2 to
alpha/2, then the impact ratio): w_{k+1} = eta sqrt(w_k^2 + K), with eta and K of
``RigidParams``; fixed point w* = sqrt(eta^2 K / (1 - eta^2)), multiplier eta^2.
"""

from __future__ import annotations

import numpy as np

from rimless.hybrid.spec import EventKind, EventSpec, ModelSpec, TerrainSpec
from rimless.hybrid.status import ModelStatus
from rimless.models.rigid.params import RigidParams

__all__ = ["FELL_BACK", "SPEC", "RigidParams", "geometry", "state_from_section",
           "initial_state", "retilt"]


def state_from_section(p: RigidParams, s: np.ndarray) -> np.ndarray:
    """Post-impact state from the section (thdot+): the stance leg at th = -alpha/2, xc = 0."""
    return np.array([0.0, -p.alpha / 2, float(s[0])])


def retilt(p: RigidParams, s: np.ndarray, old: np.ndarray, new: np.ndarray) -> np.ndarray:
    """Post-impact states relative to the segment of slope ``new`` (``TerrainSpec.retilt``).

    The stance leg's angle about the vertical, th + slope, is kept (a point foot is a
    pivot: changing the ground ahead changes nothing now), so th = -alpha/2 + old - new;
    thdot is a rate, the same in both frames. The step on the new segment then runs from
    th + new = old - alpha/2 to the heel strike at new + alpha/2 (about the vertical).
    """
    s = np.asarray(s, dtype=float).reshape(-1, 1)
    y = np.zeros((len(s), 3))
    y[:, 1] = -p.alpha / 2 + (np.asarray(old, dtype=float) - np.asarray(new, dtype=float))
    y[:, 2] = s[:, 0]
    return y


def initial_state(p: RigidParams, initial_rate: float) -> np.ndarray:
    """A post-impact start with thdot+ = ``initial_rate`` [rad/s]."""
    return state_from_section(p, np.array([initial_rate]))


def geometry(p: RigidParams, y: np.ndarray, walked: float) -> dict[str, np.ndarray]:
    """The drawing (``ModelSpec.geometry``).

    The hub at (xc + l sin th, l cos th) and the feet at hub - l (sin a, cos a), a = th - j
    alpha (slope frame, x downhill; the state's contact point xc is the walked distance),
    turned onto the page (downhill right).
    """
    xc, th = float(y[0]), float(y[1])
    a = th - p.alpha * np.arange(p.legs)
    hub = np.array([xc + p.l * np.sin(th), p.l * np.cos(th)])
    x = np.r_[xc - 6 * p.l, xc + 6 * p.l, hub[0], hub[0] - p.l * np.sin(a)]
    z = np.r_[0.0, 0.0, hub[1], hub[1] - p.l * np.cos(a)]
    c, s = np.cos(p.slope), np.sin(p.slope)
    page = np.column_stack((x * c + z * s, -x * s + z * c))
    out = {"ground": page[0:2], "hub": page[2:3]}
    out.update({f"leg {j}": page[[2, 3 + j]] for j in range(p.legs)})
    return out


FELL_BACK = ModelStatus("fell_back", "the wheel rolled back (thdot reached 0)")

SPEC = ModelSpec(
    name="rigid",
    params_type=RigidParams,
    kernels="rimless.models.rigid.kernels",
    state_names=("xc", "th", "thdot"),
    state_units={"xc": "m", "th": "rad", "thdot": "rad/s"},
    section_names=("thdot",),
    modes=("stance",),
    events=(EventSpec("heel_strike", EventKind.STEP, -1, start_check=True),
            EventSpec("fell_back", EventKind.FAIL, -1, status="fell_back",
                      reason="thdot reached 0: the wheel rolls back")),
    statuses=(FELL_BACK,),
    records=(),
    # m g l / I_c [1/s^2], slope [rad], l [m], alpha [rad], the impact ratio eta [-] and the
    # leg chord 2 l sin(alpha/2) [m] (RigidParams.vector)
    parameters=("w2", "slope", "l", "alpha", "eta", "chord"),
    checks=(),
    initial_state=initial_state,
    state_from_section=state_from_section,
    sources=("kernels.py",),
    # seconds, as the compliant wheel: the 1 ms cap keeps the default RK45 at 1e-6 within
    # 1e-6 of the closed forms (uncapped, 5e-6); the race and the step map may lift it
    max_step=1e-3,
    geometry=geometry,
    terrain=TerrainSpec("slope", retilt, "the stance leg's angle about the vertical and "
                        "the rate are kept (a pivoting point foot: exact)"),
)
