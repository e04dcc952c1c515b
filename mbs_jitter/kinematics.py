"""Kinematic models and frame rotations of the SDT-style assembly.

Conventions (Sanfedino et al. 2017, Section 1):

- A 6-DOF motion is ``[a ; w_dot]`` (linear acceleration of a point, angular acceleration),
  a wrench is ``[F ; T]`` (force, torque about a point).
- ``transport(p_from, p_to)`` is the kinematic model tau that moves a motion from point
  ``p_from`` to point ``p_to``: ``[a_to ; w_dot] = tau [a_from ; w_dot]``, and its transpose
  moves a wrench back from ``p_to`` to ``p_from``: ``[F ; T_from] = tau^T [F ; T_to]``.
  With the paper's notation, ``tau_PB = transport(B, P) = [[I, skew(B - P)], [0, I]]``.
- ``T_ba`` (3x3) maps the coordinates of a vector in Ra to its coordinates in Rb.
"""

from __future__ import annotations

import numpy as np

from structures.hybrid import skew

__all__ = [
    "skew",
    "transport",
    "rotation6",
    "axis_angle_matrix",
    "rotation_about_y",
    "tau_from_angle",
    "angle_from_tau",
    "cos_sin_from_tau",
    "is_rotation",
]


def transport(p_from, p_to) -> np.ndarray:
    """Kinematic model (6x6) moving a motion from ``p_from`` to ``p_to`` (same frame).

    ``a_to = a_from + w_dot x (p_to - p_from) = a_from + skew(p_from - p_to) w_dot``.

    Parameters
    ----------
    p_from : array_like, shape (3,)
        the point the motion is given at, m.
    p_to : array_like, shape (3,)
        the point it is moved to, m.

    Returns
    -------
    ndarray, shape (6, 6)
        the kinematic model.
    """
    d = np.asarray(p_from, float).reshape(3) - np.asarray(p_to, float).reshape(3)
    tau = np.eye(6)
    tau[:3, 3:] = skew(d)
    return tau


def rotation6(T) -> np.ndarray:
    """6x6 block rotation ``diag(T, T)``.

    Parameters
    ----------
    T : array_like, shape (3, 3)
        the rotation.

    Returns
    -------
    ndarray, shape (6, 6)
        ``diag(T, T)``.
    """
    T = np.asarray(T, float).reshape(3, 3)
    out = np.zeros((6, 6))
    out[:3, :3] = T
    out[3:, 3:] = T
    return out


def is_rotation(T, atol: float = 1e-9) -> bool:
    """True when ``T`` is a proper rotation matrix (orthonormal, determinant +1).

    Parameters
    ----------
    T : array_like, shape (3, 3)
        the matrix.
    atol : float, optional
        absolute tolerance on ``T T^T = I``.

    Returns
    -------
    bool
        whether ``T`` is a proper rotation.
    """
    T = np.asarray(T, float)
    return T.shape == (3, 3) and np.allclose(T @ T.T, np.eye(3), atol=atol) and np.linalg.det(T) > 0


def axis_angle_matrix(axis, angle_rad: float) -> np.ndarray:
    """Rotation matrix of a rotation by ``angle_rad`` about the unit ``axis`` (Rodrigues).

    Maps the coordinates in the rotated frame to the coordinates in the fixed frame.

    Parameters
    ----------
    axis : array_like, shape (3,)
        the unit rotation axis.
    angle_rad : float
        the rotation angle, rad.

    Returns
    -------
    ndarray, shape (3, 3)
        the rotation matrix.
    """
    k = np.asarray(axis, float).reshape(3)
    n = np.linalg.norm(k)
    if n == 0.0:
        raise ValueError("rotation axis must be non-zero")
    k = k / n
    K = skew(k)
    return np.eye(3) + np.sin(angle_rad) * K + (1.0 - np.cos(angle_rad)) * (K @ K)


def rotation_about_y(angle_rad: float) -> np.ndarray:
    """The paper's Eq. (5): ``T_ab`` for a rotation ``theta`` about y_a, i.e. ``R_y(theta)^T``.

    Returned is ``T_ba = R_y(theta)`` (Ra coordinates to Rb coordinates), so that
    ``T_ab = T_ba^T = [[c, 0, -s], [0, 1, 0], [s, 0, c]]`` as printed in the paper.

    Parameters
    ----------
    angle_rad : float
        theta, rad.

    Returns
    -------
    ndarray, shape (3, 3)
        ``T_ba = R_y(theta)``.
    """
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def tau_from_angle(theta_rad: float) -> float:
    """``tau = tan(theta / 4)``, with theta wrapped to ]-pi, pi] so that tau is in ]-1, 1].

    Parameters
    ----------
    theta_rad : float
        theta, rad.

    Returns
    -------
    float
        tau, in ]-1, 1].
    """
    t = float(np.mod(theta_rad + np.pi, 2.0 * np.pi) - np.pi)
    if t == -np.pi:
        t = np.pi
    return float(np.tan(t / 4.0))


def angle_from_tau(tau: float) -> float:
    """Inverse of :func:`tau_from_angle` on ]-1, 1].

    Parameters
    ----------
    tau : float
        ``tan(theta / 4)``, in ]-1, 1].

    Returns
    -------
    float
        theta = 4 atan(tau), rad, in ]-pi, pi].
    """
    return float(4.0 * np.arctan(tau))


def cos_sin_from_tau(tau: float) -> tuple[float, float]:
    """The paper's Eq. (6): rational cos and sin of theta in tau = tan(theta/4).

    Parameters
    ----------
    tau : float
        ``tan(theta / 4)``.

    Returns
    -------
    cos_theta : float
        cos(theta).
    sin_theta : float
        sin(theta).
    """
    t2 = tau * tau
    den = (1.0 + t2) ** 2
    return ((1.0 + t2) ** 2 - 8.0 * t2) / den, 4.0 * tau * (1.0 - t2) / den
