"""Frequency-domain screening of the jitter budget: the drive's command lines through the linear model.

A bound on the RPE of one case without simulating it, for the calibration's search
(:mod:`mbs_jitter.budget.calibrate`), which then verifies its choice in the time domain.

Model. Each drive is a kinematic input through its gearbox: the motor rotor follows the stator
field (its own mode, ``sqrt(p K_t I_peak / J)``, is two orders above the lines that matter), so
the gearbox output is driven by the commanded angle ``u(t) / N_red`` through the stiffness
``K_Gear`` and the viscous friction ``B_dynGear``:
``C_m = K_Gear (s_i u - theta_i) - B_dynGear thetad_i``, closed on the linear inverse model of
:mod:`mbs_jitter.linear` (``J_Gear`` on each joint axis) by :func:`mbs_jitter.budget.loop.closed_loop`
(drive ``"spring_b_dyn"``, no attitude control, input ``u_drive``). ``drive_response`` is the transfer
from ``u`` (output side, rad) to the hub attitude (rad/rad), per axis. The lines of ``u``:

- the micro-step staircase, steps of ``alpha_full / (mu N_red)`` at the micro-step frequency
  ``f_mu``: harmonic ``k`` of amplitude ``step / (pi k)`` (the sawtooth left after the ramp);
- the detent torque ``K_D sin(4 p theta)``, which the field's stiffness ``p K_t I_peak`` turns
  into a rotor position error of amplitude ``K_D / (p K_t I_peak)``: a line of
  ``K_D / (p K_t I_peak N_red)`` at the full-step frequency.

The RPE bound on the "all" convention (every window placement, every instant in it) is
``sum_i a_i |H(f_i)| w(f_i)`` with ``w`` the exact worst case of a unit sinusoid
(:func:`rpe_all_weight`): the triangle inequality over the lines. It neglects the current
loop's ripple, friction and the rotor's own dynamics, so it screens and ranks; it does not replace the
time-domain budget.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mbs_jitter import signals as sg
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.spacecraft import Spacecraft

__all__ = ["DriveModel", "drive_model", "drive_response", "command_lines", "rpe_all_weight", "screen_rpe",
           "drive_modes", "drive_lines", "line_contributions"]


@dataclass(frozen=True)
class DriveModel:
    """The spacecraft's linear model with the gearbox springs closed: ``x' = A x + b u``, attitude ``C x``.

    Attributes
    ----------
    a : ndarray, shape (n, n)
        state matrix.
    b : ndarray, shape (n,)
        input of the commanded output angle ``u`` [rad].
    c : ndarray, shape (3, n)
        hub attitude about x_b, y_b, z_b [rad].
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray


def drive_model(sc: Spacecraft, sadm: SadmConfig) -> DriveModel:
    """The drive model of ``sc`` (without ``J_Gear``: added here) with the gearbox of ``sadm``.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft as built from the scenario.
    sadm : SadmConfig
        the drive's table (``k_gear_N_m_per_rad``, ``b_dyn_gear_N_m_s_per_rad``, ``j_gear_kg_m2``).

    Returns
    -------
    DriveModel
        the linear model, input ``u``, outputs the hub attitude.

    Raises
    ------
    ValueError
        The spacecraft has no revolute joint.
    """
    from mbs_jitter.budget.closed_loop import BudgetInputError
    from mbs_jitter.budget.loop import closed_loop

    if not sc.gimbals_locked().joints:
        raise BudgetInputError(f"spacecraft {sc.name!r} has no revolute joint: no drive to screen")
    g = closed_loop(sc, sadm, None, drive="spring_b_dyn", inputs=[sg.DRIVE_ANGLE], outputs=sg.ATTITUDE)
    return DriveModel(np.array(g.A, dtype=float), np.array(g.B, dtype=float)[:, 0], np.array(g.C, dtype=float))


def drive_response(model: DriveModel, freqs_hz) -> np.ndarray:
    """Hub attitude per commanded output angle.

    Parameters
    ----------
    model : DriveModel
        the drive model (:func:`drive_model`).
    freqs_hz : array_like
        frequencies, Hz.

    Returns
    -------
    ndarray, shape (n_f, 3)
        complex, rad/rad, about x_b, y_b, z_b.
    """
    f = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    n = model.a.shape[0]
    eye = np.eye(n)
    return np.array([model.c @ np.linalg.solve(2j * math.pi * fi * eye - model.a, model.b) for fi in f])


