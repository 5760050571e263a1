"""How a simulation ended: a result enum, never an exception (failures are data)."""

from __future__ import annotations

from enum import StrEnum

__all__ = ["Status"]


class Status(StrEnum):
    """Outcome of a simulation. ``OK`` means it walked until the requested end."""

    OK = "ok"
    FELL_BACK = "fell_back"        # the walker stopped or turned back (a model's FAIL event)
    NO_IMPACT = "no_impact"        # no step-ending event within the step time bound
    BAD_START = "bad_start"        # a start-check event not positive at a step's start
    SCUFFING = "scuffing"          # a contact other than the step-ending one (a FAIL event)
    NON_FINITE = "non_finite"      # a state became NaN or infinite
    LIFT_OFF = "lift_off"          # a contact force that must push turned to pull (FAIL)
    SOLVER_FAILED = "solver_failed"  # the integrator could not continue (step size underflow)
    CONSTRAINT_ERROR = "constraint_error"  # a model's step check (constraint drift, energy
    #                                        budget) left its tolerance (SolverOptions)
    STALLED = "stalled"            # a step used up its budget of integration steps
    IMPACT_PULLS = "impact_pulls"  # an impact's normal impulse would pull on the ground
    SINGULAR = "singular"          # the equations of motion became (near) singular
    PAINLEVE = "painleve"          # a sliding contact's normal force is not determined

    @property
    def ok(self) -> bool:
        return self is Status.OK
