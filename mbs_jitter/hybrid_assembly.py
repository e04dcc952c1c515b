"""The second, independent assembly: second-order equations in hybrid coordinates.

Coordinates ``q = [x_O (6: hub translation and rotation at the point O, Rb) ; theta (one per
revolute joint) ; eta (all modal coordinates)]``. The linearised kinetic energy of each
appendage is ``1/2 [u ; eta_dot]^T [[D_P, L_P], [L_P^T, I]] [u ; eta_dot]`` with the motion of its
interface ``u = G x_O_dot + r theta_dot`` (G the motion map to P in Ra, r = [0 ; axis]), so::

    M q_ddot + C q_dot + K q = Q,    Q = [wrench on the hub at O ; C_m per joint ; 0]
    C = diag(0, 0, 2 zeta omega),   K = diag(0, 0, omega^2)

(the motor torque is an internal couple: hub and appendage receive opposite torques, whose
virtual work is C_m * delta theta). Embedded angular momentum h (a rotor carried by a body of
angular velocity Omega = E_w q_dot) adds the gyroscopic matrix ``G = sum E_w^T (-skew(h)) E_w``
(skew-symmetric) to the velocity terms: ``M q_ddot + (C + G) q_dot + K q = Q``, the linearised
``d h / dt = Omega x h`` that the carrying body must supply; the velocities of the coordinates
G couples (hub rotations, joints carrying a rotor) are then states too. The inverse model follows from ``q_ddot = M^-1 (Q - C q_dot - K q)``
with the modal coordinates as states. This method shares no code with :mod:`mbs_jitter.sdt`
but the spacecraft objects, so that agreement of the two checks both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mbs_jitter import signals as sg
from mbs_jitter.spacecraft import Spacecraft
from structures.hybrid import skew

__all__ = ["HybridMatrices", "hybrid_matrices", "inverse_model", "flexible_frequencies_hz"]


@dataclass(frozen=True)
class HybridMatrices:
    """Mass, damping and stiffness in hybrid coordinates, with their labels.

    ``n_rigid`` = 6 hub DOF + number of revolute joints; the rest are modal coordinates.
    ``G`` is the gyroscopic matrix of the embedded angular momentum (zero without), and
    ``gyroscopic`` the indices of the coordinates whose velocities it couples (hub rotations and
    joints carrying a rotor; empty without momentum).

    Attributes
    ----------
    M, C, K : ndarray
        the mass, damping and stiffness matrices (n, n), SI units.
    coordinates : tuple of str
        the name of each coordinate.
    n_rigid : int
        the number of rigid coordinates (6 hub DOF + the revolute joints).
    point_m : ndarray, shape (3,)
        the point of the hub's coordinates, in Rb, m.
    G : ndarray
        the gyroscopic matrix (n, n).
    gyroscopic : tuple of int
        the indices of the coordinates whose velocities ``G`` couples.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    coordinates: tuple[str, ...]
    n_rigid: int
    point_m: np.ndarray
    G: np.ndarray
    gyroscopic: tuple[int, ...] = ()


def hybrid_matrices(sc: Spacecraft, point_m=None) -> HybridMatrices:
    """Assemble M, C, K at ``point_m`` (Rb; default: the system centre of mass).

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.
    point_m : array_like, shape (3,), or None, optional
        the point of the hub's coordinates, in Rb, m (None: the system centre of mass).

    Returns
    -------
    HybridMatrices
        the matrices and their labels.
    """
    if point_m is None:
        point_m = sc.mass_properties().com_m
    point_m = np.asarray(point_m, float)
    joints = sc.joints
    k = len(joints)
    nm = sc.n_modes
    nr = 6 + k
    n = nr + nm
    M = np.zeros((n, n))
    Cd = np.zeros((n, n))
    K = np.zeros((n, n))
    M[:6, :6] = sc.hub.mass_matrix(point_m)
    Gy = np.zeros((n, n))
    Gy[3:6, 3:6] = -skew(sc.hub.angular_momentum_N_m_s)
    coords = [f"x_{c}" for c in ("tx", "ty", "tz", "rx", "ry", "rz")]
    coords += [sg.joint_angle(a.name) for a in joints]
    j = nr
    for app in sc.appendages:
        m = app.modal
        N = m.n_modes
        # E maps q_dot to [u (6) ; eta_dot (N)] of this appendage
        E = np.zeros((6 + N, n))
        E[:6, :6] = app.motion_map(point_m)
        if app.is_revolute:
            E[:6, 6 + joints.index(app)] = app.joint_direction()
        E[6:, j : j + N] = np.eye(N)
        Ma = np.block([[m.D_P, m.L_P], [m.L_P.T, np.eye(N)]])
        M += E.T @ Ma @ E
        if app.has_momentum:
            Ew = E[3:6]  # the angular velocity of the rotor's frame (the interface at P) in Ra
            Gy += Ew.T @ (-skew(app.rotor_momentum_N_m_s)) @ Ew
        K[j : j + N, j : j + N] = np.diag(m.omega_rad_s**2)
        Cd[j : j + N, j : j + N] = np.diag(2.0 * m.zeta * m.omega_rad_s)
        coords += [f"{m.name}_eta{i + 1}" for i in range(N)]
        j += N
    M = 0.5 * (M + M.T)
    gyro: tuple[int, ...] = ()
    if sc.has_momentum:
        gyro = (3, 4, 5) + tuple(6 + joints.index(a) for a in sc.momentum_joints)
    return HybridMatrices(M, Cd, K, tuple(coords), nr, point_m, 0.5 * (Gy - Gy.T), gyro)


