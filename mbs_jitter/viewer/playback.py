"""Playback of a saved simulation result on the spacecraft scene.

A result is an :class:`xarray.Dataset` (saved to netCDF/HDF5 by the budget and the Exudyn
runs) with a coordinate ``time`` and any of these variables, each a function of ``time``
only; an appendage or joint absent from the result stays at rest:

=========================  =======  ==================================================
variable                   units    meaning
=========================  =======  ==================================================
``time``                   s        time (strictly increasing)
``att_x``, ``att_y``,      rad      small-angle hub attitude about the hub axes x_b, y_b,
``att_z``                           z_b (rotation vector of Rb from its initial pose)
``pos_x``, ``pos_y``,      m        hub (point B) translation, optional
``pos_z``
``theta_<joint>``          rad      joint angle of appendage ``<joint>`` from its tilt in
                                    the scene (the linear model's ``theta_<joint>``; an
                                    absolute angle must be given minus the tilt)
``<appendage>_eta<i>``     kg^1/2 m modal coordinate i (from 1) of the appendage's
                                    cantilever modes (mass-normalised, as the linear
                                    model's states ``<appendage>_eta<i>``)
=========================  =======  ==================================================

The stacked layout of the Exudyn runs (:mod:`mbs_jitter.hifi`) is read too: ``theta`` on
``(time, joint)`` with the joint names as the ``joint`` coordinate, and ``eta`` on
``(time, mode)`` with the names ``<appendage>_eta<i>`` as the ``mode`` coordinate.

A ``units`` attribute, when present, must be the one above (``rad``, ``s``, ``m``; any for
the modal coordinates). The history is resampled (linear interpolation) onto at most
``max_frames`` instants evenly spaced in time; ``time_scale`` is display seconds per
simulated second (2 = twice slower than real time); ``magnification`` multiplies the
deformations and ``attitude_magnification`` the hub attitude and translation (joint angles
are shown as they are).
"""

from __future__ import annotations

import re

import numpy as np

from mbs_jitter.config.limits import MAX_BENCH_VALUE, MAX_RESULT_BYTES
from mbs_jitter.kinematics import axis_angle_matrix
from mbs_jitter.spacecraft import Spacecraft
from mbs_jitter.viewer.geometry import DEFAULT_MAX_TRIANGLES, ViewerError, displacement_colours
from mbs_jitter.viewer.scene import (MAX_MORPH_TARGETS, Scene, Track, _camera, _meshes, _spacecraft_nodes,
                                     quaternion_xyzw, small_rotation)

__all__ = ["ATTITUDE_VARS", "POSITION_VARS", "DEFAULT_MAX_FRAMES", "playback_scene", "read_result"]

ATTITUDE_VARS = ("att_x", "att_y", "att_z")
POSITION_VARS = ("pos_x", "pos_y", "pos_z")
DEFAULT_MAX_FRAMES = 600
_ETA = re.compile(r"^(?P<app>.+)_eta(?P<i>[1-9][0-9]*)$")


def read_result(path):
    """Open a saved result as an xarray Dataset, loaded in memory.

    Parameters
    ----------
    path : str or Path
        netCDF / HDF5 file.

    Returns
    -------
    xarray.Dataset
        the result (the file is closed).
    """
    import xarray as xr

    from mbs_io import InputFileError, check_input_file

    try:
        check_input_file(path, what="result")
    except InputFileError as exc:
        raise ViewerError(str(exc)) from None
    try:
        # times as written: a "seconds since <date>" axis stays numbers with its units, so it is
        # refused below instead of being decoded to dates and played as nanoseconds
        # sized before anything is read: no index either (an index coordinate is read at opening)
        with xr.open_dataset(path, decode_times=False, decode_timedelta=False, create_default_indexes=False) as lazy:
            _check_size(path, lazy)
        with xr.open_dataset(path, decode_times=False, decode_timedelta=False) as ds:
            ds = ds.load()
    except ViewerError:
        raise
    except (OSError, ValueError) as exc:
        raise ViewerError(f"{path}: cannot read the result: {exc}") from None
    # the project's own result files carry what they rest on and every variable's units (mbs_io.write_netcdf)
    if not any(str(k).startswith("assumptions") for k in ds.attrs):
        found = ", ".join(sorted(map(str, ds.data_vars))[:8]) or "no variables"
        raise ViewerError(f"{path}: not a result file of mbs-jitter (no 'assumptions' attribute; it holds {found})")
    no_units = sorted(str(v) for v in ds.data_vars if "units" not in ds[v].attrs)
    if no_units:
        raise ViewerError(f"{path}: not a result file of mbs-jitter (variables without units: "
                          f"{', '.join(no_units[:8])})")
    return ds


