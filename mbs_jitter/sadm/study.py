"""The paper's rigid-load study of the SADM (Sanfedino et al. 2017, Fig. 8-10), as data.

:func:`summarize` reduces one rigid-load run to the figures of merit (fundamental,
mean output speed over whole steps, torque peaks 0-60 Hz, current tracking error,
energy balance); :func:`spectra_by_mu` runs the micro-step sweep of Fig. 8. The
analysis window is the last whole number of electrical periods (four full steps,
one turn of the phase currents, the period of the steady state of the stepping) after
the start-up time ``t_skip_s``, stated in every result.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mbs_jitter.config.sadm import SadmConfig, SadmConfigError
from mbs_jitter.sadm.simulate import SadmRun, simulate_rigid
from mbs_jitter.sadm.spectra import Peak, Spectrum, amplitude_spectrum, find_peaks, periodic_window

__all__ = ["RigidLoadSummary", "summarize", "energy_balance", "spectra_by_mu", "default_skip_s", "electrical_hz", "harmonic_table", "PAPER_MUS"]

#: micro-step ratios of the paper's study (Fig. 8)
PAPER_MUS = (1, 2, 4, 8, 16, 32, 64)


def electrical_hz(cfg: SadmConfig) -> float:
    """Electrical frequency of the phase currents, a quarter of the full-step frequency [Hz].

    Parameters
    ----------
    cfg : SadmConfig
        the drive mechanism.

    Returns
    -------
    float
        the electrical frequency [Hz].
    """
    return 0.25 * cfg.full_step_hz


def default_skip_s(cfg: SadmConfig) -> float:
    """Start-up time excluded from the analysis: 20 % of the run [s].

    Parameters
    ----------
    cfg : SadmConfig
        the drive mechanism and its run.

    Returns
    -------
    float
        the start-up time [s].
    """
    return 0.2 * cfg.duration_s


@dataclass(frozen=True)
class RigidLoadSummary:
    """Figures of merit of one rigid-load run (wing 0), SI units unless named.

    Attributes
    ----------
    fundamental_hz : float
        f_mu = mu w_SA N_red / alpha_full [Hz].
    drive_train_mode_hz : float
        sqrt(K_Gear / (J_SA + J_Gear)) / 2 pi [Hz].
    micro_steps_per_s : float
        micro-steps issued per second over the window, measured [1/s].
    mean_output_speed_deg_s : float
        mean array rate over the window [deg/s].
    torque_peaks : list[Peak]
        largest peaks of the output torque spectrum 0-60 Hz (amp in N m), largest first.
    spectrum : Spectrum
        the output torque amplitude spectrum 0-60 Hz [N m].
    current_rms_error_A : float
        RMS of i - i_ref over the window, both phases [A].
    energy_balance : dict[str, float]
        see :func:`energy_balance` (over the window).
    window_s : tuple[float, float]
        (start, end) of the analysis window [s].
    steps_per_s, wall_s : float
        kernel speed [1/s] and wall time [s].
    assumptions : dict[str, object]
        assumed parameter values the result rests on.
    """

    fundamental_hz: float
    drive_train_mode_hz: float
    micro_steps_per_s: float
    mean_output_speed_deg_s: float
    torque_peaks: list[Peak]
    spectrum: Spectrum
    current_rms_error_A: float
    energy_balance: dict[str, float]
    window_s: tuple[float, float]
    steps_per_s: float
    wall_s: float
    assumptions: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dictionary (the CLI's ``--json``).

        Returns
        -------
        dict[str, object]
            the summary's figures, JSON-ready.
        """
        return {
            "fundamental_hz": self.fundamental_hz,
            "drive_train_mode_hz": self.drive_train_mode_hz,
            "micro_steps_per_s": self.micro_steps_per_s,
            "mean_output_speed_deg_s": self.mean_output_speed_deg_s,
            "torque_peaks": [{"f_hz": p.f_hz, "amp_N_m": p.amp} for p in self.torque_peaks],
            "current_rms_error_A": self.current_rms_error_A,
            "energy_balance": self.energy_balance,
            "window_s": list(self.window_s),
            "steps_per_s": self.steps_per_s,
            "wall_s": self.wall_s,
            "assumptions": self.assumptions,
        }


def energy_balance(run: SadmRun, i0: int, i1: int, wing: int = 0) -> dict[str, float]:
    """Energy balance between output samples ``i0`` and ``i1`` [J] and its relative residuals.

    Total: electrical energy in = copper losses + motor and gearbox friction +
    change of stored energy (magnetic, kinetic, gearbox spring, detent).
    Mechanical: work of the electromagnetic torque = friction + change of the
    mechanical stored energy. ``total_residual_rel`` is relative to the
    electrical input, ``mechanical_residual_rel`` to the electromagnetic work.

    Parameters
    ----------
    run : SadmRun
        the run.
    i0, i1 : int
        the first and last output samples of the balance.
    wing : int, optional
        the index of the drive.

    Returns
    -------
    dict[str, float]
        the energies [J], the changes of stored energy (``delta_*``) and the two relative residuals.
    """
    e = {k: float(run.signal(k, wing)[i1] - run.signal(k, wing)[i0]) for k in ("electrical_in_J", "copper_loss_J", "em_work_J", "motor_friction_J", "gear_friction_J")}
    stored = run.stored_energy_J(wing)
    d = {k: float(v[i1] - v[i0]) for k, v in stored.items()}
    mech_stored = d["kinetic_J"] + d["spring_J"] + d["detent_J"]
    friction = e["motor_friction_J"] + e["gear_friction_J"]
    total_res = e["electrical_in_J"] - (e["copper_loss_J"] + friction + d["magnetic_J"] + mech_stored)
    mech_res = e["em_work_J"] - (friction + mech_stored)
    return {
        **e,
        **{f"delta_{k}": v for k, v in d.items()},
        "total_residual_rel": total_res / e["electrical_in_J"] if e["electrical_in_J"] else math.nan,
        "mechanical_residual_rel": mech_res / e["em_work_J"] if e["em_work_J"] else math.nan,
    }


