"""Immutable solver and period-detection settings, validated at construction."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..params import ParameterError

__all__ = ["SolverOptions", "PeriodOptions"]


def _positive(name: str, v: float, unit: str = "") -> None:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise ParameterError(f"{name}: expected a finite number > 0{unit}, received {v!r}")


@dataclass(frozen=True)
class SolverOptions:
    """Integrator settings (the paper's: RK45, rtol = atol = 1e-6, max step 1 ms).

    - ``rtol``, ``atol`` [-]: scipy's mixed error control (RMS norm over the 8 states).
    - ``max_step`` [s]: largest integration step.
    - ``max_step_time`` [s]: a step (impact to impact) longer than this ends the run with
      status ``no_impact``.
    - ``max_steps`` [-]: step budget; reaching it ends the run with status ``ok``.
    """

    rtol: float = 1e-6
    atol: float = 1e-6
    max_step: float = 1e-3
    max_step_time: float = 5.0
    max_steps: int = 100_000

    def __post_init__(self) -> None:
        _positive("rtol", self.rtol)
        _positive("atol", self.atol)
        _positive("max_step", self.max_step, " [s]")
        _positive("max_step_time", self.max_step_time, " [s]")
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, int) \
                or self.max_steps < 1:
            raise ParameterError(f"max_steps: expected an integer >= 1, received "
                                 f"{self.max_steps!r}")


@dataclass(frozen=True)
class PeriodOptions:
    """Period detection on the post-impact section (``docs/model.md``).

    Steps whose impact time is before ``transient`` [s] are discarded; at least
    ``min_steps`` (default 3 ``p_max``) further steps are required, and when ``t_end`` is
    past the transient the run is extended by up to ``max_extension`` [s] to get them. The
    period is the smallest p <= ``p_max`` with max |s_{k+p} - s_k| <= tol (1 + |s_k|) over
    those steps and the section coordinates; ``None`` otherwise.
    """

    transient: float = 20.0
    p_max: int = 8
    min_steps: int | None = None
    tol: float = 1e-6
    max_extension: float = 30.0

    def __post_init__(self) -> None:
        if isinstance(self.transient, bool) or not isinstance(self.transient, (int, float)) \
                or not math.isfinite(self.transient) or self.transient < 0:
            raise ParameterError(f"transient: expected a finite number >= 0 [s], received "
                                 f"{self.transient!r}")
        if isinstance(self.p_max, bool) or not isinstance(self.p_max, int) or self.p_max < 1:
            raise ParameterError(f"p_max: expected an integer >= 1, received {self.p_max!r}")
        if self.min_steps is not None and (not isinstance(self.min_steps, int)
                                           or self.min_steps <= self.p_max):
            raise ParameterError(f"min_steps: expected an integer > p_max = {self.p_max}, "
                                 f"received {self.min_steps!r}")
        _positive("tol", self.tol)
        if not math.isfinite(self.max_extension) or self.max_extension < 0:
            raise ParameterError(f"max_extension: expected a finite number >= 0 [s], "
                                 f"received {self.max_extension!r}")

    @property
    def steps_needed(self) -> int:
        return 3 * self.p_max if self.min_steps is None else self.min_steps
