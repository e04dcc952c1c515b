"""The ``budget`` job: the micro-step sweep in closed loop, the mirror case, the frequency check, the report.

:func:`run_budget` takes the validated :class:`~mbs_jitter.scenario.Scenario` and a
:class:`BudgetOptions`, resolves the case once (the ``[budget]`` table with the options applied,
:meth:`BudgetOptions.table`, and the selected sources), runs the sweep's cases with those tables
on the project's parallel engine (:func:`mbs_jitter.budget.study.run_sweep`: the tables travel
whole with the task, each case written to its results file as soon as it finishes), applies the
mirror to its case's line of sight when asked, and returns a frozen :class:`BudgetResult`
labelled with the same tables; with an output folder (claimed once, before the first case, by
:func:`mbs_io.claim_folder`) it also builds the closed loop once in this process for the report's
torque response and the frequency check (:mod:`mbs_jitter.budget.frequency_check`) and writes
the report (:func:`mbs_jitter.budget.report.write_report`). Ctrl-C keeps the finished cases and
writes the report of those (``interrupted`` set).

An option that overrides a ``[budget]`` key is a field of :class:`BudgetOptions` named as the
key, its entry in :data:`TABLE_OPTIONS` and the command's option: the table validates it (its
bounds are written once, in :class:`mbs_jitter.config.budget.BudgetConfig`) and the workers run
with the table as applied.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Annotated, Any, Literal, cast, get_args, get_origin

from mbs_io import to_jsonable
from mbs_jitter.jobs._base import JobResult, OptionError, check_number
from mbs_jitter.results import Requirements

if TYPE_CHECKING:   # the seams' types, without importing the library when the command starts
    from pydantic import BaseModel

    from mbs_jitter.budget.closed_loop import CaseSummary
    from mbs_jitter.budget.frequency_check import FrequencyCheck
    from mbs_jitter.budget.study import CaseFailure
    from mbs_jitter.config.budget import BudgetConfig
    from mbs_jitter.fsm.correction import FsmCorrection
    from mbs_jitter.scenario import Scenario

__all__ = ["BudgetOptions", "MirrorCase", "BudgetResult", "run_budget",
           "main_reduction", "TABLE_OPTIONS"]

#: the ``[budget]`` keys that options override, each with its option (the field of
#: :class:`BudgetOptions` of the same name holds the value)
TABLE_OPTIONS = MappingProxyType({"mu": "--mu", "n_red": "--n-red", "duration_s": "--duration-s",
                                  "settle_s": "--settle-s", "convention": "--convention"})


@dataclass(frozen=True)
class BudgetOptions:
    """Options of :func:`run_budget` (None: the scenario's ``[budget]`` table).

    The options that override a ``[budget]`` key (:data:`TABLE_OPTIONS`) are checked by
    :meth:`table`, by the table itself: its bounds, the option named in the message.

    Attributes
    ----------
    mu : micro-step ratios of the sweep (``--mu``, ``[budget] mu``).
    n_red : gearbox reductions of the sweep (``--n-red``, ``[budget] n_red``).
    duration_s : simulated time per case, s (``--duration-s``, ``[budget] duration_s``).
    settle_s : settling time discarded, s (``--settle-s``, ``[budget] settle_s``); with the RPE
        window it must stay below the duration.
    convention : window convention of the MPE/RPE, the one that decides ``rpe_ok`` (``--convention``,
        ``[budget] convention``: ``all``, ``centred``, ``trailing`` or ``disjoint``).
    with_fsm : also run the mirror case of the table (``--fsm``).
    workers : worker processes (``--workers``), >= 1.
    out_dir : report folder (``--out``), or None.
    notes : lines added to the summary's notes.
    overwrite : replace an ``out_dir`` that holds other files whole (``--overwrite``).
    sources : the disturbance sources (``--sources``): ``sadm``, ``wheels`` or names of the scenario's
        ``[sources]``; None: every source of the scenario with the SADM.
    """

    mu: tuple[int, ...] | None = None
    n_red: tuple[float, ...] | None = None
    duration_s: float | None = None
    settle_s: float | None = None
    convention: str | None = None
    with_fsm: bool = False
    workers: int = 2
    out_dir: Path | None = None
    notes: tuple[str, ...] = ()
    overwrite: bool = False
    sources: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        for name in ("mu", "n_red"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, tuple(getattr(self, name)))
        check_number("--workers", self.workers, low=1, integer=True)
        object.__setattr__(self, "notes", tuple(str(n) for n in self.notes))
        if self.out_dir is not None:
            object.__setattr__(self, "out_dir", Path(self.out_dir))

    def table(self, budget: BudgetConfig) -> BudgetConfig:
        """The ``[budget]`` table ``budget`` with these options applied, validated by the table.

        Parameters
        ----------
        budget : the scenario's ``[budget]`` table (:class:`mbs_jitter.config.budget.BudgetConfig`).

        Returns
        -------
        BudgetConfig
            The table every case of the sweep runs with, and the result is labelled with.

        Raises
        ------
        OptionError
            An option out of its key's bounds (the option, the value and the bounds of the table's
            field); ``--settle-s`` (or ``--duration-s`` when the settling is the table's) when the
            settling time plus the RPE window does not stay below the duration.
        """
        from pydantic import ValidationError

        from mbs_jitter.config._table import Boolean, validation_messages

        changes = {key: getattr(self, key) for key in TABLE_OPTIONS if getattr(self, key) is not None}
        try:
            return cast("BudgetConfig", budget.with_updates(**changes))   # with_updates keeps the class
        except ValidationError as exc:
            errors = exc.errors()
            messages = validation_messages(exc, where="command line", prefix=("budget",))
        first: dict[str, Any] = {}
        for err in errors:  # a key's own bounds (the table's consistency is checked only when every key holds)
            if err["loc"] and err["loc"][0] in changes:
                first.setdefault(err["loc"][0], err)
        for key, option in TABLE_OPTIONS.items():
            if key in first:
                value = first[key]["input"] if len(first[key]["loc"]) > 1 else changes[key]
                if isinstance(value, Boolean):
                    value = value.value
                raise OptionError(option, list(value) if isinstance(value, tuple) else value,
                                  _allowed(type(budget), key, first[key]["type"])) from None
        duration = float(changes.get("duration_s", budget.duration_s))
        settle = float(changes.get("settle_s", budget.settle_s))
        if self.settle_s is not None and self.duration_s is not None and settle >= duration:
            raise OptionError("--settle-s", self.settle_s,
                              f"below --duration-s = {self.duration_s:g} s (less one RPE window)")
        if settle + budget.window_s >= duration:
            if self.settle_s is not None:
                raise OptionError("--settle-s", self.settle_s,
                                  f"below the duration less the RPE window, {duration - budget.window_s:g} s "
                                  f"(settle_s + window_s must be below duration_s = {duration:g} s)")
            raise OptionError("--duration-s", duration,
                              f"above settle_s + window_s = {settle + budget.window_s:g} s of the [budget] table "
                              "(or give a shorter --settle-s)")
        # any other refusal of the table: its own lines, each naming the key and the value
        from mbs_jitter.errors import InputError

        raise InputError("; ".join(messages))


def _allowed(table: type[BaseModel], key: str, kind: str) -> str:
    """What the table's field ``key`` takes, in words, from its own type and bounds (e.g. ``"a whole
    number in [1, 256]"``); ``kind`` is pydantic's error type (an empty list: ``too_short``)."""
    info = table.model_fields[key]
    of, bounds = info.annotation, list(info.metadata)
    if get_origin(of) is tuple:  # a list option: the bounds of each item
        if kind == "too_short":
            return "a non-empty comma-separated list"
        if kind == "too_long":
            from mbs_jitter.config.limits import MAX_LIST_ENTRIES

            return f"a comma-separated list of at most {MAX_LIST_ENTRIES} entries"
        if kind == "value_error":  # the table's own check of the list: each entry once
            return "a comma-separated list that gives each entry once"
        of, bounds = get_args(of)[0], []
        if get_origin(of) is Annotated:
            of, *extra = get_args(of)
            bounds = [b for e in extra for b in getattr(e, "metadata", [e])]
    if get_origin(of) is Literal:
        return "one of " + ", ".join(repr(c) for c in get_args(of))
    low = high = None
    low_open = high_open = False
    for b in bounds:  # pydantic's Ge, Gt, Le, Lt (annotated_types)
        if hasattr(b, "ge") or hasattr(b, "gt"):
            low, low_open = (b.ge, False) if hasattr(b, "ge") else (b.gt, True)
        elif hasattr(b, "le") or hasattr(b, "lt"):
            high, high_open = (b.le, False) if hasattr(b, "le") else (b.lt, True)
    lo = "-inf" if low is None else f"{low:g}"
    hi = "inf" if high is None else f"{high:g}"
    span = f"{'(' if low is None or low_open else '['}{lo}, {hi}{')' if high is None or high_open else ']'}"
    schema = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
    unit = str(schema.get("unit", "-"))
    return f"{'a whole number' if of is int else 'a number'} in {span}{'' if unit == '-' else ' ' + unit}"


@dataclass(frozen=True)
class MirrorCase:
    """The mirror on the line of sight of its case (paper section 4.3).

    Attributes
    ----------
    mu, n_red : the case.
    switch_on_s : the mirror switched on, s.
    designs : one read-only row per CCD delay: the PI design (``delay_ms``, ``kp``, ``ki``,
        ``pm_deg``, ``gm_db``, ...) and the corrected ``ape_max_rad`` / ``rpe_max_rad`` (x, y),
        ``ape_ok``, ``rpe_ok``, ``rpe_open_max_rad``.
    corrections : the corrected lines of sight (:class:`mbs_jitter.fsm.correction.FsmCorrection`),
        for the report's figure; not in :meth:`to_dict`.
    """

    mu: int
    n_red: float
    switch_on_s: float
    designs: tuple[Mapping[str, Any], ...]
    corrections: tuple[FsmCorrection, ...] = field(default=(), repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "designs", tuple(MappingProxyType(dict(d)) for d in self.designs))

    def to_dict(self) -> dict[str, Any]:
        """``{"mu", "n_red", "switch_on_s", "designs"}`` (the corrections' histories are not included)."""
        return {"mu": self.mu, "n_red": self.n_red, "switch_on_s": self.switch_on_s,
                "designs": [to_jsonable(dict(d)) for d in self.designs]}


@dataclass(frozen=True)
class BudgetResult(JobResult):
    """The jitter budget of a scenario (SI units).

    Attributes
    ----------
    scenario : the scenario's name.
    cases : the finished cases (:class:`mbs_jitter.budget.closed_loop.CaseSummary`), reductions
        then micro-step ratios in the order asked; ``file`` is the results file when written.
    requirements : APE and RPE requirements and the line-of-sight axes.
    window_s, settle_s, duration_s : RPE window, settling time and simulated time per case, s.
    convention : window convention of the metrics, the one that decides ``rpe_ok`` (``[budget]``
        ``convention``, default ``"all"``: every window placement and every instant in it); each case
        also reports its RPE under every convention.
    assumptions : what the results rest on (read-only).
    interrupted : stopped early (Ctrl-C); the report holds the finished cases.
    missing : the cases not finished, as ``"mu=<mu>, N_red=<N>"`` (a failed case adds its error).
    failed : the failed cases (:class:`mbs_jitter.budget.study.CaseFailure`: the case, its error and the
        worker's traceback; also in ``missing``); in :meth:`to_dict` as ``failed`` when there is one.
    reference_n_red : the sweep's main reduction (the paper's, 180, when in the sweep).
    fsm : the mirror case when asked and run, else None.
    frequency_check : the frequency-domain check when a report was written, its case run and the
        sweep not interrupted, else None.
    report_dir : the report folder, or None.
    wall_s : wall time, s.
    """

    scenario: str
    cases: tuple[CaseSummary, ...]
    requirements: Requirements
    window_s: float
    settle_s: float
    duration_s: float
    convention: str
    assumptions: Mapping[str, Any]
    interrupted: bool
    missing: tuple[str, ...]
    failed: tuple[CaseFailure, ...] = ()
    reference_n_red: float = 180.0
    fsm: MirrorCase | None = None
    frequency_check: FrequencyCheck | None = None
    report_dir: str | None = None
    wall_s: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "assumptions", MappingProxyType(dict(self.assumptions)))

    def table_lines(self) -> list[str]:
        """The sweep's table as text, one line per case (:func:`mbs_jitter.budget.report.table_lines`).

        Returns
        -------
        list of str
        """
        from mbs_jitter.budget.report import table_lines

        return table_lines(self.cases)

    def convention_table_lines(self) -> list[str]:
        """The RPE maxima of every case under each window convention, as text, on the line-of-sight axes
        (:func:`mbs_jitter.budget.report.convention_table_lines`; two lines when no case has them).

        Returns
        -------
        list of str
        """
        from mbs_jitter.budget.report import convention_table_lines

        axes = self.requirements.axes   # the budget's line of sight; None would mean every axis
        return convention_table_lines(self.cases, tuple(axes) if axes is not None else ("x", "y", "z"))

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``mbs-jitter budget --json`` and of ``budget.json`` (keys as documented in the README)."""
        out: dict[str, Any] = {
            "scenario": self.scenario,
            "cases": [c.to_dict() for c in self.cases],
            "requirements": self.requirements.to_dict(),
            "window_s": self.window_s,
            "settle_s": self.settle_s,
            "duration_s": self.duration_s,
            "convention": self.convention,
            "assumptions": to_jsonable(dict(self.assumptions)),
            "interrupted": self.interrupted,
            "missing": list(self.missing),
        }
        if self.failed:
            out["failed"] = [f.to_dict() for f in self.failed]
        if self.fsm is not None:
            out["fsm"] = self.fsm.to_dict()
        if self.frequency_check is not None:
            out["frequency_check"] = self.frequency_check.to_dict()
        out["wall_s"] = self.wall_s
        return out


def main_reduction(n_reds: Sequence[float]) -> float:
    """The sweep's main reduction: the paper's (:data:`mbs_jitter.config.budget.REFERENCE_N_RED`) when in
    ``n_reds``, else the first.

    Parameters
    ----------
    n_reds : the sweep's reductions.

    Returns
    -------
    float
    """
    from mbs_jitter.config.budget import REFERENCE_N_RED

    return next((float(n) for n in n_reds if abs(n - REFERENCE_N_RED) < 1e-9), float(n_reds[0]))


def run_budget(scenario: Scenario, options: BudgetOptions | None = None, *,
               on_case_done: Callable[[Any, int, int], None] | None = None) -> BudgetResult:
    """The jitter budget of ``scenario``: the sweep (``mu`` x ``n_red``), the mirror case when asked, the report.

    Parameters
    ----------
    scenario : the validated :class:`~mbs_jitter.scenario.Scenario`.
    options : :class:`BudgetOptions` (None: the defaults, the scenario's table).
    on_case_done : progress: called ``(None, 0, n_cases)`` before the first case, then
        ``(case, n_done, n_cases)`` as each finishes (``case`` a :class:`CaseSummary`, already on disk).

    Raises
    ------
    mbs_io.OutputPathError
        The report folder cannot be written or is not this command's to take (:func:`mbs_io.claim_folder`,
        once, after the options and before the first case).
    OptionError
        Options inconsistent with the scenario's ``[budget]`` table.
    mbs_jitter.budget.closed_loop.BudgetInputError, mbs_jitter.fsm.correction.SwitchOnError
        Inconsistent steps or mirror switch-on time of the tables (before any case runs).

    Returns
    -------
    BudgetResult
    """
    from mbs_io import claim_folder
    from mbs_jitter.budget.closed_loop import case_steps
    from mbs_jitter.budget.sources import case_sources, source_selection
    from mbs_jitter.budget.study import CaseSpec, SweepTables, run_sweep

    t0 = time.perf_counter()
    options = BudgetOptions() if options is None else options
    sadm, aocs, budget = scenario.tables()
    budget = options.table(budget)
    case_steps(sadm, aocs, budget, budget.structure_dt_s)
    pairs = [(m, n) for n in budget.n_red for m in budget.mu]
    fsm_pair = (budget.fsm_mu, budget.fsm_n_red)
    if options.with_fsm:
        from mbs_jitter.fsm.correction import check_switch_on

        check_switch_on(budget.fsm_switch_on_s, 0.0, budget.duration_s, window_s=budget.window_s,
                        name="[budget] fsm_switch_on_s")
        if fsm_pair not in pairs:
            pairs.append(fsm_pair)
    select = source_selection(scenario, options.sources)  # checked before any case runs
    # the case resolved once: every worker runs with these tables as they are
    tables = SweepTables(sadm, aocs, budget, None if select is None else case_sources(scenario, select))
    specs = [CaseSpec(m, float(n), keep_history=options.with_fsm and (m, n) == fsm_pair) for m, n in pairs]
    n_total = len(specs)
    counter = [0]

    def done(case) -> None:
        counter[0] += 1
        if on_case_done is not None:
            on_case_done(case, counter[0], n_total)

    if options.out_dir is not None:  # the one check of the folder: this run's, nothing of an earlier run beside it
        claim_folder(options.out_dir, command="budget", overwrite=options.overwrite)
    if on_case_done is not None:
        on_case_done(None, 0, n_total)
    sweep = run_sweep(scenario, specs, options.out_dir, tables=tables, workers=options.workers, on_done=done)
    reference_n_red = main_reduction(budget.n_red)
    fsm = None
    if options.with_fsm and sweep.los is not None and not sweep.interrupted:
        fsm = _mirror_case(sweep.los, budget)
    errors = {f.spec: f.error for f in sweep.failed}
    missing = tuple(s.label + (f" (failed: {errors[s]})" if s in errors else "") for s in sweep.missing)
    result = BudgetResult(
        scenario=scenario.name, cases=sweep.cases,
        requirements=Requirements(budget.ape_requirement_rad, budget.rpe_requirement_rad, tuple(budget.los_axes)),
        window_s=budget.window_s, settle_s=budget.settle_s, duration_s=budget.duration_s,
        convention=budget.convention, assumptions=_assumptions(scenario, tables),
        interrupted=sweep.interrupted, missing=missing, failed=sweep.failed, reference_n_red=reference_n_red, fsm=fsm,
        wall_s=time.perf_counter() - t0)
    if options.out_dir is None:
        return result
    return _with_report(result, scenario, tables, options, t0)


def _assumptions(scenario, tables) -> dict[str, Any]:
    sadm, aocs, budget = tables.sadm, tables.aocs, tables.budget
    return {
        "scenario": scenario.source,
        "tables_absent_reference_used": scenario.absent_tables(),
        "aocs": aocs.model_dump(),
        "aocs_assumed": aocs.assumptions(),
        "budget_assumed": budget.assumptions(),
        "structure_dt_s": budget.structure_dt_s,
        "sadm_dt_s": sadm.dt_s,
        "sadm_assumed": dict(sadm.assumptions()),
        "coupling": "SADM 'local' co-simulation scheme at the structure step; structure exact ZOH",
        "drive_sense": "one driver, both wings turning the same way about y_b",
        "disturbances": tables.disturbances(),
        "spacecraft": list(scenario.assumptions),
    }


def _mirror_case(los, budget) -> MirrorCase:
    from mbs_jitter.fsm.correction import correct_line_of_sight

    t, att = los
    corrections = correct_line_of_sight(
        t, att, [1e-3 * d for d in budget.fsm_delays_ms], ape_requirement_rad=budget.ape_requirement_rad,
        rpe_requirement_rad=budget.rpe_requirement_rad, window_s=budget.window_s, convention=budget.convention,
        switch_on_s=budget.fsm_switch_on_s, switch_on_name="[budget] fsm_switch_on_s",
        frame_rate_hz=budget.fsm_frame_rate_hz, camera_model=budget.fsm_camera,
        exposure_fraction=budget.fsm_exposure_fraction)
    return MirrorCase(mu=budget.fsm_mu, n_red=budget.fsm_n_red, switch_on_s=budget.fsm_switch_on_s,
                      designs=tuple(c.to_dict() for c in corrections), corrections=corrections)


def _with_report(result: BudgetResult, scenario, tables, options: BudgetOptions, t0: float) -> BudgetResult:
    """Build the closed loop once (torque response and frequency check), write the report, seal the folder."""
    import dataclasses

    from mbs_io import seal_folder
    from mbs_jitter.budget import frequency_check as fc
    from mbs_jitter.budget import report

    sadm, budget = tables.sadm, tables.budget
    model = fc.loop_model(scenario, sadm, tables.aocs, budget)
    torque_to_los = fc.torque_response(model)
    # after Ctrl-C the report of the finished cases is written at once, without the check's SADM run
    check = None if result.interrupted else fc.frequency_check(result.cases, result.reference_n_red, model, sadm, budget)
    result = dataclasses.replace(result, frequency_check=check, report_dir=str(options.out_dir),
                                 wall_s=time.perf_counter() - t0)
    assert options.out_dir is not None    # this function writes the report of a run given --out
    report.write_report(result, options.out_dir, torque_to_los=torque_to_los,
                        harmonics=fc.harmonic_lines(budget.mu, result.reference_n_red, sadm, budget),
                        notes=options.notes)
    seal_folder(options.out_dir, command="budget")
    return dataclasses.replace(result, wall_s=time.perf_counter() - t0)
