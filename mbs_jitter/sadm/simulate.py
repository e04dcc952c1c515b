"""Rigid-load simulation of the SADM: validated config in, labelled result out.

The user tier over :mod:`mbs_jitter._kernels.sadm`: packs a :class:`SadmConfig`
into the kernel's plain arrays, runs it in chunks (bounded memory, an optional
progress callback, Ctrl-C returns what was computed), turns a divergence into a
:class:`SadmDivergenceError` with the time and the state, and returns a frozen
:class:`SadmRun` whose signals carry their units and the assumptions used.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mbs_io import freeze_fields
from mbs_jitter.errors import SimulationError
from mbs_jitter._kernels import sadm as K
from mbs_jitter.config.limits import MULTIRATE_FIDELITY
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.sadm.multirate import block_steps, joint_substeps

__all__ = [
    "SadmDivergenceError",
    "SadmRun",
    "simulate_rigid",
    "pack_parameters",
    "speed_schedule_arrays",
    "KernelArrays",
    "warm_up",
    "MEAN_CHANNELS",
    "STATE_CHANNELS",
    "ENERGY_CHANNELS",
]

FIDELITY_FLAGS = {"switched": K.FID_SWITCHED, "averaged": K.FID_AVERAGED, "ideal": K.FID_IDEAL,
                  MULTIRATE_FIDELITY: K.FID_MULTIRATE}

#: name -> (index, unit) of the means over each output interval
MEAN_CHANNELS = {
    "current_a_A": (K.M_IA, "A"),
    "current_b_A": (K.M_IB, "A"),
    "current_ref_a_A": (K.M_IAREF, "A"),
    "current_ref_b_A": (K.M_IBREF, "A"),
    "voltage_a_V": (K.M_VA, "V"),
    "voltage_b_V": (K.M_VB, "V"),
    "torque_em_N_m": (K.M_TEM, "N m"),
    "torque_detent_N_m": (K.M_TDET, "N m"),
    "torque_output_N_m": (K.M_CM, "N m"),
    "rotor_rate_rad_s": (K.M_W, "rad/s"),
    "output_rate_rad_s": (K.M_WG, "rad/s"),
    "tracking_error_sq_a_A2": (K.M_EA2, "A^2"),
    "tracking_error_sq_b_A2": (K.M_EB2, "A^2"),
}
#: name -> (index, unit) of the state at the end of each output interval
STATE_CHANNELS = {
    "current_a_end_A": (K.S_IA, "A"),
    "current_b_end_A": (K.S_IB, "A"),
    "measured_a_A": (K.S_IFA, "A"),
    "measured_b_A": (K.S_IFB, "A"),
    "pi_integrator_a_V": (K.S_ZA, "V"),
    "pi_integrator_b_V": (K.S_ZB, "V"),
    "rotor_angle_rad": (K.S_TH, "rad"),
    "rotor_rate_end_rad_s": (K.S_W, "rad/s"),
    "output_angle_rad": (K.S_THG, "rad"),
    "output_rate_end_rad_s": (K.S_WG, "rad/s"),
}
#: name -> index of the cumulative energies [J] at the end of each output interval
ENERGY_CHANNELS = {
    "electrical_in_J": K.E_IN,
    "copper_loss_J": K.E_CU,
    "em_work_J": K.E_EM,
    "motor_friction_J": K.E_FM,
    "gear_friction_J": K.E_FG,
    "output_work_J": K.E_OUT,
    "detent_work_J": K.E_DET,
}


class SadmDivergenceError(SimulationError):
    """The SADM simulation diverged (NaN, or a current or speed beyond its bound).

    Parameters
    ----------
    message : str
        the error's text (time, wing, bound and state).
    time_s : float
        the end of the failing fine step [s].
    wing : int
        the index of the wing that diverged.
    state : dict[str, float]
        that wing's state at ``time_s``, by the names of :data:`STATE_CHANNELS` (units in the names).
    """

    def __init__(self, message: str, time_s: float, wing: int, state: dict[str, float]):
        super().__init__(message)
        self.time_s = time_s
        self.wing = wing
        self.state = state


def pack_parameters(cfg: SadmConfig, load_mode: int, *, steps_per_output: int | None = None,
                    joint_inertia_kg_m2: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Kernel parameter vectors ``(fp (N_P,), ip (N_Q,))`` of a config, SI units.

    With the ``"averaged-multirate"`` fidelity, ``fp`` also holds the block tables of the current
    loop (:func:`mbs_jitter._kernels.sadm.multirate_tables`) after its ``N_P`` parameters, for the
    block length :func:`mbs_jitter.sadm.multirate.block_steps` chooses.

    Parameters
    ----------
    cfg : SadmConfig
        the validated parameters.
    load_mode : int
        the kernel's load model (``LOAD_RIGID``, ``LOAD_PRESCRIBED`` or ``LOAD_LOCAL`` of
        :mod:`mbs_jitter._kernels.sadm`).
    steps_per_output : int, optional
        fine steps per output interval (a co-simulation's macro step; default the config's).
    joint_inertia_kg_m2 : float, optional
        the smallest local joint inertia of a ``LOAD_LOCAL`` run [kg m^2] (bounds the block of the
        multi-rate level by the joint's mode on the gearbox stiffness).

    Returns
    -------
    fp : numpy.ndarray, shape (N_P,) or (N_P + TAB_W M,)
        the float parameters, SI units (and the multi-rate block tables).
    ip : numpy.ndarray, shape (N_Q,)
        the integer parameters (int64: fidelity, load mode, micro-step ratio, carrier half steps,
        steps per output, the multi-rate level's joint sub-steps per block).
    """
    fp = np.zeros(K.N_P)
    fp[K.P_H] = cfg.dt_s
    fp[K.P_P] = cfg.pole_pairs
    fp[K.P_KT] = cfg.torque_constant_N_m_per_A
    fp[K.P_R] = cfg.r_ohm
    fp[K.P_L] = cfg.l_H
    fp[K.P_J] = cfg.j_rotor_kg_m2
    fp[K.P_BST] = cfg.b_st_N_m
    fp[K.P_BDYN] = cfg.b_dyn_N_m_s_per_rad
    fp[K.P_EPS] = cfg.friction_eps_rad_s
    fp[K.P_KD] = cfg.k_detent_N_m
    fp[K.P_IPEAK] = cfg.i_peak_A
    fp[K.P_VBUS] = cfg.v_bus_V
    fp[K.P_KP] = cfg.kp_V_per_A
    fp[K.P_KI] = cfg.ki_V_per_A_s
    fp[K.P_HYST] = cfg.hysteresis_A * cfg.kp_V_per_A / cfg.v_bus_V
    fp[K.P_AAF] = 1.0 - math.exp(-2.0 * math.pi * cfg.f_aa_hz * cfg.dt_s)
    fp[K.P_NRED] = cfg.n_red
    fp[K.P_KG] = cfg.k_gear_N_m_per_rad
    fp[K.P_JOUT] = cfg.j_load_kg_m2
    fp[K.P_BSTG] = cfg.b_st_gear_N_m
    fp[K.P_BDYNG] = cfg.b_dyn_gear_N_m_s_per_rad
    fp[K.P_EPSG] = cfg.gear_friction_eps_rad_s
    fp[K.P_DTH] = cfg.alpha_full_rad / cfg.mu
    fp[K.P_IBOUND] = cfg.current_bound_A
    fp[K.P_WBOUND] = cfg.speed_bound_rad_s
    fp[K.P_AEL], fp[K.P_BEL] = K.rl_step_factors(cfg.dt_s, cfg.r_ohm, cfg.l_H)
    ip = np.zeros(K.N_Q, dtype=np.int64)
    ip[K.Q_FID] = FIDELITY_FLAGS[cfg.fidelity]
    ip[K.Q_LOAD] = load_mode
    ip[K.Q_MU] = cfg.mu
    ip[K.Q_HALF] = cfg.carrier_half_steps
    ip[K.Q_NPER] = cfg.steps_per_output if steps_per_output is None else int(steps_per_output)
    ip[K.Q_JSUB] = 1
    if cfg.fidelity == MULTIRATE_FIDELITY:
        m = block_steps(cfg, load_mode, int(ip[K.Q_NPER]), joint_inertia_kg_m2)
        fp = np.concatenate([fp, K.multirate_tables(fp, m)])
        ip[K.Q_JSUB] = joint_substeps(cfg, load_mode, m, joint_inertia_kg_m2)
    return fp, ip


