"""Parameters of the simplest walking model: the slope is all it has.

The model is dimensionless (Garcia et al. 1998): leg length l = 1, g = 1, time in units of
sqrt(l / g), energies in units of M g l (M the hip mass; the feet are point masses
m -> 0). Every result scales back with these units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rimless.hybrid.params import ParamsBase, expect, finite_real

__all__ = ["SimplestParams"]


@dataclass(frozen=True)
class SimplestParams(ParamsBase):
    """The simplest walker on a slope.

    - ``gamma`` [rad]: slope angle, in (-pi/2, pi/2) (positive downhill in the walking
      direction). Default 0.009, where Garcia et al. find the stable long-period gait.
    """

    MODEL = "simplest"

    gamma: float = 0.009

    def __post_init__(self) -> None:
        g = finite_real("gamma", self.gamma, "a finite slope in (-pi/2, pi/2) [rad]")
        expect(-math.pi / 2 < g < math.pi / 2, "gamma", "a finite slope in (-pi/2, pi/2) "
               "[rad]", self.gamma)

    def vector(self) -> np.ndarray:
        """The kernels' runtime parameters ``p`` (layout: ``kernels.P_*``)."""
        return np.array([float(self.gamma)])
