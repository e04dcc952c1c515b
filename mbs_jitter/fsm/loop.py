"""The optical loop of the fast steering mirror (Sanfedino et al. 2017, Fig. 16), two camera models.

Per axis::

    jitter --(+)--> LOS --> camera --> y_meas --> PI --> x 1/2 (command) --> F_pz(s) --> theta_pz
             ^                                                                            |
             +------------------------------ x 2 (reflection) <---------------------------+

Camera models (:data:`CAMERA_MODELS`):

``"sampled"`` (default, a camera that can be built)
    Each frame integrates the line of sight over the exposure ``T_exp <= T`` ending at the frame
    instant ``k T`` (``T = 1 / frame_rate_hz``): ``y_k = (1/T_exp) int_{kT - T_exp}^{kT} LOS dt``.
    The measurement reaches the controller ``tau_CCD`` later (any delay, whole frames and a
    fraction); the PI runs at the frame rate on arrival, ``u_k = kp e_k + ki T sum_{j<k} e_j``
    (``e = -y``), and the command is held (zero-order hold) until the next frame's measurement
    arrives. The loop is a sampled-data loop at the frame rate: its discrete open loop is exact
    (:mod:`mbs_jitter.fsm.sampled`). In simulation the mirror runs at the fine step of the
    history (exact ZOH of the held voltage), the exposure is the trapezoidal integral of the
    line of sight over the frame's samples, the delay a delay line of whole fine steps.

``"paper-lowpass"`` (the paper's literal reading)
    A continuous first-order low-pass with its corner at the frame rate (10 frames/s -> 10 Hz)
    and a pure delay; the PI is continuous. Open loop
    ``L(s) = (kp + ki/s) * 1/2 * F_pz(s) * 2 * e^{-s tau} / (T s + 1)`` (the 1/2 and the 2
    cancel but are kept as parameters of the loop). It lets a PI cross over far above the
    Nyquist frequency of the frame rate, which no sampled camera allows. In simulation the
    delay is a delay line of ``tau / dt`` samples at the loop rate (no Pade approximation);
    the mirror and camera are discretised exactly with a zero-order hold of the voltage (and
    of the jitter between samples).

The controller gains are in V/rad (volt of command per radian of measured line of sight).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import expm

from mbs_io import freeze_fields
from mbs_jitter.config.limits import CAMERA_MODELS, DEFAULT_CAMERA_MODEL, MAX_FSM_FRAME_RATE_HZ
from mbs_jitter._kernels.fsm import fsm_loop_kernel, sampled_loop_kernel
from mbs_jitter.fsm.model import FsmParameterError, FsmParameters, check_positive

__all__ = [
    "mirror_matrices",
    "CAMERA_MODELS",
    "DEFAULT_CAMERA_MODEL",
    "DEFAULT_FRAME_RATE_HZ",
    "MAX_FSM_FRAME_RATE_HZ",
    "OPTICAL_GAIN",
    "COMMAND_GAIN",
    "CcdParameters",
    "PiGains",
    "FsmLoop",
    "FsmLoopResult",
    "open_loop_response",
    "rational_part",
    "plant_matrices",
    "zoh_discretise",
    "simulate_fsm_loop",
]

#: mechanical-to-optical reflection factor (paper, Fig. 16)
OPTICAL_GAIN = 2.0
#: command-side factor (paper, Fig. 16)
COMMAND_GAIN = 0.5
# the camera models (CAMERA_MODELS: the realisable sampled camera, DEFAULT_CAMERA_MODEL, and the paper's
# literal low-pass reading) and the highest frame rate (MAX_FSM_FRAME_RATE_HZ) are mbs_jitter.config.limits',
# shared with the [budget] and [campaign] tables and the fsm job's options
#: the paper's camera: 10 frames/s (section 4.3)
DEFAULT_FRAME_RATE_HZ = 10.0


@dataclass(frozen=True)
class CcdParameters:
    """The camera in the loop (see the module docstring for the two models).

    Attributes
    ----------
    delay_s : float
        processing delay tau_CCD from the end of a frame's exposure to the command, s, >= 0.
    frame_rate_hz : float
        frames per second, in (0, :data:`MAX_FSM_FRAME_RATE_HZ`] (paper: 10); for
        ``"paper-lowpass"`` the low-pass corner, Hz.
    model : str
        ``"sampled"`` (default) or ``"paper-lowpass"`` (:data:`CAMERA_MODELS`).
    exposure_fraction : float
        exposure over frame period, in (0, 1] (``"sampled"``; 1: the whole frame).
    """

    delay_s: float
    frame_rate_hz: float = DEFAULT_FRAME_RATE_HZ
    model: str = DEFAULT_CAMERA_MODEL
    exposure_fraction: float = 1.0

    def __post_init__(self) -> None:
        try:
            d = float(self.delay_s)
        except (TypeError, ValueError):
            raise FsmParameterError(f"CCD: delay_s must be a real number >= 0, got {self.delay_s!r}") from None
        if not np.isfinite(d) or d < 0.0:
            raise FsmParameterError(f"CCD: delay_s must be finite and >= 0, got {self.delay_s!r}")
        object.__setattr__(self, "delay_s", d)
        f = check_positive("CCD", "frame_rate_hz", self.frame_rate_hz)
        if f > MAX_FSM_FRAME_RATE_HZ:
            raise FsmParameterError(f"CCD: frame_rate_hz must be in (0, {MAX_FSM_FRAME_RATE_HZ:g}] frames/s, got "
                                    f"{self.frame_rate_hz!r}")
        object.__setattr__(self, "frame_rate_hz", f)
        if self.model not in CAMERA_MODELS:
            raise FsmParameterError(f"CCD: model must be one of {', '.join(CAMERA_MODELS)}, got {self.model!r}")
        e = check_positive("CCD", "exposure_fraction", self.exposure_fraction)
        if e > 1.0:
            raise FsmParameterError(f"CCD: exposure_fraction must be in (0, 1] (exposure over frame period), got "
                                    f"{self.exposure_fraction!r}")
        object.__setattr__(self, "exposure_fraction", e)

    @property
    def sampled(self) -> bool:
        """True for the sampled camera (discrete PI at the frame rate)."""
        return self.model == "sampled"

    @property
    def bandwidth_hz(self) -> float:
        """Low-pass corner of ``"paper-lowpass"``: the frame rate, Hz."""
        return self.frame_rate_hz

    @property
    def time_constant_s(self) -> float:
        """Low-pass time constant of ``"paper-lowpass"``, 1 / (2 pi f), s."""
        return 1.0 / (2.0 * np.pi * self.frame_rate_hz)

    @property
    def frame_period_s(self) -> float:
        """Frame period T = 1 / frame_rate_hz, s."""
        return 1.0 / self.frame_rate_hz

    @property
    def exposure_s(self) -> float:
        """Exposure T_exp = exposure_fraction * T, s."""
        return self.exposure_fraction / self.frame_rate_hz

    @property
    def nyquist_hz(self) -> float:
        """Nyquist frequency of the frame rate, Hz: no sampled loop crosses over above it."""
        return 0.5 * self.frame_rate_hz

    def to_dict(self) -> dict:
        """The camera's values (JSON-ready).

        Returns
        -------
        dict
            ``camera_model``, ``frame_rate_hz``, ``ccd_delay_s`` and the model's own values (the
            sampled camera's exposure, Nyquist frequency and delay in frames, or the low-pass corner).
        """
        out = {"camera_model": self.model, "frame_rate_hz": self.frame_rate_hz, "ccd_delay_s": self.delay_s}
        if self.sampled:
            out.update({"exposure_s": self.exposure_s, "exposure_fraction": self.exposure_fraction,
                        "nyquist_hz": self.nyquist_hz, "delay_frames": self.delay_s * self.frame_rate_hz})
        else:
            out.update({"ccd_bandwidth_hz": self.bandwidth_hz})
        return out


@dataclass(frozen=True)
class PiGains:
    """PI controller of one axis: ``u = -(kp + ki / s) y_meas``.

    Attributes
    ----------
    kp_V_per_rad : float
        proportional gain, V/rad.
    ki_V_per_rad_s : float
        integral gain, V/(rad s).
    """

    kp_V_per_rad: float
    ki_V_per_rad_s: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "kp_V_per_rad", check_positive("PI", "kp_V_per_rad", self.kp_V_per_rad))
        try:
            ki = float(self.ki_V_per_rad_s)
        except (TypeError, ValueError):
            raise FsmParameterError(f"PI: ki_V_per_rad_s must be a real number >= 0, got {self.ki_V_per_rad_s!r}") from None
        if not np.isfinite(ki) or ki < 0.0:
            raise FsmParameterError(f"PI: ki_V_per_rad_s must be finite and >= 0, got {self.ki_V_per_rad_s!r}")
        object.__setattr__(self, "ki_V_per_rad_s", ki)


@dataclass(frozen=True)
class FsmLoop:
    """One mirror axis in its optical loop: mirror, camera, controller and the optical factors.

    Attributes
    ----------
    mirror : FsmParameters
        the mirror axis.
    ccd : CcdParameters
        the camera.
    gains : PiGains
        the controller.
    optical_gain : float
        mechanical-to-optical reflection factor (:data:`OPTICAL_GAIN`).
    command_gain : float
        command-side factor (:data:`COMMAND_GAIN`).
    """

    mirror: FsmParameters
    ccd: CcdParameters
    gains: PiGains
    optical_gain: float = OPTICAL_GAIN
    command_gain: float = COMMAND_GAIN

    def __post_init__(self) -> None:
        object.__setattr__(self, "optical_gain", check_positive("FSM loop", "optical_gain", self.optical_gain))
        object.__setattr__(self, "command_gain", check_positive("FSM loop", "command_gain", self.command_gain))

    def with_gains(self, gains: PiGains) -> "FsmLoop":
        """The same loop with other controller gains.

        Parameters
        ----------
        gains : PiGains
            the new gains.

        Returns
        -------
        FsmLoop
            the new loop.
        """
        return FsmLoop(self.mirror, self.ccd, gains, self.optical_gain, self.command_gain)

    def with_delay(self, delay_s: float) -> "FsmLoop":
        """The same loop with another camera delay.

        Parameters
        ----------
        delay_s : float
            the new camera delay, s.

        Returns
        -------
        FsmLoop
            the new loop.
        """
        return FsmLoop(self.mirror, replace(self.ccd, delay_s=delay_s), self.gains, self.optical_gain,
                       self.command_gain)

    def assumptions(self) -> dict:
        """The values the loop rests on (JSON-ready).

        Returns
        -------
        dict
            ``mirror`` (:meth:`FsmParameters.to_dict`), the camera's values, the gains and the factors.
        """
        return {
            "mirror": self.mirror.to_dict(),
            **self.ccd.to_dict(),
            "kp_V_per_rad": self.gains.kp_V_per_rad,
            "ki_V_per_rad_s": self.gains.ki_V_per_rad_s,
            "optical_gain": self.optical_gain,
            "command_gain": self.command_gain,
        }


def _require_lowpass(loop: FsmLoop, what: str) -> None:
    if loop.ccd.sampled:
        raise FsmParameterError(f"{what}: defined for the 'paper-lowpass' camera; the sampled camera's open loop is "
                                "discrete (mbs_jitter.fsm.sampled)")


def mirror_matrices(loop: FsmLoop) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The mirror and amplifier of one axis, Eq. (15), with the command factor on the input.

    States (amplifier voltage V, tilt rad, tilt rate rad/s); ``x' = a x + b u`` with ``u`` the
    controller output (V/rad times rad: the command before the factor ``command_gain``, which
    ``b`` includes).

    Parameters
    ----------
    loop : FsmLoop
        the loop (its mirror and command factor).

    Returns
    -------
    a : ndarray, shape (3, 3)
        the state matrix.
    b : ndarray, shape (3,)
        the input vector.
    c_theta : ndarray, shape (3,)
        reads the mechanical tilt.
    """
    m = loop.mirror
    w, z, tau, g = m.omega_pz_rad_s, m.zeta_pz, m.tau_amp_s, m.g_pz_rad_per_V
    a = np.array([[-1.0 / tau, 0.0, 0.0], [0.0, 0.0, 1.0], [g * w * w, -w * w, -2.0 * z * w]])
    b = np.array([loop.command_gain / tau, 0.0, 0.0])
    return a, b, np.array([0.0, 1.0, 0.0])


