"""Scenario files: TOML, validated with pydantic, turned into the project's objects.

A scenario describes the spacecraft (hub, appendages and their connections) and, in the
sections that later capabilities add, the drive mechanism, attitude control, pointing and
mirror. Every value is checked when the file is read: an unknown key, a missing value or a
value out of range raises :class:`mbs_jitter.errors.ScenarioError` naming the file, the key
and its line. Angles are in degrees in the file and radians inside the code. Values are finite
and within physical bounds (``MAX_*`` below: masses up to 1e6 kg, inertia entries up to 1e9
kg m^2, positions within 1 km; and :mod:`mbs_jitter.config.limits`: modal frequencies up to 1e5 Hz,
angles within +-360 deg); ``true``/``false`` is refused where a number is expected; a file that is
not a regular file (a FIFO, a device), is larger than ``MAX_SCENARIO_BYTES``, is not UTF-8 text or
nests tables and arrays deeper than ``MAX_TOML_DEPTH`` is refused naming it, before any validation;
an appendage's name holds only letters, digits, ``_`` and ``-`` (it names files and signals); a
typed-in appendage has at most ``MAX_MODES`` modes (:mod:`mbs_jitter.config.limits`).

The appendage modal data come from exactly one source per appendage:

- ``modal``: typed in (as the Satellite Dynamics Toolbox allows): mass properties at the
  interface point, cantilever frequencies, damping and participation factors;
- ``structure``: finite elements from geometry and materials (:mod:`structures.reference`,
  ``kind = "wing"`` or ``"antenna"``; meshes and reductions are cached on disk);
- ``nastran``: a Nastran run (:func:`structures.nastran.hybrid_from_source`; paths relative
  to the scenario file);
- ``model_of``: the same modal model as another appendage of the file (e.g. the south wing
  is the north wing mounted the other way round);
- ``rigid``: a rigid body without flexible modes (mass, centre of mass and inertia in Ra),
  e.g. the gimbal and rotor of a control moment gyro.

Embedded angular momentum: ``[hub] angular_momentum_N_m_s = [hx, hy, hz]`` (N m s, Rb: wheels
at their bias speeds; absent: zero, stated in the assumptions), and the joint type ``cmg``: a
revolute joint about the gimbal ``axis`` (Ra) carrying a rotor of momentum
``rotor_momentum_N_m_s`` (N m s) along ``momentum_axis`` (Ra, perpendicular to the gimbal axis)
at the gimbal angle ``gimbal_deg``; both axes are normalised, and each magnitude is at most
``MAX_MOMENTUM_N_M_S``.

Further tables: ``[sadm]`` (the drive mechanism, :class:`mbs_jitter.config.sadm.SadmConfig`),
``[uncertainty]`` (the parameters of the LFT, :class:`mbs_jitter.config.uncertainty.UncertaintyConfig`),
``[aocs]`` (attitude control, :class:`mbs_jitter.config.budget.AocsConfig`) and ``[budget]``
(requirements, metrics and the sweep of the jitter budget, :class:`mbs_jitter.config.budget.BudgetConfig`).
"""

from __future__ import annotations

import re
import tomllib
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import AfterValidator, ConfigDict, Field, ValidationError, model_validator

from mbs_jitter.config import AocsConfig, BudgetConfig, CampaignConfig, SadmConfig, UncertaintyConfig
from mbs_jitter.config.design import DesignConfig
from mbs_jitter.config._table import NoBoolFields, validation_messages
from mbs_jitter.config.limits import (MAX_ANGLE_DEG, MAX_MODE_FREQUENCY_HZ, MAX_MODES, MAX_SCENARIO_BYTES,
                                     MAX_TOML_DEPTH, NAME_CHARACTERS, NAME_PATTERN)
from mbs_jitter.config.sources import SourcesConfig, read_source_files
from mbs_jitter.errors import INPUT_ERRORS, ModelError, ScenarioError
from mbs_jitter.kinematics import axis_angle_matrix
from mbs_jitter.spacecraft import Appendage, RevoluteJoint, RigidConnection, RigidHub, Spacecraft
from structures.hybrid import CantileverHybridModel, HybridModelError, rigid_mass_matrix
from structures.nastran import NastranAppendageSource
from structures.reference import StructureParams

__all__ = ["Scenario", "load_scenario", "reference_scenario_path", "build_spacecraft", "REFERENCE_NAME"]

