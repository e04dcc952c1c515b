"""Validated parameter set of the SADM: the scenario's ``[sadm]`` table.

One strict pydantic model, :class:`SadmConfig`, frozen (immutable), with every
field bounded to its physical range, extra keys refused and no type coercion
(a string or a float where an integer is expected is an error). Its defaults are the
project's reference case (``reference-case.md``, SADM table); each field says
whether its value comes from the paper (Sanfedino et al. 2017, Table 1) or is an
assumption of this project (``json_schema_extra={"source": ...}``), and
:meth:`SadmConfig.assumptions` lists the assumed values a result depends on.
Every value can be overridden from the scenario file (read whole by
:func:`mbs_jitter.scenario.load_scenario`) or with :meth:`SadmConfig.with_updates`
(re-validated).

Units: SI, with the unit in the field name; degrees only at this edge
(``alpha_full_deg``, ``omega_sa_deg_s``), converted to radians by the properties.
"""

from __future__ import annotations

import math
from typing import Any

from pydantic import ConfigDict, ValidationError, field_validator, model_validator

from mbs_jitter.config._table import ASSUMPTION, DERIVED, PAPER, Table, validation_messages
from mbs_jitter.config._table import field as _f
from mbs_jitter.config.limits import (FIDELITIES, MAX_MU, MAX_N_RED, MAX_N_WINGS, MAX_SADM_DURATION_S,
                                      MAX_SCHEDULE_ENTRIES, MIN_CARRIER_OVER_LOOP, MIN_MU, MIN_N_RED,
                                      MULTIRATE_FIDELITY, Fidelity)
from mbs_jitter.errors import InputError

__all__ = ["SadmConfig", "SadmConfigError", "make_config", "FIDELITIES"]

__all__ += ["PAPER", "ASSUMPTION", "DERIVED"]

#: largest commanded output speed, either sign [deg/s] (the field and each speed of the schedule): a turn
#: a second, 86 000 times the paper's 0.0042 deg/s sun tracking
MAX_SHAFT_SPEED_DEG_S = 360.0


class SadmConfigError(InputError):
    """Invalid SADM parameters (names the parameter, its value and its allowed range)."""


