"""A row of the validation report: what is compared, the two figures, the tolerance, the verdict.

The verdict of a row is one of :data:`STATUSES`:

* ``"pass"``: the tool's figure and the reference agree within the stated tolerance;
* ``"fail"``: they do not (``mbs-jitter validate`` then exits with status 1);
* ``"not reproduced"``: a finding of the paper the tool does not reproduce, with the reason the
  calibration record gives; an explained difference of the model, not a failure of the tool;
* ``"not run"``: the comparison could not run here (its data are absent), with the reason.

Only ``"fail"`` fails the report (:data:`FAILING`); the two explained verdicts need a reason.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Row", "STATUSES", "FAILING", "relative_difference", "within"]

#: the verdicts a row can carry
STATUSES = ("pass", "fail", "not reproduced", "not run")
#: the verdicts that fail the report (exit status 1)
FAILING = ("fail",)


@dataclass(frozen=True)
class Row:
    """One comparison of the report.

    Attributes
    ----------
    area : str
        the report's section (e.g. ``"finite elements"``).
    compared : str
        what is compared, in words.
    tool : float or str
        the tool's figure (a number in ``unit``, or words for a finding).
    reference : float or str
        the independent reference's figure, in the same unit.
    unit : str
        the unit of both figures (``"-"``: dimensionless).
    tolerance : str
        the tolerance in words (e.g. ``"relative 5e-3"``).
    status : str
        one of :data:`STATUSES`.
    held_by : tuple of str
        the project's tests or benchmarks holding the same comparison, as ``path::name``.
    source : str
        where the reference comes from (formula, printed value, other method).
    reason : str
        why a row is ``"not reproduced"`` or ``"not run"`` (empty for the others).
    """

    area: str
    compared: str
    tool: float | str
    reference: float | str
    unit: str
    tolerance: str
    status: str
    held_by: tuple[str, ...]
    source: str
    reason: str = ""

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"row {self.compared!r}: status {self.status!r} is not one of {STATUSES}")
        if self.status in ("not reproduced", "not run") and not self.reason.strip():
            raise ValueError(f"row {self.compared!r}: a {self.status!r} row needs its reason")
        object.__setattr__(self, "held_by", tuple(self.held_by))
        for name in ("tool", "reference"):
            v = getattr(self, name)
            if isinstance(v, (np.floating, np.integer)):
                object.__setattr__(self, name, v.item())

    @property
    def failed(self) -> bool:
        """The row fails the report."""
        return self.status in FAILING

    def to_dict(self) -> dict[str, Any]:
        """The row as JSON data (the entries of ``validation.json``'s ``rows``).

        Returns
        -------
        dict
            every field by its name.
        """
        return {"area": self.area, "compared": self.compared, "tool": self.tool, "reference": self.reference,
                "unit": self.unit, "tolerance": self.tolerance, "status": self.status,
                "held_by": list(self.held_by), "source": self.source, "reason": self.reason}


def relative_difference(tool: Any, reference: Any) -> float:
    """Largest ``|tool - reference| / |reference|`` over the entries (an exact zero reference: ``|tool|``).

    Parameters
    ----------
    tool, reference : array_like
        figures of the same shape.

    Returns
    -------
    float
        the largest relative difference.
    """
    a, b = np.asarray(tool, float), np.asarray(reference, float)
    if a.shape != b.shape:
        raise ValueError(f"shapes differ: {a.shape} against {b.shape}")
    d = np.abs(a - b)
    scale = np.abs(b)
    rel = np.where(scale > 0.0, d / np.where(scale > 0.0, scale, 1.0), d)
    return float(np.max(rel)) if rel.size else 0.0


def within(value: float, bound: float) -> str:
    """``"pass"`` when ``value <= bound`` (both finite), else ``"fail"``.

    Parameters
    ----------
    value : float
        the measured difference.
    bound : float
        its tolerance.

    Returns
    -------
    str
        the verdict.
    """
    return "pass" if math.isfinite(value) and math.isfinite(bound) and value <= bound else "fail"

