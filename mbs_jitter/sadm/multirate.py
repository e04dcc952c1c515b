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

__all__ = ["block_steps", "fastest_mode_rad_s", "joint_substeps", "MAX_JOINT_FRICTION_STEP_OVER_SPEED",
           "JOINT_SWING_OVER_FRICTION", "MEASURED_AGREEMENT"]

#: how far the level has been measured from the switched drive (``docs/theory/sadm.md``, "Where it is off,
#: measured"), carried into the assumptions of every budget case run on it
MEASURED_AGREEMENT = (
    "APE and RPE about x and y against the switched drive at 500 kHz (its own step within 0.9 % of 1 MHz), 200 s "
    "after 100 s (the paper's Fig. 13 sweep over 1000 s): on that sweep at the reference K_Gear = 1e3 N m/rad within "
    "2 %; at mu = 4 for K_Gear = 1e3 to 5e4 N m/rad within 1.5 % but APE x at 2e4 and 5e4 (+2.3 and +2.2 %), the "
    "stiff half with the local joint's sub-steps (5 to 6 % off without them); at K_Gear = 1e4 within 0.8 % at mu = 4 "
    "but up to 4.5 % off for mu = 8 to 64 (RPE x and y -4.5 % at mu = 64 with N_red = 160, APE x -4.2 % at mu = 8), "
    "which the fine-step averaged level shares: the PWM ripple's effects the averaged bridge does not model, where "
    "the switched 100 kHz run is itself up to 8.2 % off its 500 kHz run (measured 2026-12-25, benchmarks/bench_drive.py, "
    "docs/theory/sadm.md)")

#: largest ratio of the fine step's friction impulse on a local joint, ``dt_s B_stG / J_loc`` [rad/s], to the
#: slowest commanded output speed [-]: beyond it the switched reference's joint chatters through zero speed
#: at the fine step (stick-slip), which the block's backward-Euler friction does not reproduce (measured:
#: within 2 % at 0.5 and 1.3, the reference J_Gear and B_stG = 0.5 N m; 5 % off on the RPE at 2.6, J_Gear = 0.01 kg m^2)
MAX_JOINT_FRICTION_STEP_OVER_SPEED = 2.0

#: the gear torque of one micro-step's swing, ``K_Gear (alpha_full / mu) / N_red``, over the joint's Coulomb friction
#: ``B_stG`` beyond which the local joint gets fine sub-steps inside the block (:func:`joint_substeps`): a joint sliding
#: forward under ``B_stG`` reverses when the torque swings by more than ``2 B_stG``
JOINT_SWING_OVER_FRICTION = 2.0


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


def _slowest_output_speed_rad_s(cfg: SadmConfig) -> float:
    """The slowest commanded output speed [rad/s] (the nominal one and the schedule's, a zero included)."""
    return math.radians(min(abs(w) for w in [cfg.omega_sa_deg_s] + [w for _, w in cfg.speed_schedule]))


def joint_substeps(cfg: SadmConfig, load_mode: int, m: int, joint_inertia_kg_m2: float | None = None) -> int:
    """Fine sub-steps of the local joint inside a block of M fine steps (1: the block's own step).

    After each micro-step the rotor swings about its new rest angle by up to the micro-step
    ``alpha_full / mu`` (its mode, 168 Hz on the reference drive, rings down under the motor's
    Coulomb friction), and the gearbox passes ``K_Gear alpha_full / (mu N_red)`` of torque swing to
    the joint. Where that exceeds ``JOINT_SWING_OVER_FRICTION B_stG`` the joint's friction no longer
    holds it sliding one way: the local joint (``J_loc`` of the co-simulation, 0.051 kg m^2 on the
    reference spacecraft against 0.2 N m of friction) slips back and forth at the rotor's ring and
    sticks between. Its step then needs what the fine step needs
    (``MAX_JOINT_FRICTION_STEP_OVER_SPEED``): a friction impulse per step ``h_j B_stG / J_loc`` of at
    most that many times the slowest commanded output speed. The block's own step ``M dt_s`` is 5.5
    times that speed on the reference joint, and the block's joint with it put the APE and RPE up to
    5 to 6 % off the switched drive for K_Gear = 3e4 N m/rad (mu = 4, 200 s: RPE y +5.6 %, APE x
    +5.1 % against its 500 kHz run; the fine-step level within 0.9 %). With the sub-steps this
    returns, within 2 % (``docs/theory/sadm.md``). Below the swing the block's step is kept: the
    joint slides one way, and the sub-steps moved the figures by the x axis' sensitivity only
    (measured at mu = 2 and 16, 1e3 and 1e4 N m/rad).

    Parameters
    ----------
    cfg : SadmConfig
        the parameters.
    load_mode : int
        the kernel's load mode; only ``LOAD_LOCAL`` has sub-steps.
    m : int
        the block length [fine steps] (:func:`block_steps`).
    joint_inertia_kg_m2 : float, optional
        the smallest local joint inertia [kg m^2].

    Returns
    -------
    int
        the smallest divisor n of M (1 included) with ``(M dt_s / n) B_stG / J_loc <=
        MAX_JOINT_FRICTION_STEP_OVER_SPEED w_min``, ``w_min`` the slowest commanded output speed; 1 below
        the swing or without a local joint's friction.
    """
    if load_mode != K.LOAD_LOCAL or joint_inertia_kg_m2 is None or cfg.b_st_gear_N_m <= 0.0 or m <= 1:
        return 1
    swing = cfg.k_gear_N_m_per_rad * cfg.alpha_full_rad / (cfg.mu * cfg.n_red)
    if swing <= JOINT_SWING_OVER_FRICTION * cfg.b_st_gear_N_m:
        return 1
    w_min = _slowest_output_speed_rad_s(cfg)
    for n in range(1, m + 1):
        if m % n == 0 and (m * cfg.dt_s / n) * cfg.b_st_gear_N_m / joint_inertia_kg_m2 <= MAX_JOINT_FRICTION_STEP_OVER_SPEED * w_min:
            return n
    return m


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
        w_min = _slowest_output_speed_rad_s(cfg)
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
