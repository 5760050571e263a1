"""``simulate`` and ``simulate_batch`` with their gaits confirmed by shooting and chaos tested.

They are the package's ``rimless.simulate`` and ``rimless.simulate_batch``.

The engine layer (``rimless.hybrid``) classifies a run's tail and confirms it only by a
confirmation its caller passes in (``rimless.hybrid.confirm.Confirmation``); ``SHOOTING``
is the one of this layer (``confirm_gait`` / ``confirm_gaits`` on the model's
``StepMap``), and the two functions here are the engine's with it passed. Likewise the
engine calls a settled tail ``aperiodic`` only through a chaos test passed in
(``rimless.hybrid.confirm.ChaosTest``); ``LYAPUNOV`` is this layer's (the largest Lyapunov
exponent of the model's ``StepMap``, QR method, ``lyapunov_spectrum``). What they return is
the engine's: the same numbers, the same gaits.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from rimless.analysis.orbits import confirm_gait, confirm_gaits
from rimless.analysis.stepmap import CONFIRM_SOLVER, StepMap
from rimless.hybrid import batch as _batch
from rimless.hybrid import simulate as _simulate
from rimless.hybrid.confirm import ChaosTest, Confirmation
from rimless.hybrid.options import PeriodOptions, SolverOptions
from rimless.hybrid.spec import ModelSpec

if TYPE_CHECKING:
    from rimless.hybrid.period import GaitClass
    from rimless.hybrid.result import BatchResult, SimResult

__all__ = ["Lyapunov", "LYAPUNOV", "Shooting", "SHOOTING", "simulate", "simulate_batch"]


class Shooting:
    """The confirmation by shooting, as the engine takes it (``Confirmation``).

    Newton on P^p at the analysis tolerances (``confirm_gait``; a batch's points in
    ``workers`` threads, ``confirm_gaits``). Holds nothing: ``SHOOTING`` is the one
    instance.
    """

    def gait(self, spec: ModelSpec, params: Any, gait: GaitClass, sections: np.ndarray, *,
             tail_tol: float) -> GaitClass:
        """Confirm one run's gait (``confirm_gait`` on the model's ``StepMap``)."""
        return confirm_gait(StepMap(params, spec, CONFIRM_SOLVER), gait, sections,
                            tail_tol=tail_tol)

    def gaits(self, spec: ModelSpec, points: Sequence[Any],
              gaits: Sequence[GaitClass | None], tails: np.ndarray, workers: int | None, *,
              tail_tol: float) -> list[GaitClass | None]:
        """Confirm a batch's gaits (``confirm_gaits``, in ``workers`` threads)."""
        return confirm_gaits(points, gaits, tails, workers, tail_tol=tail_tol, model=spec)

    def __repr__(self) -> str:
        return "rimless.analysis.SHOOTING"


SHOOTING = Shooting()


class Lyapunov:
    """The chaos test, as the engine takes it (``ChaosTest``).

    The largest Lyapunov exponent of the model's ``StepMap`` (its analysis tolerances, exact
    Jacobians: ``lyapunov_spectrum``) over ``steps`` steps after ``transient`` steps, started
    on the tail's last section, with its batch-means standard error; the engine's
    ``judge_chaos`` calls the tail chaotic when it is above 0 by more than ``Z_CHAOS``
    errors. ``steps``: 500, twenty times the classifier's window, so that a tail that
    passed the window by chance is followed well past it; ``transient``: 50 steps for the QR
    frame to align (the tail has already settled). About 1.5 s per tail for the compliant
    wheel.
    """

    def __init__(self, steps: int = 500, transient: int = 50) -> None:
        self.steps, self.transient = int(steps), int(transient)

    def exponent(self, spec: ModelSpec, params: Any, section: np.ndarray
                 ) -> tuple[float, float, str]:
        """(largest exponent, its standard error, "") or (NaN, NaN, why).

        ``why`` is "<status>: <reason>" where the walker fails on the way.
        """
        import numba

        from rimless.analysis.lyapunov import lyapunov_spectrum
        from rimless.analysis.stepmap import MapFailure

        numba.set_num_threads(1)  # one tail a thread
        sec = np.asarray(section, dtype=float)
        if not np.all(np.isfinite(sec)):
            return float("nan"), float("nan"), "no finite last section"
        try:
            sp = lyapunov_spectrum(StepMap(params, spec), sec, self.steps, self.transient)
        except MapFailure as exc:
            return float("nan"), float("nan"), str(exc)  # "<status>: <reason>"
        return sp.largest, float(sp.stderr[0]), ""

    def __repr__(self) -> str:
        return f"rimless.analysis.Lyapunov(steps={self.steps}, transient={self.transient})"


LYAPUNOV = Lyapunov()


def simulate(params: Any = None, t_end: float = 30.0, *, model: ModelSpec | str | None = None,
             engine: str = "auto", solver: SolverOptions | None = None,
             period: PeriodOptions | None = None, y0: np.ndarray | None = None,
             initial_rate: float | None = None, dense: float | None = None,
             confirm: Confirmation | None = SHOOTING,
             chaos: ChaosTest | None = LYAPUNOV) -> SimResult:
    """Simulate a walker for ``t_end``, its gait confirmed by shooting.

    ``rimless.hybrid.simulate.simulate``, whose docstring says what every argument does,
    with ``confirm`` (default ``SHOOTING``) unless ``period.confirm`` is False, and
    ``chaos`` (default ``LYAPUNOV``: a settled tail is ``aperiodic`` only when chaotic).
    """
    return _simulate.simulate(params, t_end, model=model, engine=engine, solver=solver,
                              period=period, y0=y0, initial_rate=initial_rate, dense=dense,
                              confirm=confirm, chaos=chaos)


def simulate_batch(points: Sequence[Any] | Mapping[str, Iterable[Any]], t_end: float = 30.0,
                   *, base: Any = None, model: ModelSpec | str | None = None,
                   solver: SolverOptions | None = None, period: PeriodOptions | None = None,
                   n_last: int = 8, initial_rate: float | None = None,
                   y0: np.ndarray | None = None, workers: int | None = None,
                   chunk_size: int = 64, progress: bool = False,
                   confirm: Confirmation | None = SHOOTING,
                   chaos: ChaosTest | None = LYAPUNOV) -> BatchResult:
    """Simulate every point on all cores, the gaits confirmed by shooting when asked.

    ``rimless.hybrid.batch.simulate_batch``, whose docstring says what every argument does
    and what it returns; with ``period.confirm`` (off by default) every periodic or
    not-converged point is confirmed by shooting (``confirm``, default ``SHOOTING``, in
    ``workers`` threads); every settled tail is chaos tested (``chaos``, default
    ``LYAPUNOV``: ``aperiodic`` only when chaotic, else ``not_converged``).
    """
    return _batch.simulate_batch(points, t_end, base=base, model=model, solver=solver,
                                 period=period, n_last=n_last, initial_rate=initial_rate,
                                 y0=y0, workers=workers, chunk_size=chunk_size,
                                 progress=progress, confirm=confirm, chaos=chaos)