def rational_part(loop: FsmLoop, s: np.ndarray, with_controller: bool = True) -> np.ndarray:
    """The open loop without its delay: ``L(s) e^{s tau}``, at complex ``s`` (rad/s).

    Parameters
    ----------
    loop : FsmLoop
        mirror, camera and controller.
    s : ndarray
        complex frequencies, rad/s (any shape).
    with_controller : bool, optional
        include the PI ``kp + ki / s`` (False: the plant ``1/2 F_pz(s) 2 / (T s + 1)`` only).

    Returns
    -------
    ndarray
        complex, of the shape of ``s`` (rad/V times V/rad: dimensionless with the controller).

    Raises
    ------
    FsmParameterError
        For the sampled camera (its open loop is discrete: :mod:`mbs_jitter.fsm.sampled`).
    """
    _require_lowpass(loop, "rational_part")
    m = loop.mirror
    w = m.omega_pz_rad_s
    f = m.g_pz_rad_per_V * w * w / ((m.tau_amp_s * s + 1.0) * (s * s + 2.0 * m.zeta_pz * w * s + w * w))
    h = 1.0 / (loop.ccd.time_constant_s * s + 1.0)
    out = loop.command_gain * loop.optical_gain * f * h
    if with_controller:
        out = out * (loop.gains.kp_V_per_rad + loop.gains.ki_V_per_rad_s / s)
    return out


