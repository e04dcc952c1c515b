"""Frequency-domain budget of stationary cases, and the torque-to-line-of-sight response.

Linear closed loop: the structure (with ``J_Gear``), the continuous PD of Eq. (14), and each
SADM as a linear drive train: the gearbox spring ``K_Gear`` and a viscous slope (``B_dynGear`` plus
the regularised Coulomb friction's slope at the nominal output speed) between the motor-side
angle ``u = theta_rotor / N_red`` and the joint, plus the rotor's inertial reaction on the hub. The motor barely feels the load (it sees
``K_Gear / N_red^2``, 0.3 N m/rad with the reference values, against its magnetic stiffness of
about 56 N m/rad), so ``u`` from a rigid-load SADM run is a displacement source: the line of
sight's PSD is ``|H(j w)|^2 S_u(w)``, and the metrics follow with the exact weights
(Welch PSD, :func:`mbs_jitter.pointing.metric_variances_from_psd`). Valid when the array slides (fine
micro-steps); at full step the array sticks between steps and the linear drive train is an
approximation. The loop is :func:`mbs_jitter.budget.loop.close_loop` on the discretised
structure's continuous model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mbs_jitter import signals as sg
from mbs_jitter.budget.closed_loop import DiscreteStructure
from mbs_jitter.budget.loop import (DriveAxes, DriveTrain, close_loop, drive_slope_N_m_s_per_rad, loop_inputs,
                                    loop_outputs)
from mbs_jitter.pointing import DEFAULT_CONVENTION, FrequencyDomainMetrics, metric_variances_from_psd
from mbs_jitter.config.sadm import SadmConfig

__all__ = ["harmonics_hz", "drive_slope_N_m_s_per_rad", "closed_loop_matrices", "los_response", "torque_to_los_response",
           "FrequencyBudget", "frequency_budget"]


#: the exact RPE weight |F|^2 of each convention (mbs_jitter.pointing.exact_weight), x = omega Delta t
_RPE_WEIGHT = {
    "all": "1 - sinc^2(x/2) (statistical: t uniform in the window)",
    "disjoint": "1 - sinc^2(x/2) (t uniform in the window)",
    "centred": "(1 - sinc(x/2))^2",
    "trailing": "1 - 2 sinc(x) + sinc^2(x/2)",
}


def harmonics_hz(mu: int, n_red: float, omega_sa_deg_s: float, alpha_full_deg: float, f_max_hz: float) -> np.ndarray:
    """SADM line frequencies k f_mu up to ``f_max_hz``, f_mu = mu w_SA N_red / alpha_full [Hz].

    Parameters
    ----------
    mu, n_red : int and float
        micro-step ratio and gearbox reduction.
    omega_sa_deg_s : float
        the array's commanded speed, deg/s.
    alpha_full_deg : float
        the motor's full step, deg.
    f_max_hz : float
        highest frequency, Hz.

    Returns
    -------
    ndarray
        the harmonics k f_mu <= f_max_hz, Hz.
    """
    f_mu = mu * abs(omega_sa_deg_s) * n_red / alpha_full_deg
    k = np.arange(1, int(f_max_hz / f_mu) + 1) if f_mu > 0 else np.zeros(0)
    return k * f_mu


def _loop(structure: DiscreteStructure, kp, kv, drive: DriveTrain | None, inputs, outputs):
    """The closed loop (:func:`mbs_jitter.budget.loop.close_loop`) of the structure's continuous model."""
    axes = DriveAxes(structure.joints, structure.axis_b, structure.sense)
    return close_loop(structure.continuous, axes, gains=(kp, kv), drive=drive, inputs=inputs, outputs=outputs)


