"""The SDT-style block-diagram assembly (Sanfedino et al. 2017, Section 1, Fig. 2).

Each appendage's direct model (motion at P -> wrench at P, Eq. 3), or its 7x7 augmented
model of a revolute joint (Eq. 4), is moved from P to the hub point B with the kinematic
model tau_PB, rotated into the hub frame Rb, and added to the hub's rigid mass D_B^B. The
assembly is then moved to the centre of mass G of the whole system, and partially inverted
to give the model used for control: hub wrench and joint torques in, hub accelerations and
joint accelerations out.

Embedded angular momentum (a hub's wheels, a control moment gyro's rotor) adds the
linearised gyroscopic torque of each rotor on the body that carries it, ``tau = h x Omega``
(the rotor's momentum turns with its body at the angular velocity Omega: d h / dt = Omega x h
must be supplied by the body). Each carrier is a gyroscopic block, angular velocity of the body
in its own frame in, torque out, wired to the hub and joint channels by the same motion maps as
its mass; the angular velocities are the integrals of the inverse model's acceleration outputs,
so the blocks close a loop around the inverse model through the rate states ``rate_*`` (and
``thetad_<joint>`` of every joint that carries a rotor). Without momentum the model is unchanged.

Every model is a python-control state-space system with named signals (see
:mod:`mbs_jitter.signals`).
"""

from __future__ import annotations

import numpy as np

from mbs_jitter import signals as sg
from mbs_jitter.errors import ModelError
from mbs_jitter.kinematics import skew, transport
from mbs_jitter.spacecraft import Appendage, Spacecraft
from structures.hybrid import CantileverHybridModel

__all__ = ["direct_model", "revolute_model", "assembly_model", "inverse_model", "position_pairs",
           "gyroscopic_rates", "gyroscopic_feedback", "add_positions"]

#: relative floor under which the residual inertia about a joint axis counts as zero
_JOINT_RESIDUAL_RTOL = 1e-9


def _modal_blocks(m: CantileverHybridModel):
    """State matrices of the modal part: x = [eta ; eta_dot]."""
    n = m.n_modes
    W2 = np.diag(m.omega_rad_s**2)
    Z2 = np.diag(2.0 * m.zeta * m.omega_rad_s)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-W2, -Z2]])
    # eta_ddot = -L^T u - W2 eta - Z2 eta_dot ; wrench = D u + L eta_ddot
    Bu = np.vstack([np.zeros((n, 6)), -m.L_P.T])
    Cx = m.L_P @ np.hstack([-W2, -Z2])
    Dr = m.D_P - m.L_P @ m.L_P.T
    return A, Bu, Cx, Dr


def direct_model(modal: CantileverHybridModel):
    """The 6x6 direct model M_P^A(s) of a cantilevered appendage, in its frame Ra.

    Inputs ``a_x ... wd_z`` (motion of P), outputs ``F_x ... T_z`` (wrench applied by the hub
    on the appendage, at P). ``M_P(0) = D_P`` and ``M_P(inf) = D_P - L_P L_P^T``.

    Parameters
    ----------
    modal : CantileverHybridModel
        the appendage's model at P.

    Returns
    -------
    control.StateSpace
        the direct model.
    """
    A, Bu, Cx, Dr = _modal_blocks(modal)
    return sg.named_ss(A, Bu, Cx, Dr, sg.MOTION, sg.WRENCH, sg.modal_states(modal.name, modal.n_modes),
                       name=f"M_P[{modal.name}]")


