"""Period detection on the post-impact Poincare section."""

from __future__ import annotations

import numpy as np

from .options import PeriodOptions

__all__ = ["detect_period"]


def detect_period(t: np.ndarray, sections: np.ndarray,
                  opts: PeriodOptions = PeriodOptions()) -> tuple[int | None, str]:
    """Smallest p <= p_max with max_k |s_{k+p} - s_k| <= tol (1 + |s_k|), componentwise.

    ``t``: impact times of the steps, ``sections``: their post-impact section coordinates
    (n x d). Only steps with t >= transient count, and at least ``opts.steps_needed`` of
    them are required. Returns (period or None, reason).
    """
    s = np.asarray(sections, dtype=float)[np.asarray(t) >= opts.transient]
    n, need = s.shape[0], opts.steps_needed
    if n < need:
        return None, f"only {n} steps after the {opts.transient:g} s transient, {need} needed"
    for p in range(1, opts.p_max + 1):
        diff = np.abs(s[p:] - s[:-p])
        if np.all(diff <= opts.tol * (1.0 + np.abs(s[:-p]))):
            return p, f"period {p} over {n} steps after the transient"
    return None, f"no period <= {opts.p_max} within tolerance {opts.tol:g} over {n} steps"
