"""Compiled reads of the run's pre-step: hub attitude and rate, joint angles, rates and accelerations.

Plain numba functions on arrays (no engine, plotting or configuration imports). They take the
system's second-order coordinates and their first and second time derivatives (Exudyn gives
them in three calls instead of nine output calls) and the nodes' Euler parameters:

- rotation matrix ``A(p)`` (body to global), ``omega = G(p) p'`` global,
  ``omega_local = G_local(p) p'`` and ``alpha = G(p) p''`` (``G' p' = 0`` for Euler parameters);
- hub attitude: Tait-Bryan xyz angles of ``A`` (``A = R_x(a) R_y(b) R_z(c)``), the convention of
  Exudyn's ``OutputVariableType.Rotation``;
- joint angle: the rotation about z of ``(A_h R0)^T (A_w Rj)`` (the revolute joint's marker frames),
  rate and acceleration about the joint axis ``A_h R0 e_z`` from the global angular rates.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["read_state", "replay_loop"]


@njit(cache=True)
def _ep_matrix(e0, e1, e2, e3, A):
    A[0, 0] = e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3
    A[0, 1] = 2.0 * (e1 * e2 - e0 * e3)
    A[0, 2] = 2.0 * (e1 * e3 + e0 * e2)
    A[1, 0] = 2.0 * (e1 * e2 + e0 * e3)
    A[1, 1] = e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3
    A[1, 2] = 2.0 * (e2 * e3 - e0 * e1)
    A[2, 0] = 2.0 * (e1 * e3 - e0 * e2)
    A[2, 1] = 2.0 * (e2 * e3 + e0 * e1)
    A[2, 2] = e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3


@njit(cache=True)
def _g_global(e0, e1, e2, e3, d0, d1, d2, d3, out):
    # G = 2 [-e, e0 I + skew(e)]
    out[0] = 2.0 * (-e1 * d0 + e0 * d1 - e3 * d2 + e2 * d3)
    out[1] = 2.0 * (-e2 * d0 + e3 * d1 + e0 * d2 - e1 * d3)
    out[2] = 2.0 * (-e3 * d0 - e2 * d1 + e1 * d2 + e0 * d3)


@njit(cache=True)
def _g_local(e0, e1, e2, e3, d0, d1, d2, d3, out):
    # G_local = 2 [-e, e0 I - skew(e)]
    out[0] = 2.0 * (-e1 * d0 + e0 * d1 + e3 * d2 - e2 * d3)
    out[1] = 2.0 * (-e2 * d0 - e3 * d1 + e0 * d2 + e1 * d3)
    out[2] = 2.0 * (-e3 * d0 + e2 * d1 - e1 * d2 + e0 * d3)


@njit(cache=True)
def read_state(q, qd, qdd, qref, i_hub, i_wings, R0s, Rjs, att, rate, theta, thetad, thetadd):
    """Fill the pre-step readings from the coordinates.

    Parameters
    ----------
    q, qd, qdd : (n,) second-order coordinates (displacements from ``qref``) and their rates.
    qref : (n,) reference coordinates.
    i_hub : index of the hub's first Euler parameter.
    i_wings : (n_j,) indices of each wing frame's first Euler parameter.
    R0s, Rjs : (n_j, 3, 3) the joint frame in the hub frame and in the wing frame.
    att, rate : (3,) out: hub Tait-Bryan xyz angles [rad], body-frame rate [rad/s].
    theta, thetad, thetadd : (n_j,) out: joint angle [rad], rate [rad/s], acceleration [rad/s^2].
    """
    Ah = np.empty((3, 3))
    Aw = np.empty((3, 3))
    wh = np.empty(3)
    ww = np.empty(3)
    ah = np.empty(3)
    aw = np.empty(3)
    i = i_hub
    h0, h1, h2, h3 = qref[i] + q[i], qref[i + 1] + q[i + 1], qref[i + 2] + q[i + 2], qref[i + 3] + q[i + 3]
    _ep_matrix(h0, h1, h2, h3, Ah)
    att[0] = math.atan2(-Ah[1, 2], Ah[2, 2])
    att[1] = math.asin(max(-1.0, min(1.0, Ah[0, 2])))
    att[2] = math.atan2(-Ah[0, 1], Ah[0, 0])
    _g_local(h0, h1, h2, h3, qd[i], qd[i + 1], qd[i + 2], qd[i + 3], rate)
    _g_global(h0, h1, h2, h3, qd[i], qd[i + 1], qd[i + 2], qd[i + 3], wh)
    _g_global(h0, h1, h2, h3, qdd[i], qdd[i + 1], qdd[i + 2], qdd[i + 3], ah)
    for k in range(i_wings.shape[0]):
        i = i_wings[k]
        w0, w1, w2, w3 = qref[i] + q[i], qref[i + 1] + q[i + 1], qref[i + 2] + q[i + 2], qref[i + 3] + q[i + 3]
        _ep_matrix(w0, w1, w2, w3, Aw)
        _g_global(w0, w1, w2, w3, qd[i], qd[i + 1], qd[i + 2], qd[i + 3], ww)
        _g_global(w0, w1, w2, w3, qdd[i], qdd[i + 1], qdd[i + 2], qdd[i + 3], aw)
        # F0 = Ah R0 (joint frame on the hub), F1 = Aw Rj (on the wing), R = F0^T F1: only R[0, 0], R[1, 0]
        # and the axis F0[:, 2] are needed (explicit sums: no temporaries, no BLAS call for 3 x 3 products)
        R0 = R0s[k]
        Rj = Rjs[k]
        f00 = Ah[0, 0] * R0[0, 0] + Ah[0, 1] * R0[1, 0] + Ah[0, 2] * R0[2, 0]
        f10 = Ah[1, 0] * R0[0, 0] + Ah[1, 1] * R0[1, 0] + Ah[1, 2] * R0[2, 0]
        f20 = Ah[2, 0] * R0[0, 0] + Ah[2, 1] * R0[1, 0] + Ah[2, 2] * R0[2, 0]
        f01 = Ah[0, 0] * R0[0, 1] + Ah[0, 1] * R0[1, 1] + Ah[0, 2] * R0[2, 1]
        f11 = Ah[1, 0] * R0[0, 1] + Ah[1, 1] * R0[1, 1] + Ah[1, 2] * R0[2, 1]
        f21 = Ah[2, 0] * R0[0, 1] + Ah[2, 1] * R0[1, 1] + Ah[2, 2] * R0[2, 1]
        a0 = Ah[0, 0] * R0[0, 2] + Ah[0, 1] * R0[1, 2] + Ah[0, 2] * R0[2, 2]
        a1 = Ah[1, 0] * R0[0, 2] + Ah[1, 1] * R0[1, 2] + Ah[1, 2] * R0[2, 2]
        a2 = Ah[2, 0] * R0[0, 2] + Ah[2, 1] * R0[1, 2] + Ah[2, 2] * R0[2, 2]
        g0 = Aw[0, 0] * Rj[0, 0] + Aw[0, 1] * Rj[1, 0] + Aw[0, 2] * Rj[2, 0]
        g1 = Aw[1, 0] * Rj[0, 0] + Aw[1, 1] * Rj[1, 0] + Aw[1, 2] * Rj[2, 0]
        g2 = Aw[2, 0] * Rj[0, 0] + Aw[2, 1] * Rj[1, 0] + Aw[2, 2] * Rj[2, 0]
        r00 = f00 * g0 + f10 * g1 + f20 * g2
        r10 = f01 * g0 + f11 * g1 + f21 * g2
        theta[k] = math.atan2(r10, r00)
        thetad[k] = a0 * (ww[0] - wh[0]) + a1 * (ww[1] - wh[1]) + a2 * (ww[2] - wh[2])
        thetadd[k] = a0 * (aw[0] - ah[0]) + a1 * (aw[1] - ah[1]) + a2 * (aw[2] - ah[2])


@njit(cache=True)
def replay_loop(Ad, Bd, C, u_sadm, kp, kv, tmax, pd_every, out):
    """A discrete linear closed loop driven by recorded SADM torques, with a sampled, saturated PD.

    ``x_{k+1} = Ad x_k + Bd (u_sadm[k] + [T_pd, 0])``, ``y_k = C x_k`` = (attitude (3), rate (3));
    ``T_pd = sat(-kv (kp att + rate), +-tmax)`` per axis, computed every ``pd_every`` steps from
    ``y_k`` and held (the run's digital PD of Eq. 14). ``out`` (n, 6) receives ``y_k``, x_0 = 0.
    """
    nx = Ad.shape[0]
    nu = Bd.shape[1]
    x = np.zeros(nx)
    xn = np.zeros(nx)
    u = np.zeros(nu)
    tp = np.zeros(3)
    for k in range(u_sadm.shape[0]):
        for r in range(6):
            s = 0.0
            for c in range(nx):
                s += C[r, c] * x[c]
            out[k, r] = s
        if k % pd_every == 0:
            for a in range(3):
                tp[a] = min(tmax, max(-tmax, -kv[a] * (kp[a] * out[k, a] + out[k, 3 + a])))
        for j in range(nu):
            u[j] = u_sadm[k, j]
        for a in range(3):
            u[a] += tp[a]
        for r in range(nx):
            s = 0.0
            for c in range(nx):
                s += Ad[r, c] * x[c]
            for j in range(nu):
                s += Bd[r, j] * u[j]
            xn[r] = s
        for r in range(nx):
            x[r] = xn[r]
