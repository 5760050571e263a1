"""Parameters of the classic rigid rimless wheel with point feet."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rimless.hybrid.params import ParamsBase, bounded_int, expect, finite_real

__all__ = ["RigidParams", "MAX_LEGS"]

# As for the compliant wheel: beyond 1000 legs (alpha < 0.36 degrees) the wheel is a rim.
MAX_LEGS = 1000


@dataclass(frozen=True)
class RigidParams(ParamsBase):
    """Rigid rimless wheel (SI units).

    - ``slope`` [rad]: slope angle phi, in (-pi/2, pi/2).
    - ``m`` [kg]: hub mass, > 0.
    - ``l`` [m]: leg length, > 0.
    - ``legs`` [-]: number of legs N, in [3, 1000] (inter-leg angle alpha = 2 pi / N).
    - ``rg`` [m]: radius of gyration of the wheel about the hub, >= 0.
    - ``g`` [m/s^2]: gravitational acceleration, > 0.
    """

    MODEL = "rigid"

    slope: float = 0.18
    m: float = 2.0
    l: float = 0.25
    legs: int = 8
    rg: float = 0.0
    g: float = 9.81

    def __post_init__(self) -> None:
        for name in ("slope", "m", "l", "rg", "g"):
            finite_real(name, getattr(self, name))
        bounded_int("legs", self.legs, 3, MAX_LEGS)
        expect(self.m > 0, "m", "m > 0 [kg]", self.m)
        expect(self.l > 0, "l", "l > 0 [m]", self.l)
        expect(self.g > 0, "g", "g > 0 [m/s^2]", self.g)
        expect(self.rg >= 0, "rg", "rg >= 0 [m]", self.rg)
        expect(-math.pi / 2 < self.slope < math.pi / 2, "slope",
               "a slope inside (-pi/2, pi/2) [rad]", self.slope)
        self.check_derived()

    @property
    def alpha(self) -> float:
        """Inter-leg angle 2 pi / N [rad]."""
        return 2 * math.pi / self.legs

    @property
    def eta(self) -> float:
        """Impact ratio thd+/thd- = (cos alpha + rg^2/l^2) / (1 + rg^2/l^2) [-]."""
        q = (self.rg / self.l) ** 2
        return (math.cos(self.alpha) + q) / (1 + q)

    @property
    def K(self) -> float:
        """Stance gain in w^2 over one stride [rad^2/s^2].

        K = 4 g l sin(phi) sin(alpha/2) / (l^2 + rg^2): w-^2 = w+^2 + K (energy from
        th = -alpha/2 to alpha/2).
        """
        return (4 * self.g * self.l * math.sin(self.slope) * math.sin(self.alpha / 2)
                / (self.l ** 2 + self.rg ** 2))

    def vector(self) -> np.ndarray:
        """The kernels' runtime parameter vector (layout ``kernels.P_*``)."""
        from rimless.models.rigid import kernels as K

        p = np.empty(K.N_P)
        p[K.P_W2] = self.g * self.l / (self.l ** 2 + self.rg ** 2)
        p[K.P_SLOPE] = self.slope
        p[K.P_L] = self.l
        p[K.P_ALPHA] = self.alpha
        p[K.P_ETA] = self.eta
        p[K.P_CHORD] = 2 * self.l * math.sin(self.alpha / 2)
        return p