def summarize(run: SadmRun, t_skip_s: float | None = None, n_peaks: int = 10, f_max_hz: float = 60.0) -> RigidLoadSummary:
    """Figures of merit of a rigid-load run over the last whole number of electrical periods after ``t_skip_s``.

    Parameters
    ----------
    run : SadmRun
        the run.
    t_skip_s : float or None, optional
        start-up time excluded [s] (None: :func:`default_skip_s`).
    n_peaks : int, optional
        the number of spectral peaks listed.
    f_max_hz : float, optional
        the highest frequency of the spectrum [Hz].

    Returns
    -------
    RigidLoadSummary
        the figures of merit.

    Raises
    ------
    mbs_jitter.config.sadm.SadmConfigError
        The speed command is a schedule, or zero (nothing to analyse).
    ValueError
        The window after ``t_skip_s`` holds no whole full-step period (the callers check it first).
    """
    cfg = run.config
    if cfg.speed_schedule:
        raise SadmConfigError("[sadm] speed_schedule is set: the rigid-load analysis needs a constant speed command "
                              "(omega_sa_deg_s)")
    skip = default_skip_s(cfg) if t_skip_s is None else t_skip_s
    fs = cfg.output_rate_hz
    n = run.time_s.size
    if cfg.full_step_hz <= 0.0:
        raise SadmConfigError("[sadm] omega_sa_deg_s = 0: no stepping to analyse")
    sl = periodic_window(n, fs, electrical_hz(cfg), skip)
    i0 = sl.start - 1 if sl.start > 0 else 0
    i1 = sl.stop - 1
    t0 = run.time_s[i0] if sl.start > 0 else 0.0
    t1 = run.time_s[i1]
    theta = run.signal("output_angle_rad")
    th0 = theta[i0] if sl.start > 0 else 0.0
    speed = math.degrees((theta[i1] - th0) / (t1 - t0))
    nm = run.n_micro
    micro_rate = (nm[i1] - (nm[i0] if sl.start > 0 else 0)) / (t1 - t0)
    tq = run.signal("torque_output_N_m")[sl]
    spec = amplitude_spectrum(tq, fs, f_max_hz, unit="N m", label=f"output torque, mu = {cfg.mu}")
    peaks = find_peaks(spec, n_peaks, f_min_hz=0.5 * electrical_hz(cfg), f_max_hz=f_max_hz)
    err2 = 0.5 * (run.signal("tracking_error_sq_a_A2")[sl] + run.signal("tracking_error_sq_b_A2")[sl])
    return RigidLoadSummary(
        fundamental_hz=cfg.fundamental_hz,
        drive_train_mode_hz=cfg.drive_train_mode_hz,
        micro_steps_per_s=float(micro_rate),
        mean_output_speed_deg_s=speed,
        torque_peaks=peaks,
        spectrum=spec,
        current_rms_error_A=float(math.sqrt(err2.mean())),
        energy_balance=energy_balance(run, i0, i1),
        window_s=(float(t0), float(t1)),
        steps_per_s=run.steps_per_s,
        wall_s=run.wall_s,
        assumptions=run.assumptions,
    )


def spectra_by_mu(cfg: SadmConfig, mus: Sequence[int] = PAPER_MUS, t_skip_s: float | None = None) -> dict[int, RigidLoadSummary]:
    """Rigid-load runs of ``cfg`` for each micro-step ratio (paper Fig. 8): mu -> summary.

    Parameters
    ----------
    cfg : SadmConfig
        the drive mechanism and its run.
    mus : sequence[int], optional
        the micro-step ratios.
    t_skip_s : float or None, optional
        start-up time excluded [s] (None: :func:`default_skip_s`).

    Returns
    -------
    dict[int, RigidLoadSummary]
        mu -> summary of its run.
    """
    out: dict[int, RigidLoadSummary] = {}
    for mu in mus:
        c = cfg.with_updates(mu=int(mu))
        out[int(mu)] = summarize(simulate_rigid(c), t_skip_s)
    return out


def harmonic_table(run: SadmRun, n_harmonics: int, t_skip_s: float | None = None, signal: str = "torque_output_N_m") -> np.ndarray:
    """Amplitudes (n_harmonics,) of a signal at k f_mu over the summary window.

    Parameters
    ----------
    run : SadmRun
        the run.
    n_harmonics : int
        the number of harmonics.
    t_skip_s : float or None, optional
        start-up time excluded [s] (None: :func:`default_skip_s`).
    signal : str, optional
        the signal's name.

    Returns
    -------
    ndarray, shape (n_harmonics,)
        the amplitudes, in the signal's unit.
    """
    from mbs_jitter.sadm.spectra import harmonic_amplitudes

    cfg = run.config
    skip = default_skip_s(cfg) if t_skip_s is None else t_skip_s
    sl = periodic_window(run.time_s.size, cfg.output_rate_hz, electrical_hz(cfg), skip)
    return harmonic_amplitudes(run.signal(signal)[sl], cfg.output_rate_hz, cfg.fundamental_hz, n_harmonics)