def _check_size(path, ds) -> None:
    """Refuse a result whose variables, decoded, exceed :data:`MAX_RESULT_BYTES`, before reading
    any (a compressed file of a few kB can hold a variable of many GB)."""
    sizes = {str(k): int(v.nbytes) for k, v in ds.variables.items()}
    total = sum(sizes.values())
    if total > MAX_RESULT_BYTES:
        big = max(sizes, key=lambda k: sizes[k])
        raise ViewerError(f"{path}: the result's variables hold {total} bytes decoded (the largest, {big!r}, "
                          f"{sizes[big]} bytes on {ds[big].dims}): at most {MAX_RESULT_BYTES} bytes are played back")


def _units_ok(ds, name: str, want: str) -> None:
    u = ds[name].attrs.get("units")
    if u is not None and str(u) != want:
        raise ViewerError(f"result variable {name!r} has units {u!r}, expected {want!r}")


def _series(ds, name: str) -> np.ndarray:
    da = ds[name]
    if da.dims != ("time",):
        raise ViewerError(f"result variable {name!r} has dimensions {da.dims}, expected ('time',)")
    if da.dtype.kind not in "iuf":
        raise ViewerError(f"result variable {name!r} holds {da.dtype} values, not numbers")
    v = np.asarray(da.values, float)
    if not np.all(np.isfinite(v)):
        raise ViewerError(f"result variable {name!r} has non-finite values")
    if np.any(np.abs(v) > MAX_BENCH_VALUE):
        k = int(np.argmax(np.abs(v)))
        raise ViewerError(f"result variable {name!r} holds {float(v[k]):g} at time index {k}: beyond "
                          f"{MAX_BENCH_VALUE:g} in magnitude (the scene squares and sums the values)")
    return v


def _flatten(ds):
    """The stacked layout (``theta`` on (time, joint), ``eta`` on (time, mode)) as flat variables."""
    out = ds
    for var, dim, fmt in (("theta", "joint", "theta_{}"), ("eta", "mode", "{}")):
        if var in ds.data_vars and ds[var].dims == ("time", dim):
            da = ds[var]
            flat = {fmt.format(str(c)): da.sel({dim: c}, drop=True).assign_attrs(da.attrs) for c in ds[dim].values}
            out = out.drop_vars(var).assign(flat)
    return out


def _history(sc: Spacecraft, ds):
    """The played-back histories of a result; an error names the result's file."""
    try:
        return _read_history(sc, ds)
    except ViewerError as exc:
        source = ds.encoding.get("source")
        if source:
            raise ViewerError(f"{source}: {exc}") from None
        raise


