"""Co-simulation stepper: the 1e-5 s SADM kernel under a structure at 1e-3 or 1e-4 s.

Interface (SI units, every wing at once: one driver, one motor state per wing)
-----------------------------------------------------------------------------
Inputs per macro step ``[t, t + H]``: the joint's relative angle ``theta_j`` [rad]
and rate ``omega_j`` [rad/s] of each wing (array relative to hub, about the joint
axis, positive in the sense a positive speed command turns the array) at the
start of the step, and optionally at its end.

Outputs (:class:`CosimOutput`): the torque ``C_m`` [N m] the SADM applies on the
array about the joint axis (positive about the axis), its mean over the macro
step and its value at the end, its derivatives with respect to the joint angle
and rate (for an implicit or iterated coupling), the torque on the hub (the
reaction ``-C_m`` plus the rotor's reaction ``-J d(omega)/dt``, mean over the
step) and the motor-side state (rotor angle and rate, phase currents).

The output torque is the gearbox spring plus the gearbox friction acting on the
output: ``C_m = K_Gear (theta/N_red - theta_j) - F_G(omega_j)``. The structure
model must therefore carry the gearbox output inertia ``J_Gear`` at the joint
(the monolithic rigid load is ``J_Gear + J_SA``).

Coupling scheme
---------------
Explicit, with the structure's trajectory extrapolated over the macro step:
inside the step the kernel sees ``theta_j(tau) = theta_j0 + omega_j0 tau``
(start values only) or the cubic Hermite through the start and end values
(when the end is given, e.g. in an iterated or predictor-corrector coupling).
The structure then integrates its own step with the mean torque. With the
start-value extrapolation the joint angle seen by the spring is in error by
``alpha H^2 / 2`` at the end of the step (``alpha`` the joint acceleration):
a stiffness-like error of relative order ``(omega_n H)^2 / 12`` on the drive-train
mode (2e-4 at 4.3 Hz and H = 1e-3 s), and no delay (hence no negative damping) of
order ``H``. The gearbox friction is evaluated at the extrapolated rate; its
slope ``dtorque_drate`` (up to ``B_stG / eps_G`` near zero rate) is returned so the
structure can treat it implicitly: with ``H dtorque_drate / J`` of order 1 an
explicit use of it would ring. :func:`couple_rigid_inertia` shows the scheme on
the rigid load.

The stepper owns its kernel arrays; :meth:`SadmStepper.snapshot` and
:meth:`SadmStepper.restore` give immutable copies for iterated couplings.
A structure loop compiled with numba can call :func:`mbs_jitter.sadm.kernel.advance`
directly with ``LOAD_PRESCRIBED`` and skip the Python call per macro step.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from mbs_jitter.sadm import kernel as K
from mbs_jitter.sadm.params import SadmConfig
from mbs_jitter.sadm.simulate import (
    KernelArrays,
    pack_parameters,
    raise_divergence,
    speed_schedule_arrays,
    warm_up,
)

__all__ = ["SadmStepper", "CosimOutput", "StepperSnapshot", "CosimRun", "couple_rigid_inertia"]


@dataclass(frozen=True)
class CosimOutput:
    """What one macro step returns (arrays of shape (n_wings,), SI units).

    Attributes
    ----------
    t_end_s : time at the end of the macro step [s].
    torque_mean_Nm : mean of C_m over the step, on the array, positive about the joint axis.
    torque_end_Nm : C_m at the end of the step (with the end joint state used by the kernel).
    dtorque_dangle_Nm_per_rad : dC_m/dtheta_j = -K_Gear.
    dtorque_drate_Nms_per_rad : dC_m/domega_j at the end of the step (gearbox friction slope, <= 0).
    hub_torque_mean_Nm : mean torque on the hub about the joint axis: -C_m - J d(omega)/dt.
    rotor_angle_rad, rotor_rate_rad_s : motor state at the end of the step.
    currents_A : (n_wings, 2) phase currents A, B at the end of the step.
    """

    t_end_s: float
    torque_mean_Nm: np.ndarray
    torque_end_Nm: np.ndarray
    dtorque_dangle_Nm_per_rad: np.ndarray
    dtorque_drate_Nms_per_rad: np.ndarray
    hub_torque_mean_Nm: np.ndarray
    rotor_angle_rad: np.ndarray
    rotor_rate_rad_s: np.ndarray
    currents_A: np.ndarray


@dataclass(frozen=True)
class StepperSnapshot:
    """Immutable copy of a stepper's state (time and kernel arrays)."""

    step: int
    state: np.ndarray
    bridge: np.ndarray
    energy: np.ndarray


