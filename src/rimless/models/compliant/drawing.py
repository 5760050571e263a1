"""The compliant wheel's drawing (``ModelSpec.geometry``): the walker in one state as named
polylines on the page, for any user interface that animates a model from its declaration.

The same picture as the wheel's own animation (``rimless.plotting.animation.scene``): every
leg from the hub to its ankle, the stance foot at its current radius r(theta) (Eq. 4) and
orientation th2, the other feet in their designed shape (radius r_d at the designed ankle
angle), each foot as the half of its circle from the ankle round the sole.
"""

from __future__ import annotations

import math

import numpy as np

from rimless.models.compliant.params import Params

__all__ = ["geometry"]

ARC_POINTS = 13  # points per drawn half foot circle


def geometry(p: Params, y: np.ndarray, walked: float) -> dict[str, np.ndarray]:
    """The drawing in state ``y`` (x right, y up, in m; ``walked`` is unused: the state
    holds the hub's position).

    In the slope frame (x downhill, z normal) the hub is at (x, z), leg j's ankle at
    (x - l sin a, z - l cos a) with a = th1 - j alpha, its foot circle's centre at the
    ankle - rr (sin t, cos t): the stance foot (j = 0) with rr = r(th1 - th2 - pi/2) and
    t = th2, the others with rr = r_d and t = a - pi/2 - th_d. Turned onto the page by
    the slope angle, downhill to the right.
    """
    # here, not at the top: layout compiles its kernels through numba at import, and the
    # model's spec (which names this function) must load without numba (a CLI refusal
    # stays instant)
    from rimless.models.compliant.layout import radius

    x, z, th1, th2 = (float(v) for v in y[:4])
    r, _ = radius(th1 - th2 - math.pi / 2, p.r1, p.r2)
    xs, zs = [x - 6.6 * p.l, x + 6.6 * p.l, x], [0.0, 0.0, z]
    spans = {"ground": (0, 2), "hub": (2, 3)}
    for j in range(p.legs):
        a = th1 - j * p.alpha
        ax, az = x - p.l * math.sin(a), z - p.l * math.cos(a)
        rr, t2 = (r, th2) if j == 0 else (p.rd, a - math.pi / 2 - p.th_d)
        cx, cz = ax - rr * math.sin(t2), az - rr * math.cos(t2)
        a0 = math.atan2(math.cos(t2), math.sin(t2))  # direction centre -> ankle
        ang = np.linspace(a0, a0 + math.pi, ARC_POINTS)
        n = len(xs)
        xs += [x, ax]
        zs += [z, az]
        spans[f"leg {j}"] = (n, n + 2)
        xs += list(cx + rr * np.cos(ang))
        zs += list(cz + rr * np.sin(ang))
        spans[f"foot {j}"] = (n + 2, n + 2 + ARC_POINTS)
    X, Z = np.asarray(xs), np.asarray(zs)
    c, s = math.cos(p.slope), math.sin(p.slope)
    page = np.column_stack((X * c + Z * s, -X * s + Z * c))
    return {name: page[a:b] for name, (a, b) in spans.items()}
