"""The rimless wheel with compliant feet (the paper's model, as ``docs/model.md`` fixes it):
its ModelSpec for the engines, and its initial states.

State y = [x, z, th1, th2, xdot, zdot, th1dot, th2dot] in the slope frame (x downhill,
z up); the physics is in ``kernels.py``; ``tests/compliant_oracle.py`` (outside the
package) is the numpy test oracle.
"""

from __future__ import annotations

import math

import numpy as np

from rimless.hybrid.options import SolverOptions
from rimless.hybrid.spec import (
    CheckSpec,
    EventKind,
    EventSpec,
    FeasibilitySpec,
    ModelSpec,
    RecordSpec,
    TerrainSpec,
)
from rimless.hybrid.status import ModelStatus
from rimless.models.compliant import _generated as gen
from rimless.models.compliant.drawing import geometry
from rimless.models.compliant.params import Params

__all__ = ["CHECKS", "FEASIBILITY", "FELL_BACK", "IMPACT_PULLS", "LIFT_OFF", "PAINLEVE", "SCUFFING",
           "SINGULAR", "SPEC", "initial_state", "retilt", "state_from_section"]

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


def retilt(p: Params, s: np.ndarray, old: np.ndarray, new: np.ndarray) -> np.ndarray:
    """Post-impact states relative to the segment of slope ``new`` (``TerrainSpec.retilt``)
    of the section points s = (th1+, th1dot+, th2dot+), each relative to the slope ``old``.

    The foot rolls, so its contact cannot stay where it was when the ground ahead tilts
    (docs/model.md, "Segment terrain"): the wheel's and the foot's angles about the
    vertical and their rates are kept (th1 = th1+ + old - new, th2 with it, the foot at
    rd), and the new stance foot re-seats on the new segment: the hub's height and
    velocity follow from contact and rolling on it (``state_from_section``), a shift of
    the hub by O(rd |new - old|).
    """
    s = np.asarray(s, dtype=float).reshape(-1, 3)
    d = np.asarray(old, dtype=float) - np.asarray(new, dtype=float)
    d = np.broadcast_to(d, (len(s),))
    return np.array([state_from_section(p, np.array([x[0] + di, x[1], x[2]]))
                     for x, di in zip(s, d, strict=True)]).reshape(len(s), 8)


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
CHECKS = (CheckSpec("the contact gap exceeded {tol:g} l"),
          CheckSpec("the contact velocity exceeded {tol:g} (l |th1dot| + sqrt(g l))"),
          CheckSpec("the stance energy grew by more than {tol:g} E_ref", "energy"))


# The physical feasibility of a gait (docs/model.md, "Feasibility"): each check reads one
# record over the gait's steps; the thresholds come from the physics and the stated
# parameters, none from the paper's outcome.
# How deep the snapped trailing foot may sit and still count as on the ground: the gap to
# which the engine holds the stance foot on the ground (SolverOptions' default
# constraint_tol, relative to l). The step start's state places the wheel only to that
# accuracy, so a shallower depth cannot be told from touching; the ground is rigid, so any
# deeper one is the foot inside it.
_CONTACT_GAP = SolverOptions().constraint_tol
# The stick-slip event is located to 4 eps in time (Brent), which leaves the sticking
# ratio within about 1e-12 of mu (measured: 3.6e-13 at mu = 1); 1e-9 of mu leaves that out.
_CONE_RTOL = 1e-9