class SadmStepper:
    """Advance the SADM (all wings, one driver) by macro steps against an external structure.

    Parameters
    ----------
    cfg : validated SADM parameters (``duration_s`` and ``output_rate_hz`` are not used).
    macro_dt_s : macro step H [s]; an integer multiple of ``cfg.dt_s``.

    Raises
    ------
    ValueError
        ``macro_dt_s`` not a positive integer multiple of the fine step.
    """

    def __init__(self, cfg: SadmConfig, macro_dt_s: float):
        ratio = macro_dt_s / cfg.dt_s
        if not (macro_dt_s > 0.0 and ratio >= 1.0 - 1e-9 and abs(ratio - round(ratio)) <= 1e-6):
            raise ValueError(f"macro_dt_s = {macro_dt_s} must be a positive integer multiple of dt_s = {cfg.dt_s}")
        self._cfg = cfg
        self._nsub = int(round(ratio))
        self._fp, self._ip = pack_parameters(cfg, K.LOAD_PRESCRIBED)
        self._ip[K.Q_NPER] = self._nsub
        self._sched = speed_schedule_arrays(cfg)
        nw = cfg.n_wings
        self._arrays = KernelArrays.initial(nw)
        self._traj = np.zeros((nw, 4))
        self._fail = np.zeros(2, dtype=np.int64)
        self._om = np.zeros((1, nw, K.N_M))
        self._os = np.zeros((1, nw, K.N_S))
        self._oe = np.zeros((1, nw, K.N_E))
        self._on = np.zeros(1, dtype=np.int64)
        self._step = 0
        warm_up()

    @property
    def config(self) -> SadmConfig:
        """The parameters."""
        return self._cfg

    @property
    def macro_dt_s(self) -> float:
        """Macro step H [s]."""
        return self._nsub * self._cfg.dt_s

    @property
    def t_s(self) -> float:
        """Current time [s]."""
        return self._step * self._cfg.dt_s

    def snapshot(self) -> StepperSnapshot:
        """Immutable copy of the current state."""
        a = self._arrays.copy()
        for arr in (a.state, a.bridge, a.energy):
            arr.flags.writeable = False
        return StepperSnapshot(self._step, a.state, a.bridge, a.energy)

    def restore(self, snap: StepperSnapshot) -> None:
        """Return to a state given by :meth:`snapshot` (e.g. to redo a macro step)."""
        self._step = snap.step
        self._arrays.state[:] = snap.state
        self._arrays.bridge[:] = snap.bridge
        self._arrays.energy[:] = snap.energy

    def energies_J(self) -> dict[str, np.ndarray]:
        """Cumulative energies (n_wings,) [J] since the start (see ``simulate.ENERGY_CHANNELS``)."""
        from mbs_jitter.sadm.simulate import ENERGY_CHANNELS

        return {k: self._arrays.energy[:, i].copy() for k, i in ENERGY_CHANNELS.items()}

    def _wings(self, name: str, value) -> np.ndarray:
        arr = np.broadcast_to(np.asarray(value, dtype=float), (self._cfg.n_wings,))
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} = {value!r} must be finite")
        return arr

    def advance(
        self,
        theta_j_rad,
        omega_j_rad_s,
        theta_j_end_rad=None,
        omega_j_end_rad_s=None,
    ) -> CosimOutput:
        """Advance by one macro step.

        Parameters
        ----------
        theta_j_rad, omega_j_rad_s : joint angle [rad] and rate [rad/s] at the start, scalar or (n_wings,).
        theta_j_end_rad, omega_j_end_rad_s : optional values at the end (both or neither): cubic
            Hermite trajectory inside the step instead of the linear extrapolation.

        Returns
        -------
        CosimOutput

        Raises
        ------
        SadmDivergenceError
            The kernel diverged; the stepper state is then invalid.
        """
        H = self.macro_dt_s
        th0 = self._wings("theta_j_rad", theta_j_rad)
        w0 = self._wings("omega_j_rad_s", omega_j_rad_s)
        tr = self._traj
        tr[:, 0] = th0
        tr[:, 1] = w0
        if (theta_j_end_rad is None) != (omega_j_end_rad_s is None):
            raise ValueError("give both theta_j_end_rad and omega_j_end_rad_s, or neither")
        if theta_j_end_rad is None:
            tr[:, 2] = 0.0
            tr[:, 3] = 0.0
        else:
            th1 = self._wings("theta_j_end_rad", theta_j_end_rad)
            w1 = self._wings("omega_j_end_rad_s", omega_j_end_rad_s)
            dth = th1 - th0
            tr[:, 2] = (3.0 * dth - (2.0 * w0 + w1) * H) / H**2
            tr[:, 3] = (-2.0 * dth + (w0 + w1) * H) / H**3
        a = self._arrays
        w_rot0 = a.state[:, K.S_W].copy()
        st, sw, sth = self._sched
        status = K.advance(
            self._fp, self._ip, st, sw, sth, tr, a.state, a.bridge, a.energy,
            self._step, self._nsub, self._om, self._os, self._oe, self._on, self._fail,
        )  # fmt: skip
        if status != K.ST_OK:
            raise_divergence(status, self._fail, self._cfg, a.state)
        self._step += self._nsub
        c = self._cfg
        s = a.state
        wj = s[:, K.S_WG]
        r2 = wj * wj + c.gear_friction_eps_rad_s**2
        fr = -c.b_st_gear_nm * wj / np.sqrt(r2) - c.b_dyn_gear_nms_per_rad * wj
        dfr = -c.b_st_gear_nm * c.gear_friction_eps_rad_s**2 / (r2 * np.sqrt(r2)) - c.b_dyn_gear_nms_per_rad
        tq_end = c.k_gear_nm_per_rad * (s[:, K.S_TH] / c.n_red - s[:, K.S_THG]) + fr
        tq_mean = self._om[0, :, K.M_CM].copy()
        hub = -tq_mean - c.j_rotor_kgm2 * (s[:, K.S_W] - w_rot0) / H
        return CosimOutput(
            t_end_s=self.t_s,
            torque_mean_Nm=tq_mean,
            torque_end_Nm=tq_end,
            dtorque_dangle_Nm_per_rad=np.full(c.n_wings, -c.k_gear_nm_per_rad),
            dtorque_drate_Nms_per_rad=dfr,
            hub_torque_mean_Nm=hub,
            rotor_angle_rad=s[:, K.S_TH].copy(),
            rotor_rate_rad_s=s[:, K.S_W].copy(),
            currents_A=s[:, [K.S_IA, K.S_IB]].copy(),
        )