REFERENCE_NAME = "reference"

#: physical bounds of the file's values (SI): beyond them a value is a typing error, not a spacecraft
MAX_MASS_KG = 1.0e6
MAX_INERTIA_KG_M2 = 1.0e9
MAX_LENGTH_M = 1.0e3
MAX_PARTICIPATION = 1.0e6
#: largest embedded angular momentum (the largest flown CMGs hold about 5e3 N m s)
MAX_MOMENTUM_N_M_S = 1.0e5
#: largest |cos| between a CMG's momentum axis and its gimbal axis (they must be perpendicular)
CMG_PERPENDICULAR_TOL = 1.0e-6

Length = Annotated[float, Field(ge=-MAX_LENGTH_M, le=MAX_LENGTH_M, allow_inf_nan=False)]
InertiaEntry = Annotated[float, Field(ge=-MAX_INERTIA_KG_M2, le=MAX_INERTIA_KG_M2, allow_inf_nan=False)]
Participation = Annotated[float, Field(ge=-MAX_PARTICIPATION, le=MAX_PARTICIPATION, allow_inf_nan=False)]
Vec3 = Annotated[list[Length], Field(min_length=3, max_length=3)]
Mat3 = Annotated[list[Annotated[list[InertiaEntry], Field(min_length=3, max_length=3)]],
                 Field(min_length=3, max_length=3)]
Row6 = Annotated[list[Participation], Field(min_length=6, max_length=6)]


def _nonzero(v: list[float]) -> list[float]:
    if float(np.linalg.norm(v)) == 0.0:
        raise ValueError("axis must be non-zero")
    return v


Axis = Annotated[Vec3, AfterValidator(_nonzero)]
Mass = Annotated[float, Field(gt=0.0, le=MAX_MASS_KG, allow_inf_nan=False)]
Frequency = Annotated[float, Field(gt=0.0, le=MAX_MODE_FREQUENCY_HZ, allow_inf_nan=False)]
MomentumEntry = Annotated[float, Field(ge=-MAX_MOMENTUM_N_M_S, le=MAX_MOMENTUM_N_M_S, allow_inf_nan=False)]
Momentum3 = Annotated[list[MomentumEntry], Field(min_length=3, max_length=3)]


