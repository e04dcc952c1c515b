"""Reaction wheel disturbances: the empirical harmonic model and the wheel's own modes.

The empirical model (Masterson, Miller and Grogan, "Development and validation of reaction
wheel disturbance models: empirical model", J. Sound Vib. 249(3), 575-598, 2002, Eq. 1) writes
each disturbance of a wheel at the speed ``Omega`` [rad/s] as discrete harmonics of the speed
with amplitudes proportional to its square::

    m(t) = sum_i C_i Omega^2 sin(h_i Omega t + phi_i)

for the radial force, the radial torque and the axial force; the static and dynamic
imbalances are the ``h = 1`` terms of the radial force and torque (``C_1 = U_s`` in kg m,
``U_d`` in kg m^2). The radial disturbances rotate with the flywheel: the radial vector is
``C_i Omega^2 [cos(theta_i) r_1 + sin(theta_i) r_2]`` with ``theta_i = h_i psi(t) + phi_i``,
``psi`` the flywheel angle and ``(r_1, r_2, a)`` a right-handed frame of the spin axis ``a``, so
each radial component carries the line ``C_i Omega^2 sin(h_i Omega t + phi_i)`` (phases 90 deg
apart). The axial force is ``C_i Omega^2 sin(theta_i) a``.

Optional internal modes (the "disturbance amplification" seen in wheel tests) filter the
lines with the transmissibility from the flywheel to its housing, the housing blocked:

- rocking: a rigid rotor (polar inertia ``I_p``, transverse ``I_t``) tilting against a
  rotational spring ``k = I_t (2 pi f_0)^2`` with damping ``c = 2 zeta I_t 2 pi f_0``; a tilt
  ``psi = psi_x + i psi_y`` obeys ``I_t psi'' - i I_p Omega psi' + c psi' + k psi = M``, so a
  forward-whirling moment at ``w`` is transmitted with ``(k + i c w) / (k - I_t w^2 + I_p Omega w
  + i c w)``; the whirl frequencies split as the roots of ``I_t w^2 -+ I_p Omega w - k = 0``
  (forward rising with the speed, backward falling). The radial torque lines whirl forward.
- radial and axial translation: a mass on a spring, ``(1 + 2 i zeta r) / (1 - r^2 + 2 i zeta r)``
  with ``r = w / w_0``, on the radial and the axial force.

At a varying speed the amplitudes and the transmissibility follow the instantaneous speed
(quasi-static), and the phase is the integral of the speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mbs_jitter.config.limits import RPM_TO_RAD_S
from mbs_jitter.config.sources import SERIES_KINDS, SourcesConfig, SpeedProfileConfig, WheelConfig, WheelModelConfig
from mbs_jitter.sources.model import LineSpectrum, SourceInputError, Spectrum
from mbs_jitter.sources.registry import SourceKind, register

__all__ = ["SpeedProfile", "Series", "Rocking", "Translation", "WheelModel", "Wheel", "radial_basis",
           "whirl_frequencies_hz"]


def radial_basis(axis) -> tuple[np.ndarray, np.ndarray]:
    """``(r_1, r_2)``: unit vectors making ``(r_1, r_2, a)`` right-handed for the spin axis ``a``.

    Parameters
    ----------
    axis : array_like, shape (3,)
        spin axis (normalised here).

    Returns
    -------
    r1, r2 : ndarray, shape (3,)
        two unit vectors perpendicular to the axis and to each other.
    """
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    helper = np.eye(3)[int(np.argmin(np.abs(a)))]
    r1 = np.cross(helper, a)
    r1 /= np.linalg.norm(r1)
    return r1, np.cross(a, r1)


@dataclass(frozen=True)
class SpeedProfile:
    """Speed over time: constant, or a linear ramp from ``w0`` to ``w1`` on ``[t0, t1]`` (rad/s, s).

    A constant profile has ``w0 == w1``; a zero crossing is a ramp with ``w0 w1 < 0``.

    Attributes
    ----------
    kind : str
        ``"constant"``, ``"ramp"`` or ``"zero_crossing"``.
    w0_rad_s, w1_rad_s : float
        the speeds at the ramp's start and end, rad/s.
    t0_s, t1_s : float
        the ramp's start and end, s.
    """

    kind: str
    w0_rad_s: float
    w1_rad_s: float
    t0_s: float = 0.0
    t1_s: float = 0.0

    @classmethod
    def from_config(cls, cfg: SpeedProfileConfig) -> "SpeedProfile":
        """From a ``speed`` table (rpm converted to rad/s).

        Parameters
        ----------
        cfg : SpeedProfileConfig
            the validated ``speed`` table.

        Returns
        -------
        SpeedProfile
            the profile.
        """
        if cfg.profile == "constant":
            w = cfg.rpm * RPM_TO_RAD_S
            return cls("constant", w, w)
        return cls(cfg.profile, cfg.rpm_start * RPM_TO_RAD_S, cfg.rpm_end * RPM_TO_RAD_S, cfg.start_s, cfg.end_s)

    @classmethod
    def constant(cls, rpm: float) -> "SpeedProfile":
        """A constant speed of ``rpm``.

        Parameters
        ----------
        rpm : float
            the speed, rpm.

        Returns
        -------
        SpeedProfile
            the constant profile.
        """
        return cls("constant", rpm * RPM_TO_RAD_S, rpm * RPM_TO_RAD_S)

    @property
    def stationary(self) -> bool:
        """True for a constant speed."""
        return self.kind == "constant"

    def omega_rad_s(self, t_s) -> np.ndarray:
        """Speed at ``t_s``, rad/s.

        Parameters
        ----------
        t_s : array_like
            instants, s (any shape).

        Returns
        -------
        ndarray
            the speed, rad/s, of the shape of ``t_s``.
        """
        t = np.asarray(t_s, float)
        if self.stationary:
            return np.full(t.shape, self.w0_rad_s)
        frac = np.clip((t - self.t0_s) / (self.t1_s - self.t0_s), 0.0, 1.0)
        return self.w0_rad_s + (self.w1_rad_s - self.w0_rad_s) * frac

    def angle_rad(self, t_s) -> np.ndarray:
        """Flywheel angle ``psi(t) = integral_0^t Omega``, rad (``psi(0) = 0``).

        Parameters
        ----------
        t_s : array_like
            instants, s (any shape).

        Returns
        -------
        ndarray
            the angle, rad, of the shape of ``t_s``.
        """
        t = np.asarray(t_s, float)
        if self.stationary:
            return self.w0_rad_s * t
        t0, t1, w0, w1 = self.t0_s, self.t1_s, self.w0_rad_s, self.w1_rad_s
        slope = (w1 - w0) / (t1 - t0)
        tc = np.clip(t, t0, t1)
        return w0 * np.minimum(t, t0) + w0 * (tc - t0) + 0.5 * slope * (tc - t0) ** 2 + w1 * np.maximum(t - t1, 0.0)

    def describe(self) -> str:
        """The profile in words (rpm, s).

        Returns
        -------
        str
            e.g. ``"constant 1500 rpm"``.
        """
        if self.stationary:
            return f"constant {self.w0_rad_s / RPM_TO_RAD_S:g} rpm"
        return (f"{self.kind} {self.w0_rad_s / RPM_TO_RAD_S:g} -> {self.w1_rad_s / RPM_TO_RAD_S:g} rpm "
                f"from {self.t0_s:g} s to {self.t1_s:g} s")


@dataclass(frozen=True)
class Series:
    """One harmonic series: harmonic numbers ``h``, coefficients ``c_si`` (kg m or kg m^2), given phases (rad) or None.

    Attributes
    ----------
    kind : str
        ``"radial_force"``, ``"radial_torque"`` or ``"axial_force"``.
    h : ndarray
        harmonic numbers.
    c_si : ndarray
        coefficients, kg m (forces) or kg m^2 (torques).
    phases_rad : ndarray or None
        the phases given by the model, rad, or None (drawn).
    source : str
        where the coefficients come from.
    """

    kind: str
    h: np.ndarray
    c_si: np.ndarray
    phases_rad: np.ndarray | None
    source: str


@dataclass(frozen=True)
class Rocking:
    """Rocking mode: zero-speed frequency ``f0_hz``, damping ``zeta``, transverse inertia ``it_kg_m2``.

    Attributes
    ----------
    f0_hz : float
        the zero-speed frequency, Hz.
    zeta : float
        the damping ratio.
    it_kg_m2 : float
        the transverse inertia, kg m^2.
    """

    f0_hz: float
    zeta: float
    it_kg_m2: float

    def transmissibility(self, w_rad_s, omega_rad_s: float, ip_kg_m2: float) -> np.ndarray:
        """Moment transmitted to the housing per moment on the rotor, forward whirl at ``w`` (spin ``|Omega|``).

        Parameters
        ----------
        w_rad_s : array_like
            pulsations of the lines, rad/s.
        omega_rad_s : float
            the spin speed, rad/s (the sign is ignored).
        ip_kg_m2 : float
            the flywheel's polar inertia, kg m^2.

        Returns
        -------
        ndarray of complex
            the transmissibility, of the shape of ``w_rad_s``.
        """
        w = np.asarray(w_rad_s, float)
        w0 = 2.0 * math.pi * self.f0_hz
        k = self.it_kg_m2 * w0 * w0
        c = 2.0 * self.zeta * self.it_kg_m2 * w0
        return (k + 1j * c * w) / (k - self.it_kg_m2 * w * w + ip_kg_m2 * abs(omega_rad_s) * w + 1j * c * w)


@dataclass(frozen=True)
class Translation:
    """Translation mode of the wheel on its bearings: ``f0_hz``, ``zeta``.

    Attributes
    ----------
    f0_hz : float
        the mode's frequency, Hz.
    zeta : float
        the damping ratio.
    """

    f0_hz: float
    zeta: float

    def transmissibility(self, w_rad_s) -> np.ndarray:
        """Force transmitted to the housing per force on the rotor at ``w``.

        Parameters
        ----------
        w_rad_s : array_like
            pulsations of the lines, rad/s.

        Returns
        -------
        ndarray of complex
            the transmissibility, of the shape of ``w_rad_s``.
        """
        r = np.asarray(w_rad_s, float) / (2.0 * math.pi * self.f0_hz)
        return (1.0 + 2j * self.zeta * r) / (1.0 - r * r + 2j * self.zeta * r)


def whirl_frequencies_hz(rocking: Rocking, ip_kg_m2: float, omega_rad_s) -> tuple[np.ndarray, np.ndarray]:
    """Forward and backward whirl frequencies of the rocking mode at the speeds ``omega_rad_s``, Hz.

    Roots of ``I_t w^2 -+ I_p Omega w - k = 0`` (undamped): ``w = (sqrt((I_p Omega)^2 + 4 I_t k) +- I_p Omega) / (2 I_t)``.

    Parameters
    ----------
    rocking : Rocking
        the rocking mode (zero-speed frequency, transverse inertia).
    ip_kg_m2 : float
        the flywheel's polar inertia, kg m^2.
    omega_rad_s : array_like
        spin speeds, rad/s (any shape; the sign is ignored).

    Returns
    -------
    forward_hz, backward_hz : ndarray
        the whirl frequencies, Hz, of the shape of ``omega_rad_s``.
    """
    om = np.abs(np.asarray(omega_rad_s, float))
    w0 = 2.0 * math.pi * rocking.f0_hz
    it = rocking.it_kg_m2
    root = np.sqrt((ip_kg_m2 * om) ** 2 + 4.0 * it * it * w0 * w0)
    return (root + ip_kg_m2 * om) / (4.0 * math.pi * it), (root - ip_kg_m2 * om) / (4.0 * math.pi * it)


@dataclass(frozen=True)
class WheelModel:
    """A wheel type: its series, polar inertia and optional modes.

    Attributes
    ----------
    name : str
        the model's name in ``[sources.wheel_models]``.
    ip_kg_m2 : float
        the flywheel's polar inertia, kg m^2.
    series : tuple of Series
        the harmonic series.
    rocking : Rocking or None
        the rocking mode, or None.
    radial_translation, axial_translation : Translation or None
        the translation modes, or None.
    description : str
        what the model is, in words (may be empty).
    assumptions : tuple of str
        the table's notes.
    """

    name: str
    ip_kg_m2: float
    series: tuple[Series, ...]
    rocking: Rocking | None = None
    radial_translation: Translation | None = None
    axial_translation: Translation | None = None
    description: str = ""
    assumptions: tuple[str, ...] = ()

    @classmethod
    def from_config(cls, name: str, cfg: WheelModelConfig) -> "WheelModel":
        """From a ``[sources.wheel_models.<name>]`` table.

        Parameters
        ----------
        name : str
            the model's name.
        cfg : WheelModelConfig
            its validated table.

        Returns
        -------
        WheelModel
            the model.
        """
        series = []
        for kind in SERIES_KINDS:
            s = getattr(cfg, kind)
            if s is None:
                continue
            ph = None if s.phases_deg is None else np.deg2rad(np.asarray(s.phases_deg, float))
            series.append(Series(kind, np.asarray(s.harmonics, float), s.coefficients_si(), ph, s.source))
        rock = None if cfg.rocking is None else Rocking(cfg.rocking.frequency_hz, cfg.rocking.zeta,
                                                        cfg.rocking.transverse_inertia_kg_m2)
        rt = None if cfg.radial_translation is None else Translation(cfg.radial_translation.frequency_hz,
                                                                     cfg.radial_translation.zeta)
        at = None if cfg.axial_translation is None else Translation(cfg.axial_translation.frequency_hz,
                                                                    cfg.axial_translation.zeta)
        return cls(name, cfg.polar_inertia_kg_m2, tuple(series), rock, rt, at, cfg.description, tuple(cfg.notes))

    def gain(self, kind: str, w_rad_s, omega_rad_s: float) -> np.ndarray:
        """Transmissibility of the wheel's modes for a line of series ``kind`` at ``w`` (spin ``|Omega|``); 1 without modes.

        Parameters
        ----------
        kind : str
            the series' kind (``"radial_force"``, ``"radial_torque"``, ``"axial_force"``).
        w_rad_s : array_like
            pulsations of the lines, rad/s.
        omega_rad_s : float
            the spin speed, rad/s.

        Returns
        -------
        ndarray of complex
            the transmissibility, of the shape of ``w_rad_s``.
        """
        w = np.asarray(w_rad_s, float)
        if kind == "radial_torque" and self.rocking is not None:
            return self.rocking.transmissibility(w, omega_rad_s, self.ip_kg_m2)
        if kind == "radial_force" and self.radial_translation is not None:
            return self.radial_translation.transmissibility(w)
        if kind == "axial_force" and self.axial_translation is not None:
            return self.axial_translation.transmissibility(w)
        return np.ones(w.shape, complex)

    def internal_modes_hz(self, omega_rad_s) -> dict[str, np.ndarray]:
        """The wheel's own mode frequencies at the speeds ``omega_rad_s`` (Hz), for the Campbell plot.

        Parameters
        ----------
        omega_rad_s : array_like
            spin speeds, rad/s.

        Returns
        -------
        dict[str, ndarray]
            mode name -> its frequencies, Hz, of the shape of ``omega_rad_s``.
        """
        om = np.asarray(omega_rad_s, float)
        out = {}
        if self.rocking is not None:
            fw, bw = whirl_frequencies_hz(self.rocking, self.ip_kg_m2, om)
            out["rocking forward whirl"] = fw
            out["rocking backward whirl"] = bw
        if self.radial_translation is not None:
            out["radial translation"] = np.full(om.shape, self.radial_translation.f0_hz)
        if self.axial_translation is not None:
            out["axial translation"] = np.full(om.shape, self.axial_translation.f0_hz)
        return out


@dataclass(frozen=True)
class Wheel:
    """One wheel on the hub: model, centre ``position_m`` and unit spin ``axis`` (hub frame), speed profile.

    ``phases`` holds the phase ``phi_i`` (rad) of every harmonic of every series: the model's
    when it gives them, else drawn uniformly in [0, 2 pi) from ``(seed, index)``.

    Attributes
    ----------
    name : str
        the wheel's name.
    model : WheelModel
        its model.
    position_m : ndarray, shape (3,)
        its centre, hub frame, m.
    axis : ndarray, shape (3,)
        its unit spin axis, hub frame.
    speed : SpeedProfile
        its speed profile.
    phases : tuple of ndarray
        one array of phases per series, rad.
    phase_origin : str
        where the phases come from, in words.
    """

    name: str
    model: WheelModel
    position_m: np.ndarray
    axis: np.ndarray
    speed: SpeedProfile
    phases: tuple[np.ndarray, ...] = field(repr=False)
    phase_origin: str = ""

    kind = "wheel"

    @property
    def spectrum(self) -> Spectrum:
        """``"lines"``: harmonics of the speed (at a constant speed, :meth:`lines`)."""
        return "lines"

    @classmethod
    def build(cls, name: str, cfg: WheelConfig, model: WheelModel, *, seed: int, index: int,
              speed: SpeedProfile | None = None) -> "Wheel":
        """A wheel from its table; ``speed`` replaces the table's profile (a speed sweep).

        Parameters
        ----------
        name : str
            the wheel's name.
        cfg : WheelConfig
            its validated table.
        model : WheelModel
            its model.
        seed, index : int
            the phases not given by the model are drawn from ``(seed, index)``.
        speed : SpeedProfile or None, optional
            a profile in place of the table's.

        Returns
        -------
        Wheel
            the wheel.
        """
        rng = np.random.default_rng([int(seed), int(index)])
        phases = []
        drawn = False
        for s in model.series:
            if s.phases_rad is not None:
                phases.append(np.asarray(s.phases_rad, float))
            else:
                phases.append(rng.uniform(0.0, 2.0 * math.pi, s.h.size))
                drawn = True
        origin = (f"phases drawn uniformly in [0, 2 pi) with seed ({seed}, {index})" if drawn
                  else "phases given by the wheel model")
        return cls(name, model, np.asarray(cfg.position_m, float), cfg.unit_axis(),
                   SpeedProfile.from_config(cfg.speed) if speed is None else speed, tuple(phases), origin)

    def with_speed(self, speed: SpeedProfile) -> "Wheel":
        """The same wheel (phases kept) at another speed profile.

        Parameters
        ----------
        speed : SpeedProfile
            the new profile.

        Returns
        -------
        Wheel
            the wheel at ``speed``.
        """
        return Wheel(self.name, self.model, self.position_m, self.axis, speed, self.phases, self.phase_origin)

    @property
    def stationary(self) -> bool:
        """True at a constant speed."""
        return self.speed.stationary

    def angular_momentum_N_m_s(self, t_s: float = 0.0) -> np.ndarray:
        """Flywheel angular momentum ``I_p Omega a`` at ``t_s`` (hub frame), N m s.

        Parameters
        ----------
        t_s : float, optional
            the instant, s.

        Returns
        -------
        ndarray, shape (3,)
            the angular momentum, N m s.
        """
        return self.model.ip_kg_m2 * float(self.speed.omega_rad_s(t_s)) * self.axis

    def _vectors(self, kind: str, z: np.ndarray, e: np.ndarray, r1, r2) -> np.ndarray:
        """(n, 3) disturbance vectors ``Re/Im`` of ``z e`` on the radial basis, or ``Im`` along the axis."""
        v = z * e
        if kind == "axial_force":
            return np.imag(v)[:, None] * self.axis[None, :]
        return np.real(v)[:, None] * r1[None, :] + np.imag(v)[:, None] * r2[None, :]

    def lines(self, com_m) -> LineSpectrum:
        """The wheel's lines at its constant speed: wrench phasors at the centre of mass ``com_m``.

        Parameters
        ----------
        com_m : array_like, shape (3,)
            the system's centre of mass in the hub frame, m.

        Returns
        -------
        LineSpectrum
            one line per harmonic of every series (none at zero speed).

        Raises
        ------
        SourceInputError
            When the speed is not constant (no line spectrum: use :meth:`wrench_history`).
        """
        if not self.stationary:
            raise SourceInputError(f"wheel {self.name!r}: the speed profile ({self.speed.describe()}) is not "
                                   "constant: no stationary line spectrum")
        om = self.speed.w0_rad_s
        if om == 0.0:
            return LineSpectrum.empty()
        r1, r2 = radial_basis(self.axis)
        arm = self.position_m - np.asarray(com_m, float)
        freqs, phasors, labels = [], [], []
        for s, phi in zip(self.model.series, self.phases):
            w = s.h * abs(om)
            g = self.model.gain(s.kind, w, om)
            if om < 0.0:
                g = np.conj(g)
            z = s.c_si * om * om * g * np.exp(1j * phi)
            # the vector Re(z e^{i h om t}) r1 + Im(z e^{i h om t}) r2 (radial) or Im(...) a (axial), as lines
            # Im(P e^{i |w| t}): for om > 0, Re(z e^{iwt}) = Im(i z e^{iwt}); for om < 0, e^{iwt} = conj(e^{i|w|t})
            if s.kind == "axial_force":
                vec = (z if om > 0 else -np.conj(z))[:, None] * self.axis[None, :]
            elif om > 0:
                vec = (1j * z)[:, None] * r1[None, :] + z[:, None] * r2[None, :]
            else:
                zc = np.conj(z)
                vec = (1j * zc)[:, None] * r1[None, :] - zc[:, None] * r2[None, :]
            if s.kind == "radial_torque":
                wr = np.hstack([np.zeros_like(vec), vec])
            else:
                wr = np.hstack([vec, np.cross(arm[None, :], vec)])
            freqs.append(w / (2.0 * math.pi))
            phasors.append(wr)
            labels += [f"{self.name} {s.kind} h={h:g}" for h in s.h]
        return LineSpectrum(np.concatenate(freqs), np.vstack(phasors), tuple(labels))

    def wrench_history(self, t_s, com_m) -> np.ndarray:
        """The wheel's wrench at the centre of mass at the instants ``t_s``, N and N m.

        Amplitudes ``C_i Omega(t)^2`` and the modes' transmissibility at the instantaneous speed,
        phases ``h_i psi(t) + phi_i``.

        Parameters
        ----------
        t_s : array_like, shape (nt,)
            instants, s.
        com_m : array_like, shape (3,)
            the system's centre of mass in the hub frame, m.

        Returns
        -------
        ndarray, shape (nt, 6)
            ``F_x .. T_z``, N and N m.
        """
        t = np.asarray(t_s, float).reshape(-1)
        om = self.speed.omega_rad_s(t)
        psi = self.speed.angle_rad(t)
        r1, r2 = radial_basis(self.axis)
        arm = self.position_m - np.asarray(com_m, float)
        out = np.zeros((t.size, 6))
        for s, phi in zip(self.model.series, self.phases):
            v = np.zeros(t.size, complex)  # sum over the harmonics of z_i(t) exp(i h_i psi(t))
            for i in range(s.h.size):
                if self.stationary:  # one complex amplitude for the whole history
                    om0 = self.speed.w0_rad_s
                    g = complex(self.model.gain(s.kind, np.array([s.h[i] * abs(om0)]), om0)[0])
                    z = s.c_si[i] * om0 * om0 * (np.conj(g) if om0 < 0.0 else g) * np.exp(1j * phi[i])
                else:
                    g = self.model.gain(s.kind, s.h[i] * np.abs(om), om)
                    z = s.c_si[i] * om * om * np.where(om < 0.0, np.conj(g), g) * np.exp(1j * phi[i])
                v += z * np.exp(1j * s.h[i] * psi)
            vec = self._vectors(s.kind, v, 1.0, r1, r2)
            if s.kind == "radial_torque":
                out[:, 3:] += vec
            else:
                out[:, :3] += vec
                out[:, 3:] += np.cross(arm[None, :], vec)
        return out

    def assumptions(self) -> tuple[str, ...]:
        """What the wheel's disturbance rests on.

        Returns
        -------
        tuple of str
            the statements: the model, its modes, its notes and the coefficients' sources.
        """
        m = self.model
        out = [f"{self.name}: empirical harmonic model (Masterson, Miller and Grogan 2002), wheel model {m.name!r}, "
               f"{self.speed.describe()}, {self.phase_origin}",
               f"{self.name}: radial disturbances rotate with the flywheel; housing blocked (the hub's motion does "
               "not feed back on the wheel)"]
        if m.rocking is not None:
            out.append(f"{self.name}: rocking mode {m.rocking.f0_hz:g} Hz at rest, zeta {m.rocking.zeta:g}, "
                       "gyroscopic splitting; radial torque lines whirl forward")
        if not self.stationary:
            out.append(f"{self.name}: amplitudes and the modes' transmissibility quasi-static over the speed ramp")
        out += [f"{self.name}: {a}" for a in m.assumptions]
        out += [f"{self.name}: {s.kind} coefficients: {s.source}" for s in m.series]
        return tuple(out)


def _build_wheel(name: str, cfg: WheelConfig, sources: SourcesConfig, index: int) -> Wheel:
    """A wheel of ``[sources.wheels]``: its model from ``[sources.wheel_models]``, phases from ``(seed, index)``."""
    return Wheel.build(name, cfg, WheelModel.from_config(cfg.model, sources.wheel_models[cfg.model]),
                       seed=sources.seed, index=index)


register(SourceKind("wheel", "wheels", WheelConfig, _build_wheel))
