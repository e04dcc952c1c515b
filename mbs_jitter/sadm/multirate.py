"""The fast drive level ``"averaged-multirate"``: its block length and the conditions it rests on.

The kernel is :func:`mbs_jitter._kernels.sadm.advance_multirate` (its docstring and
``docs/theory/sadm.md`` give the equations). This module chooses the block length M from the
fastest mechanical mode. The condition under which the averaged driver stands for the switched
one (a carrier fast against the current loop, ``MIN_CARRIER_OVER_LOOP``) is checked by the
``[sadm]`` table itself (:class:`mbs_jitter.config.sadm.SadmConfig`), so a scenario outside it is
refused when read, naming the fields; a local joint (the budget's co-simulation) whose friction
sticks and slips at the fine step is refused when the stepper is made.
"""

from __future__ import annotations

import math

from mbs_jitter._kernels import sadm as K
from mbs_jitter.config.sadm import SadmConfig, SadmConfigError

__all__ = ["block_steps", "fastest_mode_rad_s", "MAX_JOINT_FRICTION_STEP_OVER_SPEED", "MEASURED_AGREEMENT"]

#: how far the level has been measured from the switched drive (``docs/theory/sadm.md``, "Where it is off,
#: measured"), carried into the assumptions of every budget case run on it
MEASURED_AGREEMENT = (
    "APE and RPE about x and y against the switched drive: on the paper's Fig. 13 sweep (1000 s) within 2 % "
    "of it at 500 kHz and 3.1 % of it at 100 kHz; at the calibration's range ends within 1.7 % of the 100 kHz "
    "run but APE x at K_Gear = 5e4 N m/rad (+3.0 %); inside the range, within 1.6 % for K_Gear = 1e3 to 1e4 "
    "N m/rad and up to 5 to 6 % off for 2e4 to 5e4 (+4.6 % APE x, +6.7 % RPE y at 3e4; 200 s at mu = 4; "
    "measured 2026-12-25, docs/theory/sadm.md)")

#: largest ratio of the fine step's friction impulse on a local joint, ``dt_s B_stG / J_loc`` [rad/s], to the
#: slowest commanded output speed [-]: beyond it the switched reference's joint chatters through zero speed
#: at the fine step (stick-slip), which the block's backward-Euler friction does not reproduce (measured:
#: within 2 % at 0.5 and 1.3, the reference J_Gear and B_stG = 0.5 N m; 5 % off on the RPE at 2.6, J_Gear = 0.01 kg m^2)
MAX_JOINT_FRICTION_STEP_OVER_SPEED = 2.0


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

    Raises
    ------
    SadmConfigError
        A local joint whose friction sticks and slips at the fine step (``LOAD_LOCAL``): the fine
        step's friction impulse ``dt_s B_stG / J_loc`` above ``MAX_JOINT_FRICTION_STEP_OVER_SPEED``
        times the slowest commanded output speed (a zero speed included).
    """
    w = fastest_mode_rad_s(cfg, load_mode, joint_inertia_kg_m2)
    if load_mode == K.LOAD_LOCAL and joint_inertia_kg_m2 is not None and cfg.b_st_gear_N_m > 0.0:
        speeds = [cfg.omega_sa_deg_s] + [w for _, w in cfg.speed_schedule]
        w_min = math.radians(min(abs(w) for w in speeds))
        kick = cfg.dt_s * cfg.b_st_gear_N_m / joint_inertia_kg_m2
        if kick > MAX_JOINT_FRICTION_STEP_OVER_SPEED * w_min:
            raise SadmConfigError(
                f"[sadm] fidelity = 'averaged-multirate' needs dt_s b_st_gear_N_m / J_loc <= "
                f"{MAX_JOINT_FRICTION_STEP_OVER_SPEED:g} x the slowest commanded output speed ({w_min:.6g} rad/s): got "
                f"dt_s = {cfg.dt_s}, b_st_gear_N_m = {cfg.b_st_gear_N_m}, J_loc = {joint_inertia_kg_m2:.6g} kg m^2 "
                f"(j_gear_kg_m2 = {cfg.j_gear_kg_m2} plus the structure's), {kick:.6g} rad/s: the joint sticks and slips "
                "at the fine step, which the level does not reproduce; use fidelity = 'switched'")
    n = int(steps_per_output)
    m = max(1, min(int(math.floor(K.MULTIRATE_OMEGA_H / (w * cfg.dt_s) + 1e-9)), n))
    while n % m:
        m -= 1
    return m