def revolute_model(modal: CantileverHybridModel, axis) -> object:
    """The 7x7 augmented model of an appendage on a revolute joint about ``axis`` (in Ra), Eq. (4).

    Inputs ``[a_P ; w_dot ; C_m]``, outputs ``[F ; T_P ; theta_ddot]``. The appendage moves
    with ``[a_P ; w_dot + theta_ddot r_a]`` and the joint transmits ``r_a^T T_P = C_m``.

    Parameters
    ----------
    modal : CantileverHybridModel
        the appendage's model at P.
    axis : array_like, shape (3,)
        the joint axis ``r_a`` in Ra.

    Returns
    -------
    control.StateSpace
        the augmented model.
    """
    A, Bu, Cx, Dr = _modal_blocks(modal)
    R = np.concatenate([np.zeros(3), np.asarray(axis, float)])
    g_inv = float(R @ Dr @ R)
    if g_inv <= _JOINT_RESIDUAL_RTOL * float(R @ modal.D_P @ R):
        raise ModelError(
            f"appendage {modal.name!r}: the residual inertia about the joint axis "
            f"(r^T (D_P - L_P L_P^T) r = {g_inv:.3g} kg m^2) is not positive; the revolute model "
            "needs fewer modes or consistent participation factors"
        )
    g = 1.0 / g_inv
    # theta_ddot = g (C_m - R^T Dr u - R^T Cx x); u_app = u + R theta_ddot
    th_u = -g * (R @ Dr)
    th_c = g
    th_x = -g * (R @ Cx)
    Eu = np.eye(6) + np.outer(R, th_u)
    Ec = R * th_c
    Ex = np.outer(R, th_x)
    A7 = A + Bu @ Ex
    B7 = np.hstack([Bu @ Eu, (Bu @ Ec)[:, None]])
    C_w = Cx + Dr @ Ex
    D_w = np.hstack([Dr @ Eu, (Dr @ Ec)[:, None]])
    C7 = np.vstack([C_w, th_x[None, :]])
    D7 = np.vstack([D_w, np.concatenate([th_u, [th_c]])[None, :]])
    return sg.named_ss(A7, B7, C7, D7, list(sg.MOTION) + ["C_m"], list(sg.WRENCH) + ["theta_ddot"],
                       sg.modal_states(modal.name, modal.n_modes), name=f"P_P[{modal.name}]")


def _appendage_in_hub(app: Appendage, point_m):
    """The appendage model at ``point_m`` in Rb: motion (6) [+ C_m] in, wrench (6) [+ theta_ddot] out."""
    G = app.motion_map(point_m)
    if app.is_revolute:
        sys = revolute_model(app.modal, app.connection.axis)
    else:
        sys = direct_model(app.modal)
    A, B, C, D = (np.asarray(x, float) for x in (sys.A, sys.B, sys.C, sys.D))
    Tin = np.eye(B.shape[1])
    Tin[:6, :6] = G
    Tout = np.eye(C.shape[0])
    Tout[:6, :6] = G.T
    return A, B @ Tin, Tout @ C, Tout @ D @ Tin


def assembly_model(sc: Spacecraft, point_m=(0.0, 0.0, 0.0)):
    """The direct assembly model P^{A+B}(s) at ``point_m`` (Rb).

    Inputs: the hub motion at the point (``a_x ... wd_z``) and one ``Cm_<name>`` per revolute
    joint; outputs: the external wrench the hub needs (``F_x ... T_z``, about the point) and one
    ``thetadd_<name>`` per joint.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.
    point_m : array_like, shape (3,), optional
        the point, in Rb, m.

    Returns
    -------
    control.StateSpace
        the direct assembly model.
    """
    joints = [a.name for a in sc.joints]
    k = len(joints)
    blocks = [_appendage_in_hub(a, point_m) for a in sc.appendages]
    n = sum(b[0].shape[0] for b in blocks)
    A = np.zeros((n, n))
    B = np.zeros((n, 6 + k))
    C = np.zeros((6 + k, n))
    D = np.zeros((6 + k, 6 + k))
    D[:6, :6] = sc.hub.mass_matrix(point_m)
    states: list[str] = []
    i = 0
    for app, (Aa, Ba, Ca, Da) in zip(sc.appendages, blocks):
        na = Aa.shape[0]
        A[i : i + na, i : i + na] = Aa
        # the appendage's channels: hub motion (and its own joint torque) in, wrench (and its
        # joint acceleration) out
        ch = list(range(6)) + ([6 + joints.index(app.name)] if app.is_revolute else [])
        B[np.ix_(range(i, i + na), ch)] = Ba
        C[np.ix_(ch, range(i, i + na))] += Ca
        D[np.ix_(ch, ch)] += Da
        states += sg.modal_states(app.name, app.modal.n_modes)
        i += na
    inputs = list(sg.MOTION) + [sg.joint_torque(j) for j in joints]
    outputs = list(sg.WRENCH) + [sg.joint_accel(j) for j in joints]
    return sg.named_ss(A, B, C, D, inputs, outputs, states, name=f"P_B[{sc.name}]")


