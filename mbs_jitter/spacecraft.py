"""Validated, immutable objects of the linear spacecraft model: hub, joints, appendages.

A :class:`Spacecraft` is a rigid hub B carrying appendages, each a cantilever hybrid model
(:class:`structures.CantileverHybridModel`, written at its interface point P in its own frame
Ra) placed on the hub at P with a mounting rotation, and connected rigidly or through a
revolute joint. All quantities are SI, in the hub frame Rb unless named otherwise.

Embedded angular momentum (rotors at constant speed) is carried by the hub
(``RigidHub.angular_momentum_N_m_s``, in Rb: reaction wheels at their bias speeds) and by
appendages (``Appendage.rotor_momentum_N_m_s``, in Ra, turning with the joint: on a revolute
joint whose axis is perpendicular to it, a control moment gyro whose joint axis is the gimbal
axis). The assemblies add its linearised gyroscopic torque ``-(Omega x h)`` on the carrying body.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Mapping

import numpy as np

from mbs_io import read_only

from mbs_jitter.errors import ModelError
from mbs_jitter.kinematics import axis_angle_matrix, is_rotation, rotation6, transport
from structures.hybrid import CantileverHybridModel, rigid_mass_matrix, skew

__all__ = [
    "RigidHub",
    "RigidConnection",
    "RevoluteJoint",
    "Appendage",
    "Spacecraft",
    "MassProperties",
    "mass_properties_from_matrix",
]


def _vector(owner: str, name: str, value, n: int = 3) -> np.ndarray:
    try:
        v = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ModelError(f"{owner}: field {name!r} = {value!r} is not a numeric vector") from None
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise ModelError(f"{owner}: field {name!r} = {value!r} must be {n} finite numbers")
    return read_only(v)


@dataclass(frozen=True)
class MassProperties:
    """Rigid mass properties: mass (kg), centre of mass (m) and inertia about it (kg m^2).

    Attributes
    ----------
    mass_kg : float
        the mass, kg.
    com_m : ndarray, shape (3,)
        the centre of mass, m.
    inertia_com_kg_m2 : ndarray, shape (3, 3)
        the inertia about the centre of mass, kg m^2.
    """

    mass_kg: float
    com_m: np.ndarray
    inertia_com_kg_m2: np.ndarray


def mass_properties_from_matrix(D: np.ndarray, origin_m=(0.0, 0.0, 0.0)) -> MassProperties:
    """Mass properties from a 6x6 rigid mass matrix written at ``origin_m``.

    Inverts :func:`structures.hybrid.rigid_mass_matrix`: ``D[3:, :3] = m skew(c)`` gives the
    centre of mass ``c`` relative to the origin, and ``J_G = D[3:, 3:] + m skew(c)^2``.

    Parameters
    ----------
    D : ndarray, shape (6, 6)
        the rigid mass matrix.
    origin_m : array_like, shape (3,), optional
        the point it is written at, m.

    Returns
    -------
    MassProperties
        the mass properties.
    """
    D = np.asarray(D, float)
    m = float(D[0, 0])
    S = D[3:, :3] / m
    c = np.array([S[2, 1], S[0, 2], S[1, 0]])
    J = D[3:, 3:] + m * skew(c) @ skew(c)
    return MassProperties(m, c + np.asarray(origin_m, float), 0.5 * (J + J.T))


@dataclass(frozen=True)
class RigidHub:
    """The rigid hub B.

    Parameters
    ----------
    mass_kg : float
        hub mass, kg, > 0.
    inertia_kg_m2 : ndarray, shape (3, 3)
        inertia about the hub's centre of mass, in Rb, kg m^2
        (symmetric positive definite, satisfying the triangle inequalities).
    com_m : ndarray, shape (3,), optional
        hub centre of mass in Rb, m (the reference case puts B at it: zeros).
    angular_momentum_N_m_s : ndarray, shape (3,), optional
        constant angular momentum of rotors fixed in the hub
        (wheels at their bias speeds), in Rb, N m s; zero: none.
    """

    mass_kg: float
    inertia_kg_m2: np.ndarray
    com_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    angular_momentum_N_m_s: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        if not np.isfinite(self.mass_kg) or self.mass_kg <= 0:
            raise ModelError(f"hub: field 'mass_kg' = {self.mass_kg!r} must be > 0")
        J = np.array(self.inertia_kg_m2, dtype=float)
        if J.shape != (3, 3) or not np.all(np.isfinite(J)):
            raise ModelError(f"hub: field 'inertia_kg_m2' must be a finite 3x3 matrix, got shape {J.shape}")
        if np.max(np.abs(J - J.T)) > 1e-9 * np.max(np.abs(J)):
            raise ModelError("hub: field 'inertia_kg_m2' is not symmetric")
        p = np.linalg.eigvalsh(J)
        if p[0] <= 0 or p[2] > p[0] + p[1] + 1e-9 * p[2]:
            raise ModelError(
                f"hub: field 'inertia_kg_m2' has principal moments {p.tolist()}, which are not "
                "positive or violate the triangle inequality of a rigid body"
            )
        object.__setattr__(self, "mass_kg", float(self.mass_kg))
        object.__setattr__(self, "inertia_kg_m2", read_only(J))
        object.__setattr__(self, "com_m", _vector("hub", "com_m", self.com_m))
        object.__setattr__(self, "angular_momentum_N_m_s",
                           _vector("hub", "angular_momentum_N_m_s", self.angular_momentum_N_m_s))

    def mass_matrix(self, point_m=(0.0, 0.0, 0.0)) -> np.ndarray:
        """6x6 rigid mass matrix of the hub at ``point_m`` (Rb).

        Parameters
        ----------
        point_m : array_like, shape (3,), optional
            the point, in Rb, m.

        Returns
        -------
        ndarray, shape (6, 6)
            the rigid mass matrix, SI units.
        """
        return rigid_mass_matrix(self.mass_kg, self.com_m - np.asarray(point_m, float), self.inertia_kg_m2)


@dataclass(frozen=True)
class RigidConnection:
    """The appendage is clamped to the hub at P."""

    kind = "rigid"


@dataclass(frozen=True)
class RevoluteJoint:
    """A revolute joint at P about ``axis`` (unit vector in Ra).

    ``angle_rad`` is the tilt at which the model is linearised: the appendage frame is
    rotated by it about the axis, ``T_ba(theta) = T_ba(0) R(axis, theta)``.

    Attributes
    ----------
    axis : ndarray, shape (3,)
        the unit joint axis in Ra.
    angle_rad : float
        the tilt of the linearisation, rad.
    """

    axis: np.ndarray
    angle_rad: float = 0.0
    kind = "revolute"

    def __post_init__(self) -> None:
        a = _vector("revolute joint", "axis", self.axis)
        n = float(np.linalg.norm(a))
        if abs(n - 1.0) > 1e-6:
            raise ModelError(f"revolute joint: field 'axis' = {a.tolist()} must be a unit vector (norm {n:.6g})")
        a = read_only(a / n)
        if not np.isfinite(self.angle_rad):
            raise ModelError(f"revolute joint: field 'angle_rad' = {self.angle_rad!r} must be finite")
        object.__setattr__(self, "axis", a)
        object.__setattr__(self, "angle_rad", float(self.angle_rad))


@dataclass(frozen=True)
class Appendage:
    """A cantilever hybrid model placed on the hub.

    Parameters
    ----------
    modal : CantileverHybridModel
        the cantilever hybrid model at P, in Ra.
    attachment_m : ndarray, shape (3,)
        the interface point P in Rb, m.
    rotation_ba : ndarray, shape (3, 3), optional
        mounting rotation at zero tilt, Ra coordinates to Rb coordinates.
    connection : RigidConnection or RevoluteJoint, optional
        :class:`RigidConnection` or :class:`RevoluteJoint`.
    rotor_momentum_N_m_s : ndarray, shape (3,), optional
        constant angular momentum of a rotor carried by the appendage's
        interface frame, in Ra (so it turns with the joint), N m s; zero: none. On a revolute
        joint with the momentum perpendicular to the axis the appendage is a control moment
        gyro (the joint axis is its gimbal axis). The rotor is carried by the rigid frame at P:
        the appendage's flexible modes do not turn it.
    """

    modal: CantileverHybridModel
    attachment_m: np.ndarray
    rotation_ba: np.ndarray = field(default_factory=lambda: np.eye(3))
    connection: RigidConnection | RevoluteJoint = field(default_factory=RigidConnection)
    rotor_momentum_N_m_s: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        if not isinstance(self.modal, CantileverHybridModel):
            raise ModelError(f"appendage: field 'modal' must be a CantileverHybridModel, got {type(self.modal).__name__}")
        owner = f"appendage {self.modal.name!r}"
        object.__setattr__(self, "attachment_m", _vector(owner, "attachment_m", self.attachment_m))
        T = np.array(self.rotation_ba, dtype=float)
        if not is_rotation(T, atol=1e-6):
            raise ModelError(f"{owner}: field 'rotation_ba' is not a proper rotation matrix: {T.tolist()}")
        object.__setattr__(self, "rotation_ba", read_only(T))
        if not isinstance(self.connection, (RigidConnection, RevoluteJoint)):
            raise ModelError(f"{owner}: field 'connection' must be RigidConnection or RevoluteJoint")
        object.__setattr__(self, "rotor_momentum_N_m_s",
                           _vector(owner, "rotor_momentum_N_m_s", self.rotor_momentum_N_m_s))

    @property
    def name(self) -> str:
        return self.modal.name

    @property
    def is_revolute(self) -> bool:
        return isinstance(self.connection, RevoluteJoint)

    @property
    def has_momentum(self) -> bool:
        """True when the appendage carries a rotor (non-zero ``rotor_momentum_N_m_s``)."""
        return bool(np.any(self.rotor_momentum_N_m_s != 0.0))

    @property
    def is_cmg(self) -> bool:
        """True for a control moment gyro: a revolute joint carrying a rotor's momentum."""
        return self.is_revolute and self.has_momentum

    def momentum_in_hub(self) -> np.ndarray:
        """(3,) the rotor's angular momentum in Rb at the joint's angle, N m s.

        Returns
        -------
        ndarray, shape (3,)
            the momentum, N m s.
        """
        return self.frame_rotation() @ self.rotor_momentum_N_m_s

    def frame_rotation(self) -> np.ndarray:
        """``T_ba`` at the joint's tilt (Ra coordinates to Rb coordinates).

        Returns
        -------
        ndarray, shape (3, 3)
            ``T_ba``.
        """
        if self.is_revolute:
            return self.rotation_ba @ axis_angle_matrix(self.connection.axis, self.connection.angle_rad)
        return np.array(self.rotation_ba)

    def motion_map(self, point_m) -> np.ndarray:
        """6x6 map of a hub motion at ``point_m`` (Rb) to the motion at P in Ra.

        ``[a_P ; w_dot]_Ra = rotation6(T_ba)^T tau_{P,point} [a ; w_dot]_Rb``; its transpose moves
        the appendage's wrench at P in Ra to the wrench at ``point_m`` in Rb.

        Parameters
        ----------
        point_m : array_like, shape (3,)
            the hub's point, in Rb, m.

        Returns
        -------
        ndarray, shape (6, 6)
            the map.
        """
        return rotation6(self.frame_rotation()).T @ transport(point_m, self.attachment_m)

    def joint_direction(self) -> np.ndarray:
        """(6,) motion direction of a unit joint acceleration in Ra: ``[0 ; r_a]``.

        Returns
        -------
        ndarray, shape (6,)
            ``[0 ; r_a]``.
        """
        if not self.is_revolute:
            raise ModelError(f"appendage {self.name!r} has no revolute joint")
        return np.concatenate([np.zeros(3), self.connection.axis])

    def with_tilt(self, angle_rad: float) -> "Appendage":
        """A copy with the revolute joint at ``angle_rad``.

        Parameters
        ----------
        angle_rad : float
            the joint's tilt, rad.

        Returns
        -------
        Appendage
            the copy.
        """
        if not self.is_revolute:
            raise ModelError(f"appendage {self.name!r}: a tilt needs a revolute joint, it is rigidly connected")
        return replace(self, connection=replace(self.connection, angle_rad=float(angle_rad)))

    def rigid_mass_matrix(self, point_m) -> np.ndarray:
        """6x6 rigid mass matrix of the appendage at ``point_m`` in Rb.

        Parameters
        ----------
        point_m : array_like, shape (3,)
            the point, in Rb, m.

        Returns
        -------
        ndarray, shape (6, 6)
            the rigid mass matrix, SI units.
        """
        G = self.motion_map(point_m)
        return G.T @ self.modal.D_P @ G


