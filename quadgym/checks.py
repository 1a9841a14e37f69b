"""Input validation with error messages that name the parameter and its allowed range."""

from __future__ import annotations

import math
import numbers

__all__ = ["check_count", "check_range"]


def check_range(
    name: str,
    value: float,
    low: float,
    high: float,
    *,
    open_low: bool = True,
    open_high: bool = True,
) -> None:
    """Raise ``ValueError`` naming ``name`` unless ``value`` is a finite number in the range.

    The range is (low, high) by default; ``open_low=False`` / ``open_high=False`` close an end.
    """
    left = "(" if open_low else "["
    right = ")" if open_high else "]"
    allowed = f"{left}{low}, {high}{right}"
    if not isinstance(value, numbers.Real) or isinstance(value, bool) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number in {allowed}, got {value!r}")
    ok_low = value > low if open_low else value >= low
    ok_high = value < high if open_high else value <= high
    if not (ok_low and ok_high):
        raise ValueError(f"{name} must lie in {allowed}, got {value!r}")


def check_count(name: str, value, low: int) -> None:
    """Raise ``ValueError`` naming ``name`` unless ``value`` is an integer >= ``low``."""
    if not (isinstance(value, int) and value >= low):
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
