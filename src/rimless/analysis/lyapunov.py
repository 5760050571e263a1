"""The Lyapunov spectrum of a step map from its Jacobians along a trajectory (QR method).

With Q_0 = I and, at every step k, J_k = DP(s_k), J_k Q_{k-1} = Q_k R_k (QR, the diagonal of
R_k made positive), the exponents are

    lambda_i = (1/n) sum_{k=1..n} log R_k[i, i]      [per step],

in decreasing order (Benettin et al. 1980; Eckmann and Ruelle 1985). The Jacobians come
from the step map (``SectionMap.linearize`` asked for its accurate Jacobian, order 4:
exact for a ``StepMap`` unless it is told "differences", the variational equations of
``rimless.hybrid.tangent``; fourth-order differences for other maps), so the spectrum is
the section map's: d exponents for d section coordinates. Their sum is the mean log |det DP|, the
map's mean contraction of section volume. ``lyapunov_exponent`` (orbits) estimates the
largest one from two nearby trajectories instead: the two agree on a chaotic attractor to
their sampling error.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from rimless.analysis.orbits import MAX_LYAPUNOV_STEPS
from rimless.analysis.stepmap import (
    FD_STEP,
    MapFailure,
    SectionMap,
    StepMap,
    check_analysis,
    check_map,
)
from rimless.hybrid.params import ParameterError, bounded_int, real_in, section_point, short_repr

__all__ = ["LyapunovSpectrum", "lyapunov_spectrum", "lyapunov_scan", "BATCHES"]

BATCHES = 10  # blocks of the batch-means standard error


@dataclass(frozen=True)
class LyapunovSpectrum:
    """The Lyapunov spectrum of a step map along one trajectory.

    Attributes
    ----------
    exponents : ndarray
        The exponents [per step], decreasing.
    n : int
        Steps averaged, after ``transient`` steps.
    transient : int
        Steps discarded first.
    state : ndarray
        The section point the run ended on.
    stderr : ndarray
        The standard error of each exponent by batch means (``BATCHES`` consecutive blocks of
        the run: the block means of a chaotic trajectory are nearly independent when a block
        is much longer than the correlation time; an estimate of the sampling error, not a
        bound).
    """

    exponents: np.ndarray
    n: int
    transient: int
    state: np.ndarray
    stderr: np.ndarray

    @property
    def largest(self) -> float:
        """The largest exponent [per step]."""
        return float(self.exponents[0])

    def __repr__(self) -> str:
        ex = "[" + ", ".join(f"{x:.4g}" for x in np.ravel(self.exponents)) + "]"
        return f"LyapunovSpectrum(exponents={ex}, n={self.n}, transient={self.transient})"

    @property
    def kaplan_yorke(self) -> float:
        """The Kaplan-Yorke dimension j + sum_{i<=j} lambda_i / |lambda_{j+1}|.

        j is the largest index with a non-negative partial sum (0 when lambda_1 < 0).
        """
        csum = np.cumsum(self.exponents)
        j = int(np.sum(csum >= 0))
        if j == 0:
            return 0.0
        if j == len(self.exponents):
            return float(j)
        return j + float(csum[j - 1]) / abs(float(self.exponents[j]))


def lyapunov_spectrum(stepmap: SectionMap, s0: np.ndarray, n: int = 1000,
                      transient: int = 100, h: float = FD_STEP) -> LyapunovSpectrum:
    """The Lyapunov spectrum over n steps after ``transient`` steps from s0 (module docstring).

    Parameters
    ----------
    stepmap : SectionMap
        The map.
    s0 : ndarray
        The section point to start from.
    n : int
        Steps averaged, >= 2.
    transient : int
        Steps discarded first (the QR frame is carried through them).
    h : float
        The differences' step, for a map without exact Jacobians.

    Returns
    -------
    LyapunovSpectrum

    Raises
    ------
    MapFailure
        When the walker falls on the way.
    """
    check_map(stepmap)
    bounded_int("n", n, 2, MAX_LYAPUNOV_STEPS)
    bounded_int("transient", transient, 0, MAX_LYAPUNOV_STEPS)
    check_analysis(h=h)
    s = section_point("s0", s0, stepmap.dim, stepmap.coords)
    # the frame Q is carried through the transient too: it aligns with the Oseledets
    # directions there, and the averaged steps carry no start-up bias
    Q = np.eye(stepmap.dim)
    logs = np.empty((n, stepmap.dim))
    for k in range(-transient, n):
        s, J = stepmap.linearize(s, 1, h, order=4)  # the accurate one: exact for a StepMap
        Q, R = np.linalg.qr(J @ Q)
        d = np.diag(R)
        # the sign of R's diagonal is a choice of Q's column signs: make it positive
        Q = Q * np.where(d < 0, -1.0, 1.0)
        if k >= 0:
            with np.errstate(divide="ignore"):
                logs[k] = np.log(np.abs(d))  # -inf for a rank-deficient Jacobian: lambda = -inf
    lam = logs.mean(axis=0)
    b = min(BATCHES, n)
    blocks = np.array([x.mean(axis=0) for x in np.array_split(logs, b)])
    with np.errstate(invalid="ignore"):
        stderr = blocks.std(axis=0, ddof=1) / math.sqrt(b)
    order = np.argsort(-lam, kind="stable")  # QR keeps them sorted on average, not per run
    return LyapunovSpectrum(lam[order], n, transient, s, stderr[order])


def lyapunov_scan(param: str, values, *, base: Any = None, model: Any = None, n: int = 400,
                  transient: int = 100, workers: int | None = None):
    """The spectrum at every value of ``param``.

    The other parameters ``base``, of any model; each value from the last section of the
    model's brute-force run (``StepMap.guess``), one value per thread (``workers``, default
    numba's thread count; the compiled map releases the GIL). A DataFrame: the value,
    ``status`` (``ok`` or why not), the exponents ``lambda1`` .. ``lambda<d>``, their
    ``stderr1`` .., ``kaplan_yorke``.
    """
    import numba
    import pandas as pd

    from rimless import models

    spec = models.get(model if model is not None else
                      (base if base is not None else models.DEFAULT))
    base = spec.params_type() if base is None else base
    if not isinstance(param, str) or param not in type(base).field_names():
        raise ParameterError(f"param: expected one of {', '.join(type(base).field_names())}, "
                             f"received {short_repr(param)}")
    bounded_int("n", n, 2, MAX_LYAPUNOV_STEPS)
    bounded_int("transient", transient, 0, MAX_LYAPUNOV_STEPS)
    if workers is not None:
        bounded_int("workers", workers, 1, 4096)
    try:
        values = list(values)
    except TypeError:
        raise ParameterError(f"values: expected a sequence of numbers, received "
                             f"{short_repr(values)}") from None
    bounded_int("len(values)", len(values), 1, 10 ** 6)
    values = [real_in(param, v) for v in values]
    points = [base.replace(**{param: v}) for v in values]
    dim = len(spec.section)

    def one(i):
        numba.set_num_threads(1)  # one value a thread, its batches row by row
        row: dict[str, Any] = {param: values[i]}
        try:
            m = StepMap(points[i], spec)
            g, _ = m.guess()
            sp = lyapunov_spectrum(m, g, n, transient)
        except MapFailure as exc:
            row.update(status=exc.status.value, reason=exc.reason,
                       **{f"lambda{j + 1}": math.nan for j in range(dim)},
                       **{f"stderr{j + 1}": math.nan for j in range(dim)},
                       kaplan_yorke=math.nan)
            return row
        row.update(status="ok", reason="",
                   **{f"lambda{j + 1}": float(x) for j, x in enumerate(sp.exponents)},
                   **{f"stderr{j + 1}": float(x) for j, x in enumerate(sp.stderr)},
                   kaplan_yorke=sp.kaplan_yorke)
        return row

    k = numba.get_num_threads() if workers is None else int(workers)
    with ThreadPoolExecutor(max_workers=max(1, min(k, len(values) or 1))) as ex:
        return pd.DataFrame(list(ex.map(one, range(len(values)))))
