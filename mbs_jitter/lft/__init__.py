"""Linear fractional transformations: the spacecraft over every tilt and uncertain parameters.

- :mod:`mbs_jitter.lft.lfr`: LFRs of matrices in named real parameters, with algebra and reduction.
- :mod:`mbs_jitter.lft.uss`: uncertain state-space systems, interconnections that keep the structure.
- :mod:`mbs_jitter.lft.spacecraft_lft`: the spacecraft's inverse model as one LFT (tau = tan(theta/4)).
- :mod:`mbs_jitter.lft.robustness`: mu bounds, robust stability margin, worst-case gain.
"""

from mbs_jitter.lft.lfr import LFR, LFRError, Parameter
from mbs_jitter.lft.uss import UncertainSystem

__all__ = ["LFR", "LFRError", "Parameter", "UncertainSystem"]
