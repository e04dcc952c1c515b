"""The mirror loop with the sampled camera as an exact discrete-time system at the frame rate.

Frame period ``T``, exposure ``T_exp <= T``, delay ``tau = (m + f) T`` (``m`` whole frames,
``0 <= f < 1``). Frame ``k`` measures ``y_k = (1/T_exp) int_{kT - T_exp}^{kT} LOS dt``; the
controller's output ``u_k`` (computed from ``y_k``) is held on ``[kT + tau, (k+1)T + tau)``.

Lifting over one frame ``[kT, (k+1)T)``: the state ``z = (amplifier V, tilt rad, tilt rate rad/s,
w)`` with ``w' = optical_gain * tilt`` the exposure integral (reset to 0 where the exposure
starts, ``T - T_exp`` into the frame). On ``[kT, kT + fT)`` the held command is ``u_{k-m-1}``,
after it ``u_{k-m}``; the matrix exponentials of the pieces give, exactly,

    z_{k+1} = Phi z_k + Gamma_old u_{k-m-1} + Gamma_new u_{k-m},    y_k = w_k / T_exp

so the plant from ``u`` to ``y`` is ``G(z) = h (zI - Phi)^{-1} (Gamma_old z^{-1} + Gamma_new) z^{-m}``
and the PI (forward-Euler integral at the frame rate) ``C(z) = kp + ki T / (z - 1)``; the open loop
is ``L(z) = C(z) G(z)``, its frequency response ``L(e^{j w T})`` for ``0 < w <= pi / T``.
The jitter enters the line of sight directly; its component at a frequency ``w`` leaves the loop
with the factor :func:`line_sensitivity` (the sampled-data response at the same frequency; the
loop also puts the aliases of the line at ``|w - n 2 pi / T|``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from mbs_io import read_only
from mbs_jitter.fsm.loop import FsmLoop, PiGains, mirror_matrices, zoh_discretise
from mbs_jitter.fsm.model import FsmParameterError

__all__ = [
    "LiftedPlant",
    "lifted_plant",
    "discrete_plant_response",
    "discrete_open_loop",
    "discrete_rational_part",
    "discrete_controller",
    "closed_loop_matrix",
    "discrete_closed_loop_poles",
    "line_sensitivity",
    "exposure_response",
    "discrete_plant_ss",
    "discrete_controller_tf",
]

_EPS = 1e-9


@dataclass(frozen=True)
class LiftedPlant:
    """The plant from the controller output to the frame measurement, one frame per step.

    Attributes
    ----------
    phi : ndarray, shape (4, 4)
        state transition over one frame.
    gamma_old, gamma_new : ndarray, shape (4,)
        input vectors of ``u_{k-m-1}`` and ``u_{k-m}``.
    h : ndarray, shape (4,)
        output row, ``y_k = h z_k``.
    delay_frames : int
        ``m``, whole frames of the delay.
    delay_fraction : float
        ``f``, the fraction of a frame.
    frame_period_s : float
        ``T``, s.
    """

    phi: np.ndarray
    gamma_old: np.ndarray
    gamma_new: np.ndarray
    h: np.ndarray
    delay_frames: int
    delay_fraction: float
    frame_period_s: float


def _require_sampled(loop: FsmLoop, what: str) -> None:
    if not loop.ccd.sampled:
        raise FsmParameterError(f"{what}: defined for the sampled camera, not {loop.ccd.model!r}")


def lifted_plant(loop: FsmLoop) -> LiftedPlant:
    """The exact one-frame discretisation of mirror, exposure and delay (module docstring).

    It does not depend on the controller gains (cached per mirror, camera and optical factors).

    Parameters
    ----------
    loop : FsmLoop
        the loop, with the sampled camera.

    Returns
    -------
    LiftedPlant
        the one-frame transition, the input matrices of the old and new command, the read-out.
    """
    _require_sampled(loop, "lifted_plant")
    return _lifted(loop.mirror, loop.ccd, loop.optical_gain, loop.command_gain)


@lru_cache(maxsize=256)
def _lifted(mirror, ccd, optical_gain: float, command_gain: float) -> LiftedPlant:
    loop = FsmLoop(mirror, ccd, PiGains(1.0, 0.0), optical_gain, command_gain)
    T, te = ccd.frame_period_s, ccd.exposure_s
    d = ccd.delay_s / T
    m = int(np.floor(d + _EPS))
    f = d - m
    if f < _EPS:
        f = 0.0
    a3, b3, c3 = mirror_matrices(loop)
    a = np.zeros((4, 4))
    a[:3, :3] = a3
    a[3, :3] = loop.optical_gain * c3
    b = np.zeros((4, 1))
    b[:3, 0] = b3
    reset_at = T - te
    if reset_at < _EPS * T:
        reset_at = 0.0
    points = sorted({0.0, f * T, reset_at, T})
    r = np.diag([1.0, 1.0, 1.0, 0.0])
    phi = np.eye(4)
    g_old = np.zeros(4)
    g_new = np.zeros(4)
    for p0, p1 in zip(points[:-1], points[1:]):
        if abs(p0 - reset_at) <= _EPS * T:
            phi, g_old, g_new = r @ phi, r @ g_old, r @ g_new
        e, fb = zoh_discretise(a, b, p1 - p0)
        fb = fb[:, 0]
        old = p0 < f * T - _EPS * T
        phi = e @ phi
        g_old = e @ g_old + (fb if old else 0.0)
        g_new = e @ g_new + (0.0 if old else fb)
    h = np.array([0.0, 0.0, 0.0, 1.0 / te])
    return LiftedPlant(phi=read_only(phi), gamma_old=read_only(g_old), gamma_new=read_only(g_new), h=read_only(h),
                       delay_frames=m, delay_fraction=float(f), frame_period_s=T)


def discrete_plant_response(loop: FsmLoop, omega_rad_s, *, with_delay: bool = True) -> np.ndarray:
    """``G(e^{j w T})`` (rad of measurement per V/rad of controller output), any shape of ``omega_rad_s``.

    ``with_delay=False`` leaves out the whole-frame factor ``z^{-m}`` (its phase is ``-m w T``).

    Parameters
    ----------
    loop : FsmLoop
        the loop, with the sampled camera.
    omega_rad_s : array_like
        the frequencies, rad/s.
    with_delay : bool, optional
        include the whole-frame delay factor ``z^{-m}``.

    Returns
    -------
    ndarray
        complex, the shape of ``omega_rad_s``.
    """
    _require_sampled(loop, "discrete_plant_response")
    w = np.asarray(omega_rad_s, dtype=float)
    plant = lifted_plant(loop)
    z = np.exp(1j * w.ravel() * plant.frame_period_s)
    mats = z[:, None, None] * np.eye(4)[None] - plant.phi[None]
    rhs = np.empty((z.size, 4, 2), dtype=complex)
    rhs[:, :, 0] = plant.gamma_old
    rhs[:, :, 1] = plant.gamma_new
    x = np.linalg.solve(mats, rhs)  # (zI - Phi)^{-1} [Gamma_old, Gamma_new]
    hx = np.einsum("j,njk->nk", plant.h.astype(complex), x)
    g = hx[:, 0] / z + hx[:, 1]
    if with_delay and plant.delay_frames:
        g = g * z ** (-plant.delay_frames)
    return g.reshape(w.shape)


def discrete_controller(loop: FsmLoop, omega_rad_s) -> np.ndarray:
    """The PI at the frame rate on the unit circle, ``kp + ki T / (e^{j w T} - 1)`` (V/rad).

    Parameters
    ----------
    loop : FsmLoop
        the loop (its gains and frame period).
    omega_rad_s : array_like
        the frequencies, rad/s.

    Returns
    -------
    ndarray
        complex, the shape of ``omega_rad_s``.
    """
    w = np.asarray(omega_rad_s, dtype=float)
    return _pi(loop, np.exp(1j * w * loop.ccd.frame_period_s))


def _pi(loop: FsmLoop, z: np.ndarray) -> np.ndarray:
    T = loop.ccd.frame_period_s
    return loop.gains.kp_V_per_rad + loop.gains.ki_V_per_rad_s * T / (z - 1.0)


def discrete_rational_part(loop: FsmLoop, omega_rad_s) -> np.ndarray:
    """``L(e^{j w T}) e^{j m w T}``: the open loop without its whole-frame delay (a smooth phase).

    Parameters
    ----------
    loop : FsmLoop
        the loop, with the sampled camera.
    omega_rad_s : array_like
        the frequencies, rad/s.

    Returns
    -------
    ndarray
        complex, the shape of ``omega_rad_s``.
    """
    w = np.asarray(omega_rad_s, dtype=float)
    z = np.exp(1j * w * loop.ccd.frame_period_s)
    return _pi(loop, z) * discrete_plant_response(loop, w, with_delay=False)


def discrete_open_loop(loop: FsmLoop, omega_rad_s) -> np.ndarray:
    """The open loop ``L(e^{j w T}) = C(z) G(z)`` on the unit circle (dimensionless), shape of ``omega_rad_s``.

    Parameters
    ----------
    loop : FsmLoop
        the loop, with the sampled camera.
    omega_rad_s : array_like
        the frequencies, rad/s.

    Returns
    -------
    ndarray
        complex, the shape of ``omega_rad_s``.
    """
    w = np.asarray(omega_rad_s, dtype=float)
    m = lifted_plant(loop).delay_frames
    return discrete_rational_part(loop, w) * np.exp(-1j * m * w * loop.ccd.frame_period_s)


def closed_loop_matrix(loop: FsmLoop) -> np.ndarray:
    """State matrix of the closed loop at the frame rate.

    State ``(z_k (4), u_{k-1}, ..., u_{k-m-1}, I_k)`` with ``I`` the integral of the error; its
    eigenvalues are the closed-loop poles (in the z-plane).

    Parameters
    ----------
    loop : FsmLoop
        the loop, with the sampled camera.

    Returns
    -------
    ndarray, shape (m + 6, m + 6)
        the state matrix, ``m`` the whole frames of the delay.
    """
    p = lifted_plant(loop)
    m = p.delay_frames
    T = p.frame_period_s
    kp, ki = loop.gains.kp_V_per_rad, loop.gains.ki_V_per_rad_s
    n = 4 + (m + 1) + 1
    i_d = 4  # u_{k-1} at i_d, u_{k-j} at i_d + j - 1
    i_int = n - 1
    # u_k = K xi_k
    k_row = np.zeros(n)
    k_row[:4] = -kp * p.h
    k_row[i_int] = ki

    def u_lag(j: int) -> np.ndarray:  # row giving u_{k-j}
        if j == 0:
            return k_row
        r = np.zeros(n)
        r[i_d + j - 1] = 1.0
        return r

    a = np.zeros((n, n))
    a[:4, :4] = p.phi
    a[:4] += np.outer(p.gamma_old, u_lag(m + 1)) + np.outer(p.gamma_new, u_lag(m))
    a[i_d] = k_row
    for j in range(1, m + 1):
        a[i_d + j] = u_lag(j)
    a[i_int, i_int] = 1.0
    a[i_int, :4] += -T * p.h
    return a


def discrete_plant_ss(loop: FsmLoop):
    """The plant from controller output to frame measurement as a python-control discrete state space.

    ``dt`` = the frame period; input ``u`` (controller output, V/rad times rad), output ``y_meas``
    (rad, the frame's mean line of sight); states the amplifier voltage, tilt, tilt rate, the
    exposure integral and the held commands ``u[k-1] ... u[k-m-1]`` of the delay.

    Parameters
    ----------
    loop : FsmLoop
        the loop, with the sampled camera.

    Returns
    -------
    control.StateSpace
        the discrete plant.
    """
    import control

    _require_sampled(loop, "discrete_plant_ss")
    p = lifted_plant(loop)
    m = p.delay_frames
    n = 4 + m + 1
    a = np.zeros((n, n))
    b = np.zeros((n, 1))
    a[:4, :4] = p.phi
    a[:4, 4 + m] += p.gamma_old  # u[k-m-1]
    if m == 0:
        b[:4, 0] += p.gamma_new
    else:
        a[:4, 4 + m - 1] += p.gamma_new  # u[k-m]
    b[4, 0] = 1.0
    for j in range(1, m + 1):
        a[4 + j, 4 + j - 1] = 1.0
    c = np.zeros((1, n))
    c[0, :4] = p.h
    states = ["v_amp", "theta_pz", "theta_pz_dot", "exposure_integral"] + [f"u_lag{j}" for j in range(1, m + 2)]
    return control.ss(a, b, c, np.zeros((1, 1)), p.frame_period_s, inputs="u", outputs="y_meas", states=states,
                      name="sampled_camera_plant")


def discrete_controller_tf(loop: FsmLoop):
    """The PI at the frame rate, ``kp + ki T / (z - 1)``, as a python-control transfer function (input
    ``e``, output ``u``, ``dt`` = the frame period).

    Parameters
    ----------
    loop : FsmLoop
        the loop (its gains and frame period).

    Returns
    -------
    control.TransferFunction
        the discrete PI.
    """
    import control

    T = loop.ccd.frame_period_s
    kp, ki = loop.gains.kp_V_per_rad, loop.gains.ki_V_per_rad_s
    return control.tf([kp, ki * T - kp], [1.0, -1.0], T, inputs="e", outputs="u", name="pi")


def discrete_closed_loop_poles(loop: FsmLoop) -> np.ndarray:
    """Every closed-loop pole of the sampled loop, z-plane (eigenvalues of :func:`closed_loop_matrix`).

    Parameters
    ----------
    loop : FsmLoop
        the loop, with the sampled camera.

    Returns
    -------
    ndarray
        the poles, complex.
    """
    _require_sampled(loop, "discrete_closed_loop_poles")
    return np.linalg.eigvals(closed_loop_matrix(loop))


def exposure_response(loop: FsmLoop, omega_rad_s) -> np.ndarray:
    """The exposure average as a filter, ``(1 - e^{-j w T_exp}) / (j w T_exp)``: magnitude sinc(w T_exp / 2).

    Parameters
    ----------
    loop : FsmLoop
        the loop (its camera's exposure time).
    omega_rad_s : array_like
        the frequencies, rad/s (1 at 0).

    Returns
    -------
    ndarray
        complex, the shape of ``omega_rad_s``.
    """
    w = np.asarray(omega_rad_s, dtype=float)
    te = loop.ccd.exposure_s
    x = 1j * w * te
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(w == 0.0, 1.0 + 0j, (1.0 - np.exp(-x)) / np.where(w == 0.0, 1.0, x))
    return out


def line_sensitivity(loop: FsmLoop, omega_rad_s) -> np.ndarray:
    """The jitter at ``w`` left in the line of sight at the same frequency (complex ratio).

    Sampled-data response: ``1 - P(jw) Z(jw) e^{-jw tau} M(jw) C(e^{jwT}) / (T (1 + L(e^{jwT})))`` with
    ``P = optical_gain * command_gain * F_pz``, the hold ``Z = (1 - e^{-jwT}) / (jw)`` and the exposure
    ``M`` (:func:`exposure_response`); below the Nyquist frequency it tends to ``1 / (1 + L)``.

    Parameters
    ----------
    loop : FsmLoop
        the loop, with the sampled camera.
    omega_rad_s : array_like
        the frequencies, rad/s, all > 0.

    Returns
    -------
    ndarray
        complex, the shape of ``omega_rad_s``.

    Raises
    ------
    FsmParameterError
        A camera that is not sampled, or a frequency that is not > 0.
    """
    _require_sampled(loop, "line_sensitivity")
    w = np.asarray(omega_rad_s, dtype=float)
    if np.any(w <= 0):
        raise FsmParameterError("line_sensitivity: frequencies must be > 0")
    T = loop.ccd.frame_period_s
    s = 1j * w
    mi = loop.mirror
    wp = mi.omega_pz_rad_s
    f = mi.g_pz_rad_per_V * wp * wp / ((mi.tau_amp_s * s + 1.0) * (s * s + 2.0 * mi.zeta_pz * wp * s + wp * wp))
    p = loop.optical_gain * loop.command_gain * f
    hold = (1.0 - np.exp(-s * T)) / s
    z = np.exp(s * T)
    lz = discrete_open_loop(loop, w)
    return 1.0 - p * hold * np.exp(-s * loop.ccd.delay_s) * exposure_response(loop, w) * _pi(loop, z) / (
        T * (1.0 + lz))
