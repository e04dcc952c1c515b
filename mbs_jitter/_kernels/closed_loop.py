"""Compiled multi-rate closed loop: structure (exact ZOH) x SADM kernel (fine step) x digital PD.

Plain floats and arrays only; imports numpy, numba and the SADM kernel. One call runs a
whole chunk of a case: no Python per structure step. The arguments are grouped in named
tuples (numba compiles them as tuples): the structure, the PD, the SADM stepper's arrays and
the histories written.

Per structure step k (one SADM macro step):

1. the structure outputs at the start of the step, ``y = C x`` (attitude, rate, joint angle
   and rate; no feedthrough on these rows);
2. every ``n_ctrl`` steps the PD updates the wheel torque from the sampled attitude and rate
   (``T = -K_v (K_p (att - ref) + rate)``, clipped per axis at ``+-T_max``), held in between;
3. the SADM kernel advances one structure step with the ``local`` scheme: the joint starts
   from the structure's angle and rate (in the SADM's sense ``s_i``), with the local inertia ``J_loc,i = 1 / D_ii``
   (the inverse of the torque-to-joint-acceleration feedthrough) and the rest torque
   ``s_i J_loc,i (a_rest + sum_{j != i} D_ij Cm_j + D_iT T)`` held over the step, where
   ``a_rest`` is the mean of ``C_dd,i x`` at the start and at the predicted end of the step
   (the structure advanced with the last step's inputs): second order in the step where the
   value at the start alone is first order; the other wings' torques are those of the previous step;
4. the structure advances with the step means: ``x <- A_d x + B_d u``, ``u = [T + T_rot, Cm]``
   where ``Cm_i = s_i Cbar_i`` is the mean SADM torque on the joint and ``T_rot`` the mean
   rotor reaction on the hub ``s_i (C_hub,i + Cbar_i) a_i``.

Histories are written every ``n_store`` steps (point values of the states, means of the
torques over the storage interval); the attitude is also written at every step for the metrics.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from mbs_jitter._kernels import sadm as K
from mbs_jitter._kernels.sadm import CosimKernelArgs

__all__ = ["StructureArrays", "ControlArrays", "OutputArrays", "run_closed_loop"]


class StructureArrays(NamedTuple):
    """The discretised structure as the compiled loop reads it (n states, m = 3 + n_w inputs, n_w wings).

    Attributes
    ----------
    starts, ad_blocks : (n_b + 1,) int64, (n_b, b, b) the block-diagonal ZOH state matrix (block k covers
        the states ``starts[k]:starts[k+1]``).
    bd : (n, m) ZOH input matrix, inputs [T_x, T_y, T_z, Cm_1..Cm_nw].
    c_out : (6 + 2 n_w, n) outputs [att_x, att_y, att_z, rate_x, rate_y, rate_z, theta_1, thetad_1, ...].
    c_dd, d_dd : (n_w, n), (n_w, m) joint-acceleration rows.
    c_dd_ad, c_dd_bd : (n_w, n), (n_w, m) ``c_dd @ ad`` and ``c_dd @ bd``: the joint-acceleration rows
        at the end of the step, for the predicted rest torque.
    jloc_kg_m2 : (n_w,) local joint inertia 1 / d_dd[i, 3 + i].
    sense : (n_w,) +1 / -1, sense of the SADM's positive rotation about the joint axis.
    axis_b : (n_w, 3) joint axes in the hub frame.
    """

    starts: np.ndarray
    ad_blocks: np.ndarray
    bd: np.ndarray
    c_out: np.ndarray
    c_dd: np.ndarray
    d_dd: np.ndarray
    c_dd_ad: np.ndarray
    c_dd_bd: np.ndarray
    jloc_kg_m2: np.ndarray
    sense: np.ndarray
    axis_b: np.ndarray


class ControlArrays(NamedTuple):
    """The digital PD: gains, saturation, reference and rate.

    Attributes
    ----------
    kp_per_s, kv_N_m_s : (3,) PD gains per hub axis (``T = -kv (kp (att - ref) + rate)``).
    torque_limit_N_m : wheel torque saturation per axis.
    att_ref_rad : (3,) attitude reference.
    n_ctrl : structure steps per control update.
    """

    kp_per_s: np.ndarray
    kv_N_m_s: np.ndarray
    torque_limit_N_m: float
    att_ref_rad: np.ndarray
    n_ctrl: int


class OutputArrays(NamedTuple):
    """Where one call writes (slices of the case's histories).

    Attributes
    ----------
    att_full : (n_steps + 1, 3) attitude at every step boundary.
    store_y : (n_steps // n_store + 1, 6 + 2 n_w) stored outputs at the storage instants.
    store_u : (n_steps // n_store, 6 + n_w) means over each storage interval of the wheel torque (3),
        the rotor reaction (3, hub axes) and the joint torques Cm (n_w).
    progress : (1,) int64, the number of steps done (read after the call).
    """

    att_full: np.ndarray
    store_y: np.ndarray
    store_u: np.ndarray
    progress: np.ndarray


@njit(cache=True)
def run_closed_loop(
    structure: StructureArrays, control: ControlArrays, sadm: CosimKernelArgs, x: np.ndarray, carry: np.ndarray,
    step0: int, n_steps: int, n_store: int, out: OutputArrays,
) -> int:
    """Run ``n_steps`` structure steps; returns the SADM status (``K.ST_OK`` when all went well).

    Parameters (SI units; n states, m = 3 + n_w inputs, n_w wings)
    ----------
    structure : the discretised structure (:class:`StructureArrays`).
    control : the digital PD (:class:`ControlArrays`).
    sadm : the SADM stepper's kernel arrays (:class:`mbs_jitter._kernels.sadm.CosimKernelArgs`), advanced in
        place; its ``step0`` is not read (the fine step of the call is the argument ``step0``).
    x : (n,) structure state, advanced in place.
    carry : (6 + n_w,) held values between calls, in place: wheel torque (3), rotor reaction (3) and
        joint torques (n_w) of the last step. A run may be split into calls of whole storage
        intervals and whole control periods (``step0`` advanced by ``n_steps nsub``).
    step0 : the SADM fine step at the start of the call.
    n_steps : structure steps of this call.
    n_store : structure steps per stored sample.
    out : the histories written (:class:`OutputArrays`).
    """
    starts, ad_blocks, bd, c_out, c_dd, d_dd, c_dd_ad, c_dd_bd, jloc, sgn, axis_b = structure
    kp, kv, t_max, att_ref, n_ctrl = control
    (fp, ip, sched_t, sched_w, sched_th, traj, state, bridge, energy, nsub, _,
     out_mean, out_state, out_energy, out_nmicro, fail, joint, res) = sadm
    att_full, store_y, store_u, progress = out
    n = x.shape[0]
    m = bd.shape[1]
    nw = jloc.shape[0]
    ny = c_out.shape[0]
    y = np.zeros(ny)
    u = np.zeros(m)
    tw = carry[0:3]
    trot = carry[3:6]
    cm = carry[6:6 + nw]
    acc_u = np.zeros(6 + nw)
    xn = np.zeros(n)
    step = step0
    for k in range(n_steps):
        # 1. outputs at the start of the step (the rates only when the PD or the storage reads them)
        full = (k % n_ctrl == 0) or (k % n_store == 0)
        for i in range(ny):
            if (not full) and 3 <= i < 6:
                continue
            s = 0.0
            for j in range(n):
                s += c_out[i, j] * x[j]
            y[i] = s
        for i in range(3):
            att_full[k, i] = y[i]
        if k % n_store == 0:
            r = k // n_store
            for i in range(ny):
                store_y[r, i] = y[i]
        # 2. digital PD, zero-order hold
        if k % n_ctrl == 0:
            for i in range(3):
                t = -kv[i] * (kp[i] * (y[i] - att_ref[i]) + y[3 + i])
                if t > t_max:
                    t = t_max
                elif t < -t_max:
                    t = -t_max
                tw[i] = t
        # 3. SADM: local scheme
        for i in range(3):
            u[i] = tw[i] + trot[i]
        for w in range(nw):
            u[3 + w] = cm[w]
        for w in range(nw):
            # rest acceleration at the start and predicted at the end (inputs of the last step held)
            a0 = 0.0
            a1 = 0.0
            for j in range(n):
                a0 += c_dd[w, j] * x[j]
                a1 += c_dd_ad[w, j] * x[j]
            for j in range(m):
                a1 += c_dd_bd[w, j] * u[j]
            rest = 0.0
            for i in range(3):
                rest += d_dd[w, i] * u[i]
            for v in range(nw):
                if v != w:
                    rest += d_dd[w, 3 + v] * u[3 + v]
            acc = 0.5 * (a0 + a1) + rest
            joint[w, 0] = sgn[w] * y[6 + 2 * w]
            joint[w, 1] = sgn[w] * y[7 + 2 * w]
            joint[w, 2] = sgn[w] * jloc[w] * acc
            joint[w, 3] = jloc[w]
        status = K.cosim_macro(fp, ip, sched_t, sched_w, sched_th, traj, state, bridge, energy, step, nsub,
                               out_mean, out_state, out_energy, out_nmicro, fail, joint, False, res)
        if status != K.ST_OK:
            progress[0] = k
            return status
        step += nsub
        for i in range(3):
            trot[i] = 0.0
        for w in range(nw):
            cm[w] = sgn[w] * res[w, K.C_MEAN]
            extra = sgn[w] * (res[w, K.C_HUB] + res[w, K.C_MEAN])
            for i in range(3):
                trot[i] += extra * axis_b[w, i]
        # 4. structure step with the step means
        for i in range(3):
            u[i] = tw[i] + trot[i]
        for w in range(nw):
            u[3 + w] = cm[w]
        for b in range(starts.shape[0] - 1):
            i0 = starts[b]
            sz = starts[b + 1] - i0
            for i in range(sz):
                s = 0.0
                for j in range(sz):
                    s += ad_blocks[b, i, j] * x[i0 + j]
                for j in range(m):
                    s += bd[i0 + i, j] * u[j]
                xn[i0 + i] = s
        for i in range(n):
            x[i] = xn[i]
        for i in range(3):
            acc_u[i] += tw[i]
            acc_u[3 + i] += trot[i]
        for w in range(nw):
            acc_u[6 + w] += cm[w]
        if (k + 1) % n_store == 0:
            r = k // n_store
            for i in range(6 + nw):
                store_u[r, i] = acc_u[i] / n_store
                acc_u[i] = 0.0
        progress[0] = k + 1
    # attitude and stored outputs at the end
    for i in range(ny):
        s = 0.0
        for j in range(n):
            s += c_out[i, j] * x[j]
        y[i] = s
    for i in range(3):
        att_full[n_steps, i] = y[i]
    if n_steps % n_store == 0:
        r = n_steps // n_store
        for i in range(ny):
            store_y[r, i] = y[i]
    return K.ST_OK
