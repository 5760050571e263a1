"""Step maps on the post-impact Poincare section: the analysis layer's only view of a model.

A step map takes section coordinates s and returns the section after one (or n) steps,
with a status. The compliant wheel's map runs on the fast engine at the analysis
tolerances (rtol = atol = 1e-10: finite differences need a map that is smooth to well
below their step); the rigid rimless wheel's map runs on the generic reference simulator.
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

from rimless.models.compliant.model import SPEC as COMPLIANT, state_from_section
from rimless.models.rigid.model import RigidParams, RigidRimlessWheel
from rimless.hybrid.params import ParameterError
from rimless.models.compliant.params import Params
from rimless.hybrid.status import Status
from rimless.hybrid.options import PeriodOptions, SolverOptions

__all__ = ["StepMap", "MapResult", "MapFailure", "CompliantStepMap", "RigidStepMap",
           "ANALYSIS_SOLVER"]

ANALYSIS_SOLVER = SolverOptions(rtol=1e-10, atol=1e-10)


class MapFailure(RuntimeError):
    """The map could not be applied (the walker fell, scuffed, ...): carries the status."""

    def __init__(self, status: Status, reason: str):
        super().__init__(f"{status.value}: {reason}")
        self.status, self.reason = status, reason


@dataclass(frozen=True)
class MapResult:
    """``states[k]``: the section after step k+1; ``step_period[k]`` [s]; ``records``: the
    per-step records of the underlying simulation (phase times, forces, ...)."""

    states: np.ndarray
    status: Status
    reason: str
    step_period: np.ndarray
    records: Any = None

    @property
    def ok(self) -> bool:
        return self.status is Status.OK


class StepMap(ABC):
    """P: section -> section. Subclasses set ``dim``, ``coords`` and ``params``."""

    dim: int
    coords: tuple[str, ...]
    params: Any

    @abstractmethod
    def iterate(self, s: np.ndarray, n: int = 1) -> MapResult:
        """Apply the map n times from s; a failing step ends early with its status."""

    @abstractmethod
    def with_params(self, params: Any) -> "StepMap":
        """The same map for other parameters."""

    def with_param(self, name: str, value: float) -> "StepMap":
        if name not in type(self.params).field_names():
            raise ParameterError(f"param: expected one of {', '.join(type(self.params).field_names())}, "
                                 f"received {name!r}")
        return self.with_params(self.params.replace(**{name: value}))

    def __call__(self, s: np.ndarray, n: int = 1) -> np.ndarray:
        """P^n(s); raises MapFailure when a step fails."""
        r = self.iterate(s, n)
        if not r.ok:
            raise MapFailure(r.status, r.reason)
        return r.states[-1]

    @abstractmethod
    def guess(self, period: int | None = None) -> tuple[np.ndarray, int | None]:
        """A starting point for orbit searches: the section after a brute-force run from
        the model's default initial condition, with the period it detected."""


class CompliantStepMap(StepMap):
    """The compliant-foot wheel's step map on (th1+, th1dot+, th2dot+), fast engine."""

    dim = 3
    coords = ("th1", "th1d", "th2d")

    def __init__(self, params: Params | None = None, solver: SolverOptions = ANALYSIS_SOLVER):
        self.params = Params() if params is None else params
        self.solver = solver

    def with_params(self, params: Params) -> "CompliantStepMap":
        return CompliantStepMap(params, self.solver)

    def full_state(self, s: np.ndarray) -> np.ndarray:
        """Post-impact state from the section: the new foot at rd on the ground
        (th2 = th1 - pi/2 - th_d) and (xd, zd) from J qd = 0; x = 0 (cyclic)."""
        return state_from_section(self.params, s)

    def iterate(self, s: np.ndarray, n: int = 1) -> MapResult:
        from rimless.hybrid.compiled import status_of
        from rimless.hybrid.fast import pack_solver, reason_for, records_from, run_engine

        bound = n * self.solver.max_step_time
        # the map's solver (tolerances, checks, budgets) with a step budget of n; the
        # transient equals t_end so the run is never extended
        S = pack_solver(dataclasses.replace(self.solver, max_steps=n),
                        PeriodOptions(transient=bound), bound, None)
        y0 = self.full_state(s)
        st, end, fe, tf, m, grec, rec, *_, fail_t, _ = run_engine(COMPLIANT, self.params, y0, S)
        status = status_of(st)
        steps = records_from(COMPLIANT, grec, rec)
        if status is Status.OK and m < n:
            status = Status.NO_IMPACT
        reason = reason_for(COMPLIANT, status, end, fe, tf, fail_t, bound, self.solver)
        return MapResult(steps.section, status, reason, steps.step_period, steps)

    def brute_force(self, t_end: float = 30.0, solver: SolverOptions | None = None,
                    options: PeriodOptions | None = None):
        """The brute-force run from the paper's start (``simulate``, extended while its tail
        contracts, never confirmed: the caller shoots)."""
        from rimless.hybrid.simulate import simulate

        options = PeriodOptions() if options is None else options
        return simulate(self.params, t_end, solver=solver,
                        period=dataclasses.replace(options, confirm=False))

    def guess(self, period: int | None = None) -> tuple[np.ndarray, int | None]:
        """The last section of a 30 s brute-force run and the period its tail has or
        converges to (``GaitClass.candidate``; None for an aperiodic run)."""
        r = self.brute_force()
        if r.steps.n == 0:
            raise MapFailure(r.status, r.reason)
        return r.steps.section[-1].copy(), (r.gait.candidate if r.gait is not None else None)


class RigidStepMap(StepMap):
    """The rigid rimless wheel's stride map on thd+, on the generic reference simulator."""

    dim = 1
    coords = ("thd",)

    def __init__(self, params: RigidParams | None = None,
                 solver: SolverOptions = SolverOptions(rtol=1e-12, atol=1e-12)):
        self.params = RigidParams() if params is None else params
        self.solver = solver
        self.model = RigidRimlessWheel(self.params)

    def with_params(self, params: RigidParams) -> "RigidStepMap":
        return RigidStepMap(params, self.solver)

    def iterate(self, s: np.ndarray, n: int = 1) -> MapResult:
        from rimless.hybrid.reference import run_reference

        bound = n * self.solver.max_step_time
        solver = dataclasses.replace(self.solver, max_steps=n)
        r = run_reference(self.model, self.model.state_from_section(s), bound, solver,
                          PeriodOptions(transient=bound))
        status = r.status if (r.status is not Status.OK or r.steps.n == n) else Status.NO_IMPACT
        return MapResult(r.steps.section, status, r.reason, r.steps.step_period, r.steps)

    def guess(self, period: int | None = None) -> tuple[np.ndarray, int | None]:
        """40 strides from thd+ = 3 rad/s (the stride map contracts; it has period 1)."""
        r = self.iterate(np.array([3.0]), 40)
        if not r.ok:
            raise MapFailure(r.status, r.reason)
        return r.states[-1].copy(), 1
