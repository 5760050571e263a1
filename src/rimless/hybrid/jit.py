"""The decorator of every model's kernels: ``kernel`` (numba.njit with the project's options).

Kernels are compiled without numba's own on-disk cache: numba keys a cached function on its
own file only and would not notice a change in a module it calls (the generated terms). The
compiled engine of a model (``rimless.hybrid.compiled``) is the cached unit instead: its
generated module is named by a hash of every source, and it exports cached entry points of
the kernels for Python callers.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["interpreted", "kernel"]

_plain = threading.local()  # set while a model's kernels are loaded as plain Python


@contextmanager
def interpreted() -> Iterator[None]:
    """While a kernels module is imported inside: ``kernel`` leaves its functions plain
    Python (``rimless.hybrid.interpreted``: the reference engine on a machine that has not
    compiled them)."""
    before = getattr(_plain, "on", False)
    _plain.on = True
    try:
        yield
    finally:
        _plain.on = before


def kernel(f: Callable[..., Any] | None = None, *, inline: bool = False):
    """``numba.njit(error_model="numpy", nogil=True)``, with ``inline="always"`` for the small
    functions of the hot path (a call with many array arguments costs more than they do).
    Usable bare (``@kernel``) or with options (``@kernel(inline=True)``).

    An inlined kernel that takes the ``work`` tuple should take the arrays it needs from
    it in its first statement (``M, J = work[0], work[2]``): the tuple then dies in the
    entry block, where numba prunes its reference counting. Used later (in a branch, at the
    end), every array of the tuple is incref'd and decref'd atomically on every call: that
    made the first model's runs 1.7x slower (276 against 156 ns per right-hand side)."""
    if getattr(_plain, "on", False):
        return (lambda g: g) if f is None else f
    import numba

    opts: dict[str, Any] = dict(cache=False, error_model="numpy", nogil=True)
    if inline:
        opts["inline"] = "always"
    if f is None:
        return numba.njit(**opts)
    return numba.njit(**opts)(f)
