"""The paper's studies: sweeps over micro-step ratio and reduction, on the project's parallel engine.

Each case is a task of :func:`mbs_jitter.parallel.run_parallel`: the task function carries the
validated :class:`~mbs_jitter.scenario.Scenario` and the sweep's tables as the parent process
resolved them (:class:`SweepTables`: ``[sadm]``, ``[aocs]``, ``[budget]`` with the options
applied, the selected sources), sent to the workers once; a case (:class:`CaseSpec`) is only its
micro-step ratio and reduction. A worker builds the spacecraft and simulates the case with those
tables as they are (it reads no table of the scenario again), and the parent process writes each
finished case at once to its own results file (``cases/case_nred<N>_mu<mu>.nc``, netCDF-4/HDF5
through :func:`mbs_io.write_netcdf`), so an interrupted sweep keeps the cases already done. A
case that raises on its worker is kept as a :class:`CaseFailure`, with the worker's traceback.
:meth:`CaseResult.to_dataset` turns a case into the labelled ``xarray.Dataset`` (units
and assumptions in the attributes).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mbs_io import write_netcdf
from mbs_jitter.budget.closed_loop import BudgetInputError, CaseResult, CaseSummary, simulate_case
from mbs_jitter.config.budget import AocsConfig, BudgetConfig
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.scenario import Scenario

if TYPE_CHECKING:
    import xarray as xr

    from mbs_jitter.budget.sources import CaseSources, SourcesCaseResult

__all__ = ["CaseSpec", "SweepTables", "CaseRun", "CaseTask", "CaseFailure", "case_file_name",
           "run_case", "run_sweep", "SweepResult", "SADM_ONLY"]

#: the disturbances of a budget without other sources (the paper's)
SADM_ONLY = "SADM torques only; perfect sensors; ideal wheels but for the saturation"


@dataclass(frozen=True)
class CaseSpec:
    """One case of a sweep: its micro-step ratio and gearbox reduction (every table is the sweep's,
    :class:`SweepTables`).

    Attributes
    ----------
    mu : micro-step ratio (the ``[sadm]`` table's bounds apply: a value out of them fails the case).
    n_red : gearbox reduction.
    keep_history : the line of sight at every structure step goes back to the parent process (the
        mirror case).
    """

    mu: int
    n_red: float
    keep_history: bool = field(default=False, kw_only=True)

    @property
    def label(self) -> str:
        """``"mu=<mu>, N_red=<n_red>"``."""
        return f"mu={self.mu}, N_red={self.n_red:g}"


@dataclass(frozen=True)
class SweepTables:
    """The tables every case of a sweep runs with, resolved once by the parent process and sent whole.

    The worker uses them as they are: whatever an option changed in them (duration, settling,
    window, convention, steps, requirements) is what every case runs with, and what the parent
    labels the results with.

    Attributes
    ----------
    sadm : the ``[sadm]`` table (each case applies its ``mu``, ``n_red`` and the duration).
    aocs : the ``[aocs]`` table.
    budget : the ``[budget]`` table with the options applied.
    sources : the disturbance sources beside the SADM, resolved
        (:class:`mbs_jitter.budget.sources.CaseSources`), or None: the SADM alone.
    """

    sadm: SadmConfig
    aocs: AocsConfig
    budget: BudgetConfig
    sources: CaseSources | None = None

    @classmethod
    def of(cls, scenario: Scenario, budget: BudgetConfig | None = None,
           sources: CaseSources | None = None) -> SweepTables:
        """The scenario's tables (:meth:`~mbs_jitter.scenario.Scenario.tables`), ``budget`` in place of its
        ``[budget]`` when given.

        Parameters
        ----------
        scenario : the validated scenario.
        budget : the ``[budget]`` table to use (e.g. with the options applied); None: the scenario's.
        sources : the resolved sources (:func:`mbs_jitter.budget.sources.case_sources`); None: the SADM alone.

        Returns
        -------
        SweepTables
        """
        sadm, aocs, table = scenario.tables()
        return cls(sadm, aocs, table if budget is None else budget, sources)

    def disturbances(self) -> str:
        """What disturbs the line of sight in every case, in words (the budget's ``"disturbances"``)."""
        if self.sources is None or self.sources.names == ("sadm",):
            return SADM_ONLY
        how = ("the SADM in closed loop, the others' responses added by superposition" if self.sources.sadm
               else "the SADM drives not simulated")
        return f"{self.sources.disturbances()} ({how}); perfect sensors; control torques ideal but for the saturation"


def case_file_name(mu: int, n_red: float) -> str:
    """File name of a case's results: ``case_nred<N>_mu<mu>.nc``.

    Parameters
    ----------
    mu, n_red : micro-step ratio and gearbox reduction of the case.

    Returns
    -------
    str
    """
    return f"case_nred{n_red:g}_mu{int(mu)}.nc"


@dataclass(frozen=True)
class CaseRun:
    """What one case's task gives back to the parent process.

    Attributes
    ----------
    spec : the case asked.
    summary : its row of the budget.
    dataset : its results (:meth:`CaseResult.to_dataset`), for the parent to write.
    t_s, att_rad : the line of sight at every structure step when ``spec.keep_history`` (else None).
    """

    spec: CaseSpec
    summary: CaseSummary
    dataset: xr.Dataset
    t_s: np.ndarray | None = None
    att_rad: np.ndarray | None = None


def run_case(scenario: Scenario, tables: SweepTables, spec: CaseSpec) -> CaseRun:
    """Build the scenario's spacecraft and simulate one case with the sweep's tables; nothing is written.

    Parameters
    ----------
    scenario : the validated scenario (its spacecraft; its tables are not read: ``tables`` are).
    tables : the sweep's resolved tables, used as they are.
    spec : the case.

    Returns
    -------
    CaseRun
    """
    from mbs_jitter.scenario import build_spacecraft

    budget = tables.budget
    case: CaseResult | SourcesCaseResult
    if tables.sources is not None:  # the SADM and the scenario's other sources (mbs_jitter.budget.sources)
        from mbs_jitter.budget.sources import simulate_case_with_sources

        case = simulate_case_with_sources(scenario, tables.sadm, tables.aocs, budget, mu=spec.mu, n_red=spec.n_red,
                                          select=tables.sources)
    else:
        case = simulate_case(build_spacecraft(scenario), tables.sadm, tables.aocs, budget, mu=spec.mu,
                             n_red=spec.n_red)
    los = (case.t_s, case.att_rad) if spec.keep_history else (None, None)
    return CaseRun(spec, case.summary(budget.los_axes), case.to_dataset(), *los)


@dataclass(frozen=True)
class CaseTask:
    """The picklable task of a sweep: ``spec -> CaseRun`` with the scenario and the sweep's tables bound
    (sent once)."""

    scenario: Scenario
    tables: SweepTables

    def __call__(self, spec: CaseSpec) -> CaseRun:
        return run_case(self.scenario, self.tables, spec)


@dataclass(frozen=True)
class CaseFailure:
    """A case whose simulation raised on its worker (or that was lost with it).

    Attributes
    ----------
    spec : the case.
    error : ``"<ErrorType>: <message>"``.
    traceback : the worker's traceback (its last frames; :class:`mbs_jitter.parallel.TaskOutcome`),
        None when the task was lost with its worker.
    """

    spec: CaseSpec
    error: str
    traceback: str | None = None

    def __str__(self) -> str:
        return f"{self.spec.label}: {self.error}"

    def to_dict(self) -> dict[str, Any]:
        """``{"case", "mu", "n_red", "error", "traceback"}`` (``case`` the label ``"mu=<mu>, N_red=<n_red>"``)."""
        return {"case": self.spec.label, "mu": self.spec.mu, "n_red": self.spec.n_red, "error": self.error,
                "traceback": self.traceback}


@dataclass(frozen=True)
class SweepResult:
    """What a sweep did.

    Attributes
    ----------
    cases : summaries of the finished cases, in the order asked (``file`` set when written).
    missing : the cases not finished (interrupted, or failed).
    failed : the cases whose simulation raised (:class:`CaseFailure`: the error and the worker's traceback).
    los : ``(t_s, att_rad)`` of the case run with ``keep_history`` (None if not run or not finished).
    wall_s : wall time, s.
    interrupted : stopped early (Ctrl-C).
    """

    cases: tuple[CaseSummary, ...]
    missing: tuple[CaseSpec, ...]
    failed: tuple[CaseFailure, ...]
    los: tuple[np.ndarray, np.ndarray] | None
    wall_s: float
    interrupted: bool


def run_sweep(
    scenario: Scenario,
    specs: Sequence[CaseSpec],
    out_dir: str | Path | None,
    *,
    tables: SweepTables | None = None,
    workers: int = 2,
    on_done: Callable[[CaseSummary], None] | None = None,
) -> SweepResult:
    """Run the cases on ``workers`` worker processes; each finished case is on disk before it is reported.

    Parameters
    ----------
    scenario : the validated scenario (sent to the workers once).
    specs : the cases.
    out_dir : report folder: each case goes to ``out_dir/cases/<case_file_name>`` (None: nothing written).
    tables : the tables of every case, sent with the scenario and used as they are (None: the
        scenario's own, :meth:`SweepTables.of`, the SADM alone).
    workers : worker processes.
    on_done : called in this process with each finished case's summary (it may raise
        ``KeyboardInterrupt`` to stop, as Ctrl-C does).

    An interruption (Ctrl-C) cancels the cases not finished and returns the finished ones
    (``interrupted`` True); no partial results file is left.

    Returns
    -------
    SweepResult
    """
    from mbs_jitter.parallel import run_parallel

    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise BudgetInputError(f"workers = {workers!r} must be a whole number >= 1")
    t0 = time.perf_counter()
    specs = list(specs)
    tables = SweepTables.of(scenario) if tables is None else tables
    done: dict[int, CaseSummary] = {}
    failed: dict[int, CaseFailure] = {}
    los: list[tuple[np.ndarray, np.ndarray]] = []

    def finished(outcome) -> None:
        if not outcome.ok:
            failed[outcome.index] = CaseFailure(specs[outcome.index], str(outcome.error), outcome.traceback)
            return
        run: CaseRun = outcome.value
        summary = run.summary
        if out_dir is not None:
            path = write_netcdf(run.dataset, Path(out_dir) / "cases" / case_file_name(run.spec.mu, run.spec.n_red))
            summary = replace(summary, file=str(path))
        if run.t_s is not None and run.att_rad is not None:
            los.append((run.t_s, run.att_rad))
        done[outcome.index] = summary
        if on_done is not None:
            on_done(summary)

    res = run_parallel(CaseTask(scenario, tables), specs, workers=min(workers, max(1, len(specs))),
                       on_result=finished, key_prefix="budget-case")
    return SweepResult(
        cases=tuple(done[i] for i in sorted(done)),
        missing=tuple(s for i, s in enumerate(specs) if i not in done),
        failed=tuple(failed[i] for i in sorted(failed)),
        los=los[0] if los else None,
        wall_s=time.perf_counter() - t0,
        interrupted=res.interrupted,
    )
