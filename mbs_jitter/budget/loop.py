"""The budget's linear closed loop, built once and by signal name.

Around the spacecraft's inverse model (:func:`mbs_jitter.linear.inverse_model`, ``J_Gear`` on each
joint axis, :func:`mbs_jitter.budget.closed_loop.with_gear_inertia`) two feedbacks, wired by the
names of :mod:`mbs_jitter.signals`:

- the continuous PD of Eq. (14) on the hub: ``T_a = -kv_a (kp_a att_a + rate_a)``, a = x, y, z
  (:meth:`mbs_jitter.aocs.PDAttitudeControl.gains`);
- each SADM as its linear drive train on its joint: ``Cm_j = -k theta_j - c thetad_j``, the
  gearbox spring ``K_Gear`` and a viscous slope ``c`` (``"spring"``: ``B_dynGear`` plus the
  regularised Coulomb friction's slope at the nominal output speed,
  :func:`drive_slope_N_m_s_per_rad`; ``"spring_b_dyn"``: ``B_dynGear`` alone; ``"free"``: no
  drive torque, the joints turn freely).

The loop is closed with :func:`control.feedback` on the plant's loop signals, taken by name
(``plant[outputs, inputs]``): ``A_cl = A + B_u K C_y``, ``K`` the static gain from the attitude,
rate and joint outputs to the hub and joint torques. A disturbance enters where its name says:
any input of the plant (``F_x`` .. ``T_z`` at the hub's reference point, ``Cm_<joint>``), or one of
the drives' inputs, the same for every drive in its sense ``s_i`` (``s_i = sign(a_i . a_1)``,
:mod:`mbs_jitter.budget.closed_loop`):

- :data:`~mbs_jitter.signals.DRIVE_ANGLE`: the commanded output-side angle ``u``; the spring
  pulls joint ``i`` towards ``s_i u`` (``Cm_i += k s_i u``);
- :data:`~mbs_jitter.signals.DRIVE_TORQUE`: one joint torque ``C``, ``Cm_i = s_i C``;
- :data:`~mbs_jitter.signals.DRIVE_REACTION`: one hub torque ``tau`` about ``sum_i s_i a_i``
  (the rotors' reaction, stator on the hub).

Outputs: any output of the plant (its rows with the loop's effect on their feedthrough).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Sequence

import control as ct
import numpy as np

from mbs_jitter import linear
from mbs_jitter import signals as sg
from mbs_jitter.aocs import PDAttitudeControl
from mbs_jitter.budget.closed_loop import BudgetInputError, with_gear_inertia
from mbs_jitter.config.budget import AocsConfig
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.spacecraft import RevoluteJoint, Spacecraft

__all__ = ["DRIVES", "Drive", "drive_slope_N_m_s_per_rad", "DriveTrain", "DriveAxes", "loop_inputs", "loop_outputs",
           "close_loop", "closed_loop"]

#: the drive trains :func:`closed_loop` knows (module docstring)
Drive = Literal["spring", "spring_b_dyn", "free"]
DRIVES: tuple[str, ...] = ("spring", "spring_b_dyn", "free")
#: the inputs the loop adds to the plant's, one for all the drives
_DRIVE_INPUTS = (sg.DRIVE_ANGLE, sg.DRIVE_TORQUE, sg.DRIVE_REACTION)


def drive_slope_N_m_s_per_rad(cfg: SadmConfig) -> float:
    """Viscous slope of the gearbox friction at the nominal output speed [N m s/rad].

    Parameters
    ----------
    cfg : SadmConfig
        the ``[sadm]`` table (friction, regularisation, commanded speed).

    Returns
    -------
    float
        the slope, N m s/rad.
    """
    w = np.deg2rad(cfg.omega_sa_deg_s)
    e2 = cfg.gear_friction_eps_rad_s ** 2
    return float(cfg.b_dyn_gear_N_m_s_per_rad + cfg.b_st_gear_N_m * e2 / (w * w + e2) ** 1.5)


@dataclass(frozen=True)
class DriveTrain:
    """A linear drive train on every joint: ``Cm_j = k (s_j u - theta_j) - c thetad_j``.

    Attributes
    ----------
    k_N_m_per_rad : float
        the gearbox spring, N m/rad.
    c_N_m_s_per_rad : float
        the viscous slope, N m s/rad.
    """

    k_N_m_per_rad: float
    c_N_m_s_per_rad: float

    def __post_init__(self) -> None:
        for name in ("k_N_m_per_rad", "c_N_m_s_per_rad"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0.0):
                raise BudgetInputError(f"drive train: {name} = {v!r} must be finite and >= 0")

    @classmethod
    def of(cls, sadm: SadmConfig, drive: str) -> DriveTrain | None:
        """The drive train ``drive`` (one of :data:`DRIVES`) of the ``[sadm]`` table; None for ``"free"``.

        Parameters
        ----------
        sadm : SadmConfig
            the ``[sadm]`` table (``K_Gear``, the friction).
        drive : str
            one of :data:`DRIVES`.

        Returns
        -------
        DriveTrain or None
            the drive train; None for ``"free"``.

        Raises
        ------
        BudgetInputError
            ``drive`` not one of :data:`DRIVES`.
        """
        if drive == "spring":
            return cls(sadm.k_gear_N_m_per_rad, drive_slope_N_m_s_per_rad(sadm))
        if drive == "spring_b_dyn":
            return cls(sadm.k_gear_N_m_per_rad, sadm.b_dyn_gear_N_m_s_per_rad)
        if drive == "free":
            return None
        raise BudgetInputError(f"drive = {drive!r} is not a drive train; allowed: {', '.join(DRIVES)}")


@dataclass(frozen=True)
class DriveAxes:
    """The driven joints: names, joint axes in the hub frame, and the drives' sense about them.

    Attributes
    ----------
    joints : tuple[str, ...]
        joint (appendage) names.
    axis_b : ndarray, shape (n, 3)
        joint axes in the hub frame.
    sense : ndarray, shape (n,)
        +1 / -1, ``sign(a_i . a_1)`` (one driver, every wing turning the same way).
    """

    joints: tuple[str, ...]
    axis_b: np.ndarray
    sense: np.ndarray

    @classmethod
    def of(cls, sc: Spacecraft) -> DriveAxes:
        """The revolute joints of ``sc`` (none: empty arrays).

        Parameters
        ----------
        sc : Spacecraft
            the spacecraft.

        Returns
        -------
        DriveAxes
            its joints, their axes in the hub frame and the drives' sense.
        """
        joints = tuple(a.name for a in sc.joints)
        if not joints:
            return cls((), np.zeros((0, 3)), np.zeros(0))
        axes_b = np.array([a.frame_rotation() @ a.connection.axis for a in sc.joints
                           if isinstance(a.connection, RevoluteJoint)])
        return cls(joints, axes_b, np.where(axes_b @ axes_b[0] >= 0.0, 1.0, -1.0))

    @property
    def hub_direction(self) -> np.ndarray:
        """``sum_i s_i a_i`` (3,): the hub axis of the drives' rotor reaction."""
        return (self.sense[:, None] * self.axis_b).sum(axis=0)


