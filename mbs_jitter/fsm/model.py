"""The fast steering mirror: per-axis piezo tip/tilt model, Eq. (15) of Sanfedino et al. (2017).

One SISO model per axis (two decoupled identical axes)::

    F_pz(s) = theta_pz(s) / V_in(s)
            = G_pz w_pz^2 / ((tau_Amp s + 1) (s^2 + 2 zeta_pz w_pz s + w_pz^2))

so that the static gain is G_pz (rad/V). Two parameter sets: the theoretical one from
the device data (Eq. 16) and the one identified on the bench (Eq. 17).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from mbs_jitter.errors import InputError

__all__ = [
    "FsmParameterError",
    "check_positive",
    "FsmParameters",
    "identified_parameters",
    "theoretical_parameters",
    "fsm_transfer_function",
    "fsm_state_space",
]


class FsmParameterError(InputError):
    """An invalid mirror, camera or controller parameter (names the field and its allowed range)."""


def check_positive(owner: str, name: str, value: float) -> float:
    """``value`` as a float, or :class:`FsmParameterError` naming ``owner`` and ``name`` unless finite and > 0.

    Parameters
    ----------
    owner : str
        what the value belongs to, for the message.
    name : str
        the field's name, for the message.
    value : float
        the value checked.

    Returns
    -------
    float
        ``value``.

    Raises
    ------
    FsmParameterError
        ``value`` is not a real number, not finite, or not > 0.
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise FsmParameterError(f"{owner}: {name} must be a real number, got {value!r}") from None
    if not np.isfinite(v) or v <= 0.0:
        raise FsmParameterError(f"{owner}: {name} must be finite and > 0, got {value!r}")
    return v


@dataclass(frozen=True)
class FsmParameters:
    """Parameters of one mirror axis (Eq. 15), SI units.

    Attributes
    ----------
    g_pz_rad_per_V : float
        static gain G_pz, mechanical tilt per input volt, rad/V.
    tau_amp_s : float
        amplifier time constant tau_Amp, s.
    zeta_pz : float
        damping ratio of the platform resonance, in (0, 1.5].
    omega_pz_rad_s : float
        platform resonance w_pz (with the mirror), rad/s.
    source : str
        where the values come from.
    assumptions : tuple[str, ...]
        values of the set that are assumptions of this project, not device data.
    """

    g_pz_rad_per_V: float
    tau_amp_s: float
    zeta_pz: float
    omega_pz_rad_s: float
    source: str
    assumptions: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        owner = f"FSM parameters ({self.source})"
        for name in ("g_pz_rad_per_V", "tau_amp_s", "zeta_pz", "omega_pz_rad_s"):
            object.__setattr__(self, name, check_positive(owner, name, getattr(self, name)))
        if self.zeta_pz > 1.5:
            raise FsmParameterError(f"{owner}: zeta_pz must lie in (0, 1.5], got {self.zeta_pz!r}")
        object.__setattr__(self, "assumptions", tuple(str(a) for a in self.assumptions))

    def to_dict(self) -> dict:
        """Plain-dict view (JSON-ready).

        Returns
        -------
        dict
            the fields by name (``assumptions`` as a list).
        """
        return {
            "g_pz_rad_per_V": self.g_pz_rad_per_V,
            "tau_amp_s": self.tau_amp_s,
            "zeta_pz": self.zeta_pz,
            "omega_pz_rad_s": self.omega_pz_rad_s,
            "source": self.source,
            "assumptions": list(self.assumptions),
        }


def identified_parameters() -> FsmParameters:
    """The bench-identified parameters, Eq. (17) (paper; reference-case.md).

    G_pz = 1.99e-1 mrad/V, tau_Amp = 5.42e-1 ms, zeta_pz = 0.3044, w_pz = 8.26e3 rad/s.

    Returns
    -------
    FsmParameters
        the parameters of Eq. (17).
    """
    return FsmParameters(
        g_pz_rad_per_V=1.99e-4,
        tau_amp_s=5.42e-4,
        zeta_pz=0.3044,
        omega_pz_rad_s=8.26e3,
        source="identified on the bench, Sanfedino et al. (2017) Eq. (17)",
    )


