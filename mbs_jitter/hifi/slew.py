"""What the linear budget neglects, measured: a nonlinear run with the arrays slewing, against the budget.

:func:`slew_run` drives both arrays at a commanded output speed (the nominal 0.0042 deg/s, or a
slew through a large angle) in the Exudyn model, the flexible bodies of either path (the mesh
path has every inertia invariant), and compares its APE/RPE with the linear jitter budget of the
same case at the tilts the run passes through after its settling time: the budget's closed loop at
each of ``budget_tilts_deg`` (the linear model, the LFT evaluated at that tilt), and its envelope
(largest over those tilts), the value a user of the budget would quote for the slew.

The difference is split by a replay (:func:`~mbs_jitter.hifi.analysis.replay_reference`): the
budget's linear model at each of those tilts driven by the run's own SADM torques and closed by the
run's PD. Run against replay is what the structure and the kinematics change (the moving tilt,
centripetal and Coriolis terms, second-order invariants); replay against budget is what the SADM
torques differ by, i.e. the SADM coupling. The figures are given in the ``[budget]`` convention
(:data:`mbs_jitter.pointing.DEFAULT_CONVENTION` by default) and in ``"centred"`` (which cancels the
hub's drift); the reference case's analysis is in the hifi README.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mbs_jitter.pointing import DEFAULT_CONVENTION

__all__ = ["SlewRun", "slew_run", "slew_torque_lead", "SLEW_DT_S", "SLEW_TORQUE_LEAD"]

#: multibody (co-simulation) step of a slew run, s, and the lead of its torque loads when the motor's
#: micro-step frequency is above the Nyquist frequency of that step (:func:`slew_torque_lead`). A load
#: held over Exudyn's implicit step acts as if half a step late; in the drive loop at 1 deg/s (micro-step
#: frequency 720 Hz) that lag left the start-up oscillation of the wings' 3 Hz modes less damped than
#: the budget's: centred RPE of the reference 90 deg slew 9.05e-7 at 1 ms, 1.57e-7 at 0.25 ms, the
#: budget 8.56e-8; with the loads led by half a step, at 1 ms: 9.0e-8 (centred), 3.424e-6 against the
#: budget's 3.417e-6 ('all'). At the nominal speed (3 Hz) the lead is wrong: the drive torque's RMS
#: over 12 s 0.233 N m against the converged 0.0714 (hifi README)
SLEW_DT_S = 1e-3
SLEW_TORQUE_LEAD = 0.5


def slew_torque_lead(drive, dt_s: float) -> float:
    """The lead of a slew run's torque loads: :data:`SLEW_TORQUE_LEAD` when the micro-step frequency of
    ``drive`` (``SadmConfig.fundamental_hz``) is above ``1 / (2 dt_s)``, else 0 (measured at two
    speeds of the reference case, 3 Hz and 720 Hz at 1 ms: see :data:`SLEW_DT_S`).

    Parameters
    ----------
    drive : SadmConfig
        the drive mechanism of the run.
    dt_s : float
        the multibody step, s.

    Returns
    -------
    float
        the lead.
    """
    return SLEW_TORQUE_LEAD if drive.fundamental_hz > 0.5 / float(dt_s) else 0.0


@dataclass(frozen=True)
class SlewRun:
    """A slewing (or nominal-speed) nonlinear run against the linear budget (SI units, angles in deg).

    Attributes
    ----------
    label : str
        what run this is.
    bodies : str
        the path of the flexible bodies (``hybrid`` or ``mesh``).
    omega_sa_deg_s : float
        commanded output speed of the drives, deg/s.
    duration_s, settle_s : float
        run length and start of the metrics, s.
    tilt_start_deg, tilt_end_deg : float
        tilt of the first array at the start and end of the metrics, deg.
    ape_max_rad, rpe_max_rad : float
        the run's largest APE and RPE over x_b, y_b, rad.
    budget_tilts_deg : tuple of float
        tilts of the budget cases, deg.
    ape_max_rad_budget, rpe_max_rad_budget : tuple of float
        per budget tilt, rad.
    ape_rel_diff_budget, rpe_rel_diff_budget : float
        (run - envelope) / envelope, envelope = largest over the tilts.
    real_time_factor : float
        simulated over wall time of the Exudyn run.
    dt_s : float
        the run's multibody step, s.
    convention : str
        the RPE window convention of the figures above (the ``[budget]`` one,
        :data:`mbs_jitter.pointing.DEFAULT_CONVENTION` by default).
    rpe_max_rad_replay : tuple of float
        per budget tilt, the RPE of the replay (:func:`~mbs_jitter.hifi.analysis.replay_reference`:
        the budget's linear model at that fixed tilt driven by this run's own SADM torques, closed by the
        run's PD), rad.
    rpe_rel_diff_replay : float
        (run - replay envelope) / replay envelope: what the structure and the kinematics
        (the moving tilt, centripetal and Coriolis terms, second-order invariants) change.
    rpe_rel_diff_coupling : float
        (replay envelope - budget envelope) / budget envelope: what the SADM torques
        of the run differ by, i.e. the SADM coupling (co-simulation scheme and step).
    rpe_by_convention : dict
        per convention (``convention`` and ``"centred"``, which cancels a linear drift),
        the RPE of the run, the budget envelope and the replay envelope, rad.
    explanation : str
        the above in words, with the figures.
    real_time_factor_cpu : float
        simulated time over the process's CPU time of the Exudyn run.
    torque_lead : float
        the lead of the run's torque loads (``HifiRunConfig.torque_lead``).
    """

    label: str
    bodies: str
    omega_sa_deg_s: float
    duration_s: float
    settle_s: float
    tilt_start_deg: float
    tilt_end_deg: float
    ape_max_rad: float
    rpe_max_rad: float
    budget_tilts_deg: tuple[float, ...]
    ape_max_rad_budget: tuple[float, ...]
    rpe_max_rad_budget: tuple[float, ...]
    ape_rel_diff_budget: float
    rpe_rel_diff_budget: float
    real_time_factor: float
    dt_s: float
    convention: str = DEFAULT_CONVENTION
    rpe_max_rad_replay: tuple[float, ...] = ()
    rpe_rel_diff_replay: float = float("nan")
    rpe_rel_diff_coupling: float = float("nan")
    rpe_by_convention: dict = field(default_factory=dict)
    explanation: str = ""
    real_time_factor_cpu: float = float("nan")
    torque_lead: float = 0.0

    def to_dict(self) -> dict:
        """JSON-ready figures.

        Returns
        -------
        dict
            the run's figures, JSON-ready.
        """
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


def slew_run(sc, sadm, aocs, budget, *, omega_sa_deg_s: float, duration_s: float, budget_tilts_deg,
             bodies=None, bodies_label: str = "hybrid", settle_s: float | None = None, label: str = "",
             dt_s: float = SLEW_DT_S, torque_lead: float | None = None) -> SlewRun:
    """Run the Exudyn model with the drives at ``omega_sa_deg_s`` and compare with the budget at tilts.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft (already truncated to the modes kept), joints at the start tilt.
    sadm : SadmConfig
        the scenario's ``[sadm]`` table.
    aocs : AocsConfig
        the scenario's ``[aocs]`` table.
    budget : BudgetConfig
        the scenario's ``[budget]`` table.
    omega_sa_deg_s : float
        commanded output speed, deg/s (replaces ``sadm.omega_sa_deg_s``).
    duration_s : float
        run length, s.
    budget_tilts_deg : sequence[float]
        tilts of the linear budget cases (the tilts the run passes through), deg.
    bodies : MeshBodies or None, optional
        mesh-path bodies (None: the hybrid-data path).
    bodies_label : str, optional
        names the path.
    settle_s : float or None, optional
        start of the metrics, s (None: half the run).
    label : str, optional
        what run this is.
    dt_s : float, optional
        multibody step of the Exudyn run, s (:data:`SLEW_DT_S`); the budget keeps its 1 ms.
    torque_lead : float or None, optional
        lead of the run's torque loads (None: :func:`slew_torque_lead`; 0: held over the step).

    Returns
    -------
    SlewRun
        the run's pointing and the budget's at the tilts it passes through.
    """
    from mbs_jitter.hifi.analysis import budget_record, pd_from_aocs, pointing_summary, replay_reference, with_gear_inertia
    from mbs_jitter.hifi.mesh_path import run_model
    from mbs_jitter.hifi.simulate import HifiRunConfig, simulate

    drive = sadm.model_copy(update={"omega_sa_deg_s": float(omega_sa_deg_s), "speed_schedule": ()})
    settle = 0.5 * float(duration_s) if settle_s is None else float(settle_s)
    pd = pd_from_aocs(aocs)
    pd_every = max(1, int(round(1.0 / (aocs.control_rate_hz * dt_s))))
    if torque_lead is None:
        torque_lead = slew_torque_lead(drive, dt_s)
    run = simulate(sc, HifiRunConfig(duration_s=float(duration_s), dt_s=float(dt_s), pd_every=pd_every,
                                     record_modes=False, torque_lead=float(torque_lead)), drive, pd,
                   model=run_model(sc, drive.j_gear_kg_m2, bodies))
    t, los = run.line_of_sight()
    conv = budget.convention
    convs = tuple(dict.fromkeys((conv, "centred")))

    def metrics(tt, x, c):
        p = pointing_summary(tt, x, settle_s=settle, window_s=budget.window_s, convention=c)
        return max(p.ape_max_rad.values()), max(p.rpe_max_rad.values())

    tilt0 = float(np.degrees(sc.tilts_rad()[sc.joints[0].name]))
    theta = tilt0 + np.degrees(np.asarray(run.dataset["theta"].values, float)[:, 0])
    k0 = int(np.searchsorted(t, settle))
    rec = {c: {"run": metrics(t, los, c)[1], "budget": [], "replay": []} for c in convs}
    ape_b, rpe_b = [], []
    for tilt in budget_tilts_deg:
        s = sc.with_tilts(np.radians(float(tilt)))
        tb, lb = budget_record(s, drive, aocs, budget, duration_s=float(duration_s), settle_s=settle)
        lr = replay_reference(with_gear_inertia(s, drive.j_gear_kg_m2), run.dataset, pd, pd_every, gains_from=sc)
        for c in convs:
            a_b, r_b = metrics(tb, lb, c)
            rec[c]["budget"].append(r_b)
            rec[c]["replay"].append(metrics(t, lr, c)[1])
            if c == conv:
                ape_b.append(a_b)
                rpe_b.append(r_b)
    ape, rpe = metrics(t, los, conv)
    by_conv = {c: {"rpe_max_rad": v["run"], "rpe_max_rad_budget": max(v["budget"]),
                   "rpe_max_rad_replay": max(v["replay"])} for c, v in rec.items()}
    rep = max(rec[conv]["replay"])
    d_rep, d_cpl = (rpe - rep) / rep, (rep - max(rpe_b)) / max(rpe_b)
    return SlewRun(label, bodies_label, float(omega_sa_deg_s), float(duration_s), settle, float(theta[k0]),
                   float(theta[-1]), ape, rpe, tuple(float(v) for v in budget_tilts_deg), tuple(ape_b), tuple(rpe_b),
                   (ape - max(ape_b)) / max(ape_b), (rpe - max(rpe_b)) / max(rpe_b), run.real_time_factor,
                   float(dt_s), conv, tuple(rec[conv]["replay"]), d_rep, d_cpl, by_conv,
                   _explain(conv, by_conv, d_rep, d_cpl, float(dt_s), float(torque_lead)), run.real_time_factor_cpu,
                   float(torque_lead))


def _explain(conv: str, by_conv: dict, d_rep: float, d_cpl: float, dt_s: float, lead: float) -> str:
    """The slew's difference to the budget in words, from this run's figures."""
    def pct(x):
        return f"{100.0 * x:+.1f} %"

    parts = [f"'{c}': run {v['rpe_max_rad']:.3e} rad, budget {v['rpe_max_rad_budget']:.3e} rad "
             f"({pct(v['rpe_max_rad'] / v['rpe_max_rad_budget'] - 1.0)}), replay {v['rpe_max_rad_replay']:.3e} rad"
             for c, v in by_conv.items()]
    text = (f"RPE against the budget ({'; '.join(parts)}). The replay is the budget's linear model at a fixed tilt "
            f"driven by this run's own SADM torques and closed by the run's PD; it differs from the run by "
            f"{pct(d_rep)} and from the budget by {pct(d_cpl)} ('{conv}'). ")
    if abs(d_rep) <= 0.02 and abs(d_cpl) <= 0.02:
        text += ("The run agrees with the budget: the linear budget is enough at this speed (the structure and "
                 "the kinematics it neglects, the moving tilt, centripetal and Coriolis terms, the second-order "
                 "invariants, change the line of sight by that first figure).")
    elif abs(d_rep) <= 0.05 and abs(d_cpl) > abs(d_rep):
        text += ("The structure and the kinematics (the moving tilt, centripetal and Coriolis terms, the "
                 "second-order invariants) change the line of sight by no more than that first figure: the "
                 "difference to the budget is in the SADM torques, i.e. the SADM coupling (this run's "
                 f"co-simulation at {dt_s * 1e3:g} ms, torque loads led by {lead:g} step, against the budget's "
                 "scheme), not in what the linear model neglects.")
    else:
        text += ("The structure and the kinematics (what the linear model neglects at this speed) account for "
                 "the first figure, the SADM coupling for the second.")
    if "centred" in by_conv and conv != "centred":
        text += (f" '{conv}' counts a drift of the hub (rate x window / 2, e.g. while the PD is saturated); "
                 "'centred' cancels a linear drift and shows the oscillations.")
    return text