FEASIBILITY = (
    FeasibilitySpec(
        "ground_pulls", "normal_force_min", "min", 0.0, "the ground pulls",
        "The normal ground force may not be negative: a ground only pushes. The paper's "
        "bilateral contact lets it pull (with contact='unilateral' a negative force ends the "
        "run lift_off, with 'flight' the foot lifts off). Threshold 0 N.",
        applies=lambda p: p.contact == "bilateral"),
    FeasibilitySpec(
        "trailing_in_ground", "trailing_penetration", "max",
        lambda p: _CONTACT_GAP * p.l, "the trailing foot is inside the ground",
        "The snapped trailing foot (trailing='snap', the paper's) takes its designed shape "
        "at once, below the ground surface. Threshold constraint_tol * l (1e-5 l, 2.5 um at "
        "Table I): the gap to which the stance foot itself is held on the ground, below "
        "which a depth is not resolved; the ground is rigid.",
        applies=lambda p: p.trailing == "snap"),
    FeasibilitySpec(
        "friction_exceeded", "friction_ratio_max", "max", lambda p: p.mu,
        "the friction demand exceeds mu",
        "The sticking foot's friction demand |lam_t / lam_n| may not exceed the stated "
        "Coulomb coefficient mu (a finite mu, contact='flight'; the model slides there, so "
        "this checks that it did). Threshold mu, within 1e-9 of it (the precision of the "
        "located stick-slip event).",
        applies=lambda p: math.isfinite(p.mu), rtol=_CONE_RTOL),
    FeasibilitySpec(
        "foot_range_low", "th_min", "min", 0.0,
        "the foot left its designed range (clamped at r1)",
        "The ankle angle stays on the linear piece of the radius law (Eq. 4, 0 < th <= pi), "
        "the range the compliance is designed for; at th <= 0 the foot is clamped at its "
        "largest radius r1, a stop the paper does not model (its kink map is this "
        "package's). Threshold 0 rad."),
    FeasibilitySpec(
        "foot_range_high", "th_max", "max", math.pi,
        "the foot left its designed range (clamped at r2)",
        "The ankle angle stays on the linear piece of the radius law (Eq. 4, 0 < th <= pi); "
        "beyond pi the foot is clamped at its smallest radius r2. Threshold pi rad."),
)


# The wheel's own failures (docs/model.md, Failures); its FAIL events name them.
FELL_BACK = ModelStatus("fell_back", "th1dot reached 0: the wheel rolls back")
SCUFFING = ModelStatus("scuffing", "another foot went into the ground before the next foot")
LIFT_OFF = ModelStatus("lift_off", "unilateral contact: the normal force went negative")
IMPACT_PULLS = ModelStatus("impact_pulls", "a touchdown or heel strike whose normal impulse "
                                           "would pull on the ground")
SINGULAR = ModelStatus("singular", "the flight's or the slide's equations of motion became "
                                   "near singular")
PAINLEVE = ModelStatus("painleve", "a sliding contact whose normal force the motion does not "
                                   "determine and that cannot lift off (Painleve)")

_FAIL, _STEP, _MARK, _RESTART = EventKind.FAIL, EventKind.STEP, EventKind.MARKER, \
    EventKind.RESTART

