"""Parameters of the compass-gait walker (Goswami, Thuilot and Espiau 1996), SI units."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rimless.hybrid.params import ParamsBase, expect, finite_real, positive_real

__all__ = ["CompassParams"]


@dataclass(frozen=True)
class CompassParams(ParamsBase):
    """The compass-gait walker on a slope: two straight legs of length l = a + b, each a
    point mass at a from its foot, a point mass at the hip, point feet.

    - ``a`` [m]: distance from a foot to its leg's mass, >= 0. Default 0.5.
    - ``b`` [m]: distance from a leg's mass to the hip, > 0. Default 0.5.
    - ``m`` [kg]: mass of each leg, > 0. Default 5.
    - ``mH`` [kg]: hip mass, >= 0 (a = 0 needs mH > 0). Default 10.
    - ``gamma`` [rad]: slope angle, in (-pi/2, pi/2) (positive downhill in the walking
      direction). Default 3 degrees, where Goswami et al. find a stable period-1 gait.
    - ``g`` [m/s^2]: gravity, > 0. Default 9.81.
    """

    MODEL = "compass"

    a: float = 0.5
    b: float = 0.5
    m: float = 5.0
    mH: float = 10.0
    gamma: float = math.radians(3.0)
    g: float = 9.81

    def __post_init__(self) -> None:
        a = finite_real("a", self.a, "a finite number >= 0 [m]")
        expect(a >= 0, "a", "a finite number >= 0 [m]", self.a)
        positive_real("b", self.b, " [m]")
        positive_real("m", self.m, " [kg]")
        mh = finite_real("mH", self.mH, "a finite number >= 0 [kg]")
        expect(mh >= 0, "mH", "a finite number >= 0 [kg]", self.mH)
        # the stance equation's determinant is m a^2 + mH l^2 + m l^2 sin^2(phi) (kernels):
        # with a = mH = 0 it vanishes where the legs are together or straight apart
        expect(a > 0 or mh > 0, "mH", "mH > 0 when a = 0 (a massless stance leg and hip "
               "leave the legs-together posture singular) [kg]", self.mH)
        gam = finite_real("gamma", self.gamma, "a finite slope in (-pi/2, pi/2) [rad]")
        expect(-math.pi / 2 < gam < math.pi / 2, "gamma", "a finite slope in (-pi/2, pi/2) "
               "[rad]", self.gamma)
        positive_real("g", self.g, " [m/s^2]")
        self.check_derived()

    @property
    def leg_length(self) -> float:
        """Leg length a + b [m]."""
        return float(self.a) + float(self.b)

    def vector(self) -> np.ndarray:
        """The kernels' runtime parameters ``p`` (layout: ``kernels.P_*``), with the
        combinations the flow and the impact map use precomputed."""
        from rimless.models.compass import kernels as K

        a, b, m, mh, g = (float(v) for v in (self.a, self.b, self.m, self.mH, self.g))
        l = a + b
        p = np.empty(K.N_P)
        p[K.P_GAMMA] = float(self.gamma)
        p[K.P_G] = g
        p[K.P_A] = a
        p[K.P_B] = b
        p[K.P_L] = l
        p[K.P_M] = m
        p[K.P_MLB] = m * l * b
        p[K.P_ML2] = m * l * l
        p[K.P_MB2] = m * b * b
        p[K.P_MAB] = m * a * b
        p[K.P_I11] = m * a * a + (mh + m) * l * l
        p[K.P_D0] = m * a * a + mh * l * l
        p[K.P_GK] = g * (m * a + (mh + m) * l)
        p[K.P_GMB] = g * m * b
        p[K.P_HIMP] = mh * l * l + m * a * l
        p[K.P_WEIGHT] = (mh + 2.0 * m) * g
        return p
