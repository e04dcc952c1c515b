"""Scenes: transforms at the tilt, mode amplitude and colours, coupled-mode tracks."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from mbs_jitter.viewer import (ViewerError, appendage_mode_scene, appendage_modes, coupled_mode_scene, coupled_modes,
                               spacecraft_scene)
from mbs_jitter.viewer.scene import MODE_PERIOD_S, LinesItem, MeshItem, quaternion_xyzw, small_rotation
from viewer_helpers import plate_wing, small_spacecraft


def _quat_matrix(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3))
def test_quaternion_round_trip(rot):
    # the standard unit-quaternion rotation matrix (x, y, z, w) gives back the rotation
    R = small_rotation(rot)
    np.testing.assert_allclose(_quat_matrix(quaternion_xyzw(R)), R, rtol=0, atol=1e-12)


def _world(scene, path):
    """Compose the fixed transforms from the root to ``path``."""
    T = np.eye(4)
    tr = dict((tuple(p), M) for p, M in scene.transforms)
    for i in range(1, len(path) + 1):
        T = T @ tr.get(tuple(path[:i]), np.eye(4))
    return T


@pytest.mark.parametrize("tilt_deg", [0.0, 40.0, -120.0])
def test_appendage_vertices_placed_at_the_tilt(tilt_deg):
    sc = small_spacecraft(np.deg2rad(tilt_deg))
    scene = spacecraft_scene(sc, frames=True, drive_axes=True)
    for a in sc.appendages:
        item = next(i for i in scene.items if i.path == ("spacecraft", a.name, "joint", "body"))
        T = _world(scene, item.path)
        got = item.vertices_m @ T[:3, :3].T + T[:3, 3]
        # Appendage.frame_rotation: T_ba(theta) = T_ba(0) R(axis, theta), point = P + T_ba r
        want = np.asarray(a.attachment_m) + item.vertices_m @ a.frame_rotation().T
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    assert ("spacecraft", "north_wing", "drive_axis") in [i.path for i in scene.items]
    assert any(isinstance(i, LinesItem) and i.path[-1] == "frame" for i in scene.items)


def test_mode_amplitude_and_colours():
    modes = appendage_modes(plate_wing("w"))
    scene = appendage_mode_scene(modes, 2, scale=0.1)
    mesh = next(i for i in scene.items if isinstance(i, MeshItem))
    disp = np.linalg.norm(mesh.morphs[0], axis=1)
    # largest displacement drawn = scale x size of the plate (its 4 m span)
    np.testing.assert_allclose(disp.max(), 0.1 * 4.0, rtol=1e-12, atol=0)
    # colour: red where the displacement is largest (the tip), blue at the clamped root
    tip, root = np.argmax(disp), np.argmin(mesh.vertices_m[:, 1])
    np.testing.assert_allclose(mesh.colours[tip], [1, 0, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(mesh.colours[root], [0, 0, 1], rtol=0, atol=1e-12)
    tr = scene.tracks[0]
    # one period of a sine, ending where it starts
    np.testing.assert_allclose(tr.times_s[-1], MODE_PERIOD_S, rtol=1e-15, atol=0)
    np.testing.assert_allclose(tr.influences[0, [0, -1]], [0.0, 0.0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.max(tr.influences), 1.0, rtol=1e-2, atol=0)
    assert scene.shown_mode == 2 and len(scene.modes) == 3


def test_bad_mode_and_scale_are_refused():
    modes = appendage_modes(plate_wing("w"))
    with pytest.raises(ViewerError, match="mode 4 outside 1..3"):
        appendage_mode_scene(modes, 4)
    with pytest.raises(ViewerError, match="amplitude scale"):
        appendage_mode_scene(modes, 1, scale=0.0)


@pytest.mark.parametrize("joints", ["locked", "free"])
def test_coupled_mode_tracks_follow_the_eigenvector(joints):
    sc = small_spacecraft(0.2)
    cm = coupled_modes(sc, joints)
    k = 1
    scene = coupled_mode_scene(cm, k, scale=0.05)
    hub = next(t for t in scene.tracks if t.path == ("spacecraft",))
    v = cm.mode(k)
    i_peak = int(np.argmax(np.sin(2 * np.pi * hub.times_s / MODE_PERIOD_S)))
    s = np.sin(2 * np.pi * hub.times_s[i_peak] / MODE_PERIOD_S)
    # the morph of each wing is amp * sum_i eta_i phi_i: recover amp from it, then the hub rotation
    mesh = next(i for i in scene.items if i.path == ("spacecraft", "north_wing", "joint", "body"))
    defo = sc.appendage("north_wing").modal.shapes.phi
    ref = np.tensordot(v["eta"]["north_wing"], defo, axes=1)
    amp = np.linalg.norm(mesh.morphs[0]) / np.linalg.norm(ref)
    np.testing.assert_allclose(mesh.morphs[0], amp * ref, rtol=1e-9, atol=1e-15)
    R = small_rotation(amp * s * v["hub"][3:])
    np.testing.assert_allclose(_quat_matrix(hub.quaternions[i_peak]), R, rtol=0, atol=1e-12)
    O = cm.point_m
    np.testing.assert_allclose(hub.positions_m[i_peak], O - R @ O + amp * s * v["hub"][:3], rtol=0, atol=1e-12)
    joint_tracks = [t for t in scene.tracks if t.path[-1] == "joint"]
    assert len(joint_tracks) == (2 if joints == "free" else 0)
