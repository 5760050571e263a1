"""Immutable solver and period-detection settings, validated at construction."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from rimless.hybrid.methods import METHODS
from rimless.hybrid.params import ParameterError, bounded_int, finite_real, positive_real

__all__ = ["SolverOptions", "PeriodOptions", "MAX_PERIOD", "MAX_N_LAST"]

# The largest period looked for or shot: an orbit of period p costs p steps per map
# evaluation (some 10 evaluations per Newton iteration); 10^4 steps is already over half an
# hour of walking per evaluation.
MAX_PERIOD = 10_000
# Post-impact values kept per point (sweeps, basins, batches): some 8 columns of 8 B each,
# so 10^4 steps (far beyond any period) is already 0.6 MB per point.
MAX_N_LAST = 10_000


# Largest step budgets: the records of 10^9 steps would need ~260 GB, and 10^9 integration
# steps in one walking step take minutes; both also stay exact as float64 in the kernel.
MAX_STEPS = 10 ** 9
MAX_SUBSTEPS = 10 ** 9


@dataclass(frozen=True)
class SolverOptions:
    """Integrator settings (the paper's: RK45, rtol = atol = 1e-6, the model's max step).

    The model's max step: the paper's 1 ms for the compliant wheel, none for the others.

    Parameters
    ----------
    method : {"RK45", "DOP853"}
        The Runge-Kutta pair (``rimless.hybrid.methods``): Dormand-Prince 5(4) (the
        paper's, the default) or Dormand-Prince 8(5,3), the one to use at tight tolerances
        (the analysis solver's, rtol = atol = 1e-10). Both engines, the same method.
    rtol, atol : float
        scipy's mixed error control (RMS norm over the 8 states) [-].
    max_step : float, optional
        The largest integration step [the model's time unit]; ``math.inf``: no cap. None
        (the default): the model's (``ModelSpec.max_step``: the paper's 1 ms for the
        compliant wheel, whose stiff contact needs it, none for the other walkers), filled
        in by ``for_model`` wherever a run starts (``simulate``, batches, step maps).
    max_step_time : float
        A step (impact to impact) longer than this ends the run with status ``no_impact``
        [s].
    max_steps : int
        The step budget, 1 .. 10^9; reaching it ends the run with status ``ok``.
    max_substeps : int
        The budget of integration steps (accepted and rejected) of one walking step,
        1 .. 10^9; a step that uses it up ends the run with status ``stalled`` (stiff or
        degenerate dynamics: huge damping or stiffness, nearly massless parts). The
        default, 20_000, is 4 times what the longest step needs at the defaults
        (max_step_time / max_step = 5000 steps of 1 ms); the fast engine spends ~0.05 s and
        the scipy engine ~15 s on it. Raise it with max_step_time / max_step.
    constraint_tol : float
        The tolerance of a model's constraint checks (``step_check``, relative to the
        model's own scales) [-]: a step that exceeds it ends the run with status
        ``constraint_error``. For the default model (contact gap over l, contact velocity
        over l |th1dot| + sqrt(g l); docs/model.md) the default 1e-5 is 75 times the largest
        error found at the paper's settings over Table I slopes 0.09-0.35 and a seeded
        40-point random draw of (slope, k, c, rd), and far below the drift of an unprojected
        kink of its radius law (~1e-2 of the speed scale).
    energy_tol : float
        The tolerance of a model's energy-budget check [-]: energy that cannot grow within
        a step (stance dissipates) growing by more than ``energy_tol * E_ref`` ends the run
        with status ``constraint_error``. For the default model the default 1e-4 is 100
        times the energy error of the located impact state at rtol = 1e-6 (its interpolated
        velocity is good to ~1e-6 of the speed).
    """

    rtol: float = 1e-6
    atol: float = 1e-6
    max_step: float | None = None
    max_step_time: float = 5.0
    max_steps: int = 100_000
    max_substeps: int = 20_000
    constraint_tol: float = 1e-5
    energy_tol: float = 1e-4
    method: str = "RK45"

    def __post_init__(self) -> None:
        if not isinstance(self.method, str) or self.method not in METHODS:
            raise ParameterError(f"method: expected one of {', '.join(METHODS)}, received "
                                 f"{self.method!r}")
        # kept as the validated float or int: an int beyond int64 (2**64, valid as a
        # number) would otherwise reach the compiled engine as a Python object
        checked: dict[str, Any] = {
            "rtol": positive_real("rtol", self.rtol),
            "atol": positive_real("atol", self.atol),
            "max_step_time": positive_real("max_step_time", self.max_step_time, " [s]"),
            "max_steps": bounded_int("max_steps", self.max_steps, 1, MAX_STEPS),
            "max_substeps": bounded_int("max_substeps", self.max_substeps, 1, MAX_SUBSTEPS),
            "constraint_tol": positive_real("constraint_tol", self.constraint_tol),
            "energy_tol": positive_real("energy_tol", self.energy_tol)}
        if self.max_step is not None and self.max_step != math.inf:
            checked["max_step"] = positive_real(
                "max_step", self.max_step, " [s] (or inf: no cap; None: the model's)")
        elif self.max_step is not None:
            checked["max_step"] = math.inf
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    def for_model(self, spec: Any) -> SolverOptions:
        """These options with ``max_step`` the model's where it is None.

        ``ModelSpec.max_step``; inf where the model declares no cap.
        """
        if self.max_step is not None:
            return self
        cap = getattr(spec, "max_step", None)
        return dataclasses.replace(self, max_step=math.inf if cap is None else float(cap))


@dataclass(frozen=True)
class PeriodOptions:
    """Gait classification on the post-impact section (``docs/model.md``, "Gait classes").

    Parameters
    ----------
    transient : float
        Steps whose impact time is before it are discarded [s].
    p_max : int
        The largest period looked for.
    min_steps : int, optional
        The trailing window, in steps (default 3 ``p_max``); when ``t_end`` is past the
        transient and fewer steps follow it, the run goes on to get them.
    tol : float
        A period p holds on the window when max |s_{k+p} - s_k| <= tol (1 + |s_k|) in every
        section coordinate [-].
    max_extension : float
        Bound on running past ``t_end``, to fill the window or, once, for a tail that still
        contracts (``not_converged``) [s].
    confirm : bool, optional
        Confirm the period by shooting (Newton on P^p at the analysis tolerances); ``None``
        leaves it to the caller (``simulate`` confirms, batches and sweeps do not).
    """

    transient: float = 20.0
    p_max: int = 8
    min_steps: int | None = None
    tol: float = 1e-6
    max_extension: float = 30.0
    confirm: bool | None = None

    def __post_init__(self) -> None:
        checked: dict[str, Any] = {
            "transient": finite_real("transient", self.transient, "a finite number >= 0 [s]")}
        if checked["transient"] < 0:
            raise ParameterError(f"transient: expected a finite number >= 0 [s], received "
                                 f"{self.transient!r}")
        # bounds far beyond any gait (a period of 10^4 steps is minutes of walking) that keep
        # the window's arithmetic and memory small
        checked["p_max"] = bounded_int("p_max", self.p_max, 1, MAX_PERIOD)
        if self.min_steps is not None:
            checked["min_steps"] = bounded_int("min_steps", self.min_steps, self.p_max + 3,
                                               100 * MAX_PERIOD, " (> p_max + 2)")
        checked["tol"] = positive_real("tol", self.tol)
        checked["max_extension"] = finite_real("max_extension", self.max_extension,
                                               "a finite number >= 0 [s]")
        if checked["max_extension"] < 0:
            raise ParameterError(f"max_extension: expected a finite number >= 0 [s], "
                                 f"received {self.max_extension!r}")
        if self.confirm is not None and not isinstance(self.confirm, bool):
            raise ParameterError(f"confirm: expected True, False or None, received "
                                 f"{self.confirm!r}")
        for name, value in checked.items():  # the validated float or int (as SolverOptions)
            object.__setattr__(self, name, value)

    @property
    def steps_needed(self) -> int:
        """The trailing window's length in steps."""
        return 3 * self.p_max if self.min_steps is None else self.min_steps
