"""The classic rigid rimless wheel with point feet, as a plug-in model (``SPEC``).

Closed-form stride map on the section thd+ (energy over the stance from th = -alpha/2 to
alpha/2, then the impact ratio): w_{k+1} = eta sqrt(w_k^2 + K), with eta and K of
``RigidParams``; fixed point w* = sqrt(eta^2 K / (1 - eta^2)), multiplier eta^2.
"""

from __future__ import annotations

import numpy as np

from rimless.hybrid.spec import EventSpec, ModelSpec
from rimless.models.rigid.params import RigidParams

__all__ = ["SPEC", "RigidParams", "state_from_section", "initial_state"]


def state_from_section(p: RigidParams, s: np.ndarray) -> np.ndarray:
    """Post-impact state from the section (thd+): the stance leg at th = -alpha/2, xc = 0."""
    return np.array([0.0, -p.alpha / 2, float(s[0])])


def initial_state(p: RigidParams, initial_rate: float) -> np.ndarray:
    """A post-impact start with thd+ = ``initial_rate`` [rad/s]."""
    return state_from_section(p, np.array([initial_rate]))


SPEC = ModelSpec(
    name="rigid",
    params_type=RigidParams,
    kernels="rimless.models.rigid.kernels",
    state_names=("xc", "th", "thd"),
    section=(2,),
    section_names=("thd",),
    modes=("stance",),
    events=(EventSpec("heel_strike"),
            EventSpec("fell_back", "thd reached 0: the wheel rolls back")),
    records=(),
    bool_records=(),
    checks=(),
    initial_state=initial_state,
    state_from_section=state_from_section,
    sources=("kernels.py",),
)
