"""Nonlinear run of the Exudyn model: SADM co-simulation on the joints, PD attitude control on the hub.

Coupling (one macro step H = the multibody step, default 1 ms), in a pre-step function:

1. read the hub attitude (Tait-Bryan xyz of its Euler parameters) and body rate, the
   joints' relative angles and rates (revolute joint outputs), the hub's and wings' angular
   accelerations and the modal coordinates;
2. attitude control: ``T = sat(-K_v (K_p att + rate), +-T_max)`` per hub axis (paper Eq. 14);
3. SADM (:class:`mbs_jitter.sadm.cosim.SadmStepper`, scheme ``"local"``, the recommended
   one at a 1 ms step): the fine kernel advances over ``[t, t + H]`` from the joint angle
   (measured from the initial tilt) and rate, integrating the joint with the local inertia
   ``J_loc`` and the rest torque of the structure on the joint at the start of the step,
   ``T_k = J_loc alpha_k - Cbar_{k-1}`` (``alpha_k`` the joint's relative angular
   acceleration the solver ended the previous step with, under the previous drive torque),
   held over the step at its predicted mean ``1.5 T_k - 0.5 T_{k-1}`` (drive sense: one
   driver, see below);
4. its mean torque ``Cbar`` over the step is a torque load on the array (its reaction
   on the hub); the rotor's reaction (``hub_torque_mean + Cbar``, about the joint axis) is
   added to the hub torque; the multibody step (generalised-alpha) follows.

``J_loc`` is the inertia the joint sees instantaneously, ``1 / (c M^-1 b)`` of the
linearised model (``b`` the generalised force of a unit drive torque, ``c`` the joint-angle
row; the modes and the hub are free and respond inertially within the step): the rest
torque is then the torque of the modal stiffness and damping and of the hub's motion, which
varies at the structure's frequencies, so holding it over a step is accurate. (The rigid
inertia of the wing about its axis, far larger, made the kernel's joint too heavy within a
step; a rest torque from the finite difference of the joint rates, half a step late, made
the drive torque's RMS depend on the step by a factor 2: both were measured and dropped.)
The wings carry ``J_Gear`` about their axes (the stepper's structure model must). One
driver: every wing turns the same way about the first wing's axis in the hub frame; a wing
mounted the other way is driven negatively about its own axis (as in the jitter budget). The
results are an ``xarray.Dataset`` (dims ``time``, ``joint``, ``mode``) with units and
assumptions, so :mod:`mbs_jitter.pointing` and the FSM loop take its line of sight unchanged.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from mbs_jitter.aocs import PDAttitudeControl, REFERENCE_PD
from mbs_jitter.errors import ModelError
from mbs_jitter._kernels import exchange as X
from mbs_jitter._kernels import sadm as K
from mbs_jitter._kernels.hifi import read_state
from mbs_jitter.hifi.analysis import with_gear_inertia
from mbs_jitter.hifi.exudyn_adapter import HifiModel, build_model, exudyn_version
from mbs_jitter.hifi.linearize import linearize
from mbs_jitter.sadm.cosim import SadmStepper
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.sadm.simulate import raise_divergence
from mbs_jitter.spacecraft import Spacecraft

__all__ = ["HifiRunConfig", "HifiRun", "simulate", "torque_response", "INTEGRATORS"]

#: the time integrators of a run: Exudyn's generalised-alpha, or the implicit trapezoidal rule (Newmark 1/4, 1/2)
INTEGRATORS = ("generalized-alpha", "trapezoidal")

@dataclass(frozen=True)
class HifiRunConfig:
    """Options of a nonlinear run.

    Attributes
    ----------
    duration_s : float
        simulated time, s (> 0).
    dt_s : float
        multibody step = SADM macro step, s (an integer multiple of the SADM fine step).
    spectral_radius : float
        generalised-alpha spectral radius at infinity (numerical damping), in [0, 1].
    record_modes : bool
        record the modal coordinates of every appendage at every step.
    pd_every : int
        the PD is sampled every ``pd_every`` steps and held in between (digital PD at
        ``1 / (pd_every dt_s)``; 1: every step).
    integrator : str
        ``"generalized-alpha"`` (``spectral_radius``) or ``"trapezoidal"`` (Newmark 1/4, 1/2).
    torque_lead : float
        the torque loads set for step k are ``(1 + lead) L_k - lead L_{k-1}`` of the step's
        loads ``L`` (SADM mean torques, reactions, PD); 0 (default): ``L_k`` held over the step.
    newton_rtol : float
        relative tolerance of the Newton iterations of each step. Default 1e-4 (Exudyn's
        own default is 1e-8): measured on 12 s of the reference case, APE and RPE equal to those
        at 1e-10 within 0.05 % with 1.5 instead of 3 iterations a step (test).
    max_modified_newton_iterations : int
        modified Newton iterations of a step before Exudyn updates the Jacobian
        (``newton.maxModifiedNewtonIterations``). Default 0: the Jacobian is updated as soon as one iteration
        does not reach ``newton_rtol`` and then kept, so it follows the wings' rotation (measured on the
        reference case: 1.00 instead of 1.48 iterations a step over 20 s with 6 Jacobians, 1.05 instead of 2.55
        in a slew at 1 deg/s; the line of sight within 5e-11 rad of a run at the tolerance 1e-10). Exudyn's
        default 8 keeps the first Jacobian, whose error grows with the rotation since the start.
    """

    duration_s: float = 10.0
    dt_s: float = 1e-3
    spectral_radius: float = 0.9
    record_modes: bool = True
    pd_every: int = 1
    newton_rtol: float = 1e-4
    integrator: str = "generalized-alpha"
    torque_lead: float = 0.0
    max_modified_newton_iterations: int = 0

    def __post_init__(self) -> None:
        if not (isinstance(self.max_modified_newton_iterations, int) and 0 <= self.max_modified_newton_iterations <= 25):
            raise ModelError(f"hifi run: field 'max_modified_newton_iterations' = {self.max_modified_newton_iterations!r} "
                             "must be an integer in [0, 25]")
        if not (np.isfinite(self.duration_s) and self.duration_s > 0):
            raise ModelError(f"hifi run: field 'duration_s' = {self.duration_s!r} must be > 0")
        if not (np.isfinite(self.dt_s) and 0 < self.dt_s <= 0.01):
            raise ModelError(f"hifi run: field 'dt_s' = {self.dt_s!r} must be in (0, 0.01] s")
        if not (isinstance(self.pd_every, int) and self.pd_every >= 1):
            raise ModelError(f"hifi run: field 'pd_every' = {self.pd_every!r} must be an integer >= 1")
        if not (np.isfinite(self.newton_rtol) and 0.0 < self.newton_rtol <= 1e-3):
            raise ModelError(f"hifi run: field 'newton_rtol' = {self.newton_rtol!r} must be in (0, 1e-3]")
        if not (np.isfinite(self.torque_lead) and 0.0 <= self.torque_lead <= 1.0):
            raise ModelError(f"hifi run: field 'torque_lead' = {self.torque_lead!r} must be in [0, 1]")
        if self.integrator not in INTEGRATORS:
            raise ModelError(f"hifi run: field 'integrator' = {self.integrator!r} must be one of {INTEGRATORS}")
        if not (0.0 <= self.spectral_radius <= 1.0):
            raise ModelError(f"hifi run: field 'spectral_radius' = {self.spectral_radius!r} must be in [0, 1]")


@dataclass(frozen=True)
class HifiRun:
    """A nonlinear run: the labelled data and the timing.

    Attributes
    ----------
    dataset : xarray.Dataset
        the run's variables (see :func:`simulate`).
    wall_s : float
        wall-clock time of the integration loop, s.
    wall_prestep_s : float
        of which in the pre-step function (coordinate reads, the compiled exchange with the
        SADM kernel, the torque loads), s: Exudyn's ``python`` timer.
    cpu_s : float
        the process's CPU time over the integration loop, s (what the run costs a core of its own;
        on a shared machine the wall time also counts the other jobs).
    newton_per_step : float
        mean number of Newton iterations per step.
    solver_times_s : dict
        Exudyn's own solver timers over the run, s (``exudyn_adapter.SOLVER_TIMERS``: mass
        matrix, ODE2 right-hand side, reaction forces, ..., ``python`` the pre-step function, ``total``).
    jacobians : int
        number of Jacobians Exudyn computed and factorised over the run.
    """

    dataset: object
    wall_s: float
    wall_prestep_s: float
    cpu_s: float
    newton_per_step: float = float("nan")
    solver_times_s: dict = field(default_factory=dict)
    jacobians: int = 0

    @property
    def real_time_factor(self) -> float:
        """Simulated time over wall time (> 1: faster than real time)."""
        return float(self.dataset.attrs["duration_s"]) / self.wall_s

    @property
    def real_time_factor_cpu(self) -> float:
        """Simulated time over the process's CPU time of the integration loop."""
        return float(self.dataset.attrs["duration_s"]) / max(self.cpu_s, 1e-9)

    def to_dataset(self):
        """The run's labelled histories (the ``dataset`` field; see :func:`simulate`).

        Returns
        -------
        xarray.Dataset
            the run's record, every variable with its ``units``.
        """
        return self.dataset

    def line_of_sight(self) -> tuple[np.ndarray, np.ndarray]:
        """(time (n,), s; line of sight (n, 2), rad): hub attitude about x_b and y_b.

        Returns
        -------
        t_s : ndarray, shape (n,)
            the time, s.
        los_rad : ndarray, shape (n, 2)
            the hub attitude about x_b and y_b, rad.
        """
        ds = self.dataset
        return np.asarray(ds["time"].values), np.column_stack([ds["att_x"].values, ds["att_y"].values])


