"""How a simulation ended: a result enum, never an exception (failures are data)."""

from __future__ import annotations

from enum import Enum

__all__ = ["Status"]


class Status(str, Enum):
    """Outcome of a simulation. ``OK`` means it walked until the requested end."""

    OK = "ok"
    FELL_BACK = "fell_back"        # th1dot reached 0: the wheel rolls back
    NO_IMPACT = "no_impact"        # no heel strike within the step time bound
    BAD_START = "bad_start"        # guard not positive at the start of a step
    SCUFFING = "scuffing"          # another foot touched the ground before the guard fired
    NON_FINITE = "non_finite"      # a state became NaN or infinite
    LIFT_OFF = "lift_off"          # unilateral contact: the normal force went negative
    SOLVER_FAILED = "solver_failed"  # the integrator could not continue (step size underflow)
    CONSTRAINT_ERROR = "constraint_error"  # contact gap, contact velocity or the energy
    #                                        budget left its tolerance (SolverOptions)
    STALLED = "stalled"            # a step used up its budget of integration steps

    def __str__(self) -> str:  # so f-strings and JSON show the plain value
        return self.value

    @property
    def ok(self) -> bool:
        return self is Status.OK
