"""The drive's cost and its torque margin in closed form: what the search weighs besides the pointing.

Electrical power (:func:`drive_power_W`). The driver holds the two phase currents on the
micro-step references ``i_A = I_peak cos(phi)``, ``i_B = I_peak sin(phi)`` (Eq. 11), so at every
micro-step, for every ratio mu (the full step included: one phase at ``+-I_peak``, the other at 0)
``i_A^2 + i_B^2 = I_peak^2`` and the copper loss of one motor is ``R I_peak^2``; the mechanical
power the motor delivers (its own friction and the gearbox's at the commanded speed) is added.
Both wings: ``n_wings`` times that. The kernel's electrical input (its energy channel
``electrical_in_J``, both phases, each wing) gives the same to 0.15 % with every driver fidelity
(``tests/mbs_jitter/design/test_drive.py``; the switched bridges' ripple is the difference).

Torque margin (:func:`torque_margin`), after the motorisation rule of ECSS-E-ST-33-01C (Space
engineering: mechanisms, 6 March 2009, clause 4.7.4.2, "motorization factor"): the smallest
torque the motor delivers must exceed twice the sum of the resistive torques, each multiplied by
its uncertainty factor, plus the torque that accelerates the inertia with its own factor. The
factors used (:data:`UNCERTAINTY_FACTORS`): friction 3, hysteresis 3, harness 3, adhesion 3, spring
1.2, inertia 1.1, and 2 on the resistive sum. The standard's text could not be consulted here: the
factors are the ones commonly quoted from that clause, stated so that a project can replace them.
Resistive torques at the motor shaft: the motor's Coulomb and viscous friction, the gearbox's
Coulomb and viscous friction referred through the reduction (friction), the detent torque
``K_D`` (counted with the friction factor: it is measured on the motor, as friction is), no
harness nor adhesion torque in this model (0, stated), and the gear spring's wind-up: zero on
average at constant speed (its torque is the output's friction, already counted). Inertia: the
rotor with the load referred through the reduction, ``J_rotor + (J_SA + J_Gear) / N_red^2``,
accelerated to the motor's speed ``N_red w_SA`` within one micro-step period ``1 / f_mu``. The
motor's available torque: its pull-out torque ``p Psi_m I_peak`` (Eq. 9 with both phases at the
micro-step references). Margin of safety ``T_available / T_required - 1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.campaign.summary import ResultPart

__all__ = ["drive_power_W", "copper_loss_W", "mechanical_power_W", "torque_margin", "TorqueMargin",
           "UNCERTAINTY_FACTORS", "RESISTIVE_FACTOR", "ECSS_CLAUSE"]

#: the standard and clause of the motorisation rule
ECSS_CLAUSE = "ECSS-E-ST-33-01C (6 March 2009), clause 4.7.4.2, motorization factor"
#: uncertainty factor per kind of torque (ECSS-E-ST-33-01C clause 4.7.4.2, as commonly quoted)
UNCERTAINTY_FACTORS = {"friction": 3.0, "hysteresis": 3.0, "harness": 3.0, "adhesion": 3.0, "spring": 1.2,
                       "inertia": 1.1}
#: the factor on the sum of the resistive torques (the inertia's is apart)
RESISTIVE_FACTOR = 2.0


def copper_loss_W(sadm: SadmConfig) -> float:
    """The copper loss of the drive, every wing: ``n_wings R I_peak^2`` [W] (module docstring).

    Parameters
    ----------
    sadm : SadmConfig
        the drive.

    Returns
    -------
    float
        the loss [W].
    """
    return float(sadm.n_wings * sadm.r_ohm * sadm.i_peak_A ** 2)


def mechanical_power_W(sadm: SadmConfig) -> float:
    """The mechanical power the motors deliver at the commanded speed: friction of the motor and of the
    gearbox, every wing [W].

    Parameters
    ----------
    sadm : SadmConfig
        the drive.

    Returns
    -------
    float
        the power [W].
    """
    w_out = abs(sadm.omega_sa_rad_s)
    w_m = sadm.n_red * w_out
    per_wing = (sadm.b_st_N_m + sadm.b_dyn_N_m_s_per_rad * w_m) * w_m + \
        (sadm.b_st_gear_N_m + sadm.b_dyn_gear_N_m_s_per_rad * w_out) * w_out
    return float(sadm.n_wings * per_wing)


def drive_power_W(sadm: SadmConfig) -> float:
    """The electrical power of the drive, both phases and every wing: copper loss plus mechanical power [W].

    Parameters
    ----------
    sadm : SadmConfig
        the drive.

    Returns
    -------
    float
        the power [W].
    """
    return copper_loss_W(sadm) + mechanical_power_W(sadm)


@dataclass(frozen=True)
class TorqueMargin(ResultPart):
    """The drive's torque against its resistive torques with the uncertainty factors (module docstring).

    Attributes
    ----------
    available_N_m : float
        the motor's pull-out torque ``p Psi_m I_peak`` [N m].
    friction_N_m : float
        motor and gearbox friction at the motor shaft (Coulomb and viscous at the commanded speed) [N m].
    detent_N_m : float
        the detent torque amplitude ``K_D`` [N m].
    inertia_N_m : float
        the torque that brings the rotor and the referred load to speed within one micro-step [N m].
    required_N_m : float
        ``2 (3 friction + 3 detent + 3 harness + 3 adhesion) + 1.1 inertia`` [N m].
    margin : float
        ``available / required - 1`` [-].
    rule : str
        the standard and clause.
    """

    available_N_m: float
    friction_N_m: float
    detent_N_m: float
    inertia_N_m: float
    required_N_m: float
    margin: float
    rule: str = ECSS_CLAUSE


def torque_margin(sadm: SadmConfig) -> TorqueMargin:
    """The drive's torque margin of safety (module docstring).

    Parameters
    ----------
    sadm : SadmConfig
        the drive (the micro-step ratio ``mu`` and the reduction ``n_red`` its own).

    Returns
    -------
    TorqueMargin
        the torques and the margin.
    """
    f = UNCERTAINTY_FACTORS
    w_out = abs(sadm.omega_sa_rad_s)
    w_m = sadm.n_red * w_out
    friction = sadm.b_st_N_m + sadm.b_dyn_N_m_s_per_rad * w_m + \
        (sadm.b_st_gear_N_m + sadm.b_dyn_gear_N_m_s_per_rad * w_out) / sadm.n_red
    detent = sadm.k_detent_N_m
    j = sadm.j_rotor_kg_m2 + sadm.j_load_kg_m2 / sadm.n_red ** 2
    inertia = j * w_m * sadm.fundamental_hz          # to speed within one micro-step period 1 / f_mu
    harness = adhesion = 0.0
    required = RESISTIVE_FACTOR * (f["friction"] * friction + f["friction"] * detent + f["harness"] * harness
                                   + f["adhesion"] * adhesion) + f["inertia"] * inertia
    available = sadm.torque_constant_N_m_per_A * sadm.i_peak_A
    margin = available / required - 1.0 if required > 0 else math.inf
    return TorqueMargin(float(available), float(friction), float(detent), float(inertia), float(required),
                        float(margin))
