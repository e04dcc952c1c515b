"""The scene description of the 3D viewer, independent of the viewer engine.

A :class:`Scene` is a tree of named nodes (paths), each with a fixed transform, drawn items
(meshes with morph targets, boxes, line sets) and animation tracks (node position and
orientation, morph-target influences), with times in display seconds. The builders here make
the scenes of the viewer; :mod:`mbs_jitter.viewer.meshcat_adapter` draws them.

Node tree of a spacecraft (frame Rb at the root)::

    spacecraft                        hub motion (coupled modes, playback)
      hub                             box, centred on the hub's centre of mass
      frame                           axes of Rb (optional)
      <appendage>                     mount: translation P, rotation T_ba at zero tilt
        drive_axis                    the joint axis (optional)
        joint                         rotation about the joint axis by the tilt (+ motion)
          body                        the surface and lines, frame Ra, with morph targets
          frame                       axes of Ra (optional)

Deformations are morph targets: displacement fields added to the vertices with a weight
(influence) per frame. A mode is one target with a sinusoidal influence; a played-back
history is at most :data:`MAX_MORPH_TARGETS` targets per appendage (three.js, used by the
browser viewer, blends at most 8 at a time), the leading singular vectors of the
deformation history; the share of the history they carry is stated in the notes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mbs_io import read_only
from mbs_jitter.kinematics import axis_angle_matrix
from mbs_jitter.spacecraft import Spacecraft
from mbs_jitter.viewer.geometry import (DEFAULT_MAX_TRIANGLES, SurfaceMesh, ViewerError, displacement_colours,
                                        surface_from_shapes)
from mbs_jitter.viewer.modes import AppendageModes, CoupledModes

__all__ = [
    "MeshItem", "BoxItem", "LinesItem", "Track", "Scene",
    "MAX_MORPH_TARGETS", "MODE_PERIOD_S", "DEFAULT_SCALE",
    "spacecraft_scene", "appendage_mode_scene", "coupled_mode_scene",
    "quaternion_xyzw", "small_rotation",
]

#: largest number of morph targets per mesh (three.js blends at most 8 at a time)
MAX_MORPH_TARGETS = 8
#: display period of an animated mode, s (every mode is shown at this period, whatever its frequency)
MODE_PERIOD_S = 2.0
#: default largest displacement drawn, as a fraction of the scene's size
DEFAULT_SCALE = 0.08
_KEYS_PER_PERIOD = 25
_GREY = 0xB0B0B0
_HUB_COLOUR = 0xC8A040


@dataclass(frozen=True)
class MeshItem:
    """A surface (triangles) and its line elements, with optional morph targets.

    vertices_m (n, 3); triangles (t, 3); edges (e, 2); colours (n, 3) RGB in [0, 1] or None
    (then ``colour``, 0xRRGGBB); morphs (k, n, 3) displacement fields in m.

    Attributes
    ----------
    path : tuple of str
        the item's path in the scene tree.
    vertices_m : ndarray, shape (n, 3)
        the vertices, m.
    triangles : ndarray, shape (t, 3)
        vertex indices of each triangle.
    edges : ndarray, shape (e, 2)
        vertex indices of each line element.
    colours : ndarray, shape (n, 3), or None
        RGB in [0, 1] of each vertex (None: ``colour``).
    colour : int
        0xRRGGBB of the whole mesh when ``colours`` is None.
    morphs : ndarray, shape (k, n, 3)
        morph targets, displacement fields in m.
    """

    path: tuple[str, ...]
    vertices_m: np.ndarray
    triangles: np.ndarray
    edges: np.ndarray
    colours: np.ndarray | None = None
    colour: int = _GREY
    morphs: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 3)))

    def __post_init__(self) -> None:
        v = read_only(np.asarray(self.vertices_m, float).reshape(-1, 3))
        object.__setattr__(self, "vertices_m", v)
        object.__setattr__(self, "triangles", read_only(np.asarray(self.triangles).reshape(-1, 3), np.int64))
        object.__setattr__(self, "edges", read_only(np.asarray(self.edges).reshape(-1, 2), np.int64))
        if self.colours is not None:
            object.__setattr__(self, "colours", read_only(np.asarray(self.colours, float).reshape(v.shape)))
        m = np.asarray(self.morphs, float)
        m = m.reshape(0, v.shape[0], 3) if m.size == 0 else m
        if m.shape[1:] != v.shape or m.shape[0] > MAX_MORPH_TARGETS:
            raise ViewerError(f"mesh {'/'.join(self.path)}: morphs of shape {m.shape}, expected (k <= "
                              f"{MAX_MORPH_TARGETS}, {v.shape[0]}, 3)")
        object.__setattr__(self, "morphs", read_only(m))


@dataclass(frozen=True)
class BoxItem:
    """A box of ``size_m`` (3,) centred at ``centre_m`` (3,) in its node's frame.

    Attributes
    ----------
    path : tuple of str
        the item's path in the scene tree.
    size_m : ndarray, shape (3,)
        the box's size, m.
    centre_m : ndarray, shape (3,)
        its centre in its node's frame, m.
    colour : int
        0xRRGGBB.
    """

    path: tuple[str, ...]
    size_m: np.ndarray
    centre_m: np.ndarray
    colour: int = _HUB_COLOUR


@dataclass(frozen=True)
class LinesItem:
    """Line segments: ``points_m`` (2k, 3), consecutive pairs; ``colours`` (2k, 3) in [0, 1].

    Attributes
    ----------
    path : tuple of str
        the item's path in the scene tree.
    points_m : ndarray, shape (2k, 3)
        the segments' ends, consecutive pairs, m.
    colours : ndarray, shape (2k, 3)
        RGB in [0, 1] of each point.
    """

    path: tuple[str, ...]
    points_m: np.ndarray
    colours: np.ndarray


@dataclass(frozen=True)
class Track:
    """Animation of a node (position (T, 3) m, quaternion (T, 4) x, y, z, w) or of a mesh's
    morph influences (``influences`` (k, T)), at ``times_s`` (T,) display seconds.

    Attributes
    ----------
    path : tuple of str
        the animated node's or mesh's path.
    times_s : ndarray, shape (T,)
        the key times, display seconds.
    positions_m : ndarray, shape (T, 3), or None
        the node's position, m.
    quaternions : ndarray, shape (T, 4), or None
        the node's orientation (x, y, z, w).
    influences : ndarray, shape (k, T), or None
        the mesh's morph influences.
    """

    path: tuple[str, ...]
    times_s: np.ndarray
    positions_m: np.ndarray | None = None
    quaternions: np.ndarray | None = None
    influences: np.ndarray | None = None


@dataclass(frozen=True)
class Scene:
    """Everything the viewer draws.

    Attributes
    ----------
    title : str
        one line.
    items : tuple
        drawn items.
    transforms : tuple
        (path, (4, 4) matrix) fixed transforms of nodes (parent frame to node).
    tracks : tuple
        animations.
    camera_m : ndarray, shape (3,)
        camera position in the world frame, m (looking at the origin).
    modes : tuple
        (label, frequency Hz) list shown beside the scene.
    notes : tuple of str
        what was assumed, dropped or decimated.
    duration_s : float
        length of the animation in display seconds (0: static).
    shown_mode : int
        number (from 1) of the mode in ``modes`` that is animated, 0 for none.
    """

    title: str
    items: tuple
    transforms: tuple
    tracks: tuple = ()
    camera_m: np.ndarray = field(default_factory=lambda: np.array([10.0, -10.0, 6.0]))
    modes: tuple = ()
    notes: tuple[str, ...] = ()
    duration_s: float = 0.0
    shown_mode: int = 0

    def paths(self) -> tuple[str, ...]:
        """The item paths, joined by '/' (e.g. ``spacecraft/north_wing/joint/body``).

        Returns
        -------
        tuple of str
            one path per item.
        """
        return tuple("/".join(i.path) for i in self.items)


def quaternion_xyzw(R: np.ndarray) -> np.ndarray:
    """Unit quaternion of a rotation matrix (Shepperd's method).

    Parameters
    ----------
    R : ndarray, shape (3, 3)
        proper rotation matrix.

    Returns
    -------
    ndarray, shape (4,)
        quaternion (x, y, z, w) with w >= 0 (three.js order).
    """
    R = np.asarray(R, float)
    tr = np.trace(R)
    q = np.empty(4)
    if tr > 0.0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q[3] = 0.25 * s
        q[0] = (R[2, 1] - R[1, 2]) / s
        q[1] = (R[0, 2] - R[2, 0]) / s
        q[2] = (R[1, 0] - R[0, 1]) / s
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q[i] = 0.25 * s
        q[3] = (R[k, j] - R[j, k]) / s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
    q /= np.linalg.norm(q)
    return q if q[3] >= 0.0 else -q


def small_rotation(rot_rad) -> np.ndarray:
    """Rotation matrix of a rotation vector (exact, Rodrigues).

    Parameters
    ----------
    rot_rad : array_like, shape (3,)
        rotation vector (axis times angle), rad.

    Returns
    -------
    ndarray, shape (3, 3)
        rotation matrix.
    """
    r = np.asarray(rot_rad, float).reshape(3)
    a = float(np.linalg.norm(r))
    return np.eye(3) if a == 0.0 else axis_angle_matrix(r / a, a)


def _matrix(R=None, t=None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if t is not None:
        T[:3, 3] = t
    return T


def _triad(path, length_m: float) -> LinesItem:
    pts = np.zeros((6, 3))
    cols = np.zeros((6, 3))
    for k in range(3):
        pts[2 * k + 1, k] = length_m
        cols[2 * k:2 * k + 2, k] = 1.0
    return LinesItem(path, pts, cols)


#: camera directions (from the origin): a spacecraft is seen from above (z_b) so that tilted
#: wings are not seen edge-on; a lone appendage from its side, where out-of-plane modes show
_VIEW_SPACECRAFT = np.array([0.45, -0.55, 0.7])
_VIEW_APPENDAGE = np.array([0.8, -0.5, 0.45])


def _camera(extent_min, extent_max, direction=_VIEW_SPACECRAFT, distance: float = 0.85) -> np.ndarray:
    """Camera position (looking at the origin) at ``distance`` x the scene's size along ``direction``."""
    size = float(np.max(np.asarray(extent_max) - np.asarray(extent_min)))
    d = np.asarray(direction, float)
    return distance * max(size, 1.0) * d / np.linalg.norm(d)


#: half the vertical field of view of meshcat's camera (three.js PerspectiveCamera(75, ...)), rad
_HALF_FOV = np.deg2rad(37.5)


def _appendage_camera(lo, hi) -> np.ndarray:
    """Camera of a lone appendage centred on its bounding box (``lo``, ``hi`` relative to the centre).

    From :data:`_VIEW_APPENDAGE`, except for a line-like body (second extent below a quarter of
    the largest: a beam model), seen at 66 deg from its long axis instead of along it; far enough
    that the bounding sphere fits in the field of view (and at least 0.65 x the largest extent).
    """
    e = np.asarray(hi, float) - np.asarray(lo, float)
    d = np.asarray(_VIEW_APPENDAGE, float)
    d = d / np.linalg.norm(d)
    order = np.argsort(e)[::-1]
    if e[order[0]] > 0.0 and e[order[1]] < 0.25 * e[order[0]]:
        a = np.zeros(3)
        a[order[0]] = 1.0
        perp = d - (d @ a) * a
        d = perp / np.linalg.norm(perp) + 0.45 * np.sign(d @ a) * a
        d /= np.linalg.norm(d)
    size = max(float(e.max()), 1e-9)
    radius = 0.5 * float(np.linalg.norm(e))
    return max(0.65 * size, 1.1 * radius / np.sin(_HALF_FOV)) * d


def _period_keys():
    t = np.linspace(0.0, MODE_PERIOD_S, _KEYS_PER_PERIOD)
    return t, np.sin(2.0 * np.pi * t / MODE_PERIOD_S)


def _check_scale(scale: float) -> float:
    if not np.isfinite(scale) or not 0.0 < scale <= 1.0:
        raise ViewerError(f"amplitude scale = {scale!r} must be in (0, 1] (largest displacement / scene size)")
    return float(scale)


def _meshes(sc: Spacecraft, max_triangles: int) -> tuple[dict[str, SurfaceMesh | None], list[str]]:
    out, notes = {}, []
    for a in sc.appendages:
        sh = a.modal.shapes
        if sh is None:
            out[a.name] = None
            notes.append(f"{a.name}: no mode shapes on geometry (modal data typed in): drawn as a rigid "
                         "stick from P to its centre of mass, its deformation is not shown")
        else:
            m = surface_from_shapes(a.name, sh, max_triangles)
            out[a.name] = m
            notes.extend(m.notes)
    return out, notes


def _hub_box(sc: Spacecraft) -> tuple[np.ndarray, str]:
    """Box through the attachment points; where none bounds an axis, the uniform box of the hub's inertia."""
    J = np.diag(sc.hub.inertia_kg_m2)
    m = sc.hub.mass_kg
    sq = 6.0 / m * np.array([J[1] + J[2] - J[0], J[0] + J[2] - J[1], J[0] + J[1] - J[2]])
    equiv = np.sqrt(np.clip(sq, 1e-6, None))
    reach = np.zeros(3)
    for a in sc.appendages:
        reach = np.maximum(reach, np.abs(np.asarray(a.attachment_m) - sc.hub.com_m))
    size = np.where(reach > 0.05, 2.0 * reach, equiv)
    return size, "hub drawn as a box reaching the attachment points (other axes: the uniform box of its inertia)"


def _com_in_ra(model) -> np.ndarray:
    S = model.D_P[3:, :3] / model.D_P[0, 0]
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def _spacecraft_nodes(sc: Spacecraft, meshes, *, frames: bool, drive_axes: bool, morphs=None, colours=None):
    items: list = []
    transforms: list = [(("spacecraft",), np.eye(4))]
    size, note = _hub_box(sc)
    items.append(BoxItem(("spacecraft", "hub"), size, np.array(sc.hub.com_m)))
    if frames:
        items.append(_triad(("spacecraft", "frame"), 0.5 * float(np.max(size))))
    lo, hi = sc.hub.com_m - size / 2.0, sc.hub.com_m + size / 2.0
    for a in sc.appendages:
        base = ("spacecraft", a.name)
        transforms.append((base, _matrix(a.rotation_ba, a.attachment_m)))
        if a.is_revolute:
            transforms.append((base + ("joint",), _matrix(axis_angle_matrix(a.connection.axis, a.connection.angle_rad))))
            if drive_axes:
                ax = np.asarray(a.connection.axis)
                items.append(LinesItem(base + ("drive_axis",), np.array([-0.6 * ax, 1.2 * ax]),
                                       np.tile([1.0, 0.0, 1.0], (2, 1))))
        else:
            transforms.append((base + ("joint",), np.eye(4)))
        mesh = meshes.get(a.name)
        T = a.frame_rotation()
        if mesh is None:
            c = _com_in_ra(a.modal)
            items.append(LinesItem(base + ("joint", "body"), np.array([np.zeros(3), c]), np.tile([0.3, 0.3, 0.3], (2, 1))))
            pts = np.array([np.zeros(3), c])
        else:
            items.append(MeshItem(base + ("joint", "body"), mesh.vertices_m, mesh.triangles, mesh.edges,
                                  None if colours is None else colours[a.name],
                                  morphs=np.zeros((0, mesh.vertices_m.shape[0], 3)) if morphs is None
                                  else morphs.get(a.name, np.zeros((0, mesh.vertices_m.shape[0], 3)))))
            pts = mesh.vertices_m
        if frames:
            items.append(_triad(base + ("joint", "frame"), 0.5))
        pb = np.asarray(a.attachment_m) + pts @ T.T
        lo, hi = np.minimum(lo, pb.min(axis=0)), np.maximum(hi, pb.max(axis=0))
    return items, transforms, [note], (lo, hi)


def spacecraft_scene(sc: Spacecraft, *, frames: bool = False, drive_axes: bool = False,
                     max_triangles: int = DEFAULT_MAX_TRIANGLES) -> Scene:
    """The spacecraft at its joint tilts, at rest.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft (appendages with mode shapes are drawn as their surfaces).
    frames : bool, optional
        draw the axes of Rb and of every Ra.
    drive_axes : bool, optional
        draw the revolute joint axes.
    max_triangles : int, optional
        limit of triangles per appendage (decimated above it).

    Returns
    -------
    Scene
        Scene without animation.
    """
    meshes, notes = _meshes(sc, max_triangles)
    items, transforms, n2, (lo, hi) = _spacecraft_nodes(sc, meshes, frames=frames, drive_axes=drive_axes)
    tilts = ", ".join(f"{k} {np.rad2deg(v):g} deg" for k, v in sc.tilts_rad().items()) or "no revolute joint"
    return Scene(f"{sc.name}: spacecraft ({tilts})", tuple(items), tuple(transforms),
                 camera_m=_camera(lo, hi), notes=tuple(notes + n2))


def appendage_mode_scene(modes: AppendageModes, k: int, *, scale: float = DEFAULT_SCALE,
                         max_triangles: int = DEFAULT_MAX_TRIANGLES, frames: bool = False) -> Scene:
    """One cantilever mode of an appendage, animated (frame Ra, clamped at P).

    Parameters
    ----------
    modes : AppendageModes
        the appendage's modes with their shapes.
    k : int
        mode number, from 1.
    scale : float, optional
        largest displacement drawn as a fraction of the appendage's size, in (0, 1].
    max_triangles : int, optional
        limit of triangles (decimated above it).
    frames : bool, optional
        draw the axes of Ra at P.

    Returns
    -------
    Scene
        Scene of the appendage alone, centred on its bounding box. The colour is the
        displacement magnitude of the mode (blue none, red the largest); the mode oscillates
        with a display period of :data:`MODE_PERIOD_S` whatever its frequency.
    """
    scale = _check_scale(scale)
    if modes.shapes is None:
        raise ViewerError(f"appendage {modes.name!r} has no mode shapes on geometry: nothing to animate")
    if not isinstance(k, (int, np.integer)) or not 1 <= k <= modes.n_modes:
        raise ViewerError(f"appendage {modes.name!r}: mode {k!r} outside 1..{modes.n_modes}")
    mesh = surface_from_shapes(modes.name, modes.shapes, max_triangles)
    phi = mesh.shapes[k - 1]
    mag = np.linalg.norm(phi, axis=1)
    lo, hi = mesh.vertices_m.min(axis=0), mesh.vertices_m.max(axis=0)
    size = float(np.max(hi - lo)) or 1.0
    top = float(mag.max())
    if top == 0.0:
        raise ViewerError(f"appendage {modes.name!r}: mode {k} has no translation at the drawn nodes")
    amp = scale * size / top
    centre = 0.5 * (lo + hi)
    base = ("appendage", modes.name)
    items = [MeshItem(base + ("body",), mesh.vertices_m, mesh.triangles, mesh.edges, displacement_colours(mag),
                      morphs=(amp * phi)[None])]
    if frames:
        items.append(_triad(base + ("frame",), 0.1 * size))
    t, s = _period_keys()
    tracks = (Track(base + ("body",), t, influences=s[None]),)
    f = float(modes.frequencies_hz[k - 1])
    notes = list(modes.notes) + list(mesh.notes) + [
        f"mode {k} at {f:.6g} Hz shown with a display period of {MODE_PERIOD_S:g} s; largest displacement "
        f"drawn {amp * top:.3g} m ({scale:g} of the size {size:.3g} m); colour: displacement magnitude"]
    return Scene(f"{modes.name}: cantilever mode {k}, {f:.6g} Hz", tuple(items),
                 ((base, _matrix(t=-centre)),), tracks, _appendage_camera(lo - centre, hi - centre),
                 tuple((f"mode {i}", fr) for i, fr in modes.table()), tuple(notes), MODE_PERIOD_S, k)


def _linear_displacements(sc: Spacecraft, meshes, point_m, hub, theta, eta):
    """Per appendage, (n, 3) linear displacement of the vertices in Rb for a coupled-mode vector."""
    out = {}
    t, rot = np.asarray(hub[:3]), np.asarray(hub[3:])
    for a in sc.appendages:
        m = meshes.get(a.name)
        if m is None:
            continue
        T = a.frame_rotation()
        pb = np.asarray(a.attachment_m) + m.vertices_m @ T.T
        u = t + np.cross(rot, pb - point_m)
        local = m.deformation(eta[a.name])
        if a.is_revolute and a.name in theta:
            local = local + theta[a.name] * np.cross(np.asarray(a.connection.axis), m.vertices_m)
        out[a.name] = (u + local @ T.T, m.deformation(eta[a.name]))
    return out


def coupled_mode_scene(modes: CoupledModes, k: int, *, scale: float = DEFAULT_SCALE, frames: bool = False,
                       drive_axes: bool = False, max_triangles: int = DEFAULT_MAX_TRIANGLES) -> Scene:
    """A coupled mode of the spacecraft, animated: hub motion, joint motion (free joints) and
    every appendage's modal deformation, with the same sinusoidal time law.

    Parameters
    ----------
    modes : CoupledModes
        the spacecraft's coupled modes (:func:`mbs_jitter.viewer.modes.coupled_modes`).
    k : int
        mode number, from 1.
    scale : float, optional
        largest displacement drawn as a fraction of the spacecraft's size, in (0, 1].
    frames, drive_axes : bool, optional
        as :func:`spacecraft_scene`.
    max_triangles : int, optional
        as :func:`spacecraft_scene`.

    Returns
    -------
    Scene
        Scene with the hub, joint and morph tracks of one period; colour: the mode's linear
        displacement magnitude, on one scale for the whole spacecraft.
    """
    scale = _check_scale(scale)
    sc = modes.spacecraft
    v = modes.mode(k)
    meshes, notes = _meshes(sc, max_triangles)
    disp = _linear_displacements(sc, meshes, modes.point_m, v["hub"], v["theta"], v["eta"])
    _, _, _, (lo, hi) = _spacecraft_nodes(sc, meshes, frames=False, drive_axes=False)
    size = float(np.max(hi - lo))
    top = max([float(np.max(np.linalg.norm(u, axis=1))) for u, _ in disp.values()] + [0.0])
    if top == 0.0:
        # no drawn deformation (no shapes): scale on the hub motion at the scene's corners
        top = float(np.linalg.norm(v["hub"][:3])) + float(np.linalg.norm(v["hub"][3:])) * size
    amp = scale * size / top
    # one colour scale for the whole spacecraft: append the global maximum, then drop it
    colours = {n: displacement_colours(np.append(np.linalg.norm(u, axis=1), top))[:-1]
               for n, (u, _) in disp.items()}
    morphs = {n: (amp * d)[None] for n, (_, d) in disp.items()}
    items, transforms, n2, _ = _spacecraft_nodes(sc, meshes, frames=frames, drive_axes=drive_axes,
                                                 morphs=morphs, colours=colours)
    t, s = _period_keys()
    O = modes.point_m
    pos = np.empty((t.size, 3))
    quat = np.empty((t.size, 4))
    for i, si in enumerate(s):
        R = small_rotation(amp * si * v["hub"][3:])
        pos[i] = O - R @ O + amp * si * v["hub"][:3]
        quat[i] = quaternion_xyzw(R)
    tracks = [Track(("spacecraft",), t, positions_m=pos, quaternions=quat)]
    for a in sc.joints:
        if a.name in v["theta"]:
            q = np.array([quaternion_xyzw(axis_angle_matrix(a.connection.axis, a.connection.angle_rad
                                                            + amp * si * v["theta"][a.name])) for si in s])
            tracks.append(Track(("spacecraft", a.name, "joint"), t, positions_m=np.zeros((t.size, 3)), quaternions=q))
    for n in disp:
        tracks.append(Track(("spacecraft", n, "joint", "body"), t, influences=s[None]))
    f = float(modes.frequencies_hz[k - 1])
    notes = notes + n2 + [
        f"coupled mode {k} at {f:.6g} Hz (joints {modes.joints}) shown with a display period of "
        f"{MODE_PERIOD_S:g} s; largest displacement drawn {scale * size:.3g} m ({scale:g} of the size "
        f"{size:.3g} m; hub rotation drawn exactly, deformation linear); colour: displacement magnitude"]
    return Scene(f"{sc.name}: coupled mode {k}, {f:.6g} Hz (joints {modes.joints})", tuple(items),
                 tuple(transforms), tuple(tracks), _camera(lo, hi),
                 tuple((f"mode {i}", fr) for i, fr in modes.table()), tuple(notes), MODE_PERIOD_S, k)
