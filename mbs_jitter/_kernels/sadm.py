"""Compiled fixed-step kernel of the solar array drive mechanism (SADM).

Plain functions on floats and arrays, compiled with numba (``cache=True``, so a
second process loads the machine code instead of recompiling). This module
imports nothing but numpy and numba: the validated parameter sets, the result
objects, the co-simulation stepper and the plots live in :mod:`mbs_jitter.sadm`.

The model (Sanfedino et al. 2017, section 2)
-------------------------------------------
Per wing: a two-phase permanent-magnet stepper motor, Eq. (7)-(10), driven by
its two phase current loops; a gearbox, Eq. (12)-(13), whose output spring
``K_Gear (theta/N_red - theta_G)`` drives the load and reacts on the rotor with
``-(K_Gear/N_red)(theta/N_red - theta_G)``; a load that is either the rigid
inertia ``J_Gear + J_SA`` (monolithic run), a prescribed joint trajectory
(co-simulation macro step, the polynomial ``theta_G(tau) = c0 + c1 tau + c2
tau^2 + c3 tau^3`` given by the external structure), or a local inertia of the
structure with a constant torque of the rest of the structure (co-simulation). One reference generator
(one driver) feeds every wing; each wing has its own current loops and state.

Reference currents (micro-step, Eq. 11, any mu >= 1; mu = 1 is the full step,
each phase current in {0, +Ipeak, -Ipeak})::

    n = floor(theta_cmd / (alpha_full / mu)),  phi = n * (pi/2) / mu
    iA_ref = Ipeak cos(phi),  iB_ref = Ipeak sin(phi)

With Eq. (9) this gives ``T_em = p Psi_m Ipeak sin(phi - p theta)``: the rotor
is held at ``p theta = phi`` and a positive speed command turns it positively
(Eq. 11 with ``theta_e = pi/2 - phi``, the same sequence read the other way).

Current loop per phase (Fig. 5): the measured current passes a first-order
anti-aliasing filter (exact discretisation); a PI controller (gains in V/A,
conditional-integration anti-windup, output clipped to +-V_bus) gives the
voltage command u; then, per fidelity level:

- ``FID_SWITCHED``: the duty d = u / V_bus is compared with a triangular carrier
  in [-1, 1] by a comparator with hysteresis band +-delta (the hysteresis of the
  current band referred to the comparator input, delta = band Kp / V_bus). The
  bipolar H-bridge applies +-V_bus. The half period of the carrier is an integer
  number of fine steps, so the carrier is monotonic within a step and the
  switching instant inside the step is located exactly; the step's phase voltage
  is its exact volt-seconds over the step.
- ``FID_AVERAGED``: the bridge voltage is d V_bus = clip(u).
- ``FID_IDEAL``: ideal current sources, i = i_ref (the loop is bypassed; the
  "electrical input" is then the power the source must deliver).

Integration scheme (chosen for stability with switching and friction)
-------------------------------------------------------------------
Per fine step h, in this order:

1. Electrical: the R-L phase is solved exactly over the step for the step's
   constant voltage and the back-EMF frozen at the start of the step,
   ``i1 = a i0 + (1 - a)(v + e)/R``, ``a = exp(-h R / L)``: unconditionally
   stable, exact for the PWM volt-seconds.
2. Mechanics: semi-implicit (symplectic) Euler, velocities first with the torques
   of the positions at the start of the step and the new currents, then
   positions with the new velocities. Friction is linearly implicit: the
   regularised Coulomb term ``-B_st w / sqrt(w^2 + eps^2)`` (the physical reading
   of the paper's ``B_st |w|``) and the viscous term are linearised about the
   velocity at the start of the step, so the stiff slope ``B_st / eps`` near
   zero speed cannot destabilise the step.

The sine and cosine of the electrical angle ``p theta`` are carried from step to
step by a rotation through ``p (theta1 - theta0)`` (Taylor series, exact to rounding
for increments below 1e-2 rad, else recomputed), and recomputed exactly at the start
of every call and output interval, so no phase error accumulates.

The positions of both bodies are read at the start of the step for the spring,
so the action and reaction of the gearbox balance exactly (momentum of the pair
is conserved by the spring). Outputs are means over each output interval
(boxcar, which also removes the PWM ripple at multiples of the output rate) and
end-of-interval snapshots, so memory stays bounded for long runs. Each wing runs a
whole call on local scalars (the wings share only the references, recomputed
identically for each), which keeps the state in registers.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

# --- fidelity levels and load modes (int flags)
FID_SWITCHED = 0
FID_AVERAGED = 1
FID_IDEAL = 2
LOAD_RIGID = 0
LOAD_PRESCRIBED = 1
LOAD_LOCAL = 2

# --- float parameter vector layout
P_H = 0  # fine step h [s]
P_P = 1  # pole pairs p [-]
P_KT = 2  # torque constant p Psi_m [N m / A]
P_R = 3  # phase resistance [Ohm]
P_L = 4  # phase inductance [H]
P_J = 5  # rotor inertia [kg m^2]
P_BST = 6  # motor Coulomb friction [N m]
P_BDYN = 7  # motor viscous friction [N m s / rad]
P_EPS = 8  # motor friction regularisation speed [rad/s]
P_KD = 9  # detent amplitude [N m]
P_IPEAK = 10  # phase peak current [A]
P_VBUS = 11  # bus voltage [V]
P_KP = 12  # PI proportional gain [V/A]
P_KI = 13  # PI integral gain [V/(A s)]
P_HYST = 14  # comparator hysteresis in duty units [-]
P_AAF = 15  # anti-aliasing filter coefficient 1 - exp(-2 pi f_aa h) [-]
P_NRED = 16  # gearbox reduction [-]
P_KG = 17  # gearbox stiffness (output side) [N m / rad]
P_JOUT = 18  # rigid load inertia J_Gear + J_SA [kg m^2]
P_BSTG = 19  # gearbox Coulomb friction [N m]
P_BDYNG = 20  # gearbox viscous friction [N m s / rad]
P_EPSG = 21  # gearbox friction regularisation speed [rad/s]
P_DTH = 22  # micro-step angle of the motor, alpha_full / mu [rad]
P_IBOUND = 23  # divergence bound on the phase currents [A]
P_WBOUND = 24  # divergence bound on the rotor speed [rad/s]
N_P = 25

# --- int parameter vector layout
Q_FID = 0  # fidelity flag
Q_LOAD = 1  # load mode flag
Q_MU = 2  # micro-steps per full step
Q_HALF = 3  # carrier half period in fine steps
Q_NPER = 4  # fine steps per output interval
N_Q = 5

# --- per-wing state layout (float)
S_IA = 0
S_IB = 1
S_IFA = 2  # filtered (measured) currents [A]
S_IFB = 3
S_ZA = 4  # PI integrator states [V]
S_ZB = 5
S_TH = 6  # rotor angle [rad]
S_W = 7  # rotor speed [rad/s]
S_THG = 8  # gearbox output angle (joint angle) [rad]
S_WG = 9  # gearbox output speed [rad/s]
N_S = 10
# per-wing bridge state (int): +1 / -1 per phase
B_A = 0
B_B = 1
N_B = 2

# --- mean channels over each output interval
M_IA = 0
M_IB = 1
M_IAREF = 2
M_IBREF = 3
M_VA = 4
M_VB = 5
M_TEM = 6  # electromagnetic torque [N m]
M_TDET = 7  # detent torque [N m]
M_CM = 8  # output torque on the load (gear output) [N m]
M_W = 9
M_WG = 10
M_EA2 = 11  # squared tracking error (i - i_ref)^2 [A^2]
M_EB2 = 12
N_M = 13

# --- cumulative energies [J]
E_IN = 0  # electrical energy delivered by the bridges (or sources)
E_CU = 1  # copper losses
E_EM = 2  # work of the electromagnetic torque on the rotor
E_FM = 3  # motor friction dissipation
E_FG = 4  # gearbox friction dissipation
E_OUT = 5  # work of the spring torque on a prescribed load
E_DET = 6  # work of the detent torque on the rotor
N_E = 7

# --- status codes
ST_OK = 0
ST_CURRENT = 1
ST_NONFINITE = 2


@njit(cache=True)
def smooth_sign(w: float, eps: float) -> float:
    """Regularised sign ``w / sqrt(w^2 + eps^2)`` [-] (``eps`` in the unit of ``w``)."""
    return w / math.sqrt(w * w + eps * eps)


@njit(cache=True)
def command_angle(t: float, sched_t: np.ndarray, sched_w: np.ndarray, sched_th: np.ndarray) -> float:
    """Commanded rotor angle [rad] at time ``t`` [s] of a piecewise-constant speed schedule.

    ``sched_t`` (K,) segment start times [s] (sched_t[0] = 0), ``sched_w`` (K,)
    rotor speeds [rad/s], ``sched_th`` (K,) commanded angle at each start [rad].
    """
    k = 0
    while k + 1 < sched_t.shape[0] and t >= sched_t[k + 1]:
        k += 1
    return sched_th[k] + sched_w[k] * (t - sched_t[k])


@njit(cache=True)
def pwm_phase(d: float, s: int, c0: float, rising: bool, hyst: float, cslope: float) -> tuple[float, int]:
    """One phase of the bipolar PWM over one fine step.

    Compares the duty ``d`` (in [-1, 1]) with the triangular carrier, starting at ``c0`` and
    rising or falling with slope ``cslope`` per step, through a comparator of hysteresis ``hyst``
    whose state ``s`` is +1 (high side on) or -1. Returns the fraction of the step spent at +V_bus
    (the switching instant located exactly inside the step) and the comparator state at its end.
    """
    if rising:
        if s < 0 and c0 < d - hyst:
            s = 1
        if s > 0:
            ts = (d + hyst - c0) / cslope
            if ts < 1.0:
                return (ts if ts > 0.0 else 0.0), -1
            return 1.0, s
        return 0.0, s
    if s > 0 and c0 > d + hyst:
        s = -1
    if s < 0:
        ts = (c0 - d + hyst) / cslope
        if ts < 1.0:
            return 1.0 - (ts if ts > 0.0 else 0.0), 1
        return 0.0, s
    return 1.0, s


@njit(cache=True)
def advance(
    fp: np.ndarray,
    ip: np.ndarray,
    sched_t: np.ndarray,
    sched_w: np.ndarray,
    sched_th: np.ndarray,
    traj: np.ndarray,
    state: np.ndarray,
    bridge: np.ndarray,
    energy: np.ndarray,
    step0: int,
    n_steps: int,
    out_mean: np.ndarray,
    out_state: np.ndarray,
    out_energy: np.ndarray,
    out_nmicro: np.ndarray,
    fail: np.ndarray,
) -> int:
    """Advance every wing by ``n_steps`` fine steps from global step index ``step0``.

    Parameters
    ----------
    fp : (N_P,) float parameters (layout ``P_*``), SI units.
    ip : (N_Q,) int parameters (layout ``Q_*``).
    sched_t, sched_w, sched_th : (K,) speed schedule, see :func:`command_angle`.
    traj : (n_wings, 4) prescribed joint angle polynomial coefficients in the
        time since ``step0`` [rad, rad/s, rad/s^2, rad/s^3] in ``LOAD_PRESCRIBED``
        mode; in ``LOAD_LOCAL`` mode columns 2 and 3 are the constant external
        torque [N m] and the local inertia [kg m^2]; unused with ``LOAD_RIGID``.
    state : (n_wings, N_S) state, updated in place.
    bridge : (n_wings, N_B) int bridge states (+1 / -1), updated in place.
    energy : (n_wings, N_E) cumulative energies [J], updated in place.
    step0 : global index of the first step (time ``step0 * h``).
    n_steps : number of fine steps; a multiple of ``ip[Q_NPER]``.
    out_mean : (n_out, n_wings, N_M) means over each output interval.
    out_state : (n_out, n_wings, N_S) state at the end of each interval.
    out_energy : (n_out, n_wings, N_E) cumulative energies at the end of each interval.
    out_nmicro : (n_out,) int micro-step index at the end of each interval.
    fail : (2,) int, on divergence: global step index and wing index.

    Returns
    -------
    int
        ``ST_OK``, or ``ST_CURRENT`` / ``ST_NONFINITE`` on divergence (the
        state is then the state at the failing step).
    """
    h = fp[P_H]
    p = fp[P_P]
    kt = fp[P_KT]
    res = fp[P_R]
    ind = fp[P_L]
    jr = fp[P_J]
    bst = fp[P_BST]
    bdyn = fp[P_BDYN]
    eps = fp[P_EPS]
    kd = fp[P_KD]
    ipk = fp[P_IPEAK]
    vbus = fp[P_VBUS]
    kp = fp[P_KP]
    ki = fp[P_KI]
    hyst = fp[P_HYST]
    aaf = fp[P_AAF]
    nred = fp[P_NRED]
    kg = fp[P_KG]
    jout = fp[P_JOUT]
    bstg = fp[P_BSTG]
    bdyng = fp[P_BDYNG]
    epsg = fp[P_EPSG]
    dth = fp[P_DTH]
    ibound = fp[P_IBOUND]
    wbound = fp[P_WBOUND]
    fid = ip[Q_FID]
    load = ip[Q_LOAD]
    mu = ip[Q_MU]
    half = ip[Q_HALF]
    nper = ip[Q_NPER]
    nw = state.shape[0]

    a_el = math.exp(-h * res / ind)
    b_el = (1.0 - a_el) / res
    eps2 = eps * eps
    epsg2 = epsg * epsg
    dphi = 0.5 * math.pi / mu
    cslope = 2.0 / half  # carrier change per fine step
    inv_nper = 1.0 / nper
    kg_n = kg / nred
    nmicro0 = int(math.floor(command_angle(step0 * h, sched_t, sched_w, sched_th) / dth))

    # wings are independent but for the shared references: each wing runs the whole call
    # on local scalars (kept in registers), the references recomputed identically per wing
    for w in range(nw):
        ia = state[w, S_IA]
        ib = state[w, S_IB]
        ifa = state[w, S_IFA]
        ifb = state[w, S_IFB]
        za = state[w, S_ZA]
        zb = state[w, S_ZB]
        th = state[w, S_TH]
        om = state[w, S_W]
        thg = state[w, S_THG]
        wg = state[w, S_WG]
        sa = bridge[w, B_A]
        sb = bridge[w, B_B]
        e_in = energy[w, E_IN]
        e_cu = energy[w, E_CU]
        e_em = energy[w, E_EM]
        e_fm = energy[w, E_FM]
        e_fg = energy[w, E_FG]
        e_out = energy[w, E_OUT]
        e_det = energy[w, E_DET]
        c0t = traj[w, 0]
        c1 = traj[w, 1]
        c2 = traj[w, 2]
        c3 = traj[w, 3]
        if load == LOAD_RIGID:
            jl = jout
            text = 0.0
        else:
            jl = c3
            text = c2
        # sin and cos of the electrical angle p theta, carried by rotation from step to step
        # and recomputed exactly at the start of the call and of every output interval
        sx = math.sin(p * th)
        cx = math.cos(p * th)
        nmicro = nmicro0
        iaref = ipk * math.cos(nmicro * dphi)
        ibref = ipk * math.sin(nmicro * dphi)
        seg = 0
        m_ia = 0.0
        m_ib = 0.0
        m_iaref = 0.0
        m_ibref = 0.0
        m_va = 0.0
        m_vb = 0.0
        m_tem = 0.0
        m_tdet = 0.0
        m_cm = 0.0
        m_w = 0.0
        m_wg = 0.0
        m_ea2 = 0.0
        m_eb2 = 0.0
        iout = 0
        status = ST_OK
        for k in range(n_steps):
            gstep = step0 + k
            t = gstep * h
            # --- reference generator (the same for every wing)
            while seg + 1 < sched_t.shape[0] and t >= sched_t[seg + 1]:
                seg += 1
            thc = sched_th[seg] + sched_w[seg] * (t - sched_t[seg])
            nnew = int(math.floor(thc / dth))
            if nnew != nmicro:
                nmicro = nnew
                iaref = ipk * math.cos(nmicro * dphi)
                ibref = ipk * math.sin(nmicro * dphi)
            ia0 = ia
            ib0 = ib
            th0 = th
            w0 = om
            # back-EMF, Eq. (7)-(8)
            ea = kt * w0 * sx
            eb = -kt * w0 * cx
            if fid == FID_IDEAL:
                ia = iaref
                ib = ibref
                # voltage the ideal sources apply over the step
                va = res * 0.5 * (ia0 + ia) + ind * (ia - ia0) / h - ea
                vb = res * 0.5 * (ib0 + ib) + ind * (ib - ib0) / h - eb
            else:
                # anti-aliasing filter on the measured current
                ifa += aaf * (ia0 - ifa)
                ifb += aaf * (ib0 - ifb)
                # PI with conditional integration
                era = iaref - ifa
                erb = ibref - ifb
                ua = kp * era + za
                ub = kp * erb + zb
                if (ua < vbus and ua > -vbus) or ua * era < 0.0:
                    za += ki * h * era
                if (ub < vbus and ub > -vbus) or ub * erb < 0.0:
                    zb += ki * h * erb
                if ua > vbus:
                    ua = vbus
                elif ua < -vbus:
                    ua = -vbus
                if ub > vbus:
                    ub = vbus
                elif ub < -vbus:
                    ub = -vbus
                if fid == FID_SWITCHED:
                    # carrier over this step: c0 at its start, rising or falling
                    kc = gstep % (2 * half)
                    rising = kc < half
                    if rising:
                        c0 = -1.0 + cslope * kc
                    else:
                        c0 = 1.0 - cslope * (kc - half)
                    # each phase: comparator with hysteresis on the carrier, switching instant in the step
                    fh, sa = pwm_phase(ua / vbus, sa, c0, rising, hyst, cslope)
                    va = vbus * (2.0 * fh - 1.0)
                    fh, sb = pwm_phase(ub / vbus, sb, c0, rising, hyst, cslope)
                    vb = vbus * (2.0 * fh - 1.0)
                else:
                    va = ua
                    vb = ub
                # exact R-L step with constant voltage and frozen EMF
                ia = a_el * ia0 + b_el * (va + ea)
                ib = a_el * ib0 + b_el * (vb + eb)
            # --- mechanics, Eq. (9)-(10) and (12)-(13)
            tem = kt * (-ia * sx + ib * cx)
            # sin(4x) from sin(x), cos(x)
            tdet = -kd * 4.0 * sx * cx * (cx * cx - sx * sx)
            if load == LOAD_PRESCRIBED:
                tau = k * h
                thg0 = c0t + tau * (c1 + tau * (c2 + tau * c3))
                wg0 = c1 + tau * (2.0 * c2 + 3.0 * tau * c3)
            else:
                thg0 = thg
                wg0 = wg
            delta = th0 / nred - thg0
            # motor: linearly implicit friction, symplectic Euler
            r2 = w0 * w0 + eps2
            rs = math.sqrt(r2)
            fr = -bst * w0 / rs - bdyn * w0
            dfr = -bst * eps2 / (r2 * rs) - bdyn
            om = w0 + h * (tem + tdet - kg_n * delta + fr) / (jr - h * dfr)
            th = th0 + h * om
            if not (abs(om) <= wbound):
                status = ST_NONFINITE
            elif not (abs(ia) <= ibound and abs(ib) <= ibound):
                status = ST_CURRENT
            if status != ST_OK:
                fail[0] = gstep
                fail[1] = w
                break
            # rotate (sin, cos) by dx = p (th - th0): Taylor series, exact to rounding for |dx| < 1e-2
            dx = p * (th - th0)
            if abs(dx) < 1e-2:
                d2 = dx * dx
                sd = dx * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)))
                cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0))
                sxn = sx * cd + cx * sd
                cx = cx * cd - sx * sd
                sx = sxn
            else:
                sx = math.sin(p * th)
                cx = math.cos(p * th)
            wm = 0.5 * (w0 + om)
            frl = fr + dfr * (om - w0)
            # gearbox output
            r2g = wg0 * wg0 + epsg2
            rsg = math.sqrt(r2g)
            frg = -bstg * wg0 / rsg - bdyng * wg0
            if load == LOAD_PRESCRIBED:
                tau1 = k * h + h
                thg = c0t + tau1 * (c1 + tau1 * (c2 + tau1 * c3))
                wg = c1 + tau1 * (2.0 * c2 + 3.0 * tau1 * c3)
                cm = kg * delta + frg
                wgm = 0.5 * (wg0 + wg)
                e_fg -= frg * h * wgm
                e_out += kg * delta * h * wgm
            else:
                # rigid load, or the local inertia of a structure plus its constant torque
                dfrg = -bstg * epsg2 / (r2g * rsg) - bdyng
                wg = wg0 + h * (kg * delta + frg + text) / (jl - h * dfrg)
                thg = thg0 + h * wg
                frgl = frg + dfrg * (wg - wg0)
                cm = kg * delta + frgl
                wgm = 0.5 * (wg0 + wg)
                e_fg -= frgl * h * wgm
                if load == LOAD_LOCAL:
                    e_out += kg * delta * h * wgm
            # --- energies
            e_in += h * (va * 0.5 * (ia0 + ia) + vb * 0.5 * (ib0 + ib))
            e_cu += h * res * (ia0 * ia0 + ia0 * ia + ia * ia + ib0 * ib0 + ib0 * ib + ib * ib) / 3.0
            e_em += tem * h * wm
            e_fm -= frl * h * wm
            e_det += tdet * h * wm
            # --- output accumulation
            m_ia += ia
            m_ib += ib
            m_iaref += iaref
            m_ibref += ibref
            m_va += va
            m_vb += vb
            m_tem += tem
            m_tdet += tdet
            m_cm += cm
            m_w += wm
            m_wg += wgm
            m_ea2 += (ia - iaref) * (ia - iaref)
            m_eb2 += (ib - ibref) * (ib - ibref)
            if (k + 1) % nper == 0:
                o = out_mean[iout, w]
                o[M_IA] = m_ia * inv_nper
                o[M_IB] = m_ib * inv_nper
                o[M_IAREF] = m_iaref * inv_nper
                o[M_IBREF] = m_ibref * inv_nper
                o[M_VA] = m_va * inv_nper
                o[M_VB] = m_vb * inv_nper
                o[M_TEM] = m_tem * inv_nper
                o[M_TDET] = m_tdet * inv_nper
                o[M_CM] = m_cm * inv_nper
                o[M_W] = m_w * inv_nper
                o[M_WG] = m_wg * inv_nper
                o[M_EA2] = m_ea2 * inv_nper
                o[M_EB2] = m_eb2 * inv_nper
                m_ia = 0.0
                m_ib = 0.0
                m_iaref = 0.0
                m_ibref = 0.0
                m_va = 0.0
                m_vb = 0.0
                m_tem = 0.0
                m_tdet = 0.0
                m_cm = 0.0
                m_w = 0.0
                m_wg = 0.0
                m_ea2 = 0.0
                m_eb2 = 0.0
                so = out_state[iout, w]
                so[S_IA] = ia
                so[S_IB] = ib
                so[S_IFA] = ifa
                so[S_IFB] = ifb
                so[S_ZA] = za
                so[S_ZB] = zb
                so[S_TH] = th
                so[S_W] = om
                so[S_THG] = thg
                so[S_WG] = wg
                eo = out_energy[iout, w]
                eo[E_IN] = e_in
                eo[E_CU] = e_cu
                eo[E_EM] = e_em
                eo[E_FM] = e_fm
                eo[E_FG] = e_fg
                eo[E_OUT] = e_out
                eo[E_DET] = e_det
                if w == 0:
                    out_nmicro[iout] = nmicro
                iout += 1
                sx = math.sin(p * th)
                cx = math.cos(p * th)
        state[w, S_IA] = ia
        state[w, S_IB] = ib
        state[w, S_IFA] = ifa
        state[w, S_IFB] = ifb
        state[w, S_ZA] = za
        state[w, S_ZB] = zb
        state[w, S_TH] = th
        state[w, S_W] = om
        state[w, S_THG] = thg
        state[w, S_WG] = wg
        bridge[w, B_A] = sa
        bridge[w, B_B] = sb
        energy[w, E_IN] = e_in
        energy[w, E_CU] = e_cu
        energy[w, E_EM] = e_em
        energy[w, E_FM] = e_fm
        energy[w, E_FG] = e_fg
        energy[w, E_OUT] = e_out
        energy[w, E_DET] = e_det
        if status != ST_OK:
            return status
    return ST_OK


# --- co-simulation macro step: columns of the result array
C_MEAN = 0  # mean output torque over the macro step [N m]
C_END = 1  # output torque at the end [N m]
C_DCDW = 2  # d(output torque)/d(joint rate) at the end [N m s/rad]
C_HUB = 3  # mean torque on the hub: -C_m - J d(omega)/dt [N m]
C_TH = 4  # rotor angle at the end [rad]
C_W = 5  # rotor rate at the end [rad/s]
C_IA = 6  # phase currents at the end [A]
C_IB = 7
N_C = 8
ST_BADINPUT = 3


@njit(cache=True)
def cosim_macro(
    fp: np.ndarray,
    ip: np.ndarray,
    sched_t: np.ndarray,
    sched_w: np.ndarray,
    sched_th: np.ndarray,
    traj: np.ndarray,
    state: np.ndarray,
    bridge: np.ndarray,
    energy: np.ndarray,
    step0: int,
    nsub: int,
    out_mean: np.ndarray,
    out_state: np.ndarray,
    out_energy: np.ndarray,
    out_nmicro: np.ndarray,
    fail: np.ndarray,
    joint: np.ndarray,
    has_end: bool,
    res: np.ndarray,
) -> int:
    """One co-simulation macro step of ``nsub`` fine steps against a prescribed joint motion.

    ``joint`` (n_wings, 4): angle [rad] and rate [rad/s] at the start, and at the end
    (read when ``has_end``). With ``LOAD_PRESCRIBED`` the joint angle inside the step is
    the linear extrapolation of the start values, or the cubic Hermite through start
    and end. With ``LOAD_LOCAL`` the joint starts from the start values and moves with
    the local inertia ``joint[w, 3]`` [kg m^2] under the SADM torque plus the constant
    torque ``joint[w, 2]`` [N m] of the rest of the structure.
    ``ip[Q_NPER]`` must equal ``nsub`` (the outputs are then the means over the step).
    Results go to ``res`` (n_wings, N_C), columns ``C_*``. Returns a status ``ST_*``
    (``ST_BADINPUT`` for a non-finite joint value).
    """
    nw = state.shape[0]
    hmac = nsub * fp[P_H]
    for w in range(nw):
        th0 = joint[w, 0]
        w0 = joint[w, 1]
        if not (math.isfinite(th0) and math.isfinite(w0)):
            fail[1] = w
            return ST_BADINPUT
        traj[w, 0] = th0
        traj[w, 1] = w0
        if ip[Q_LOAD] == LOAD_LOCAL:
            # joint[w, 2]: constant torque of the rest of the structure [N m]; joint[w, 3]: local inertia
            state[w, S_THG] = th0
            state[w, S_WG] = w0
            traj[w, 2] = joint[w, 2]
            traj[w, 3] = joint[w, 3]
        elif has_end:
            th1 = joint[w, 2]
            w1 = joint[w, 3]
            if not (math.isfinite(th1) and math.isfinite(w1)):
                fail[1] = w
                return ST_BADINPUT
            d = th1 - th0
            traj[w, 2] = (3.0 * d - (2.0 * w0 + w1) * hmac) / (hmac * hmac)
            traj[w, 3] = (-2.0 * d + (w0 + w1) * hmac) / (hmac * hmac * hmac)
        else:
            traj[w, 2] = 0.0
            traj[w, 3] = 0.0
        res[w, C_W] = state[w, S_W]  # rotor rate at the start, for the hub reaction
    status = advance(
        fp, ip, sched_t, sched_w, sched_th, traj, state, bridge, energy, step0, nsub, out_mean, out_state, out_energy, out_nmicro, fail
    )
    if status != ST_OK:
        return status
    kg = fp[P_KG]
    bstg = fp[P_BSTG]
    bdyng = fp[P_BDYNG]
    epsg2 = fp[P_EPSG] * fp[P_EPSG]
    for w in range(nw):
        wj = state[w, S_WG]
        r2 = wj * wj + epsg2
        rs = math.sqrt(r2)
        res[w, C_MEAN] = out_mean[0, w, M_CM]
        res[w, C_END] = kg * (state[w, S_TH] / fp[P_NRED] - state[w, S_THG]) - bstg * wj / rs - bdyng * wj
        res[w, C_DCDW] = -bstg * epsg2 / (r2 * rs) - bdyng
        res[w, C_HUB] = -out_mean[0, w, M_CM] - fp[P_J] * (state[w, S_W] - res[w, C_W]) / hmac
        res[w, C_TH] = state[w, S_TH]
        res[w, C_W] = state[w, S_W]
        res[w, C_IA] = state[w, S_IA]
        res[w, C_IB] = state[w, S_IB]
    return ST_OK


class CosimKernelArgs(NamedTuple):
    """A co-simulation stepper's kernel arrays (:meth:`mbs_jitter.sadm.cosim.SadmStepper.kernel_args`), for a
    structure loop compiled with numba (numba compiles the record as a tuple; the closed loop of
    :mod:`mbs_jitter._kernels.closed_loop` takes it whole).

    Call, inside the compiled loop, once per macro step ``k`` (``step = step0 + k nsub``)::

        status = cosim_macro(a.fp, a.ip, a.sched_t, a.sched_w, a.sched_th, a.traj, a.state, a.bridge,
                             a.energy, step, a.nsub, a.out_mean, a.out_state, a.out_energy,
                             a.out_nmicro, a.fail, a.joint, has_end, a.res)

    after writing the joint inputs into ``joint`` (n_wings, 4) (angle, rate; then end angle and
    rate with ``has_end``, or rest torque in column 2 for the ``"local"`` scheme, column 3 holding
    the local inertia), and read ``res`` (n_wings, N_C), columns ``C_*``. The arrays are the
    stepper's own: the stepper's time is not advanced by such calls (see ``step0``).
    """

    fp: np.ndarray
    ip: np.ndarray
    sched_t: np.ndarray
    sched_w: np.ndarray
    sched_th: np.ndarray
    traj: np.ndarray
    state: np.ndarray
    bridge: np.ndarray
    energy: np.ndarray
    nsub: int
    step0: int
    out_mean: np.ndarray
    out_state: np.ndarray
    out_energy: np.ndarray
    out_nmicro: np.ndarray
    fail: np.ndarray
    joint: np.ndarray
    res: np.ndarray