def open_loop_response(loop: FsmLoop, s) -> np.ndarray:
    """Open-loop transfer ``L(s)`` with the exact delay ``e^{-s tau}``, at complex ``s`` (rad/s).

    Pass ``s = 1j * omega`` for the frequency response. Any shape; returns complex, same shape.
    The ``"paper-lowpass"`` camera only (the sampled loop: :func:`mbs_jitter.fsm.sampled.discrete_open_loop`).

    Parameters
    ----------
    loop : FsmLoop
        mirror, camera and controller.
    s : array_like
        complex frequencies, rad/s (any shape).

    Returns
    -------
    ndarray
        ``L(s)``, complex, of the shape of ``s``.

    Raises
    ------
    FsmParameterError
        For the sampled camera.
    """
    _require_lowpass(loop, "open_loop_response")
    s = np.asarray(s, dtype=complex)
    return rational_part(loop, s) * np.exp(-s * loop.ccd.delay_s)


def plant_matrices(loop: FsmLoop) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The continuous plant of one axis (mirror and camera, no controller and no delay).

    States (amplifier voltage V, mirror tilt rad, tilt rate rad/s, camera output rad); inputs
    (jitter rad, command V). The ``"paper-lowpass"`` camera only (the sampled loop:
    :func:`mirror_matrices`).

    Parameters
    ----------
    loop : FsmLoop
        the loop (its mirror, camera and optical factor).

    Returns
    -------
    a : ndarray, shape (4, 4)
        the state matrix.
    b : ndarray, shape (4, 2)
        the input matrix.
    c_theta : ndarray, shape (4,)
        reads the mechanical tilt.
    c_ccd : ndarray, shape (4,)
        reads the camera's (undelayed) measurement.
    d : ndarray, shape (4,)
        zeros.

    Raises
    ------
    FsmParameterError
        For the sampled camera.
    """
    _require_lowpass(loop, "plant_matrices")
    m = loop.mirror
    w, z, tau, g = m.omega_pz_rad_s, m.zeta_pz, m.tau_amp_s, m.g_pz_rad_per_V
    tc = loop.ccd.time_constant_s
    a = np.array(
        [
            [-1.0 / tau, 0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [g * w * w, -w * w, -2.0 * z * w, 0.0],
            [0.0, loop.optical_gain / tc, 0.0, -1.0 / tc],
        ]
    )
    b = np.array([[0.0, 1.0 / tau], [0.0, 0.0], [0.0, 0.0], [1.0 / tc, 0.0]])
    c_theta = np.array([0.0, 1.0, 0.0, 0.0])
    c_ccd = np.array([0.0, 0.0, 0.0, 1.0])
    return a, b, c_theta, c_ccd, np.zeros(4)


def zoh_discretise(a: np.ndarray, b: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation of ``x' = a x + b u`` at the step ``dt_s`` (s).

    ``x[k+1] = ad x[k] + bd u[k]`` (the matrix exponential of the augmented system).

    Parameters
    ----------
    a : ndarray, shape (ns, ns)
        the state matrix.
    b : ndarray, shape (ns, nu)
        the input matrix.
    dt_s : float
        the step, s.

    Returns
    -------
    ad : ndarray, shape (ns, ns)
        the discrete state matrix.
    bd : ndarray, shape (ns, nu)
        the discrete input matrix.
    """
    ns, nu = b.shape
    blk = np.zeros((ns + nu, ns + nu))
    blk[:ns, :ns] = a * dt_s
    blk[:ns, ns:] = b * dt_s
    e = expm(blk)
    return e[:ns, :ns], e[:ns, ns:]