class SadmConfig(Table):
    """Parameters of one SADM (motor, driver, gearbox, rigid load) and of its simulation.

    All fields are keyword-only, validated, and immutable. Values marked
    ``paper`` come from Sanfedino et al. (2017) Table 1; ``assumption`` values
    are this project's (``reference-case.md``). The model is shared by both
    wings: one driver (one reference generator) feeds the two motors.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, strict=True)

    # --- motor, Eq. (7)-(10)
    alpha_full_deg: float = _f(1.0, PAPER, "deg", "full-step angle; pole pairs p = 360 / (4 alpha_full)", gt=0.0, le=90.0)
    psi_m_Wb: float = _f(2.78e-3, ASSUMPTION, "Wb", "magnet flux linkage Psi_m", gt=0.0, le=1.0)
    r_ohm: float = _f(20.0, PAPER, "Ohm", "phase resistance R", gt=0.0, le=1e4)
    l_H: float = _f(5e-2, PAPER, "H", "phase inductance L", gt=0.0, le=10.0)
    j_rotor_kg_m2: float = _f(5.0e-5, ASSUMPTION, "kg m^2", "rotor inertia J", gt=0.0, le=10.0)
    b_st_N_m: float = _f(2.0e-3, ASSUMPTION, "N m", "motor static (Coulomb) friction B_st", ge=0.0, le=100.0)
    b_dyn_N_m_s_per_rad: float = _f(1.0e-4, ASSUMPTION, "N m s/rad", "motor viscous friction B_dyn", ge=0.0, le=100.0)
    friction_eps_rad_s: float = _f(
        1.0e-4, ASSUMPTION, "rad/s", "motor Coulomb regularisation speed: B_st w / sqrt(w^2 + eps^2)", gt=0.0, le=1.0
    )
    k_detent_N_m: float = _f(2.0e-2, ASSUMPTION, "N m", "detent torque amplitude K_D", ge=0.0, le=100.0)
    # --- driver, Fig. 5
    i_peak_A: float = _f(2.5, PAPER, "A", "phase peak current Ipeak", gt=0.0, le=100.0)
    v_bus_V: float = _f(100.0, ASSUMPTION, "V", "bus voltage of the H-bridges", gt=0.0, le=1e4)
    kp_V_per_A: float = _f(157.0, ASSUMPTION, "V/A", "current PI proportional gain", ge=0.0, le=1e6)
    ki_V_per_A_s: float = _f(6.28e4, ASSUMPTION, "V/(A s)", "current PI integral gain", ge=0.0, le=1e9)
    hysteresis_A: float = _f(0.02, ASSUMPTION, "A", "half width of the comparator hysteresis band (current)", ge=0.0, le=10.0)
    f_pwm_hz: float = _f(1.0e4, ASSUMPTION, "Hz", "PWM carrier frequency", gt=0.0, le=1e7)
    f_aa_hz: float = _f(5.0e3, ASSUMPTION, "Hz", "anti-aliasing filter cut-off (first order)", gt=0.0, le=1e7)
    # --- gearbox, Eq. (12)-(13)
    n_red: float = _f(180.0, PAPER, "-", "gearbox reduction N_red (the paper also uses 160)", ge=MIN_N_RED,
                      le=MAX_N_RED)
    k_gear_N_m_per_rad: float = _f(1.0e4, ASSUMPTION, "N m/rad", "gearbox stiffness, output side", gt=0.0, le=1e9)
    j_gear_kg_m2: float = _f(0.05, ASSUMPTION, "kg m^2", "gearbox output inertia without the array", ge=0.0, le=1e3)
    b_st_gear_N_m: float = _f(0.2, ASSUMPTION, "N m", "gearbox Coulomb friction", ge=0.0, le=1e3)
    b_dyn_gear_N_m_s_per_rad: float = _f(2.0, ASSUMPTION, "N m s/rad", "gearbox viscous friction", ge=0.0, le=1e4)
    gear_friction_eps_rad_s: float = _f(
        1.0e-6, ASSUMPTION, "rad/s", "gearbox Coulomb regularisation speed (1.4 % of the nominal output speed)", gt=0.0, le=1.0
    )
    # --- load and command
    j_sa_kg_m2: float = _f(13.5, PAPER, "kg m^2", "array inertia on the shaft axis J_SA (rigid load)", gt=0.0, le=1e6)
    omega_sa_deg_s: float = _f(0.0042, PAPER, "deg/s", "commanded output shaft speed w_SA",
                               ge=-MAX_SHAFT_SPEED_DEG_S, le=MAX_SHAFT_SPEED_DEG_S)
    speed_schedule: tuple[tuple[float, float], ...] = _f(
        (),
        ASSUMPTION,
        "s, deg/s",
        "optional speed changes: ((t_s, omega_sa_deg_s), ...), strictly increasing t_s > 0; "
        "omega_sa_deg_s holds from t = 0 to the first change",
        max_length=MAX_SCHEDULE_ENTRIES,
    )
    # --- simulation
    mu: int = _f(4, PAPER, "-", "micro-steps per full step (1 = full step; the paper retains 4)", ge=MIN_MU,
                 le=MAX_MU)
    fidelity: Fidelity = _f("switched", ASSUMPTION, "-", "driver fidelity level")
    dt_s: float = _f(1.0e-5, PAPER, "s", "fixed simulation step h", gt=0.0, le=1e-3)
    n_wings: int = _f(2, ASSUMPTION, "-", "motors fed by the one driver (wings North and South)", ge=1,
                      le=MAX_N_WINGS)
    duration_s: float = _f(100.0, ASSUMPTION, "s", "simulated duration", gt=0.0, le=MAX_SADM_DURATION_S)
    output_rate_hz: float = _f(1.0e3, ASSUMPTION, "Hz", "output rate (means over each output interval)", gt=0.0, le=1e6)
    current_bound_A: float = _f(10.0, ASSUMPTION, "A", "divergence bound on the phase currents", gt=0.0, le=1e4)
    speed_bound_rad_s: float = _f(100.0, ASSUMPTION, "rad/s", "divergence bound on the rotor speed", gt=0.0, le=1e6)

    @field_validator("speed_schedule", mode="before")
    @classmethod
    def _schedule_as_tuples(cls, v: Any) -> Any:
        # a TOML file gives arrays (lists): the frozen table holds tuples
        if isinstance(v, list):
            return tuple(tuple(x) if isinstance(x, list) else x for x in v)
        return v

    @model_validator(mode="after")
    def _consistent(self) -> "SadmConfig":
        p = 360.0 / (4.0 * self.alpha_full_deg)
        if abs(p - round(p)) > 1e-9 * p:
            raise ValueError(
                f"alpha_full_deg = {self.alpha_full_deg} gives p = 360/(4 alpha_full) = {p:.6g} pole pairs: must be an integer"
            )
        half = 1.0 / (2.0 * self.f_pwm_hz * self.dt_s)
        if half < 1.0 - 1e-9 or abs(half - round(half)) > 1e-6:
            raise ValueError(
                f"f_pwm_hz = {self.f_pwm_hz} with dt_s = {self.dt_s}: the carrier half period 1/(2 f_pwm dt) = {half:.6g} "
                "must be an integer number (>= 1) of fine steps"
            )
        if self.f_aa_hz > 0.5 / self.dt_s:
            raise ValueError(f"f_aa_hz = {self.f_aa_hz} must not exceed the Nyquist frequency 1/(2 dt_s) = {0.5 / self.dt_s:g} Hz")
        nper = 1.0 / (self.output_rate_hz * self.dt_s)
        if nper < 1.0 - 1e-9 or abs(nper - round(nper)) > 1e-6:
            raise ValueError(
                f"output_rate_hz = {self.output_rate_hz} with dt_s = {self.dt_s}: 1/(output_rate dt) = {nper:.6g} "
                "must be an integer number (>= 1) of fine steps"
            )
        if self.duration_s * self.output_rate_hz < 1.0:
            raise ValueError(f"duration_s = {self.duration_s} is shorter than one output interval 1/output_rate_hz")
        # symplectic Euler on the stiffest mechanical mode: keep omega h well inside the stability limit 2
        wmax = self.stiffest_mode_rad_s
        if wmax * self.dt_s > 0.5:
            raise ValueError(
                f"dt_s = {self.dt_s} too large for the stiffest mechanical mode {wmax:.4g} rad/s: need omega dt <= 0.5"
            )
        f_loop = self.kp_V_per_A / (2.0 * math.pi * self.l_H)
        if self.fidelity == MULTIRATE_FIDELITY and self.f_pwm_hz < MIN_CARRIER_OVER_LOOP * f_loop:
            raise ValueError(
                f"fidelity = {MULTIRATE_FIDELITY!r} needs f_pwm_hz >= {MIN_CARRIER_OVER_LOOP:g} kp_V_per_A / (2 pi l_H) = "
                f"{MIN_CARRIER_OVER_LOOP * f_loop:.6g} Hz (a carrier fast against the current loop, so that the averaged "
                f"bridge stands for the switched one); got f_pwm_hz = {self.f_pwm_hz}, kp_V_per_A = {self.kp_V_per_A}, "
                f"l_H = {self.l_H}: use fidelity = 'switched'")
        last = 0.0
        for k, entry in enumerate(self.speed_schedule):
            if len(entry) != 2:
                raise ValueError(f"speed_schedule[{k}] = {entry!r}: expected (t_s, omega_sa_deg_s)")
            t, w = entry
            if not (t > last and math.isfinite(t)):
                raise ValueError(f"speed_schedule[{k}] time {t} s must be finite and > {last} s (strictly increasing, > 0)")
            if not (-MAX_SHAFT_SPEED_DEG_S <= w <= MAX_SHAFT_SPEED_DEG_S):
                raise ValueError(f"speed_schedule[{k}] speed {w} deg/s outside [{-MAX_SHAFT_SPEED_DEG_S:g}, "
                                 f"{MAX_SHAFT_SPEED_DEG_S:g}]")
            last = t
        return self

    # --- derived quantities
    @property
    def pole_pairs(self) -> int:
        """Pole pairs p = 360 deg / (4 alpha_full) [-] (derived)."""
        return int(round(360.0 / (4.0 * self.alpha_full_deg)))

    @property
    def alpha_full_rad(self) -> float:
        """Full-step angle [rad]."""
        return math.radians(self.alpha_full_deg)

    @property
    def torque_constant_N_m_per_A(self) -> float:
        """Torque constant p Psi_m [N m/A]."""
        return self.pole_pairs * self.psi_m_Wb

    @property
    def j_load_kg_m2(self) -> float:
        """Rigid output inertia J_Gear + J_SA [kg m^2]."""
        return self.j_gear_kg_m2 + self.j_sa_kg_m2

    @property
    def omega_sa_rad_s(self) -> float:
        """Commanded output speed [rad/s] (until the first schedule change)."""
        return math.radians(self.omega_sa_deg_s)

    @property
    def fundamental_hz(self) -> float:
        """Motor fundamental (micro-step) frequency f_mu = mu |w_SA| N_red / alpha_full [Hz] (paper, section 2)."""
        return self.mu * abs(self.omega_sa_deg_s) * self.n_red / self.alpha_full_deg

    @property
    def full_step_hz(self) -> float:
        """Full-step frequency |w_SA| N_red / alpha_full [Hz]."""
        return abs(self.omega_sa_deg_s) * self.n_red / self.alpha_full_deg

    @property
    def drive_train_mode_hz(self) -> float:
        """Drive-train torsional mode on a rigid array, sqrt(K_Gear / (J_SA + J_Gear)) / 2 pi [Hz] (motor held)."""
        return math.sqrt(self.k_gear_N_m_per_rad / self.j_load_kg_m2) / (2.0 * math.pi)

    @property
    def stiffest_mode_rad_s(self) -> float:
        """Rotor mode on its magnetic, detent and gear stiffness [rad/s] (bounds the fine step)."""
        p = self.pole_pairs
        k = p * self.torque_constant_N_m_per_A * self.i_peak_A + 4 * p * self.k_detent_N_m + self.k_gear_N_m_per_rad / self.n_red**2
        return math.sqrt(k / self.j_rotor_kg_m2)

    @property
    def n_steps(self) -> int:
        """Fine steps of ``duration_s``, rounded down to whole output intervals."""
        nper = self.steps_per_output
        return (int(math.floor(self.duration_s / self.dt_s + 1e-9)) // nper) * nper

    @property
    def steps_per_output(self) -> int:
        """Fine steps per output interval [-]."""
        return int(round(1.0 / (self.output_rate_hz * self.dt_s)))

    @property
    def carrier_half_steps(self) -> int:
        """Fine steps per half period of the PWM carrier [-]."""
        return int(round(1.0 / (2.0 * self.f_pwm_hz * self.dt_s)))

    # --- provenance
    def assumptions(self) -> dict[str, Any]:
        """The assumed (non-paper) physical and driver parameters with their values, units in the names.

        Returns
        -------
        dict[str, object]
            field name -> value of the physical and driver fields whose source is an assumption.
        """
        skip = {"fidelity", "n_wings", "duration_s", "output_rate_hz", "current_bound_A", "speed_bound_rad_s", "speed_schedule"}
        return {k: getattr(self, k) for k, s in self.sources().items() if s == ASSUMPTION and k not in skip}

    def with_updates(self, **changes: Any) -> "SadmConfig":
        """A new validated config with ``changes`` applied (raises :class:`SadmConfigError`).

        Parameters
        ----------
        **changes : object
            field name -> new value.

        Returns
        -------
        SadmConfig
            the validated config.

        Raises
        ------
        SadmConfigError
            A change that the table refuses, naming the key and the value.
        """
        return make_config({**self.model_dump(), **changes})


def make_config(values: dict[str, Any], where: str = "parameters") -> SadmConfig:
    """Validate ``values`` into a :class:`SadmConfig`.

    Parameters
    ----------
    values : dict[str, object]
        field name -> value.
    where : str, optional
        where the values come from, for the message (e.g. ``"command line"``).

    Returns
    -------
    SadmConfig
        the validated config.

    Raises
    ------
    SadmConfigError
        One line per error naming ``[sadm]``'s key, what is wrong and the value given.
    """
    try:
        return SadmConfig(**values)
    except ValidationError as exc:
        raise SadmConfigError("; ".join(validation_messages(exc, where=where, prefix=("sadm",)))) from None
    except TypeError as exc:
        raise SadmConfigError(f"{where}: [sadm]: {exc}") from None
