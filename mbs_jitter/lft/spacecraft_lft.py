"""The whole spacecraft as one LFT: every tilt through tau = tan(theta/4), and uncertain parameters.

The inverse model of :mod:`mbs_jitter.hybrid_assembly` is rebuilt with every matrix an
:class:`~mbs_jitter.lft.lfr.LFR`: the joint rotations use the paper's rational cos/sin in tau
(Eq. 6), so one LFT covers the whole revolution of each drive, and the appendage
frequencies, damping, mass scale and attachment offsets and the hub mass and inertia enter as
normalised real parameters. The system's centre of mass, where the inverse model is written,
moves with the parameters and is carried symbolically too. Redundant repetitions are removed
(:meth:`LFR.reduce`) and counted before and after.

Parameter meanings (physical values):

- ``tau`` (synchronised drives) or ``tau_<joint>``: tan(theta/4) in [-1, 1]; a control moment
  gyro's gimbal angle enters the same way (``tau_<cmg>``, with ``tilt = "independent"``; with
  ``"synchronised"`` the gimbals keep their angles and only the drives share ``tau``);
- ``<appendage>.frequency`` / ``.damping``: scale factors of all its cantilever pulsations /
  damping ratios;
- ``<appendage>.mass``: scale factor k of its mass distribution (D_P -> k D_P, L_P -> sqrt(k) L_P:
  the same shapes and frequencies on a denser body);
- ``<appendage>.attachment_x|y|z``: offset of its interface point in Rb, m;
- ``hub.mass`` / ``hub.inertia``: scale factors.

Embedded angular momentum adds the gyroscopic matrix ``G = sum E_w^T (-skew(h)) E_w`` of
:mod:`mbs_jitter.hybrid_assembly`, an LFR in the gimbal's tau (the rotor's momentum turns with
the gimbal, ``T_ba(theta) h_a``, through the same rational rotation as the arrays), and the
rates it couples as states (``rate_*``, ``thetad_<cmg>``), as the direct builders do.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Mapping

import numpy as np

from mbs_jitter import sdt, signals as sg
from mbs_jitter.errors import ModelError
from mbs_jitter.kinematics import angle_from_tau, tau_from_angle
from mbs_jitter.config.uncertainty import RangeConfig, UncertaintyConfig
from mbs_jitter.lft.lfr import LFR, Parameter
from mbs_jitter.lft.uss import UncertainSystem
from mbs_jitter.spacecraft import Spacecraft
from structures.hybrid import CantileverHybridModel, skew

__all__ = ["SpacecraftLFT", "spacecraft_lft", "lfr_skew", "rotation_lfr", "add_position_outputs_lfr"]


# ---------------------------------------------------------------------------- LFR building blocks
def lfr_skew(v: LFR) -> LFR:
    """``skew(v)`` of a 3x1 LFR vector (so that skew(v) w = v x w).

    Parameters
    ----------
    v : LFR
        a 3x1 vector.

    Returns
    -------
    LFR
        the 3x3 ``skew(v)``.
    """
    z = LFR.constant(np.zeros((1, 1)))
    x, y, w = v[0, 0], v[1, 0], v[2, 0]
    return LFR.block([[z, -w, y], [w, z, -x], [-y, x, z]])


def rotation_lfr(axis, tau: LFR) -> LFR:
    """R(axis, theta) with theta = 4 atan(tau), rational in tau (Eq. 6):
    ``R = I + sin(theta) K + (1 - cos(theta)) K^2`` with
    ``sin = 4 tau (1 - tau^2) / (1 + tau^2)^2`` and ``1 - cos = 8 tau^2 / (1 + tau^2)^2``.

    Parameters
    ----------
    axis : array_like, shape (3,)
        the unit rotation axis.
    tau : LFR
        ``tan(theta / 4)``, a 1x1 LFR.

    Returns
    -------
    LFR
        the 3x3 rotation.
    """
    K = skew(axis)
    t2 = tau @ tau
    den = (1.0 + t2) @ (1.0 + t2)
    q = den.inv()
    s = (q @ (4.0 * (tau @ (1.0 - t2)))).reduce()
    omc = (q @ (8.0 * t2)).reduce()
    sc = LFR.vstack([s, omc]).reduce()  # both share the denominator: 4 repetitions in all
    s, omc = sc[0:1, :], sc[1:2, :]
    return np.eye(3) + s.kron_eye(3) @ K + omc.kron_eye(3) @ (K @ K)


def _rigid_mass_lfr(mass: LFR, com: LFR, J: LFR) -> LFR:
    """6x6 rigid mass matrix at the origin of a body (mass, centre of mass vector, inertia at G)."""
    S = lfr_skew(com)
    mS = mass.kron_eye(3) @ S
    return LFR.block([[mass.kron_eye(3), -mS], [mS, J - mS @ S]])


def add_position_outputs_lfr(sys: UncertainSystem, pairs) -> UncertainSystem:
    """Double integrators on acceleration outputs (as :func:`mbs_jitter.signals.add_position_outputs`).

    The integrators are certain: they are appended and wired, so no parameter gains repetitions.

    Parameters
    ----------
    sys : UncertainSystem
        the acceleration-level system.
    pairs : sequence of tuple[str, str, str]
        (acceleration, position, rate) output names.

    Returns
    -------
    UncertainSystem
        the system with the position and rate outputs.
    """
    k = len(pairs)
    J = np.zeros((2 * k, 2 * k))
    Bi = np.zeros((2 * k, k))
    for j in range(k):
        J[2 * j, 2 * j + 1] = 1.0
        Bi[2 * j + 1, j] = 1.0
    names = []
    for _, pos, rate in pairs:
        names += [pos, rate]
    acc_in = [f"_in_{acc}" for acc, _, _ in pairs]
    integ = UncertainSystem.from_matrices(J, Bi, np.eye(2 * k), np.zeros((2 * k, k)), acc_in, names, names,
                                          "integrators")
    big = sys.append(integ)
    m, p = len(sys.inputs), len(sys.outputs)
    F = np.zeros((len(big.inputs), len(big.outputs)))
    for j, (acc, _, _) in enumerate(pairs):
        F[m + j, sys.outputs.index(acc)] = 1.0
    Gi = np.zeros((len(big.inputs), m))
    Gi[:m] = np.eye(m)
    return big.wire(sys.inputs, list(sys.outputs) + names, F, Gi, np.eye(p + 2 * k), name=sys.name)


def _add_positions_gyro_lfr(sys: UncertainSystem, pairs) -> UncertainSystem:
    """Position outputs when the rates are states already (embedded momentum), as
    :func:`mbs_jitter.sdt.add_positions`: one integrator per such rate, two for the others.

    ``S' = K1 + L1 S R1``: the new rows are copies of acceleration rows of S (a rate's derivative)
    or constants (a position's derivative, the position and rate outputs), so no parameter gains
    repetitions.
    """
    n, m = sys.n_states, len(sys.inputs)
    p = len(sys.outputs)
    states = list(sys.states)
    outs = list(sys.outputs)
    new: list[str] = []
    for _, pos, rate in pairs:
        new.append(pos)
        if rate not in states:
            new.append(rate)
    allst = states + new
    n2 = len(allst)
    idx = {s: i for i, s in enumerate(allst)}
    p2 = p + 2 * len(pairs)
    L1 = np.zeros((n2 + p2, n + p))
    K1 = np.zeros((n2 + p2, n2 + m))
    R1 = np.zeros((n + m, n2 + m))
    R1[:n, :n] = np.eye(n)
    R1[n:, n2:] = np.eye(m)
    L1[:n, :n] = np.eye(n)
    L1[n2:n2 + p, n:] = np.eye(p)
    out_names = list(outs)
    for j, (acc, pos, rate) in enumerate(pairs):
        K1[idx[pos], idx[rate]] = 1.0
        if rate in new:
            L1[idx[rate], n + outs.index(acc)] = 1.0
        K1[n2 + p + 2 * j, idx[pos]] = 1.0
        K1[n2 + p + 2 * j + 1, idx[rate]] = 1.0
        out_names += [pos, rate]
    S = L1 @ sys.S @ R1 + K1
    return UncertainSystem(S, n2, sys.inputs, tuple(out_names), tuple(allst), sys.name)


# ---------------------------------------------------------------------------- the spacecraft LFT
@dataclass(frozen=True, eq=False)
class SpacecraftLFT:
    """The spacecraft's inverse model as one uncertain system, with what it was built from.

    ``build(values)`` returns the :class:`Spacecraft` at given physical parameter values, so
    that the LFT can be checked against the direct builder.

    Attributes
    ----------
    system : UncertainSystem
        the inverse model as one reduced LFT.
    spacecraft : Spacecraft
        the nominal spacecraft.
    config : UncertaintyConfig
        the ``[uncertainty]`` table it was built from.
    repetitions_before : dict[str, int]
        parameter -> its repetitions before the reduction.
    repetitions_after : dict[str, int]
        parameter -> its repetitions after it.
    """

    system: UncertainSystem
    spacecraft: Spacecraft
    config: UncertaintyConfig
    repetitions_before: dict[str, int]
    repetitions_after: dict[str, int]

    @property
    def parameters(self) -> Mapping[str, Parameter]:
        return self.system.parameters

    def build(self, values: Mapping[str, float]) -> Spacecraft:
        """The spacecraft at the given physical parameter values (nominal for the others).

        Parameters
        ----------
        values : mapping[str, float]
            parameter -> physical value.

        Returns
        -------
        Spacecraft
            the spacecraft at those values.
        """
        vals = {k: p.nominal for k, p in self.parameters.items()}
        unknown = set(values) - set(vals)
        if unknown:
            raise ModelError(f"unknown LFT parameters {sorted(unknown)} (known: {sorted(vals)})")
        vals.update({k: float(v) for k, v in values.items()})
        sc = self.spacecraft
        cfg = self.config
        hub = sc.hub
        hu = cfg.hub
        if hu is not None:
            km = vals[_pname(hu.mass, "hub.mass")] if hu.mass else 1.0
            kj = vals[_pname(hu.inertia, "hub.inertia")] if hu.inertia else 1.0
            hub = replace(hub, mass_kg=hub.mass_kg * km, inertia_kg_m2=hub.inertia_kg_m2 * kj)
        apps = []
        for a in sc.appendages:
            u = cfg.appendages.get(a.name)
            m = a.modal
            P = np.array(a.attachment_m)
            if u is not None:
                sf = vals[_pname(u.frequency, f"{a.name}.frequency")] if u.frequency else 1.0
                sz = vals[_pname(u.damping, f"{a.name}.damping")] if u.damping else 1.0
                km = vals[_pname(u.mass, f"{a.name}.mass")] if u.mass else 1.0
                for i, ax in enumerate("xyz"):
                    r = getattr(u, f"attachment_{ax}")
                    if r is not None:
                        P[i] += vals[_pname(r, f"{a.name}.attachment_{ax}")]
                m = CantileverHybridModel(m.name, km * m.D_P, np.sqrt(km) * m.L_P, sf * m.omega_rad_s,
                                          sz * m.zeta, m.source, m.assumptions)
            conn = a.connection
            if a.is_revolute and (cfg.tilt == "independent" or (cfg.tilt == "synchronised" and not a.is_cmg)):
                tau = vals["tau" if cfg.tilt == "synchronised" else f"tau_{a.name}"]
                conn = replace(conn, angle_rad=angle_from_tau(tau))
            apps.append(replace(a, modal=m, attachment_m=P, connection=conn))
        return replace(sc, hub=hub, appendages=tuple(apps))

    def direct_inverse_model(self, values: Mapping[str, float], positions: bool = True):
        """The inverse model built directly (block-diagram method) at the given values.

        Parameters
        ----------
        values : mapping[str, float]
            parameter -> physical value.
        positions : bool, optional
            add the attitude and joint-angle outputs.

        Returns
        -------
        control.StateSpace
            the inverse model of :meth:`build`'s spacecraft.
        """
        return sdt.inverse_model(self.build(values), at_com=True, positions=positions)


def _pname(r: RangeConfig, default: str) -> str:
    return r.parameter or default


def _scale_param(r: RangeConfig | None, default: str, what: str) -> Parameter | None:
    if r is None:
        return None
    return Parameter(_pname(r, default), 1.0, 1.0 - r.relative, 1.0 + r.relative, "scale", what)


def spacecraft_lft(sc: Spacecraft, cfg: UncertaintyConfig, *, positions: str = "all",
                   rtol: float = 1e-10) -> SpacecraftLFT:
    """The inverse model of ``sc`` at its centre of mass as one reduced LFT.

    ``positions``: ``"all"`` adds the attitude and joint-angle outputs (double integrators), as
    :func:`mbs_jitter.sdt.inverse_model` does; ``"attitude"`` only the hub attitude and rates
    (for closing attitude loops with free drives, whose angles would be uncontrolled
    integrators); ``"none"`` the acceleration-level model.

    Parameters
    ----------
    sc : Spacecraft
        the nominal spacecraft.
    cfg : UncertaintyConfig
        the ``[uncertainty]`` table.
    positions : {'all', 'attitude', 'none'}, optional
        which position outputs are added.
    rtol : float, optional
        the relative tolerance of the reductions (:meth:`LFR.reduce`).

    Returns
    -------
    SpacecraftLFT
        the LFT and what it was built from.
    """
    if positions not in ("all", "attitude", "none"):
        raise ModelError(f"positions = {positions!r}: expected 'all', 'attitude' or 'none'")
    unknown = set(cfg.appendages) - {a.name for a in sc.appendages}
    if unknown:
        raise ModelError(f"uncertainty given for unknown appendages {sorted(unknown)}")
    one = LFR.constant(np.ones((1, 1)))
    joints = sc.joints
    # ---- tilt parameters
    taus: dict[str, LFR] = {}
    drives = [a for a in joints if not a.is_cmg]
    if cfg.tilt == "synchronised" and drives:
        t0 = {round(a.connection.angle_rad, 12) for a in drives}
        if len(t0) != 1:
            raise ModelError("synchronised tilt needs the same tilt on every revolute joint in the scenario, "
                             f"got {[np.rad2deg(a.connection.angle_rad) for a in drives]} deg")
        p = Parameter("tau", tau_from_angle(drives[0].connection.angle_rad), -1.0, 1.0, "",
                      "tan(theta/4) of every drive (synchronised)")
        for a in drives:
            taus[a.name] = LFR.parameter(p)
    elif cfg.tilt == "independent":
        for a in joints:
            what = f"the gimbal of {a.name}" if a.is_cmg else f"the drive of {a.name}"
            p = Parameter(f"tau_{a.name}", tau_from_angle(a.connection.angle_rad), -1.0, 1.0, "",
                          f"tan(theta/4) of {what}")
            taus[a.name] = LFR.parameter(p)

    def scalar(r, default, what):
        p = _scale_param(r, default, what)
        return one if p is None else LFR.parameter(p)

    hu = cfg.hub
    k_hm = scalar(hu.mass if hu else None, "hub.mass", "hub mass scale")
    k_hj = scalar(hu.inertia if hu else None, "hub.inertia", "hub inertia scale")

    # ---- per appendage: mass scale, frame rotation, attachment point
    per = []
    for a in sc.appendages:
        u = cfg.appendages.get(a.name)
        km = scalar(u.mass if u else None, f"{a.name}.mass", f"mass scale of {a.name}")
        sf = scalar(u.frequency if u else None, f"{a.name}.frequency", f"frequency scale of {a.name}")
        sz = scalar(u.damping if u else None, f"{a.name}.damping", f"damping scale of {a.name}")
        P = []
        for i, ax in enumerate("xyz"):
            r = getattr(u, f"attachment_{ax}") if u else None
            base = LFR.constant([[a.attachment_m[i]]])
            if r is not None:
                p = Parameter(_pname(r, f"{a.name}.attachment_{ax}"), 0.0, -r.absolute, r.absolute, "m",
                              f"offset of the attachment of {a.name} along {ax}_b")
                base = base + LFR.parameter(p)
            P.append(base)
        P = LFR.vstack(P)
        if a.name in taus:
            T = (a.rotation_ba @ rotation_lfr(a.connection.axis, taus[a.name])).reduce(rtol)
        else:
            T = LFR.constant(a.frame_rotation())
        per.append((a, km, sf, sz, P, T))

    # ---- centre of mass of the whole system
    hub = sc.hub
    mass = k_hm * hub.mass_kg
    first = (k_hm * hub.mass_kg) * LFR.constant(hub.com_m.reshape(3, 1))
    for a, km, sf, sz, P, T in per:
        m = a.modal
        S = m.D_P[3:, :3] / m.mass_kg
        c_a = np.array([S[2, 1], S[0, 2], S[1, 0]]).reshape(3, 1)
        mass = mass + km * m.mass_kg
        first = first + (km * m.mass_kg) * (P + T @ c_a)
    G = (first * mass.inv()).reduce(rtol)

    # ---- hybrid mass, damping and stiffness at G
    k = len(joints)
    nm = sc.n_modes
    nr = 6 + k
    n = nr + nm
    Mh = _rigid_mass_lfr(k_hm * hub.mass_kg, LFR.constant(hub.com_m.reshape(3, 1)) - G,
                         k_hj * LFR.constant(hub.inertia_kg_m2))
    M = LFR.blockdiag([Mh, np.zeros((n - 6, n - 6))])
    Gy = np.zeros((n, n))
    Gy[3:6, 3:6] = -skew(hub.angular_momentum_N_m_s)
    Gy = LFR.constant(Gy)
    Kd, Cd = [np.zeros((nr, nr))], [np.zeros((nr, nr))]
    j = nr
    jnames = [a.name for a in joints]
    for a, km, sf, sz, P, T in per:
        m = a.modal
        N = m.n_modes
        tr = LFR.block([[np.eye(3), lfr_skew(G - P)], [np.zeros((3, 3)), np.eye(3)]])
        Gm = (LFR.blockdiag([T.T, T.T]) @ tr).reduce(rtol)
        Rj = np.zeros((6, k))
        if a.is_revolute:
            Rj[:, jnames.index(a.name)] = a.joint_direction()
        top = LFR.hstack([Gm, Rj, np.zeros((6, nm))])
        sel = np.zeros((N, n))
        sel[:, j:j + N] = np.eye(N)
        E = LFR.vstack([top, sel])
        Ma = np.block([[m.D_P, m.L_P], [m.L_P.T, np.eye(N)]])
        M = M + km * (E.T @ Ma @ E)
        if a.has_momentum:
            # E_w^T (-skew(h_a)) E_w with E_w = T^T [I, T r] (angular velocity of the rotor's frame in Ra)
            # is Eb^T (-skew(T h_a)) Eb, Eb = [I, T r] constant (T r = T0 r: the axis is fixed by its own
            # rotation): linear in the rotor's momentum in Rb, v = T(tau) h_a, of the rotation's order
            Eb = np.zeros((3, n))
            Eb[:, 3:6] = np.eye(3)
            if a.is_revolute:
                Eb[:, 6 + jnames.index(a.name)] = a.frame_rotation() @ a.connection.axis
            v = (T @ a.rotor_momentum_N_m_s.reshape(3, 1)).reduce(rtol)
            Gy = Gy + Eb.T @ (-lfr_skew(v)).reduce(rtol) @ Eb
        if N:
            Kd.append((km @ sf @ sf).kron_eye(N) @ np.diag(m.omega_rad_s**2))
            Cd.append((km @ sz @ sf).kron_eye(N) @ np.diag(2.0 * m.zeta * m.omega_rad_s))
        j += N
    M = (0.5 * (M + M.T)).reduce(rtol)
    Minv = M.inv().reduce(rtol)
    gyro = [3, 4, 5] + [6 + jnames.index(a.name) for a in sc.momentum_joints] if sc.has_momentum else []
    Kee = LFR.blockdiag(Kd[1:]) if nm else None
    Cee = LFR.blockdiag(Cd[1:]) if nm else None

    # ---- inverse model
    inputs = list(sg.WRENCH) + [sg.joint_torque(x) for x in jnames]
    outputs = list(sg.MOTION) + [sg.joint_accel(x) for x in jnames]
    states = []
    for a in sc.appendages:
        states += sg.modal_states(a.name, a.modal.n_modes)
    ng = len(gyro)
    states += [sg.RATE[i - 3] if i < 6 else sg.joint_rate(jnames[i - 6]) for i in gyro]
    if nm or ng:
        # one product Z = Minv @ Y gives every block of the inverse model:
        #   q_ddot = Minv [u ; 0] - Minv [0 ; K eta + C eta_dot] - Minv G q_dot[gyro]
        cols = []
        if nm:
            cols.append(LFR.block([[np.zeros((nr, 2 * nm))], [LFR.hstack([-Kee, -Cee])]]))
        if ng:
            Sg = np.zeros((n, ng))
            Sg[gyro, np.arange(ng)] = 1.0
            cols.append(-(Gy.reduce(rtol) @ Sg))
        cols.append(np.vstack([np.eye(nr), np.zeros((nm, nr))]))
        Y = LFR.hstack(cols)
        Z = Minv @ Y  # (n, 2 nm + ng + nr): columns [eta, eta_dot, q_dot[gyro], u]
        order, off = [], 0
        for a in sc.appendages:
            N = a.modal.n_modes
            order += list(range(off, off + N)) + list(range(nm + off, nm + off + N))
            off += N
        nx = 2 * nm + ng
        Pm = np.eye(nx)[order + list(range(2 * nm, nx))]  # state order of the block-diagram model
        # S = [[A, B], [C, D]] = K0 + L Z with A = [[0, I, 0], [Z_e], [Z_gyro]], C, D from Z_r
        K0 = np.zeros((nx + nr, nx + nr))
        K0[:nm, nm:2 * nm] = np.eye(nm)
        Lr = np.zeros((nx + nr, n))
        Lr[nm:2 * nm, nr:] = np.eye(nm)
        Lr[2 * nm + np.arange(ng), gyro] = 1.0
        Lr[nx:, :nr] = np.eye(nr)
        T = np.eye(nx + nr)
        T[:nx, :nx] = Pm
        S = (T @ (Lr @ Z + K0)) @ T.T
        sys = UncertainSystem(S, nx, tuple(inputs), tuple(outputs), tuple(states), f"lft[{sc.name}]")
    else:
        sys = UncertainSystem(Minv, 0, tuple(inputs), tuple(outputs), (), f"lft[{sc.name}]")
    if positions != "none":
        pairs = sdt.position_pairs(sc)
        pairs = pairs if positions == "all" else pairs[:3]
        sys = add_position_outputs_lfr(sys, pairs) if not ng else _add_positions_gyro_lfr(sys, pairs)
    before = sys.repetitions()
    sys = sys.reduce(rtol)
    return SpacecraftLFT(sys, sc, cfg, before, sys.repetitions())