class _Strict(NoBoolFields):
    """A scenario table: unknown keys refused; ``true``/``false`` refused where a number is expected."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=False)


class HubConfig(_Strict):
    """The rigid hub: mass (kg), inertia about its centre of mass in Rb (kg m^2), centre of mass (m).

    Attributes
    ----------
    mass_kg : float
        the hub's mass, kg.
    inertia_kg_m2 : list of list of float
        3 x 3 inertia about its centre of mass, in Rb, kg m^2.
    """

    mass_kg: Mass
    inertia_kg_m2: Mat3
    com_m: Vec3 = Field(default_factory=lambda: [0.0, 0.0, 0.0],
                        description="centre of mass in Rb; default: at the origin B")
    angular_momentum_N_m_s: Momentum3 | None = Field(
        default=None, description="embedded angular momentum of rotors fixed in the hub (wheels at their bias "
                                  "speeds), N m s, in Rb; absent: zero (stated in the assumptions)")


class RotationConfig(_Strict):
    """A rotation by ``angle_deg`` about ``axis`` (Ra coordinates to Rb coordinates).

    Attributes
    ----------
    axis : list of float
        the rotation axis (3 components, any length but zero).
    angle_deg : float
        the angle, deg.
    """

    axis: Axis
    angle_deg: float = Field(ge=-MAX_ANGLE_DEG, le=MAX_ANGLE_DEG, allow_inf_nan=False)

    def matrix(self) -> np.ndarray:
        """The rotation matrix (Ra coordinates to Rb coordinates).

        Returns
        -------
        ndarray, shape (3, 3)
            the matrix.
        """
        a = np.asarray(self.axis, float)
        return axis_angle_matrix(a / np.linalg.norm(a), np.deg2rad(self.angle_deg))


class RigidJointConfig(_Strict):
    """A rigid connection at P.

    Attributes
    ----------
    type : {'rigid'}
        the joint's kind.
    """

    type: Literal["rigid"]


class RevoluteJointConfig(_Strict):
    """Revolute joint about ``axis`` (in Ra, normalised), at the tilt ``tilt_deg``.

    Attributes
    ----------
    type : {'revolute'}
        the joint's kind.
    axis : list of float
        the joint axis in Ra (3 components, normalised).
    tilt_deg : float
        the tilt of the linearisation, deg.
    """

    type: Literal["revolute"]
    axis: Axis
    tilt_deg: float = Field(ge=-MAX_ANGLE_DEG, le=MAX_ANGLE_DEG, allow_inf_nan=False)


class CmgJointConfig(_Strict):
    """A control moment gyro: a revolute joint about the gimbal ``axis`` (Ra) carrying a rotor.

    The rotor's momentum ``rotor_momentum_N_m_s`` (N m s, > 0) lies along ``momentum_axis``
    (Ra at zero gimbal angle, perpendicular to ``axis``) and turns with the gimbal; the
    model is linearised at ``gimbal_deg``.

    Attributes
    ----------
    type : {'cmg'}
        the joint's kind.
    axis : list of float
        the gimbal axis in Ra (3 components).
    rotor_momentum_N_m_s : float
        the rotor's momentum, N m s (> 0).
    momentum_axis : list of float
        its direction in Ra at zero gimbal angle, perpendicular to ``axis``.
    gimbal_deg : float
        the gimbal angle of the linearisation, deg.
    """

    type: Literal["cmg"]
    axis: Axis
    rotor_momentum_N_m_s: float = Field(gt=0.0, le=MAX_MOMENTUM_N_M_S, allow_inf_nan=False)
    momentum_axis: Axis
    gimbal_deg: float = Field(ge=-MAX_ANGLE_DEG, le=MAX_ANGLE_DEG, allow_inf_nan=False)

    @model_validator(mode="after")
    def _perpendicular(self):
        a = np.asarray(self.axis, float)
        m = np.asarray(self.momentum_axis, float)
        c = float(abs(a @ m) / (np.linalg.norm(a) * np.linalg.norm(m)))
        if c > CMG_PERPENDICULAR_TOL:
            raise ValueError(f"momentum_axis {self.momentum_axis} must be perpendicular to the gimbal axis "
                             f"{self.axis} (|cos| = {c:.3g}, at most {CMG_PERPENDICULAR_TOL:g})")
        return self

    def rotor_momentum(self) -> np.ndarray:
        """(3,) the rotor's momentum in Ra at zero gimbal angle, N m s.

        Returns
        -------
        ndarray, shape (3,)
            the momentum, N m s.
        """
        m = np.asarray(self.momentum_axis, float)
        return self.rotor_momentum_N_m_s * m / np.linalg.norm(m)


class RigidBodyConfig(_Strict):
    """A rigid appendage without flexible modes: mass (kg), centre of mass in Ra from P (m), inertia
    about its centre of mass in Ra (kg m^2).

    Attributes
    ----------
    mass_kg : float
        the mass, kg.
    com_m : list of float
        the centre of mass in Ra from P (3 components), m.
    inertia_com_kg_m2 : list of list of float
        3 x 3 inertia about the centre of mass, in Ra, kg m^2.
    """

    mass_kg: Mass
    com_m: Vec3
    inertia_com_kg_m2: Mat3


class ModalConfig(_Strict):
    """Directly entered cantilever modal data at the interface point P, in Ra.

    ``participation`` has one row per mode: the 6 participation factors l_i of Eq. (3)
    (kg^1/2 for the forces, kg^1/2 m for the torques about P).

    Attributes
    ----------
    mass_kg : float
        the appendage's mass, kg.
    com_m : list of float
        its centre of mass in Ra from P (3 components), m.
    inertia_com_kg_m2 : list of list of float
        3 x 3 inertia about the centre of mass, in Ra, kg m^2.
    frequencies_hz : list of float
        the cantilever frequencies, Hz.
    zeta : float or list of float
        the damping ratio of every mode, or one per mode.
    participation : list of list of float
        one row of 6 participation factors per mode.
    """

    mass_kg: Mass
    com_m: Vec3
    inertia_com_kg_m2: Mat3
    frequencies_hz: Annotated[list[Frequency], Field(max_length=MAX_MODES)]
    zeta: Annotated[float, Field(ge=0.0, lt=1.0)] | Annotated[list[Annotated[float, Field(ge=0.0, lt=1.0)]],
                                                               Field(max_length=MAX_MODES)]
    participation: Annotated[list[Row6], Field(max_length=MAX_MODES)]

    @model_validator(mode="after")
    def _sizes(self):
        n = len(self.frequencies_hz)
        if len(self.participation) != n:
            raise ValueError(f"participation has {len(self.participation)} rows for {n} frequencies")
        if isinstance(self.zeta, list) and len(self.zeta) != n:
            raise ValueError(f"zeta has {len(self.zeta)} values for {n} frequencies")
        return self


_SOURCES = ("modal", "structure", "nastran", "model_of", "rigid")
#: an appendage's name (and its joint's): it names files and signals
_NAME = re.compile(NAME_PATTERN)


def _safe_name(name: str) -> str:
    if not _NAME.fullmatch(name):
        raise ValueError(f"the name {name!r} is not a safe file name: an appendage name holds only {NAME_CHARACTERS}")
    return name


#: an appendage (and joint) name
AppendageName = Annotated[str, AfterValidator(_safe_name)]


class AppendageConfig(_Strict):
    """An appendage: where it is, how it is connected, and where its modal data come from.

    Exactly one of ``modal``, ``rigid``, ``structure``, ``nastran`` and ``model_of`` is given.

    Attributes
    ----------
    attachment_m : list of float
        the interface point P in Rb (3 components), m.
    joint : RigidJointConfig or RevoluteJointConfig or CmgJointConfig
        the connection at P, by its ``type``.
    modal : ModalConfig or None
        modal data entered directly.
    rigid : RigidBodyConfig or None
        a rigid body.
    structure : StructureParams or None
        a finite-element structure built by :mod:`structures.reference`.
    nastran : NastranAppendageSource or None
        a Nastran normal-modes run.
    model_of : str or None
        the name of another appendage whose model this one shares.
    """

    attachment_m: Vec3
    rotation: RotationConfig | None = Field(
        default=None, description="mounting rotation at zero tilt; none means Ra parallel to Rb")
    joint: Annotated[RigidJointConfig | RevoluteJointConfig | CmgJointConfig, Field(discriminator="type")]
    modal: ModalConfig | None = None
    rigid: RigidBodyConfig | None = None
    structure: StructureParams | None = None
    nastran: NastranAppendageSource | None = None
    model_of: str | None = None

    @model_validator(mode="after")
    def _one_source(self):
        given = [k for k in _SOURCES if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one modal data source of {', '.join(repr(k) for k in _SOURCES)} "
                             f"(got {given or 'none'})")
        return self


class Scenario(_Strict):
    """A whole scenario file.

    Attributes
    ----------
    name : str
        the scenario's name.
    description : str
        what it models.
    hub : HubConfig
        the rigid hub.
    appendages : dict[str, AppendageConfig]
        appendage name -> appendage.
    assumptions : list[str]
        the statements the scenario rests on.
    source : str
        where the file was read from (set by :func:`load_scenario`).
    """

    name: str
    description: str = ""
    hub: HubConfig
    appendages: dict[AppendageName, AppendageConfig] = Field(default_factory=dict)
    assumptions: list[str] = Field(default_factory=list)
    sadm: SadmConfig | None = Field(default=None, description="the drive mechanism of every revolute joint")
    uncertainty: UncertaintyConfig | None = Field(default=None, description="parameters of the LFT")
    aocs: AocsConfig | None = Field(default=None, description="attitude control (PD of Eq. 14)")
    budget: BudgetConfig | None = Field(default=None, description="requirements and sweep of the jitter budget")
    campaign: CampaignConfig | None = Field(default=None, description="uncertain parameters and plan of a campaign")
    design: DesignConfig | None = Field(default=None, description="design variables and search of the drive's "
                                        "co-design (mbs_jitter.config.design)")
    sources: SourcesConfig | None = Field(default=None, description="disturbance sources beside the SADM: wheels, "
                                          "harmonic and broadband sources (mbs_jitter.config.sources)")
    #: where the file was read from (set by :func:`load_scenario`)
    source: str = Field(default="<memory>", exclude=True)

    @model_validator(mode="after")
    def _refs(self):
        for name, app in self.appendages.items():
            if app.model_of is not None:
                target = self.appendages.get(app.model_of)
                if target is None:
                    raise ValueError(f"appendages.{name}.model_of: no appendage named {app.model_of!r}")
                if target.model_of is not None:
                    raise ValueError(f"appendages.{name}.model_of: {app.model_of!r} itself uses model_of")
        return self

    def tables(self) -> tuple[SadmConfig, AocsConfig, BudgetConfig]:
        """``([sadm], [aocs], [budget])``; a table the file does not give is the reference case's.

        The reference values are the paper's and this project's stated assumptions;
        :meth:`absent_tables` says which were taken, for the results' assumptions.

        Returns
        -------
        tuple[SadmConfig, AocsConfig, BudgetConfig]
            the three tables.
        """
        return (self.sadm if self.sadm is not None else SadmConfig(),
                self.aocs if self.aocs is not None else AocsConfig(),
                self.budget if self.budget is not None else BudgetConfig())

    def absent_tables(self) -> list[str]:
        """Names of the tables among ``sadm``, ``aocs`` and ``budget`` that the file does not give.

        Returns
        -------
        list[str]
            the names, in that order.
        """
        return [n for n in ("sadm", "aocs", "budget") if getattr(self, n) is None]


def reference_scenario_path() -> Path:
    """The built-in reference case's scenario file.

    Returns
    -------
    Path
        its path.
    """
    return Path(str(resources.files("mbs_jitter") / "data" / "reference.toml"))


def load_scenario(path: str | Path | None = None) -> Scenario:
    """Read and validate a scenario file (the built-in reference case when ``path`` is None).

    Parameters
    ----------
    path : str or Path or None, optional
        the scenario file.

    Returns
    -------
    Scenario
        the validated scenario.

    Raises
    ------
    ScenarioError
        A file that cannot be read, is not TOML, or holds a bad value (naming the file, the
        key and its line).
    """
    from mbs_io import InputFileError, check_input_file

    path = reference_scenario_path() if path is None else Path(path)
    try:  # a FIFO, a device or a folder is refused without being opened (a FIFO would wait, a device never end)
        check_input_file(path, what="scenario", max_bytes=MAX_SCENARIO_BYTES)
        raw = path.read_bytes()
    except InputFileError as exc:
        raise ScenarioError(f"{path}: cannot read the scenario file: {exc.reason}") from None
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read the scenario file: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not a text file (byte 0x{raw[exc.start]:02x} at offset {exc.start} is not "
                            "UTF-8): a scenario is a TOML text file") from None
    if "\x00" in text:
        raise ScenarioError(f"{path}:{text[:text.index(chr(0))].count(chr(10)) + 1}: NUL byte: a scenario is a "
                            "TOML text file")
    too_deep = (f"{path}: tables and arrays nested more than {MAX_TOML_DEPTH} levels deep: a scenario nests a few "
                "(e.g. appendages.<name>.modal.participation)")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    except RecursionError:
        raise ScenarioError(too_deep) from None
    if _depth(data) > MAX_TOML_DEPTH:  # before the validation, which recurses as deep as the data
        raise ScenarioError(too_deep)
    data = read_source_files(data, path)  # the [sources] CSV tables; errors name the CSV file and line
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        msgs = validation_messages(exc, where=str(path), text=text)
        raise ScenarioError("invalid scenario:\n  " + "\n  ".join(msgs)) from None
    return scenario.model_copy(update={"source": str(path)})


def _depth(data: object) -> int:
    """The nesting depth of tables and arrays of parsed TOML data (without recursion)."""
    deepest, stack = 0, [(data, 1)]
    while stack:
        node, level = stack.pop()
        if isinstance(node, (dict, list)):
            deepest = max(deepest, level)
            stack.extend((v, level + 1) for v in (node.values() if isinstance(node, dict) else node))
    return deepest


def _modal_model(name: str, cfg: ModalConfig, source: str, assumptions: tuple[str, ...]) -> CantileverHybridModel:
    D = rigid_mass_matrix(cfg.mass_kg, cfg.com_m, cfg.inertia_com_kg_m2)
    n = len(cfg.frequencies_hz)
    L = np.array(cfg.participation, dtype=float).reshape(n, 6).T
    zeta = np.full(n, cfg.zeta) if not isinstance(cfg.zeta, list) else np.array(cfg.zeta)
    return CantileverHybridModel(
        name=name, D_P=D, L_P=L, omega_rad_s=2.0 * np.pi * np.array(cfg.frequencies_hz, dtype=float),
        zeta=zeta, source=source, assumptions=assumptions,
    )


def build_spacecraft(scenario: Scenario, *, tilt_deg: float | dict[str, float] | None = None,
                     use_cache: bool = True) -> Spacecraft:
    """The :class:`Spacecraft` of a scenario, optionally at other joint tilts (degrees).

    Finite-element appendages are read from the disk cache when their inputs were built
    before (``use_cache``), else meshed and reduced (seconds).

    Raises :class:`ScenarioError` naming the file and the appendage when the data are
    physically inconsistent (e.g. a residual mass that is indefinite).

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    tilt_deg : float or dict[str, float] or None, optional
        one tilt for every drive, or appendage name -> tilt, deg (None: the scenario's).
    use_cache : bool, optional
        read and write the finite-element models in the disk cache.

    Returns
    -------
    Spacecraft
        the spacecraft.

    Raises
    ------
    ScenarioError
        Data that are physically inconsistent, naming the file and the appendage.
    """
    where = scenario.source
    modal: dict[str, CantileverHybridModel] = {}
    try:
        for name, cfg in scenario.appendages.items():
            if cfg.modal is not None:
                modal[name] = _modal_model(name, cfg.modal, f"{where}: appendages.{name}.modal",
                                           ("modal data entered directly",))
            elif cfg.rigid is not None:
                r = cfg.rigid
                modal[name] = CantileverHybridModel(
                    name=name, D_P=rigid_mass_matrix(r.mass_kg, r.com_m, r.inertia_com_kg_m2), L_P=np.zeros((6, 0)),
                    omega_rad_s=np.zeros(0), zeta=np.zeros(0), source=f"{where}: appendages.{name}.rigid",
                    assumptions=("rigid body: no flexible modes",))
            elif cfg.structure is not None:
                from structures.reference import build_appendage

                modal[name] = build_appendage(name, cfg.structure, use_cache).hybrid
            elif cfg.nastran is not None:
                from structures.nastran import hybrid_from_source

                base = Path(where).parent if where != "<memory>" else Path.cwd()
                try:
                    modal[name] = hybrid_from_source(name, cfg.nastran, base_dir=base)
                except (OSError, *INPUT_ERRORS) as exc:
                    raise ScenarioError(f"{where}: appendages.{name}.nastran: {exc}") from None
        apps = []
        for name, cfg in scenario.appendages.items():
            m = modal[name] if cfg.model_of is None else _renamed(modal[cfg.model_of], name)
            T = np.eye(3) if cfg.rotation is None else cfg.rotation.matrix()
            rotor = np.zeros(3)
            if isinstance(cfg.joint, RevoluteJointConfig):
                ax = np.asarray(cfg.joint.axis, float)
                conn = RevoluteJoint(ax / np.linalg.norm(ax), np.deg2rad(cfg.joint.tilt_deg))
            elif isinstance(cfg.joint, CmgJointConfig):
                ax = np.asarray(cfg.joint.axis, float)
                conn = RevoluteJoint(ax / np.linalg.norm(ax), np.deg2rad(cfg.joint.gimbal_deg))
                rotor = cfg.joint.rotor_momentum()
            else:
                conn = RigidConnection()
            apps.append(Appendage(m, cfg.attachment_m, T, conn, rotor))
        h_hub = scenario.hub.angular_momentum_N_m_s
        hub = RigidHub(scenario.hub.mass_kg, scenario.hub.inertia_kg_m2, scenario.hub.com_m,
                       np.zeros(3) if h_hub is None else h_hub)
        assumptions = list(scenario.assumptions)
        if h_hub is None:
            assumptions.append("no embedded angular momentum in the hub ([hub] angular_momentum_N_m_s absent: zero)")
        sc = Spacecraft(hub, tuple(apps), name=scenario.name, assumptions=tuple(assumptions))
        if tilt_deg is not None:
            if isinstance(tilt_deg, dict):
                sc = sc.with_tilts({k: np.deg2rad(v) for k, v in tilt_deg.items()})
            else:
                sc = sc.with_tilts(np.deg2rad(float(tilt_deg)))
    except (ModelError, HybridModelError) as exc:
        raise ScenarioError(f"{where}: {exc}") from None
    except np.linalg.LinAlgError as exc:
        raise ScenarioError(f"{where}: the spacecraft's mass properties are numerically singular ({exc}): check "
                            "the masses, inertias and positions of the hub and appendages") from None
    return sc


def _renamed(m: CantileverHybridModel, name: str) -> CantileverHybridModel:
    return CantileverHybridModel(name, m.D_P, m.L_P, m.omega_rad_s, m.zeta, m.source,
                                 m.assumptions + (f"same modal model as the appendage {m.name!r}",), m.shapes)