@dataclass(frozen=True)
class CosimRun:
    """Rigid inertia driven through the stepper: per macro step histories (n_macro, n_wings), SI units."""

    time_s: np.ndarray
    torque_mean_Nm: np.ndarray
    joint_angle_rad: np.ndarray
    joint_rate_rad_s: np.ndarray
    macro_dt_s: float
    wall_s: float


def couple_rigid_inertia(cfg: SadmConfig, macro_dt_s: float, inertia_kgm2: float | None = None) -> CosimRun:
    """Drive an external rigid inertia through :class:`SadmStepper` for ``cfg.duration_s``.

    The external structure is the rigid array plus the gearbox output,
    ``J = J_SA + J_Gear`` by default, integrated at the macro step with the mean
    torque and the friction slope treated implicitly::

        omega_1 = omega_0 + H Cbar / (J - H dC/domega)
        theta_1 = theta_0 + H (omega_0 + omega_1) / 2

    This reproduces :func:`mbs_jitter.sadm.simulate.simulate_rigid` (the
    monolithic rigid-load run): the check of the coupling scheme.
    """
    j = cfg.j_load_kgm2 if inertia_kgm2 is None else float(inertia_kgm2)
    if not j > 0.0:
        raise ValueError(f"inertia_kgm2 = {inertia_kgm2} must be > 0")
    stepper = SadmStepper(cfg, macro_dt_s)
    H = stepper.macro_dt_s
    n = int(math.floor(cfg.duration_s / H + 1e-9))
    nw = cfg.n_wings
    tq = np.zeros((n, nw))
    th_hist = np.zeros((n, nw))
    w_hist = np.zeros((n, nw))
    th = np.zeros(nw)
    w = np.zeros(nw)
    t0 = time.perf_counter()
    for k in range(n):
        out = stepper.advance(th, w)
        cbar = out.torque_mean_Nm
        # implicit in the friction slope evaluated at the start rate
        r2 = w * w + cfg.gear_friction_eps_rad_s**2
        d = -cfg.b_st_gear_nm * cfg.gear_friction_eps_rad_s**2 / (r2 * np.sqrt(r2)) - cfg.b_dyn_gear_nms_per_rad
        w1 = w + H * cbar / (j - H * d)
        th = th + 0.5 * H * (w + w1)
        w = w1
        tq[k] = cbar
        th_hist[k] = th
        w_hist[k] = w
    wall = time.perf_counter() - t0
    return CosimRun(np.arange(1, n + 1) * H, tq, th_hist, w_hist, H, wall)
