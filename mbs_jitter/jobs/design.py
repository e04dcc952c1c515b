"""The ``design`` job: the co-design of the drive, searched on the screen and verified in the time domain.

:func:`run_design_job` takes the validated scenario, a space file's ``[design]`` table (or None:
the scenario's ``[design]``, else the default space) and :class:`DesignOptions`; it checks the
space (:func:`mbs_jitter.config.design.check_space`: no evaluation is spent on a space the model
cannot evaluate) and the results folder before any work, runs or resumes the co-design
(:func:`mbs_jitter.design.study.run_design`), writes its report (:mod:`mbs_jitter.design.report`)
and returns a frozen :class:`DesignResult`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from mbs_jitter.jobs._base import JobResult, OptionError, check_number

if TYPE_CHECKING:
    from mbs_jitter.config.design import DesignConfig
    from mbs_jitter.design.study import DesignRun

__all__ = ["DesignOptions", "DesignResult", "DesignTable", "read_space_file", "select_design", "run_design_job",
           "MAX_WORKERS"]

MAX_WORKERS = 64
_ADDRESS = re.compile(r"([a-z]+://)?(\[[0-9A-Fa-f:.]+\]|[^\s:/\[\]]+):\d{1,5}(/\S*)?|inproc://\S+")


@dataclass(frozen=True)
class DesignOptions:
    """Options of :func:`run_design_job`; each checks its bounds here, naming the option as typed.

    Attributes
    ----------
    budget_evaluations : int or None
        evaluations of the search (None: the table's ``evaluations``).
    seed : int or None
        the search's seed (None: the table's).
    workers : int
        worker processes of the local cluster, 1 .. 64.
    scheduler : str or None
        an existing Dask scheduler's address (None: a local cluster).
    threads : bool
        local workers as threads of this process.
    out : Path
        the design folder.
    resume : bool
        continue the design run the folder holds (without it, such a folder is refused).
    overwrite : bool
        replace another command's report in ``out``.
    plot : bool
        write ``trade_space.png``.
    stop_after : int or None
        stop the search after this many evaluations computed (tests of resume).
    """

    budget_evaluations: int | None = None
    seed: int | None = None
    workers: int = 2
    scheduler: str | None = None
    threads: bool = False
    out: Path = Path("design-output")
    resume: bool = False
    overwrite: bool = False
    plot: bool = True
    stop_after: int | None = None

    def __post_init__(self) -> None:
        from mbs_jitter.config.design import MAX_EVALUATIONS

        if self.budget_evaluations is not None:
            check_number("--budget-evaluations", self.budget_evaluations, low=1, high=MAX_EVALUATIONS, integer=True)
        if self.seed is not None:
            check_number("--seed", self.seed, low=0, integer=True)
        check_number("--workers", self.workers, low=1, high=MAX_WORKERS, integer=True)
        if self.stop_after is not None:
            check_number("stop_after", self.stop_after, low=0, integer=True)
        if self.scheduler is not None and not _ADDRESS.fullmatch(self.scheduler):
            raise OptionError("--scheduler", self.scheduler, "a scheduler address with its port, such as "
                              "tcp://HOST:8786")
        object.__setattr__(self, "out", Path(self.out))


@dataclass(frozen=True)
class DesignTable:
    """A validated ``[design]`` table and where it comes from.

    Attributes
    ----------
    config : DesignConfig
        the table.
    source : str
        a space file, the scenario's ``[design]`` table, or the default space.
    """

    config: "DesignConfig"
    source: str


def read_space_file(path: str | Path) -> DesignTable:
    """The ``[design]`` table of a space file (``--space FILE``).

    Parameters
    ----------
    path : str or Path
        the file.

    Returns
    -------
    DesignTable
        the validated table, its source the file.

    Raises
    ------
    mbs_jitter.errors.ScenarioError
        A file that cannot be read, is not TOML, has no ``[design]`` table or holds a bad value
        (naming the file, the key and its line).
    """
    import tomllib

    from pydantic import ValidationError

    from mbs_jitter.config._table import validation_messages
    from mbs_jitter.config.design import DesignConfig
    from mbs_jitter.errors import ScenarioError

    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{p}: cannot read the space file: {exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{p}: not a TOML file: {exc}") from None
    if not isinstance(data.get("design"), dict):
        raise ScenarioError(f"{p}: no [design] table (the space file holds [design] and [design.variables])")
    try:
        cfg = DesignConfig.model_validate(data["design"])
    except ValidationError as exc:
        raise ScenarioError("; ".join(validation_messages(exc, where=str(p), text=text, prefix=("design",)))) from None
    return DesignTable(cfg, str(p))


def select_design(scenario, given: DesignTable | None = None) -> DesignTable:
    """The table a co-design of ``scenario`` runs: ``given``, else the scenario's ``[design]``, else the defaults.

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    given : DesignTable or None, optional
        a space file's table.

    Returns
    -------
    DesignTable
        the table and its source.
    """
    from mbs_jitter.config.design import DesignConfig

    if given is not None:
        return given
    if scenario.design is not None:
        return DesignTable(scenario.design, f"{scenario.source} [design]")
    return DesignTable(DesignConfig(), "the default space (the scenario has no [design] table)")


@dataclass(frozen=True)
class DesignResult(JobResult):
    """What a co-design gave: the run (front, candidates, recommendation, ladder, sensitivity) and its files.

    Attributes
    ----------
    run : DesignRun
        the co-design (:class:`~mbs_jitter.design.study.DesignRun`).
    design_table : str
        which table ran.
    rpe_margin : float
        the asked RPE margin [-].
    records : tuple of dict
        every evaluation of the search (not in :meth:`to_dict`: they are in ``OUT/search``).
    files : tuple of str
        the report's files in the folder.
    """

    run: "DesignRun"
    design_table: str
    rpe_margin: float
    records: tuple = field(default=(), repr=False)
    files: tuple = ()

    @property
    def interrupted(self) -> bool:
        """Stopped before every stage was done."""
        return self.run.interrupted

    def to_dict(self) -> dict[str, Any]:
        """The ``--json`` object and ``design.json``: the run's keys, ``design_table`` and ``files``.

        Returns
        -------
        dict
            the mapping.
        """
        out = self.run.to_dict()
        out["design_table"] = self.design_table
        out["files"] = list(self.files)
        return out


def _scenario_text(scenario) -> str:
    from mbs_jitter.errors import InputError

    path = Path(scenario.source)
    if not path.is_file():
        raise InputError(f"scenario {scenario.source}: the co-design writes each candidate's scenario from the "
                         "scenario's file; give a scenario file")
    return path.read_text(encoding="utf-8")


def run_design_job(scenario, space: DesignTable | None = None, options: DesignOptions | None = None, *,
                   on_evaluation: Callable[[int, dict], None] | None = None,
                   on_stage: Callable[[str], None] | None = None) -> DesignResult:
    """Run or resume the co-design of ``scenario`` into ``options.out``.

    Parameters
    ----------
    scenario : Scenario
        the validated scenario (read from a file: the candidates' files are written from it).
    space : DesignTable or None, optional
        a space file's table (:func:`read_space_file`), or None.
    options : DesignOptions or None, optional
        the options (None: the defaults).
    on_evaluation : Callable[[int, dict], None] or None, optional
        progress: called after each evaluation of the search is stored.
    on_stage : Callable[[str], None] or None, optional
        called with each stage's name as it starts.

    Returns
    -------
    DesignResult
        also written to ``OUT/design.json``.

    Raises
    ------
    mbs_jitter.errors.InputError
        A space the model cannot evaluate (``DesignSpaceError``: an unknown variable, an empty set or
        range, a bound the drive model refuses), a table not valid with the options, a scenario with
        ``[sources]``, a folder holding a design run without ``--resume`` or another run
        (``StoreError``).
    mbs_io.OutputPathError
        ``--out`` cannot be a results folder.
    mbs_jitter.parallel.ParallelError
        The cluster could not be started or reached.
    """
    from pydantic import ValidationError

    from mbs_io import check_output, claim_folder, seal_folder
    from mbs_jitter.campaign.store import check_definition
    from mbs_jitter.config._table import validation_messages
    from mbs_jitter.config.design import DesignConfig, check_space
    from mbs_jitter.design.report import write_report
    from mbs_jitter.design.screen import uncertainty_samples
    from mbs_jitter.design.search import search_definition
    from mbs_jitter.design.study import is_design_store_file, run_design
    from mbs_jitter.design.verify import verification_window
    from mbs_jitter.errors import InputError, ScenarioError

    options = DesignOptions() if options is None else options
    out = check_output(options.out, kind="dir", option="--out")
    table = select_design(scenario, space)
    cfg = table.config
    changes = {k: v for k, v in (("evaluations", options.budget_evaluations), ("seed", options.seed)) if v is not None}
    if changes:
        try:
            cfg = DesignConfig.model_validate({**cfg.model_dump(), **changes})
        except ValidationError as exc:
            raise InputError("; ".join(validation_messages(exc, where="command line", prefix=("design",)))) from None
    check_space(cfg, scenario.tables()[0])
    duration_s, settle_s = verification_window(scenario, cfg)
    if not settle_s < duration_s:
        raise ScenarioError(f"{table.source}: the verification's settling {settle_s:g} s must be below its duration "
                            f"{duration_s:g} s (design.verify_settle_s, design.verify_duration_s)")
    if scenario.sources is not None and scenario.sources.names:
        raise ScenarioError(f"{scenario.source}: [sources] declares disturbance sources beside the SADM, which the "
                            "co-design's screen and its campaigns do not hold; remove the [sources] table")
    text = _scenario_text(scenario)
    samples = uncertainty_samples(scenario, cfg.uncertainty_samples, cfg.seed)
    present = check_definition(out / "search", search_definition(scenario, cfg, samples))
    if present and not options.resume:
        raise InputError(f"{out}: the folder holds a design run; continue it with --resume (the stored evaluations "
                         "are not computed again) or use another --out")
    claim_folder(out, command="design", overwrite=options.overwrite, keep=is_design_store_file)
    try:
        run = run_design(scenario, cfg, text, out, workers=options.workers, scheduler=options.scheduler,
                         threads=options.threads, stop_after=options.stop_after, on_evaluation=on_evaluation,
                         on_stage=on_stage)
        from mbs_jitter.campaign.store import CampaignStore

        records = tuple(CampaignStore(out / "search", search_definition(scenario, cfg, samples),
                                      n_samples=cfg.evaluations).records())
        result = DesignResult(run, table.source, cfg.rpe_margin, records)
        files = write_report(result, out, plot=options.plot)
        return DesignResult(run, table.source, cfg.rpe_margin, records, files)
    finally:
        seal_folder(out, command="design")