def closed_loop_matrices(structure: DiscreteStructure, kp, kv, k_gear: float | None, c_drive: float):
    """(A_cl, B) of the structure with the PD (and the drive-train spring when ``k_gear`` is given).

    Inputs of B: the structure's (T_x, T_y, T_z, Cm_j...). The PD is continuous here.

    Parameters
    ----------
    structure : DiscreteStructure
        the discretised structure (its continuous model is used).
    kp, kv : array_like, shape (3,)
        PD gains.
    k_gear : float or None
        gearbox stiffness, N m/rad, or None (free joints).
    c_drive : float
        viscous slope of the drive train, N m s/rad.

    Returns
    -------
    (A_cl, B, C) : tuple of ndarray
        closed-loop state matrix, input matrix, output rows (attitude, rate, joints).
    """
    drive = None if k_gear is None else DriveTrain(float(k_gear), float(c_drive))
    g = _loop(structure, kp, kv, drive, loop_inputs(structure.joints), loop_outputs(structure.joints))
    return np.asarray(g.A, float), np.asarray(g.B, float), np.asarray(g.C, float)


def _solve(A, B, C, s):
    """C (sI - A)^-1 B at the points ``s`` (nf, ny, nu), in the block-diagonal coordinates of A.

    :func:`control.bdschur` separates A into small diagonal blocks (defective rigid-body pairs
    included, as 2x2 Jordan-like blocks), so each point costs O(n) small solves.
    """
    import control as ct

    _, T, sizes = ct.bdschur(A)
    Tinv = np.linalg.inv(T)
    Ab = Tinv @ A @ T
    Bb = (Tinv @ B).astype(complex)
    Cb = (C @ T).astype(complex)
    s = np.asarray(s, complex)
    out = np.zeros((s.size, C.shape[0], B.shape[1]), complex)
    i0 = 0
    for sz in sizes:
        i1 = i0 + int(sz)
        blk = Ab[i0:i1, i0:i1]
        M = s[:, None, None] * np.eye(i1 - i0)[None] - blk[None]
        X = np.linalg.solve(M, np.broadcast_to(Bb[i0:i1], (s.size, i1 - i0, B.shape[1])))
        out += np.einsum("ik,fkj->fij", Cb[:, i0:i1], X)
        i0 = i1
    return out


def torque_to_los_response(structure: DiscreteStructure, kp, kv, freq_hz) -> dict[str, np.ndarray]:
    """|att_a / C| [rad/(N m)] per axis for the synchronised SADM torque ``Cm_i = s_i C``, PD closed.

    Parameters
    ----------
    structure : DiscreteStructure
        the discretised structure.
    kp, kv : array_like, shape (3,)
        PD gains.
    freq_hz : array_like, shape (nf,)
        frequencies, Hz.

    Returns
    -------
    dict[str, ndarray]
        axis -> (nf,) magnitude, rad/(N m).
    """
    g = _loop(structure, kp, kv, None, [sg.DRIVE_TORQUE], sg.ATTITUDE)
    H = _solve(np.asarray(g.A, float), np.asarray(g.B, float), np.asarray(g.C, float),
               2j * np.pi * np.asarray(freq_hz, float))[:, :, 0]
    return {a: np.abs(H[:, i]) for i, a in enumerate("xyz")}


def los_response(structure: DiscreteStructure, kp, kv, cfg: SadmConfig, freq_hz) -> np.ndarray:
    """(nf, 3) complex response att_{x,y,z} / u of the motor-side angle ``u`` (all wings), rad/rad.

    Two paths: the gearbox spring ``K_Gear u`` on each joint (in the SADM's sense), and the
    rotor's reaction on the hub ``-J N_red s^2 u`` about each joint axis (stator on the hub).

    Parameters
    ----------
    structure : DiscreteStructure
        the discretised structure.
    kp, kv : array_like, shape (3,)
        PD gains.
    cfg : SadmConfig
        the ``[sadm]`` table.
    freq_hz : array_like, shape (nf,)
        frequencies, Hz.

    Returns
    -------
    ndarray, shape (nf, 3)
        complex, rad/rad.
    """
    g = _loop(structure, kp, kv, DriveTrain.of(cfg, "spring"), [sg.DRIVE_ANGLE, sg.DRIVE_REACTION], sg.ATTITUDE)
    s = 2j * np.pi * np.asarray(freq_hz, float)
    H = _solve(np.asarray(g.A, float), np.asarray(g.B, float), np.asarray(g.C, float), s)
    return H[:, :, 0] + H[:, :, 1] * (-cfg.j_rotor_kg_m2 * cfg.n_red * s * s)[:, None]


