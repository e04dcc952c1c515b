"""Linearisation of the Exudyn model at rest: M, D, K in the constraint nullspace, named I/O.

Exudyn's ``ComputeLinearizedSystem`` (through :meth:`~mbs_jitter.hifi.exudyn_adapter.HifiModel.linearized_matrices`) gives the mass, damping and stiffness matrices in all
second-order coordinates and the constraint nullspace ``N`` (``q = N^T z``); the model is
projected to ``N M N^T z'' + N D N^T z' + N K N^T z = N B u``. Exudyn returns no input or
output maps; they are built here from the Euler-parameter rotation Jacobians ``G`` of the
nodes at the reference state (a small global rotation is ``G dp``):

- a hub torque ``T`` (Rb = global at the reference) has the generalised force ``G_hub^T T``;
- a drive torque ``C_m`` (on the array, positive about the joint axis ``a``, reaction on the
  hub) has ``G_wing^T a C_m`` on the wing frame and ``-G_hub^T a C_m`` on the hub;
- the hub attitude is ``G_hub dp_hub``, the joint angle ``a^T (G_wing dp_wing - G_hub dp_hub)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from mbs_io import read_only
from mbs_jitter import signals as sg
from mbs_jitter.hifi.exudyn_adapter import HifiModel

__all__ = ["LinearizedHifi", "linearize", "ZERO_FREQUENCY_HZ"]

#: eigenfrequencies below this are the free rigid-body and joint motions, Hz
ZERO_FREQUENCY_HZ = 1e-4


@dataclass(frozen=True)
class LinearizedHifi:
    """The linearised high-fidelity model (SI units).

    Attributes
    ----------
    system : control.StateSpace
        python-control StateSpace; inputs ``T_x, T_y, T_z, Cm_<joint>``; outputs
        ``att_x..z`` [rad], ``rate_x..z`` [rad/s], ``theta_<joint>`` [rad], ``thetad_<joint>`` [rad/s].
    M, D, K : ndarray, shape (nz, nz)
        projected mass, damping and stiffness matrices.
    frequencies_hz : ndarray
        ascending undamped eigenfrequencies above :data:`ZERO_FREQUENCY_HZ`, Hz.
    n_zero : int
        number of rigid-body / free-joint eigenvalues (below the threshold).
    tilts_deg : dict
        joint name -> tilt of the linearisation point, deg.
    joint_inertia_kg_m2 : ndarray, shape (n_joints,)
        instantaneous inertia each joint sees, ``1 / (c M^-1 b)``
        with ``b`` its torque's generalised force and ``c`` its angle's row (modes and hub free), kg m^2.
    assumptions : tuple of str
        statements the model rests on.
    """

    system: object
    M: np.ndarray
    D: np.ndarray
    K: np.ndarray
    frequencies_hz: np.ndarray
    n_zero: int
    tilts_deg: dict
    joint_inertia_kg_m2: np.ndarray
    assumptions: tuple[str, ...]


def linearize(model: HifiModel) -> LinearizedHifi:
    """Linearise the Exudyn model at its reference (initial) state.

    Parameters
    ----------
    model : HifiModel
        from :func:`mbs_jitter.hifi.exudyn_adapter.build_model`.

    Returns
    -------
    LinearizedHifi
        the linearised model.
    """
    M, K, D, N = model.linearized_matrices(singular_values_tolerance=1e-12)
    nq = M.shape[0]
    joints = model.joint_items
    names_in = list(sg.WRENCH[3:]) + [sg.joint_torque(j.name) for j in joints]
    names_out = (list(sg.ATTITUDE) + list(sg.RATE) + [sg.joint_angle(j.name) for j in joints]
                 + [sg.joint_rate(j.name) for j in joints])
    B = np.zeros((nq, len(names_in)))
    Cq = np.zeros((3 + len(joints), nq))
    ih, Gh = model.rotation_jacobian(model.hub_node)
    B[ih:ih + 4, 0:3] = Gh.T
    Cq[0:3, ih:ih + 4] = Gh
    for k, j in enumerate(joints):
        iw, Gw = model.rotation_jacobian(j.node_rigid)
        a = j.axis_b
        B[iw:iw + 4, 3 + k] += Gw.T @ a
        B[ih:ih + 4, 3 + k] -= Gh.T @ a
        Cq[3 + k, iw:iw + 4] = a @ Gw
        Cq[3 + k, ih:ih + 4] -= a @ Gh
    Mz, Dz, Kz = N @ M @ N.T, N @ D @ N.T, N @ K @ N.T
    Bz, Cz = N @ B, Cq @ N.T
    nz = Mz.shape[0]
    Minv = np.linalg.inv(Mz)
    A = np.block([[np.zeros((nz, nz)), np.eye(nz)], [-Minv @ Kz, -Minv @ Dz]])
    Bs = np.vstack([np.zeros((nz, Bz.shape[1])), Minv @ Bz])
    nj = len(joints)
    Cs = np.zeros((len(names_out), 2 * nz))
    Cs[0:3, :nz] = Cz[0:3]
    Cs[3:6, nz:] = Cz[0:3]
    Cs[6:6 + nj, :nz] = Cz[3:]
    Cs[6 + nj:, nz:] = Cz[3:]
    states = [f"z{i + 1}" for i in range(nz)] + [f"zd{i + 1}" for i in range(nz)]
    sys = ct.ss(A, Bs, Cs, np.zeros((len(names_out), len(names_in))), inputs=names_in, outputs=names_out,
                states=states, name="hifi_linearized")
    lam = np.linalg.eigvals(np.linalg.solve(Mz, Kz))
    f = np.sqrt(np.clip(np.real(lam), 0.0, None)) / (2 * np.pi)
    f = np.sort(f)
    n_zero = int(np.sum(f < ZERO_FREQUENCY_HZ))
    tilts = {n: float(np.degrees(a)) for n, a in model.spacecraft.tilts_rad().items()}
    j_inst = np.array([1.0 / float(Cz[3 + k] @ Minv @ Bz[:, 3 + k]) for k in range(nj)])
    return LinearizedHifi(sys, read_only(Mz), read_only(Dz), read_only(Kz), read_only(f[n_zero:]), n_zero, tilts,
                          read_only(j_inst),
                          model.assumptions + ("linearised at rest about the initial state (zero rates, zero modal "
                                               "coordinates)",))
