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
- ``FID_MULTIRATE`` (``"averaged-multirate"``): the ``FID_AVERAGED`` model stepped in blocks of
  up to M fine steps (below).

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

The multi-rate level (``FID_MULTIRATE``, :func:`advance_multirate`)
----------------------------------------------------------------
The averaged fine step of one phase with the PI unsaturated (``|u| < V_bus``: it integrates and
is not clipped) is affine in its state ``x = (i, i_f, z)`` (current, filtered current, PI
integrator) for a reference ``r`` and a back-EMF ``e``::

    i_f' = a_f i + (1 - a_f) i_f,   u = kp (r - i_f') + z,   z' = z + ki h (r - i_f'),
    i'   = a i + b (u + e),          a = exp(-h R / L),   b = (1 - a) / R

with the fixed point ``x*(e) = (r, r, R r - e)``. With ``y = x - x*(e)`` it is ``y' = A y``, and with
the EMF on a ramp ``e_k = e_0 + k s`` (k the fine step in the block) ``y_{k+1} = A y_k - d s``,
``d = (0, 0, -1)``. So m fine steps are, exactly (to rounding)::

    y_m = A^m y_0 - D_m s,   D_m = sum_{j<m} A^j d
    sum_{k=1..m} i_k = m r + S_m y_0 - sum_{k=1..m} D_k[0] s          (S_m: current rows of A^1..A^m)
    u_k = R r - e_k + c_u (A^k y_0 - D_k s),   c_u = (-kp a_f, -kp (1 - a_f), 1)

tabulated once per block length (:func:`multirate_tables`, appended to ``fp``). A block is one
such power when (1) it holds no micro-step transition and no change of the speed schedule's
segment (the command is monotonic within a segment, so equal micro-step indices at its first
and last fine step mean none in between); (2) the bound ``|R r - e_0| + (m - 1)|s| +
sum_j G_j |y_0j| + G_d |s|`` on every ``|u_k|`` of the block (``G`` the largest ``|c_u A^k|``
and ``|c_u D_k|`` over k < m) stays below ``V_bus``, so the PI neither clips nor stops
integrating; (3) the rotor lies within its pull-out angle, ``cos(phi - p theta) > 0`` (no lost
step under way). Else the block's fine steps are the ``FID_AVERAGED`` steps, exactly but for the
rotor's friction (below): the transition instants of the staircase, the saturated stretches after
a large micro-step and the lost steps are taken at the fine step.

In a block of ``H = m h`` the EMF ramp ``s`` is predicted: the block is first run with the EMF
frozen at its start (``s = 0``), which gives the rotor's rate at the end and so the EMF there
(electrical angle to first order over the block); the block is then run with that ramp. The
mechanics are the fine step's with ``h -> H`` and the block's mean currents (the torques at the
start positions, symplectic Euler), except that the friction of a moving joint is implicit
(backward Euler, solved by a bracketed Newton iteration, :func:`implicit_friction_rate`): the
linearly implicit step overshoots the regularisation zone by ``H B_st / J`` and chatters when
``H`` exceeds the friction's time constant ``J eps / B_st`` many times over (2.5e-7 s on the
budget's local joint). Away from that zone the linearly implicit step is kept where a bound on its
distance to the backward-Euler root proves it within 1e-2 ``eps``, which spares the iteration in
93 to 99.6 % of the joint's blocks (rigid load, mu = 1 to 64). A local joint that the micro-steps'
swing makes slip both ways (``ip[Q_JSUB]`` > 1, :func:`mbs_jitter.sadm.multirate.joint_substeps`:
the gear torque ``K_Gear alpha_full / (mu N_red)`` above twice its Coulomb friction) is stepped
instead in ``ip[Q_JSUB]`` sub-steps of the block with the fine step's scheme (linearly implicit
friction, symplectic Euler), the rotor's angle on its block path ``theta_0 + t omega_1``, the mean
torque on it ``J_loc (omega_1 - omega_0) / H - T_rest``: its friction impulse per step must stay
within twice the commanded speed, as at the fine step, and the block's is not (5.5 times it on the
budget's joint, which put the APE and RPE 5 to 6 % off the switched drive at K_Gear = 3e4 N m/rad).
Where the joint is stuck at the block's start (``|omega_0| <= 2 eps_G``) and a bound on its torque
over the block stays inside its friction, the block's step keeps it stuck and is taken.

The rotor's friction is the one the switched bridges leave on the average (the PWM ripple's
dither, :func:`dither_friction`): the rotor speed ripples at the carrier by up to ``aw (1 - d^2)
/ 16``, ``aw = k_t V_bus T^2 / (J L)`` (7e-3 rad/s on the reference drive, 70 regularisation
speeds), and the rotor rests near zero speed between micro-steps, where the period mean of the
friction is a damping rather than a stick. Without it the averaged models' first four micro-step
torque lines are up to 2 % off the switched model's at mu 8 and 16 and 4 to 6.5 % below them at
mu 64 (rigid load, 60 s), and within 0.4 % of them once the motor's Coulomb friction is removed
from both; with it, within 1.3 % at mu 64 (the third and fourth harmonics) and 0.2 % at mu 1 to
16. The fine steps of the level use it linearly implicit, the block the exponentially fitted
implicit step of :func:`implicit_dither_rate` (the dithered friction is a damping of time constant
about three blocks). The block length is the largest divisor of the output interval
(of the co-simulation macro step) with ``omega_max M h <= MULTIRATE_OMEGA_H``, ``omega_max`` the
fastest mechanical mode (the rotor on its magnetic, detent and gear stiffness; the joint on the
gearbox stiffness); blocks of one length keep the mechanics on one step. Where the step changes
(a block after fine steps, or the reverse), symplectic Euler's rates, which lag their positions
by half a step, get ``(h_prev - H)/2`` times the last step's acceleration (its rate change over
that step, friction included, so that a stuck body gets none), so
the change of step costs no first-order error; a call starts as if after a block.

Errors of the block against the fine-step averaged model: the EMF's deviation from its ramp
(second order in ``H``, relative ``(omega H)^2`` of the EMF); the torques at the block's start
angle and mean currents (the mechanics' step ``H`` instead of ``h``: frequency error of the rotor
mode ``(omega H)^2 / 24``); the friction backward Euler (the joint) or exponentially fitted (the
rotor) instead of linearly implicit; energies and the tracking-error channel from the block means
(first order). Of the PWM ripple it models the rotor's dithered friction; not the ripple's other
effects (on the PI through the anti-aliasing filter, the copper losses), nor the comparator's
hysteresis, which delays both edges of a pulse alike: at K_Gear = 1e4 N m/rad and mu >= 8 the
fine-step averaged level is up to 5.1 % off the switched drive at 1 MHz on the APE and RPE (figures
of 1e-12 to 1e-11 rad about x, 4 to 8 nrad RPE y), and within 3 % of it with a 50 kHz carrier
(``docs/theory/sadm.md``). The user tier
(:mod:`mbs_jitter.sadm.multirate`) refuses a local joint whose friction sticks and slips at the
fine step, and the ``[sadm]`` table a carrier slow against the current loop.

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
FID_MULTIRATE = 3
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
P_AEL = 25  # the fine step's R-L factor exp(-h R / L) [-] (rl_step_factors)
P_BEL = 26  # its input factor (1 - exp(-h R / L)) / R [A / V]
N_P = 27

