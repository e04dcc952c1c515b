"""Attitude control: the PD law of the paper, Eq. (14), tuned on the total static inertia.

    T_i = -K_v,i (K_p,i theta_i + w_i),   K_p,i = w_des / (2 zeta),   K_v,i = 2 zeta w_des J_i

(with the sign that gives negative feedback: on a rigid body of inertia J_i the closed loop
is s^2 + 2 zeta w_des s + w_des^2). Wheel torque saturation is a limit of the simulation,
not of this linear law.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from mbs_jitter import signals as sg
from mbs_jitter.errors import ModelError
from mbs_jitter.spacecraft import Spacecraft

__all__ = ["PDAttitudeControl", "REFERENCE_PD"]


@dataclass(frozen=True)
class PDAttitudeControl:
    """PD attitude law parameters (paper Eq. 14; values of the reference case are the paper's).

    Attributes
    ----------
    w_des_rad_s : float
        desired closed-loop pulsation, rad/s (> 0).
    zeta : float
        desired closed-loop damping ratio (> 0).
    torque_limit_N_m : float
        wheel torque saturation, N m (> 0).
    """

    w_des_rad_s: float = 0.06
    zeta: float = 0.7
    torque_limit_N_m: float = 0.01

    def __post_init__(self) -> None:
        for f in ("w_des_rad_s", "zeta", "torque_limit_N_m"):
            v = getattr(self, f)
            if not np.isfinite(v) or v <= 0:
                raise ModelError(f"attitude control: field {f!r} = {v!r} must be > 0")

    @classmethod
    def from_config(cls, cfg) -> "PDAttitudeControl":
        """The law of a scenario's ``[aocs]`` table (:class:`mbs_jitter.config.budget.AocsConfig`).

        Parameters
        ----------
        cfg : AocsConfig
            the ``[aocs]`` table.

        Returns
        -------
        PDAttitudeControl
            the law with the table's pulsation, damping and torque limit.
        """
        return cls(w_des_rad_s=float(cfg.w_des_rad_s), zeta=float(cfg.zeta), torque_limit_N_m=float(cfg.torque_limit_N_m))

    def gains(self, inertia_diag_kg_m2) -> tuple[np.ndarray, np.ndarray]:
        """(K_p, K_v) per axis, for the diagonal of the total static inertia.

        Parameters
        ----------
        inertia_diag_kg_m2 : array_like, shape (3,)
            the diagonal of the total static inertia, kg m^2.

        Returns
        -------
        kp : ndarray, shape (3,)
            K_p,i = w_des / (2 zeta), 1/s.
        kv : ndarray, shape (3,)
            K_v,i = 2 zeta w_des J_i, N m s.
        """
        J = np.asarray(inertia_diag_kg_m2, float).reshape(3)
        kp = np.full(3, self.w_des_rad_s / (2 * self.zeta))
        kv = 2 * self.zeta * self.w_des_rad_s * J
        return kp, kv

    def controller(self, sc: Spacecraft):
        """The linear PD law as a python-control system: inputs att_*, rate_*; outputs T_x, T_y, T_z.

        Tuned on the diagonal of the spacecraft's inertia about its centre of mass (joints at
        their tilt, flexible modes ignored: the "total static inertia" of the paper).

        Parameters
        ----------
        sc : Spacecraft
            the spacecraft whose inertia tunes the gains.

        Returns
        -------
        control.StateSpace
            the static gain, inputs ``att_*``, ``rate_*``, outputs ``T_x``, ``T_y``, ``T_z``.
        """
        kp, kv = self.gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
        D = np.zeros((3, 6))
        for i in range(3):
            D[i, i] = -kv[i] * kp[i]
            D[i, 3 + i] = -kv[i]
        return ct.ss(np.zeros((0, 0)), np.zeros((0, 6)), np.zeros((3, 0)), D,
                     inputs=list(sg.ATTITUDE + sg.RATE), outputs=list(sg.WRENCH[3:]), name="pd")


REFERENCE_PD = PDAttitudeControl()
