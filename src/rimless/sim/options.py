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
    """Gait classification on the post-impact section (``docs/model.md``, "Gait classes").

    - ``transient`` [s]: steps whose impact time is before it are discarded.
    - ``p_max`` [-]: largest period looked for.
    - ``min_steps`` [-]: the trailing window, in steps (default 3 ``p_max``); when ``t_end``
      is past the transient and fewer steps follow it, the run goes on to get them.
    - ``tol`` [-]: a period p holds on the window when max |s_{k+p} - s_k| <= tol (1 + |s_k|)
      in every section coordinate.
    - ``max_extension`` [s]: bound on running past ``t_end``, to fill the window or, once,
      for a tail that still contracts (``not_converged``).
    - ``confirm``: confirm the period by shooting (Newton on P^p at the analysis
      tolerances); ``None`` leaves it to the caller (``simulate`` confirms, batches and
      sweeps do not).
    """

    transient: float = 20.0
    p_max: int = 8
    min_steps: int | None = None
    tol: float = 1e-6
    max_extension: float = 30.0
    confirm: bool | None = None

    def __post_init__(self) -> None:
        if isinstance(self.transient, bool) or not isinstance(self.transient, (int, float)) \
                or not math.isfinite(self.transient) or self.transient < 0:
            raise ParameterError(f"transient: expected a finite number >= 0 [s], received "
                                 f"{self.transient!r}")
        if isinstance(self.p_max, bool) or not isinstance(self.p_max, int) or self.p_max < 1:
            raise ParameterError(f"p_max: expected an integer >= 1, received {self.p_max!r}")
        if self.min_steps is not None and (isinstance(self.min_steps, bool)
                                           or not isinstance(self.min_steps, int)
                                           or self.min_steps <= self.p_max + 2):
            raise ParameterError(f"min_steps: expected an integer > p_max + 2 = "
                                 f"{self.p_max + 2}, received {self.min_steps!r}")
        _positive("tol", self.tol)
        if isinstance(self.max_extension, bool) \
                or not isinstance(self.max_extension, (int, float)) \
                or not math.isfinite(self.max_extension) or self.max_extension < 0:
            raise ParameterError(f"max_extension: expected a finite number >= 0 [s], "
                                 f"received {self.max_extension!r}")
        if self.confirm is not None and not isinstance(self.confirm, bool):
            raise ParameterError(f"confirm: expected True, False or None, received "
                                 f"{self.confirm!r}")

    @property
    def steps_needed(self) -> int:
        """The trailing window's length in steps."""
        return 3 * self.p_max if self.min_steps is None else self.min_steps
