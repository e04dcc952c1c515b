"""The solar array drive mechanism (SADM): driver, stepper motor, gearbox, load.

Sanfedino et al. (2017), section 2. A compiled fixed-step kernel
(:mod:`~mbs_jitter._kernels.sadm`), its validated parameters
(:mod:`~mbs_jitter.config.sadm`), the rigid-load simulation
(:mod:`~mbs_jitter.sadm.simulate`), the co-simulation stepper for an external
structure (:mod:`~mbs_jitter.sadm.cosim`), spectra (:mod:`~mbs_jitter.sadm.spectra`),
figures (:mod:`~mbs_jitter.sadm.plots`, matplotlib imported there only) and their files
(:mod:`~mbs_jitter.sadm.report`).
"""

from mbs_jitter.sadm.cosim import CosimOutput, SadmStepper, couple_rigid_inertia
from mbs_jitter.config.limits import FIDELITIES
from mbs_jitter.config.sadm import SadmConfig, SadmConfigError
from mbs_jitter.sadm.simulate import SadmDivergenceError, SadmRun, simulate_rigid

__all__ = [
    "FIDELITIES",
    "CosimOutput",
    "SadmConfig",
    "SadmConfigError",
    "SadmDivergenceError",
    "SadmRun",
    "SadmStepper",
    "couple_rigid_inertia",
    "simulate_rigid",
]