def loop_inputs(joints: Sequence[str]) -> list[str]:
    """The plant's inputs the loop drives: the hub torque, then each joint's torque.

    Parameters
    ----------
    joints : sequence of str
        the driven joints' names.

    Returns
    -------
    list of str
        ``T_x, T_y, T_z, Cm_<joint>...``.
    """
    return list(sg.WRENCH[3:]) + [sg.joint_torque(j) for j in joints]


def loop_outputs(joints: Sequence[str]) -> list[str]:
    """The plant's outputs the loop reads: attitude, rate, then each joint's angle and rate.

    Parameters
    ----------
    joints : sequence of str
        the driven joints' names.

    Returns
    -------
    list of str
        ``att_x .. rate_z, theta_<joint>, thetad_<joint>...``.
    """
    return list(sg.ATTITUDE + sg.RATE + sg.joint_outputs(joints))


def _index(labels: Sequence[str], names: Sequence[str], what: str) -> list[int]:
    labels = list(labels)
    missing = [n for n in names if n not in labels]
    if missing:
        raise BudgetInputError(f"the plant has no {what} {', '.join(repr(m) for m in missing)}; its {what}s: "
                               f"{', '.join(labels)}")
    return [labels.index(n) for n in names]


def close_loop(plant: ct.StateSpace, axes: DriveAxes, *, gains: tuple[np.ndarray, np.ndarray] | None,
               drive: DriveTrain | None, inputs: Sequence[str], outputs: Sequence[str],
               name: str | None = None) -> ct.StateSpace:
    """The plant with the PD and the drive trains closed, from ``inputs`` to ``outputs`` (module docstring).

    Parameters
    ----------
    plant : control.StateSpace
        a named model of the structure (inputs ``T_x, T_y, T_z, Cm_<joint>`` at least; outputs
        attitude, rate and each joint's angle and rate at least, without feedthrough).
    axes : DriveAxes
        the driven joints (their names are the plant's).
    gains : tuple[ndarray, ndarray] or None
        ``(kp, kv)``, (3,) each, of the PD, 1/s and N m s; None: no attitude control.
    drive : DriveTrain or None
        the drive train on every joint; None: free joints.
    inputs : sequence of str
        the closed loop's inputs: names of the plant's inputs or of the drives'
        (:data:`~mbs_jitter.signals.DRIVE_ANGLE`, needing a drive train, :data:`~mbs_jitter.signals.DRIVE_TORQUE`,
        :data:`~mbs_jitter.signals.DRIVE_REACTION`).
    outputs : sequence of str
        the closed loop's outputs, names of the plant's outputs.
    name : str or None, optional
        the system's name.

    Returns
    -------
    control.StateSpace
        Named inputs and outputs as asked, the plant's states.

    Raises
    ------
    BudgetInputError
        A name the plant does not have, a drive input without a driven joint (or the commanded
        angle without a drive train), or a loop output with feedthrough.
    """
    ins_fb, outs_fb = loop_inputs(axes.joints), loop_outputs(axes.joints)
    iu = _index(plant.input_labels, ins_fb, "input")
    iy = _index(plant.output_labels, outs_fb, "output")
    D = np.asarray(plant.D, float)
    if np.any(D[iy] != 0.0):
        raise BudgetInputError("the attitude, rate and joint rows of the inverse model must have no feedthrough")
    nw = len(axes.joints)
    K = np.zeros((3 + nw, 6 + 2 * nw))
    if gains is not None:
        kp, kv = gains
        for i in range(3):
            K[ins_fb.index(sg.WRENCH[3 + i]), outs_fb.index(sg.ATTITUDE[i])] = -kv[i] * kp[i]
            K[ins_fb.index(sg.WRENCH[3 + i]), outs_fb.index(sg.RATE[i])] = -kv[i]
    if drive is not None:
        for j in axes.joints:
            K[ins_fb.index(sg.joint_torque(j)), outs_fb.index(sg.joint_angle(j))] = -drive.k_N_m_per_rad
            K[ins_fb.index(sg.joint_torque(j)), outs_fb.index(sg.joint_rate(j))] = -drive.c_N_m_s_per_rad
    loop = ct.feedback(plant[outs_fb, ins_fb], K, sign=1)
    B = np.asarray(plant.B, float)
    Bu = B[:, iu]
    plant_ins = list(plant.input_labels)
    # each input of the closed loop as a column of B and its weights on the plant's inputs (for D)
    cols, weights = [], []
    for n in inputs:
        w = np.zeros(len(plant_ins))
        if n in _DRIVE_INPUTS:
            if not nw:
                raise BudgetInputError(f"input {n!r} drives the joints, and the plant has no driven joint")
            if n == sg.DRIVE_ANGLE:
                if drive is None:
                    raise BudgetInputError(f"input {n!r} is the drives' commanded angle: it needs a drive "
                                           f"train ({', '.join(d for d in DRIVES if d != 'free')}), not free joints")
                cols.append(drive.k_N_m_per_rad * (Bu[:, 3:] @ axes.sense))
                w[iu[3:]] = drive.k_N_m_per_rad * axes.sense
            elif n == sg.DRIVE_TORQUE:
                cols.append(Bu[:, 3:] @ axes.sense)
                w[iu[3:]] = axes.sense
            else:
                cols.append(Bu[:, :3] @ axes.hub_direction)
                w[iu[:3]] = axes.hub_direction
        else:
            k = _index(plant_ins, [n], "input")[0]
            cols.append(B[:, k])
            w[k] = 1.0
        weights.append(w)
    io = _index(plant.output_labels, outputs, "output")
    C = np.asarray(plant.C, float)
    Co = C[io]
    Du = D[np.ix_(io, iu)]
    if np.any(Du != 0.0):     # an output with feedthrough of the loop's torques sees the feedback
        Co = Co + Du @ K @ C[iy]
    Bn = np.column_stack(cols) if cols else np.zeros((plant.nstates, 0))
    Dn = D[io] @ np.column_stack(weights) if weights else np.zeros((len(io), 0))
    return sg.named_ss(loop.A, Bn, Co, Dn, list(inputs), list(outputs), list(plant.state_labels), name=name)