def inverse_model(sc: Spacecraft, *, positions: bool = True):
    """The inverse model at the system centre of mass, from the hybrid-coordinate equations.

    Same signals as :func:`mbs_jitter.sdt.inverse_model` (``at_com=True``), and the same states:
    the modal coordinates, then (with embedded momentum) the velocities of the gyroscopic
    coordinates, named as the rates they are (``rate_*``, ``thetad_<joint>``).

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.
    positions : bool, optional
        add the position outputs, as :func:`mbs_jitter.sdt.inverse_model` does.

    Returns
    -------
    control.StateSpace
        the inverse model, with the signals of :func:`mbs_jitter.sdt.inverse_model`.
    """
    H = hybrid_matrices(sc)
    nr = H.n_rigid
    n = H.M.shape[0]
    nm = n - nr
    g = list(H.gyroscopic)
    ng = len(g)
    Minv = np.linalg.solve(H.M, np.eye(n))
    Kee = H.K[nr:, nr:]
    Cee = H.C[nr:, nr:]
    # q_ddot = Minv[:, :nr] u - Minv[:, nr:] (Cee eta_dot + Kee eta) - Minv G[:, g] q_dot[g],  u = [wrench ; C_m]
    Fx = np.hstack([-Minv[:, nr:] @ np.hstack([Kee, Cee]), -Minv @ H.G[:, g]])
    Fu = Minv[:, :nr]
    A = np.vstack([np.hstack([np.zeros((nm, nm)), np.eye(nm), np.zeros((nm, ng))]), Fx[nr:], Fx[g]])
    B = np.vstack([np.zeros((nm, nr)), Fu[nr:], Fu[g]])
    C = Fx[:nr]
    D = Fu[:nr]
    joints = [a.name for a in sc.joints]
    states = []
    for app in sc.appendages:
        states += sg.modal_states(app.name, app.modal.n_modes)
    states += [sg.RATE[i - 3] if i < 6 else sg.joint_rate(joints[i - 6]) for i in g]
    # the state order of the sdt model is [eta_a ; etad_a] per appendage: permute to match
    order = []
    off = 0
    for app in sc.appendages:
        N = app.modal.n_modes
        order += list(range(off, off + N)) + list(range(nm + off, nm + off + N))
        off += N
    order += list(range(2 * nm, 2 * nm + ng))
    P = np.eye(2 * nm + ng)[order]
    A, B, C = P @ A @ P.T, P @ B, C @ P.T
    inputs = list(sg.WRENCH) + [sg.joint_torque(j) for j in joints]
    outputs = list(sg.MOTION) + [sg.joint_accel(j) for j in joints]
    sys = sg.named_ss(A, B, C, D, inputs, outputs, states, name=f"inverse_hybrid[{sc.name}]")
    if positions:
        from mbs_jitter.sdt import add_positions

        sys = add_positions(sys, sc, name=sys.name)
    return sys


def flexible_frequencies_hz(sc: Spacecraft, *, locked: bool) -> np.ndarray:
    """Undamped natural frequencies (Hz, ascending) of the free modes of the free-floating spacecraft.

    ``locked=True`` clamps every revolute joint (drives locked); ``locked=False`` leaves the
    joints free (zero motor torque). The rigid-body and free-joint motions (zero frequency)
    are not listed. With embedded angular momentum the gyroscopic modes (the nutation of a
    momentum-biased spacecraft, the gimbal modes of free control moment gyros) are listed with
    the flexible ones: the eigenvalues of the undamped gyroscopic system
    ``M q_ddot + G q_dot + K q = 0`` (purely imaginary, M > 0, K >= 0, G skew), without the
    ``dim ker`` zero ones of the rigid motions the momentum does not couple.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.
    locked : bool
        clamp every revolute joint (True) or leave them free (False).

    Returns
    -------
    ndarray
        the frequencies, Hz, ascending.
    """
    s = sc.locked() if locked else sc
    H = hybrid_matrices(s)
    nr = H.n_rigid
    g = list(H.gyroscopic)
    if H.M.shape[0] == nr and not g:
        return np.zeros(0)
    Minv = np.linalg.inv(H.M)
    if not g:
        # condense the rigid coordinates (no stiffness on them): modal block of M^-1 times K
        lam = np.linalg.eigvals(Minv[nr:, nr:] @ H.K[nr:, nr:])
        lam = np.sort(np.real(lam))
        return np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * np.pi)
    # first-order form in z = [q_dot[g] ; eta ; eta_dot]: the other rigid coordinates have neither
    # stiffness nor gyroscopic coupling and are condensed through M^-1
    n = H.M.shape[0]
    nm = n - nr
    ng = len(g)
    e = list(range(nr, n))
    Gg = H.G[np.ix_(g, g)]
    A = np.zeros((ng + 2 * nm, ng + 2 * nm))
    A[:ng, :ng] = -Minv[np.ix_(g, g)] @ Gg
    A[ng + nm:, :ng] = -Minv[np.ix_(e, g)] @ Gg
    A[:ng, ng:ng + nm] = -Minv[np.ix_(g, e)] @ H.K[np.ix_(e, e)]
    A[ng + nm:, ng:ng + nm] = -Minv[np.ix_(e, e)] @ H.K[np.ix_(e, e)]
    A[ng:ng + nm, ng + nm:] = np.eye(nm)
    lam = np.linalg.eigvals(A)
    # zero eigenvalues: the rates in ker(G_gg) (eta = 0), one each
    sv = np.linalg.svd(Gg, compute_uv=False)
    n_zero = ng - int(np.sum(sv > 1e-12 * sv[0])) if sv.size and sv[0] > 0 else ng
    lam = lam[np.argsort(np.abs(lam))][n_zero:]
    w = np.abs(lam[np.imag(lam) > 0])
    return np.sort(w) / (2.0 * np.pi)
