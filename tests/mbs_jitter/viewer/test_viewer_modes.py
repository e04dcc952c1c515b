"""Coupled spacecraft modes: checked against the project's independent frequency computation."""

from __future__ import annotations

import numpy as np
import pytest

from mbs_jitter.hybrid_assembly import flexible_frequencies_hz, hybrid_matrices
from mbs_jitter.viewer import ViewerError, appendage_modes, coupled_modes
from viewer_helpers import plate_wing, rigid_spacecraft, small_spacecraft


@pytest.mark.parametrize("joints", ["locked", "free"])
@pytest.mark.parametrize("tilt_deg", [0.0, 35.0])
def test_coupled_frequencies_match_the_condensed_eigenproblem(joints, tilt_deg):
    # flexible_frequencies_hz condenses the rigid coordinates (eigvals of M^-1_ee K_ee): an
    # independent route to the same undamped frequencies as eigh(K, M) here
    sc = small_spacecraft(np.deg2rad(tilt_deg))
    cm = coupled_modes(sc, joints)
    ref = flexible_frequencies_hz(sc, locked=(joints == "locked"))
    np.testing.assert_allclose(cm.frequencies_hz, ref, rtol=1e-9, atol=0)
    assert cm.n_modes == sc.n_modes


def test_coupled_vectors_mass_normalised_and_orthogonal():
    sc = small_spacecraft(0.3)
    cm = coupled_modes(sc, "free")
    H = hybrid_matrices(cm.spacecraft)
    V = cm.vectors
    # v^T M v = I and v^T K v = diag(omega^2) (definition of mass-normalised modes)
    np.testing.assert_allclose(V.T @ H.M @ V, np.eye(cm.n_modes), rtol=0, atol=1e-10)
    w2 = (2 * np.pi * cm.frequencies_hz) ** 2
    np.testing.assert_allclose(V.T @ H.K @ V, np.diag(w2), rtol=0, atol=1e-8 * w2.max())


def test_mode_coordinates_by_name():
    sc = small_spacecraft()
    cm = coupled_modes(sc, "free")
    m = cm.mode(1)
    assert m["hub"].shape == (6,)
    assert set(m["theta"]) == {"north_wing", "south_wing"}
    assert {k: v.shape for k, v in m["eta"].items()} == {"north_wing": (3,), "south_wing": (3,)}
    idx = cm.coordinates.index("south_wing_eta2")
    np.testing.assert_allclose(m["eta"]["south_wing"][1], cm.vectors[idx, 0], rtol=0, atol=0)
    with pytest.raises(ViewerError, match="outside 1..6"):
        cm.mode(7)


def test_locked_has_no_joint_coordinates_and_rigid_attachment_works():
    cm = coupled_modes(small_spacecraft(), "locked")
    assert not any(c.startswith("theta_") for c in cm.coordinates)
    assert coupled_modes(rigid_spacecraft()).n_modes == 3
    with pytest.raises(ViewerError, match="'locked' or 'free'"):
        coupled_modes(small_spacecraft(), "loose")


def test_appendage_mode_frequencies():
    w = plate_wing("w")
    m = appendage_modes(w)
    np.testing.assert_allclose(m.frequencies_hz, w.omega_rad_s / (2 * np.pi), rtol=1e-15, atol=0)
    assert m.table()[0] == (1, pytest.approx(0.5, rel=1e-15))
