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
           "expect", "real_in", "flag", "progress_arg", "section_point"]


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
    if isinstance(v, int) and not isinstance(v, bool) and v.bit_length() > 4000 * 3.32:
        # the repr of an int beyond 4300 digits raises ValueError (int_max_str_digits)
        return (f"an integer of about {int(v.bit_length() * math.log10(2)) + 1} digits "
                "(too many characters to print)")
    try:
        text = repr(v)
    except Exception:  # noqa: BLE001 - a value whose repr fails is described by its type
        return f"a {type(v).__name__}"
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


def real_in(name: str, v: Any, lo: float | None = None, hi: float | None = None, *,
            lo_open: bool = False, hi_open: bool = False, unit: str = "",
            finite: bool = True) -> float:
    """``v`` as a float if it is a real number inside the stated range.

    Int or float, not bool, numpy scalars included; ParameterError naming ``name``
    otherwise.

    ``finite=False`` also accepts +inf where ``hi`` is None (a bound that may be absent).
    """
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    expected = ("a finite number" if finite else "a number") + (
        " " + " and ".join(parts) if parts else "") + unit
    ok = (isinstance(v, (int, float, np.integer, np.floating))
          and not isinstance(v, (bool, np.bool_)))
    f = math.nan
    if ok:
        try:
            f = float(v)
        except OverflowError:
            ok = False
    ok = ok and not math.isnan(f) and (math.isfinite(f) or (not finite and f == math.inf
                                                           and hi is None))
    if ok and lo is not None:
        ok = f > lo if lo_open else f >= lo
    if ok and hi is not None:
        ok = f < hi if hi_open else f <= hi
    if not ok:
        raise ParameterError(f"{name}: expected {expected}, received {short_repr(v)}")
    return f


def flag(name: str, v: Any) -> bool:
    """``v`` if it is True or False (numpy's bool too); ParameterError naming ``name``."""
    if not isinstance(v, (bool, np.bool_)):
        raise ParameterError(f"{name}: expected True or False, received {short_repr(v)}")
    return bool(v)


def progress_arg(v: Any) -> Any:
    """A ``progress`` argument: True, False, None or a callable."""
    if not (v is None or isinstance(v, (bool, np.bool_)) or callable(v)):
        raise ParameterError(f"progress: expected True, False or a callable, received "
                             f"{short_repr(v)}")
    return v


def section_point(name: str, v: Any, dim: int, coords: Any = ()) -> np.ndarray:
    """``v`` as a copy of a float64 vector of ``dim`` finite numbers."""
    try:
        with np.errstate(all="ignore"):
            s = np.array(v, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"{name}: expected {dim} numbers, received "
                             f"{short_repr(v)}") from None
    if s.shape != (dim,):
        what = f" {tuple(coords)}" if coords else ""
        raise ParameterError(f"{name}: expected {dim} section coordinates{what}, received "
                             f"shape {s.shape}")
    if not np.all(np.isfinite(s)):
        raise ParameterError(f"{name}: expected finite section coordinates, received {s}")
    return s


def bounded_int(name: str, v: Any, lo: int, hi: int, why: str = "") -> int:
    """``v`` as an int if it is an integer (numpy's too, not bool) in [lo, hi].

    ParameterError naming ``name`` otherwise.
    """
    if (isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer))
            or not lo <= v <= hi):
        raise ParameterError(f"{name}: expected an integer in [{lo}, {hi}]{why}, "
                             f"received {short_repr(v)}")
    return int(v)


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

    def check_derived(self, allow_inf: tuple[int, ...] = ()) -> None:
        """ParameterError unless the kernels' parameter vector is computable and finite.

        ``allow_inf``: the entries that may be +-inf (a friction coefficient).

        Each field can be finite while a product of them is not (l = 1e200 gives l^2 =
        inf; l = 5e-324 gives l^2 = 0 and a division by it): refused here, with the
        fields, rather than as an OverflowError or ZeroDivisionError later.
        """
        try:
            with np.errstate(over="raise", divide="raise", invalid="raise"):
                p = np.asarray(self.vector(), dtype=float)
        except (ArithmeticError, FloatingPointError, ValueError):
            p = np.array([math.nan])
        bad = ~np.isfinite(p)
        if allow_inf:
            bad[list(allow_inf)] &= ~np.isinf(p[list(allow_inf)])
        if bad.any():
            fields = ", ".join(f"{k}={short_repr(v)}" for k, v in
                               ((f.name, getattr(self, f.name))
                                for f in dataclasses.fields(self)))
            raise ParameterError(f"{type(self).__name__}: expected parameters whose derived "
                                 "quantities (the kernels' parameter vector) are finite, "
                                 f"received {fields}")
