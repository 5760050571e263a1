"""Model parameters: one frozen dataclass, validated at construction.

Field names equal the CLI options (``--slope``, ``--k``, ``--rd`` ...). Defaults are Table I
of the paper plus the readings of every detail it leaves open (see ``docs/model.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numpy as np

from rimless.hybrid.params import (
    ParamsBase,
    expect,
    finite_real,
    real_in,
    short_repr,
)

__all__ = [
    "ANKLE",
    "CONTACT",
    "IMPACT_MASS",
    "IMPACT_VELOCITY",
    "MAX_LEGS",
    "STABILISATION",
    "TRAILING",
    "Params",
]

IMPACT_MASS = ("pre", "post")
IMPACT_VELOCITY = ("old", "rigid")
ANKLE = ("compliant", "locked")
CONTACT = ("bilateral", "unilateral", "flight")
TRAILING = ("snap", "contact")
STABILISATION = ("none", "baumgarte")


# Largest number of legs: beyond 1000 legs (alpha < 0.36 degrees) the wheel is a rim. (The
# scuffing check looks at the two legs nearest the ground while the lowest direction is
# within alpha of the stance leg, the usual case, and at every leg otherwise: O(N) there.)
MAX_LEGS = 1000


@dataclass(frozen=True)
class Params(ParamsBase):
    """Physical parameters and modelling options of the compliant-foot rimless wheel.

    Physical parameters (SI units):

    - ``slope`` [rad]: slope angle phi, in (-pi/2, pi/2). Default 0.18.
    - ``m`` [kg]: hub mass (the wheel is a point mass at the hub). Default 2.
    - ``l`` [m]: leg length, hub to ankle. Default 0.25.
    - ``r1`` [m]: largest foot radius (ankle angle <= 0). Default 0.05.
    - ``r2`` [m]: smallest foot radius (ankle angle > pi). Default 0.001.
    - ``rd`` [m]: designed radius r_d, spring rest point; r2 < rd < r1. Default 0.045.
    - ``k`` [N/m]: stiffness of the compliance law u = k (r - rd) + c rdot (Eq. 14). Default 500.
    - ``c`` [N s/m]: viscosity of the same law. Default 5.
    - ``legs`` [-]: number of legs, 3 <= N <= 1000; inter-leg angle alpha = 2 pi / N.
      Default 8. (Beyond 1000 legs, alpha < 0.36 degrees, the wheel is a rim.)
    - ``g`` [m/s^2]: gravitational acceleration. Default 9.81.

    Open choices of the paper (each a documented option, defaults = "paper" reading):

    - ``wheel_inertia`` [kg m^2]: wheel inertia about the hub, Iw. Default 0.
    - ``foot_mass`` [kg]: stance-foot point mass mf; ``None`` means m/8 (independent of N).
    - ``foot_position`` [-]: foot mass at this fraction s of the way ankle -> foot-circle
      centre, in [0, 1]. Default 1 (at the centre).
    - ``foot_inertia`` [kg m^2]: stance-foot inertia about its mass point, If. Default 0.
      A massless foot (foot_mass * foot_position = 0 and foot_inertia = 0) is accepted:
      the contact constraints still determine th2, but such a run can be stiff, and a
      step that uses up ``SolverOptions.max_substeps`` ends with status ``stalled``.
    - ``impact_mass``: ``"pre"`` (M at the pre-impact configuration, literal Eq. 19) or
      ``"post"`` (M at the relabelled configuration).
    - ``impact_velocity``: ``"old"`` (the new foot's pre-impact rate is the old foot's th2dot,
      literal) or ``"rigid"`` (th2dot- := th1dot-, the new foot moves with the wheel).
    - ``ankle``: ``"compliant"`` (Eqs. 4, 14) or ``"locked"`` (ankle held at the designed
      angle: a rigid arc foot of radius rd).
    - ``contact``: ``"bilateral"`` (the paper: the ground may pull), ``"unilateral"``
      (a negative normal force ends the run with status ``lift_off``) or ``"flight"`` (the
      physical wheel: where the normal force would turn negative the wheel lifts off and
      flies, the stance foot touching down again in a plastic impact; friction ``mu``).
      Flight needs inertia in both angles (``foot_mass * foot_position > 0``, or
      ``foot_inertia > 0`` and ``wheel_inertia > 0``) and a compliant ankle.
    - ``mu`` [-]: Coulomb friction coefficient of the ground, > 0; ``inf`` (default) is no
      slip. A finite mu needs ``contact = "flight"``: the foot slides where the sticking
      force leaves the cone |lam_t| <= mu lam_n, and impacts respect the cone.
    - ``kink_events``: where the ankle angle crosses 0 or pi the radius law changes piece and
      J and M jump; ``True`` (default) locates the crossing, applies the kink map (the
      impulsive projection onto the new piece's constraint, its kinetic loss recorded as
      ``kink_loss``; ``docs/model.md``) and restarts the integrator. ``False`` integrates
      across without it, as ode45 would: the contact then drifts and such a run ends with
      ``constraint_error`` once the error leaves its tolerance.
    - ``stabilisation``: constraint-drift stabilisation, ``"none"`` or ``"baumgarte"``.
    - ``baumgarte_rate`` [1/s]: the Baumgarte rate beta (used only with ``"baumgarte"``).
    - ``trailing``: the released trailing foot (the old stance foot after a heel strike).
      ``"snap"`` (the paper): it takes its designed shape at once, which puts it up to a
      centimetre inside the ground (recorded per step as ``trailing_penetration``).
      ``"contact"``: it stays on the ground, a massless frictionless foot whose shape the
      contact sets, until its normal force falls to 0 (double support, mode ``double``);
      in the air it relaxes to its designed shape with time constant c/k, and touching the
      ground again is double support again (``trailing.py``; docs/model.md, "The trailing foot").
      Needs ``ankle = "compliant"``. With ``contact = "flight"`` the stance foot may fly or
      slide while the trailing foot is on the ground (modes ``double_flight``,
      ``double_slide``).
    """

    slope: float = 0.18
    m: float = 2.0
    l: float = 0.25
    r1: float = 0.05
    r2: float = 0.001
    rd: float = 0.045
    k: float = 500.0
    c: float = 5.0
    legs: int = 8
    g: float = 9.81
    wheel_inertia: float = 0.0
    foot_mass: float | None = None
    foot_position: float = 1.0
    foot_inertia: float = 0.0
    impact_mass: Literal["pre", "post"] = "pre"
    impact_velocity: Literal["old", "rigid"] = "old"
    ankle: Literal["compliant", "locked"] = "compliant"
    contact: Literal["bilateral", "unilateral", "flight"] = "bilateral"
    mu: float = math.inf
    trailing: Literal["snap", "contact"] = "snap"
    kink_events: bool = True
    stabilisation: Literal["none", "baumgarte"] = "none"
    baumgarte_rate: float = 20.0

    MODEL: ClassVar[str] = "compliant"

    def __post_init__(self) -> None:
        floats = ("slope", "m", "l", "r1", "r2", "rd", "k", "c", "g", "wheel_inertia",
                  "foot_position", "foot_inertia", "baumgarte_rate")
        for name in floats:
            finite_real(name, getattr(self, name))
        if self.foot_mass is not None:
            finite_real("foot_mass", self.foot_mass, "a finite number or None (= m/8)")
            expect(self.foot_mass >= 0, "foot_mass", "foot_mass >= 0", self.foot_mass)
        expect(isinstance(self.legs, int) and not isinstance(self.legs, bool),
                "legs", "an integer", short_repr(self.legs))
        expect(self.legs >= 3, "legs", "legs >= 3", short_repr(self.legs))
        expect(self.legs <= MAX_LEGS, "legs",
                f"legs <= {MAX_LEGS} (beyond that the wheel is a rim)",
                short_repr(self.legs))
        expect(self.m > 0, "m", "m > 0 [kg]", self.m)
        expect(self.l > 0, "l", "l > 0 [m]", self.l)
        expect(self.g > 0, "g", "g > 0 [m/s^2]", self.g)
        expect(self.r2 > 0, "r2", "r2 > 0 [m]", self.r2)
        expect(self.r2 < self.r1, "r2", f"r2 < r1 = {self.r1} [m]", self.r2)
        expect(self.r2 < self.rd < self.r1, "rd",
                f"r2 < rd < r1, strictly inside ({self.r2}, {self.r1}) [m]", self.rd)
        expect(self.r1 < self.l, "r1", f"a foot smaller than the leg, r1 < l = {self.l} [m]",
                self.r1)
        expect(self.k >= 0, "k", "k >= 0 [N/m]", self.k)
        expect(self.c >= 0, "c", "c >= 0 [N s/m]", self.c)
        expect(-math.pi / 2 < self.slope < math.pi / 2, "slope",
                "a slope inside (-pi/2, pi/2) [rad]", self.slope)
        expect(self.wheel_inertia >= 0, "wheel_inertia", "wheel_inertia >= 0 [kg m^2]",
                self.wheel_inertia)
        expect(self.foot_inertia >= 0, "foot_inertia", "foot_inertia >= 0 [kg m^2]",
                self.foot_inertia)
        expect(0 <= self.foot_position <= 1, "foot_position", "a fraction in [0, 1]",
                self.foot_position)
        expect(self.baumgarte_rate > 0, "baumgarte_rate", "baumgarte_rate > 0 [1/s]",
                self.baumgarte_rate)
        for name, allowed in (("impact_mass", IMPACT_MASS), ("impact_velocity", IMPACT_VELOCITY),
                              ("ankle", ANKLE), ("contact", CONTACT),
                              ("stabilisation", STABILISATION), ("trailing", TRAILING)):
            v = getattr(self, name)
            expect(v in allowed, name, "one of " + "|".join(allowed), v)
        expect(isinstance(self.kink_events, bool), "kink_events", "True or False",
                self.kink_events)
        real_in("mu", self.mu, 0, lo_open=True, finite=False,
                unit=" (a friction coefficient; inf: no slip) [-]")
        expect(math.isinf(self.mu) or self.contact == "flight", "mu",
               'mu = inf unless contact = "flight" (sliding needs the flight contact)',
               self.mu)
        if self.contact == "flight":
            expect(self.ankle == "compliant", "ankle",
                   'ankle = "compliant" with contact = "flight" (a locked ankle in flight is '
                   "not built)", self.ankle)
            inert = self.mf * self.foot_position > 0 or (
                self.foot_inertia > 0 and self.wheel_inertia > 0)
            expect(inert, "foot_mass",
                   'inertia in both angles with contact = "flight" (foot_mass * '
                   "foot_position > 0, or foot_inertia > 0 and wheel_inertia > 0): a "
                   "massless foot's shape in flight is not determined", self.foot_mass)
        # A locked ankle's trailing foot is the rigid arc it was in stance: it is on the
        # ground in its designed shape at the heel strike, and the snap is exact.
        expect(self.trailing == "snap" or self.ankle == "compliant", "trailing",
                'trailing="snap" with ankle="locked" (a rigid foot has no double support)',
                self.trailing)
        from rimless.models.compliant import kernels as k

        self.check_derived(allow_inf=(k.P_MU,))

    # ---- derived quantities -------------------------------------------------------------
    @property
    def mf(self) -> float:
        """Stance-foot mass [kg]: ``foot_mass`` or m/8 when unset."""
        return self.m / 8.0 if self.foot_mass is None else float(self.foot_mass)

    @property
    def alpha(self) -> float:
        """Inter-leg angle 2 pi / N [rad]."""
        return 2.0 * math.pi / self.legs

    @property
    def b(self) -> float:
        """Slope of the linear piece of Eq. 4, (r2 - r1)/pi < 0 [m/rad]."""
        return (self.r2 - self.r1) / math.pi

    @property
    def th_d(self) -> float:
        """Designed ankle angle (rd - r1)/b [rad] (0.3206 at Table I)."""
        return (self.rd - self.r1) / self.b

    def vector(self) -> np.ndarray:
        """The kernels' runtime parameter vector (layout ``kernels.P_*``).

        The generated terms' (m, mf, s, Iw, If, l, gx, gz) with (gx, gz) = g (sin phi, cos
        phi), then the radius law, the compliance, the geometry and the options as 0/1
        flags.
        """
        from rimless.models.compliant import _generated as gen
        from rimless.models.compliant import kernels as k

        values = {"m": self.m, "mf": self.mf, "s": self.foot_position,
                  "Iw": self.wheel_inertia, "If": self.foot_inertia, "l": self.l,
                  "gx": self.g * math.sin(self.slope), "gz": self.g * math.cos(self.slope)}
        P = np.zeros(k.N_P)
        P[:8] = [values[n] for n in gen.PARAM_NAMES]
        P[k.P_R1], P[k.P_R2], P[k.P_RD], P[k.P_K], P[k.P_C] = (
            self.r1, self.r2, self.rd, self.k, self.c)
        P[k.P_ALPHA], P[k.P_B], P[k.P_THD], P[k.P_LEGS] = (
            self.alpha, self.b, self.th_d, self.legs)
        P[k.P_LOCKED] = self.ankle == "locked"
        P[k.P_POST] = self.impact_mass == "post"
        P[k.P_RIGID] = self.impact_velocity == "rigid"
        P[k.P_UNILATERAL] = self.contact == "unilateral"
        P[k.P_KINKS] = self.kink_events
        P[k.P_BAUMGARTE] = self.stabilisation == "baumgarte"
        P[k.P_BETA] = self.baumgarte_rate
        P[k.P_CA], P[k.P_SA] = math.cos(self.alpha), math.sin(self.alpha)
        P[k.P_CAD], P[k.P_SAD] = (math.cos(self.alpha + self.th_d),
                                  math.sin(self.alpha + self.th_d))
        P[k.P_CTD], P[k.P_STD] = math.cos(self.th_d), math.sin(self.th_d)
        P[k.P_FLIGHT] = self.contact == "flight"
        P[k.P_MU] = self.mu
        P[k.P_TRAILING] = self.trailing == "contact"
        return P

    def to_dict(self) -> dict[str, Any]:
        """All values used, ``foot_mass`` resolved to its number."""
        d = super().to_dict()
        d["foot_mass"] = self.mf
        return d
