"""A whole campaign: the table with its overrides, the store, the parallel engine, the statistics,
the worst and borderline samples again on the switched drive, the worst samples again in the time domain.

Every function takes the validated :class:`~mbs_jitter.scenario.Scenario` (never a path): it is
bound into the sample task and pickled to the workers once.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, Mapping

from mbs_jitter.campaign.engine import run_tasks
from mbs_jitter.campaign.plan import parameter_names
from mbs_jitter.campaign.rerun import (RERUN_FOLDER, SwitchedRerun, merge_records, rerun_choice, switched_config,
                                       switched_rerun)
from mbs_jitter.campaign.store import CampaignStore
from mbs_jitter.campaign.screen import ScreenCheck, check_indices, screen_check
from mbs_jitter.campaign.summary import CampaignStatistics, ResultPart, summarise
from mbs_jitter.campaign.task import GAUSSIAN_FACTOR, SampleTask
from mbs_jitter.config.campaign import RERUN_FIELDS, SWITCHED_FIDELITY, CampaignConfig
from mbs_jitter.results import PerAxis, Requirements

__all__ = ["with_overrides", "run_campaign", "definition", "content_digest", "verify_worst", "CampaignRun",
           "WorstTimeDomain", "requirements_of", "CHECK_FOLDER", "RERUN_FOLDER", "campaign_records"]

#: sub-folder of a fast campaign's store holding its time-domain check (a store of its own)
CHECK_FOLDER = "time_check"


def with_overrides(table: CampaignConfig, **overrides: Any) -> CampaignConfig:
    """``table`` with ``overrides`` (None values ignored), validated again.

    Parameters
    ----------
    table : CampaignConfig
        the campaign table.
    **overrides : Any
        the keys of the table to change (the command line's options).

    Returns
    -------
    CampaignConfig
        ``table`` itself when nothing is changed, else the validated new table.

    Raises
    ------
    mbs_jitter.errors.InputError
        The table with the overrides (the command line's options) is not valid: one line per
        problem, ``command line: key 'campaign.<name>': ...``.
    """
    from pydantic import ValidationError

    from mbs_jitter.config._table import validation_messages
    from mbs_jitter.errors import InputError

    changes = {k: v for k, v in overrides.items() if v is not None}
    if not changes:
        return table
    try:
        return table.with_updates(**changes)
    except ValidationError as exc:
        raise InputError("; ".join(validation_messages(exc, where="command line", prefix=("campaign",)))) from None


def content_digest(scenario, cfg: CampaignConfig) -> str:
    """SHA-256 of the validated scenario's content (its own ``[campaign]`` table aside) and of the
    campaign table: what a campaign's samples are a function of.

    Two files with the same content give the same digest; any edit of a value that reaches the
    samples gives another (the RPE convention the samples use included, also when it is the
    project's default). The files a scenario only names (Nastran inputs, the finite-element
    cache) enter by their names and parameters, not by their bytes.

    The samples' drive ``fidelity`` is part of it (a store of switched samples is not resumed as
    fast ones, nor the other way), except on the switched model, where it is left out so that the
    digest is the one the table had before it had the key (such a store resumes). The keys that
    choose the switched re-run only (:data:`~mbs_jitter.config.campaign.RERUN_FIELDS`) do not reach
    the samples and are left out.

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    cfg : CampaignConfig
        the campaign table.

    Returns
    -------
    str
        ``sha256:`` and the hexadecimal digest.
    """
    import hashlib

    from mbs_io import dumps

    from mbs_jitter.campaign.task import sample_convention

    exclude = set(RERUN_FIELDS) | ({"fidelity"} if cfg.fidelity == SWITCHED_FIDELITY else set())
    data = {"scenario": scenario.model_dump(mode="json", exclude={"campaign"}),
            "campaign": cfg.model_dump(mode="json", exclude=exclude), "convention": sample_convention(scenario)}
    return "sha256:" + hashlib.sha256(dumps(data).encode("utf-8")).hexdigest()


def definition(scenario, cfg: CampaignConfig) -> dict:
    """What identifies a campaign in its store (a folder refuses another campaign's samples).

    ``digest`` (:func:`content_digest`) identifies it; ``scenario`` (its file, resolved, or
    ``<reference>`` for the built-in case) and ``campaign`` (the table) say what it is.

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    cfg : CampaignConfig
        the campaign table.

    Returns
    -------
    dict
        ``scenario``, ``digest`` and ``campaign``, as JSON data.
    """
    from mbs_jitter.scenario import reference_scenario_path

    source = scenario.source
    if source == str(reference_scenario_path()):
        name = "<reference>"
    elif source.startswith("<"):
        name = source
    else:
        name = str(Path(source).resolve())
    return {"scenario": name, "digest": content_digest(scenario, cfg), "campaign": cfg.model_dump(mode="json")}


def requirements_of(scenario) -> Requirements:
    """The scenario's ``[budget]`` APE and RPE requirements (rad).

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.

    Returns
    -------
    Requirements
        the APE and RPE requirements [rad].
    """
    _, _, budget = scenario.tables()
    return Requirements(float(budget.ape_requirement_rad), float(budget.rpe_requirement_rad))


@dataclass(frozen=True)
class CampaignRun(ResultPart):
    """A campaign run (or resumed) into its store: the statistics of every stored sample and what this run did.

    Attributes
    ----------
    statistics : CampaignStatistics
        :class:`~mbs_jitter.campaign.summary.CampaignStatistics` of the stored samples.
    plan, metric : str
        the table's.
    seed : int
        the table's.
    parameters : tuple[str, ...]
        the table's.
    computed_now, skipped_stored : int
        samples computed by this run, and found already stored.
    interrupted : bool
        stopped before every sample was stored (Ctrl-C).
    workers : int
        the cluster's workers.
    cluster : str
        ``local`` or the scheduler's address.
    wall_s : float
        wall time [s].
    out : str
        the store's folder.
    assumptions : Mapping[str, str]
        what the figures of merit rest on.
    time_check : ScreenCheck or None
        ``fast`` metric: its measured error on the worst and borderline samples run
        again in the time domain (:class:`~mbs_jitter.campaign.screen.ScreenCheck`; stored in
        ``OUT/time_check``). Without it (interrupted, every check failed) the probabilities are
        withheld (None).
    store_problems : tuple[str, ...]
        one line per store file not used (a sample that did not verify, of another plan,
        beyond the campaign's count, a copy of another: naming the file and why; its sample is run again).
    switched_rerun : SwitchedRerun or None
        the worst and borderline samples run again on the switched drive (stored in ``OUT/switched``),
        each with its fast and switched figures and their difference; the statistics use the
        switched figure of each (:class:`~mbs_jitter.campaign.rerun.SwitchedRerun`). None when the
        samples run the switched drive, with the ``fast`` metric, or when the samples were interrupted.
    """

    statistics: CampaignStatistics
    plan: str
    seed: int
    metric: str
    parameters: tuple[str, ...]
    computed_now: int
    skipped_stored: int
    interrupted: bool
    workers: int
    wall_s: float
    out: str
    cluster: str
    assumptions: Mapping[str, str]
    time_check: ScreenCheck | None = None
    store_problems: tuple[str, ...] = ()
    switched_rerun: SwitchedRerun | None = None

    def to_dict(self) -> dict[str, Any]:
        """The statistics' keys and this run's (``computed_now``, ``interrupted``, ...), as JSON data.

        Returns
        -------
        dict[str, Any]
            the keys of :meth:`CampaignStatistics.to_dict` and this run's fields.
        """
        out = self.statistics.to_dict()
        out.update({k: v for k, v in super().to_dict().items() if k != "statistics"})
        return out


def _assumptions(cfg: CampaignConfig, budget, duration_s: float, settle_s: float,
                 convention: str) -> dict[str, str]:
    time_fom = (f"maxima of the time-domain budget over {duration_s:g} s after {settle_s:g} s "
                f"({convention} RPE windows)")
    out = {
        "figure_of_merit": (f"{GAUSSIAN_FACTOR:g} x RMS of the frequency-domain budget (Gaussian 99.73 %, "
                            f"linearised friction): a screen, checked in the time domain on its worst and "
                            f"borderline samples (time_check)" if cfg.metric == "fast" else time_fom),
        "requirement_met": "every axis at or below the requirement",
        "sensitivity": "Spearman rank correlation with the worst-axis RPE",
    }
    if cfg.metric == "fast":
        out["time_check"] = time_fom + f", {SWITCHED_FIDELITY} drive"
    out["drive_fidelity"] = f"the samples' SADM on the {cfg.fidelity} drive ([campaign] fidelity)"
    if cfg.switched_rerun:
        out["switched_rerun"] = (
            f"the {cfg.switched_worst} worst samples and those whose worst-axis APE or RPE lies within "
            f"{cfg.switched_band:g} (relative) of its requirement, at most {cfg.switched_max}, run again on the "
            f"{SWITCHED_FIDELITY} drive; the statistics (distributions, probabilities, worst samples, "
            f"sensitivity) use the {SWITCHED_FIDELITY} figure where one exists")
    from mbs_jitter.campaign.mirror import mirror_assumptions

    out.update(mirror_assumptions(cfg, budget))
    return out


def _task(scenario, cfg: CampaignConfig):
    return SampleTask(scenario, cfg)


def run_campaign(scenario, cfg: CampaignConfig, out_dir: str | Path, *, scheduler: str | None = None,
                 workers: int = 2, threads: bool = False, retries: int = 2,
                 on_sample: Callable[[int, dict], None] | None = None,
                 task: Callable[[int], dict] | None = None,
                 check_task: Callable[[int], dict] | None = None, interval_width: float = 0.05,
                 rerun_task: Callable[[int], dict] | None = None,
                 on_rerun: Callable[[int, dict], None] | None = None) -> CampaignRun:
    """Run (or resume) the campaign into ``out_dir``; the statistics cover every stored sample.

    With the ``fast`` metric, the worst and borderline samples
    (:func:`~mbs_jitter.campaign.screen.check_indices`, ``cfg.check_samples`` of them) then run
    again in the time domain into ``OUT/time_check`` (resumable too), and the result states the
    screen's measured error (``time_check``, on the switched drive); the probabilities are withheld
    without it.

    With the ``time`` or ``both`` metric on a drive other than the switched one, the worst and
    borderline samples (:func:`~mbs_jitter.campaign.rerun.rerun_choice`: ``cfg.switched_worst``,
    ``cfg.switched_band``, at most ``cfg.switched_max``) then run again on the switched drive into
    ``OUT/switched`` (resumable: a stored re-run is not run again), the result lists per sample the
    two drives' figures and the verdicts that change (``switched_rerun``), and the statistics use the
    switched figure where one exists.

    Parameters
    ----------
    scenario : Scenario
        the validated scenario (bound into the sample task).
    cfg : CampaignConfig
        the campaign table.
    out_dir : str or Path
        the store's folder (a folder of another campaign is refused: ``StoreError``).
    scheduler : str or None, optional
        see :func:`mbs_jitter.campaign.engine.run_tasks`.
    workers : int, optional
        see :func:`mbs_jitter.campaign.engine.run_tasks`.
    threads : bool, optional
        see :func:`mbs_jitter.campaign.engine.run_tasks`.
    retries : int, optional
        see :func:`mbs_jitter.campaign.engine.run_tasks`.
    on_sample : Callable[[int, dict], None] or None, optional
        called in this process with (index, record) after each sample is stored.
    task : Callable[[int], dict] or None, optional
        replaces the budget task (:class:`~mbs_jitter.campaign.task.SampleTask`), e.g. by a
        cheaper function of the sample index.
    check_task : Callable[[int], dict] or None, optional
        replaces the time-domain task of the fast metric's check.
    interval_width : float, optional
        width of the probabilities' interval that ``samples_needed`` aims at.
    rerun_task : Callable[[int], dict] or None, optional
        replaces the switched re-run's task.
    on_rerun : Callable[[int, dict], None] or None, optional
        called in this process with (index, record) after each re-run is stored; it may raise
        ``KeyboardInterrupt`` to stop.

    Returns
    -------
    CampaignRun
        the statistics of every stored sample and what this run did.
    """
    from mbs_jitter.campaign.nodes import node_check
    from mbs_jitter.campaign.task import sample_convention

    t0 = time.perf_counter()
    _, _, budget = scenario.tables()
    duration_s, settle_s = cfg.time_window(budget)
    preflight = node_check(scenario) if scheduler is not None else None
    store = CampaignStore(out_dir, definition(scenario, cfg), n_samples=cfg.samples)
    problems = list(store.problems)
    res = run_tasks(task or _task(scenario, cfg), cfg.samples, store, scheduler=scheduler, workers=workers,
                    threads=threads, retries=retries, on_done=on_sample, preflight=preflight)
    req = requirements_of(scenario)
    records = store.records()
    stats = summarise(records, parameter_names(cfg), req, n_samples=cfg.samples, interval_width=interval_width)
    interrupted = res.interrupted
    check = None
    n_workers = res.workers
    if cfg.metric == "fast" and not interrupted and stats.n_ok:
        tcfg = cfg.with_updates(metric="time", fidelity=SWITCHED_FIDELITY)
        indices = check_indices(records, req, cfg.check_samples)
        cstore = CampaignStore(Path(out_dir) / CHECK_FOLDER, definition(scenario, tcfg), n_samples=cfg.samples)
        problems += cstore.problems
        cres = run_tasks(check_task or _task(scenario, tcfg), cfg.samples, cstore, scheduler=scheduler,
                         workers=workers, threads=threads, retries=retries, indices=indices, preflight=preflight)
        interrupted = cres.interrupted
        n_workers = max(n_workers, cres.workers)
        if not interrupted:
            check = screen_check(records, [r for r in cstore.records() if int(r["index"]) in set(indices)], indices,
                                 req, duration_s=duration_s, settle_s=settle_s)
    if cfg.metric == "fast" and (check is None or check.n_checked == 0):
        stats = replace(stats, prob_ape_ok=None, prob_rpe_ok=None)  # never from the screen alone
    rerun = None
    if cfg.switched_rerun and not interrupted and stats.n_ok:
        choice = rerun_choice(records, req, worst=cfg.switched_worst, band=cfg.switched_band, cap=cfg.switched_max)
        rstore = _rerun_store(scenario, cfg, out_dir)
        problems += rstore.problems
        rres = run_tasks(rerun_task or _task(scenario, switched_config(cfg)), cfg.samples, rstore,
                         scheduler=scheduler, workers=workers, threads=threads, retries=retries,
                         indices=choice.indices, on_done=on_rerun, preflight=preflight)
        interrupted = rres.interrupted
        n_workers = max(n_workers, rres.workers)
        chosen = set(choice.indices)
        switched = [r for r in rstore.records() if int(r["index"]) in chosen]
        rerun = switched_rerun(cfg, records, switched, choice, req, duration_s=duration_s, settle_s=settle_s,
                               complete=not interrupted)
        stats = summarise(merge_records(records, switched), parameter_names(cfg), req, n_samples=cfg.samples,
                          interval_width=interval_width)
    return CampaignRun(stats, cfg.plan, cfg.seed, cfg.metric, parameter_names(cfg), len(res.computed), res.skipped,
                       interrupted, n_workers, time.perf_counter() - t0, str(out_dir), scheduler or "local",
                       _assumptions(cfg, budget, duration_s, settle_s, sample_convention(scenario)), check,
                       tuple(problems), rerun)


def _rerun_store(scenario, cfg: CampaignConfig, out_dir: str | Path) -> CampaignStore:
    return CampaignStore(Path(out_dir) / RERUN_FOLDER, definition(scenario, switched_config(cfg)),
                         n_samples=cfg.samples)


def campaign_records(scenario, cfg: CampaignConfig, out_dir: str | Path,
                     rerun: SwitchedRerun | None = None) -> list[dict]:
    """The stored records of a campaign as its statistics use them: with ``rerun``, each re-run
    sample's switched figures in place of its fast ones (:func:`~mbs_jitter.campaign.rerun.merge_records`).

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    cfg : CampaignConfig
        the campaign table.
    out_dir : str or Path
        the store's folder.
    rerun : SwitchedRerun or None, optional
        the campaign's switched re-run (:attr:`CampaignRun.switched_rerun`).

    Returns
    -------
    list of dict
        the records, by index.
    """
    records = CampaignStore(out_dir, definition(scenario, cfg), n_samples=cfg.samples).records()
    if rerun is None:
        return records
    chosen = set(rerun.choice.indices)
    switched = [r for r in _rerun_store(scenario, cfg, out_dir).records() if int(r["index"]) in chosen]
    return merge_records(records, switched)


@dataclass(frozen=True)
class WorstTimeDomain(ResultPart):
    """One of the campaign's worst samples simulated again in the time domain.

    ``rpe_rad`` / ``ape_rad``: the campaign's figures of merit (its metric); ``time_rpe_max_rad`` /
    ``time_ape_max_rad``: the time-domain maxima over ``duration_s`` after ``settle_s`` [s];
    ``time_rpe_ok``: every axis meets the RPE requirement; ``wall_s``: the simulation's wall time [s].

    Attributes
    ----------
    index : int
        the sample.
    parameters : Mapping[str, float]
        its parameter values.
    rpe_rad, ape_rad : PerAxis
        the campaign's figures of merit [rad].
    time_rpe_max_rad, time_ape_max_rad : PerAxis
        the time-domain maxima [rad].
    time_rpe_ok : bool
        every axis meets the RPE requirement.
    duration_s, settle_s : float
        the time-domain run's duration and settling time [s].
    wall_s : float
        the simulation's wall time [s].
    """

    index: int
    parameters: Mapping[str, float]
    rpe_rad: PerAxis
    ape_rad: PerAxis
    time_rpe_max_rad: PerAxis
    time_ape_max_rad: PerAxis
    time_rpe_ok: bool
    duration_s: float
    settle_s: float
    wall_s: float


def verify_worst(scenario, cfg: CampaignConfig, statistics: CampaignStatistics, *, n_worst: int = 1,
                 duration_s: float | None = None, settle_s: float | None = None) -> tuple[WorstTimeDomain, ...]:
    """Time-domain budget of the campaign's ``n_worst`` worst samples (by worst-axis RPE), on the switched drive.

    ``duration_s`` / ``settle_s`` default to the table's ``time_duration_s`` / ``time_settle_s``
    (unset: the scenario's ``[budget]`` ones).

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    cfg : CampaignConfig
        the campaign table.
    statistics : CampaignStatistics
        the campaign's statistics (its ``worst`` samples, its requirements).
    n_worst : int, optional
        number of worst samples simulated.
    duration_s, settle_s : float or None, optional
        the time-domain budget's duration and settling time [s].

    Returns
    -------
    tuple[WorstTimeDomain, ...]
        one per simulated sample, worst first.
    """
    from mbs_jitter.campaign.task import evaluate_sample

    _, _, budget = scenario.tables()
    d0, s0 = cfg.time_window(budget)
    tcfg = cfg.with_updates(metric="time", fidelity=SWITCHED_FIDELITY,
                            time_duration_s=float(d0 if duration_s is None else duration_s),
                            time_settle_s=float(s0 if settle_s is None else settle_s))
    req = statistics.requirements.rpe_rad
    out = []
    for w in statistics.worst[:n_worst]:
        r = evaluate_sample(scenario, tcfg, w.index)
        rpe = PerAxis.of(r["rpe_rad"])
        out.append(WorstTimeDomain(w.index, w.parameters, w.rpe_rad, w.ape_rad, rpe, PerAxis.of(r["ape_rad"]),
                                   rpe.max() <= req, tcfg.time_duration_s, tcfg.time_settle_s, r["wall_s"]))
    return tuple(out)
