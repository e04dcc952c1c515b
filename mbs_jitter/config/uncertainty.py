"""The ``[uncertainty]`` table of a scenario: which parameters the LFT carries, and their ranges."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field, model_validator

from mbs_jitter.config._table import NoBoolFields

__all__ = ["RangeConfig", "AppendageUncertainty", "HubUncertainty", "UncertaintyConfig"]


class _Strict(NoBoolFields):
    model_config = ConfigDict(extra="forbid", frozen=True)


class RangeConfig(_Strict):
    """A range about the nominal: ``relative`` (fraction of the nominal, scale factor in
    [1 - r, 1 + r]) or ``absolute`` (in the quantity's unit). ``parameter`` names the LFT
    parameter; appendages that give the same name share one parameter (e.g. both wings'
    frequencies moving together).

    Attributes
    ----------
    relative : float or None
        the relative half-width r, in ]0, 1[.
    absolute : float or None
        the absolute half-width, > 0, in the quantity's unit.
    parameter : str or None
        the LFT parameter's name (None: one of its own).
    """

    relative: Annotated[float, Field(gt=0.0, lt=1.0)] | None = None
    absolute: Annotated[float, Field(gt=0.0)] | None = None
    parameter: str | None = Field(default=None, min_length=1)

    @model_validator(mode="after")
    def _one(self):
        if (self.relative is None) == (self.absolute is None):
            raise ValueError("give exactly one of 'relative' or 'absolute'")
        return self


class AppendageUncertainty(_Strict):
    """Uncertain quantities of one appendage: all its cantilever frequencies (one scale
    factor), damping ratios (one scale factor), mass (a scale of its mass distribution:
    mass, inertia and participation consistently) and the attachment point (absolute, m).

    Attributes
    ----------
    frequency : RangeConfig or None
        relative range of the scale factor of all its cantilever frequencies.
    damping : RangeConfig or None
        relative range of the scale factor of its damping ratios.
    mass : RangeConfig or None
        relative range of the scale factor of its mass distribution.
    attachment_x, attachment_y, attachment_z : RangeConfig or None
        absolute range of each coordinate of the attachment point, m.
    """

    frequency: RangeConfig | None = None
    damping: RangeConfig | None = None
    mass: RangeConfig | None = None
    attachment_x: RangeConfig | None = None
    attachment_y: RangeConfig | None = None
    attachment_z: RangeConfig | None = None

    @model_validator(mode="after")
    def _kinds(self):
        for f in ("frequency", "damping", "mass"):
            r = getattr(self, f)
            if r is not None and r.relative is None:
                raise ValueError(f"{f}: give a 'relative' range (a scale factor of the nominal)")
        for f in ("attachment_x", "attachment_y", "attachment_z"):
            r = getattr(self, f)
            if r is not None and r.absolute is None:
                raise ValueError(f"{f}: give an 'absolute' range in m")
        return self


class HubUncertainty(_Strict):
    """Hub mass and inertia (relative scale factors).

    Attributes
    ----------
    mass : RangeConfig or None
        relative range of the hub's mass.
    inertia : RangeConfig or None
        relative range of the hub's inertia.
    """

    mass: RangeConfig | None = None
    inertia: RangeConfig | None = None

    @model_validator(mode="after")
    def _kinds(self):
        for f in ("mass", "inertia"):
            r = getattr(self, f)
            if r is not None and r.relative is None:
                raise ValueError(f"{f}: give a 'relative' range")
        return self


class UncertaintyConfig(_Strict):
    """``tilt``: how the revolute joints enter the LFT through tau = tan(theta/4) in ]-1, 1]:
    ``synchronised`` (one tau for every joint, the drives turning together), ``independent``
    (one tau per joint) or ``fixed`` (the scenario's tilts, no tilt parameter).

    Attributes
    ----------
    tilt : {'synchronised', 'independent', 'fixed'}
        how the revolute joints enter the LFT.
    hub : HubUncertainty or None
        the hub's uncertain quantities.
    appendages : dict[str, AppendageUncertainty]
        appendage name -> its uncertain quantities.
    """

    tilt: Literal["synchronised", "independent", "fixed"]
    hub: HubUncertainty | None = None
    appendages: dict[str, AppendageUncertainty] = Field(default_factory=dict)
