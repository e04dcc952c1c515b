"""The candidates in the time domain: each one's written scenario, its budget and its robust campaign.

A candidate of the screen is verified on the scenario file the co-design writes for it
(:func:`candidate_text`: the scenario's own text with the design's ``[sadm]`` values, ``[budget]``
set to the design's one case (``mu``, ``n_red``) and the verification's duration, and a
``[campaign]`` table drawing ``verify_samples`` samples of the ``[uncertainty]`` box, with the
mirror when the design has one), read back by :func:`mbs_jitter.scenario.load_scenario`: what
``mbs-jitter budget`` and ``mbs-jitter campaign`` then run on that file is what was verified.

- the nominal budget (:func:`nominal_run`): :func:`mbs_jitter.budget.closed_loop.simulate_case` on
  the candidate's scenario, its APE and RPE maxima (with the mirror: the campaign's mirror stage
  on its line of sight) and the drive's tracking: the output shaft's departure from the commanded
  ramp ``+-w_SA t`` (the sign of the joint's axis) after settling. A rotor that slips loses at least one electrical period (four full
  steps); the drive is said to lose steps (or stall) when the departure's range exceeds one full
  step at the output, ``alpha_full / N_red``;
- the robust campaign: :func:`mbs_jitter.campaign.study.run_campaign` of the candidate's
  ``[campaign]`` table (time metric), each sample the time-domain budget on the campaign's drive
  fidelity (its default, or ``verify_fidelity``; a campaign off the switched drive re-runs its worst
  and borderline samples on it, and those figures are the ones used), on the same cluster.

A candidate passes when every run is ok, no step is lost, and the worst APE and RPE of the nominal
run and of the campaign's samples meet the requirements with the asked margins. The stores
(``verify/nominal``, ``verify/candidate_<k>``) resume like the search's.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from mbs_jitter.campaign.summary import ResultPart
from mbs_jitter.config.design import SADM_VARIABLES, DesignConfig

__all__ = ["candidate_text", "nominal_run", "NominalTask", "CandidateCheck", "check_candidate",
           "verification_window", "tracking"]


def verification_window(scenario, cfg: DesignConfig) -> tuple[float, float]:
    """The duration and settling of the time-domain runs: the table's, else the campaign's default
    (the scenario's ``[budget]`` ``duration_s`` and ``settle_s``).

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    cfg : DesignConfig
        the design table.

    Returns
    -------
    tuple[float, float]
        ``(duration_s, settle_s)``.
    """
    _, _, budget = scenario.tables()
    duration = float(cfg.verify_duration_s) if cfg.verify_duration_s is not None else float(budget.duration_s)
    settle = float(cfg.verify_settle_s) if cfg.verify_settle_s is not None else float(budget.settle_s)
    return duration, settle


def candidate_text(text: str, params: Mapping[str, float], scenario, cfg: DesignConfig, mirror) -> str:
    """The scenario file of one design: ``text`` (the scenario's own file) with the design written in.

    Edited with tomlkit (comments and layout kept): ``[sadm]`` gets the design's values (and the
    verification's fidelity when one is asked, as the ``[campaign]`` table's too); ``[budget]`` its one case (``mu``, ``n_red``) and the
    verification's ``duration_s`` and ``settle_s``; ``[campaign]`` is replaced by the robust campaign
    (``from_uncertainty``, ``verify_samples`` samples, Latin hypercube with the design's seed, time
    metric; the mirror's delay and frame rate when the design has one).

    Parameters
    ----------
    text : str
        the scenario file's text.
    params : Mapping[str, float]
        the design's values.
    scenario : Scenario
        the validated scenario of ``text``.
    cfg : DesignConfig
        the design table.
    mirror : dict or None
        the design's mirror (:func:`mbs_jitter.design.screen.mirror_of`).

    Returns
    -------
    str
        the design's scenario file.
    """
    import tomlkit

    doc = tomlkit.parse(text)
    for name in ("sadm", "budget"):
        if name not in doc:
            doc.add(name, tomlkit.table())
    sadm = doc["sadm"]
    for name, v in sorted(params.items()):
        if name in SADM_VARIABLES:
            item = tomlkit.item(int(round(v)) if name == "mu" else float(v))
            item.comment("co-design (mbs-jitter design)")
            sadm[name] = item
    if cfg.verify_fidelity is not None:
        sadm["fidelity"] = cfg.verify_fidelity
    sadm_cfg = scenario.tables()[0]
    mu = int(round(params.get("mu", sadm_cfg.mu)))
    n_red = float(params.get("n_red", sadm_cfg.n_red))
    duration, settle = verification_window(scenario, cfg)
    budget = doc["budget"]
    budget["mu"] = [mu]
    budget["n_red"] = [n_red]
    budget["duration_s"] = duration
    budget["settle_s"] = settle
    if "campaign" in doc:
        del doc["campaign"]
    camp = tomlkit.table()
    camp.add(tomlkit.comment("the design's robust verification (mbs-jitter design): the [uncertainty] box"))
    camp["from_uncertainty"] = True
    camp["samples"] = max(1, int(cfg.verify_samples))
    camp["plan"] = "lhs"
    camp["seed"] = int(cfg.seed)
    camp["metric"] = "time"
    if cfg.verify_fidelity is not None:
        camp["fidelity"] = cfg.verify_fidelity
    camp["time_duration_s"] = duration
    camp["time_settle_s"] = settle
    if mirror is not None:
        camp["mirror"] = True
        camp["fsm_delay_ms"] = float(mirror["delay_ms"])
        camp["fsm_frame_rate_hz"] = float(mirror["frame_rate_hz"])
    doc.add("campaign", camp)
    return tomlkit.dumps(doc)


def tracking(case, sadm, settle_s: float) -> dict[str, Any]:
    """The output shafts' departure from the commanded ramp after ``settle_s`` (module docstring).

    Parameters
    ----------
    case : CaseResult
        the nominal run.
    sadm : SadmConfig
        its drive.
    settle_s : float
        settling discarded [s].

    Returns
    -------
    dict
        ``departure_rad`` (per joint: max - min of ``theta_G -+ w_SA t``, the sign the joint turns), ``full_step_output_rad``
        (``alpha_full / N_red``) and ``lost_steps`` (a departure beyond it).
    """
    from mbs_jitter import signals as sg

    keep = case.t_store_s >= settle_s
    t = case.t_store_s[keep]
    out = {}
    for j in case.joints:
        col = list(case.output_names).index(sg.joint_angle(j))
        theta = case.outputs[keep, col]
        if not theta.size:
            out[j] = 0.0
            continue
        # the joint turns either way about its own axis (a wing mounted turned over): the ramp's sign is
        # the one that fits it best
        out[j] = float(min(np.ptp(theta - s * sadm.omega_sa_rad_s * t) for s in (1.0, -1.0)))
    step = float(sadm.alpha_full_rad / sadm.n_red)
    return {"departure_rad": out, "full_step_output_rad": step, "lost_steps": any(v > step for v in out.values())}


def nominal_run(scenario, settle_s: float, duration_s: float, mirror_cfg=None) -> dict[str, Any]:
    """The nominal time-domain budget of one candidate's scenario, its tracking and (mirror) its corrected figures.

    Parameters
    ----------
    scenario : Scenario
        the candidate's scenario (its ``[sadm]`` the design's).
    settle_s, duration_s : float
        the run's settling and duration [s].
    mirror_cfg : CampaignConfig or None, optional
        the candidate's campaign table when the design has a mirror (its mirror stage).

    Returns
    -------
    dict
        ``ape_rad`` and ``rpe_rad`` per axis (with the mirror: the corrected line of sight's), ``open``
        (the uncorrected figures), ``tracking``, ``fsm`` (mirror), ``wall_s``.
    """
    import time

    from mbs_jitter.aocs import PDAttitudeControl  # noqa: F401  (the budget's PD, imported by simulate_case)
    from mbs_jitter.budget.closed_loop import discretise_structure, simulate_case, with_gear_inertia
    from mbs_jitter.campaign.task import sample_convention
    from mbs_jitter.scenario import build_spacecraft

    t0 = time.perf_counter()
    sadm, aocs, budget = scenario.tables()
    sc = build_spacecraft(scenario)
    st = discretise_structure(with_gear_inertia(sc, sadm.j_gear_kg_m2), budget.structure_dt_s)
    b = budget.with_updates(duration_s=duration_s, settle_s=settle_s, convention=sample_convention(scenario))
    case = simulate_case(sc, sadm, aocs, b, mu=sadm.mu, n_red=sadm.n_red, structure=st)
    ape = {a: float(case.ape_max_rad[a]) for a in "xyz"}
    rpe = {a: float(case.rpe_max_rad[a]) for a in "xyz"}
    out: dict[str, Any] = {"ape_rad": ape, "rpe_rad": rpe, "open": {"ape_rad": ape, "rpe_rad": rpe},
                           "tracking": tracking(case, sadm, settle_s)}
    if mirror_cfg is not None:
        from mbs_jitter.campaign.mirror import mirror_stage

        f = mirror_stage(mirror_cfg, b, {}, case.t_s, case.att_rad, settle_s=settle_s, convention=b.convention)
        out["fsm"] = f
        out["ape_rad"] = dict(f["ape_max_rad"])
        out["rpe_rad"] = dict(f["rpe_max_rad"])
    bad = [k for m in ("ape_rad", "rpe_rad") for k, v in out[m].items() if not np.isfinite(v)]
    if bad:
        from mbs_jitter.errors import SimulationError

        raise SimulationError(f"non-finite {', '.join(bad)}: the simulation diverged")
    out["wall_s"] = time.perf_counter() - t0
    return out


@dataclass(frozen=True)
class NominalTask:
    """Picklable ``candidate index -> nominal record`` (:func:`nominal_run` of each candidate's scenario).

    Attributes
    ----------
    scenarios : tuple of Scenario
        the candidates' scenarios.
    mirrors : tuple
        each candidate's campaign table when it has a mirror, else None.
    duration_s, settle_s : float
        the runs' duration and settling [s].
    """

    scenarios: tuple
    mirrors: tuple
    duration_s: float
    settle_s: float

    def __call__(self, index: int) -> dict:
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1, user_api="blas"):   # as the campaign's worker processes run
            return nominal_run(self.scenarios[int(index)], self.settle_s, self.duration_s, self.mirrors[int(index)])


@dataclass(frozen=True)
class CandidateCheck(ResultPart):
    """One candidate verified in the time domain, beside its screen.

    Attributes
    ----------
    trial : int
        the search's trial number.
    params : dict
        the design.
    scenario : str
        its written scenario file.
    screen_rpe_rad, screen_ape_rad : float
        the robust screen's figures (worst sample, worst axis) [rad].
    time_rpe_rad, time_ape_rad : float or None
        the time domain's worst over the nominal run and the campaign's samples (worst axis) [rad].
    nominal_time_rpe_rad : float or None
        the nominal run's RPE (worst axis) [rad].
    campaign_rpe_rad : float or None
        the campaign's worst sample RPE (worst axis; None without samples) [rad].
    screen_over_time_rpe : float or None
        the screen's robust RPE over the time domain's [-] (> 1: the screen was pessimistic).
    runs_ok, runs_failed : int
        time-domain runs done and failed (nominal and campaign).
    lost_steps : bool or None
        the nominal run's drive lost steps (or stalled).
    tracking : dict or None
        the nominal run's :func:`tracking`.
    time_rpe_margin, time_ape_margin : float or None
        ``requirement / figure - 1`` in the time domain [-].
    screen_passed, passed : bool
        the screen's verdict and the time domain's (every run ok, no lost step, margins met).
    why : str
        the reason of a failed verdict.
    """

    trial: int
    params: dict
    scenario: str
    screen_rpe_rad: float
    screen_ape_rad: float
    time_rpe_rad: float | None
    time_ape_rad: float | None
    nominal_time_rpe_rad: float | None
    campaign_rpe_rad: float | None
    screen_over_time_rpe: float | None
    runs_ok: int
    runs_failed: int
    lost_steps: bool | None
    tracking: dict | None
    time_rpe_margin: float | None
    time_ape_margin: float | None
    screen_passed: bool
    passed: bool
    why: str = ""


def _worst(rec: Mapping[str, Any], key: str, mirror: bool) -> float:
    if mirror and "fsm" in rec:
        part = rec["fsm"]["rpe_max_rad" if key == "rpe_rad" else "ape_max_rad"]
        return max(float(v) for v in part.values())
    return max(float(v) for v in rec[key].values())


def check_candidate(trial: int, screen: Mapping[str, Any], scenario_file: str, nominal: Mapping[str, Any] | None,
                    campaign_records, cfg: DesignConfig, requirements) -> CandidateCheck:
    """The verdict of one candidate from its nominal record and its campaign's records (module docstring).

    Parameters
    ----------
    trial : int
        the search's trial number.
    screen : Mapping[str, Any]
        its screen record.
    scenario_file : str
        its written scenario.
    nominal : Mapping or None
        the nominal run's record (None: not run).
    campaign_records : sequence of dict
        the campaign's stored samples.
    cfg : DesignConfig
        the design table (the margins).
    requirements : Requirements
        the APE and RPE requirements [rad].

    Returns
    -------
    CandidateCheck
        the candidate's figures and verdict.
    """
    mirror = bool(screen.get("mirror"))
    runs = ([nominal] if nominal is not None else []) + list(campaign_records)
    ok = [r for r in runs if r.get("status", "ok") == "ok"]
    failed = len(runs) - len(ok)
    rpe = max((_worst(r, "rpe_rad", mirror) for r in ok), default=None)
    ape = max((_worst(r, "ape_rad", mirror) for r in ok), default=None)
    nom_ok = nominal is not None and nominal.get("status", "ok") == "ok"
    nom_rpe = _worst(nominal, "rpe_rad", mirror) if nom_ok and nominal is not None else None
    track = dict(nominal["tracking"]) if nom_ok and nominal is not None else None
    lost = None if track is None else bool(track["lost_steps"])
    rpe_m = None if rpe is None or rpe <= 0 else requirements.rpe_rad / rpe - 1.0
    ape_m = None if ape is None or ape <= 0 else requirements.ape_rad / ape - 1.0
    why = []
    if not runs:
        why.append("no time-domain run")
    if failed:
        why.append(f"{failed} run(s) failed")
    if lost:
        why.append("the drive lost steps in the nominal run")
    if rpe is not None and rpe_m is not None and rpe_m < cfg.rpe_margin:
        why.append(f"RPE {rpe * 1e9:.4g} nrad: margin {rpe_m:+.3f} below the asked {cfg.rpe_margin:g}")
    if ape is not None and ape_m is not None and ape_m < cfg.ape_margin:
        why.append(f"APE {ape * 1e6:.4g} urad: margin {ape_m:+.3f} below the asked {cfg.ape_margin:g}")
    if not nom_ok:
        why.append("the nominal run is missing")
    ratio = None if rpe is None or rpe <= 0 else float(screen["rpe_rad"]) / rpe
    camp = [_worst(r, "rpe_rad", mirror) for r in campaign_records if r.get("status", "ok") == "ok"]
    return CandidateCheck(int(trial), dict(screen["params"]), scenario_file, float(screen["rpe_rad"]),
                          float(screen["ape_rad"]), rpe, ape, nom_rpe, max(camp) if camp else None, ratio, len(ok),
                          failed, lost, track, rpe_m, ape_m, bool(screen["feasible"]), not why, "; ".join(why))
