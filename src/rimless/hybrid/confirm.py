"""What the engine asks of a gait confirmation, which its caller passes in.

The engine classifies a run's tail (``period.py``); confirming that class by shooting is the
analysis layer's (``rimless.analysis.SHOOTING``, which ``rimless.simulate`` and
``rimless.simulate_batch`` pass). ``simulate(..., confirm=)`` and ``simulate_batch(...,
confirm=)`` take any object with the two methods of ``Confirmation``: this layer imports
nothing above it and keeps no registry of confirmations.

The same holds for the chaos test that alone makes a settled tail ``aperiodic``
(``ChaosTest``; ``rimless.analysis.LYAPUNOV``, the largest Lyapunov exponent of the model's
step map, which ``rimless.simulate`` and ``rimless.simulate_batch`` pass as ``chaos=``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from rimless.hybrid.params import ParameterError

if TYPE_CHECKING:
    import numpy as np

    from rimless.hybrid.period import GaitClass
    from rimless.hybrid.spec import ModelSpec

__all__ = ["ChaosTest", "Confirmation", "check_chaos", "check_confirmation", "judge_tails"]


@runtime_checkable
class Confirmation(Protocol):
    """A gait confirmation: ``gait`` for one run, ``gaits`` for a batch.

    ``tail_tol``: the scale to which the tails are known, the larger of the classifier's
    ``tol`` and the run's ``rtol`` and ``atol``."""

    def gait(self, spec: ModelSpec, params: Any, gait: GaitClass, sections: np.ndarray, *,
             tail_tol: float) -> GaitClass:
        """The confirmed ``gait`` of one run of ``params`` (``sections``: its post-impact
        section states, oldest first)."""
        ...

    def gaits(self, spec: ModelSpec, points: Sequence[Any],
              gaits: Sequence[GaitClass | None], tails: np.ndarray, workers: int | None, *,
              tail_tol: float) -> list[GaitClass | None]:
        """The confirmed gait of each of ``points`` (``tails[i]``: its last section
        states, points x steps x section, NaN-padded at the front; None: a failed run)."""
        ...


@runtime_checkable
class ChaosTest(Protocol):
    """A chaos test: the largest Lyapunov exponent of a model's step map from a section."""

    def exponent(self, spec: ModelSpec, params: Any, section: np.ndarray
                 ) -> tuple[float, float, str]:
        """(exponent, standard error [per step], why not): NaN, NaN and the reason where the
        test cannot run (the walker falls during it), else the reason is ""."""
        ...


def check_chaos(chaos: Any) -> ChaosTest | None:
    """``chaos`` when it is None or a ``ChaosTest``, else ParameterError."""
    if chaos is None or isinstance(chaos, ChaosTest):
        return chaos
    raise ParameterError(f"chaos: expected a chaos test (an object with the method exponent, "
                         f"e.g. rimless.analysis.LYAPUNOV) or None, received "
                         f"{type(chaos).__name__}")


def judge_tails(chaos: ChaosTest | None, spec: ModelSpec, points: Sequence[Any],
                gaits: Sequence[GaitClass | None], last_sections: np.ndarray,
                workers: int | None = None) -> list[GaitClass | None]:
    """Every settled gait judged by ``chaos`` from its last section (``judge_chaos``), in
    ``workers`` threads (a compiled step map releases the GIL); without a test they stay
    ``not_converged``. ``last_sections[i]``: the last post-impact section of point i."""
    from concurrent.futures import ThreadPoolExecutor

    from rimless.hybrid.period import judge_chaos

    out = list(gaits)
    todo = [i for i, g in enumerate(out) if g is not None and g.settled]
    if chaos is None or not todo:
        return out

    def one(i: int) -> GaitClass:
        g = out[i]
        assert g is not None  # chosen above
        lam, se, why = chaos.exponent(spec, points[i], last_sections[i])
        return judge_chaos(g, lam, se, why)

    n = max(1, min(len(todo), workers or 1))
    with ThreadPoolExecutor(max_workers=n) as ex:
        for i, g in zip(todo, ex.map(one, todo)):
            out[i] = g
    return out


def check_confirmation(confirm: Any) -> Confirmation | None:
    """``confirm`` when it is None or a ``Confirmation``, else ParameterError."""
    if confirm is None or isinstance(confirm, Confirmation):
        return confirm
    raise ParameterError(f"confirm: expected a confirmation (an object with the methods gait "
                         f"and gaits, e.g. rimless.analysis.SHOOTING) or None, received "
                         f"{type(confirm).__name__}")


def not_confirmed_here(where: str) -> ParameterError:
    """The error for ``period.confirm=True`` without a confirmation passed in."""
    return ParameterError(f"period: confirm=True asks for confirmation by shooting, which "
                          f"{where} does not do by itself; pass confirm= (e.g. "
                          f"rimless.analysis.SHOOTING) or call rimless.{where.split('.')[-1]}")