def theoretical_parameters(
    *,
    stroke_m: float = 15e-6,
    v_in_max_V: float = 10.0,
    theta_max_rad: float = 2.7e-3,
    amplifier_cutoff_hz: float = 300.0,
    omega_pz0_rad_s: float = 2.0 * np.pi * 3.3e3,
    inertia_platform_kg_m2: float = 1.5e-6,
    inertia_mirror_kg_m2: float = 7.1e-6,
    zeta_pz: float = 0.3044,
) -> FsmParameters:
    """Theoretical parameters from the device data, Eq. (16).

    G_pz = theta_max / V_in,max with theta_max = atan(stroke / R_pz) = 2.7 mrad at 10 V
    (paper: 0.27 mrad/V); tau_Amp = 1 / (2 pi f_amp) with the amplifier cut-off
    f_amp ~ 300 Hz (paper); w_pz = w_pz0 / sqrt(1 + I_m / I_pz0) (paper, Eq. 16).

    Parameters
    ----------
    stroke_m : float, optional
        piezo stroke at v_in_max_V, m (paper: 15 um).
    v_in_max_V : float, optional
        input voltage of the full stroke, V (paper: 10 V).
    theta_max_rad : float, optional
        tilt at full stroke, rad (paper: 2.7 mrad); fixes the lever arm
        R_pz = stroke / tan(theta_max).
    amplifier_cutoff_hz : float, optional
        amplifier bandwidth, Hz (paper: about 300 Hz).
    omega_pz0_rad_s : float, optional
        unloaded platform resonance, rad/s (assumption: 3.3 kHz, the
        order of the device's data-sheet value; the paper does not give it).
    inertia_platform_kg_m2 : float, optional
        platform inertia about the tilt axis I_pz0 (assumption).
    inertia_mirror_kg_m2 : float, optional
        mirror inertia about the tilt axis I_m (assumption: a fused-silica
        disc of 50 mm diameter and 10 mm thickness, about a diameter).
    zeta_pz : float, optional
        damping ratio (assumption: the device data give none; the identified value).

    Returns
    -------
    FsmParameters
        the parameters of Eq. (16), the assumptions listed.
    """
    owner = "theoretical FSM parameters"
    stroke = check_positive(owner, "stroke_m", stroke_m)
    vmax = check_positive(owner, "v_in_max_V", v_in_max_V)
    theta = check_positive(owner, "theta_max_rad", theta_max_rad)
    lever = stroke / np.tan(theta)
    g = np.arctan(stroke / lever) / vmax
    tau = 1.0 / (2.0 * np.pi * check_positive(owner, "amplifier_cutoff_hz", amplifier_cutoff_hz))
    w0 = check_positive(owner, "omega_pz0_rad_s", omega_pz0_rad_s)
    ratio = check_positive(owner, "inertia_mirror_kg_m2", inertia_mirror_kg_m2) / check_positive(
        owner, "inertia_platform_kg_m2", inertia_platform_kg_m2
    )
    return FsmParameters(
        g_pz_rad_per_V=g,
        tau_amp_s=tau,
        zeta_pz=zeta_pz,
        omega_pz_rad_s=w0 / np.sqrt(1.0 + ratio),
        source="device data, Sanfedino et al. (2017) Eq. (16)",
        assumptions=(
            f"unloaded resonance w_pz0 = {w0:.6g} rad/s",
            f"platform inertia I_pz0 = {inertia_platform_kg_m2:.6g} kg m^2",
            f"mirror inertia I_m = {inertia_mirror_kg_m2:.6g} kg m^2",
            f"damping zeta_pz = {zeta_pz:.6g} (no device datum)",
        ),
    )


def fsm_transfer_function(params: FsmParameters) -> control.TransferFunction:
    """Eq. (15) as a python-control transfer function, input ``v_in`` (V), output ``theta_pz`` (rad).

    Parameters
    ----------
    params : FsmParameters
        the mirror axis.

    Returns
    -------
    control.TransferFunction
        ``G_pz w_pz^2 / ((tau_Amp s + 1)(s^2 + 2 zeta_pz w_pz s + w_pz^2))``.
    """
    w = params.omega_pz_rad_s
    den = np.polymul([params.tau_amp_s, 1.0], [1.0, 2.0 * params.zeta_pz * w, w * w])
    return control.tf([params.g_pz_rad_per_V * w * w], den, inputs="v_in", outputs="theta_pz", name="fsm")


def fsm_state_space(params: FsmParameters) -> control.StateSpace:
    """Eq. (15) in state space: states amplifier output (V), tilt (rad) and tilt rate (rad/s).

    Input ``v_in`` (V), output ``theta_pz`` (rad).

    Parameters
    ----------
    params : FsmParameters
        the mirror axis.

    Returns
    -------
    control.StateSpace
        states ``v_amp``, ``theta_pz``, ``theta_pz_dot``.
    """
    w, z, tau, g = params.omega_pz_rad_s, params.zeta_pz, params.tau_amp_s, params.g_pz_rad_per_V
    a = np.array([[-1.0 / tau, 0.0, 0.0], [0.0, 0.0, 1.0], [g * w * w, -w * w, -2.0 * z * w]])
    b = np.array([[1.0 / tau], [0.0], [0.0]])
    c = np.array([[0.0, 1.0, 0.0]])
    return control.ss(
        a, b, c, [[0.0]], inputs="v_in", outputs="theta_pz", states=["v_amp", "theta_pz", "theta_pz_dot"], name="fsm"
    )
