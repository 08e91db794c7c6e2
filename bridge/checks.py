"""Validation of parameter values, shared by every dataclass of the problem and the solvers.

Each check names the owner and the field in its message (`Bridge.span must be > 0, got -1`),
so a bad value is traced to where it was given. Any real number type is accepted (Python
int and float, numpy scalars), never a bool.
"""
from __future__ import annotations

import math
import numbers


def is_real(value) -> bool:
    """Whether `value` is a real number (not a bool, not a string)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def real(owner: str, name: str, value, *, low: float | None = None, high: float | None = None,
         low_open: bool = False, high_open: bool = True, unit: str = "") -> float:
    """`value` as a finite float within [low, high) (ends open or closed as asked)."""
    interval = _interval(low, high, low_open, high_open)
    suffix = f" [{unit}]" if unit else ""
    if not is_real(value):
        raise ValueError(f"{owner}.{name} must be a number{interval}{suffix}, got {value!r}")
    if not math.isfinite(float(value)):
        raise ValueError(f"{owner}.{name} must be finite, got {value!r}")
    x = float(value)
    if low is not None and (x < low or (low_open and x == low)) \
            or high is not None and (x > high or (high_open and x == high)):
        raise ValueError(f"{owner}.{name} must be{interval}{suffix}, got {value!r}")
    return x


def positive(owner: str, name: str, value, unit: str = "") -> float:
    """A finite number > 0."""
    return real(owner, name, value, low=0.0, low_open=True, unit=unit)


def non_negative(owner: str, name: str, value, unit: str = "") -> float:
    """A finite number >= 0."""
    return real(owner, name, value, low=0.0, unit=unit)


def integer(owner: str, name: str, value, low: int, high: int | None = None) -> int:
    """An integer (any integral type, not a bool) in [low, high]."""
    span = f">= {low}" if high is None else f"in [{low}, {high}]"
    if not isinstance(value, numbers.Integral) or isinstance(value, bool) \
            or value < low or (high is not None and value > high):
        raise ValueError(f"{owner}.{name} must be an integer {span}, got {value!r}")
    return int(value)


def choice(owner: str, name: str, value, choices) -> str:
    """One of `choices`."""
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{owner}.{name} must be one of {tuple(choices)}, got {value!r}")
    return value


def flag(owner: str, name: str, value) -> bool:
    """True or False (a string such as "false" is refused, not read as truthy)."""
    if not isinstance(value, bool):
        raise ValueError(f"{owner}.{name} must be True or False, got {value!r}")
    return value


def _interval(low, high, low_open, high_open) -> str:
    if low is None and high is None:
        return ""
    if high is None:
        return f" {'>' if low_open else '>='} {low:g}"
    if low is None:
        return f" {'<' if high_open else '<='} {high:g}"
    return f" in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
