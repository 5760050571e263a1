"""Validation at the boundary and the base of every model's parameter dataclass.

Each check says what it expected and what it received, naming the field.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any, ClassVar, Self

import numpy as np

__all__ = ["ParameterError", "ParamsBase", "finite_real", "positive_real", "bounded_int",
           "expect"]


class ParameterError(ValueError):
    """Bad input: the message says what was expected and what was received."""


def expect(ok: bool, name: str, expected: str, received: Any) -> None:
    """Raise ParameterError naming ``name`` unless ``ok``.

    The message reads ``name: expected <expected>, received <repr of received>``.
    """
    if not ok:
        raise ParameterError(f"{name}: expected {expected}, received {received!r}")


def short_repr(v: Any) -> str:
    """The repr of a received value, cut short (a huge integer has ~10^5 digits)."""
    text = repr(v)
    return text if len(text) <= 60 else text[:40] + f"... ({len(text)} characters)"


def finite_real(name: str, v: Any, expected: str = "a finite number") -> float:
    """``v`` as a float if it is a real number (int or float, not bool) with a finite float value.

    ParameterError naming ``name`` otherwise (strings, None, huge ints).
    """
    ok = isinstance(v, (int, float)) and not isinstance(v, bool)
    if ok:
        try:
            f = float(v)
        except OverflowError:
            ok = False
        else:
            ok = math.isfinite(f)
    if not ok:
        raise ParameterError(f"{name}: expected {expected}, received {short_repr(v)}")
    return f


def positive_real(name: str, v: Any, unit: str = "") -> float:
    """``v`` as a float if it is a finite real number > 0.

    ParameterError naming ``name`` otherwise; ``unit`` names its unit in the message
    (e.g. " [s]").
    """
    f = finite_real(name, v, f"a finite number > 0{unit}")
    if f <= 0:
        raise ParameterError(f"{name}: expected a finite number > 0{unit}, received {v!r}")
    return f


def bounded_int(name: str, v: Any, lo: int, hi: int, why: str = "") -> int:
    """``v`` if it is an int (not bool) in [lo, hi]; ParameterError naming ``name``."""
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise ParameterError(f"{name}: expected an integer in [{lo}, {hi}]{why}, "
                             f"received {short_repr(v)}")
    return v


class ParamsBase:
    """What the analysis needs of any frozen parameter dataclass.

    Copies with changes, the field names, and a plain dict.
    """

    # Set by @dataclass on every subclass; declared so that type checkers see a dataclass.
    __dataclass_fields__: ClassVar[dict[str, Any]]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Cache a subclass's own ``vector`` on each (frozen) object.

        The step map and the batches ask for it per row (4 us each for the compliant
        wheel, some 70,000 times in a 100-point continuation). Each call returns a copy, so
        that a caller that writes into it cannot change the object's.
        """
        super().__init_subclass__(**kwargs)
        compute = cls.__dict__.get("vector")
        if compute is None or getattr(compute, "_cached", False):
            return

        @functools.wraps(compute)
        def vector(self: Any) -> np.ndarray:
            v = self.__dict__.get("_vector_cache")
            if v is None:
                v = compute(self)
                object.__setattr__(self, "_vector_cache", v)  # frozen: not a field
            return v.copy()

        vector._cached = True  # type: ignore[attr-defined]
        cls.vector = vector  # type: ignore[method-assign]

    def replace(self, **changes: Any) -> Self:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict, name -> value."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """The names of the fields, in order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    def vector(self) -> np.ndarray:
        """The model kernels' runtime parameter vector p.

        float64, its layout the kernels' ``P_*`` constants. Every model's params class
        defines it.
        """
        raise NotImplementedError(f"{type(self).__name__}.vector")