# --- int parameter vector layout
Q_FID = 0  # fidelity flag
Q_LOAD = 1  # load mode flag
Q_MU = 2  # micro-steps per full step
Q_HALF = 3  # carrier half period in fine steps
Q_NPER = 4  # fine steps per output interval
Q_JSUB = 5  # the multi-rate level's joint sub-steps per block (1: none; mbs_jitter.sadm.multirate.joint_substeps)
N_Q = 6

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
def rl_step_factors(h: float, res: float, ind: float) -> tuple[float, float]:
    """The exact step of a phase's R-L circuit under a constant voltage over ``h``:
    ``i1 = a i0 + b (v + e)``, ``a = exp(-h R / L)``, ``b = (1 - a) / R``. Formed once per
    parameter set (``fp[P_AEL]``, ``fp[P_BEL]``), compiled as the steppers once formed it at every call."""
    a = math.exp(-h * res / ind)
    return a, (1.0 - a) / res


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
def write_state(row: np.ndarray, ia: float, ib: float, ifa: float, ifb: float, za: float, zb: float, th: float,
                om: float, thg: float, wg: float) -> None:
    """Write one wing's state (the ``S_*`` layout) into ``row``: currents, filtered currents, PI
    integrators, rotor angle and rate, joint angle and rate."""
    row[S_IA] = ia
    row[S_IB] = ib
    row[S_IFA] = ifa
    row[S_IFB] = ifb
    row[S_ZA] = za
    row[S_ZB] = zb
    row[S_TH] = th
    row[S_W] = om
    row[S_THG] = thg
    row[S_WG] = wg


@njit(cache=True)
def write_energy(row: np.ndarray, e_in: float, e_cu: float, e_em: float, e_fm: float, e_fg: float, e_out: float,
                 e_det: float) -> None:
    """Write one wing's energy integrals (the ``E_*`` layout) into ``row``."""
    row[E_IN] = e_in
    row[E_CU] = e_cu
    row[E_EM] = e_em
    row[E_FM] = e_fm
    row[E_FG] = e_fg
    row[E_OUT] = e_out
    row[E_DET] = e_det


@njit(cache=True)
def write_means(row: np.ndarray, inv_n: float, m_ia: float, m_ib: float, m_iaref: float, m_ibref: float, m_va: float,
                m_vb: float, m_tem: float, m_tdet: float, m_cm: float, m_w: float, m_wg: float, m_ea2: float,
                m_eb2: float) -> None:
    """Write one wing's output-interval means (the ``M_*`` layout): each sum times ``inv_n``, one over
    the fine steps of the interval."""
    row[M_IA] = m_ia * inv_n
    row[M_IB] = m_ib * inv_n
    row[M_IAREF] = m_iaref * inv_n
    row[M_IBREF] = m_ibref * inv_n
    row[M_VA] = m_va * inv_n
    row[M_VB] = m_vb * inv_n
    row[M_TEM] = m_tem * inv_n
    row[M_TDET] = m_tdet * inv_n
    row[M_CM] = m_cm * inv_n
    row[M_W] = m_w * inv_n
    row[M_WG] = m_wg * inv_n
    row[M_EA2] = m_ea2 * inv_n
    row[M_EB2] = m_eb2 * inv_n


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
    if ip[Q_FID] == FID_MULTIRATE:
        return advance_multirate(fp, ip, sched_t, sched_w, sched_th, traj, state, bridge, energy, step0, n_steps,
                                 out_mean, out_state, out_energy, out_nmicro, fail)
    return advance_fine(fp, ip, sched_t, sched_w, sched_th, traj, state, bridge, energy, step0, n_steps,
                        out_mean, out_state, out_energy, out_nmicro, fail)


def _inline_into_loop(expr, caller_ir, callee_ir) -> bool:
    """numba's inlining cost model of the level steppers (:func:`advance_fine`, :func:`advance_multirate`):
    their IR is inlined into the callers of ``INLINE_STEPPERS_INTO`` only (where it reaches the caller through
    :func:`cosim_macro`'s), a normal call elsewhere: both add about 16 s to a caller's first compile (the loop's
    24.5 s against 8.6 s, numba's compile timers)."""
    fid = caller_ir.func_id
    return (fid.modname, fid.func_qualname) in INLINE_STEPPERS_INTO


#: the compiled callers into which the level steppers are inlined, as (module, function): the budget's closed
#: loop, which calls one once per structure step, where the call itself (its arguments, the per-call set-up
#: not hoisted out of the loop) costs about a tenth of a case
INLINE_STEPPERS_INTO = frozenset({("mbs_jitter._kernels.closed_loop", "run_closed_loop")})


