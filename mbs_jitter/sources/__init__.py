"""Disturbance sources beside the SADM: reaction wheels, harmonic sources (cryocoolers), broadband sources.

Modules
-------
model    the Source protocol (LineSource, PsdSource); wrenches at the system centre of mass: line
         spectra (phasors), directions, errors
registry the kinds: kind -> its [sources] sub-table, its table class, its model's builder
wheel    the empirical harmonic wheel model (Masterson, Miller and Grogan 2002), speed profiles,
         the wheel's rocking and translation modes (gyroscopic splitting)
generic  a harmonic force or torque at a point (drive frequency and harmonics), a broadband PSD source
sources  the scenario's ``[sources]`` table (:mod:`mbs_jitter.config.sources`) as one :class:`SourceSet`

Every source puts a wrench on the hub; the budget (:mod:`mbs_jitter.budget.sources`) passes it
through the closed loop to the line of sight. Numpy only: no model, engine or plotting import.
"""

from mbs_jitter.sources.generic import BroadbandSource, HarmonicSource
from mbs_jitter.sources.model import (WRENCH_NAMES, LineSource, LineSpectrum, PsdSource, Source, SourceInputError,
                                      Spectrum, wrench_direction)
from mbs_jitter.sources.registry import KINDS, SourceKind, register, unregister
from mbs_jitter.sources.sources import SourceSet, source_set
from mbs_jitter.sources.wheel import (Rocking, Series, SpeedProfile, Translation, Wheel, WheelModel, radial_basis,
                                      whirl_frequencies_hz)

__all__ = ["BroadbandSource", "HarmonicSource", "WRENCH_NAMES", "LineSpectrum", "SourceInputError",
           "wrench_direction", "Source", "LineSource", "PsdSource", "Spectrum", "KINDS", "SourceKind", "register",
           "unregister", "SourceSet", "source_set", "Rocking", "Series", "SpeedProfile",
           "Translation", "Wheel", "WheelModel", "radial_basis", "whirl_frequencies_hz"]
