"""What every job shares: frozen results with ``to_dict()``, and option errors that say what is allowed."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from mbs_io import fields_to_jsonable
from mbs_jitter.errors import InputError

__all__ = ["JobResult", "OptionError", "check_number", "check_choice"]


class OptionError(InputError):
    """An option of a job out of its allowed range: names the option, the value and what is allowed.

    Attributes
    ----------
    option : the option's name as the user typed it (e.g. ``"--duration-s"``).
    value : the value given.
    allowed : what is allowed, in words (e.g. ``"a number in (0, 1e5] s"``).
    """

    def __init__(self, option: str, value: Any, allowed: str):
        self.option, self.value, self.allowed = option, value, allowed
        super().__init__(f"{option} = {value!r}: must be {allowed}")


def check_number(option: str, value: float | int, *, low: float | None = None, high: float | None = None,
                 low_open: bool = False, high_open: bool = False, integer: bool = False, unit: str = "") -> None:
    """Raise :class:`OptionError` unless ``value`` is a finite number within the bounds.

    Parameters
    ----------
    option : the option's name for the message.
    value : the value to check.
    low, high : bounds (``None``: unbounded); ``low_open`` / ``high_open`` exclude them.
    integer : the value must be a whole number.
    unit : the unit, for the message.
    """
    lo = "-inf" if low is None else f"{low:g}"
    hi = "inf" if high is None else f"{high:g}"
    span = f"{'(' if low is None or low_open else '['}{lo}, {hi}{')' if high is None or high_open else ']'}"
    allowed = f"{'a whole number' if integer else 'a number'} in {span}{' ' + unit if unit else ''}"
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    ok = ok and math.isfinite(float(value))
    if ok and integer:
        ok = float(value) == int(value)
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if ok and high is not None:
        ok = value < high if high_open else value <= high
    if not ok:
        raise OptionError(option, value, allowed)


def check_choice(option: str, value: Any, choices: tuple) -> None:
    """Raise :class:`OptionError` unless ``value`` is one of ``choices``."""
    if value not in choices:
        raise OptionError(option, value, "one of " + ", ".join(repr(c) for c in choices))


@dataclasses.dataclass(frozen=True)
class JobResult:
    """Base of the jobs' results: frozen, every field plain data or a result, SI units in the names.

    :meth:`to_dict` is the JSON of ``--json`` and of the report; a subclass whose JSON differs
    from its fields (derived entries, renamed keys) overrides it.
    """

    def to_dict(self) -> dict[str, Any]:
        """The result as plain JSON data (numpy values converted, nested results expanded)."""
        return fields_to_jsonable(self)