def drive_modes(model: DriveModel, max_hz: float = 10.0) -> list[tuple[float, float]]:
    """The model's modes below ``max_hz``.

    Parameters
    ----------
    model : DriveModel
        the drive model.
    max_hz : float, optional
        highest frequency kept, Hz.

    Returns
    -------
    list of tuple[float, float]
        (frequency [Hz], damping ratio), by frequency.
    """
    ev = np.linalg.eigvals(model.a)
    ev = ev[ev.imag > 0.0]
    f = np.abs(ev) / (2.0 * math.pi)
    z = -ev.real / np.abs(ev)
    return [(float(f[i]), float(z[i])) for i in np.argsort(f) if f[i] < max_hz]


def command_lines(sadm: SadmConfig, mu: int, n_red: float, harmonics: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """The lines of the commanded output angle of one case (see the module docstring).

    Parameters
    ----------
    sadm : SadmConfig
        the drive's table.
    mu, n_red : int and float
        the case.
    harmonics : int, optional
        staircase harmonics kept.

    Returns
    -------
    (freqs_hz, amplitudes_rad) : tuple of ndarray
        (harmonics + 1,) each; the last line is the detent's.
    """
    cfg = sadm.with_updates(mu=int(mu), n_red=float(n_red))
    step = cfg.alpha_full_rad / (cfg.mu * cfg.n_red)
    k = np.arange(1, harmonics + 1)
    stiff = cfg.pole_pairs * cfg.torque_constant_N_m_per_A * cfg.i_peak_A
    freqs = np.concatenate([k * cfg.fundamental_hz, [cfg.full_step_hz]])
    amps = np.concatenate([step / (math.pi * k), [cfg.k_detent_N_m / (stiff * cfg.n_red)]])
    return freqs, amps


def rpe_all_weight(freqs_hz, window_s: float, n_phase: int = 181, n_time: int = 201) -> np.ndarray:
    """Worst RPE of a unit sinusoid at ``freqs_hz`` on the "all" convention, window ``window_s`` [s].

    ``max over phi and tau in [0, dt] of |sin(w tau + phi) - mean over [0, dt]|``: for
    ``f dt << 1`` it is ``pi f dt`` (a line over the window), for whole periods 1. Evaluated on a
    grid of ``n_phase`` phases (a half period suffices by symmetry) and ``n_time`` instants, with
    the window's mean in closed form.

    Parameters
    ----------
    freqs_hz : array_like
        frequencies, Hz.
    window_s : float
        the RPE window, s.
    n_phase, n_time : int, optional
        grid sizes.

    Returns
    -------
    ndarray
        the weights, one a frequency (dimensionless).
    """
    f = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    phi = np.linspace(0.0, math.pi, n_phase)[:, None]
    tau = np.linspace(0.0, window_s, n_time)[None, :]
    out = np.empty(f.shape)
    for i, fi in enumerate(f):
        w = 2.0 * math.pi * fi
        mean = (np.cos(phi) - np.cos(w * window_s + phi)) / (w * window_s)
        out[i] = np.max(np.abs(np.sin(w * tau + phi) - mean))
    return out


def screen_rpe(model: DriveModel, sadm: SadmConfig, mu: int, n_red: float, window_s: float,
               harmonics: int = 12) -> dict[str, float]:
    """The "all"-convention RPE bound of one case (module docstring).

    Parameters
    ----------
    model : DriveModel
        the drive model.
    sadm : SadmConfig
        the drive's table.
    mu, n_red : int and float
        the case.
    window_s : float
        the RPE window, s.
    harmonics : int, optional
        staircase harmonics kept.

    Returns
    -------
    dict[str, float]
        axis ("x", "y", "z") -> the bound, rad.
    """
    f, a = command_lines(sadm, mu, n_red, harmonics)
    h = np.abs(drive_response(model, f))
    w = rpe_all_weight(f, window_s)
    est = (a[:, None] * h * w[:, None]).sum(axis=0)
    return {ax: float(v) for ax, v in zip("xyz", est)}


def drive_lines(sadm: SadmConfig, mu: int, n_red: float, *, record_s: float = 100.0, settle_s: float = 20.0,
                f_max_hz: float = 60.0) -> tuple[np.ndarray, np.ndarray]:
    """The measured lines of the drive's output-side angle ``u = theta_rotor / N_red`` of one case.

    :func:`command_lines` keeps the staircase and the detent's fundamental; the rotor's response
    to the detent and the current loop also puts lines at the harmonics of the full-step
    frequency (2 x 0.672 Hz at N_red = 160) and of the electrical frequency (a quarter of it).
    Here they are read from a rigid-load SADM run (:func:`mbs_jitter.sadm.simulate.simulate_rigid`,
    one wing, ``record_s`` after ``settle_s``, linear trend removed): the amplitude of every
    harmonic ``k f_e`` of the electrical frequency ``f_e = f_full / 4`` up to ``f_max_hz``, from
    the amplitude spectrum (:func:`mbs_jitter.sadm.spectra.amplitude_spectrum`) of the last whole
    number of electrical periods (:func:`mbs_jitter.sadm.spectra.periodic_window`), on whose bins
    the harmonics fall exactly; at least 10 periods, so that the trend's fit takes little of the
    first harmonics.

    Parameters
    ----------
    sadm : SadmConfig
        the drive's table.
    mu, n_red : int and float
        the case.
    record_s, settle_s : float, optional
        record analysed and settling before it, s.
    f_max_hz : float, optional
        highest harmonic kept, Hz.

    Returns
    -------
    (freqs_hz, amplitudes_rad) : tuple of ndarray
        the harmonics ``k f_e`` (k = 1, 2, ...) and their amplitudes (rad, output side).

    Raises
    ------
    ValueError
        ``record_s`` shorter than 10 electrical periods, or ``f_max_hz`` below ``f_e`` or above the
        output rate's Nyquist frequency.
    """
    from mbs_jitter.sadm.simulate import simulate_rigid
    from mbs_jitter.sadm.spectra import amplitude_spectrum, periodic_window

    cfg = sadm.with_updates(mu=int(mu), n_red=float(n_red), duration_s=float(settle_s) + float(record_s), n_wings=1)
    f_e = cfg.full_step_hz / 4.0
    if not f_e * record_s >= 10.0:
        raise ValueError(f"record_s = {record_s} s must hold 10 electrical periods (>= {10.0 / f_e:.4g} s at "
                         f"f_e = {f_e:.4g} Hz)")
    if not f_e <= f_max_hz < 0.5 * cfg.output_rate_hz:
        raise ValueError(f"f_max_hz = {f_max_hz} must lie in [f_e, output_rate_hz / 2) = [{f_e:.4g}, "
                         f"{0.5 * cfg.output_rate_hz:g}) Hz")
    run = simulate_rigid(cfg)
    sl = periodic_window(run.time_s.size, cfg.output_rate_hz, f_e, float(settle_s))
    t = run.time_s[sl] - run.time_s[sl][0]
    u = run.signal("rotor_angle_rad")[sl] / cfg.n_red
    u = u - np.polyval(np.polyfit(t, u, 1), t)
    periods = int(round(u.size * f_e / cfg.output_rate_hz))
    k = np.arange(1, int(f_max_hz / f_e) + 1)
    return k * f_e, amplitude_spectrum(u, cfg.output_rate_hz).amp[k * periods]


def line_contributions(structure, kp, kv, sadm: SadmConfig, mu: int, n_red: float, freqs_hz, amps_rad,
                       window_s: float) -> list[dict[str, float]]:
    """Each line's share of the "all"-convention RPE bound on y: ``a |H_y(f)| w(f)``, largest first.

    ``H`` is :func:`mbs_jitter.budget.frequency.los_response` (the linear closed loop with the
    gearbox spring, the friction's slope at the nominal speed and the rotor's reaction), ``w``
    :func:`rpe_all_weight`; the sum over the lines bounds the RPE of a linear drive train.

    Parameters
    ----------
    structure : DiscreteStructure
        the discretised structure.
    kp, kv : array_like, shape (3,)
        the PD gains.
    sadm : SadmConfig
        the drive's table.
    mu, n_red : int and float
        the case.
    freqs_hz, amps_rad : array_like
        its lines (:func:`drive_lines`).
    window_s : float
        the RPE window, s.

    Returns
    -------
    list of dict[str, float]
        ``{"frequency_hz", "u_rad", "h_y_rad_per_rad", "weight", "rpe_y_rad"}``, by decreasing share.
    """
    from mbs_jitter.budget.frequency import los_response

    f = np.asarray(freqs_hz, dtype=float)
    a = np.asarray(amps_rad, dtype=float)
    h = np.abs(los_response(structure, kp, kv, sadm.with_updates(mu=int(mu), n_red=float(n_red)), f)[:, 1])
    w = rpe_all_weight(f, window_s)
    c = a * h * w
    return [{"frequency_hz": float(f[i]), "u_rad": float(a[i]), "h_y_rad_per_rad": float(h[i]),
             "weight": float(w[i]), "rpe_y_rad": float(c[i])} for i in np.argsort(c)[::-1]]
