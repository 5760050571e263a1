"""The decorator of every model's kernels (the contract's ``rimless.hybrid.jit.kernel``).

Placeholder until the compiled engine lands: plain ``numba.njit`` with the engine's
error model (IEEE results, no exceptions), callable from Python (the scipy engine calls
the kernels directly) and inlinable into a compiled loop.
"""

from __future__ import annotations

import numba

__all__ = ["kernel"]


def kernel(f):
    return numba.njit(error_model="numpy", nogil=True)(f)