@dataclass(frozen=True)
class Spacecraft:
    """A rigid hub carrying appendages.

    Parameters
    ----------
    hub : RigidHub
        the rigid hub.
    appendages : tuple of Appendage, optional
        the appendages (unique names).
    name : str, optional
        a label for reports.
    assumptions : tuple of str, optional
        statements the model rests on, carried into every result.
    """

    hub: RigidHub
    appendages: tuple[Appendage, ...] = ()
    name: str = "spacecraft"
    assumptions: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        apps = tuple(self.appendages)
        names = [a.name for a in apps]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ModelError(f"spacecraft {self.name!r}: appendage names must be unique, repeated: {dup}")
        for a in apps:
            if not isinstance(a, Appendage):
                raise ModelError(f"spacecraft {self.name!r}: appendages must be Appendage objects")
        object.__setattr__(self, "appendages", apps)
        object.__setattr__(self, "assumptions", tuple(self.assumptions))

    @property
    def joints(self) -> tuple[Appendage, ...]:
        """The appendages on revolute joints, in order."""
        return tuple(a for a in self.appendages if a.is_revolute)

    def appendage(self, name: str) -> Appendage:
        """The appendage named ``name``.

        Parameters
        ----------
        name : str
            the appendage's name.

        Returns
        -------
        Appendage
            the appendage.

        Raises
        ------
        ModelError
            No appendage has that name (the names are listed).
        """
        for a in self.appendages:
            if a.name == name:
                return a
        raise ModelError(f"spacecraft {self.name!r}: no appendage named {name!r} (have {[a.name for a in self.appendages]})")

    def with_tilts(self, tilts_rad: Mapping[str, float] | float) -> "Spacecraft":
        """A copy with the revolute joints at the given angles.

        ``tilts_rad`` is one angle for every drive (the revolute joints that carry no rotor:
        synchronised drives; control moment gyros keep their gimbal angles) or a mapping from
        appendage name to angle, gimbals included (the others keep theirs).

        Parameters
        ----------
        tilts_rad : mapping[str, float] or float
            one angle for every drive, or appendage name -> angle, rad.

        Returns
        -------
        Spacecraft
            the copy.
        """
        if isinstance(tilts_rad, Mapping):
            unknown = set(tilts_rad) - {a.name for a in self.joints}
            if unknown:
                raise ModelError(
                    f"spacecraft {self.name!r}: tilt given for {sorted(unknown)}, which are not revolute "
                    f"appendages (revolute: {[a.name for a in self.joints]})"
                )
            new = tuple(a.with_tilt(tilts_rad[a.name]) if a.name in tilts_rad else a for a in self.appendages)
        else:
            new = tuple(a.with_tilt(float(tilts_rad)) if a.is_revolute and not a.is_cmg else a
                        for a in self.appendages)
        return replace(self, appendages=new)

    def locked(self) -> "Spacecraft":
        """A copy with every revolute joint replaced by a rigid connection at its current tilt.

        A rotor keeps its momentum: a locked control moment gyro is a wheel of the hub.

        Returns
        -------
        Spacecraft
            the copy.
        """
        new = tuple(
            replace(a, rotation_ba=a.frame_rotation(), connection=RigidConnection()) if a.is_revolute else a
            for a in self.appendages
        )
        return replace(self, appendages=new)

    @property
    def has_momentum(self) -> bool:
        """True when the hub or an appendage carries embedded angular momentum."""
        return bool(np.any(self.hub.angular_momentum_N_m_s != 0.0)) or any(a.has_momentum for a in self.appendages)

    @property
    def momentum_joints(self) -> tuple[Appendage, ...]:
        """The revolute appendages carrying a rotor (control moment gyros), in joint order."""
        return tuple(a for a in self.joints if a.has_momentum)

    def angular_momentum_N_m_s(self) -> np.ndarray:
        """(3,) total embedded angular momentum in Rb (hub and rotors at their joint angles), N m s.

        Returns
        -------
        ndarray, shape (3,)
            the momentum, N m s.
        """
        h = np.array(self.hub.angular_momentum_N_m_s)
        for a in self.appendages:
            h = h + a.momentum_in_hub()
        return h

    def gimbals_locked(self) -> "Spacecraft":
        """A copy with every control moment gyro's gimbal held at its angle (a rigid connection keeping
        the rotor's momentum: a wheel of the hub); the drives stay revolute.

        For studies whose revolute joints are all drives (the jitter budget's SADMs), a CMG held
        by a stiff gimbal servo.

        Returns
        -------
        Spacecraft
            the copy.
        """
        new = tuple(
            replace(a, rotation_ba=a.frame_rotation(), connection=RigidConnection()) if a.is_cmg else a
            for a in self.appendages
        )
        return replace(self, appendages=new)

    def rigid_mass_matrix(self, point_m=(0.0, 0.0, 0.0)) -> np.ndarray:
        """6x6 rigid mass matrix of the whole spacecraft at ``point_m`` (Rb), joints locked.

        Parameters
        ----------
        point_m : array_like, shape (3,), optional
            the point, in Rb, m.

        Returns
        -------
        ndarray, shape (6, 6)
            the rigid mass matrix, SI units.
        """
        D = self.hub.mass_matrix(point_m)
        for a in self.appendages:
            D = D + a.rigid_mass_matrix(point_m)
        return D

    def mass_properties(self) -> MassProperties:
        """Total mass, centre of mass (Rb) and inertia about it (Rb axes).

        Returns
        -------
        MassProperties
            the spacecraft's rigid mass properties, joints at their tilts.
        """
        return mass_properties_from_matrix(self.rigid_mass_matrix(), origin_m=np.zeros(3))

    @property
    def n_modes(self) -> int:
        return sum(a.modal.n_modes for a in self.appendages)

    def all_assumptions(self) -> tuple[str, ...]:
        """The spacecraft's assumptions, then each appendage model's (prefixed by its name), once each.

        Returns
        -------
        tuple of str
            the assumptions, in that order, without repeats.
        """
        out = list(self.assumptions)
        for a in self.appendages:
            out.extend(f"{a.name}: {s}" for s in a.modal.assumptions)
        return tuple(dict.fromkeys(out))

    def tilts_rad(self) -> Mapping[str, float]:
        """The tilt of every revolute joint.

        Returns
        -------
        mapping[str, float]
            appendage name -> joint angle, rad (read-only).
        """
        return MappingProxyType({a.name: a.connection.angle_rad for a in self.joints})