def speed_schedule_arrays(cfg: SadmConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rotor-side speed schedule ``(t_s, omega_rad_s, theta_cmd_rad)`` (K,) of a config.

    The output speed command is multiplied by N_red (motor side); the commanded
    angle is continuous at each change of speed or direction.

    Parameters
    ----------
    cfg : SadmConfig
        the validated parameters (``omega_sa_deg_s``, ``speed_schedule``, ``n_red``).

    Returns
    -------
    t_s : numpy.ndarray, shape (K,)
        the start time of each speed segment [s] (the first is 0).
    omega_rad_s : numpy.ndarray, shape (K,)
        the rotor-side commanded speed of each segment [rad/s].
    theta_cmd_rad : numpy.ndarray, shape (K,)
        the rotor-side commanded angle at each segment's start [rad].
    """
    times = [0.0] + [t for t, _ in cfg.speed_schedule]
    speeds = [cfg.omega_sa_deg_s] + [w for _, w in cfg.speed_schedule]
    w_rot = np.radians(np.array(speeds, dtype=float)) * cfg.n_red
    t = np.array(times, dtype=float)
    th = np.zeros_like(t)
    for k in range(1, t.size):
        th[k] = th[k - 1] + w_rot[k - 1] * (t[k] - t[k - 1])
    return t, w_rot, th


@dataclass(frozen=True)
class KernelArrays:
    """Mutable working arrays of a kernel run (state of every wing), kept private to one run or stepper.

    Attributes
    ----------
    state : numpy.ndarray, shape (n_wings, N_S)
        the kernel state of every wing (channels and units of :data:`STATE_CHANNELS`).
    bridge : numpy.ndarray, shape (n_wings, N_B)
        the bridge states, +1 / -1 per phase (int64, dimensionless).
    energy : numpy.ndarray, shape (n_wings, N_E)
        the cumulative energies [J] (channels of :data:`ENERGY_CHANNELS`).
    """

    state: np.ndarray  # (n_wings, N_S)
    bridge: np.ndarray  # (n_wings, N_B) int
    energy: np.ndarray  # (n_wings, N_E)

    @classmethod
    def initial(cls, n_wings: int) -> "KernelArrays":
        """Rotor aligned with the first reference (theta = 0), currents zero, bridges at +V_bus.

        Parameters
        ----------
        n_wings : int
            the number of wings.

        Returns
        -------
        KernelArrays
            the initial arrays.
        """
        return cls(np.zeros((n_wings, K.N_S)), np.ones((n_wings, K.N_B), dtype=np.int64), np.zeros((n_wings, K.N_E)))

    def copy(self) -> "KernelArrays":
        """Independent copy of the arrays.

        Returns
        -------
        KernelArrays
            the copy.
        """
        return KernelArrays(self.state.copy(), self.bridge.copy(), self.energy.copy())


def state_dict(state_row: np.ndarray) -> dict[str, float]:
    """Named state of one wing (SI units in the names).

    Parameters
    ----------
    state_row : numpy.ndarray, shape (N_S,)
        one wing's row of the kernel state.

    Returns
    -------
    dict[str, float]
        name of :data:`STATE_CHANNELS` -> value.
    """
    return {name: float(state_row[idx]) for name, (idx, _) in STATE_CHANNELS.items()}


def raise_divergence(status: int, fail: np.ndarray, cfg: SadmConfig, state: np.ndarray) -> None:
    """Raise :class:`SadmDivergenceError` for a kernel status other than ``ST_OK``.

    Parameters
    ----------
    status : int
        the kernel's status (``ST_CURRENT`` for a current beyond its bound; any other: a
        non-finite or excessive rotor speed).
    fail : numpy.ndarray, shape (2,)
        the kernel's failure record: the failing fine step and the wing (int64).
    cfg : SadmConfig
        the parameters of the run (fine step and bounds).
    state : numpy.ndarray, shape (n_wings, N_S)
        the kernel state at the end of the failing step.

    Raises
    ------
    SadmDivergenceError
        Always, with the time, the wing and its named state.
    """
    t = float((fail[0] + 1) * cfg.dt_s)  # end of the failing step: the state shown
    wing = int(fail[1])
    st = state_dict(state[wing])
    why = (
        f"a phase current beyond current_bound_A = {cfg.current_bound_A} A"
        if status == K.ST_CURRENT
        else f"a non-finite rotor speed or one beyond speed_bound_rad_s = {cfg.speed_bound_rad_s} rad/s"
    )
    shown = ", ".join(f"{k}={v:.6g}" for k, v in st.items())
    raise SadmDivergenceError(f"SADM simulation diverged at t = {t:.6f} s (wing {wing}): {why}; state: {shown}", t, wing, st)


@dataclass(frozen=True)
class SadmRun:
    """Result of a rigid-load SADM simulation.

    Attributes
    ----------
    config : SadmConfig
        the validated parameters used.
    time_s : numpy.ndarray, shape (n_out,)
        end time of each output interval [s].
    means : numpy.ndarray, shape (n_out, n_wings, N_M)
        means over each interval, channels (and their units) :data:`MEAN_CHANNELS`.
    states : numpy.ndarray, shape (n_out, n_wings, N_S)
        state at the end of each interval, channels (and their units) :data:`STATE_CHANNELS`.
    energies : numpy.ndarray, shape (n_out, n_wings, N_E)
        cumulative energies [J], :data:`ENERGY_CHANNELS`.
    n_micro : numpy.ndarray, shape (n_out,)
        micro-step index of the reference at the end of each interval (int64, dimensionless).
    wall_s : float
        wall-clock time of the kernel (compile excluded) [s].
    steps : int
        fine steps computed (dimensionless).
    interrupted : bool, optional
        True when the run was stopped early (Ctrl-C); arrays hold what was computed.
    assumptions : dict[str, float], optional
        the assumed (non-paper) parameter values the result rests on, units in the names
        (:meth:`SadmConfig.assumptions`).
    """

    config: SadmConfig
    time_s: np.ndarray
    means: np.ndarray
    states: np.ndarray
    energies: np.ndarray
    n_micro: np.ndarray
    wall_s: float
    steps: int
    interrupted: bool = False
    assumptions: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        freeze_fields(self, ("time_s", "means", "states", "energies", "n_micro"), dtype=None)

    @property
    def steps_per_s(self) -> float:
        """Fine steps per wall-clock second of the kernel [1/s]."""
        return self.steps / self.wall_s if self.wall_s > 0 else float("inf")

    @property
    def output_dt_s(self) -> float:
        """Output interval [s]."""
        return 1.0 / self.config.output_rate_hz

    def signal(self, name: str, wing: int = 0) -> np.ndarray:
        """One named signal (n_out,) of one wing: a mean, a state snapshot or a cumulative energy.

        Parameters
        ----------
        name : str
            a name of :data:`MEAN_CHANNELS`, :data:`STATE_CHANNELS` or :data:`ENERGY_CHANNELS`.
        wing : int, optional
            the wing's index.

        Returns
        -------
        numpy.ndarray, shape (n_out,)
            the signal, in the unit :meth:`unit` gives (a read-only view).

        Raises
        ------
        ValueError
            An unknown name (the known ones listed) or a wing out of range.
        """
        if not 0 <= wing < self.means.shape[1]:
            raise ValueError(f"wing = {wing} outside [0, {self.means.shape[1] - 1}]")
        if name in MEAN_CHANNELS:
            return self.means[:, wing, MEAN_CHANNELS[name][0]]
        if name in STATE_CHANNELS:
            return self.states[:, wing, STATE_CHANNELS[name][0]]
        if name in ENERGY_CHANNELS:
            return self.energies[:, wing, ENERGY_CHANNELS[name]]
        known = sorted([*MEAN_CHANNELS, *STATE_CHANNELS, *ENERGY_CHANNELS])
        raise ValueError(f"unknown signal {name!r}; known: {', '.join(known)}")

    @staticmethod
    def unit(name: str) -> str:
        """Unit of a named signal.

        Parameters
        ----------
        name : str
            a name of :data:`MEAN_CHANNELS`, :data:`STATE_CHANNELS` or :data:`ENERGY_CHANNELS`.

        Returns
        -------
        str
            the unit (``"J"`` for an energy).

        Raises
        ------
        ValueError
            An unknown name.
        """
        if name in MEAN_CHANNELS:
            return MEAN_CHANNELS[name][1]
        if name in STATE_CHANNELS:
            return STATE_CHANNELS[name][1]
        if name in ENERGY_CHANNELS:
            return "J"
        raise ValueError(f"unknown signal {name!r}")

    def to_dataset(self):
        """The run as an ``xarray.Dataset`` (dims ``time``, ``wing``), units and assumptions in the attributes.

        Every mean, state and cumulative-energy channel is a variable named as in
        :data:`MEAN_CHANNELS`, :data:`STATE_CHANNELS` and :data:`ENERGY_CHANNELS`.

        Returns
        -------
        xarray.Dataset
            every variable with its ``units``; ``config_json`` and ``assumptions_json`` among the attributes.
        """
        import xarray as xr

        data = {}
        for table, arr in ((MEAN_CHANNELS, self.means), (STATE_CHANNELS, self.states)):
            for name, (idx, unit) in table.items():
                data[name] = (("time", "wing"), np.array(arr[:, :, idx]), {"units": unit})
        for name, idx in ENERGY_CHANNELS.items():
            data[name] = (("time", "wing"), np.array(self.energies[:, :, idx]), {"units": "J"})
        data["micro_step_index"] = (("time",), np.array(self.n_micro), {"units": "1"})
        attrs = {
            "title": "SADM rigid-load run",
            "source": "Sanfedino et al. 2017, section 2; reference-case.md",
            "config_json": self.config.model_dump_json(),
            "assumptions_json": json.dumps(self.assumptions),
            "interrupted": int(self.interrupted),
            "output_interval_s": self.output_dt_s,
        }
        coords = {"time": ("time", np.array(self.time_s), {"units": "s", "long_name": "end of output interval"}),
                  "wing": ("wing", np.arange(self.means.shape[1]))}  # fmt: skip
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def plot(self, kind: str = "torques", *, t_window_s: tuple[float, float] | None = None, wing: int = 0,
             label: str = "run"):
        """The run's figure (a matplotlib Figure; nothing shown or saved, no backend chosen).

        Parameters
        ----------
        kind : {"torques", "position"}, optional
            ``"torques"``: electromagnetic, detent and motor torques (paper Fig. 9,
            :func:`mbs_jitter.sadm.plots.plot_torque_histories`); ``"position"``: array angle and rate
            (paper Fig. 10, :func:`mbs_jitter.sadm.plots.plot_position_rate`).
        t_window_s : tuple of float, optional
            (start, end) time range shown [s] (default: the whole run).
        wing : int, optional
            the wing shown.
        label : str, optional
            the run's name in the titles and the legend.

        Returns
        -------
        matplotlib.figure.Figure
            the figure.

        Raises
        ------
        ValueError
            An unknown ``kind``.
        """
        from mbs_jitter.sadm import plots

        figures = {"torques": plots.plot_torque_histories, "position": plots.plot_position_rate}
        if kind not in figures:
            raise ValueError(f"kind = {kind!r}: must be one of {', '.join(repr(k) for k in figures)}")
        return figures[kind]({label: self}, t_window_s, wing)

    def stored_energy_J(self, wing: int = 0) -> dict[str, np.ndarray]:
        """Stored energies (n_out,) [J] from the end-of-interval states: magnetic, kinetic, spring, detent.

        Parameters
        ----------
        wing : int, optional
            the wing's index.

        Returns
        -------
        dict[str, numpy.ndarray]
            ``magnetic_J``, ``kinetic_J``, ``spring_J``, ``detent_J`` -> shape (n_out,) [J].
        """
        c = self.config
        s = self.states[:, wing, :]
        p = c.pole_pairs
        delta = s[:, K.S_TH] / c.n_red - s[:, K.S_THG]
        return {
            "magnetic_J": 0.5 * c.l_H * (s[:, K.S_IA] ** 2 + s[:, K.S_IB] ** 2),
            "kinetic_J": 0.5 * c.j_rotor_kg_m2 * s[:, K.S_W] ** 2 + 0.5 * c.j_load_kg_m2 * s[:, K.S_WG] ** 2,
            "spring_J": 0.5 * c.k_gear_N_m_per_rad * delta**2,
            "detent_J": c.k_detent_N_m * (1.0 - np.cos(4 * p * s[:, K.S_TH])) / (4 * p),
        }


def warm_up() -> float:
    """Compile the kernels (rigid run and co-simulation step), or load them from numba's on-disk cache.

    Returns
    -------
    float
        the time taken [s].
    """
    t0 = time.perf_counter()
    cfg = SadmConfig(duration_s=1e-3, n_wings=1)
    fp, ip = pack_parameters(cfg, K.LOAD_RIGID)
    st, sw, sth = speed_schedule_arrays(cfg)
    a = KernelArrays.initial(1)
    out = (np.zeros((1, 1, K.N_M)), np.zeros((1, 1, K.N_S)), np.zeros((1, 1, K.N_E)), np.zeros(1, dtype=np.int64))
    fail = np.zeros(2, dtype=np.int64)
    K.advance(fp, ip, st, sw, sth, np.zeros((1, 4)), a.state, a.bridge, a.energy, 0, 0, *out, fail)
    ip[K.Q_LOAD] = K.LOAD_PRESCRIBED
    res = np.zeros((1, K.N_C))
    ip[K.Q_NPER] = 1
    K.cosim_macro(fp, ip, st, sw, sth, np.zeros((1, 4)), a.state, a.bridge, a.energy, 0, 1, *out, fail, np.zeros((1, 4)), False, res)
    return time.perf_counter() - t0


def simulate_rigid(
    cfg: SadmConfig,
    *,
    chunk_steps: int = 2_000_000,
    progress: Callable[[float], None] | None = None,
) -> SadmRun:
    """Simulate the SADM on its rigid load J_Gear + J_SA for ``cfg.duration_s``.

    Every wing starts at rest with its rotor aligned with the first reference
    and zero phase currents (start-up included). The hub is fixed.

    Parameters
    ----------
    cfg : SadmConfig
        validated parameters (mu, fidelity, dt_s, duration_s, output_rate_hz, ...).
    chunk_steps : int, optional
        fine steps per kernel call (rounded to output intervals); bounds
        the time between progress reports.
    progress : Callable[[float], None], optional
        callback receiving the simulated time [s] after each chunk.

    Returns
    -------
    SadmRun
        the labelled histories, the run's timing and the assumptions.

    Raises
    ------
    SadmDivergenceError
        NaN, or a phase current or rotor speed beyond its bound; names time and state.
    """
    warm_up()
    fp, ip = pack_parameters(cfg, K.LOAD_RIGID)
    st, sw, sth = speed_schedule_arrays(cfg)
    nw = cfg.n_wings
    nper = cfg.steps_per_output
    n_total = cfg.n_steps
    n_out = n_total // nper
    arrays = KernelArrays.initial(nw)
    traj = np.zeros((nw, 4))
    fail = np.zeros(2, dtype=np.int64)
    means = np.zeros((n_out, nw, K.N_M))
    states = np.zeros((n_out, nw, K.N_S))
    energies = np.zeros((n_out, nw, K.N_E))
    nmicro = np.zeros(n_out, dtype=np.int64)
    chunk_out = max(1, chunk_steps // nper)
    done_out = 0
    wall = 0.0
    interrupted = False
    try:
        while done_out < n_out:
            m = min(chunk_out, n_out - done_out)
            sl = slice(done_out, done_out + m)
            t0 = time.perf_counter()
            status = K.advance(
                fp, ip, st, sw, sth, traj, arrays.state, arrays.bridge, arrays.energy,
                done_out * nper, m * nper, means[sl], states[sl], energies[sl], nmicro[sl], fail,
            )  # fmt: skip
            wall += time.perf_counter() - t0
            if status != K.ST_OK:
                raise_divergence(status, fail, cfg, arrays.state)
            done_out += m
            if progress is not None:
                progress(done_out * nper * cfg.dt_s)
    except KeyboardInterrupt:
        interrupted = True
    sl = slice(0, done_out)
    return SadmRun(
        config=cfg,
        time_s=np.arange(1, done_out + 1) * nper * cfg.dt_s,
        means=means[sl].copy() if interrupted else means,
        states=states[sl].copy() if interrupted else states,
        energies=energies[sl].copy() if interrupted else energies,
        n_micro=nmicro[sl].copy() if interrupted else nmicro,
        wall_s=wall,
        steps=done_out * nper,
        interrupted=interrupted,
        assumptions=cfg.assumptions(),
    )