SPEC = ModelSpec(
    name="compliant",
    params_type=Params,
    kernels="rimless.models.compliant.kernels",
    state_names=("x", "z", "th1", "th2", "xdot", "zdot", "th1dot", "th2dot"),
    state_units={"x": "m", "z": "m", "th1": "rad", "th2": "rad", "xdot": "m/s", "zdot": "m/s",
                 "th1dot": "rad/s", "th2dot": "rad/s"},
    section_names=("th1", "th1dot", "th2dot"),
    modes=("stance", "flight", "slide", "double", "double_flight", "double_slide", "kink"),
    events=(
        EventSpec("heel_strike", _STEP, -1, start_check=True),
        EventSpec("fell_back", _FAIL, -1, status="fell_back",
                  reason="th1dot reached 0: the wheel rolls back"),
        EventSpec("scuff", _FAIL, -1, status="scuffing",
                  reason="another foot touched the ground before the next foot"),
        EventSpec("th1_zero", _MARK, 1),    # t1 (the hub over the foot's spoke)
        EventSpec("ankle_rate", _MARK, 0),  # an extremum of r (t2's candidates)
        EventSpec("pe_rate", _MARK, -1),    # the potential's peak (t_pe_peak)
        EventSpec("lift_off", _FAIL, -1, status="lift_off", needs_flow=True,
                  reason="the normal ground force became negative (unilateral contact)"),
        EventSpec("kink_0", _RESTART, 0),   # the ankle reaches a kink of the radius law
        EventSpec("kink_pi", _RESTART, 0),
        EventSpec("lift_off_flight", _RESTART, -1, needs_flow=True),
        EventSpec("impact_pulls", _FAIL, -1, status="impact_pulls",
                  reason="an impact's normal impulse would pull on the ground (a plastic "
                         "no-slip impact needs an adhesive ground here)"),
        EventSpec("touchdown", _RESTART, -1),
        EventSpec("slip", _RESTART, -1, needs_flow=True),
        EventSpec("stick", _RESTART, -1),
        EventSpec("singular", _FAIL, -1, status="singular",
                  reason="the flight or sliding dynamics became singular (the mass matrix "
                         "M(q) near singular: the ankle's accelerations diverge)"),
        EventSpec("painleve", _FAIL, -1, status="painleve",
                  reason="a sliding contact's normal force is not determined by the motion "
                         "(the Painleve paradox: J_n M^-1 (J_n - mu s J_t)^T <= 0, friction "
                         "mu too large for this configuration, and the free motion presses "
                         "the foot into the ground: only an impulsive tangential force, not "
                         "in this model, resolves it)"),
        EventSpec("settle", _RESTART, -1),
        EventSpec("trailing_release", _RESTART, -1),
        EventSpec("trailing_touchdown", _RESTART, -1),
        # a designed foot already inside the ground at a step's start, which the scuff's
        # crossing from above cannot see (kernels.step_begin arms it; docs/model.md,
        # "Scuffing")
        EventSpec("in_ground", _FAIL, -1, status="scuffing",
                  reason="a designed foot other than the stance, next and trailing ones was "
                         "inside the ground at the step's start (an old trailing foot that "
                         "the snap left in the ground)"),
        # the ankle held at a kink (mode kink) is let go into the piece below / above it
        EventSpec("kink_release_lo", _RESTART, -1),
        EventSpec("kink_release_hi", _RESTART, -1),
    ),
    statuses=(FELL_BACK, SCUFFING, LIFT_OFF, IMPACT_PULLS, SINGULAR, PAINLEVE),
    feasibility=FEASIBILITY,
    records=(
        RecordSpec("r_min", "m", "smallest foot radius of the step"),
        RecordSpec("r_max", "m", "largest foot radius of the step"),
        RecordSpec("th_min", "rad", "smallest ankle angle of the step"),
        RecordSpec("th_max", "rad", "largest ankle angle of the step"),
        RecordSpec("off_linear", "1", "the ankle left the linear piece of the radius law",
                   discrete=True, flag=True),
        RecordSpec("normal_force_min", "N", "smallest normal ground force of the step"),
        RecordSpec("friction_ratio_max", "1", "largest friction ratio |lam_t / lam_n|"),
        RecordSpec("t1", "s", "time th1 crossed 0 (the paper's t1)"),
        RecordSpec("t2", "s", "time of the largest foot radius of the step (the paper's t2)"),
        RecordSpec("t2_boundary", "1", "t2 is a step boundary (r monotone in the step)",
                   flag=True),
        RecordSpec("t_pe_peak", "s", "time of the gravity potential's maximum"),
        RecordSpec("impact_loss", "J", "kinetic energy lost at the heel strike"),
        RecordSpec("kinks", "1", "kinks of the radius law the ankle crossed", discrete=True),
        RecordSpec("kink_loss", "J", "kinetic energy lost at the kinks"),
        RecordSpec("constraint_gap_max", "m", "largest contact gap of the step"),
        RecordSpec("constraint_velocity_max", "m/s", "largest contact velocity of the step"),
        RecordSpec("stance_energy_change", "J", "E(y-) - E(step start) over the continuous "
                                                "part of the step"),
        RecordSpec("flight_time", "s", "time the stance foot spent in the air"),
        RecordSpec("touchdowns", "1", "touchdowns of the stance foot, not counting the heel "
                                      "strike", discrete=True),
        RecordSpec("heel_strike_in_flight", "1", "the heel strike happened in flight (a "
                                                 "bounding step)", discrete=True, flag=True),
        RecordSpec("slip_distance", "m", "int |v_slip| dt over the slides"),
        RecordSpec("friction_work", "J", "energy dissipated by sliding friction"),
        RecordSpec("touchdown_loss", "J", "kinetic loss of the touchdown impacts"),
        RecordSpec("damping_loss", "J", "the stance ankle's damper, int c |b| thdot^2 dt"),
        RecordSpec("slip_velocity_plus", "m/s", "the stance foot's slip velocity right after "
                                                "the heel strike"),
        RecordSpec("trailing_contact_time", "s", "time the trailing foot spent on the ground"),
        RecordSpec("trailing_penetration", "m", "depth of the designed trailing foot below "
                                                "the ground at the step start"),
        RecordSpec("trailing_touchdowns", "1", "touchdowns of the released trailing foot"),
        RecordSpec("kink_hold_time", "s", "time the ankle was held at a kink of the radius "
                                          "law (mode kink)"),
    ),
    checks=CHECKS,
    # the runtime vector (Params.vector): the generated terms' parameters, then the radius
    # law, the compliance, the geometry, the options as 0/1 flags, and cached cos/sin of
    # alpha (ca, sa), alpha + th_d (cad, sad) and th_d (ctd, std)
    parameters=gen.PARAM_NAMES + (
        "r1", "r2", "rd", "k", "c", "alpha", "b", "thd", "legs", "locked", "post", "rigid",
        "unilateral", "kinks", "baumgarte", "beta", "ca", "sa", "flight", "mu", "trailing",
        "cad", "sad", "ctd", "std"),
    accumulators=(
        # the step's extremes of r and th, min normal force, max friction ratio, largest
        # |gap| [m] and |J qd| [m/s], the latter relative to its scale (step_check; the
        # gap's relative maximum is A_GAP / l); the step's start energy and its scale; kinks
        # and their loss; t1; the candidates for t2 (largest r, where, which candidate: 0
        # start, 1 interior extremum, 2 impact) and t_pe_peak; the impact loss
        "rmin", "rmax", "thmin", "thmax", "nmin", "fric", "gap", "vel", "velr", "e_start",
        "e_ref", "nkink", "kloss", "t1", "best_r", "best_r_t", "best_r_idx", "best_v",
        "best_v_t", "loss",
        # the contact modes: the last lift-off time, flight time, touchdowns, heel strike
        # in flight, slip distance, friction work, touchdown loss, damping loss, and the
        # previous accepted point (time, damper power, slip speed, friction power) of their
        # trapezoidal integrals; the slip velocity after the heel strike
        "tlift", "flight", "ntouch", "hsf", "slip", "fwork", "tdloss", "damp", "tprev",
        "pdamp", "pslip", "pfric", "vplus",
        # the trailing foot: its contact time so far, when its current contact began (NaN:
        # in the air), the designed trailing foot's depth below the ground at the step
        # start, its touchdowns, the step's start time, the spring energy its touchdowns
        # brought into the wheel [J]
        "tct", "tc0", "tpen", "ttd", "t0", "etd",
        # the ankle held at a kink: its hold time so far, when the current hold began (NaN:
        # not held)
        "kst", "ks0"),
    initial_state=initial_state,
    state_from_section=state_from_section,
    geometry=geometry,  # the drawing (drawing.py): what a user interface animates
    batch_summaries=(("normal_force_min", "normal_force_min", "min", "last"),
                     ("friction_ratio_max", "friction_ratio_max", "max", "last"),
                     ("constraint_gap_max", "constraint_gap_max", "max", "all"),
                     ("constraint_velocity_max", "constraint_velocity_max", "max", "all"),
                     ("off_linear", "off_linear", "max", "all"),
                     # the contact modes (contact = "flight"), over the last steps
                     ("flight_time_max", "flight_time", "max", "last"),
                     ("touchdowns_max", "touchdowns", "max", "last"),
                     ("bounding", "heel_strike_in_flight", "max", "last"),
                     ("slip_distance_max", "slip_distance", "max", "last"),
                     # the feasibility checks' records over the last steps
                     ("trailing_penetration_max", "trailing_penetration", "max", "last"),
                     ("th_min", "th_min", "min", "last"),
                     ("th_max", "th_max", "max", "last")),
    batch_last=(("t1_minus_t2", "t1", "t2"), ("tpe_minus_t2", "t_pe_peak", "t2"),
                "t2_boundary", "flight_time", "touchdowns", "heel_strike_in_flight",
                "slip_distance"),
    sources=("_generated.py", "trailing.py", "layout.py"),
    # the paper's step cap: the contact's stiffness (k up to 1200 N/m, c) is resolved by it
    max_step=1e-3,
    tangent_limit=tangent_limit,
    terrain=TerrainSpec("slope", retilt, "the angles about the vertical and the rates are "
                        "kept; the rolling foot re-seats on the new segment (docs/model.md)"),
)
