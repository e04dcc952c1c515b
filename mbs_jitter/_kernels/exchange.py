"""The co-simulation exchange of a run's pre-step function, compiled: one call a multibody step.

:func:`exchange` does in one numba call what the pre-step function of :func:`mbs_jitter.hifi.simulate.simulate`
needs between reading the engine's coordinates and setting its torque loads:

1. the readings (:func:`mbs_jitter._kernels.hifi.read_state`): hub attitude and rate, joint angles,
   rates and accelerations, and the modal coordinates, recorded at step ``k``;
2. the PD of Eq. (14), saturated per axis, sampled every ``pd_every`` steps and held;
3. the rest torque on each joint ``T_k = J_loc alpha_k - Cbar_{k-1}``, held over the step at its
   predicted mean ``1.5 T_k - 0.5 T_{k-1}``, and the joint inputs of the SADM kernel (drive sense applied);
4. the SADM macro step (:func:`mbs_jitter._kernels.sadm.cosim_macro`, the stepper's own arrays, see
   :class:`mbs_jitter._kernels.sadm.CosimKernelArgs`);
5. the torque loads: the mean SADM torque on each array about its axis (in the array frame), and the hub's
   body-fixed torque (PD, drive reactions, rotor reactions), recorded at step ``k``.

The run's own arrays travel in four packed buffers (:class:`ExchangeBuffers`: parameters, work, indices,
records) because numba's dispatch costs about 0.2 us an array argument (measured on a loaded machine: 46
arguments, 40 of them arrays, 10 us a call; one argument 0.8 us); 29 arguments remain, 16 of them the SADM
stepper's own arrays. These go one by one, not as the stepper's :class:`~mbs_jitter._kernels.sadm.CosimKernelArgs`
record: numba types a named-tuple argument on a slower path (measured on a loaded machine, the same 17 arrays
and a step: 5.8 us a call as one record, 2.5 us one by one), and this call is made every multibody step.
Plain numba on arrays: no engine, plotting or configuration imports. The Python side of a step is then three
coordinate reads, this call and one load write per body.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mbs_jitter._kernels.hifi import read_state
from mbs_jitter._kernels.sadm import C_HUB, C_MEAN, cosim_macro

__all__ = ["exchange", "ExchangeBuffers", "PD_KP", "PD_KV", "PD_TMAX", "PD_EVERY", "N_PD"]

#: layout of the PD parameters: kp (3) [1/s], kv (3) [N m s/rad], saturation [N m], sampling (steps)
PD_KP, PD_KV, PD_TMAX, PD_EVERY, N_PD = 0, 3, 6, 7, 8
#: record columns before the joint columns: attitude (3) [rad], body rate (3) [rad/s], PD torque (3) [N m]
R_ATT, R_RATE, R_TPD, R_JOINTS = 0, 3, 6, 9
#: index buffer: hub EP index, number of joints, number of recorded modal coordinates, then the wings' EP
#: indices and the modal coordinates' indices
I_HUB, I_NJ, I_NM, I_WINGS = 0, 1, 2, 3


class ExchangeBuffers:
    """The packed arrays of :func:`exchange` for ``n_joints`` joints, ``n_modes`` recorded modal coordinates and
    ``n_steps`` steps, with named views (writable numpy views into the buffers).

    Buffers: ``par`` (float parameters: PD, ``jloc`` [kg m^2], ``sense`` [+-1], ``axes_a``, ``axes_b`` (n_j, 3),
    ``lead``), ``wk`` (float work: ``mem`` (n_j, 2) previous mean SADM torque and rest torque [N m], ``tp`` (3,)
    PD torque held [N m], ``thdd`` (n_j,) joint accelerations [rad/s^2], ``loads`` (n_j + 1, 3) the torque loads
    of the arrays (in Ra) then the hub (in Rb) [N m], ``loads_prev`` the loads of the previous step), ``idx``
    (int64: ``I_*`` layout) and ``rec`` ((n_steps + 1, 9 + 4 n_j + n_modes) records: ``att``, ``rate``, ``tpd``,
    ``theta``, ``thetad``, ``cm``, ``cmhub``, ``eta`` column views).
    """

    def __init__(self, n_joints: int, n_modes: int, n_steps: int):
        nj, nm = int(n_joints), int(n_modes)
        self.n_joints, self.n_modes = nj, nm
        self.par = np.zeros(N_PD + 8 * nj + 1)
        self.wk = np.zeros(2 * nj + 3 + nj + 6 * (nj + 1))
        self.idx = np.zeros(I_WINGS + nj + nm, dtype=np.int64)
        self.rec = np.zeros((int(n_steps) + 1, R_JOINTS + 4 * nj + nm))
        p, w, r = self.par, self.wk, self.rec
        self.pdp = p[:N_PD]
        o = N_PD
        self.jloc, self.sense = p[o:o + nj], p[o + nj:o + 2 * nj]
        o += 2 * nj
        self.axes_a = p[o:o + 3 * nj].reshape(nj, 3)
        self.axes_b = p[o + 3 * nj:o + 6 * nj].reshape(nj, 3)
        self.mem = w[:2 * nj].reshape(nj, 2)
        self.tp = w[2 * nj:2 * nj + 3]
        self.thdd = w[2 * nj + 3:3 * nj + 3]
        o = 3 * nj + 3
        self.loads = w[o:o + 3 * (nj + 1)].reshape(nj + 1, 3)
        self.loads_prev = w[o + 3 * (nj + 1):o + 6 * (nj + 1)].reshape(nj + 1, 3)
        self.att, self.rate, self.tpd = r[:, R_ATT:R_ATT + 3], r[:, R_RATE:R_RATE + 3], r[:, R_TPD:R_TPD + 3]
        j = R_JOINTS
        self.theta, self.thetad = r[:, j:j + nj], r[:, j + nj:j + 2 * nj]
        self.cm, self.cmhub = r[:, j + 2 * nj:j + 3 * nj], r[:, j + 3 * nj:j + 4 * nj]
        self.eta = r[:, j + 4 * nj:]
        self.idx[I_NJ], self.idx[I_NM] = nj, nm

    def set_lead(self, lead: float) -> None:
        """The loads set are ``(1 + lead) L_k - lead L_{k-1}`` of the step's loads ``L`` (0: ``L_k``, held)."""
        self.par[-1] = float(lead)

    def set_indices(self, i_hub: int, i_wings, i_modes) -> None:
        """The hub's and the wings' first Euler-parameter indices and the recorded modal coordinates' indices."""
        nj = self.n_joints
        self.idx[I_HUB] = int(i_hub)
        self.idx[I_WINGS:I_WINGS + nj] = np.asarray(i_wings, np.int64)
        self.idx[I_WINGS + nj:] = np.asarray(i_modes, np.int64)