@dataclass(frozen=True)
class FrequencyBudget:
    """Frequency-domain metrics of the line of sight (RMS, rad) from the spectrum of ``u``.

    Attributes
    ----------
    metrics : FrequencyDomainMetrics
        the RMS APE/MPE/RPE per axis, rad.
    freq_hz : ndarray, shape (nf,)
        the frequencies kept, Hz.
    los_asd : ndarray, shape (nf, 3)
        amplitude spectral density of the line of sight, rad/sqrt(Hz).
    assumptions : dict
        what the figures rest on (drive train, source, spectrum, record, convention).
    """

    metrics: FrequencyDomainMetrics
    freq_hz: np.ndarray
    los_asd: np.ndarray
    assumptions: dict


def frequency_budget(structure: DiscreteStructure, kp, kv, cfg: SadmConfig, t_s, rotor_angle_rad, *,
                     window_s: float = 0.1, convention: str = DEFAULT_CONVENTION, f_max_hz: float = 200.0,
                     segment_s: float = 16.0) -> FrequencyBudget:
    """RMS APE/MPE/RPE of the stationary line of sight from a rotor-angle history of a SADM run.

    Parameters
    ----------
    t_s, rotor_angle_rad : array_like, shape (n,)
        uniform history of the rotor angle (motor side), s and rad; the
        linear trend (the commanded motion) is removed.
    structure : DiscreteStructure
        the discretised structure.
    kp, kv : array_like, shape (3,)
        the PD gains.
    cfg : SadmConfig
        the ``[sadm]`` table.
    window_s, convention : float and str, optional
        the metrics' window [s] and convention (the exact weights of
        :func:`mbs_jitter.pointing.exact_weight`; ``"all"`` takes the statistical weight
        ``1 - sinc^2(x/2)``, t uniform in the window: RMS figures only, no frequency weighting gives
        the maximum over every window).
    f_max_hz : float, optional
        highest frequency kept, Hz.
    segment_s : float, optional
        Welch segment length (rounded down to a power of two samples), s.

    Returns
    -------
    FrequencyBudget
        the metrics, the line-of-sight spectrum and what they rest on.
    """
    from scipy.signal import welch

    t = np.asarray(t_s, float)
    u = np.asarray(rotor_angle_rad, float) / cfg.n_red
    p = np.polyfit(t - t[0], u, 1)
    u = u - np.polyval(p, t - t[0])
    dt = float(np.mean(np.diff(t)))
    nper = min(u.size, int(2 ** np.floor(np.log2(segment_s / dt))))
    f, psd_u = welch(u, fs=1.0 / dt, window="hann", nperseg=nper, detrend="linear", scaling="density")
    keep = (f > 0) & (f <= f_max_hz)
    H = los_response(structure, kp, kv, cfg, f[keep])
    psd = (np.abs(H) ** 2) * psd_u[keep, None]
    m = metric_variances_from_psd(f[keep], psd, window_s=window_s, convention=convention, axes=("x", "y", "z"))
    return FrequencyBudget(m, f[keep], np.sqrt(psd), {
        "drive_train": "linear: K_Gear and the friction slope at the nominal speed",
        "source": "motor-side angle of a rigid-load SADM run as a displacement source",
        "spectrum": f"Welch, Hann window, segments of {nper * dt:g} s",
        "record_s": float(t[-1] - t[0]), "f_max_hz": f_max_hz, "convention": convention,
        "rpe_weight": _RPE_WEIGHT[convention],
        "maximum": "RMS figures only: no frequency weighting gives the maximum over every window ('all')"})