def _move(sys, tau):
    """Move a direct assembly model (motion -> wrench on the first 6 channels) by ``tau``.

    ``tau`` maps the motion at the new point to the motion at the old one; wrenches go back
    with its transpose.
    """
    A, B, C, D = (np.asarray(x, float) for x in (sys.A, sys.B, sys.C, sys.D))
    m, p = B.shape[1], C.shape[0]
    Tin = np.eye(m)
    Tin[:6, :6] = tau
    Tout = np.eye(p)
    Tout[:6, :6] = tau.T
    return sg.named_ss(A, B @ Tin, Tout @ C, Tout @ D @ Tin, list(sys.input_labels), list(sys.output_labels),
                       list(sys.state_labels), name=sys.name)


def position_pairs(sc: Spacecraft) -> list[tuple[str, str, str]]:
    """The acceleration outputs integrated into attitude/joint angles, with their names.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.

    Returns
    -------
    list[tuple[str, str, str]]
        (acceleration, angle, rate) names: the hub's three, then one per joint.
    """
    pairs = [(acc, att, rate) for acc, att, rate in zip(sg.MOTION[3:], sg.ATTITUDE, sg.RATE)]
    pairs += [(sg.joint_accel(a.name), sg.joint_angle(a.name), sg.joint_rate(a.name)) for a in sc.joints]
    return pairs


def gyroscopic_rates(sc: Spacecraft) -> list[str]:
    """The rate states a spacecraft with embedded momentum needs: ``rate_x .. rate_z`` (hub angular
    velocity) and ``thetad_<joint>`` of each joint carrying a rotor; empty without momentum.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.

    Returns
    -------
    list[str]
        the names of the rate states.
    """
    if not sc.has_momentum:
        return []
    return list(sg.RATE) + [sg.joint_rate(a.name) for a in sc.momentum_joints]


