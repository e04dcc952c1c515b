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

Coupling schemes
----------------
``scheme="prescribed"`` (default): explicit, with the structure's trajectory
extrapolated over the macro step. Inside the step the kernel sees
``theta_j(tau) = theta_j0 + omega_j0 tau`` (start values only) or the cubic
Hermite through the start and end values (when the end is given, e.g. in an
iterated coupling). The structure then integrates its own step with the mean
torque. With the start-value extrapolation the joint angle seen by the spring is
in error by ``alpha H^2 / 2`` at the end of the step (``alpha`` the joint
acceleration): a stiffness-like error of relative order ``(omega_n H)^2 / 12`` on
the drive-train mode (2e-4 at 4.3 Hz and H = 1e-3 s), and no delay (hence no
negative damping) of order ``H``. The gearbox friction is evaluated at the
extrapolated rate; its slope ``dtorque_drate`` (up to ``B_stG / eps_G`` near zero
rate) is returned so the structure can treat it implicitly. The friction's own
time constant ``J eps_G / B_stG`` (7e-5 s with the reference values) is shorter
than a 1e-3 s macro step, so when the array comes close to sticking (fine
micro-steps) this scheme needs H = 1e-4 s.

``scheme="local"``: the stepper is given the structure's local inertia at the
joint ``J_loc`` (e.g. the array's rigid inertia about the axis plus ``J_Gear``);
inside the macro step the kernel integrates the joint at the fine step with
``J_loc theta_j'' = C_m + T_rest``, starting from the structure's start values,
where ``T_rest`` is the torque of the rest of the structure on the joint degree
of freedom, held constant over the step (the caller gives it; zero for a rigid
structure whose whole inertia is ``J_loc``). Friction and stick-slip are then
resolved at the fine step whatever H; the error is the variation of ``T_rest``
over the step. The stepper also returns its end joint state.

The stepper owns its kernel arrays; :meth:`SadmStepper.snapshot` and
:meth:`SadmStepper.restore` give immutable copies for iterated couplings.
A structure loop compiled with numba can call :func:`mbs_jitter._kernels.sadm.cosim_macro`
directly on the arrays of :meth:`SadmStepper.kernel_args` (a
:class:`~mbs_jitter._kernels.sadm.CosimKernelArgs`) and skip the Python call per macro step.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from mbs_io import read_only
from mbs_jitter._kernels import sadm as K
from mbs_jitter._kernels.sadm import CosimKernelArgs
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.sadm.simulate import (
    ENERGY_CHANNELS,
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
    t_end_s : float
        time at the end of the macro step [s].
    torque_mean_N_m : numpy.ndarray, shape (n_wings,)
        mean of C_m over the step [N m], on the array, positive about the joint axis.
    torque_end_N_m : numpy.ndarray, shape (n_wings,)
        C_m at the end of the step [N m] (with the end joint state used by the kernel).
    dtorque_dangle_N_m_per_rad : numpy.ndarray, shape (n_wings,)
        dC_m/dtheta_j = -K_Gear [N m/rad] (read-only, the same array every step).
    dtorque_drate_N_m_s_per_rad : numpy.ndarray, shape (n_wings,)
        dC_m/domega_j at the end of the step [N m s/rad] (gearbox friction slope, <= 0).
    hub_torque_mean_N_m : numpy.ndarray, shape (n_wings,)
        mean torque on the hub about the joint axis [N m]: -C_m - J d(omega)/dt (stator,
        gearbox housing and bearing reactions together; rotor axis parallel to the joint axis).
    rotor_angle_rad : numpy.ndarray, shape (n_wings,)
        motor (rotor) angle at the end of the step [rad].
    rotor_rate_rad_s : numpy.ndarray, shape (n_wings,)
        motor (rotor) rate at the end of the step [rad/s].
    currents_A : numpy.ndarray, shape (n_wings, 2)
        phase currents A, B at the end of the step [A].
    joint_angle_end_rad : numpy.ndarray, shape (n_wings,)
        the joint angle at the end of the step [rad] as the kernel moved it (the extrapolated or
        Hermite motion, or the local-inertia motion).
    joint_rate_end_rad_s : numpy.ndarray, shape (n_wings,)
        the joint rate at the end of the step [rad/s], likewise.
    """

    t_end_s: float
    torque_mean_N_m: np.ndarray
    torque_end_N_m: np.ndarray
    dtorque_dangle_N_m_per_rad: np.ndarray
    dtorque_drate_N_m_s_per_rad: np.ndarray
    hub_torque_mean_N_m: np.ndarray
    rotor_angle_rad: np.ndarray
    rotor_rate_rad_s: np.ndarray
    currents_A: np.ndarray
    joint_angle_end_rad: np.ndarray
    joint_rate_end_rad_s: np.ndarray


@dataclass(frozen=True)
class StepperSnapshot:
    """Immutable copy of a stepper's state (time and kernel arrays).

    Attributes
    ----------
    step : int
        fine steps done since the start (the time is ``step * cfg.dt_s`` [s]).
    state : numpy.ndarray, shape (n_wings, N_S)
        the kernel state of every wing (read-only; channels and units of
        :data:`mbs_jitter.sadm.simulate.STATE_CHANNELS`).
    bridge : numpy.ndarray, shape (n_wings, N_B)
        the bridge states, +1 / -1 per phase (int, read-only, dimensionless).
    energy : numpy.ndarray, shape (n_wings, N_E)
        the cumulative energies [J] (read-only; channels of
        :data:`mbs_jitter.sadm.simulate.ENERGY_CHANNELS`).
    """

    step: int
    state: np.ndarray
    bridge: np.ndarray
    energy: np.ndarray


class SadmStepper:
    """Advance the SADM (all wings, one driver) by macro steps against an external structure.

    Parameters
    ----------
    cfg : SadmConfig
        validated SADM parameters (``duration_s`` and ``output_rate_hz`` are not used).
    macro_dt_s : float
        macro step H [s]; an integer multiple of ``cfg.dt_s``.
    scheme : {"prescribed", "local"}, optional
        the coupling scheme (see the module docstring).
    joint_inertia_kg_m2 : float or array_like, shape (n_wings,), optional
        local inertia at the joint J_loc [kg m^2]; required by (and only by) the ``"local"`` scheme.

    Raises
    ------
    ValueError
        ``macro_dt_s`` not a positive integer multiple of the fine step; unknown
        scheme; missing, superfluous or non-positive ``joint_inertia_kg_m2``.
    """

    def __init__(
        self,
        cfg: SadmConfig,
        macro_dt_s: float,
        scheme: str = "prescribed",
        joint_inertia_kg_m2: ArrayLike | None = None,
    ):
        ratio = macro_dt_s / cfg.dt_s
        if not (macro_dt_s > 0.0 and ratio >= 1.0 - 1e-9 and abs(ratio - round(ratio)) <= 1e-6):
            raise ValueError(f"macro_dt_s = {macro_dt_s} must be a positive integer multiple of dt_s = {cfg.dt_s}")
        if scheme not in ("prescribed", "local"):
            raise ValueError(f"scheme = {scheme!r}: expected 'prescribed' or 'local'")
        if (scheme == "local") != (joint_inertia_kg_m2 is not None):
            raise ValueError("joint_inertia_kg_m2 is required by scheme='local' and only by it")
        self._cfg = cfg
        self._scheme = scheme
        self._nsub = int(round(ratio))
        jmin = None
        if scheme == "local":
            jmin = float(np.min(np.asarray(joint_inertia_kg_m2, dtype=float)))
        self._fp, self._ip = pack_parameters(cfg, K.LOAD_LOCAL if scheme == "local" else K.LOAD_PRESCRIBED,
                                             steps_per_output=self._nsub,
                                             joint_inertia_kg_m2=jmin if jmin is not None and jmin > 0.0 else None)
        self._sched = speed_schedule_arrays(cfg)
        nw = cfg.n_wings
        self._arrays = KernelArrays.initial(nw)
        self._traj = np.zeros((nw, 4))
        self._fail = np.zeros(2, dtype=np.int64)
        self._om = np.zeros((1, nw, K.N_M))
        self._os = np.zeros((1, nw, K.N_S))
        self._oe = np.zeros((1, nw, K.N_E))
        self._on = np.zeros(1, dtype=np.int64)
        self._joint = np.zeros((nw, 4))
        if scheme == "local":
            jl = np.broadcast_to(np.asarray(joint_inertia_kg_m2, dtype=float), (nw,))
            if not np.all(jl > 0.0):
                raise ValueError(f"joint_inertia_kg_m2 = {joint_inertia_kg_m2!r} must be > 0")
            self._joint[:, 3] = jl
        self._res = np.zeros((nw, K.N_C))
        self._dcdth = read_only(np.full(nw, -cfg.k_gear_N_m_per_rad))
        self._step = 0
        warm_up()

    @property
    def config(self) -> SadmConfig:
        """The parameters."""
        return self._cfg

    @property
    def scheme(self) -> str:
        """Coupling scheme, ``"prescribed"`` or ``"local"``."""
        return self._scheme

    @property
    def macro_dt_s(self) -> float:
        """Macro step H [s]."""
        return self._nsub * self._cfg.dt_s

    @property
    def t_s(self) -> float:
        """Current time [s]."""
        return self._step * self._cfg.dt_s

    def kernel_args(self) -> CosimKernelArgs:
        """The kernel arrays of this stepper, for calling :func:`~mbs_jitter._kernels.sadm.cosim_macro` from numba.

        Returns
        -------
        CosimKernelArgs
            the parameters, schedule, state and output arrays (the stepper's own, not copies) and
            the current fine step.
        """
        st, sw, sth = self._sched
        a = self._arrays
        return CosimKernelArgs(
            self._fp, self._ip, st, sw, sth, self._traj, a.state, a.bridge, a.energy, self._nsub, self._step,
            self._om, self._os, self._oe, self._on, self._fail, self._joint, self._res,
        )  # fmt: skip

    def snapshot(self) -> StepperSnapshot:
        """Immutable copy of the current state.

        Returns
        -------
        StepperSnapshot
            the fine-step count and read-only copies of the kernel arrays.
        """
        a = self._arrays
        return StepperSnapshot(self._step, read_only(a.state, None), read_only(a.bridge, None), read_only(a.energy, None))

    def restore(self, snap: StepperSnapshot) -> None:
        """Return to a state given by :meth:`snapshot` (e.g. to redo a macro step).

        Parameters
        ----------
        snap : StepperSnapshot
            a snapshot of this stepper (or of one with the same number of wings).
        """
        self._step = snap.step
        self._arrays.state[:] = snap.state
        self._arrays.bridge[:] = snap.bridge
        self._arrays.energy[:] = snap.energy

    def energies_J(self) -> dict[str, np.ndarray]:
        """Cumulative energies since the start (see ``simulate.ENERGY_CHANNELS``).

        Returns
        -------
        dict[str, numpy.ndarray]
            channel name -> energy of each wing, shape (n_wings,) [J] (copies).
        """
        return {k: self._arrays.energy[:, i].copy() for k, i in ENERGY_CHANNELS.items()}

    def advance(
        self,
        theta_j_rad: ArrayLike,
        omega_j_rad_s: ArrayLike,
        theta_j_end_rad: ArrayLike | None = None,
        omega_j_end_rad_s: ArrayLike | None = None,
        rest_torque_N_m: ArrayLike | None = None,
    ) -> CosimOutput:
        """Advance by one macro step.

        Parameters
        ----------
        theta_j_rad : float or array_like, shape (n_wings,)
            joint angle [rad] at the start.
        omega_j_rad_s : float or array_like, shape (n_wings,)
            joint rate [rad/s] at the start.
        theta_j_end_rad : float or array_like, shape (n_wings,), optional
            ``"prescribed"`` scheme only, the joint angle [rad] at the end (with
            ``omega_j_end_rad_s``, both or neither): cubic Hermite trajectory inside the step
            instead of the linear extrapolation.
        omega_j_end_rad_s : float or array_like, shape (n_wings,), optional
            ``"prescribed"`` scheme only, the joint rate [rad/s] at the end.
        rest_torque_N_m : float or array_like, shape (n_wings,), optional
            ``"local"`` scheme only, torque of the rest of the structure on the
            joint degree of freedom, constant over the step [N m] (default 0).

        Returns
        -------
        CosimOutput
            the torques, their slopes, the motor state and the end joint state.

        Raises
        ------
        ValueError
            Non-finite joint values, or only one of the end values.
        SadmDivergenceError
            The kernel diverged; the stepper state is then invalid.
        """
        j = self._joint
        j[:, 0] = theta_j_rad
        j[:, 1] = omega_j_rad_s
        has_end = theta_j_end_rad is not None
        if self._scheme == "local":
            if has_end or omega_j_end_rad_s is not None:
                raise ValueError("end values are not used by scheme='local' (give rest_torque_N_m instead)")
            j[:, 2] = 0.0 if rest_torque_N_m is None else rest_torque_N_m
            if not np.all(np.isfinite(j[:, 2])):
                raise ValueError(f"rest_torque_N_m = {rest_torque_N_m!r} must be finite")
        else:
            if rest_torque_N_m is not None:
                raise ValueError("rest_torque_N_m is used by scheme='local' only")
            if has_end != (omega_j_end_rad_s is not None):
                raise ValueError("give both theta_j_end_rad and omega_j_end_rad_s, or neither")
            if has_end:
                j[:, 2] = theta_j_end_rad
                j[:, 3] = omega_j_end_rad_s
        a = self._arrays
        st, sw, sth = self._sched
        res = self._res
        status = K.cosim_macro(
            self._fp, self._ip, st, sw, sth, self._traj, a.state, a.bridge, a.energy,
            self._step, self._nsub, self._om, self._os, self._oe, self._on, self._fail, j, has_end, res,
        )  # fmt: skip
        if status == K.ST_BADINPUT:
            raise ValueError(
                f"joint input of wing {int(self._fail[1])} is not finite: "
                f"theta_j_rad={theta_j_rad!r}, omega_j_rad_s={omega_j_rad_s!r}, "
                f"theta_j_end_rad={theta_j_end_rad!r}, omega_j_end_rad_s={omega_j_end_rad_s!r}"
            )
        if status != K.ST_OK:
            raise_divergence(status, self._fail, self._cfg, a.state)
        self._step += self._nsub
        return CosimOutput(
            t_end_s=self.t_s,
            torque_mean_N_m=res[:, K.C_MEAN].copy(),
            torque_end_N_m=res[:, K.C_END].copy(),
            dtorque_dangle_N_m_per_rad=self._dcdth,
            dtorque_drate_N_m_s_per_rad=res[:, K.C_DCDW].copy(),
            hub_torque_mean_N_m=res[:, K.C_HUB].copy(),
            rotor_angle_rad=res[:, K.C_TH].copy(),
            rotor_rate_rad_s=res[:, K.C_W].copy(),
            currents_A=res[:, K.C_IA : K.C_IB + 1].copy(),
            joint_angle_end_rad=a.state[:, K.S_THG].copy(),
            joint_rate_end_rad_s=a.state[:, K.S_WG].copy(),
        )


@dataclass(frozen=True)
class CosimRun:
    """Rigid inertia driven through the stepper: per macro step histories (n_macro, n_wings), SI units.

    Attributes
    ----------
    time_s : numpy.ndarray, shape (n_macro,)
        end time of each macro step [s].
    torque_mean_N_m : numpy.ndarray, shape (n_macro, n_wings)
        mean SADM output torque C_m over each macro step [N m].
    joint_angle_rad : numpy.ndarray, shape (n_macro, n_wings)
        joint angle at the end of each macro step [rad].
    joint_rate_rad_s : numpy.ndarray, shape (n_macro, n_wings)
        joint rate at the end of each macro step [rad/s].
    macro_dt_s : float
        the macro step H [s].
    wall_s : float
        wall-clock time of the loop over the macro steps [s].
    """

    time_s: np.ndarray
    torque_mean_N_m: np.ndarray
    joint_angle_rad: np.ndarray
    joint_rate_rad_s: np.ndarray
    macro_dt_s: float
    wall_s: float


def couple_rigid_inertia(
    cfg: SadmConfig,
    macro_dt_s: float,
    inertia_kg_m2: float | None = None,
    scheme: str = "prescribed",
    local_inertia_kg_m2: float | None = None,
) -> CosimRun:
    """Drive an external rigid inertia through :class:`SadmStepper` for ``cfg.duration_s``.

    The external structure is the rigid array plus the gearbox output,
    ``J = J_SA + J_Gear`` by default, integrated at the macro step H with the
    mean torque. With the ``"prescribed"`` scheme the friction slope is treated
    implicitly::

        omega_1 = omega_0 + H Cbar / (J - H dC/domega(omega_0))
        theta_1 = theta_0 + H (omega_0 + omega_1) / 2

    With the ``"local"`` scheme and ``J_loc = J`` (``local_inertia_kg_m2`` None) the
    stepper integrates the joint with no rest torque and the structure takes the
    stepper's end joint state (a rigid structure's whole dynamics is the local one).
    With another ``J_loc`` the structure integrates itself with the mean torque as
    above (no friction slope) and gives the rest torque of the previous step,
    ``T_rest = (J_loc / J - 1) Cbar_prev``, as a flexible structure would give the
    torque of its modes: a test of the local scheme with a mismatched local inertia.

    Both reproduce :func:`mbs_jitter.sadm.simulate.simulate_rigid` (the monolithic
    rigid-load run): the check of the coupling schemes.

    Parameters
    ----------
    cfg : SadmConfig
        validated SADM parameters (``duration_s`` sets the length of the run).
    macro_dt_s : float
        macro step H [s]; an integer multiple of ``cfg.dt_s``.
    inertia_kg_m2 : float, optional
        the external rigid inertia ``J`` [kg m^2] (> 0); default ``J_SA + J_Gear``
        (``cfg.j_load_kg_m2``).
    scheme : {"prescribed", "local"}, optional
        the coupling scheme.
    local_inertia_kg_m2 : float, optional
        ``"local"`` scheme only, the stepper's ``J_loc`` [kg m^2]; default ``J``.

    Returns
    -------
    CosimRun
        the per macro step histories.

    Raises
    ------
    ValueError
        A non-positive ``inertia_kg_m2``, ``local_inertia_kg_m2`` without the ``"local"`` scheme, or
        what :class:`SadmStepper` refuses.
    """
    j = cfg.j_load_kg_m2 if inertia_kg_m2 is None else float(inertia_kg_m2)
    if not j > 0.0:
        raise ValueError(f"inertia_kg_m2 = {inertia_kg_m2} must be > 0")
    local = scheme == "local"
    jl = j if local_inertia_kg_m2 is None else float(local_inertia_kg_m2)
    if local_inertia_kg_m2 is not None and not local:
        raise ValueError("local_inertia_kg_m2 is used by scheme='local' only")
    adopt = local and local_inertia_kg_m2 is None
    stepper = SadmStepper(cfg, macro_dt_s, scheme, jl if local else None)
    H = stepper.macro_dt_s
    n = int(math.floor(cfg.duration_s / H + 1e-9))
    nw = cfg.n_wings
    tq = np.zeros((n, nw))
    th_hist = np.zeros((n, nw))
    w_hist = np.zeros((n, nw))
    th = np.zeros(nw)
    w = np.zeros(nw)
    eps2 = cfg.gear_friction_eps_rad_s**2
    rest = np.zeros(nw)
    t0 = time.perf_counter()
    for k in range(n):
        out = stepper.advance(th, w, rest_torque_N_m=rest) if local else stepper.advance(th, w)
        if adopt:
            th, w = out.joint_angle_end_rad, out.joint_rate_end_rad_s
        elif local:
            w1 = w + H * out.torque_mean_N_m / j
            th = th + 0.5 * H * (w + w1)
            w = w1
            rest = (jl / j - 1.0) * out.torque_mean_N_m
        else:
            r2 = w * w + eps2
            d = -cfg.b_st_gear_N_m * eps2 / (r2 * np.sqrt(r2)) - cfg.b_dyn_gear_N_m_s_per_rad
            w1 = w + H * out.torque_mean_N_m / (j - H * d)
            th = th + 0.5 * H * (w + w1)
            w = w1
        tq[k] = out.torque_mean_N_m
        th_hist[k] = th
        w_hist[k] = w
    wall = time.perf_counter() - t0
    return CosimRun(np.arange(1, n + 1) * H, tq, th_hist, w_hist, H, wall)
