"""The fast drive level ``"averaged-multirate"``: its block length and the conditions it rests on.

The kernel is :func:`mbs_jitter._kernels.sadm.advance_multirate` (its docstring and
``docs/theory/sadm.md`` give the equations). This module chooses the block length M from the
fastest mechanical mode. The condition under which the averaged driver stands for the switched
one (a carrier fast against the current loop, ``MIN_CARRIER_OVER_LOOP``) is checked by the
``[sadm]`` table itself (:class:`mbs_jitter.config.sadm.SadmConfig`), so a scenario outside it is
refused when read, naming the fields.
"""

from __future__ import annotations

import math

from mbs_jitter._kernels import sadm as K
from mbs_jitter.config.sadm import SadmConfig

__all__ = ["block_steps", "fastest_mode_rad_s"]


def fastest_mode_rad_s(cfg: SadmConfig, load_mode: int, joint_inertia_kg_m2: float | None = None) -> float:
    """The fastest mechanical mode the block's symplectic Euler steps [rad/s].

    The rotor on its magnetic, detent and gear stiffness (:attr:`SadmConfig.stiffest_mode_rad_s`)
    and, with a local joint inertia (``LOAD_LOCAL``) or the rigid load, the joint on the gearbox
    stiffness ``sqrt(K_Gear / J)``.

    Parameters
    ----------
    cfg : SadmConfig
        the parameters.
    load_mode : int
        the kernel's load mode (``K.LOAD_*``).
    joint_inertia_kg_m2 : float, optional
        the smallest local joint inertia [kg m^2] of a ``LOAD_LOCAL`` run.

    Returns
    -------
    float
        the pulsation [rad/s].
    """
    w = cfg.stiffest_mode_rad_s
    if load_mode == K.LOAD_RIGID:
        w = max(w, math.sqrt(cfg.k_gear_N_m_per_rad / cfg.j_load_kg_m2))
    elif load_mode == K.LOAD_LOCAL and joint_inertia_kg_m2 is not None:
        w = max(w, math.sqrt(cfg.k_gear_N_m_per_rad / joint_inertia_kg_m2))
    return w


def block_steps(cfg: SadmConfig, load_mode: int, steps_per_output: int, joint_inertia_kg_m2: float | None = None) -> int:
    """The block length M [fine steps] of the multi-rate level.

    M is the largest divisor of ``steps_per_output`` with ``omega_max M dt_s <= MULTIRATE_OMEGA_H``
    (``omega_max`` of :func:`fastest_mode_rad_s`): every block of an output interval has the same
    length, so the mechanics keep one step.

    Parameters
    ----------
    cfg : SadmConfig
        the parameters.
    load_mode : int
        the kernel's load mode.
    steps_per_output : int
        fine steps per output interval (or per co-simulation macro step).
    joint_inertia_kg_m2 : float, optional
        the smallest local joint inertia of a ``LOAD_LOCAL`` run [kg m^2].

    Returns
    -------
    int
        M >= 1.
    """
    w = fastest_mode_rad_s(cfg, load_mode, joint_inertia_kg_m2)
    n = int(steps_per_output)
    m = max(1, min(int(math.floor(K.MULTIRATE_OMEGA_H / (w * cfg.dt_s) + 1e-9)), n))
    while n % m:
        m -= 1
    return m
