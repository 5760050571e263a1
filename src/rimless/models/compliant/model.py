"""The rimless wheel with compliant feet (the paper's model, as ``docs/model.md`` fixes it):
its ModelSpec for the engines, and its initial states.

State y = [x, z, th1, th2, xd, zd, th1d, th2d] in the slope frame (x downhill, z up); the
physics is in ``kernels.py``; ``oracle.py`` is the numpy test oracle.
"""

from __future__ import annotations

import math

import numpy as np

from rimless.hybrid.spec import EventSpec, ModelSpec
from rimless.models.compliant import _generated as gen
from rimless.models.compliant.params import Params

__all__ = ["SPEC", "CHECKS", "initial_state", "state_from_section"]

_HALF_PI = 0.5 * math.pi


def initial_state(p: Params, th1dot: float = 5.0) -> np.ndarray:
    """The paper's start: exact double support with both feet at rd, th1dot = th2dot.

    Both lowest points on the ground means f(th1) = f(th1 + alpha) for
    f(th) = l cos th + rd sin(th - th_d) = A cos(th - delta), so th1 = delta - alpha/2 with
    delta = atan2(rd cos th_d, l - rd sin th_d). (xd, zd) follow from J qd = 0.
    """
    delta = math.atan2(p.rd * math.cos(p.th_d), p.l - p.rd * math.sin(p.th_d))
    th1 = delta - 0.5 * p.alpha
    th2 = th1 - _HALF_PI - p.th_d
    z = p.l * math.cos(th1) + p.rd * math.sin(th1 - p.th_d) + p.rd
    q = np.array([0.0, z, th1, th2])
    J = np.zeros((2, 4))
    gen.contact_jacobian(q, p.rd, p.b, p.vector()[:8], J)
    xd, zd = -(J[:, 2:] @ np.array([th1dot, th1dot]))
    return np.array([0.0, z, th1, th2, xd, zd, th1dot, th1dot])


def state_from_section(p: Params, s: np.ndarray) -> np.ndarray:
    """Post-impact state from the section (th1+, th1dot+, th2dot+): the new foot at rd on
    the ground (th2 = th1 - pi/2 - th_d) and (xd, zd) from J qd = 0; x = 0 (cyclic)."""
    th1, w1, w2 = float(s[0]), float(s[1]), float(s[2])
    th2 = th1 - _HALF_PI - p.th_d
    z = p.l * math.cos(th1) + p.rd * math.sin(th1 - p.th_d) + p.rd
    J = np.zeros((2, 4))
    gen.contact_jacobian([0.0, z, th1, th2], p.rd, p.b, p.vector()[:8], J)
    xd = -(J[0, 2] * w1 + J[0, 3] * w2)
    zd = -(J[1, 2] * w1 + J[1, 3] * w2)
    return np.array([0.0, z, th1, th2, xd, zd, w1, w2])


def tangent_limit(p: Params) -> str | None:
    """The parameter sets whose step map the tangent model cannot differentiate: with
    trailing = "contact" the trailing foot's touchdown event reads its anchor in work
    (set from the state by step_begin and the release map), a dependence on the state that
    the tangent model does not see (docs/adding-a-model.md, rule 5)."""
    if p.trailing == "contact":
        return ("trailing='contact': the trailing foot's touchdown event reads an anchor "
                "that step_begin and the release set from the state, which the variational "
                "equations do not differentiate")
    return None


# What each tolerance check of a step measures (the index is step_check's result).
CHECKS = ("the contact gap exceeded {tol:g} l",
          "the contact velocity exceeded {tol:g} (l |th1dot| + sqrt(g l))",
          "the stance energy grew by more than {tol:g} E_ref")


SPEC = ModelSpec(
    name="compliant",
    params_type=Params,
    kernels="rimless.models.compliant.kernels",
    state_names=("x", "z", "th1", "th2", "xd", "zd", "th1d", "th2d"),
    section=(2, 6, 7),
    section_names=("th1", "th1dot", "th2dot"),
    modes=("stance", "flight", "slide", "double"),
    events=(
        EventSpec("heel_strike"),
        EventSpec("fell_back", "th1dot reached 0: the wheel rolls back"),
        EventSpec("scuff", "another foot touched the ground before the next foot"),
        EventSpec("th1_zero"),
        EventSpec("ankle_rate"),
        EventSpec("pe_rate"),
        EventSpec("lift_off", "the normal ground force became negative (unilateral contact)"),
        EventSpec("kink_0"),
        EventSpec("kink_pi"),
        EventSpec("lift_off_flight"),
        EventSpec("impact_pulls", "an impact's normal impulse would pull on the ground (a "
                  "plastic no-slip impact needs an adhesive ground here)"),
        EventSpec("touchdown"),
        EventSpec("slip"),
        EventSpec("stick"),
        EventSpec("singular", "the flight or sliding dynamics became singular (the mass "
                  "matrix M(q) near singular: the ankle's accelerations diverge)"),
        EventSpec("painleve", "a sliding contact's normal force is not determined by the "
                  "motion (the Painleve paradox: J_n M^-1 (J_n - mu s J_t)^T <= 0, friction "
                  "mu too large for this configuration)"),
        EventSpec("settle"),
        EventSpec("trailing_release"),
        EventSpec("trailing_touchdown"),
    ),
    records=("r_min", "r_max", "th_min", "th_max", "off_linear", "normal_force_min",
             "friction_ratio_max", "t1", "t2", "t2_boundary", "t_pe_peak", "impact_loss",
             "kinks", "kink_loss", "constraint_gap_max", "constraint_velocity_max",
             "stance_energy_change", "flight_time", "touchdowns", "heel_strike_in_flight",
             "slip_distance", "friction_work", "touchdown_loss", "damping_loss",
             "slip_velocity_plus", "trailing_contact_time", "trailing_penetration",
             "trailing_touchdowns"),
    bool_records=("off_linear", "t2_boundary", "heel_strike_in_flight"),
    checks=CHECKS,
    check_tols=("constraint", "constraint", "energy"),
    initial_state=initial_state,
    state_from_section=state_from_section,
    batch_summaries=(("normal_force_min", "normal_force_min", "min", "last"),
                     ("friction_ratio_max", "friction_ratio_max", "max", "last"),
                     ("constraint_gap_max", "constraint_gap_max", "max", "all"),
                     ("constraint_velocity_max", "constraint_velocity_max", "max", "all"),
                     ("off_linear", "off_linear", "max", "all"),
                     # the contact modes (contact = "flight"), over the last steps
                     ("flight_time_max", "flight_time", "max", "last"),
                     ("touchdowns_max", "touchdowns", "max", "last"),
                     ("bounding", "heel_strike_in_flight", "max", "last"),
                     ("slip_distance_max", "slip_distance", "max", "last")),
    batch_last=(("t1_minus_t2", "t1", "t2"), ("tpe_minus_t2", "t_pe_peak", "t2"),
                "t2_boundary", "flight_time", "touchdowns", "heel_strike_in_flight",
                "slip_distance"),
    sources=("_generated.py", "trailing.py"),
    tangent_limit=tangent_limit,
)
