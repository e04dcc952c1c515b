"""The ``campaign`` job: a Monte Carlo / Latin hypercube / grid campaign of the jitter budget on Dask.

:func:`run_campaign_job` takes the validated scenario, the campaign table the user gave (or
None), and :class:`CampaignOptions`; it decides which table runs
(:func:`mbs_jitter.campaign.tables.select_table`), checks the results folder before any work,
runs or resumes the campaign (:func:`mbs_jitter.campaign.study.run_campaign`, on
:mod:`mbs_jitter.parallel`), simulates the worst cases in the time domain when asked, writes the
figures and ``summary.json`` through :mod:`mbs_io`, and returns a frozen :class:`CampaignSummary`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from mbs_jitter.config.limits import CAMPAIGN_METRICS, CAMPAIGN_PLANS, FIDELITIES, MAX_CHECK_SAMPLES, MAX_SAMPLES
from mbs_jitter.jobs._base import JobResult, OptionError, check_choice, check_number

if TYPE_CHECKING:
    from mbs_jitter.campaign.lft_worst import LftWorstCase
    from mbs_jitter.campaign.study import CampaignRun, WorstTimeDomain

__all__ = ["CampaignOptions", "CampaignSummary", "SampleRerun", "run_campaign_job", "rerun_sample_job",
           "MAX_SAMPLES", "MAX_WORKERS"]

MAX_WORKERS = 64
MAX_VERIFY = 100
# protocol://host:port (host a name, an IPv4 address or a bracketed IPv6 one), e.g. tcp://10.0.0.5:8786
#: a Dask scheduler address: [protocol://]host:port (the port is needed: without one Dask waits,
#: then fails), or an in-process address
_ADDRESS = re.compile(r"([a-z]+://)?(\[[0-9A-Fa-f:.]+\]|[^\s:/\[\]]+):\d{1,5}(/\S*)?|inproc://\S+")
_WHY_MAX = ("a campaign stores one file per sample and its statistics read them all; split a larger "
            "study into campaigns of other seeds")


@dataclass(frozen=True)
class CampaignOptions:
    """Options of :func:`run_campaign_job`; each checks its bounds here, naming the option as typed.

    Attributes
    ----------
    samples, plan, seed, metric : int, str, int, str or None
        override the table's (None: the table's); ``metric`` is ``time``
        (the time-domain budget, the default), ``fast`` (the frequency-domain screen, checked in the
        time domain on its worst and borderline samples) or ``both``.
    check_samples : int or None
        ``fast`` metric: samples run again in the time domain, 1 .. 1000 (None: the table's).
    fidelity : str or None
        the samples' drive fidelity (None: the table's, by default
        :data:`mbs_jitter.config.campaign.DEFAULT_SAMPLE_FIDELITY`).
    switched_worst, switched_max : int or None
        worst samples run again on the switched drive, and the most re-runs in all, 0 .. 1000 (None: the table's).
    switched_band : float or None
        borderline band of the switched re-run, relative to the requirement, in [0, 1) (None: the table's).
    workers : int
        workers of the local cluster, 1 .. 64.
    scheduler : str or None
        address of an existing Dask scheduler (e.g. ``tcp://HOST:8786``); None: a local cluster.
    threads : bool
        local workers as threads of this process (default: processes).
    out : Path
        the results folder (resumed when it holds this campaign).
    verify_worst : int
        the K worst samples simulated again in the time domain on the switched drive, 0 .. 100.
    verify_lft : bool
        the LFT analysis' worst case simulated in the time domain (needs ``[uncertainty]``).
    plot : bool
        write ``histograms.png`` and ``rpe_scatter.png`` into ``out``.
    interval_width : float
        the width of the probabilities' interval the ``samples_needed`` figure aims at, (0, 1).
    rerun : int or None
        run this one sample again in this process (:func:`rerun_sample_job`) instead of the campaign.
    overwrite : bool
        an ``out`` folder holding another command's report is replaced (only the files its
        manifest lists); without it such a folder is refused. A folder holding files that no
        command wrote is refused either way.
    """

    samples: int | None = None
    plan: str | None = None
    seed: int | None = None
    metric: str | None = None
    check_samples: int | None = None
    fidelity: str | None = None
    switched_worst: int | None = None
    switched_band: float | None = None
    switched_max: int | None = None
    workers: int = 2
    scheduler: str | None = None
    threads: bool = False
    out: Path = Path("campaign-output")
    verify_worst: int = 0
    verify_lft: bool = False
    plot: bool = True
    interval_width: float = 0.05
    rerun: int | None = None
    overwrite: bool = False

    def __post_init__(self) -> None:
        if self.samples is not None:
            check_number("--samples", self.samples, low=1, integer=True)
            if self.samples > MAX_SAMPLES:
                raise OptionError("--samples", self.samples, f"at most {MAX_SAMPLES}: {_WHY_MAX}")
        if self.plan is not None:
            check_choice("--plan", self.plan, CAMPAIGN_PLANS)
        if self.seed is not None:
            check_number("--seed", self.seed, low=0, integer=True)
        if self.metric is not None:
            check_choice("--metric", self.metric, CAMPAIGN_METRICS)
        if self.check_samples is not None:
            check_number("--check-samples", self.check_samples, low=1, high=MAX_CHECK_SAMPLES, integer=True)
        if self.fidelity is not None:
            check_choice("--fidelity", self.fidelity, FIDELITIES)
        for name, value in (("--switched-worst", self.switched_worst), ("--switched-max", self.switched_max)):
            if value is not None:
                check_number(name, value, low=0, high=MAX_CHECK_SAMPLES, integer=True)
        if self.switched_band is not None:
            check_number("--switched-band", self.switched_band, low=0.0, high=0.999)
        check_number("--workers", self.workers, low=1, high=MAX_WORKERS, integer=True)
        check_number("--verify-worst", self.verify_worst, low=0, high=MAX_VERIFY, integer=True)
        check_number("--interval-width", self.interval_width, low=1e-6, high=0.999)
        if self.rerun is not None:
            check_number("--rerun", self.rerun, low=0, high=MAX_SAMPLES - 1, integer=True)
        if self.scheduler is not None and not _ADDRESS.fullmatch(self.scheduler):
            raise OptionError("--scheduler", self.scheduler, "a scheduler address with its port, such as "
                              "tcp://HOST:8786")
        object.__setattr__(self, "out", Path(self.out))

    def table_overrides(self) -> dict[str, Any]:
        """The ``[campaign]`` keys these options set (None: the table's).

        Returns
        -------
        dict[str, Any]
            key of the table -> the option's value.
        """
        return {"samples": self.samples, "plan": self.plan, "seed": self.seed, "metric": self.metric,
                "check_samples": self.check_samples, "fidelity": self.fidelity,
                "switched_worst": self.switched_worst, "switched_band": self.switched_band,
                "switched_max": self.switched_max}


@dataclass(frozen=True)
class CampaignSummary(JobResult):
    """What a campaign gave: :class:`~mbs_jitter.campaign.study.CampaignRun` (statistics of every
    stored sample and what this run did) and the extras asked for.

    Attributes
    ----------
    run : CampaignRun
        the campaign run.
    campaign_table : str
        which table ran (a campaign file, the scenario's ``[campaign]``, the built-in one).
    worst_time_domain : tuple[WorstTimeDomain, ...] or None
        the worst samples in the time domain (``--verify-worst``), or None.
    lft_worst_time_domain : LftWorstCase or None
        the LFT's worst case in the time domain (``--verify-lft``), or None.
    figures : tuple[str, ...] or None
        the figures written into the results folder, or None (``--no-plot``, nothing ok).
    """

    run: "CampaignRun"
    campaign_table: str
    worst_time_domain: "tuple[WorstTimeDomain, ...] | None" = None
    lft_worst_time_domain: "LftWorstCase | None" = None
    figures: tuple[str, ...] | None = None

    @property
    def statistics(self):
        """The run's :class:`~mbs_jitter.campaign.summary.CampaignStatistics`."""
        return self.run.statistics

    @property
    def interrupted(self) -> bool:
        """Stopped (Ctrl-C) before every sample was stored."""
        return self.run.interrupted

    @property
    def all_failed(self) -> bool:
        """Every sample stored failed (and at least one is stored)."""
        s = self.run.statistics
        return s.n_done > 0 and s.n_ok == 0

    def to_dict(self) -> dict[str, Any]:
        """The ``--json`` object and ``summary.json``: the run's keys, ``campaign_table`` and the extras.

        Returns
        -------
        dict
            the mapping the summary line names.
        """
        out = self.run.to_dict()
        out["campaign_table"] = self.campaign_table
        if self.worst_time_domain is not None:
            out["worst_time_domain"] = [w.to_dict() for w in self.worst_time_domain]
        if self.lft_worst_time_domain is not None:
            out["lft_worst_time_domain"] = self.lft_worst_time_domain.to_dict()
        if self.figures is not None:
            out["figures"] = list(self.figures)
        return out


def _check_table(scenario, table, cfg) -> tuple[float, float]:
    """The time window of the samples, and the parameters checked against the scenario; ScenarioError
    naming the file, the line of the parameter (or of its table) and what the scenario has."""
    from mbs_io import toml_key_line
    from mbs_jitter.campaign.mirror import check_mirror
    from mbs_jitter.config.campaign import CampaignWindowError, ParameterNameError, check_names
    from mbs_jitter.errors import InputError, ScenarioError

    try:  # its one documented error: the settling not below the duration
        window = cfg.time_window(scenario.tables()[2])
    except CampaignWindowError as exc:
        raise ScenarioError(f"{table.source}: {exc}") from None
    try:
        check_names(cfg, scenario)
        check_mirror(cfg, scenario.tables()[2])
    except ParameterNameError as exc:
        path = table.source.removesuffix(" [campaign]")
        line = None
        try:
            text = Path(path).read_text(encoding="utf-8")
        except OSError:
            text = None
        if text is not None:
            line = toml_key_line(text, ("campaign", "parameters", exc.parameter))
        where = f"{path}:{line}" if line else table.source
        raise ScenarioError(f"{where}: key 'campaign.parameters.{exc.parameter}': {exc}") from None
    except InputError as exc:  # the mirror's switch-on (SwitchOnError)
        raise ScenarioError(f"{table.source}: {exc}") from None
    return window


def run_campaign_job(scenario, campaign_table=None, options: CampaignOptions | None = None, *,
                     on_sample: Callable[[int, dict], None] | None = None,
                     on_start: Callable[[int], None] | None = None) -> CampaignSummary:
    """Run or resume a campaign of ``scenario`` into ``options.out``.

    Parameters
    ----------
    scenario : Scenario
        the validated :class:`~mbs_jitter.scenario.Scenario`.
    campaign_table : CampaignTable or None, optional
        a :class:`~mbs_jitter.campaign.tables.CampaignTable` from a campaign file, or
        None (the scenario's ``[campaign]`` table, else the built-in one).
    options : CampaignOptions or None, optional
        :class:`CampaignOptions` (None: the defaults).
    on_sample : Callable[[int, dict], None] or None, optional
        progress: called with (index, record) after each sample is stored.
    on_start : Callable[[int], None] or None, optional
        called with the number of samples of the campaign once the table is known.

    Returns
    -------
    CampaignSummary
        Also written to ``OUT/summary.json`` (after the samples, and again with the extras).

    Raises
    ------
    mbs_io.OutputPathError
        ``--out`` cannot be a results folder (checked before any work); ``FolderInUseError``: it holds
        files that are neither this campaign's store nor a campaign report (the user's, another
        command's report without ``overwrite``), named, and nothing is touched.
    mbs_jitter.errors.InputError
        A table that is not valid with the overrides, the scenario (``ScenarioError``), a folder
        holding another campaign or a broken ``campaign.json`` (``StoreError``), ``--verify-lft``
        without an ``[uncertainty]`` table.
    mbs_jitter.parallel.ParallelError
        The cluster could not be started or reached.
    """
    from mbs_io import check_output, claim_folder, seal_folder
    from mbs_jitter.campaign.store import check_definition, is_store_file
    from mbs_jitter.campaign.study import definition, with_overrides
    from mbs_jitter.campaign.tables import select_table
    from mbs_jitter.errors import ScenarioError

    options = CampaignOptions() if options is None else options
    out = check_output(options.out, kind="dir", option="--out")
    table = select_table(scenario, campaign_table)
    cfg = with_overrides(table.config, **options.table_overrides())
    duration_s, settle_s = _check_table(scenario, table, cfg)
    if cfg.samples > MAX_SAMPLES:
        raise ScenarioError(f"{table.source}: campaign.samples = {cfg.samples}: at most {MAX_SAMPLES} ({_WHY_MAX})")
    if scenario.sources is not None and scenario.sources.names:
        # the samples are the SADM case: a source the scenario declares would be left out of every
        # sample, so the campaign is refused rather than its verdict given without it
        raise ScenarioError(
            f"{scenario.source}: [sources] declares disturbance sources beside the SADM, which campaign samples do "
            "not simulate (they vary the SADM case); remove the [sources] table for the campaign, or run "
            "`mbs-jitter budget` (every source) or `mbs-jitter wheels` on this scenario")
    if options.verify_lft and scenario.uncertainty is None:  # refused before the samples, not after
        raise ScenarioError(f"{scenario.source}: --verify-lft needs an [uncertainty] table (the LFT's parameters)")
    # the folder, before any work: this campaign's store (resumed) and its report, nothing else
    check_definition(out, definition(scenario, cfg))
    claim_folder(out, command="campaign", overwrite=options.overwrite, keep=is_store_file)
    try:
        return _run_into(scenario, table, cfg, options, out, duration_s, settle_s, on_sample, on_start)
    finally:  # whatever stopped the run, the folder holds what it wrote (and the store) alone
        seal_folder(out, command="campaign")


def _run_into(scenario, table, cfg, options, out, duration_s, settle_s, on_sample, on_start) -> CampaignSummary:
    """The campaign into its claimed folder: the samples, ``summary.json``, the extras asked for."""
    from mbs_io import write_json
    from mbs_jitter.campaign.study import campaign_records, run_campaign, verify_worst

    if on_start is not None:
        on_start(cfg.samples)
    run = run_campaign(scenario, cfg, out, scheduler=options.scheduler, workers=options.workers,
                       threads=options.threads, on_sample=on_sample, interval_width=options.interval_width)
    summary = CampaignSummary(run, table.source)
    write_json(summary, out / "summary.json")
    if run.interrupted or run.statistics.n_ok == 0:
        return summary
    worst = lft = figures = None
    if options.verify_worst:
        worst = verify_worst(scenario, cfg, run.statistics, n_worst=options.verify_worst)
    if options.verify_lft:
        from mbs_jitter.campaign.lft_worst import verify_lft_worst_case

        lft = verify_lft_worst_case(scenario, duration_s=duration_s, settle_s=settle_s)
    if options.plot:
        from mbs_jitter.campaign.plots import write_figures

        records = campaign_records(scenario, cfg, out, run.switched_rerun)
        figures = write_figures(records, run.statistics, out, switched=run.switched_rerun)
    summary = CampaignSummary(run, table.source, worst, lft, figures)
    if worst is not None or lft is not None or figures is not None:
        write_json(summary, out / "summary.json")
    return summary


@dataclass(frozen=True)
class SampleRerun(JobResult):
    """One campaign sample run again (``--rerun ID``): its full parameter set and figures.

    Attributes
    ----------
    index : int
        the sample.
    parameters : dict[str, float]
        its values (every campaign parameter, in its unit).
    metric : str
        the campaign's metric the sample ran with.
    ape_rad, rpe_rad : dict
        its figures of merit per axis [rad].
    record : dict
        the sample's whole record (``time`` / ``fast`` / ``fsm`` details) as the store holds it.
    stored : dict or None
        the figures stored for it in ``out`` (None when not stored there).
    same_as_stored : bool or None
        the rerun's figures (with the mirror's) equal the stored ones (None when not stored).
    wall_s : float
        wall time of the rerun [s].
    stored_problem : str or None
        why the sample stored in ``out`` is not compared (it did not verify, ``out``
        holds another campaign or a broken ``campaign.json``: one line naming the file), or None.
    """

    index: int
    parameters: dict
    metric: str
    ape_rad: dict
    rpe_rad: dict
    record: dict
    stored: dict | None
    same_as_stored: bool | None
    wall_s: float
    stored_problem: str | None = None


def rerun_sample_job(scenario, campaign_table=None, options: CampaignOptions | None = None) -> SampleRerun:
    """Run sample ``options.rerun`` of the campaign again, in this process (nothing is written).

    The campaign is the one :func:`run_campaign_job` would run with the same arguments (table,
    overrides); the sample is row ``rerun`` of its plan. When ``options.out`` holds that campaign's
    sample, its stored figures are read and compared (exact equality needs the same BLAS
    threading as the worker that computed it: Dask's worker processes run one BLAS thread).

    Parameters
    ----------
    scenario : Scenario
        the validated :class:`~mbs_jitter.scenario.Scenario`.
    campaign_table : CampaignTable or None, optional
        the campaign's table, as for :func:`run_campaign_job`.
    options : CampaignOptions or None, optional
        :class:`CampaignOptions` with ``rerun``, the sample's index.

    Returns
    -------
    SampleRerun
        the sample's parameters and figures, and the stored ones when found.

    Raises
    ------
    OptionError
        ``--rerun`` beyond the campaign's samples.
    mbs_jitter.errors.ScenarioError
        A table that is not valid with the overrides.

    """
    from mbs_jitter.campaign.store import StoreError, check_definition, plan_identity, read_sample
    from mbs_jitter.campaign.study import definition, with_overrides
    from mbs_jitter.campaign.tables import select_table
    from mbs_jitter.campaign.task import evaluate_sample

    options = CampaignOptions() if options is None else options
    if options.rerun is None:
        raise OptionError("--rerun", None, "a sample index")
    table = select_table(scenario, campaign_table)
    cfg = with_overrides(table.config, **options.table_overrides())
    _check_table(scenario, table, cfg)
    if options.rerun >= cfg.samples:
        raise OptionError("--rerun", options.rerun, f"a sample of this campaign, 0 .. {cfg.samples - 1}")
    rec = evaluate_sample(scenario, cfg, options.rerun)
    stored = stored_problem = None
    out = Path(options.out)
    path = out / "samples" / f"sample_{options.rerun:07d}.json"
    defn = definition(scenario, cfg)
    if path.is_file() and (out / "campaign.json").is_file():
        old = None
        try:
            check_definition(out, defn)   # a broken campaign.json or another campaign's: said, not used
        except StoreError as exc:
            stored_problem = str(exc)
        else:
            old, why = read_sample(path, plan_identity(defn), options.rerun, cfg.samples)
            stored_problem = None if why is None else f"{path}: {why}"
        if old is not None and old.get("status") == "ok":
            stored = {"ape_rad": old["ape_rad"], "rpe_rad": old["rpe_rad"]}
            if "fsm" in old:
                stored["fsm"] = {k: old["fsm"][k] for k in ("ape_max_rad", "rpe_max_rad")}
    same = None if stored is None else (stored["ape_rad"] == rec["ape_rad"] and stored["rpe_rad"] == rec["rpe_rad"]
                                        and stored.get("fsm") == ({k: rec["fsm"][k] for k in ("ape_max_rad",
                                                                                               "rpe_max_rad")}
                                                                  if "fsm" in rec else None))
    return SampleRerun(options.rerun, dict(rec["parameters"]), cfg.metric, dict(rec["ape_rad"]), dict(rec["rpe_rad"]),
                       {k: v for k, v in rec.items() if k != "wall_s"}, stored, same, float(rec["wall_s"]),
                       stored_problem)
