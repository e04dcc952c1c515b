"""The high-fidelity model: the spacecraft as a nonlinear multibody system in Exudyn.

Every Exudyn import of the project is inside this package (:mod:`.model`, :mod:`.linearize`,
:mod:`.simulate`); :mod:`.ffrf` (the floating-frame invariants), :mod:`.compare`,
:mod:`.analysis` and :mod:`.io` are plain numpy/xarray, :mod:`.plots` imports matplotlib
inside its functions. See ``mbs_jitter/hifi/README.md``.
"""

from mbs_jitter.hifi.ffrf import FfrfInvariants, invariants_from_hybrid, invariants_from_mesh

__all__ = ["FfrfInvariants", "invariants_from_hybrid", "invariants_from_mesh"]
