"""Signal names of the linear models, and the state-space helpers that keep them.

Every model is a :class:`control.StateSpace` with named inputs, outputs and states. The
names are built here, once, so that models built by different methods can be compared and
wired by name.
"""

from __future__ import annotations

from typing import Sequence

import control as ct
import numpy as np

__all__ = [
    "MOTION",
    "WRENCH",
    "HUB_FORCE",
    "HUB_ACCEL",
    "ATTITUDE",
    "RATE",
    "WHEEL_TORQUE",
    "ROTOR_REACTION",
    "DRIVE_ANGLE",
    "DRIVE_TORQUE",
    "DRIVE_REACTION",
    "modal_states",
    "joint_torque",
    "joint_accel",
    "joint_angle",
    "joint_rate",
    "joint_outputs",
    "cosim_inputs",
    "named_ss",
    "partial_inverse",
    "add_position_outputs",
]

#: motion components of a point: linear acceleration (m/s^2), angular acceleration (rad/s^2)
MOTION = ("a_x", "a_y", "a_z", "wd_x", "wd_y", "wd_z")
#: wrench components: force (N), torque (N m)
WRENCH = ("F_x", "F_y", "F_z", "T_x", "T_y", "T_z")
HUB_FORCE = WRENCH
HUB_ACCEL = MOTION
#: small-angle hub attitude (rad) and rates (rad/s) about the hub axes
ATTITUDE = ("att_x", "att_y", "att_z")
RATE = ("rate_x", "rate_y", "rate_z")
#: torque of the reaction wheels on the hub (N m), the PD's command after its saturation
WHEEL_TORQUE = ("T_wheel_x", "T_wheel_y", "T_wheel_z")
#: reaction of the SADM rotors on the hub (N m), about the hub axes
ROTOR_REACTION = ("T_rotor_x", "T_rotor_y", "T_rotor_z")
#: the drives' commanded output-side angle ``u = theta_rotor / N_red`` (rad), the same for every drive:
#: the gearbox spring pulls joint ``i`` towards ``s_i u`` (``s_i`` the drive's sense about its axis)
DRIVE_ANGLE = "u_drive"
#: one torque (N m) applied by every drive on its joint in its sense: ``Cm_i = s_i C``
DRIVE_TORQUE = "Cm_drive"
#: one torque (N m) of the drives' rotors on the hub, about ``sum_i s_i a_i`` (``a_i`` the joint axes, hub frame)
DRIVE_REACTION = "T_rotor_drive"


def modal_states(name: str, n: int) -> list[str]:
    """State names of the ``n`` modal coordinates of body ``name``, then of their rates.

    ``<name>_eta1 .. <name>_eta<n>``, then ``<name>_etad1 .. <name>_etad<n>``.

    Parameters
    ----------
    name : str
        the body's name.
    n : int
        the number of modes.

    Returns
    -------
    list[str]
        ``2 n`` state names, coordinates first.
    """
    return [f"{name}_eta{i + 1}" for i in range(n)] + [f"{name}_etad{i + 1}" for i in range(n)]


def joint_torque(name: str) -> str:
    """Input name of the torque (N m) applied on joint ``name``: ``Cm_<name>``.

    Parameters
    ----------
    name : str
        the joint's name.

    Returns
    -------
    str
        the signal name.
    """
    return f"Cm_{name}"


def joint_accel(name: str) -> str:
    """Output name of the angular acceleration (rad/s^2) of joint ``name``: ``thetadd_<name>``.

    Parameters
    ----------
    name : str
        the joint's name.

    Returns
    -------
    str
        the signal name.
    """
    return f"thetadd_{name}"


def joint_angle(name: str) -> str:
    """Name of the angle (rad) of joint ``name``: ``theta_<name>``.

    Parameters
    ----------
    name : str
        the joint's name.

    Returns
    -------
    str
        the signal name.
    """
    return f"theta_{name}"


def joint_rate(name: str) -> str:
    """Name of the angular rate (rad/s) of joint ``name``: ``thetad_<name>``.

    Parameters
    ----------
    name : str
        the joint's name.

    Returns
    -------
    str
        the signal name.
    """
    return f"thetad_{name}"


def joint_outputs(names: Sequence[str]) -> tuple[str, ...]:
    """Angle and rate of each joint, joint after joint: ``theta_j1, thetad_j1, theta_j2, ...``.

    Parameters
    ----------
    names : sequence of str
        the joints' names.

    Returns
    -------
    tuple of str
        two signal names per joint.
    """
    return tuple(x for j in names for x in (joint_angle(j), joint_rate(j)))


def cosim_inputs(joints: Sequence[str]) -> tuple[str, ...]:
    """Inputs recorded by the budget's co-simulation: wheel torque, rotor reaction, then each joint's torque.

    Parameters
    ----------
    joints : sequence of str
        the joints' names.

    Returns
    -------
    tuple of str
        the input names, in that order.
    """
    return WHEEL_TORQUE + ROTOR_REACTION + tuple(joint_torque(j) for j in joints)


