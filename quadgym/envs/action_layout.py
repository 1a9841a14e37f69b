"""What a footfall env's action means, as data: its entries in order, with units and ranges.

An :class:`ActionLayout` is an ordered tuple of named entries (:class:`ActionEntry`), one
action component each. From it follow the action's size, the linear map of an action in
[-1, 1]^n onto the entries' ranges and back (:meth:`ActionLayout.values`,
:meth:`ActionLayout.action`), the check of a value against its range with a ``ValueError``
that names the entry, its range and its unit (:meth:`ActionLayout.check`), and the table in
the env's docstring (:meth:`ActionLayout.table`). :data:`quadgym.envs.gait_generator.
ASYMMETRIC_ACTION` is the layout of
:class:`~quadgym.envs.footfall_asymmetric_v0.FootfallAsymmetricEnv`'s actions and of the
:class:`~quadgym.envs.gait_generator.AsymmetricFootfallPattern` they stand for.

Units are the paper's normalised ones: lengths [l_B], time [T] (one stride), forces [m g].
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from quadgym.envs.legs import action_array
from quadgym.envs.observation import markdown_table

__all__ = ["ActionEntry", "ActionLayout"]


@dataclass(frozen=True)
class ActionEntry:
    """One action component: a named quantity with a unit and a range.

    Attributes:
        name: the pattern attribute it sets.
        meaning: what it is, as the env's docstring table shows it.
        unit: its unit (normalised: l_B, T, m g; "1" for ratios and weights; "l'_Hmax" or
            "l'_Fmax" for fractions of a leg's standing length).
        low, high: the range, low < high. The action component -1 maps onto ``low``, +1 onto
            ``high``, linearly.
        periodic: the entry is a phase, ``high`` the same value as ``low``: its values lie in
            [low, high), and the action component a maps onto ``origin`` + a (high - low) / 2,
            wrapped into the range (a = -1 and +1 are the same value, half a period from
            ``origin``).
        origin: a periodic entry's value at a = 0, in [low, high); ``None``: the middle of the
            range.
    """

    name: str
    meaning: str
    unit: str
    low: float
    high: float
    periodic: bool = False
    origin: float | None = None

    def __post_init__(self):
        if not self.low < self.high:
            raise ValueError(f"{self.name}: low must be < high, got {self.low}, {self.high}")
        if self.origin is not None and not (self.periodic and self.low <= self.origin < self.high):
            raise ValueError(f"{self.name}: origin must be a periodic entry's value in its range")

    @property
    def _origin(self) -> float:
        return (self.low + self.high) / 2.0 if self.origin is None else self.origin

    @property
    def range_text(self) -> str:
        """The range as the docstring table and the errors write it, e.g. ``[0, 1)``."""
        return f"[{self.low:g}, {self.high:g}{')' if self.periodic else ']'}"

    def value(self, a: float) -> float:
        """The value of action component ``a`` in [-1, 1]."""
        span = self.high - self.low
        if self.periodic:
            return self.low + (self._origin - self.low + a * span / 2.0) % span
        return self.low + (a + 1.0) / 2.0 * span

    def component(self, value: float) -> float:
        """The action component whose value is ``value`` (inverse of :meth:`value`), in
        [-1, 1] ([-1, 1) for a periodic entry)."""
        span = self.high - self.low
        if self.periodic:
            return 2.0 * (((value - self._origin) / span + 0.5) % 1.0 - 0.5)
        return 2.0 * (value - self.low) / span - 1.0

    def check(self, value: float) -> None:
        """Raise ``ValueError`` naming the entry, its range and unit unless ``value`` lies in
        the range (NaN never does)."""
        inside = self.low <= value < self.high if self.periodic else self.low <= value <= self.high
        if not inside:
            raise ValueError(
                f"{self.name} must be in {self.range_text} ({self.unit}), got {value!r}"
            )


@dataclass(frozen=True)
class ActionLayout:
    """The entries of an action, in order (see the module docstring)."""

    entries: tuple[ActionEntry, ...]

    def __post_init__(self):
        names = self.names
        if len(set(names)) != len(names):
            raise ValueError(f"entry names must be unique, got {names}")

    @property
    def names(self) -> tuple[str, ...]:
        """The entries' names, in order."""
        return tuple(e.name for e in self.entries)

    @property
    def size(self) -> int:
        """Number of action components."""
        return len(self.entries)

    def values(self, action) -> dict[str, float]:
        """Entry name -> value of an action in [-1, 1]^size (components outside are clipped);
        a shape other than (size,) raises ``ValueError``."""
        a = np.clip(action_array(action, self.size), -1.0, 1.0)
        return {e.name: e.value(float(c)) for e, c in zip(self.entries, a, strict=True)}

    def action(self, values: Mapping[str, float]) -> np.ndarray:
        """(size,) the action whose values are ``values`` (inverse of :meth:`values`)."""
        return np.array([e.component(values[e.name]) for e in self.entries])

    def check(self, values: Mapping[str, float]) -> None:
        """Raise ``ValueError`` for the first entry whose value is outside its range."""
        for e in self.entries:
            e.check(values[e.name])

    def table(self) -> str:
        """The entries as a Markdown table (Num, Name, Meaning, Range, its value at a = 0, Unit):
        the table of the env's docstring."""
        rows = [
            (str(k), e.name, e.meaning, e.range_text, f"{e.value(0.0):g}", e.unit)
            for k, e in enumerate(self.entries)
        ]
        return markdown_table(("Num", "Name", "Meaning", "Range", "a = 0", "Unit"), rows)