def simulate(sc: Spacecraft, cfg: HifiRunConfig, sadm: SadmConfig, pd: PDAttitudeControl = REFERENCE_PD,
             model: HifiModel | None = None, progress=None, stop=None) -> HifiRun:
    """Run the nonlinear model.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft (joints at their initial tilts).
    cfg : HifiRunConfig
        run options.
    sadm : SadmConfig
        the drive mechanism (``n_wings`` must equal the number of revolute joints).
    pd : PDAttitudeControl, optional
        attitude control law (gains from the total static inertia, torque saturation).
    model : HifiModel or None, optional
        an already built model of ``with_gear_inertia(sc, sadm.j_gear_kg_m2)`` (else built here).
    progress : callable or None, optional
        ``progress(fraction)``, called about 100 times.
    stop : callable or None, optional
        polled about 100 times; when it returns True the run ends there and
        the result holds what was computed (``dataset.attrs["complete"]`` = 0).

    Returns
    -------
    HifiRun
        HifiRun with ``dataset`` variables ``att_x/y/z`` [rad], ``rate_x/y/z`` [rad/s],
        ``torque_pd`` (time, axis) [N m], ``theta``/``thetad``/``torque_sadm`` (time, joint)
        [rad, rad/s, N m] and, when recorded, ``eta`` (time, mode) [kg^1/2 m].
    """
    import xarray as xr

    if len(sc.joints) != sadm.n_wings:
        raise ModelError(f"hifi run: the SADM drives n_wings = {sadm.n_wings} wings but the spacecraft has "
                         f"{len(sc.joints)} revolute joints ({[a.name for a in sc.joints]})")
    if model is None:
        model = build_model(with_gear_inertia(sc, sadm.j_gear_kg_m2))
    joints = model.joint_items
    nj = len(joints)
    H = cfg.dt_s
    n = int(round(cfg.duration_s / H))
    # the inertia the joint sees over a short step: modes and hub free (1 / (c M^-1 b)), J_Gear included
    J_loc = np.array(linearize(model).joint_inertia_kg_m2)
    stepper = SadmStepper(sadm, H, scheme="local", joint_inertia_kg_m2=J_loc)
    # the kernel is called directly on the stepper's arrays (SadmStepper.kernel_args, the documented
    # route for compiled loops): the same macro step without the per-call Python of advance()
    ka = stepper.kernel_args()
    kp, kv = pd.gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
    tmax = float(pd.torque_limit_N_m)
    modal_nodes = [it.node_modal for it in model.items]
    n_modes = sum(it.invariants.n_modes for it in model.items)
    mode_names = [f"{it.name}_eta{i + 1}" for it in model.items for i in range(it.invariants.n_modes)]
    i_modes = [model.ode2_index(nd) + i for nd, it in zip(modal_nodes, model.items) for i in range(it.invariants.n_modes)]
    # every array of the exchange in four packed buffers (numba's dispatch costs per array argument)
    xb = X.ExchangeBuffers(nj, n_modes if cfg.record_modes else 0, n)
    hub_node, hub_load = model.hub_node, model.hub_torque_load
    xb.axes_b[:] = np.array([j.axis_b for j in joints]).reshape(nj, 3)
    xb.axes_a[:] = np.array([model.spacecraft.appendage(j.name).connection.axis for j in joints]).reshape(nj, 3)
    # one driver: every wing turns the same way about the first wing's axis in the hub frame (sun
    # tracking); a wing whose axis points the other way is driven negatively about its own axis
    xb.sense[:] = [1.0 if float(a @ xb.axes_b[0]) >= 0.0 else -1.0 for a in xb.axes_b]
    xb.jloc[:] = J_loc
    xb.pdp[X.PD_KP:X.PD_KP + 3] = kp
    xb.pdp[X.PD_KV:X.PD_KV + 3] = kv
    xb.pdp[X.PD_TMAX] = tmax
    xb.pdp[X.PD_EVERY] = cfg.pd_every
    xb.set_lead(cfg.torque_lead)
    xb.set_indices(model.ode2_index(hub_node) + 3, [model.ode2_index(j.node_rigid) + 3 for j in joints],
                   i_modes if cfg.record_modes else [])
    nsub = ka.nsub
    every = max(1, n // 100)
    set_load = model.load_setter()
    # the readings from the coordinates, in three calls, and the whole exchange in one compiled call
    # (mbs_jitter._kernels.exchange: readings, PD, rest torque, SADM macro step, torque loads, records)
    get_q, get_qd, get_qdd = model.coordinate_readers()
    qref = model.reference_coordinates()
    R0s = np.ascontiguousarray(np.array([j.frame_hub for j in joints], float).reshape(nj, 3, 3))
    Rjs = np.ascontiguousarray(np.array([j.frame_body for j in joints], float).reshape(nj, 3, 3))
    idx, par, wk, recb = xb.idx, xb.par, xb.wk, xb.rec
    sadm_args = (ka.fp, ka.ip, ka.sched_t, ka.sched_w, ka.sched_th, ka.traj, ka.state, ka.bridge, ka.energy)
    sadm_tail = (nsub, ka.out_mean, ka.out_state, ka.out_energy, ka.out_nmicro, ka.fail, ka.joint, ka.res)
    exchange = X.exchange
    # the loads are set from views of the load buffer (rows: the arrays', then the hub's)
    load_rows = [(tl, xb.loads[i]) for i, tl in enumerate(j.torque_load for j in joints)] + [(hub_load, xb.loads[nj])]
    k_done = 0

    def pre_step(t: float) -> bool:
        nonlocal k_done
        k = k_done
        if k >= n:
            return True
        status = exchange(get_q(), get_qd(), get_qdd(), qref, idx, R0s, Rjs, par, wk, recb, k, *sadm_args,
                          k * nsub, *sadm_tail)
        if status != K.ST_OK:
            raise_divergence(status, ka.fail, sadm, ka.state)
        for tl, row in load_rows:
            set_load(tl, "loadVector", row)
        k_done = k + 1
        if k % every == 0:
            if progress is not None:
                progress(k / n)
            if stop is not None and stop():
                return False  # Exudyn ends the simulation at this step
        return True

    t_start, c_start = time.perf_counter(), time.process_time()
    timers: dict = {}
    counts: dict = {}
    newton_steps = model.integrate(n, H, pre_step, spectral_radius=cfg.spectral_radius, newton_rtol=cfg.newton_rtol,
                                   timings=timers, trapezoidal=cfg.integrator == "trapezoidal",
                                   max_modified_newton_iterations=cfg.max_modified_newton_iterations, counts=counts)
    wall, cpu = time.perf_counter() - t_start, time.process_time() - c_start
    newton_per_step = newton_steps / max(n, 1)
    m = k_done  # steps done (n unless stopped)
    complete = m == n
    # the state at the end of the last step: the readings (and modes) of row m; the loads of the last step held
    # (the SADM is not advanced: the exchange's reading part only, on copies of the work buffers)
    q = get_q()
    read_state(q, get_qd(), get_qdd(), qref, idx[X.I_HUB], idx[X.I_WINGS:X.I_WINGS + nj], R0s, Rjs, xb.att[m],
               xb.rate[m], xb.theta[m], xb.thetad[m], np.zeros(nj))
    if cfg.record_modes:
        xb.eta[m] = q[np.asarray(i_modes, np.int64)]
    for v in (xb.tpd, xb.cm, xb.cmhub):
        v[m] = v[max(m - 1, 0)]
    rec = {"att": xb.att[:m + 1], "rate": xb.rate[:m + 1], "tpd": xb.tpd[:m + 1], "theta": xb.theta[:m + 1],
           "thetad": xb.thetad[:m + 1], "cm": xb.cm[:m + 1], "cmhub": xb.cmhub[:m + 1]}
    eta = xb.eta[:m + 1] if cfg.record_modes else None
    n = m
    t = np.arange(n + 1) * H
    jn = list(model.joint_names)
    data = {
        "att_x": ("time", rec["att"][:, 0], {"units": "rad", "long_name": "hub attitude about x_b (line of sight)"}),
        "att_y": ("time", rec["att"][:, 1], {"units": "rad", "long_name": "hub attitude about y_b (line of sight)"}),
        "att_z": ("time", rec["att"][:, 2], {"units": "rad", "long_name": "hub attitude about z_b"}),
        "rate_x": ("time", rec["rate"][:, 0], {"units": "rad/s"}),
        "rate_y": ("time", rec["rate"][:, 1], {"units": "rad/s"}),
        "rate_z": ("time", rec["rate"][:, 2], {"units": "rad/s"}),
        "torque_pd": (("time", "axis"), rec["tpd"], {"units": "N m", "long_name": "attitude control torque on the hub (Rb), held over the step"}),
        "theta": (("time", "joint"), rec["theta"], {"units": "rad", "long_name": "joint angle from the initial tilt"}),
        "thetad": (("time", "joint"), rec["thetad"], {"units": "rad/s", "long_name": "joint rate"}),
        "torque_sadm": (("time", "joint"), rec["cm"], {"units": "N m", "long_name": "SADM torque on the array about its joint axis, mean over the step"}),
        "torque_sadm_hub": (("time", "joint"), rec["cmhub"], {"units": "N m", "long_name": "SADM torque on the hub about the joint axis (reaction and rotor), mean over the step"}),
    }
    if eta is not None:
        data["eta"] = (("time", "mode"), eta, {"units": "kg^1/2 m", "long_name": "modal coordinates (mass-normalised)"})
    coords = {"time": ("time", t, {"units": "s"}), "joint": jn, "axis": ["x", "y", "z"]}
    if eta is not None:
        coords["mode"] = mode_names
    assumptions = list(model.assumptions) + [
        f"SADM co-simulation, scheme 'local', macro step {H:g} s, fine step {sadm.dt_s:g} s; the rest torque on "
        "the joint from the joint acceleration at the start of the step, held over it at its mean predicted "
        "from the last two start values; the mean SADM torque of a step is held over the multibody step",
        f"SADM local inertia J_loc = {', '.join(f'{v:.4g}' for v in J_loc)} kg m^2 (instantaneous joint inertia, "
        "modes and hub free, J_Gear included)",
        f"attitude control PD (Eq. 14), w_des = {pd.w_des_rad_s:g} rad/s, zeta = {pd.zeta:g}, "
        f"saturation {pd.torque_limit_N_m:g} N m, sampled every {cfg.pd_every} step(s) and held",
        (f"generalised-alpha, step {H:g} s, spectral radius {cfg.spectral_radius:g}"
         if cfg.integrator == "generalized-alpha" else f"implicit trapezoidal rule (Newmark 1/4, 1/2), step {H:g} s")
        + f", modified Newton (relative tolerance {cfg.newton_rtol:g}; the Jacobian updated after "
          f"{cfg.max_modified_newton_iterations} iteration(s) of a step that do not converge), fixed step",
        "line of sight = hub attitude about x_b, y_b (Tait-Bryan xyz angles of the hub)",
        "one driver: the wings turn the same way about the first wing's axis in the hub frame (a wing mounted "
        "the other way is driven negatively about its own axis)",
    ]
    if cfg.torque_lead:
        assumptions.append(f"torque loads set with a lead: (1 + {cfg.torque_lead:g}) L_k - {cfg.torque_lead:g} L_(k-1) "
                           "of the step's loads L (compensating the half-step lag of a load held over the implicit step)")
    attrs = {"duration_s": n * H, "dt_s": H, "mu": sadm.mu, "scenario": sc.name, "complete": int(complete),
             "tilts_deg": str({k: float(np.degrees(v)) for k, v in sc.tilts_rad().items()}),
             "assumptions": list(dict.fromkeys(assumptions)), "model": "mbs_jitter.hifi (Exudyn FFRF)",
             "exudyn_version": exudyn_version()}
    ds = xr.Dataset(data, coords=coords, attrs=attrs)
    return HifiRun(ds, wall, float(timers.get("python", float("nan"))), cpu, newton_per_step, timers,
                   int(counts.get("jacobians", 0)))


def torque_response(model: HifiModel, cm_N_m, duration_s: float, dt_s: float = 1e-3):
    """Response of the free model to constant drive torques (no SADM, no attitude control).

    Parameters
    ----------
    model : HifiModel
        the model (at rest at t = 0).
    cm_N_m : array_like, shape (n_joints,)
        drive torque on each array, positive about its joint axis (reaction on the hub), N m.
    duration_s : float
        simulated time, s.
    dt_s : float, optional
        step, s.

    Returns
    -------
    t_s : ndarray, shape (n,)
        the start of every step, s.
    theta_rad : ndarray, shape (n, n_joints)
        the joint angles, rad.
    attitude_rad : ndarray, shape (n, 3)
        the hub attitude, rad.
    """
    joints = model.joint_items
    cm = np.broadcast_to(np.asarray(cm_N_m, float), (len(joints),))
    n = int(round(duration_s / dt_s))
    for j, c in zip(joints, cm):
        axis_a = model.spacecraft.appendage(j.name).connection.axis
        model.set_torque(j.torque_load, float(c) * np.asarray(axis_a))
    model.set_torque(model.hub_torque_load, -(cm @ np.array([j.axis_b for j in joints])))
    th = np.zeros((n, len(joints)))
    att = np.zeros((n, 3))
    state = {"k": 0}

    def pre_step(t: float) -> bool:
        k = state["k"]
        if k < n:
            att[k] = model.hub_attitude()
            for i, j in enumerate(joints):
                th[k, i] = model.joint_angle(j)
            state["k"] = k + 1
        return True

    model.integrate(n, dt_s, pre_step)
    return np.arange(n) * dt_s, th, att