def named_ss(A, B, C, D, inputs: Sequence[str], outputs: Sequence[str], states: Sequence[str], name: str | None = None):
    """A continuous-time state-space system with the given signal names (empty state allowed).

    Parameters
    ----------
    A, B, C, D : array_like
        the state-space matrices, reshaped to ``(ns, ns)``, ``(ns, ni)``, ``(no, ns)``, ``(no, ni)``.
    inputs, outputs, states : sequence of str
        the signal names (``ni``, ``no`` and ``ns`` of them).
    name : str or None, optional
        the system's name (a ``.`` becomes ``_``: python-control reserves it).

    Returns
    -------
    StateSpace
        the named system.
    """
    A = np.atleast_2d(np.asarray(A, float)).reshape(len(states), len(states))
    B = np.asarray(B, float).reshape(len(states), len(inputs))
    C = np.asarray(C, float).reshape(len(outputs), len(states))
    D = np.asarray(D, float).reshape(len(outputs), len(inputs))
    # python-control reserves '.' in a system's name (signal paths): a scenario named "my.case" keeps
    # its name everywhere else and gives its systems "my_case"
    kw = {"name": name.replace(".", "_")} if name else {}
    return ct.ss(A, B, C, D, inputs=list(inputs), outputs=list(outputs), states=list(states), **kw)


def _mats(sys):
    return (np.asarray(sys.A, float), np.asarray(sys.B, float), np.asarray(sys.C, float), np.asarray(sys.D, float))


def partial_inverse(sys, inputs: Sequence[str], outputs: Sequence[str], name: str | None = None):
    """Exchange the roles of some inputs and outputs of ``sys`` (a partial inversion).

    With ``y1 = C1 x + D11 u1 + D12 u2`` and ``D11`` square invertible (``u1`` the given
    ``inputs``, ``y1`` the given ``outputs``), returns the system with inputs ``(y1, u2)``
    and outputs ``(u1, y2)``, same states. Signal order: the new inputs are ``outputs`` then
    the remaining inputs; the new outputs are ``inputs`` then the remaining outputs.

    Parameters
    ----------
    sys : StateSpace
        the named system.
    inputs : sequence of str
        the inputs ``u1`` that become outputs.
    outputs : sequence of str
        the outputs ``y1`` that become inputs (as many as ``inputs``).
    name : str or None, optional
        the new system's name.

    Returns
    -------
    StateSpace
        the partially inverted system.

    Raises
    ------
    ValueError
        When ``inputs`` and ``outputs`` differ in number or ``D11`` is singular.
    """
    A, B, C, D = _mats(sys)
    in_names = list(sys.input_labels)
    out_names = list(sys.output_labels)
    i1 = [in_names.index(s) for s in inputs]
    o1 = [out_names.index(s) for s in outputs]
    i2 = [i for i in range(len(in_names)) if i not in i1]
    o2 = [o for o in range(len(out_names)) if o not in o1]
    if len(i1) != len(o1):
        raise ValueError(f"partial_inverse needs as many outputs as inputs, got {len(o1)} and {len(i1)}")
    D11 = D[np.ix_(o1, i1)]
    cond = np.linalg.cond(D11) if D11.size else 1.0
    if not np.isfinite(cond) or cond > 1e12:
        raise ValueError(f"partial_inverse: the feedthrough to invert is singular (condition number {cond:.3g})")
    Di = np.linalg.inv(D11)
    C1, C2 = C[o1], C[o2]
    B1, B2 = B[:, i1], B[:, i2]
    D12, D21, D22 = D[np.ix_(o1, i2)], D[np.ix_(o2, i1)], D[np.ix_(o2, i2)]
    # u1 = Di (y1 - C1 x - D12 u2)
    An = A - B1 @ Di @ C1
    Bn = np.hstack([B1 @ Di, B2 - B1 @ Di @ D12])
    Cn = np.vstack([-Di @ C1, C2 - D21 @ Di @ C1])
    Dn = np.block([[Di, -Di @ D12], [D21 @ Di, D22 - D21 @ Di @ D12]])
    new_in = [out_names[o] for o in o1] + [in_names[i] for i in i2]
    new_out = [in_names[i] for i in i1] + [out_names[o] for o in o2]
    return named_ss(An, Bn, Cn, Dn, new_in, new_out, list(sys.state_labels), name=name)


def add_position_outputs(sys, pairs: Sequence[tuple[str, str, str]], name: str | None = None):
    """Append double integrators to acceleration outputs of ``sys``.

    ``pairs`` lists ``(acceleration_output, position_name, rate_name)``: two states per
    pair are added (position then rate), and the position and rate are appended as outputs.

    Parameters
    ----------
    sys : StateSpace
        the named system.
    pairs : sequence of tuple[str, str, str]
        ``(acceleration_output, position_name, rate_name)`` per double integrator.
    name : str or None, optional
        the new system's name.

    Returns
    -------
    StateSpace
        ``sys`` with the integrators' states and outputs appended.
    """
    A, B, C, D = _mats(sys)
    n, m = A.shape[0], B.shape[1]
    k = len(pairs)
    out_names = list(sys.output_labels)
    rows = [out_names.index(acc) for acc, _, _ in pairs]
    An = np.zeros((n + 2 * k, n + 2 * k))
    Bn = np.zeros((n + 2 * k, m))
    An[:n, :n] = A
    Bn[:n] = B
    for j, r in enumerate(rows):
        p, v = n + 2 * j, n + 2 * j + 1
        An[p, v] = 1.0
        An[v, :n] = C[r]
        Bn[v] = D[r]
    Cn = np.zeros((C.shape[0] + 2 * k, n + 2 * k))
    Dn = np.zeros((C.shape[0] + 2 * k, m))
    Cn[: C.shape[0], :n] = C
    Dn[: C.shape[0]] = D
    for j in range(2 * k):
        Cn[C.shape[0] + j, n + j] = 1.0
    states = list(sys.state_labels)
    extra_out = []
    for _, pos, rate in pairs:
        states += [pos, rate]
        extra_out += [pos, rate]
    return named_ss(An, Bn, Cn, Dn, list(sys.input_labels), out_names + extra_out, states, name=name)
