"""A model's kernels as plain Python: the reference engine with nothing to compile.

``kernels(spec)`` imports the model's kernels module once more, with every module the
compiled engine depends on (``compiled.engine_sources``: its cache key's files), while
``jit.kernel`` leaves functions undecorated (``jit.interpreted``). The result is the same
source run by the interpreter: the model's physics written once. The modules already
imported are put back afterwards, so the rest of the process keeps the compiled kernels.

The reference engine calls the kernels by the names of the compiled engine's entry points
(``flow``, ``event``, ``reset``, ...: the model contract), so ``Entry`` stands where the
compiled engine module would. Plain Python raises where numba's numpy error model gives
NaN or inf (``math.sqrt`` of a negative number, an overflow, a division of two Python
floats by zero); such a call is made again on the compiled entry point (it compiles then:
slow, and the same numbers as ``engine="scipy"``).
"""

from __future__ import annotations

import importlib
import sys
import threading
import types
from pathlib import Path
from typing import Any

import numpy as np

from rimless.hybrid import jit
from rimless.hybrid.spec import ModelSpec

__all__ = ["Entry", "kernels"]

_lock = threading.Lock()
_loaded: dict[int, tuple[ModelSpec, types.ModuleType | None]] = {}
# the names the reference engine calls (the compiled engine's entry points of the kernels)
ENTRY_POINTS = ("flow", "event", "event_enabled", "note_point", "note_marker", "on_root",
                "reset", "restart", "step_begin", "step_check", "step_end", "step_length",
                "make_work")
_ARITHMETIC = (ArithmeticError, ValueError)  # ZeroDivision, Overflow; math domain errors
# the entry points that add to their arguments (the rest write outputs whole)
_ACCUMULATING = frozenset(("note_point", "note_marker", "on_root", "reset", "restart",
                           "step_begin", "step_check", "step_end"))


def _arrays(args: tuple) -> list[np.ndarray]:
    out: list[np.ndarray] = []
    for a in args:
        if isinstance(a, np.ndarray):
            out.append(a)
        elif isinstance(a, tuple):
            out.extend(_arrays(a))
    return out


def kernels(spec: ModelSpec) -> types.ModuleType | None:
    """``spec``'s kernels module run as plain Python (memoized), or None when its kernels
    are not importable from a file (a model made at run time) or fail to import as plain
    Python (numba-only code at import): the compiled path only."""
    from rimless.hybrid import compiled

    got = _loaded.get(id(spec))
    if got is not None and got[0] is spec:
        return got[1]
    with _lock:
        spec.kernel_module()  # the compiled modules first: they are the ones put back
        kfile = compiled._kernels_file(spec)
        if kfile is None:
            return None
        files = set(compiled.engine_sources(spec, kfile)[2:])  # the template and jit.py: not
        names = [n for n, m in list(sys.modules.items())
                 if _file(m) in files or n == spec.kernels]
        saved = {n: sys.modules.pop(n) for n in names}
        parents = {n: getattr(sys.modules.get(n.rpartition(".")[0]), n.rpartition(".")[2],
                              None) for n in names}
        module: types.ModuleType | None = None
        try:
            with jit.interpreted():
                module = importlib.import_module(spec.kernels)
        except Exception:  # noqa: BLE001  (kernels that only numba can run: the compiled path)
            module = None
        finally:
            for n in names:
                sys.modules.pop(n, None)
            sys.modules.update(saved)
            for n, m in parents.items():
                parent = sys.modules.get(n.rpartition(".")[0])
                if parent is not None and m is not None:
                    setattr(parent, n.rpartition(".")[2], m)
        _loaded[id(spec)] = (spec, module)  # None: not loadable as plain Python
        return module


def _file(m: Any) -> Path | None:
    f = getattr(m, "__file__", None)
    try:
        return Path(f).resolve() if f else None
    except (OSError, TypeError):
        return None


class Entry:
    """The entry points of ``spec``'s kernels as plain Python (``kernels``), each retried on
    the compiled engine's entry point where plain Python raises: an arithmetic error for
    that call, any other error (code only numba runs) for every call after it too."""

    def __init__(self, spec: ModelSpec, module: types.ModuleType):
        self._spec = spec
        self._compiled: Any = None
        for name in ENTRY_POINTS:
            setattr(self, name, self._guarded(name, getattr(module, name)))

    def _guarded(self, name: str, f: Any) -> Any:
        keeps = name in _ACCUMULATING

        def call(*args: Any) -> Any:
            if self._compiled is not None:
                return getattr(self._compiled, name)(*args)
            # an accumulating kernel's arrays as they were, for a retry after a partial update
            before = [(a, a.copy()) for a in _arrays(args)] if keeps else []
            try:
                return f(*args)
            except Exception as exc:
                from rimless.hybrid.compiled import engine

                for a, copy in before:
                    a[...] = copy
                eng = engine(self._spec)
                if not isinstance(exc, _ARITHMETIC):
                    # not numba's error model but code plain Python cannot run (a model's
                    # numba-only construct): every later call on the compiled kernels too
                    self._compiled = eng
                return getattr(eng, name)(*args)

        call.__name__ = name
        return call
