"""Pointing of a nonlinear run: APE/RPE and the linear closed-loop references.

The mirror loop on the run's line of sight is :func:`mbs_jitter.fsm.correction.correct_line_of_sight`,
the one the jitter budget and ``mbs-jitter fsm`` use (see :mod:`mbs_jitter.hifi.study`).

The linear reference (used while no linear jitter budget of the same case is available to
compare with): the linear inverse model of the same spacecraft (same modes, ``J_Gear`` on
the joints), closed by the same PD law (without saturation), driven by the SADM torques the
nonlinear run recorded (the mean torque on each array and the drive's torque on the hub,
per step, held over the step: zero-order hold). Labelled ``linear closed loop, replayed SADM
torques`` in every result.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from mbs_jitter import linear
from mbs_jitter import signals as sg
from mbs_jitter.aocs import PDAttitudeControl, REFERENCE_PD
from mbs_jitter.budget.closed_loop import with_gear_inertia
from mbs_jitter.pointing import DEFAULT_CONVENTION, DEFAULT_WINDOW_S, pointing_metrics
from mbs_jitter.spacecraft import Spacecraft

__all__ = ["with_gear_inertia", "PointingSummary", "pointing_summary", "summary_of_metrics", "linear_reference",
           "replay_reference", "budget_reference", "budget_record", "pd_from_aocs", "LINEAR_REFERENCE_LABEL", "BUDGET_LABEL",
           "REPLAY_LABEL"]

LINEAR_REFERENCE_LABEL = "linear closed loop (inverse model + PD), replayed SADM torques of the nonlinear run"
BUDGET_LABEL = "linear jitter budget, same case (mbs_jitter.budget.closed_loop.simulate_case)"
REPLAY_LABEL = ("linear model at a fixed tilt, the run's own SADM torques, the run's digital saturated PD "
                "(replay: the structure and kinematics of the budget, the torques of the run)")


def pd_from_aocs(aocs) -> PDAttitudeControl:
    """The PD law of a budget ``[aocs]`` table (same w_des, zeta and saturation).

    Parameters
    ----------
    aocs : AocsConfig
        the ``[aocs]`` table.

    Returns
    -------
    PDAttitudeControl
        the law.
    """
    return PDAttitudeControl(aocs.w_des_rad_s, aocs.zeta, aocs.torque_limit_N_m)


def budget_record(sc: Spacecraft, sadm, aocs, budget, *, duration_s: float, settle_s: float,
                  dt_s: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """The line of sight of the linear jitter budget's closed loop for the same case (mu, N_red, duration, step).

    Parameters are those of :func:`budget_reference`. Returns (t (n,), s; line of sight (n, 2), rad).

    Parameters
    ----------
    sc : Spacecraft
        as in :func:`budget_reference`.
    sadm : SadmConfig
        the scenario's ``[sadm]`` table.
    aocs : AocsConfig
        its ``[aocs]`` table.
    budget : BudgetConfig
        its ``[budget]`` table.
    duration_s, settle_s : float
        the run's length and settling time, s.
    dt_s : float, optional
        the structure step, s.

    Returns
    -------
    t_s : ndarray, shape (n,)
        the time, s.
    los_rad : ndarray, shape (n, 2)
        the line of sight about x_b and y_b, rad.
    """
    from mbs_jitter.budget.closed_loop import simulate_case

    b = budget.model_copy(update={"settle_s": float(settle_s)})
    res = simulate_case(sc, sadm, aocs, b, mu=sadm.mu, n_red=sadm.n_red, duration_s=duration_s,
                        structure_dt_s=dt_s)
    return np.asarray(res.t_s, float), np.asarray(res.att_rad, float)[:, :2]


def budget_reference(sc: Spacecraft, sadm, aocs, budget, *, duration_s: float, settle_s: float,
                     dt_s: float = 1e-3) -> PointingSummary:
    """APE/RPE of the linear jitter budget's closed loop for the same case (mu, N_red, duration, step).

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft of the run (same modes; without ``J_Gear``, the budget adds it).
    sadm : SadmConfig
        the scenario's ``[sadm]`` table.
    aocs : AocsConfig
        its ``[aocs]`` table (:mod:`mbs_jitter.config.budget`).
    budget : BudgetConfig
        its ``[budget]`` table.
    duration_s, settle_s : float
        the run's length and settling time, s.
    dt_s : float, optional
        the structure step, s.

    Returns
    -------
    PointingSummary
        the budget's APE and RPE of the case.
    """
    t, los = budget_record(sc, sadm, aocs, budget, duration_s=duration_s, settle_s=settle_s, dt_s=dt_s)
    return pointing_summary(t, los, settle_s=settle_s, window_s=budget.window_s, convention=budget.convention,
                            label=BUDGET_LABEL)


@dataclass(frozen=True)
class PointingSummary:
    """APE and RPE of a line of sight (axes x_b, y_b), rad, after ``settle_s``.

    Attributes
    ----------
    ape_max_rad, rpe_max_rad : dict
        per axis, the largest absolute value, rad.
    ape_rms_rad, rpe_rms_rad : dict
        per axis, RMS, rad.
    settle_s, window_s : float
        the metric parameters, s.
    label : str
        what line of sight this is.
    """

    ape_max_rad: dict
    rpe_max_rad: dict
    ape_rms_rad: dict
    rpe_rms_rad: dict
    settle_s: float
    window_s: float
    label: str

    def to_dict(self) -> dict:
        """JSON-ready figures.

        Returns
        -------
        dict
            the summary's figures, JSON-ready.
        """
        return {"label": self.label, "ape_max_rad": self.ape_max_rad, "rpe_max_rad": self.rpe_max_rad,
                "ape_rms_rad": self.ape_rms_rad, "rpe_rms_rad": self.rpe_rms_rad,
                "settle_s": self.settle_s, "window_s": self.window_s}


def pointing_summary(t_s, los_rad, *, settle_s: float, window_s: float = DEFAULT_WINDOW_S,
                     convention: str = DEFAULT_CONVENTION, label: str = "") -> PointingSummary:
    """APE/RPE (:func:`mbs_jitter.pointing.pointing_metrics`) of a (n, 2) line of sight about x_b, y_b.

    Parameters
    ----------
    t_s : array_like, shape (n,)
        the time, s.
    los_rad : array_like, shape (n, 2)
        the line of sight about x_b and y_b, rad.
    settle_s : float
        the settling time, s.
    window_s : float, optional
        the RPE window, s.
    convention : str, optional
        the RPE convention (:data:`mbs_jitter.config.limits.CONVENTIONS`).
    label : str, optional
        what the line of sight is.

    Returns
    -------
    PointingSummary
        its APE and RPE.
    """
    pm = pointing_metrics(t_s, los_rad, settle_s=settle_s, window_s=window_s, convention=convention, axes=("x", "y"))
    return summary_of_metrics(pm, settle_s=settle_s, window_s=window_s, label=label)


def summary_of_metrics(metrics, *, settle_s: float, window_s: float, label: str = "") -> PointingSummary:
    """The :class:`PointingSummary` of metrics already computed (:class:`mbs_jitter.pointing.PointingMetrics`).

    Parameters
    ----------
    metrics : PointingMetrics
        the metrics.
    settle_s : float
        the settling time they used, s.
    window_s : float
        their RPE window, s.
    label : str, optional
        what they are of.

    Returns
    -------
    PointingSummary
        the summary.
    """
    return PointingSummary(metrics.ape.max_rad(), metrics.rpe.max_rad(), metrics.ape.rms_rad(), metrics.rpe.rms_rad(),
                           float(settle_s), float(window_s), label)


def linear_reference(sc: Spacecraft, dataset, pd: PDAttitudeControl = REFERENCE_PD) -> np.ndarray:
    """The line of sight (n, 2) [rad] of the linear closed loop driven by a run's SADM torques.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft of the run, with ``J_Gear`` (see :func:`with_gear_inertia`).
    dataset : xarray.Dataset
        the run's dataset (``time``, ``torque_sadm``, ``torque_sadm_hub``).
    pd : PDAttitudeControl, optional
        the attitude law of the run.

    Returns
    -------
    ndarray, shape (n, 2)
        attitude about x_b and y_b of the linear model, rad, on the run's time grid.
    """
    G = linear.inverse_model(sc)
    joints = [a.name for a in sc.joints]
    ins = list(sg.WRENCH[3:]) + [sg.joint_torque(j) for j in joints]
    outs = list(sg.ATTITUDE) + list(sg.RATE)
    ii = [list(G.input_labels).index(s) for s in ins]
    oo = [list(G.output_labels).index(s) for s in outs]
    A = np.asarray(G.A, float)
    B = np.asarray(G.B, float)[:, ii]
    C = np.asarray(G.C, float)[oo]
    if np.abs(np.asarray(G.D, float)[np.ix_(oo, ii)]).max() > 0:
        raise ValueError("linear reference: attitude and rate outputs must have no feedthrough")
    kp, kv = pd.gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
    K = np.zeros((3, 6))
    K[:, :3] = np.diag(-kv * kp)
    K[:, 3:] = np.diag(-kv)
    Acl = A + B[:, :3] @ K @ C
    t = np.asarray(dataset["time"].values, float)
    dt = float(t[1] - t[0])
    n, nx, nu = t.size, A.shape[0], B.shape[1]
    E = expm(np.block([[Acl, B], [np.zeros((nu, nx + nu))]]) * dt)
    Ad, Bd = E[:nx, :nx], E[:nx, nx:]
    cm = np.asarray(dataset["torque_sadm"].values, float)
    hub = np.asarray(dataset["torque_sadm_hub"].values, float)
    axes_b = np.array([a.frame_rotation() @ a.connection.axis for a in sc.joints]).reshape(len(joints), 3)
    # the Cm inputs of the linear model act on the array and (reaction) on the hub: the extra hub
    # torque is the rotor's reaction only, hub_torque_mean + Cbar
    u = np.hstack([(hub + cm) @ axes_b, cm])
    x = np.zeros(nx)
    out = np.empty((n, 2))
    Cl = C[:2]
    for k in range(n):
        out[k] = Cl @ x
        x = Ad @ x + Bd @ u[k]
    return out


def _linear_io(sc: Spacecraft):
    """(A, B, C, axes_b) of the linear inverse model: inputs T_x..T_z, Cm_<joint>; outputs attitude, rate."""
    G = linear.inverse_model(sc)
    joints = [a.name for a in sc.joints]
    ins = list(sg.WRENCH[3:]) + [sg.joint_torque(j) for j in joints]
    outs = list(sg.ATTITUDE) + list(sg.RATE)
    ii = [list(G.input_labels).index(s) for s in ins]
    oo = [list(G.output_labels).index(s) for s in outs]
    if np.abs(np.asarray(G.D, float)[np.ix_(oo, ii)]).max() > 0:
        raise ValueError("linear reference: attitude and rate outputs must have no feedthrough")
    axes_b = np.array([a.frame_rotation() @ a.connection.axis for a in sc.joints]).reshape(len(joints), 3)
    return np.asarray(G.A, float), np.asarray(G.B, float)[:, ii], np.asarray(G.C, float)[oo], axes_b


def replay_reference(sc: Spacecraft, dataset, pd: PDAttitudeControl, pd_every: int, *,
                     gains_from: Spacecraft | None = None) -> np.ndarray:
    """The line of sight (n, 2) [rad] of the linear model driven by a run's SADM torques, closed by the run's PD.

    The experiment that separates the structure from the drive coupling: the linear inverse model
    at the fixed tilts of ``sc`` (the model of the budget, exact zero-order hold at the run's step)
    receives the SADM torques the nonlinear run recorded (mean torque on each array and the drive's
    torque on the hub, held over each step), and the same digital PD as the run (Eq. 14 on the
    total static inertia, saturated per axis, sampled every ``pd_every`` steps and held) closes the
    loop on its own attitude. Agreement with the run means the structure and the kinematics (a
    moving tilt, centripetal and Coriolis terms, second-order invariants) do not change the line of
    sight; what differs from the budget is then in the torques, i.e. the SADM coupling.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft at the tilt of the replay, with ``J_Gear`` (see :func:`with_gear_inertia`).
    dataset : xarray.Dataset
        the run's dataset (``time``, ``torque_sadm``, ``torque_sadm_hub``).
    pd : PDAttitudeControl
        the run's attitude law.
    pd_every : int
        its sampling in steps (>= 1).
    gains_from : Spacecraft or None, optional
        the spacecraft whose total static inertia gave the run's PD gains (default ``sc``).

    Returns
    -------
    ndarray, shape (n, 2)
        the line of sight about x_b and y_b, rad, on the run's time grid.
    """
    from mbs_jitter._kernels.hifi import replay_loop

    A, B, C, axes_b = _linear_io(sc)
    t = np.asarray(dataset["time"].values, float)
    dt = float(t[1] - t[0])
    nx, nu = A.shape[0], B.shape[1]
    E = expm(np.block([[A, B], [np.zeros((nu, nx + nu))]]) * dt)
    cm = np.asarray(dataset["torque_sadm"].values, float)
    hub = np.asarray(dataset["torque_sadm_hub"].values, float)
    u = np.ascontiguousarray(np.hstack([(hub + cm) @ axes_b, cm]))
    kp, kv = pd.gains(np.diag((sc if gains_from is None else gains_from).mass_properties().inertia_com_kg_m2))
    out = np.empty((t.size, 6))
    replay_loop(np.ascontiguousarray(E[:nx, :nx]), np.ascontiguousarray(E[:nx, nx:]), np.ascontiguousarray(C), u,
                np.asarray(kp, float), np.asarray(kv, float), float(pd.torque_limit_N_m), int(pd_every), out)
    return out[:, :2]