def closed_loop(sc: Spacecraft, sadm: SadmConfig, aocs: AocsConfig | None, *, drive: str = "spring",
                inputs: Sequence[str] = sg.WRENCH, outputs: Sequence[str] = sg.ATTITUDE,
                name: str | None = None) -> ct.StateSpace:
    """The budget's closed loop of ``sc`` from ``inputs`` to ``outputs`` (module docstring).

    ``J_Gear`` is added to the joints here (:func:`~mbs_jitter.budget.closed_loop.with_gear_inertia`,
    when ``sc`` has a revolute joint); the PD is tuned on the static inertia of ``sc`` itself, as
    the budget's cases are.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft as built from the scenario (without ``J_Gear``).
    sadm : SadmConfig
        the ``[sadm]`` table (``J_Gear``, ``K_Gear``, the friction).
    aocs : AocsConfig or None
        the ``[aocs]`` table (the PD); None: no attitude control.
    drive : str, optional
        one of :data:`DRIVES`.
    inputs, outputs : sequence of str, optional
        the names of the closed loop's signals (:func:`close_loop`).
    name : str or None, optional
        the system's name (default: the spacecraft's).

    Returns
    -------
    control.StateSpace
        the closed loop, named inputs and outputs as asked.

    Raises
    ------
    BudgetInputError
        An unknown drive, or a signal name the model does not have (:func:`close_loop`).
    """
    train = DriveTrain.of(sadm, drive)
    s = with_gear_inertia(sc, sadm.j_gear_kg_m2) if sc.joints else sc
    gains = None
    if aocs is not None:
        gains = PDAttitudeControl.from_config(aocs).gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
    return close_loop(linear.inverse_model(s), DriveAxes.of(s), gains=gains, drive=train, inputs=inputs,
                      outputs=outputs, name=sc.name if name is None else name)
