"""The shapes the results share: a figure per axis and the pointing requirements.

:class:`PerAxis` holds one value per hub axis ``x``, ``y``, ``z`` (a float in rad, or a frozen part
such as a campaign's distribution); :class:`Requirements` the APE and RPE requirements [rad] and
the axes they apply to. The budget (:mod:`mbs_jitter.budget.closed_loop`, :mod:`mbs_jitter.jobs.budget`)
and the campaign (:mod:`mbs_jitter.campaign`) build their results from these two; their
``to_dict()`` is plain JSON data (:func:`mbs_io.to_jsonable`).

It imports only :mod:`mbs_io`: the campaign's statistics use it without loading the linear
model's toolkit.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from mbs_io import to_jsonable

__all__ = ["AXES", "PerAxis", "Requirements"]

#: the hub axes x_b, y_b, z_b, in the order of every per-axis record
AXES: tuple[str, str, str] = ("x", "y", "z")

T = TypeVar("T")


@dataclass(frozen=True)
class PerAxis(Generic[T]):
    """One value per hub axis x_b, y_b, z_b (the unit is in the name of the field that holds it).

    ``p["y"]`` reads an axis and ``keys()``, ``values()``, ``items()`` and ``dict(p)`` read it as
    the mapping ``{"x": .., "y": .., "z": ..}``; :meth:`to_dict` gives that mapping as JSON data
    (nested parts expanded).

    Attributes
    ----------
    x, y, z : float or result part
        the value about x_b, y_b, z_b.
    """

    x: T
    y: T
    z: T

    @classmethod
    def of(cls, values: Mapping[str, Any], convert: Callable[[Any], Any] = float) -> "PerAxis[Any]":
        """From a mapping with the keys ``x``, ``y``, ``z``, each value passed through ``convert``.

        Parameters
        ----------
        values : mapping
            axis -> value; other keys are ignored, a missing axis is a ``KeyError``.
        convert : callable, optional
            applied to each value (default ``float``).

        Returns
        -------
        PerAxis
            the three converted values.
        """
        return cls(*(convert(values[a]) for a in AXES))

    def __getitem__(self, axis: str) -> T:
        if axis not in AXES:
            raise KeyError(axis)
        value: T = getattr(self, axis)
        return value

    def keys(self) -> tuple[str, str, str]:
        """The axes.

        Returns
        -------
        tuple of str
            ``("x", "y", "z")``.
        """
        return AXES

    def values(self) -> tuple[T, T, T]:
        """The values in axis order.

        Returns
        -------
        tuple
            ``(x, y, z)``.
        """
        return self.x, self.y, self.z

    def items(self) -> tuple[tuple[str, T], ...]:
        """The ``(axis, value)`` pairs in axis order.

        Returns
        -------
        tuple of (str, value)
            ``(("x", x), ("y", y), ("z", z))``.
        """
        return tuple(zip(AXES, self.values()))

    def max(self, axes: tuple[str, ...] = AXES) -> Any:
        """The largest value over ``axes``.

        Parameters
        ----------
        axes : tuple of str, optional
            the axes compared (default every axis; the line of sight: ``("x", "y")``).

        Returns
        -------
        float
            the worst axis's value.
        """
        return max(self[a] for a in axes)  # type: ignore[type-var]

    def worst_axis(self, axes: tuple[str, ...] = AXES) -> str:
        """The axis of the largest value over ``axes`` (the first on ties).

        Parameters
        ----------
        axes : tuple of str, optional
            the axes compared (default every axis).

        Returns
        -------
        str
            the worst axis.
        """
        return max(axes, key=self.__getitem__)  # type: ignore[arg-type]

    def to_dict(self) -> dict[str, Any]:
        """The values by axis as JSON data.

        Returns
        -------
        dict
            ``{"x": .., "y": .., "z": ..}``, a part expanded by its own ``to_dict()``.
        """
        return {a: to_jsonable(getattr(self, a)) for a in AXES}


@dataclass(frozen=True)
class Requirements:
    """The pointing requirements: APE and RPE [rad], met when every axis of ``axes`` is at or below them.

    Attributes
    ----------
    ape_rad : float
        the APE requirement, rad.
    rpe_rad : float
        the RPE requirement, rad.
    axes : tuple of str or None
        the axes checked (the budget's line of sight, e.g. ``("x", "y")``); None: every axis of the
        figure (the campaign's rule), and then absent from :meth:`to_dict`.
    """

    ape_rad: float
    rpe_rad: float
    axes: tuple[str, ...] | None = None

    def to_dict(self) -> dict[str, Any]:
        """The requirements as JSON data.

        Returns
        -------
        dict
            ``{"ape_rad", "rpe_rad"}``, and ``"axes"`` (a list) when they are named.
        """
        out: dict[str, Any] = {"ape_rad": self.ape_rad, "rpe_rad": self.rpe_rad}
        if self.axes is not None:
            out["axes"] = list(self.axes)
        return out