def _read_history(sc: Spacecraft, ds):
    ds = _flatten(ds)
    if "time" not in ds.coords and "time" not in ds:
        raise ViewerError("the result has no 'time' coordinate")
    if ds["time"].dtype.kind not in "iuf":
        raise ViewerError(f"result 'time' holds {ds['time'].dtype} values, expected seconds (s)")
    if str(ds["time"].attrs.get("units", "s")) != "s":
        raise ViewerError(f"result 'time' has units {ds['time'].attrs.get('units')!r}, expected 's' (seconds from "
                          "the start of the run)")
    t = np.asarray(ds["time"].values, float).reshape(-1)
    if t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0.0):
        raise ViewerError("result 'time' must hold at least 2 finite, strictly increasing values (s)")
    names = {a.name: a for a in sc.appendages}
    joints = {a.name for a in sc.joints}
    att = np.zeros((t.size, 3))
    pos = np.zeros((t.size, 3))
    theta: dict[str, np.ndarray] = {}
    eta: dict[str, np.ndarray] = {}
    used = []
    for k, n in enumerate(ATTITUDE_VARS):
        if n in ds:
            _units_ok(ds, n, "rad")
            att[:, k] = _series(ds, n)
            used.append(n)
    for k, n in enumerate(POSITION_VARS):
        if n in ds:
            _units_ok(ds, n, "m")
            pos[:, k] = _series(ds, n)
            used.append(n)
    for n in ds.data_vars:
        n = str(n)
        if n.startswith("theta_") and not n.startswith("thetad"):
            j = n[len("theta_"):]
            if j not in joints:
                raise ViewerError(f"result variable {n!r}: {j!r} is not a revolute joint of the spacecraft "
                                  f"(joints: {sorted(joints)})")
            _units_ok(ds, n, "rad")
            theta[j] = _series(ds, n)
            used.append(n)
        m = _ETA.match(n)
        if m:
            app, i = m.group("app"), int(m.group("i"))
            if app not in names:
                raise ViewerError(f"result variable {n!r}: no appendage {app!r} (have {sorted(names)})")
            N = names[app].modal.n_modes
            if i > N:
                raise ViewerError(f"result variable {n!r}: appendage {app!r} has {N} modes")
            eta.setdefault(app, np.zeros((t.size, N)))[:, i - 1] = _series(ds, n)
            used.append(n)
    if not used:
        raise ViewerError("the result has none of the variables the viewer plays back "
                          "(att_x/y/z, pos_x/y/z, theta_<joint>, <appendage>_eta<i>)")
    return t, att, pos, theta, eta, used


def _compress(eta: np.ndarray, shapes: np.ndarray, k_max: int):
    """Leading singular components of the deformation history ``D(t) = sum_i eta_i(t) phi_i``.

    ``eta`` (T, N), ``shapes`` (N, n, 3). With ``Phi^T = Q R`` (thin QR, Q: 3n x N), the SVD of the
    small ``eta R^T = U s W^T`` gives that of ``D = U s (Q W)^T``. Returns targets (k, n, 3),
    influences (k, T) in [-1, 1] and the share of the squared norm kept.
    """
    T = eta.shape[0]
    N, n, _ = shapes.shape
    Q, R = np.linalg.qr(shapes.reshape(N, 3 * n).T)
    U, s, W = np.linalg.svd(eta @ R.T, full_matrices=False)
    total = float(np.sum(s**2))
    if total == 0.0:
        return np.zeros((0, n, 3)), np.zeros((0, T)), 1.0
    k = min(k_max, int(np.count_nonzero(s > s[0] * 1e-9)))
    Vt = (Q @ W.T).T[:k]
    scale = np.max(np.abs(U[:, :k]), axis=0)
    targets = (s[:k, None] * scale[:, None] * Vt).reshape(k, n, 3)
    influences = (U[:, :k] / scale).T
    return targets, influences, float(np.sum(s[:k] ** 2) / total)