@njit(cache=True)
def exchange(q, qd, qdd, qref, idx, R0s, Rjs, par, wk, rec, k,
             fp, ip, sched_t, sched_w, sched_th, traj, state, bridge, energy, step0, nsub, out_mean, out_state,
             out_energy, out_nmicro, fail, joint, res):
    """One multibody step's exchange; returns the SADM kernel's status (``sadm.ST_OK`` when it went well).

    Parameters
    ----------
    q, qd, qdd, qref : as :func:`mbs_jitter._kernels.hifi.read_state`.
    idx, par, wk, rec : the packed buffers of :class:`ExchangeBuffers` (indices, parameters, work, records).
    R0s, Rjs : (n_j, 3, 3) the joints' frames in the hub and array frames.
    k : step index (row of the records).
    fp ... res : the SADM stepper's kernel arrays and step (:class:`mbs_jitter._kernels.sadm.CosimKernelArgs`).
    """
    nj = idx[I_NJ]
    nm = idx[I_NM]
    i_wings = idx[I_WINGS:I_WINGS + nj]
    thdd = wk[2 * nj + 3:3 * nj + 3]
    j0 = R_JOINTS
    read_state(q, qd, qdd, qref, idx[I_HUB], i_wings, R0s, Rjs, rec[k, R_ATT:R_ATT + 3], rec[k, R_RATE:R_RATE + 3],
               rec[k, j0:j0 + nj], rec[k, j0 + nj:j0 + 2 * nj], thdd)
    e0 = j0 + 4 * nj
    for m in range(nm):
        rec[k, e0 + m] = q[idx[I_WINGS + nj + m]]
    t0 = 2 * nj  # tp in wk
    if k % int(par[PD_EVERY]) == 0:
        tmax = par[PD_TMAX]
        for a in range(3):
            v = -par[PD_KV + a] * (par[PD_KP + a] * rec[k, R_ATT + a] + rec[k, R_RATE + a])
            wk[t0 + a] = min(tmax, max(-tmax, v))
    oj, os_ = N_PD, N_PD + nj  # jloc, sense in par
    for i in range(nj):
        s = par[os_ + i]
        joint[i, 0] = s * rec[k, j0 + i]
        joint[i, 1] = s * rec[k, j0 + nj + i]
        tr = par[oj + i] * thdd[i] - wk[2 * i]
        joint[i, 2] = s * ((1.5 * tr - 0.5 * wk[2 * i + 1]) if k > 0 else tr)
        wk[2 * i + 1] = tr
    status = cosim_macro(fp, ip, sched_t, sched_w, sched_th, traj, state, bridge, energy, step0, nsub, out_mean,
                         out_state, out_energy, out_nmicro, fail, joint, False, res)
    oa, ob = N_PD + 2 * nj, N_PD + 5 * nj  # axes_a, axes_b in par
    ol = 3 * nj + 3  # loads in wk
    h0, h1, h2 = wk[t0], wk[t0 + 1], wk[t0 + 2]
    for i in range(nj):
        s = par[os_ + i]
        c = s * res[i, C_MEAN]  # about the joint axis, on the array
        ch = s * res[i, C_HUB]  # on the hub: the reaction -C and the rotor's reaction
        for a in range(3):
            wk[ol + 3 * i + a] = c * par[oa + 3 * i + a]
        h0 += ch * par[ob + 3 * i]
        h1 += ch * par[ob + 3 * i + 1]
        h2 += ch * par[ob + 3 * i + 2]
        rec[k, j0 + 2 * nj + i] = c
        rec[k, j0 + 3 * nj + i] = ch
        wk[2 * i] = c
    wk[ol + 3 * nj] = h0
    wk[ol + 3 * nj + 1] = h1
    wk[ol + 3 * nj + 2] = h2
    lead = par[par.shape[0] - 1]
    if lead != 0.0:
        op = ol + 3 * (nj + 1)
        for r in range(3 * (nj + 1)):
            v = wk[ol + r]
            wk[ol + r] = (1.0 + lead) * v - lead * wk[op + r]
            wk[op + r] = v
    rec[k, R_TPD] = wk[t0]
    rec[k, R_TPD + 1] = wk[t0 + 1]
    rec[k, R_TPD + 2] = wk[t0 + 2]
    return status
