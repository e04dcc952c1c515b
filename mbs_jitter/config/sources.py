"""The ``[sources]`` table of a scenario: disturbance sources beside the SADM.

One sub-table per kind of source, registered in :data:`SOURCE_TABLES` (sub-table -> kind -> table
class; :func:`register_source_table`), every value in SI with its unit in the key name (speeds
in rpm and angles in degrees at this edge only). The built-in kinds' tables are registered here,
since a scenario is read before the source models are imported; a kind registered later
(:func:`mbs_jitter.sources.registry.register`) joins them before its scenario is read:

- ``[sources.wheel_models.<name>]``: a reaction wheel's empirical harmonic model (Masterson,
  Miller and Grogan, J. Sound Vib. 249(3), 2002): the radial force, radial torque and axial
  force as series of harmonic numbers ``h_i`` and coefficients ``C_i`` (amplitude ``C_i Omega^2``
  at ``h_i Omega``), the static and dynamic imbalances being the ``h = 1`` terms; the flywheel's
  polar inertia (its angular momentum); optional structural modes of the wheel on its bearings
  (rocking, with gyroscopic splitting over speed; radial and axial translation). A series is
  typed in (``harmonics``, ``coefficients``) or read from a CSV file (``file``, relative to
  the scenario file; columns ``h``, ``c`` and optionally ``phase_deg``), with its ``unit``:
  ``"kg m"`` or ``"N/rpm^2"`` for forces, ``"kg m^2"`` or ``"N m/rpm^2"`` for torques.
- ``[sources.wheels.<name>]``: one wheel: its model, position and spin axis in the hub frame,
  and its speed profile (``constant``, ``ramp`` or ``zero_crossing``).
- ``[sources.harmonic.<name>]`` (e.g. a cryocooler: drive frequency and harmonics) and
  ``[sources.broadband.<name>]`` (a one-sided PSD): a force or a torque at a point of the hub,
  along a fixed direction.

The CSV files are read by :func:`read_source_files` before the scenario is validated, with
every value bounded and every error naming the CSV file and its line.
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, model_serializer, model_validator

from mbs_jitter.config._table import ASSUMPTION, Table
from mbs_jitter.config._table import field as _f
from mbs_jitter.config.limits import (MAX_ANGLE_DEG, MAX_CSV_BYTES, MAX_HARMONICS, MAX_PSD_POINTS,
                                      MAX_SOURCE_FREQUENCY_HZ, NAME_CHARACTERS, NAME_PATTERN, RPM_TO_RAD_S)
from mbs_jitter.errors import ScenarioError

__all__ = ["HarmonicSeries", "RockingMode", "TranslationMode", "WheelModelConfig", "SpeedProfileConfig",
           "WheelConfig", "HarmonicSourceConfig", "BroadbandSourceConfig", "SourcesConfig", "read_source_files",
           "SourceTable", "SOURCE_TABLES", "register_source_table", "unregister_source_table",
           "MAX_HARMONIC", "MAX_SPEED_RPM", "MAX_FORCE_COEFF_KG_M", "MAX_TORQUE_COEFF_KG_M2",
           "SERIES_KINDS"]

#: highest harmonic number of a wheel series
MAX_HARMONIC = 100.0
#: highest wheel speed, rpm (flywheels of spacecraft turn below 10 000 rpm)
MAX_SPEED_RPM = 20000.0
#: largest force coefficient (a static imbalance of 1000 g cm), kg m
MAX_FORCE_COEFF_KG_M = 1.0e-2
#: largest torque coefficient (a dynamic imbalance of 1e5 g cm^2), kg m^2
MAX_TORQUE_COEFF_KG_M2 = 1.0e-2
#: largest force or torque amplitude of a harmonic source, N or N m
MAX_AMPLITUDE = 1.0e3
#: largest one-sided PSD of a broadband source, N^2/Hz or (N m)^2/Hz
MAX_PSD = 1.0e6
#: largest distance of a source from the hub origin, m
MAX_POSITION_M = 100.0

#: the series of a wheel model and the units each accepts (unit -> factor to SI kg m or kg m^2)
SERIES_KINDS = ("radial_force", "radial_torque", "axial_force")
_UNITS = {
    "radial_force": {"kg m": 1.0, "N/rpm^2": 1.0 / RPM_TO_RAD_S ** 2},
    "axial_force": {"kg m": 1.0, "N/rpm^2": 1.0 / RPM_TO_RAD_S ** 2},
    "radial_torque": {"kg m^2": 1.0, "N m/rpm^2": 1.0 / RPM_TO_RAD_S ** 2},
}
_MAX_COEFF = {"radial_force": MAX_FORCE_COEFF_KG_M, "axial_force": MAX_FORCE_COEFF_KG_M,
              "radial_torque": MAX_TORQUE_COEFF_KG_M2}

Position = Annotated[float, Field(ge=-MAX_POSITION_M, le=MAX_POSITION_M, allow_inf_nan=False)]
Phase = Annotated[float, Field(ge=-MAX_ANGLE_DEG, le=MAX_ANGLE_DEG, allow_inf_nan=False)]
Vec3 = Annotated[tuple[Position, Position, Position], Field()]


def _unit_vector(v: tuple[float, float, float], what: str) -> tuple[float, float, float]:
    n = float(np.linalg.norm(v))
    if not n > 0.0:
        raise ValueError(f"{what} must be a non-zero vector (got {list(v)})")
    return tuple(float(x) / n for x in v)


class HarmonicSeries(Table):
    """One series of a wheel model: amplitude ``C_i Omega^2`` at ``h_i Omega`` (Omega in rad/s).

    ``coefficients`` are in ``unit``; :meth:`coefficients_si` gives them in kg m (forces) or
    kg m^2 (torques), i.e. N / (rad/s)^2 and N m / (rad/s)^2. ``phases_deg`` are the phases
    ``phi_i``; without them each wheel draws its own uniformly (seeded, stated in the results).
    """

    harmonics: tuple[Annotated[float, Field(gt=0.0, le=MAX_HARMONIC, allow_inf_nan=False)], ...] = _f(
        ..., ASSUMPTION, "-", "harmonic numbers h_i (multiples of the wheel speed)", min_length=1,
        max_length=MAX_HARMONICS)
    coefficients: tuple[Annotated[float, Field(ge=0.0, allow_inf_nan=False)], ...] = _f(
        ..., ASSUMPTION, "unit", "coefficients C_i, in `unit`", min_length=1, max_length=MAX_HARMONICS)
    unit: Literal["kg m", "N/rpm^2", "kg m^2", "N m/rpm^2"] = _f(..., ASSUMPTION, "-", "unit of the coefficients")
    phases_deg: tuple[Phase, ...] | None = _f(
        None, ASSUMPTION, "deg", "phases phi_i (default: drawn per wheel)", max_length=MAX_HARMONICS)
    source: str = _f("typed in", ASSUMPTION, "-", "where the values come from (file and line, or typed in)")

    @model_validator(mode="after")
    def _sizes(self):
        n = len(self.harmonics)
        if len(self.coefficients) != n:
            raise ValueError(f"coefficients has {len(self.coefficients)} values for {n} harmonics")
        if self.phases_deg is not None and len(self.phases_deg) != n:
            raise ValueError(f"phases_deg has {len(self.phases_deg)} values for {n} harmonics")
        return self

    def coefficients_si(self) -> np.ndarray:
        """``C_i`` in kg m (forces) or kg m^2 (torques): amplitude ``C_i Omega^2`` with Omega in rad/s.

        Returns
        -------
        ndarray
            the coefficients converted from ``unit``.
        """
        factor = {"kg m": 1.0, "kg m^2": 1.0}.get(self.unit, 1.0 / RPM_TO_RAD_S ** 2)
        return np.asarray(self.coefficients, float) * factor


class RockingMode(Table):
    """The wheel's rocking mode on its bearings: a rigid rotor tilting against a rotational spring.

    With the transverse inertia ``I_t``, the polar inertia ``I_p`` and the rocking stiffness
    ``k = I_t (2 pi f_0)^2``, the whirl frequencies at the spin ``Omega`` are the roots of
    ``I_t w^2 -+ I_p Omega w - k = 0``: the forward whirl rises with the speed, the backward one falls.
    """

    frequency_hz: float = _f(..., ASSUMPTION, "Hz", "rocking frequency at zero speed f_0", gt=0.0,
                             le=MAX_SOURCE_FREQUENCY_HZ)
    zeta: float = _f(..., ASSUMPTION, "-", "damping ratio of the rocking mode at zero speed", gt=0.0, lt=1.0)
    transverse_inertia_kg_m2: float = _f(..., ASSUMPTION, "kg m^2", "rotor inertia about a diameter I_t",
                                         gt=0.0, le=10.0)


class TranslationMode(Table):
    """A translation mode of the wheel on its bearings (radial or axial): a mass on a spring."""

    frequency_hz: float = _f(..., ASSUMPTION, "Hz", "natural frequency", gt=0.0, le=MAX_SOURCE_FREQUENCY_HZ)
    zeta: float = _f(..., ASSUMPTION, "-", "damping ratio", gt=0.0, lt=1.0)


class WheelModelConfig(Table):
    """A reaction wheel type: its harmonic series, polar inertia and optional internal modes.

    Attributes
    ----------
    description : str
        what the model is, in words (may be empty).
    radial_force, radial_torque, axial_force : HarmonicSeries or None
        the harmonic series (at least one given).
    rocking : RockingMode or None
        the rocking mode, or None.
    radial_translation, axial_translation : TranslationMode or None
        the translation modes, or None.
    """

    description: str = ""
    polar_inertia_kg_m2: float = _f(..., ASSUMPTION, "kg m^2", "flywheel inertia about its spin axis I_p",
                                    gt=0.0, le=10.0)
    radial_force: HarmonicSeries | None = None
    radial_torque: HarmonicSeries | None = None
    axial_force: HarmonicSeries | None = None
    rocking: RockingMode | None = None
    radial_translation: TranslationMode | None = None
    axial_translation: TranslationMode | None = None
    notes: tuple[str, ...] = _f((), ASSUMPTION, "-", "where the values come from, what they assume")

    @model_validator(mode="after")
    def _series(self):
        given = [k for k in SERIES_KINDS if getattr(self, k) is not None]
        if not given:
            raise ValueError(f"a wheel model needs at least one of {', '.join(SERIES_KINDS)}")
        for k in given:
            s: HarmonicSeries = getattr(self, k)
            if s.unit not in _UNITS[k]:
                raise ValueError(f"{k}.unit = {s.unit!r}: a {k.replace('_', ' ')} is in "
                                 f"{' or '.join(repr(u) for u in _UNITS[k])}")
            c = s.coefficients_si()
            if np.any(c > _MAX_COEFF[k]):
                i = int(np.argmax(c))
                raise ValueError(f"{k}.coefficients[{i}] = {s.coefficients[i]:g} {s.unit} is beyond the physical bound "
                                 f"{_MAX_COEFF[k] / _UNITS[k][s.unit]:g} {s.unit}")
        if self.rocking is not None and self.rocking.transverse_inertia_kg_m2 * 2.0 < self.polar_inertia_kg_m2:
            raise ValueError(f"rocking.transverse_inertia_kg_m2 = {self.rocking.transverse_inertia_kg_m2:g} kg m^2 "
                             f"must be at least half the polar inertia {self.polar_inertia_kg_m2:g} kg m^2 "
                             "(perpendicular-axis theorem: I_p <= 2 I_t)")
        return self


class SpeedProfileConfig(Table):
    """A wheel's speed over time: ``constant`` (``rpm``), ``ramp`` or ``zero_crossing``.

    A ramp goes linearly from ``rpm_start`` to ``rpm_end`` between ``start_s`` and ``end_s``
    (constant before and after); a zero crossing is a ramp whose end speeds have opposite signs.
    """

    profile: Literal["constant", "ramp", "zero_crossing"] = _f(..., ASSUMPTION, "-", "kind of profile")
    rpm: float | None = _f(None, ASSUMPTION, "rpm", "constant speed", ge=-MAX_SPEED_RPM, le=MAX_SPEED_RPM)
    rpm_start: float | None = _f(None, ASSUMPTION, "rpm", "speed before the ramp",
                                 ge=-MAX_SPEED_RPM, le=MAX_SPEED_RPM)
    rpm_end: float | None = _f(None, ASSUMPTION, "rpm", "speed after the ramp", ge=-MAX_SPEED_RPM, le=MAX_SPEED_RPM)
    start_s: float | None = _f(None, ASSUMPTION, "s", "start of the ramp", ge=0.0, le=1.0e6)
    end_s: float | None = _f(None, ASSUMPTION, "s", "end of the ramp", ge=0.0, le=1.0e6)

    @model_validator(mode="after")
    def _fields(self):
        ramp = ("rpm_start", "rpm_end", "start_s", "end_s")
        if self.profile == "constant":
            if self.rpm is None:
                raise ValueError("a constant profile needs rpm")
            extra = [k for k in ramp if getattr(self, k) is not None]
            if extra:
                raise ValueError(f"a constant profile takes rpm only (got {', '.join(extra)})")
            return self
        missing = [k for k in ramp if getattr(self, k) is None]
        if missing:
            raise ValueError(f"a {self.profile} profile needs {', '.join(missing)}")
        if self.rpm is not None:
            raise ValueError(f"a {self.profile} profile takes rpm_start and rpm_end, not rpm")
        if not self.end_s > self.start_s:
            raise ValueError(f"end_s = {self.end_s} s must be after start_s = {self.start_s} s")
        if self.profile == "zero_crossing" and not self.rpm_start * self.rpm_end < 0.0:
            raise ValueError(f"a zero_crossing profile goes through zero: rpm_start = {self.rpm_start} and "
                             f"rpm_end = {self.rpm_end} must have opposite signs")
        return self


class WheelConfig(Table):
    """One reaction wheel of the spacecraft: model, place, spin axis (hub frame) and speed profile.

    Attributes
    ----------
    speed : SpeedProfileConfig
        the speed profile.
    """

    model: str = _f(..., ASSUMPTION, "-", "name of a [sources.wheel_models] table")
    position_m: Vec3 = _f(..., ASSUMPTION, "m", "wheel centre in the hub frame Rb (from the origin B)")
    axis: Vec3 = _f(..., ASSUMPTION, "-", "spin axis in the hub frame (normalised)")
    speed: SpeedProfileConfig

    @model_validator(mode="after")
    def _axis(self):
        _unit_vector(self.axis, "axis")
        return self

    def unit_axis(self) -> np.ndarray:
        """The spin axis, normalised.

        Returns
        -------
        ndarray, shape (3,)
            the unit spin axis, hub frame.
        """
        return np.asarray(_unit_vector(self.axis, "axis"))


class _PointSource(Table):
    kind: Literal["force", "torque"] = _f(..., ASSUMPTION, "-", "a force (N) at position_m or a torque (N m)")
    position_m: Vec3 = _f((0.0, 0.0, 0.0), ASSUMPTION, "m",
                          "point of application in the hub frame (used by a force)")
    direction: Vec3 = _f(..., ASSUMPTION, "-", "direction of the force or torque in the hub frame (normalised)")
    description: str = ""

    @model_validator(mode="after")
    def _direction(self):
        _unit_vector(self.direction, "direction")
        return self

    def unit_direction(self) -> np.ndarray:
        """The direction, normalised."""
        return np.asarray(_unit_vector(self.direction, "direction"))


class HarmonicSourceConfig(_PointSource):
    """A harmonic source (a cryocooler's compressor: drive frequency and harmonics).

    ``amplitudes`` [N or N m] of the sinusoids at ``harmonics`` times ``fundamental_hz``.

    Attributes
    ----------
    description : str
        what the source is, in words (may be empty).
    """

    fundamental_hz: float = _f(..., ASSUMPTION, "Hz", "drive frequency", gt=0.0, le=MAX_SOURCE_FREQUENCY_HZ)
    harmonics: tuple[Annotated[float, Field(gt=0.0, le=MAX_HARMONIC, allow_inf_nan=False)], ...] = _f(
        ..., ASSUMPTION, "-", "harmonic numbers of the drive frequency", min_length=1, max_length=MAX_HARMONICS)
    amplitudes: tuple[Annotated[float, Field(ge=0.0, le=MAX_AMPLITUDE, allow_inf_nan=False)], ...] = _f(
        ..., ASSUMPTION, "N or N m", "amplitude of each harmonic", min_length=1, max_length=MAX_HARMONICS)
    phases_deg: tuple[Phase, ...] | None = _f(
        None, ASSUMPTION, "deg", "phase of each harmonic (default: 0)", max_length=MAX_HARMONICS)

    @model_validator(mode="after")
    def _sizes(self):
        n = len(self.harmonics)
        if len(self.amplitudes) != n:
            raise ValueError(f"amplitudes has {len(self.amplitudes)} values for {n} harmonics")
        if self.phases_deg is not None and len(self.phases_deg) != n:
            raise ValueError(f"phases_deg has {len(self.phases_deg)} values for {n} harmonics")
        if len(set(self.harmonics)) != n:
            raise ValueError("harmonics must be distinct")
        if max(self.harmonics) * self.fundamental_hz > MAX_SOURCE_FREQUENCY_HZ:
            raise ValueError(f"the highest harmonic {max(self.harmonics) * self.fundamental_hz:g} Hz is beyond "
                             f"{MAX_SOURCE_FREQUENCY_HZ:g} Hz")
        return self


class BroadbandSourceConfig(_PointSource):
    """A broadband source: a one-sided PSD ``psd`` [N^2/Hz or (N m)^2/Hz] at ``freq_hz`` (log-log in between).

    Attributes
    ----------
    description : str
        what the source is, in words (may be empty).
    """

    freq_hz: tuple[Annotated[float, Field(gt=0.0, le=MAX_SOURCE_FREQUENCY_HZ, allow_inf_nan=False)], ...] = _f(
        ..., ASSUMPTION, "Hz", "frequencies of the PSD table (increasing)", min_length=2, max_length=MAX_PSD_POINTS)
    psd: tuple[Annotated[float, Field(ge=0.0, le=MAX_PSD, allow_inf_nan=False)], ...] = _f(
        ..., ASSUMPTION, "N^2/Hz or (N m)^2/Hz", "one-sided PSD at each frequency", min_length=2,
        max_length=MAX_PSD_POINTS)

    @model_validator(mode="after")
    def _table(self):
        if len(self.psd) != len(self.freq_hz):
            raise ValueError(f"psd has {len(self.psd)} values for {len(self.freq_hz)} frequencies")
        if np.any(np.diff(self.freq_hz) <= 0.0):
            raise ValueError("freq_hz must be strictly increasing")
        return self


@dataclass(frozen=True)
class SourceTable:
    """One kind's sub-table of ``[sources]``: ``[sources.<table>.<name>]`` validated by ``config``.

    Attributes
    ----------
    table : str
        The sub-table's key in the file (``"wheels"``, ``"harmonic"``, ``"broadband"``, ...).
    kind : str
        The kind of the sources it declares (``"wheel"``, ``"harmonic"``, ...), the key of the
        model's registry (:data:`mbs_jitter.sources.registry.KINDS`).
    config : type
        The table of one source (a :class:`~mbs_jitter.config._table.Table`).
    """

    table: str
    kind: str
    config: type


#: the kinds' sub-tables of ``[sources]``, in the order their sources are listed (table -> its entry)
SOURCE_TABLES: dict[str, SourceTable] = {}
#: keys of ``[sources]`` that are not a kind's sub-table
_OWN_KEYS = ("seed", "wheel_models")


def register_source_table(entry: SourceTable, *, replace: bool = False) -> SourceTable:
    """Add a kind's sub-table to ``[sources]`` (:data:`SOURCE_TABLES`).

    Parameters
    ----------
    entry : SourceTable
        the sub-table, its kind and its table class.
    replace : bool, optional
        replace an entry of the same table (else a second, different registration is refused).

    Returns
    -------
    SourceTable
        ``entry``.

    Raises
    ------
    ValueError
        A table or kind already registered (without ``replace``), a table name that is not a
        safe name, or one of the keys ``seed``, ``wheel_models``, ``kind_tables``.
    """
    if entry.table in _OWN_KEYS + ("kind_tables",) or not re.fullmatch(NAME_PATTERN, entry.table):
        raise ValueError(f"source table {entry.table!r}: not a free key of [sources] (a safe name other than "
                         f"{', '.join(_OWN_KEYS + ('kind_tables',))})")
    if SOURCE_TABLES.get(entry.table) == entry:
        return entry  # the same entry again (the model's registry confirms a built-in table)
    if not replace:
        if entry.table in SOURCE_TABLES:
            raise ValueError(f"source table {entry.table!r} is already registered (kind {SOURCE_TABLES[entry.table].kind!r})")
        if any(e.kind == entry.kind for e in SOURCE_TABLES.values()):
            raise ValueError(f"source kind {entry.kind!r} is already registered")
    SOURCE_TABLES[entry.table] = entry
    return entry


def unregister_source_table(table: str) -> None:
    """Remove a sub-table from :data:`SOURCE_TABLES` (a kind registered for a while, e.g. by a test).

    Parameters
    ----------
    table : str
        the sub-table's key; an unknown key is ignored.
    """
    SOURCE_TABLES.pop(table, None)


def _and(words: list[str]) -> str:
    return ", ".join(words[:-1]) + " and " + words[-1] if len(words) > 1 else "".join(words)


class SourcesConfig(Table):
    """The ``[sources]`` table: ``seed``, the wheel models and one sub-table per registered kind.

    The kinds' sub-tables (:data:`SOURCE_TABLES`: ``wheels``, ``harmonic``, ``broadband`` and any
    kind registered since) are validated by their own table classes, each error located at
    ``<table>.<name>.<key>`` as a field's is; :attr:`kind_tables` holds them (table -> name ->
    validated table), :meth:`table` reads one.

    Attributes
    ----------
    wheel_models : dict[str, WheelModelConfig]
        ``[sources.wheel_models]``: name -> wheel model.
    kind_tables : dict[str, dict[str, Any]]
        sub-table -> name -> validated table (built from the file's sub-tables, not a key of it).
    """

    seed: int = _f(0, ASSUMPTION, "-", "seed of the phases drawn for the wheel harmonics without phases_deg",
                   ge=0, le=2 ** 32 - 1)
    wheel_models: dict[str, WheelModelConfig] = Field(default_factory=dict)
    kind_tables: dict[str, dict[str, Any]] = Field(default_factory=dict)

    @model_serializer(mode="wrap")
    def _file_form(self, handler):
        # dumped as the file gives it: each kind's sub-table under its own key (model_dump -> model_validate)
        out = handler(self)
        tables = out.pop("kind_tables", {})
        return {**out, **{t: v for t, v in tables.items() if v}}

    @model_validator(mode="before")
    @classmethod
    def _kinds(cls, data: Any) -> Any:
        from pydantic import TypeAdapter, ValidationError

        if not isinstance(data, dict):
            return data
        if "kind_tables" in data:
            # not a key of the file: the validated sub-tables are built here
            raise ValidationError.from_exception_data(cls.__name__, [
                {"type": "extra_forbidden", "loc": ("kind_tables",), "input": data["kind_tables"]}])
        rest = {k: v for k, v in data.items() if k not in SOURCE_TABLES}
        tables: dict[str, dict[str, Any]] = {}
        errors: list = []
        for table, entry in SOURCE_TABLES.items():
            raw = data.get(table, {})
            try:
                tables[table] = dict(TypeAdapter(dict[str, entry.config]).validate_python(raw))
            except ValidationError as exc:
                errors += [{"type": e["type"], "loc": (table, *e["loc"]), "input": e["input"],
                            **({"ctx": e["ctx"]} if "ctx" in e else {})} for e in exc.errors()]
        if errors:
            raise ValidationError.from_exception_data(cls.__name__, errors)
        return {**rest, "kind_tables": tables}

    @model_validator(mode="after")
    def _refs(self):
        for name, w in self.wheels.items():
            if w.model not in self.wheel_models:
                known = ", ".join(sorted(self.wheel_models)) or "none"
                raise ValueError(f"wheels.{name}.model = {w.model!r}: no such [sources.wheel_models] table "
                                 f"(known: {known})")
        names = list(self.names)
        for kind in ("wheel_models", *SOURCE_TABLES):
            for name in (self.wheel_models if kind == "wheel_models" else self.table(kind)):
                if not re.fullmatch(NAME_PATTERN, name):
                    # names become signal, variable and report names (as appendage names do)
                    raise ValueError(f"{kind}.{name!r}: a source name holds only {NAME_CHARACTERS}")
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"source names must be unique across {_and(list(SOURCE_TABLES))}: {', '.join(dup)}")
        if "sadm" in names:
            raise ValueError("'sadm' names the drive mechanisms' source: give another name")
        return self

    def table(self, table: str) -> dict[str, Any]:
        """The validated sources of the sub-table ``table`` (name -> table), empty when the file has none.

        Parameters
        ----------
        table : str
            a key of :data:`SOURCE_TABLES`.

        Returns
        -------
        dict[str, Any]
            name -> validated table.
        """
        return self.kind_tables.get(table, {})

    @property
    def wheels(self) -> dict[str, WheelConfig]:
        """``[sources.wheels]``: name -> :class:`WheelConfig`."""
        return self.table("wheels")

    @property
    def harmonic(self) -> dict[str, HarmonicSourceConfig]:
        """``[sources.harmonic]``: name -> :class:`HarmonicSourceConfig`."""
        return self.table("harmonic")

    @property
    def broadband(self) -> dict[str, BroadbandSourceConfig]:
        """``[sources.broadband]``: name -> :class:`BroadbandSourceConfig`."""
        return self.table("broadband")

    @property
    def names(self) -> tuple[str, ...]:
        """Every declared source, sub-table by sub-table in :data:`SOURCE_TABLES`' order (wheels, harmonic,
        broadband, then the kinds registered since); empty: no source."""
        return tuple(n for table in SOURCE_TABLES for n in self.table(table))


register_source_table(SourceTable("wheels", "wheel", WheelConfig))
register_source_table(SourceTable("harmonic", "harmonic", HarmonicSourceConfig))
register_source_table(SourceTable("broadband", "broadband", BroadbandSourceConfig))


# ----------------------------------------------------------------------------- CSV files


def _read_csv_text(path: Path, what: str, where: str) -> str:
    """The text of a CSV file of the scenario, after :func:`mbs_io.check_input_file` (a FIFO, a
    device or a folder is refused without being opened)."""
    from mbs_io import InputFileError, check_input_file

    try:
        check_input_file(path, what="CSV", max_bytes=MAX_CSV_BYTES)
        return path.read_text(encoding="utf-8")
    except InputFileError as exc:
        raise ScenarioError(f"{where}: cannot read the {what} file {path}: {exc.reason}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{where}: cannot read the {what} file {path}: {exc}") from None


def _read_series_csv(path: Path, kind: str, unit: str, where: str) -> dict[str, Any]:
    """Rows ``h, c[, phase_deg]`` of a CSV file, each value bounded; errors name the file and line."""
    text = _read_csv_text(path, "coefficient", where)
    rows = list(csv.reader(io.StringIO(text)))
    numbered = [(i + 1, [c.strip() for c in r]) for i, r in enumerate(rows)
                if r and any(c.strip() for c in r) and not r[0].strip().startswith("#")]
    if not numbered:
        raise ScenarioError(f"{path}: no rows (expected a header h,c[,phase_deg] and one row per harmonic)")
    if len(numbered) - 1 > MAX_HARMONICS:
        raise ScenarioError(f"{path}: {len(numbered) - 1} harmonics: at most {MAX_HARMONICS} in a series")
    line, header = numbered[0]
    header = [h.lower() for h in header]
    if header not in (["h", "c"], ["h", "c", "phase_deg"]):
        raise ScenarioError(f"{path}:{line}: the header must be 'h,c' or 'h,c,phase_deg' (got {','.join(header)!r})")
    factor = _UNITS[kind].get(unit)
    if factor is None:
        raise ScenarioError(f"{where}: unit = {unit!r}: a {kind.replace('_', ' ')} is in "
                            f"{' or '.join(repr(u) for u in _UNITS[kind])}")
    bound = _MAX_COEFF[kind] / factor
    hs, cs, ps = [], [], []
    for line, row in numbered[1:]:
        if len(row) != len(header):
            raise ScenarioError(f"{path}:{line}: {len(row)} values, the header has {len(header)}")
        try:
            vals = [float(x) for x in row]
        except ValueError:
            raise ScenarioError(f"{path}:{line}: not a number in {','.join(row)!r}") from None
        h, c = vals[0], vals[1]
        if not (math.isfinite(h) and 0.0 < h <= MAX_HARMONIC):
            raise ScenarioError(f"{path}:{line}: h = {row[0]} must be in (0, {MAX_HARMONIC:g}]")
        if not (math.isfinite(c) and 0.0 <= c <= bound):
            raise ScenarioError(f"{path}:{line}: c = {row[1]} {unit} must be in [0, {bound:g}] {unit}")
        hs.append(h)
        cs.append(c)
        if len(vals) == 3:
            if not (math.isfinite(vals[2]) and -MAX_ANGLE_DEG <= vals[2] <= MAX_ANGLE_DEG):
                raise ScenarioError(f"{path}:{line}: phase_deg = {row[2]} must be in [{-MAX_ANGLE_DEG:g}, "
                                    f"{MAX_ANGLE_DEG:g}] deg")
            ps.append(vals[2])
    if not hs:
        raise ScenarioError(f"{path}: no harmonic after the header")
    out: dict[str, Any] = {"harmonics": hs, "coefficients": cs, "unit": unit,
                           "source": f"{path} ({len(hs)} rows)"}
    if ps:
        out["phases_deg"] = ps
    return out


def _read_psd_csv(path: Path, where: str) -> dict[str, Any]:
    text = _read_csv_text(path, "PSD", where)
    rows = [(i + 1, [c.strip() for c in r]) for i, r in enumerate(csv.reader(io.StringIO(text)))
            if r and any(c.strip() for c in r) and not r[0].strip().startswith("#")]
    if not rows or [h.lower() for h in rows[0][1]] != ["freq_hz", "psd"]:
        line = rows[0][0] if rows else 1
        raise ScenarioError(f"{path}:{line}: the header must be 'freq_hz,psd'")
    if len(rows) - 1 > MAX_PSD_POINTS:
        raise ScenarioError(f"{path}: {len(rows) - 1} rows: at most {MAX_PSD_POINTS} in a PSD table")
    f, s = [], []
    for line, row in rows[1:]:
        try:
            a, b = (float(x) for x in row)
        except ValueError:
            raise ScenarioError(f"{path}:{line}: expected two numbers, got {','.join(row)!r}") from None
        if not (math.isfinite(a) and 0.0 < a <= MAX_SOURCE_FREQUENCY_HZ):
            raise ScenarioError(f"{path}:{line}: freq_hz = {row[0]} must be in (0, {MAX_SOURCE_FREQUENCY_HZ:g}] Hz")
        if f and a <= f[-1]:
            raise ScenarioError(f"{path}:{line}: freq_hz = {row[0]} must be above the previous row's {f[-1]:g} Hz")
        if not (math.isfinite(b) and 0.0 <= b <= MAX_PSD):
            raise ScenarioError(f"{path}:{line}: psd = {row[1]} must be in [0, {MAX_PSD:g}]")
        f.append(a)
        s.append(b)
    if len(f) < 2:
        raise ScenarioError(f"{path}: a PSD table needs at least two rows after the header")
    return {"freq_hz": f, "psd": s}


def read_source_files(data: dict, path: str | Path) -> dict:
    """The scenario's raw TOML data with each ``file = "..."`` of ``[sources]`` replaced by the file's values.

    A wheel series ``{file = "rf.csv", unit = "N/rpm^2"}`` becomes ``{harmonics, coefficients,
    unit[, phases_deg], source}``; a broadband source's ``file = "psd.csv"`` (header
    ``freq_hz,psd``) its ``freq_hz`` and ``psd``. Paths are relative to the scenario file.

    Parameters
    ----------
    data : dict
        the parsed TOML of the scenario (not modified).
    path : str or Path
        the scenario file.

    Returns
    -------
    dict
        A copy of ``data`` with the files read (``data`` itself when it has no ``[sources]``).

    Raises
    ------
    ScenarioError
        A file that cannot be read, a bad header or row (naming the CSV file and its line), a
        value out of its physical bound, or ``file`` given beside the values it replaces.
    """
    src = data.get("sources")
    if not isinstance(src, dict):
        return data
    base = Path(path).parent
    where = str(path)
    out = dict(src)
    models = src.get("wheel_models")
    if isinstance(models, dict):
        new_models = {}
        for mname, model in models.items():
            if isinstance(model, dict):
                model = dict(model)
                for kind in SERIES_KINDS:
                    series = model.get(kind)
                    if isinstance(series, dict) and "file" in series:
                        key = f"sources.wheel_models.{mname}.{kind}"
                        extra = sorted(set(series) - {"file", "unit"})
                        if extra:
                            raise ScenarioError(f"{where}: {key}: 'file' replaces {', '.join(extra)}: give one or the other")
                        if "unit" not in series:
                            raise ScenarioError(f"{where}: {key}: missing value for key 'unit' of the file's coefficients")
                        model[kind] = _read_series_csv(base / str(series["file"]), kind, str(series["unit"]),
                                                       f"{where}: {key}")
            new_models[mname] = model
        out["wheel_models"] = new_models
    bb = src.get("broadband")
    if isinstance(bb, dict):
        new_bb = {}
        for name, s in bb.items():
            if isinstance(s, dict) and "file" in s:
                key = f"sources.broadband.{name}"
                extra = sorted({"freq_hz", "psd"} & set(s))
                if extra:
                    raise ScenarioError(f"{where}: {key}: 'file' replaces {', '.join(extra)}: give one or the other")
                s = {k: v for k, v in s.items() if k != "file"} | _read_psd_csv(base / str(s["file"]), f"{where}: {key}")
            new_bb[name] = s
        out["broadband"] = new_bb
    return {**data, "sources": out}