@dataclass(frozen=True)
class FsmLoopResult:
    """Line of sight with the mirror loop, per axis, on the loop's time grid.

    Attributes
    ----------
    t_s : ndarray, shape (n,)
        time, s.
    axes : tuple[str, ...]
        axis names.
    los_open_rad : ndarray, shape (n, k)
        line of sight without correction (the input jitter), rad.
    los_rad : ndarray, shape (n, k)
        corrected line of sight, rad.
    mirror_angle_rad : ndarray, shape (n, k)
        mechanical mirror tilt, rad.
    voltage_V : ndarray, shape (n, k)
        mirror input voltage, V.
    switch_on_s : float
        time the loop is switched on, s.
    loop_dt_s : float
        loop step (and simulation step), s.
    delay_steps : int
        camera delay in loop steps.
    assumptions : Mapping[str, float | str | dict]
        the loop's values and the simulation choices (read-only mapping).
    measured_rad : ndarray, shape (n, k), or None
        the sampled camera's frame value arriving at the controller at each
        step (NaN where none arrives), rad; None for ``"paper-lowpass"``.
    """

    t_s: np.ndarray
    axes: tuple[str, ...]
    los_open_rad: np.ndarray
    los_rad: np.ndarray
    mirror_angle_rad: np.ndarray
    voltage_V: np.ndarray
    switch_on_s: float
    loop_dt_s: float
    delay_steps: int
    assumptions: Mapping[str, object]
    measured_rad: np.ndarray | None = None

    def __post_init__(self) -> None:
        freeze_fields(self, ("t_s", "los_open_rad", "los_rad", "mirror_angle_rad", "voltage_V", "measured_rad"),
                      mappings=("assumptions",))

    def to_dataset(self):
        """The loop's histories as an ``xarray.Dataset`` (dims ``time``, ``axis``), units in the attributes.

        Variables ``los_open_rad``, ``los_rad``, ``mirror_angle_rad`` [rad], ``voltage_V`` [V] and, for
        the sampled camera, ``measured_rad`` [rad] (NaN where no frame arrives); ``switch_on_s``,
        ``loop_dt_s``, ``delay_steps`` and ``assumptions_json`` among the attributes.

        Returns
        -------
        xarray.Dataset
            the histories.
        """
        import json

        import xarray as xr

        dims = ("time", "axis")
        data = {
            "los_open_rad": (dims, np.array(self.los_open_rad), {"units": "rad", "long_name": "line of sight without the mirror"}),
            "los_rad": (dims, np.array(self.los_rad), {"units": "rad", "long_name": "line of sight with the mirror"}),
            "mirror_angle_rad": (dims, np.array(self.mirror_angle_rad), {"units": "rad", "long_name": "mechanical mirror tilt"}),
            "voltage_V": (dims, np.array(self.voltage_V), {"units": "V", "long_name": "mirror input voltage"}),
        }
        if self.measured_rad is not None:
            data["measured_rad"] = (dims, np.array(self.measured_rad),
                                    {"units": "rad", "long_name": "camera frame value at the controller (NaN: none)"})
        coords = {"time": ("time", np.array(self.t_s), {"units": "s"}), "axis": list(self.axes)}
        attrs = {"title": "fast steering mirror loop", "switch_on_s": self.switch_on_s, "loop_dt_s": self.loop_dt_s,
                 "delay_steps": self.delay_steps, "assumptions_json": json.dumps(dict(self.assumptions), default=str)}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def plot(self):
        """Line of sight without and with the mirror, one panel per axis (a matplotlib Figure).

        Delegates to :func:`mbs_jitter.fsm.plots.los_correction_figure`; nothing is shown or saved,
        no backend is chosen.

        Returns
        -------
        matplotlib.figure.Figure
            the figure.
        """
        from mbs_jitter.fsm.plots import los_correction_figure

        return los_correction_figure(self)


