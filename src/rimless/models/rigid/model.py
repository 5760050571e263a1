"""The classic rigid rimless wheel with point feet: the second model on the same simulator.

State y = [xc, th, thd]: contact-point position along the slope [m], stance-leg angle from
the slope normal [rad] and its rate [rad/s]. The hub is at (xc + l sin th, l cos th) in the
slope frame, so the gravity potential is V = m g l cos(th + phi) and, with I_c = m (l^2 + rg^2)
the inertia about the contact point,

    I_c thdd = m g l sin(th + phi).

Heel strike when the next leg (th - alpha) touches, g = l cos(th) - l cos(th - alpha) = 0
from above (th = alpha/2); angular momentum about the new contact point is conserved:
thd+ = eta thd-, eta = (cos(alpha) + rg^2/l^2)/(1 + rg^2/l^2); relabel th+ = th - alpha and
move the contact point by the leg chord 2 l sin(alpha/2). Closed-form stride map on the
section thd+: w_{k+1} = eta sqrt(w_k^2 + K), K = 4 g l sin(phi) sin(alpha/2)/(l^2 + rg^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from rimless.hybrid.params import ParameterError, ParamsBase
from rimless.hybrid.status import Status
from rimless.hybrid.spec import Event, EventKind

__all__ = ["RigidParams", "RigidRimlessWheel"]


@dataclass(frozen=True)
class RigidParams(ParamsBase):
    """Rigid rimless wheel: ``slope`` [rad], ``m`` [kg], ``l`` [m], ``legs`` N,
    ``rg`` radius of gyration of the wheel about the hub [m], ``g`` [m/s^2]."""

    slope: float = 0.18
    m: float = 2.0
    l: float = 0.25
    legs: int = 8
    rg: float = 0.0
    g: float = 9.81

    def __post_init__(self) -> None:
        for name in ("slope", "m", "l", "rg", "g"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ParameterError(f"{name}: expected a finite number, received {v!r}")
        if self.m <= 0 or self.l <= 0 or self.g <= 0 or self.rg < 0:
            raise ParameterError(f"m, l, g: expected > 0 and rg >= 0, received m={self.m!r}, "
                                 f"l={self.l!r}, g={self.g!r}, rg={self.rg!r}")
        if not isinstance(self.legs, int) or self.legs < 3:
            raise ParameterError(f"legs: expected an integer >= 3, received {self.legs!r}")
        if not -math.pi / 2 < self.slope < math.pi / 2:
            raise ParameterError(f"slope: expected a slope inside (-pi/2, pi/2) [rad], "
                                 f"received {self.slope!r}")

    @property
    def alpha(self) -> float:
        return 2 * math.pi / self.legs

    @property
    def eta(self) -> float:
        """Impact ratio thd+/thd- [-]."""
        q = (self.rg / self.l) ** 2
        return (math.cos(self.alpha) + q) / (1 + q)

    @property
    def K(self) -> float:
        """Stance energy gain in w^2 [rad^2/s^2]."""
        return (4 * self.g * self.l * math.sin(self.slope) * math.sin(self.alpha / 2)
                / (self.l ** 2 + self.rg ** 2))


class RigidRimlessWheel:
    """Flow, guard, reset and section of the rigid point-foot rimless wheel."""

    name = "rigid"
    state_dim = 3
    section_names = ("thd",)
    record_names: tuple[str, ...] = ()

    def __init__(self, params: RigidParams):
        self.params = params
        p = params
        self._w2 = p.g * p.l / (p.l ** 2 + p.rg ** 2)  # m g l / I_c
        self.events = [Event("fell_back", lambda t, y: y[2], -1, EventKind.FAILURE,
                             Status.FELL_BACK, "thd reached 0: the wheel rolls back")]

    def flow(self, t: float, y: np.ndarray) -> np.ndarray:
        return np.array([0.0, y[2], self._w2 * math.sin(y[1] + self.params.slope)])

    def guard(self, t: float, y: np.ndarray) -> float:
        """Height of the next foot above the ground [m]."""
        l, a = self.params.l, self.params.alpha
        return l * math.cos(y[1]) - l * math.cos(y[1] - a)

    def reset(self, y: np.ndarray) -> np.ndarray:
        p = self.params
        return np.array([y[0] + 2 * p.l * math.sin(p.alpha / 2), y[1] - p.alpha,
                         p.eta * y[2]])

    def section(self, y: np.ndarray) -> np.ndarray:
        return np.array([y[2]])

    def progress(self, y: np.ndarray) -> float:
        """Hub position along the slope [m]."""
        return float(y[0] + self.params.l * math.sin(y[1]))

    def state_from_section(self, s: np.ndarray) -> np.ndarray:
        return np.array([0.0, -self.params.alpha / 2, float(s[0])])

    def initial_state(self, thd: float = 1.0) -> np.ndarray:
        return self.state_from_section(np.array([thd]))

    def step_check(self, ys, solver, projected) -> int:
        """No constraint to drift (the point foot is a pivot): nothing fails (-1)."""
        return -1

    def summarize_step(self, t, y, markers: Mapping, y_minus, y_plus,
                       restarts=(), projected=None) -> dict[str, float]:
        return {}