def playback_scene(sc: Spacecraft, ds, *, time_scale: float = 1.0, magnification: float = 1.0,
                   attitude_magnification: float = 1.0, max_frames: int = DEFAULT_MAX_FRAMES,
                   frames: bool = False, drive_axes: bool = False,
                   max_triangles: int = DEFAULT_MAX_TRIANGLES) -> Scene:
    """The spacecraft moving as a saved result says (see the module docstring).

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft the result belongs to (its tilts are the joints' zero).
    ds : xarray.Dataset
        the result.
    time_scale : float, optional
        display seconds per simulated second, > 0.
    magnification : float, optional
        factor on the deformations, > 0.
    attitude_magnification : float, optional
        factor on the hub attitude and translation, > 0.
    max_frames : int, optional
        largest number of animation frames (>= 2).
    frames, drive_axes : bool, optional
        as :func:`mbs_jitter.viewer.scene.spacecraft_scene`.
    max_triangles : int, optional
        as :func:`mbs_jitter.viewer.scene.spacecraft_scene`.

    Returns
    -------
    Scene
        Scene with the hub, joint and deformation tracks; its notes list the variables played
        back, the resampling and the share of the deformation the morph targets carry.
    """
    for label, val in (("time_scale", time_scale), ("magnification", magnification),
                       ("attitude_magnification", attitude_magnification)):
        if not np.isfinite(val) or val <= 0.0:
            raise ViewerError(f"{label} = {val!r} must be a finite number > 0")
    if not isinstance(max_frames, (int, np.integer)) or max_frames < 2:
        raise ViewerError(f"max_frames = {max_frames!r} must be an integer >= 2")
    t, att, pos, theta, eta, used = _history(sc, ds)
    notes = [f"result variables played back: {', '.join(used)}"]
    nf = min(max_frames, t.size)
    tf = np.linspace(t[0], t[-1], nf)
    if nf < t.size:
        notes.append(f"history of {t.size} samples resampled to {nf} frames (linear interpolation)")

    def rs(x):
        return np.stack([np.interp(tf, t, x[:, j]) for j in range(x.shape[1])], axis=1)

    att, pos = rs(att), rs(pos)
    theta = {k: np.interp(tf, t, v) for k, v in theta.items()}
    eta = {k: rs(v) for k, v in eta.items()}
    meshes, n1 = _meshes(sc, max_triangles)
    notes += n1
    morphs, colours, influences = {}, {}, {}
    for name, e in eta.items():
        m = meshes.get(name)
        if m is None:
            continue
        targets, w, share = _compress(magnification * e, m.shapes, MAX_MORPH_TARGETS)
        morphs[name], influences[name] = targets, w
        # colour: the largest displacement of each vertex over the frames
        top = np.zeros(m.vertices_m.shape[0])
        for chunk in np.array_split(np.arange(e.shape[0]), max(1, e.shape[0] // 50)):
            D = magnification * np.einsum("ti,inc->tnc", e[chunk], m.shapes)
            top = np.maximum(top, np.max(np.linalg.norm(D, axis=2), axis=0))
        colours[name] = displacement_colours(top)
        if targets.shape[0] < e.shape[1]:
            notes.append(f"{name}: deformation history drawn with {targets.shape[0]} shapes (leading singular "
                         f"vectors) carrying {100.0 * share:.6g} % of its squared norm")
    for name, m in meshes.items():
        if m is not None and name not in colours:
            colours[name] = displacement_colours(np.zeros(m.vertices_m.shape[0]))
    items, transforms, n2, (lo, hi) = _spacecraft_nodes(sc, meshes, frames=frames, drive_axes=drive_axes,
                                                        morphs=morphs, colours=colours)
    notes += n2
    times = (tf - tf[0]) * time_scale
    quat = np.array([quaternion_xyzw(small_rotation(attitude_magnification * a)) for a in att])
    tracks = [Track(("spacecraft",), times, positions_m=attitude_magnification * pos, quaternions=quat)]
    for a in sc.joints:
        if a.name in theta:
            q = np.array([quaternion_xyzw(axis_angle_matrix(a.connection.axis, a.connection.angle_rad + th))
                          for th in theta[a.name]])
            tracks.append(Track(("spacecraft", a.name, "joint"), times, positions_m=np.zeros((nf, 3)), quaternions=q))
    for name, w in influences.items():
        if w.shape[0]:
            tracks.append(Track(("spacecraft", name, "joint", "body"), times, influences=w))
    notes.append(f"time scale {time_scale:g} display s per simulated s; deformation x{magnification:g}; "
                 f"hub attitude and translation x{attitude_magnification:g}; joint angles true; colour: largest "
                 "deformation over the history")
    dur = float(times[-1])
    return Scene(f"{sc.name}: playback of {t[-1] - t[0]:.6g} s", tuple(items), tuple(transforms), tuple(tracks),
                 _camera(lo, hi), (), tuple(notes), dur)