@njit(cache=True, inline=_inline_into_loop)
def advance_fine(fp, ip, sched_t, sched_w, sched_th, traj, state, bridge, energy, step0, n_steps, out_mean,
                 out_state, out_energy, out_nmicro, fail) -> int:
    """:func:`advance` for the levels stepped at every fine step (``FID_SWITCHED``, ``FID_AVERAGED``).

    Same arguments and result as :func:`advance`, which dispatches here; :func:`cosim_macro` calls it
    directly.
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

    a_el = fp[P_AEL]
    b_el = fp[P_BEL]
    eps2 = eps * eps
    epsg2 = epsg * epsg
    dphi = 0.5 * math.pi / mu
    cslope = 2.0 / half  # carrier change per fine step
    inv_nper = 1.0 / nper
    kg_n = kg / nred
    nmicro0 = int(math.floor(command_angle(step0 * h, sched_t, sched_w, sched_th) / dth))
    # the references at the call's start, the same for every wing (one driver)
    iaref0 = ipk * math.cos(nmicro0 * dphi)
    ibref0 = ipk * math.sin(nmicro0 * dphi)

    # wings are independent but for the shared references: each wing runs the whole call
    # on local scalars (kept in registers), the references of the call's start taken from above
    # and those of its transitions recomputed identically per wing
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
        iaref = iaref0
        ibref = ibref0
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
                write_means(out_mean[iout, w], inv_nper, m_ia, m_ib, m_iaref, m_ibref, m_va, m_vb, m_tem, m_tdet, m_cm, m_w,
                            m_wg, m_ea2, m_eb2)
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
                write_state(out_state[iout, w], ia, ib, ifa, ifb, za, zb, th, om, thg, wg)
                write_energy(out_energy[iout, w], e_in, e_cu, e_em, e_fm, e_fg, e_out, e_det)
                if w == 0:
                    out_nmicro[iout] = nmicro
                iout += 1
                if k + 1 < n_steps:  # the next interval's start (a call's start recomputes them itself)
                    sx = math.sin(p * th)
                    cx = math.cos(p * th)
        write_state(state[w], ia, ib, ifa, ifb, za, zb, th, om, thg, wg)
        bridge[w, B_A] = sa
        bridge[w, B_B] = sb
        write_energy(energy[w], e_in, e_cu, e_em, e_fm, e_fg, e_out, e_det)
        if status != ST_OK:
            return status
    return ST_OK


# --- the multi-rate averaged level (FID_MULTIRATE): per-block tables appended to ``fp``
#: floats per block length m = 1..M in ``fp[N_P:]`` (see :func:`multirate_tables`)
TAB_W = 24
T_A = 0  # A^m, 9, row-major over (i, i_f, z)
T_SI = 9  # sum over k = 1..m of the current row of A^k, 3
T_SU = 12  # sum over k = 0..m-1 of the voltage row c_u A^k, 3
T_G = 15  # max over k = 0..m-1 of |c_u A^k|, per component, 3
T_D = 18  # D_m = sum over j < m of A^j d, 3 (d = (0, 0, -1): the fixed point's move per volt of EMF)
T_SID = 21  # sum over k = 1..m of the current component of D_k
T_SUD = 22  # sum over k = 0..m-1 of c_u D_k
T_GD = 23  # max over k = 0..m-1 of |c_u D_k|
#: largest omega H of the block's symplectic Euler on the fastest mechanical mode (see the docstring): 10 fine
#: steps on the reference drive; 0.21 (20 steps, one block per structure step) put the APE and RPE about x and y
#: up to 6.3 % off the switched drive at 500 kHz where 0.12 stays within 4.8 % (docs/theory/sadm.md)
MULTIRATE_OMEGA_H = 0.12


def multirate_tables(fp: np.ndarray, m_max: int) -> np.ndarray:
    """The block tables of the averaged current loop for block lengths 1..``m_max`` (``fp[N_P:]``).

    One fine step of the averaged loop (``FID_AVERAGED``, PI unsaturated) on the state
    ``x = (i, i_f, z)`` (phase current, filtered current, PI integrator) with the reference ``r``
    and the back-EMF ``e`` is affine; about its fixed point ``x*(e) = (r, r, R r - e)`` it is
    ``y' = A y - d s`` with ``y = x - x*(e)``, ``d = (0, 0, -1)`` and ``s`` the EMF's change per fine
    step. The tables hold, per block length m, ``A^m``, ``D_m = sum_{j<m} A^j d`` and the sums
    that give the block's current and voltage sums, with the bounds of the voltage over the block.

    Parameters
    ----------
    fp : (N_P,) the float parameters (``P_H``, ``P_R``, ``P_L``, ``P_KP``, ``P_KI``, ``P_AAF`` read).
    m_max : the longest block, fine steps (>= 1).

    Returns
    -------
    numpy.ndarray, shape (TAB_W m_max,)
        the tables, block length m at ``(m - 1) TAB_W`` (offsets ``T_*``).
    """
    h, kp, ki, aaf = fp[P_H], fp[P_KP], fp[P_KI], fp[P_AAF]
    a_el, b_el = fp[P_AEL], fp[P_BEL]  # the fine step's R-L factors (rl_step_factors)
    # about x*: f' = aaf i + (1 - aaf) f;  u = z - kp f';  z' = z - ki h f';  i' = a i + b u
    cu = np.array([-kp * aaf, -kp * (1.0 - aaf), 1.0])
    a = np.array([
        [a_el + b_el * cu[0], b_el * cu[1], b_el],
        [aaf, 1.0 - aaf, 0.0],
        [-ki * h * aaf, -ki * h * (1.0 - aaf), 1.0],
    ])
    d = np.array([0.0, 0.0, -1.0])
    tab = np.zeros(TAB_W * m_max)
    ak = np.eye(3)
    dk = np.zeros(3)
    si = np.zeros(3)
    su = np.zeros(3)
    g = np.zeros(3)
    sid = 0.0
    sud = 0.0
    gd = 0.0
    for m in range(1, m_max + 1):
        # fine step k = m - 1 of the block: its voltage from y_k = A^k y_0 - D_k s
        urow = cu @ ak
        su = su + urow
        g = np.maximum(g, np.abs(urow))
        ud = float(cu @ dk)
        sud += ud
        gd = max(gd, abs(ud))
        dk = a @ dk + d
        ak = a @ ak
        si = si + ak[0]
        sid += dk[0]
        o = (m - 1) * TAB_W
        tab[o + T_A:o + T_A + 9] = ak.ravel()
        tab[o + T_SI:o + T_SI + 3] = si
        tab[o + T_SU:o + T_SU + 3] = su
        tab[o + T_G:o + T_G + 3] = g
        tab[o + T_D:o + T_D + 3] = dk
        tab[o + T_SID] = sid
        tab[o + T_SUD] = sud
        tab[o + T_GD] = gd
    return tab


#: the linearly implicit rate is taken for the backward-Euler one when it is provably within this many
#: regularisation speeds of it (:func:`implicit_friction_rate`)
IMPLICIT_RATE_TOL_EPS = 1e-2


@njit(cache=True)
def implicit_friction_rate(w0: float, force: float, j: float, hb: float, bst: float, bdyn: float, eps: float) -> float:
    """The rate ``w1`` of a body of inertia ``j`` after a step ``hb`` of backward Euler on its friction.

    Solves ``j (w1 - w0) = hb (force - bst w1 / sqrt(w1^2 + eps^2) - bdyn w1)`` (``force`` the other
    torques, held over the step): the left side minus the right, ``g(w1)``, is increasing in ``w1``
    with slope at least ``j``, so the root is unique and lies between ``w0`` and the explicit step.

    The start is the linearly implicit step ``w_L`` (the friction linearised at ``w0``, the fine
    step's own scheme). Its residual is the friction's Taylor remainder,
    ``|g(w_L)| <= hb max|f''| (w_L - w0)^2 / 2`` with ``f(w) = -bst w / sqrt(w^2 + eps^2)``, and
    ``|f''(w)| = 3 bst eps^2 |w| / (w^2 + eps^2)^(5/2) <= 3 bst eps^2 / w^4``, decreasing in ``|w|``.
    So where ``w0`` and ``w_L`` have one sign (the step does not cross zero speed), with ``w_m`` the
    smaller of ``|w0|``, ``|w_L|``, the root is within ``1.5 hb bst eps^2 (w_L - w0)^2 / (j w_m^4)``
    of ``w_L``; when that bound is at most ``IMPLICIT_RATE_TOL_EPS eps`` (the step away from the
    friction's regularisation zone), ``w_L`` is returned. Else Newton's iterations from ``w_L``, kept
    inside the bracket, to a change below ``1e-6 eps``; a step that leaves the bracket or does not
    halve the last one is a bisection instead (near zero speed Newton can cycle between two points
    inside the bracket: before this safeguard the rotor of the reference drive ended such a cycle
    at the iteration cap in up to 1.2e-4 of its blocks, rigid load, mu = 1 to 64, with a residual
    of the order of its friction torque times the step).

    The tolerance, 1e-2 ``eps`` (1e-6 rad/s on the reference motor, 1e-8 rad/s on its gearbox), is
    far below the block's own error (the friction's time constant ``j eps / bst`` is 2.5e-6 s on the
    reference rotor against blocks of 1e-4 s, and the mechanics' step error ``(omega H)^2 / 24`` is
    up to 6e-4 of the motion): measured on the Fig. 13 sweep over 1000 s (eight closed-loop cases),
    this and the bisection safeguard moved the APE and RPE about x and y by at most 1.2e-4 of their
    values (4.1e-4 about z, where they are about 1e-13 rad), and the cases ran about 17 % faster.
    """
    eps2 = eps * eps
    # start from the linearly implicit step (the fine step's own scheme)
    r2 = w0 * w0 + eps2
    rs = math.sqrt(r2)
    dfr = -bst * eps2 / (r2 * rs) - bdyn
    w = w0 + hb * (force - bst * w0 / rs - bdyn * w0) / (j - hb * dfr)
    if w0 * w > 0.0:
        dlt = w - w0
        a0 = abs(w0)
        a1 = abs(w)
        wm = a0 if a0 < a1 else a1
        wm2 = wm * wm
        if 1.5 * hb * bst * eps2 * dlt * dlt <= IMPLICIT_RATE_TOL_EPS * eps * j * wm2 * wm2:
            return w
    we = w0 + hb * (force - bst * w0 / rs - bdyn * w0) / j  # the explicit step (rs: sqrt(w0^2 + eps^2) above)
    lo = w0 if w0 < we else we
    hi = we if w0 < we else w0
    if not (lo <= w <= hi):
        w = 0.5 * (lo + hi)
    step = math.inf
    for _ in range(80):
        r2 = w * w + eps2
        rs = math.sqrt(r2)
        g = j * (w - w0) - hb * (force - bst * w / rs - bdyn * w)
        if g > 0.0:
            hi = w
        else:
            lo = w
        dg = j + hb * (bst * eps2 / (r2 * rs) + bdyn)
        wn = w - g / dg
        if abs(wn - w) <= 1e-6 * eps and lo <= wn <= hi:  # converged (also to rounding, at a bracket end)
            return wn
        # bisection where Newton leaves the bracket or does not halve its last step (Newton on
        # the regularised friction's inflection can cycle between two points inside the bracket)
        if not (lo < wn < hi) or abs(wn - w) > 0.5 * step:
            wn = 0.5 * (lo + hi)
        step = abs(wn - w)
        if step <= 1e-6 * eps:
            return wn
        w = wn
    return w


#: the ripple-averaged friction is the plain one where the speed stays this many regularisation speeds
#: beyond the reach of its PWM ripple (:func:`dither_friction`)
DITHER_REACH_EPS = 100.0


@njit(cache=True)
def _ripple_mean(d: float) -> float:
    """The mean over a period of the unshifted integral of ``g`` (:func:`ripple_shape`)."""
    q = 0.25 * (1.0 + d)
    el = 0.25 * (1.0 - d)  # 1/2 - q
    return 2.0 * ((1.0 - d) * q * q * q * (1.0 / 6.0) + 0.5 * (1.0 - d) * q * q * el
                  + (1.0 + d) * el * el * el * (1.0 / 3.0))


@njit(cache=True, inline="always")
def _g0(s: float, d: float) -> float:
    """The integral of ``g`` (:func:`ripple_shape`) from 0 to ``s`` in [0, 1/2], before its mean is taken off."""
    q = 0.25 * (1.0 + d)
    if s <= q:
        return 0.5 * (1.0 - d) * s * s
    u = s - q
    return 0.5 * (1.0 - d) * q * q + 0.5 * (1.0 + d) * u * (0.5 * (1.0 - d) - u)


@njit(cache=True)
def ripple_shape(s: float, d: float) -> float:
    """The rotor-speed ripple of one phase over a carrier period, per ``k_t V_bus T^2 / (J L)``.

    The bipolar bridge at duty ``d`` (in [-1, 1]) on the triangular carrier of period ``T`` is at
    ``+V_bus`` for ``|s| < q = (1 + d)/4`` (``s = t/T`` from the carrier's minimum, in [-1/2, 1/2])
    and at ``-V_bus`` elsewhere (the comparator's hysteresis delays both edges alike, which moves
    the ripple in time but not its shape). With the phase's resistance and back-EMF held over the
    period (``R T / L`` = 0.04 on the reference motor), its current ripple about the mean is
    ``(V_bus T / L) g(s)``, ``g`` odd: ``g = (1 - d) s`` for ``|s| <= q`` and ``(1 + d)(1/2 - s)``
    on ``[q, 1/2]``. Its torque ``k_t`` times that ripple, integrated over the rotor inertia ``J``,
    gives the speed ripple ``(k_t V_bus T^2 / (J L)) G(s)`` with ``G`` the zero-mean integral of
    ``g``, even in ``s``; this returns ``G(s)``. Its range is ``(1 - d^2)/16``.
    """
    return _g0(abs(s), d) - _ripple_mean(d)


@njit(cache=True)
def ripple_nodes(aw: float, sx: float, cx: float, da: float, db: float) -> tuple[float, float, float, float, float]:
    """The rotor-speed ripple ``dw(s_j)`` at the nodes ``s_j = j / 8``, j = 0..4, of the half period.

    ``dw(s) = aw (-sin(p theta) G(s; d_a) + cos(p theta) G(s; d_b))`` (:func:`ripple_shape`,
    :func:`dither_friction`).
    """
    ca = -aw * sx
    cb = aw * cx
    o = -ca * _ripple_mean(da) - cb * _ripple_mean(db)
    return (o,
            o + ca * _g0(0.125, da) + cb * _g0(0.125, db),
            o + ca * _g0(0.25, da) + cb * _g0(0.25, db),
            o + ca * _g0(0.375, da) + cb * _g0(0.375, db),
            o + ca * _g0(0.5, da) + cb * _g0(0.5, db))


@njit(cache=True)
def dither_mean(w: float, nd: tuple, bst: float, eps: float) -> tuple[float, float]:
    """The ripple-averaged Coulomb friction at the period-mean speed ``w`` on the nodes ``nd`` (:func:`ripple_nodes`).

    The mean of ``-B_st f(w + dw(s))``, ``f(x) = x / sqrt(x^2 + eps^2)``, over the period with ``dw``
    linear between the nodes, exactly: on a segment from ``x0`` to ``x1`` the mean of ``f`` is
    ``(r1 - r0)/(x1 - x0) = (x0 + x1)/(r0 + r1)``, ``r = sqrt(x^2 + eps^2)`` (no cancellation when the
    ends are close), and its slope in a shift of both ends is ``(2 - m (f(x0) + f(x1)))/(r0 + r1)``.
    Returns the mean and its slope in ``w``. Where every node is beyond ``DITHER_REACH_EPS eps`` on
    one side of ``-w``, the plain friction ``-B_st f(w)``: the mean differs from it by at most
    ``1.5 B_st (reach / eps)^2 / DITHER_REACH_EPS^4`` (the friction's second derivative there times
    the ripple's variance), 3e-4 ``B_st`` on the reference drive.
    """
    e2 = eps * eps
    lo = nd[0]
    hi = nd[0]
    for v in nd:
        if v < lo:
            lo = v
        if v > hi:
            hi = v
    far = DITHER_REACH_EPS * eps
    if w + lo > far or w + hi < -far:
        r2 = w * w + e2
        rs = math.sqrt(r2)
        return -bst * w / rs, -bst * e2 / (r2 * rs)
    f = 0.0
    df = 0.0
    x0 = w + nd[0]
    r0 = math.sqrt(x0 * x0 + e2)
    f0 = x0 / r0
    for j in range(1, len(nd)):
        x1 = w + nd[j]
        r1 = math.sqrt(x1 * x1 + e2)
        f1 = x1 / r1
        inv = 1.0 / (r0 + r1)
        m = (x0 + x1) * inv
        f += m
        df += (2.0 - m * (f0 + f1)) * inv
        x0 = x1
        r0 = r1
        f0 = f1
    return -bst * f / (len(nd) - 1), -bst * df / (len(nd) - 1)


@njit(cache=True)
def dither_friction(w: float, bst: float, eps: float, aw: float, sx: float, cx: float, da: float,
                    db: float) -> tuple[float, float]:
    """The rotor's Coulomb friction averaged over the PWM's speed ripple, and its slope in ``w``.

    The switched bridges make the rotor speed ripple about its carrier-period mean ``w`` by
    ``dw(s) = aw (-sin(p theta) G(s; d_a) + cos(p theta) G(s; d_b))`` (one carrier for both phases,
    ``aw = k_t V_bus T^2 / (J L)``, ``G`` of :func:`ripple_shape`; on the reference drive ``T =
    1e-4`` s and ``aw = 0.1`` rad/s, a ripple of up to 7e-3 rad/s against a regularisation speed of
    1e-4 rad/s). The averaged models see only ``w``. Where ``w`` is near zero, which on the
    reference drive is most of the time (the rotor rests between micro-steps: its speed is below
    the ripple's reach 54 to 78 % of the time, mu 1 to 64), the ripple dithers the friction: its
    period mean ``-B_st E_s[f(w + dw(s))]``, ``f(x) = x / sqrt(x^2 + eps^2)``, is a smoother,
    weaker function of ``w`` than ``-B_st f(w)``. The mean is taken with ``dw`` linear between 5
    nodes over the half period (``dw`` is even in ``s``; :func:`dither_mean`): against the exact
    mean (a 1e5-point rule), within 2.4 % of ``B_st`` on average over the ripple's reach and 12 %
    at worst, near the ripple's extremes (its density is singular there); 8 and 16 segments, 0.6
    and 0.15 % on average, change the drive's torque lines by at most 0.3 % (mu 8 to 64, rigid
    load). Returns ``(F, dF/dw)`` of the Coulomb part (the viscous part is linear and not changed by
    a zero-mean ripple).
    """
    return dither_mean(w, ripple_nodes(aw, sx, cx, da, db), bst, eps)


@njit(cache=True)
def implicit_dither_rate(w0: float, force: float, j: float, hb: float, bst: float, bdyn: float, eps: float,
                         aw: float, sx: float, cx: float, da: float, db: float) -> float:
    """The rotor's rate after a block ``hb`` under its ripple-averaged friction (:func:`dither_friction`).

    Solves ``j (w1 - w0) = hb (force + (1 - th) F(w0) + th F(w1))``, ``F`` the friction (the
    ripple-averaged Coulomb part and the viscous one) and ``th = 1 + 1/(exp(z) - 1) - 1/z`` the
    exponentially fitted weight of ``z = -hb F'(w0) / j``: exact for a linear friction, the
    trapezoidal rule (``th = 1/2``) where the friction is slow against the block and backward
    Euler (``th -> 1``) where it is stiff. Under the ripple, the friction near zero speed is a
    damping of time constant ``j / |F'|`` of about three blocks on the reference drive, which
    backward Euler would over-damp by about 15 %.

    Where the speed stays beyond the ripple's reach (at the start and after the explicit step, on
    one side of zero) the friction is the plain one and this is :func:`implicit_friction_rate`.
    Else: ``F`` is decreasing in ``w1`` (a mean of decreasing functions), so the left side minus
    the right, ``g(w1)``, is increasing with slope at least ``j``, and its root is unique and lies
    between ``w0`` and the explicit step. The linearly implicit step ``w_L`` (Newton's first) is
    kept where ``th hb |F''| (w_L - w0)^2 / (2 j)``, with ``|F''|`` bounded on the nodes, is within
    the tolerance ``IMPLICIT_RATE_TOL_EPS eps`` (the same as :func:`implicit_friction_rate`'s);
    else Newton's iterations, kept inside the bracket, to a step below it; where a step leaves the
    bracket or does not halve the last one, false position between the bracket's ends (Illinois),
    else bisection.
    """
    # away from the ripple's reach (at the start and after the explicit step, one side of zero) the
    # friction is the plain one: the backward-Euler step of implicit_friction_rate, with its fast path
    reach = aw * (abs(sx) * (1.0 - da * da) + abs(cx) * (1.0 - db * db)) * (1.0 / 16.0) + DITHER_REACH_EPS * eps
    if abs(w0) > reach:
        r2 = w0 * w0 + eps * eps
        we = w0 + hb * (force - bst * w0 / math.sqrt(r2) - bdyn * w0) / j
        if abs(we) > reach and we * w0 > 0.0:
            return implicit_friction_rate(w0, force, j, hb, bst, bdyn, eps)
    nd = ripple_nodes(aw, sx, cx, da, db)
    f0, df0 = dither_mean(w0, nd, bst, eps)
    f0 -= bdyn * w0
    df0 -= bdyn
    z = -hb * df0 / j
    if z < 2.0:  # the series of 1 + 1/(exp(z) - 1) - 1/z, its next term below 1e-5 here
        z2 = z * z
        th = 0.5 + z * (1.0 / 12.0 - z2 * (1.0 / 720.0 - z2 * (1.0 / 30240.0 - z2 * (1.0 / 1209600.0))))
    elif z > 40.0:
        th = 1.0 - 1.0 / z
    else:
        th = 1.0 + 1.0 / math.expm1(z) - 1.0 / z
    w = w0 + hb * (force + f0) / (j - th * hb * df0)
    we = w0 + hb * (force + f0) / j
    # the bracket and g at its ends where known: g(w0) = -hb (force + f0), g(we) unknown
    if w0 < we:
        lo, hi, glo, ghi = w0, we, -hb * (force + f0), math.nan
    else:
        lo, hi, glo, ghi = we, w0, math.nan, -hb * (force + f0)
    if not (lo <= w <= hi):
        w = 0.5 * (lo + hi)
    tol = IMPLICIT_RATE_TOL_EPS * eps
    # the linearly implicit step is within tol of the root where th hb |F''| (w - w0)^2 / (2 j) is:
    # per segment |d^2 m / dw^2| = |f'(x1) - f'(x0)| / |x1 - x0| <= min(1 / (eps |x1 - x0|), 0.86 / eps^2)
    # (f' = eps^2 / r^3 in (0, 1/eps], |f''| <= 0.86 / eps^2), so |F''| <= B_st times their mean
    dw = w - w0
    cmax = 0.86 / (eps * eps)
    curv = 0.0
    for k in range(1, len(nd)):
        dx = abs(nd[k] - nd[k - 1])
        c = 1.0 / (eps * dx) if dx * cmax * eps > 1.0 else cmax
        curv += c
    curv *= bst / (len(nd) - 1)
    if 0.5 * th * hb * curv * dw * dw <= tol * j:
        return w
    step = math.inf
    side = 0  # the end the last fallback step moved: -1 lo, +1 hi (Illinois)
    for _ in range(80):
        f, df = dither_mean(w, nd, bst, eps)
        g = j * (w - w0) - hb * (force + (1.0 - th) * f0 + th * (f - bdyn * w))
        if g > 0.0:
            hi = w
            ghi = g
        else:
            lo = w
            glo = g
        dg = j - th * hb * (df - bdyn)
        wn = w - g / dg
        if abs(wn - w) <= tol and lo <= wn <= hi:  # converged (also to rounding, at a bracket end)
            return wn
        if not (lo < wn < hi) or abs(wn - w) > 0.5 * step:
            # Newton leaves the bracket or does not converge (a kink of F under it): false position
            # between the bracket's ends, Illinois' halving of the end kept twice, else bisection
            if glo == glo and ghi == ghi and ghi > glo:
                moved = 1 if g > 0.0 else -1
                if moved == side:
                    if moved > 0:
                        glo *= 0.5
                    else:
                        ghi *= 0.5
                side = moved
                wn = lo - glo * (hi - lo) / (ghi - glo)
                if not (lo < wn < hi):
                    wn = 0.5 * (lo + hi)
            else:
                wn = 0.5 * (lo + hi)
        else:
            side = 0
        step = abs(wn - w)
        if step <= tol or hi - lo <= tol:
            return wn
        w = wn
    return w


@njit(cache=True, inline=_inline_into_loop)
def advance_multirate(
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
    """:func:`advance` for ``FID_MULTIRATE``: blocks of up to M fine steps (the tables in ``fp[N_P:]``).

    Same arguments and result as :func:`advance`. A block is taken whole (the linear path of
    the module docstring) when it holds no micro-step transition and no change of schedule
    segment, the bound on the PI voltage stays below ``V_bus`` over it and the rotor's load angle
    is below pi/2; else its fine steps are those of ``FID_AVERAGED``, exactly but for the rotor's
    friction, which the level takes averaged over the PWM ripple (:func:`dither_friction`).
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
    load = ip[Q_LOAD]
    mu = ip[Q_MU]
    nper = ip[Q_NPER]
    jsub = ip[Q_JSUB] if load == LOAD_LOCAL else 1
    nw = state.shape[0]
    mmax = (fp.shape[0] - N_P) // TAB_W
    if mmax < 1:
        mmax = 1
    vlim = vbus * (1.0 - 1e-9)
    # the rotor-speed ripple's scale under the switched bridges (dither_friction)
    tpwm = 2.0 * ip[Q_HALF] * h
    aw = kt * vbus * tpwm * tpwm / (jr * ind)
    inv_vbus = 1.0 / vbus

    # the fine step's R-L factors (rl_step_factors), for the fine-step blocks
    a_el = fp[P_AEL]
    b_el = fp[P_BEL]
    eps2 = eps * eps
    epsg2 = epsg * epsg
    dphi = 0.5 * math.pi / mu
    inv_nper = 1.0 / nper
    kg_n = kg / nred
    nmicro0 = int(math.floor(command_angle(step0 * h, sched_t, sched_w, sched_th) / dth))
    # the references at the call's start, the same for every wing (one driver)
    iaref0 = ipk * math.cos(nmicro0 * dphi)
    ibref0 = ipk * math.sin(nmicro0 * dphi)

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
        sx = math.sin(p * th)
        cx = math.cos(p * th)
        nmicro = nmicro0
        iaref = iaref0
        ibref = ibref0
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
        # step-length changes: symplectic Euler's rates lag their positions by half a step, so a
        # change of step from h_prev to H adds (h_prev - H)/2 times the last step's acceleration
        # (friction included: a stuck body gets no kick) to each rate
        hprev = mmax * h
        hgprev = hprev  # the joint's (its block's sub-step where it has them)
        acc_r = 0.0
        acc_g = 0.0
        k = 0
        while k < n_steps:
            o = N_P
            ya0 = ya1 = ya2 = yb0 = yb1 = yb2 = 0.0
            ua_s = ub_s = 0.0
            wg0 = wg
            # the block: up to mmax fine steps, not across an output boundary
            m = mmax
            left = nper - (k % nper)
            if m > left:
                m = left
            gstep = step0 + k
            t = gstep * h
            while seg + 1 < sched_t.shape[0] and t >= sched_t[seg + 1]:
                seg += 1
            thc = sched_th[seg] + sched_w[seg] * (t - sched_t[seg])
            nnew = int(math.floor(thc / dth))
            whole = m > 1
            if whole:
                # no transition nor schedule change inside: the command is monotonic within a segment
                t_last = (gstep + m - 1) * h
                if seg + 1 < sched_t.shape[0] and t_last >= sched_t[seg + 1]:
                    whole = False
                else:
                    thl = sched_th[seg] + sched_w[seg] * (t_last - sched_t[seg])
                    if int(math.floor(thl / dth)) != nnew or nnew != nmicro:
                        whole = False
            if whole:
                # the rotor inside its pull-out angle (no lost step under way)
                if load == LOAD_PRESCRIBED:
                    tau = k * h
                    wg0 = c1 + tau * (2.0 * c2 + 3.0 * tau * c3)
                else:
                    wg0 = wg
                if iaref * cx + ibref * sx <= 0.0:
                    whole = False
            if whole and m * h != hprev:
                om += 0.5 * (hprev - m * h) * acc_r
                hprev = m * h
            if whole:
                ea = kt * om * sx
                eb = -kt * om * cx
                ua_s = res * iaref - ea
                ub_s = res * ibref - eb
                ya0 = ia - iaref
                ya1 = ifa - iaref
                ya2 = za - ua_s
                yb0 = ib - ibref
                yb1 = ifb - ibref
                yb2 = zb - ub_s
                o = N_P + (m - 1) * TAB_W
                hb = m * h
                inv_m = 1.0 / m
                # --- predictor: the block with the EMF frozen at its start
                sia = fp[o + T_SI] * ya0 + fp[o + T_SI + 1] * ya1 + fp[o + T_SI + 2] * ya2
                sib = fp[o + T_SI] * yb0 + fp[o + T_SI + 1] * yb1 + fp[o + T_SI + 2] * yb2
                th0 = th
                w0 = om
                tdet = -kd * 4.0 * sx * cx * (cx * cx - sx * sx)
                if load == LOAD_PRESCRIBED:
                    tau = k * h
                    thg0 = c0t + tau * (c1 + tau * (c2 + tau * c3))
                else:
                    thg0 = thg
                delta = th0 / nred - thg0
                r2 = w0 * w0 + eps2
                rs = math.sqrt(r2)
                fr = -bst * w0 / rs - bdyn * w0
                dfr = -bst * eps2 / (r2 * rs) - bdyn
                fmech = tdet - kg_n * delta + fr
                gmech = hb / (jr - hb * dfr)
                tem = kt * (-(iaref + inv_m * sia) * sx + (ibref + inv_m * sib) * cx)
                om1 = w0 + gmech * (tem + fmech)
                dx = p * hb * om1
                # EMF at the predicted end, first order in the electrical angle's change; its ramp per fine step
                sla = (kt * om1 * (sx + cx * dx) - ea) * inv_m
                slb = (-kt * om1 * (cx - sx * dx) - eb) * inv_m
                # --- PI unsaturated over the whole block (bound of |u_k| for k < m), else fine steps
                g0 = fp[o + T_G]
                g1 = fp[o + T_G + 1]
                g2 = fp[o + T_G + 2]
                gd = fp[o + T_GD]
                ram = abs(sla) * (m - 1)
                rbm = abs(slb) * (m - 1)
                if (abs(ua_s) + ram + g0 * abs(ya0) + g1 * abs(ya1) + g2 * abs(ya2) + gd * abs(sla) >= vlim
                        or abs(ub_s) + rbm + g0 * abs(yb0) + g1 * abs(yb1) + g2 * abs(yb2) + gd * abs(slb) >= vlim):
                    whole = False
            if whole:
                ia0 = ia
                ib0 = ib
                # --- corrector, electrical: exact m-step power about the fixed point, the EMF on its ramp
                fm = float(m)
                ia = iaref + fp[o] * ya0 + fp[o + 1] * ya1 + fp[o + 2] * ya2 - fp[o + T_D] * sla
                ifa = iaref + fp[o + 3] * ya0 + fp[o + 4] * ya1 + fp[o + 5] * ya2 - fp[o + T_D + 1] * sla
                za = ua_s - fm * sla + fp[o + 6] * ya0 + fp[o + 7] * ya1 + fp[o + 8] * ya2 - fp[o + T_D + 2] * sla
                ib = ibref + fp[o] * yb0 + fp[o + 1] * yb1 + fp[o + 2] * yb2 - fp[o + T_D] * slb
                ifb = ibref + fp[o + 3] * yb0 + fp[o + 4] * yb1 + fp[o + 5] * yb2 - fp[o + T_D + 1] * slb
                zb = ub_s - fm * slb + fp[o + 6] * yb0 + fp[o + 7] * yb1 + fp[o + 8] * yb2 - fp[o + T_D + 2] * slb
                iam = iaref + inv_m * (sia - fp[o + T_SID] * sla)
                ibm = ibref + inv_m * (sib - fp[o + T_SID] * slb)
                ramp = 0.5 * (fm - 1.0)
                vam = ua_s - ramp * sla + inv_m * (fp[o + T_SU] * ya0 + fp[o + T_SU + 1] * ya1 + fp[o + T_SU + 2] * ya2
                                                   - fp[o + T_SUD] * sla)
                vbm = ub_s - ramp * slb + inv_m * (fp[o + T_SU] * yb0 + fp[o + T_SU + 1] * yb1 + fp[o + T_SU + 2] * yb2
                                                   - fp[o + T_SUD] * slb)
                # --- corrector, mechanics: the fine step with h -> m h and the block's mean currents
                tem = kt * (-iam * sx + ibm * cx)
                # the block's duties are below 1 in magnitude (the PI unsaturated over it)
                om = implicit_dither_rate(w0, tem + tdet - kg_n * delta, jr, hb, bst, bdyn, eps, aw, sx, cx,
                                          vam * inv_vbus, vbm * inv_vbus)
                acc_r = (om - w0) / hb
                th = th0 + hb * om
                wm = 0.5 * (w0 + om)
                frl = jr * (om - w0) / hb - (tem + tdet - kg_n * delta)
                r2g = wg0 * wg0 + epsg2
                rsg = math.sqrt(r2g)
                frg = -bstg * wg0 / rsg - bdyng * wg0
                if load == LOAD_PRESCRIBED:
                    tau1 = (k + m) * h
                    thg = c0t + tau1 * (c1 + tau1 * (c2 + tau1 * c3))
                    wg = c1 + tau1 * (2.0 * c2 + 3.0 * tau1 * c3)
                    cm = kg * delta + frg
                    wgm = 0.5 * (wg0 + wg)
                    e_fg -= frg * hb * wgm
                    e_out += kg * delta * hb * wgm
                else:
                    fj = kg * delta + text
                    # the joint's step: the block, or jsub fine sub-steps on the rotor's block path where
                    # the micro-steps' swing makes it slip both ways (joint_substeps), but where it is
                    # stuck at the start and its torque stays inside the friction over the block (bound)
                    hg = hb
                    if jsub > 1 and not (abs(wg0) <= 2.0 * epsg and abs(fj) + kg * hb * (
                            abs(om) / nred + 2.0 * epsg + hb * (abs(fj) + bstg) / jl) < bstg):
                        hg = hb / jsub
                    if hg != hgprev:
                        wg0 += 0.5 * (hgprev - hg) * acc_g
                        hgprev = hg
                    if hg == hb:
                        wg = implicit_friction_rate(wg0, fj, jl, hb, bstg, bdyng, epsg)
                        acc_g = (wg - wg0) / hb
                        thg = thg0 + hb * wg
                        frgl = jl * (wg - wg0) / hb - fj
                        cm = kg * delta + frgl
                        wgm = 0.5 * (wg0 + wg)
                        e_fg -= frgl * hb * wgm
                        if load == LOAD_LOCAL:
                            e_out += kg * delta * hb * wgm
                    else:
                        # the fine step's scheme (linearly implicit friction, symplectic Euler) at hg,
                        # the rotor's angle on its block path th0 + t om
                        thj = thg0
                        wj = wg0
                        swm = 0.0
                        for q in range(jsub):
                            dq = (th0 + (q * hg) * om) / nred - thj
                            uq = 1.0 / math.sqrt(wj * wj + epsg2)
                            frq = -bstg * wj * uq - bdyng * wj
                            dfq = -bstg * epsg2 * (uq * uq * uq) - bdyng
                            wn = wj + hg * (kg * dq + frq + text) / (jl - hg * dfq)
                            wq = 0.5 * (wj + wn)
                            e_fg -= (frq + dfq * (wn - wj)) * hg * wq
                            e_out += kg * dq * hg * wq
                            swm += wq
                            acc_g = (wn - wj) / hg
                            wj = wn
                            thj += hg * wj
                        wg = wj
                        thg = thj
                        cm = jl * (wg - wg0) / hb - text
                        wgm = swm / jsub
                if not (abs(om) <= wbound):
                    status = ST_NONFINITE
                elif not (abs(ia) <= ibound and abs(ib) <= ibound):
                    status = ST_CURRENT
                if status != ST_OK:
                    fail[0] = gstep + m - 1
                    fail[1] = w
                    break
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
                # energies to first order in the block (block means of the voltage and current)
                e_in += hb * (vam * 0.5 * (ia0 + ia) + vbm * 0.5 * (ib0 + ib))
                e_cu += hb * res * (iam * iam + ibm * ibm)
                e_em += tem * hb * wm
                e_fm -= frl * hb * wm
                e_det += tdet * hb * wm
                m_ia += fm * iam
                m_ib += fm * ibm
                m_iaref += fm * iaref
                m_ibref += fm * ibref
                m_va += fm * vam
                m_vb += fm * vbm
                m_tem += fm * tem
                m_tdet += fm * tdet
                m_cm += fm * cm
                m_w += fm * wm
                m_wg += fm * wgm
                m_ea2 += fm * (iam - iaref) * (iam - iaref)
                m_eb2 += fm * (ibm - ibref) * (ibm - ibref)
                k += m
            else:
                # --- fine steps of the block: the FID_AVERAGED step, exactly
                if hprev != h:
                    om += 0.5 * (hprev - h) * acc_r
                    hprev = h
                if hgprev != h:
                    if load != LOAD_PRESCRIBED:
                        wg += 0.5 * (hgprev - h) * acc_g
                    hgprev = h
                for kk in range(k, k + m):
                    gstep = step0 + kk
                    t = gstep * h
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
                    ea = kt * w0 * sx
                    eb = -kt * w0 * cx
                    ifa += aaf * (ia0 - ifa)
                    ifb += aaf * (ib0 - ifb)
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
                    va = ua
                    vb = ub
                    ia = a_el * ia0 + b_el * (va + ea)
                    ib = a_el * ib0 + b_el * (vb + eb)
                    tem = kt * (-ia * sx + ib * cx)
                    tdet = -kd * 4.0 * sx * cx * (cx * cx - sx * sx)
                    if load == LOAD_PRESCRIBED:
                        tau = kk * h
                        thg0 = c0t + tau * (c1 + tau * (c2 + tau * c3))
                        wg0 = c1 + tau * (2.0 * c2 + 3.0 * tau * c3)
                    else:
                        thg0 = thg
                        wg0 = wg
                    delta = th0 / nred - thg0
                    fr, dfr = dither_friction(w0, bst, eps, aw, sx, cx, va * inv_vbus, vb * inv_vbus)
                    fr -= bdyn * w0
                    dfr -= bdyn
                    om = w0 + h * (tem + tdet - kg_n * delta + fr) / (jr - h * dfr)
                    th = th0 + h * om
                    acc_r = (om - w0) / h
                    if not (abs(om) <= wbound):
                        status = ST_NONFINITE
                    elif not (abs(ia) <= ibound and abs(ib) <= ibound):
                        status = ST_CURRENT
                    if status != ST_OK:
                        fail[0] = gstep
                        fail[1] = w
                        break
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
                    r2g = wg0 * wg0 + epsg2
                    rsg = math.sqrt(r2g)
                    frg = -bstg * wg0 / rsg - bdyng * wg0
                    if load == LOAD_PRESCRIBED:
                        tau1 = kk * h + h
                        thg = c0t + tau1 * (c1 + tau1 * (c2 + tau1 * c3))
                        wg = c1 + tau1 * (2.0 * c2 + 3.0 * tau1 * c3)
                        cm = kg * delta + frg
                        wgm = 0.5 * (wg0 + wg)
                        e_fg -= frg * h * wgm
                        e_out += kg * delta * h * wgm
                    else:
                        dfrg = -bstg * epsg2 / (r2g * rsg) - bdyng
                        wg = wg0 + h * (kg * delta + frg + text) / (jl - h * dfrg)
                        thg = thg0 + h * wg
                        acc_g = (wg - wg0) / h
                        frgl = frg + dfrg * (wg - wg0)
                        cm = kg * delta + frgl
                        wgm = 0.5 * (wg0 + wg)
                        e_fg -= frgl * h * wgm
                        if load == LOAD_LOCAL:
                            e_out += kg * delta * h * wgm
                    e_in += h * (va * 0.5 * (ia0 + ia) + vb * 0.5 * (ib0 + ib))
                    e_cu += h * res * (ia0 * ia0 + ia0 * ia + ia * ia + ib0 * ib0 + ib0 * ib + ib * ib) / 3.0
                    e_em += tem * h * wm
                    e_fm -= frl * h * wm
                    e_det += tdet * h * wm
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
                if status != ST_OK:
                    break
                k += m
            if k % nper == 0:
                write_means(out_mean[iout, w], inv_nper, m_ia, m_ib, m_iaref, m_ibref, m_va, m_vb, m_tem, m_tdet, m_cm, m_w,
                            m_wg, m_ea2, m_eb2)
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
                write_state(out_state[iout, w], ia, ib, ifa, ifb, za, zb, th, om, thg, wg)
                write_energy(out_energy[iout, w], e_in, e_cu, e_em, e_fm, e_fg, e_out, e_det)
                if w == 0:
                    out_nmicro[iout] = nmicro
                iout += 1
                if k < n_steps:  # the next interval's start (a call's start recomputes them itself)
                    sx = math.sin(p * th)
                    cx = math.cos(p * th)
        write_state(state[w], ia, ib, ifa, ifb, za, zb, th, om, thg, wg)
        write_energy(energy[w], e_in, e_cu, e_em, e_fm, e_fg, e_out, e_det)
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


@njit(cache=True, inline="always")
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
    ends: bool = True,
) -> int:
    """One co-simulation macro step of ``nsub`` fine steps against a prescribed joint motion.

    ``joint`` (n_wings, 4): angle [rad] and rate [rad/s] at the start, and at the end
    (read when ``has_end``). With ``LOAD_PRESCRIBED`` the joint angle inside the step is
    the linear extrapolation of the start values, or the cubic Hermite through start
    and end. With ``LOAD_LOCAL`` the joint starts from the start values and moves with
    the local inertia ``joint[w, 3]`` [kg m^2] under the SADM torque plus the constant
    torque ``joint[w, 2]`` [N m] of the rest of the structure.
    ``ip[Q_NPER]`` must equal ``nsub`` (the outputs are then the means over the step).
    Results go to ``res`` (n_wings, N_C), columns ``C_*``; without ``ends`` (a caller that reads only
    the means and the rotor's state) the end torque and its slope, ``C_END`` and ``C_DCDW``, are not
    formed (a square root and two divisions a wing). Returns a status ``ST_*``
    (``ST_BADINPUT`` for a non-finite joint value).

    Inlined into its compiled callers (numba ``inline="always"``), and calling the level's stepper
    (:func:`advance_multirate` or :func:`advance_fine`) directly: a compiled call that passes this many
    arrays costs about 0.4 us (measured in a compiled loop of such calls), of the order of the multi-rate
    level's whole step of one wing, and the budget's loop calls this once per structure step. There the
    steppers are inlined as well (``INLINE_STEPPERS_INTO``): measured on the reference case's 1000 s, that
    takes 10 to 20 % off the case's wall time on the multi-rate level and 4 to 5 % on the switched one, for a
    first compile of the loop of 24.5 s against 8.6 s; a normal call everywhere else. Inlined, the call
    still counted the references of its 16 arrays (atomic operations) at every step; the loop passes them as
    views without references (``mbs_jitter._kernels.closed_loop._borrowed``), about 7 % off both levels.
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
    if ip[Q_FID] == FID_MULTIRATE:
        status = advance_multirate(fp, ip, sched_t, sched_w, sched_th, traj, state, bridge, energy, step0, nsub, out_mean,
                                   out_state, out_energy, out_nmicro, fail)
    else:
        status = advance_fine(fp, ip, sched_t, sched_w, sched_th, traj, state, bridge, energy, step0, nsub, out_mean,
                              out_state, out_energy, out_nmicro, fail)
    if status != ST_OK:
        return status
    kg = fp[P_KG]
    bstg = fp[P_BSTG]
    bdyng = fp[P_BDYNG]
    epsg2 = fp[P_EPSG] * fp[P_EPSG]
    for w in range(nw):
        res[w, C_MEAN] = out_mean[0, w, M_CM]
        if ends:
            wj = state[w, S_WG]
            r2 = wj * wj + epsg2
            rs = math.sqrt(r2)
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
