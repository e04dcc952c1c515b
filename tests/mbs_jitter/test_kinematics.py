"""Kinematic models and the tilt parametrisation (Sanfedino et al. 2017, Eq. 5-6)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from mbs_jitter.kinematics import (angle_from_tau, axis_angle_matrix, cos_sin_from_tau, rotation_about_y,
                                   tau_from_angle, transport)

vec = st.lists(st.floats(-10, 10, allow_nan=False), min_size=3, max_size=3).map(np.array)


@settings(max_examples=50, deadline=None)
@given(B=vec, P=vec, a=vec, wd=vec)
def test_transport_is_rigid_body_kinematics(B, P, a, wd):
    """a_P = a_B + w_dot x (P - B), and power is invariant: motion . wrench at B == at P."""
    tau = transport(B, P)
    out = tau @ np.concatenate([a, wd])
    np.testing.assert_allclose(out[:3], a + np.cross(wd, P - B), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(out[3:], wd, rtol=0, atol=0)
    wrench_P = np.concatenate([a[::-1], wd[::-1]])  # any wrench at P
    wrench_B = tau.T @ wrench_P
    np.testing.assert_allclose(wrench_B[3:], wrench_P[3:] + np.cross(P - B, wrench_P[:3]), rtol=1e-12, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(theta=st.floats(-np.pi + 1e-9, np.pi, allow_nan=False))
def test_rational_cos_sin_of_tau(theta):
    """Eq. (6): cos and sin of theta are rational in tau = tan(theta/4), tau in ]-1, 1]."""
    tau = tau_from_angle(theta)
    assert -1.0 < tau <= 1.0
    c, s = cos_sin_from_tau(tau)
    np.testing.assert_allclose([c, s], [np.cos(theta), np.sin(theta)], rtol=0, atol=1e-12)
    np.testing.assert_allclose(angle_from_tau(tau), theta, rtol=0, atol=1e-9)


def test_tau_covers_the_whole_revolution():
    assert tau_from_angle(np.pi) == 1.0 or abs(tau_from_angle(np.pi) - 1.0) < 1e-15
    assert abs(tau_from_angle(-np.pi + 1e-12) + 1.0) < 1e-9
    assert abs(tau_from_angle(2 * np.pi + 0.3) - tau_from_angle(0.3)) < 1e-14


def test_paper_rotation_matrix():
    """Eq. (5): T_ab = [[c, 0, -s], [0, 1, 0], [s, 0, c]] is the transpose of T_ba."""
    t = 0.7
    c, s = np.cos(t), np.sin(t)
    np.testing.assert_allclose(rotation_about_y(t).T, [[c, 0, -s], [0, 1, 0], [s, 0, c]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(axis_angle_matrix([0, 1, 0], t), rotation_about_y(t), rtol=0, atol=1e-15)