def gyroscopic_feedback(sc: Spacecraft, point_m=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The gyroscopic torques of the rotors as generalised inputs of the inverse model.

    Returns the (6 + joints, len(gyroscopic_rates)) matrix mapping the rates ``[w ; thetad_g]``
    to the inverse model's inputs ``[F ; T (about point_m) ; C_m]``: for the hub
    ``T += h_B x w``; for an appendage with a rotor ``h_a`` (Ra), the torque ``tau_a = h_a x Omega_a``
    on the appendage, with ``Omega_a = T_ab w + r_a thetad`` its angular velocity, goes to the hub
    through the appendage's motion map (transposed) and to its joint as ``r_a^T tau_a``.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.
    point_m : array_like, shape (3,), optional
        the point the torques are about, in Rb, m.

    Returns
    -------
    ndarray
        the (6 + joints, len(gyroscopic_rates)) matrix.
    """
    rates = gyroscopic_rates(sc)
    joints = [a.name for a in sc.joints]
    out = np.zeros((6 + len(joints), len(rates)))
    if not rates:
        return out
    out[3:6, :3] += skew(sc.hub.angular_momentum_N_m_s)
    for app in sc.appendages:
        if not app.has_momentum:
            continue
        G = app.motion_map(point_m)
        # the appendage's angular velocity in Ra from the rates (columns), and its torque block
        W = np.zeros((3, len(rates)))
        W[:, :3] = G[3:, 3:]
        if app.is_revolute:
            W[:, rates.index(sg.joint_rate(app.name))] = app.connection.axis
        tau = skew(app.rotor_momentum_N_m_s) @ W
        out[:6] += G[3:, :].T @ tau
        if app.is_revolute:
            out[6 + joints.index(app.name)] += app.connection.axis @ tau
    return out


def _close_gyroscopic(inv, sc: Spacecraft, point_m):
    """Close the gyroscopic blocks around an inverse model through the rate states."""
    rates = gyroscopic_rates(sc)
    if not rates:
        return inv
    A, B, C, D = (np.asarray(x, float) for x in (inv.A, inv.B, inv.C, inv.D))
    F = gyroscopic_feedback(sc, point_m)
    outs = list(inv.output_labels)
    acc = list(sg.MOTION[3:]) + [sg.joint_accel(a.name) for a in sc.momentum_joints]
    S = np.zeros((len(rates), C.shape[0]))
    for i, name in enumerate(acc):
        S[i, outs.index(name)] = 1.0
    # u = u_ext + F v ; v_dot = S y ; y = C x + D u
    An = np.block([[A, B @ F], [S @ C, S @ D @ F]])
    Bn = np.vstack([B, S @ D])
    Cn = np.hstack([C, D @ F])
    return sg.named_ss(An, Bn, Cn, D, list(inv.input_labels), outs, list(inv.state_labels) + rates, name=inv.name)


def add_positions(sys, sc: Spacecraft, pairs=None, name: str | None = None):
    """The attitude and joint-angle outputs of an acceleration-level inverse model.

    Without embedded momentum, :func:`mbs_jitter.signals.add_position_outputs` (two integrators
    per pair). With it, the rates already are states (:func:`gyroscopic_rates`): their
    positions get one integrator each, the other pairs two; the outputs are the same, in the
    same order, in both cases.

    Parameters
    ----------
    sys : control.StateSpace
        the acceleration-level inverse model.
    sc : Spacecraft
        the spacecraft it models.
    pairs : sequence of tuple[str, str, str] or None, optional
        (acceleration, position, rate) names (None: :func:`position_pairs`).
    name : str or None, optional
        the name of the system returned.

    Returns
    -------
    control.StateSpace
        the model with the position and rate outputs added.
    """
    pairs = position_pairs(sc) if pairs is None else list(pairs)
    states = list(sys.state_labels)
    if not any(rate in states for _, _, rate in pairs):
        return sg.add_position_outputs(sys, pairs, name=name)
    A, B, C, D = (np.asarray(x, float) for x in (sys.A, sys.B, sys.C, sys.D))
    outs = list(sys.output_labels)
    n, m = A.shape[0], B.shape[1]
    new_states: list[str] = []
    extra: dict[str, int] = {}

    def add_state(label):
        extra[label] = n + len(new_states)
        new_states.append(label)

    for acc, pos, rate in pairs:
        add_state(pos)
        if rate not in states:
            add_state(rate)
    N = n + len(new_states)
    An = np.zeros((N, N))
    Bn = np.zeros((N, m))
    An[:n, :n] = A
    Bn[:n] = B
    idx = {s: i for i, s in enumerate(states)}
    idx.update(extra)
    for acc, pos, rate in pairs:
        An[idx[pos], idx[rate]] = 1.0
        if rate in extra:
            r = outs.index(acc)
            An[idx[rate], :n] = C[r]
            Bn[idx[rate]] = D[r]
    Cn = np.zeros((C.shape[0] + 2 * len(pairs), N))
    Dn = np.zeros((C.shape[0] + 2 * len(pairs), m))
    Cn[: C.shape[0], :n] = C
    Dn[: C.shape[0]] = D
    new_out = []
    for j, (_, pos, rate) in enumerate(pairs):
        Cn[C.shape[0] + 2 * j, idx[pos]] = 1.0
        Cn[C.shape[0] + 2 * j + 1, idx[rate]] = 1.0
        new_out += [pos, rate]
    return sg.named_ss(An, Bn, Cn, Dn, list(sys.input_labels), outs + new_out, states + new_states,
                       name=name or sys.name)


def inverse_model(sc: Spacecraft, *, at_com: bool = True, positions: bool = True):
    """The inverse model used for control, by the block-diagram method.

    The assembly is written at B (the origin of Rb) and moved to the system's centre of mass
    (``at_com=True``), then inverted on its hub channels.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.
    at_com : bool, optional
        at the system's centre of mass (True) or at B (False).
    positions : bool, optional
        add the attitude and joint-angle outputs (:func:`add_positions`).

    Returns
    -------
    control.StateSpace
        Inputs ``F_x, F_y, F_z`` (N), ``T_x, T_y, T_z`` (N m, about the reference point) and
        ``Cm_<joint>`` (N m); outputs ``a_x .. wd_z`` (hub acceleration at the point), ``thetadd_<joint>``
        and, with ``positions``, ``att_*``/``rate_*`` (small hub attitude angles, rad, and rates)
        and ``theta_<joint>``/``thetad_<joint>`` (joint angle from the linearisation tilt, and rate).
        States: the modal coordinates and, with embedded momentum, the rates of
        :func:`gyroscopic_rates` (also without ``positions``: the gyroscopic torques need them),
        then the position integrators.
    """
    P = assembly_model(sc, np.zeros(3))
    point = np.zeros(3)
    if at_com:
        point = sc.mass_properties().com_m
        P = _move(P, transport(point, np.zeros(3)))
    inv = sg.partial_inverse(P, inputs=sg.MOTION, outputs=sg.WRENCH, name=f"inverse[{sc.name}]")
    inv = _close_gyroscopic(inv, sc, point)
    if positions:
        inv = add_positions(inv, sc, name=inv.name)
    return inv