def _whole_steps(what: str, value_s: float, dt: float, hint: str) -> int:
    n = value_s / dt
    if abs(n - round(n)) > 1e-6 * max(1.0, n):
        raise FsmParameterError(f"{what} {value_s!r} s is not a whole number of loop steps of {dt!r} s "
                                f"({n:.6g}); {hint}")
    return int(round(n))


def simulate_fsm_loop(
    loop: FsmLoop,
    t_s,
    los_rad,
    *,
    switch_on_s: float = 100.0,
    loop_dt_s: float | None = None,
    axes: Sequence[str] | None = None,
) -> FsmLoopResult:
    """Apply the mirror loop to a line-of-sight history (the same loop on every axis).

    Parameters
    ----------
    loop : FsmLoop
        mirror, camera and controller of one axis.
    t_s : array_like, shape (n,)
        uniformly increasing times of the history, s.
    los_rad : array_like, shape (n,) or (n, k)
        uncorrected line of sight (jitter) per axis, rad.
    switch_on_s : float, optional
        the controller acts from this time on (paper: 100 s); before, the mirror
        is at rest and the camera only records.
    loop_dt_s : float or None, optional
        simulation step, s (default: the step of the history). The history is linearly
        interpolated onto the loop grid when the two differ. The camera delay must be an
        integer number of loop steps; with the sampled camera so must be the frame period and
        the exposure (frames are taken at the steps ``i`` with ``i % (T / dt) == 0``, counted
        from the first sample).
    axes : sequence of str or None, optional
        axis names (default ``x, y`` for two columns).

    Returns
    -------
    FsmLoopResult
        the corrected line of sight, the mirror's tilt and voltage, on the loop grid.

    Raises
    ------
    FsmParameterError
        For a non-uniform history, a delay (frame period, exposure) that is not a whole number
        of loop steps, or a switch-on time outside the history.
    """
    t = np.asarray(t_s, dtype=float)
    y = np.asarray(los_rad, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    if t.ndim != 1 or t.size < 2 or y.ndim != 2 or y.shape[0] != t.size:
        raise FsmParameterError(f"t_s (n,) and los_rad (n,) or (n, k) must agree; got {t.shape} and {np.shape(los_rad)}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise FsmParameterError("t_s and los_rad must be finite")
    steps = np.diff(t)
    dt_hist = float(steps.mean())
    if dt_hist <= 0 or np.max(np.abs(steps - dt_hist)) > 1e-6 * dt_hist:
        raise FsmParameterError("t_s must be uniformly increasing")
    dt = dt_hist if loop_dt_s is None else check_positive("FSM loop", "loop_dt_s", loop_dt_s)
    ccd = loop.ccd
    n_delay = _whole_steps("CCD delay", ccd.delay_s, dt, "choose loop_dt_s dividing the delay")
    if ccd.sampled:
        n_frame = _whole_steps("frame period", ccd.frame_period_s, dt, "choose a frame rate whose period is a "
                               "whole number of steps of the line of sight")
        n_exp = _whole_steps("exposure", ccd.exposure_s, dt, "choose an exposure fraction giving whole steps")
    k = y.shape[1]
    names = tuple(axes) if axes is not None else (("x", "y", "z")[:k] if k <= 3 else tuple(f"axis{i}" for i in range(k)))
    if len(names) != k:
        raise FsmParameterError(f"axes must be {k} names, got {axes!r}")
    if loop_dt_s is None or abs(dt - dt_hist) <= 1e-9 * dt_hist:
        tg, yg, resampled = t, y, False
    else:
        tg = t[0] + dt * np.arange(int(np.floor((t[-1] - t[0]) / dt + 1e-9)) + 1)
        yg = np.column_stack([np.interp(tg, t, y[:, j]) for j in range(k)])
        resampled = True
    try:
        on = float(switch_on_s)
    except (TypeError, ValueError):
        raise FsmParameterError(f"switch_on_s must be a real number, got {switch_on_s!r}") from None
    if not (tg[0] <= on <= tg[-1]):
        raise FsmParameterError(f"switch_on_s = {switch_on_s!r} s lies outside the history [{tg[0]:.6g}, {tg[-1]:.6g}] s")
    i_on = int(np.searchsorted(tg, on - 1e-9 * dt))
    los = np.empty_like(yg)
    theta = np.empty_like(yg)
    volt = np.empty_like(yg)
    measured = None
    assumptions = loop.assumptions()
    if ccd.sampled:
        a, b, c_theta = mirror_matrices(loop)
        ad, bd = zoh_discretise(a, b[:, None], dt)
        b_volt = np.ascontiguousarray(bd[:, 0] / loop.command_gain)  # the kernel multiplies by command_gain
        measured = np.empty_like(yg)
        for j in range(k):
            los[:, j], theta[:, j], volt[:, j], measured[:, j] = sampled_loop_kernel(
                ad, b_volt, c_theta, np.ascontiguousarray(yg[:, j]), loop.gains.kp_V_per_rad,
                loop.gains.ki_V_per_rad_s, dt, n_frame, n_exp, n_delay, i_on, loop.optical_gain, loop.command_gain)
        assumptions.update({
            "camera": (f"frames every {n_frame} steps ({ccd.frame_rate_hz:g} frames/s), exposure of {n_exp} steps "
                       "integrated by the trapezoidal rule, delay line of whole steps"),
            "delay": f"delay line of {n_delay} loop steps (exact)",
            "discretisation": "zero-order hold of the mirror voltage at the loop step, held between frames",
            "controller": "discrete PI at the frame rate on each frame's arrival, forward-Euler integral, "
                          "integrator zero at switch-on",
        })
    else:
        a, b, c_theta, c_ccd, _ = plant_matrices(loop)
        ad, bd = zoh_discretise(a, b, dt)
        b_jit = np.ascontiguousarray(bd[:, 0])
        b_volt = np.ascontiguousarray(bd[:, 1])
        for j in range(k):
            los[:, j], theta[:, j], volt[:, j] = fsm_loop_kernel(
                ad, b_jit, b_volt, c_theta, c_ccd, np.ascontiguousarray(yg[:, j]), loop.gains.kp_V_per_rad,
                loop.gains.ki_V_per_rad_s, dt, n_delay, i_on, loop.optical_gain, loop.command_gain)
        assumptions.update({
            "delay": f"delay line of {n_delay} loop steps (exact)",
            "discretisation": "zero-order hold of voltage and jitter at the loop step",
            "controller": "PI, integral by forward Euler at the loop step, integrator zero at switch-on",
        })
    assumptions["resampled"] = "line of sight linearly interpolated onto the loop grid" if resampled else "no"
    return FsmLoopResult(
        t_s=tg,
        axes=names,
        los_open_rad=yg,
        los_rad=los,
        mirror_angle_rad=theta,
        voltage_V=volt,
        switch_on_s=on,
        loop_dt_s=dt,
        delay_steps=n_delay,
        assumptions=assumptions,
        measured_rad=measured,
    )
