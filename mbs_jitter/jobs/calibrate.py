"""The ``calibrate`` job: search assumed values, within stated ranges, for the paper's findings.

:func:`run_calibration` runs, on the validated scenario, either the reference case's calibration
(``paper``: :func:`mbs_jitter.budget.calibrate.calibrate_paper`, hub, antenna and drive train,
screened in the frequency domain, then short and full time-domain runs), whose record it writes
to ``record`` (the committed one: ``mbs_jitter/data/calibration/paper.json``), or the gearbox grid
(:func:`mbs_jitter.budget.calibrate.calibrate`), which with an output folder writes
``calibration.json`` (every trial) and ``calibrated.toml`` (the scenario's file with the changed
``[sadm]`` values, comments kept).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mbs_jitter.config.limits import MAX_CASE_DURATION_S
from mbs_jitter.errors import InputError
from mbs_jitter.jobs._base import JobResult, OptionError, check_number

__all__ = ["CalibrateOptions", "CalibrationResult", "run_calibration"]


@dataclass(frozen=True)
class CalibrateOptions:
    """Options of :func:`run_calibration`.

    Attributes
    ----------
    duration_s : float
        simulated time per trial case, s (``--duration-s``), in (1, 1e5].
    settle_s : float
        settling time, s (``--settle-s``), >= 0 and below the duration less 1 s.
    workers : int
        worker processes (``--workers``), >= 1.
    out_dir : Path or None
        folder of ``calibration.json`` and ``calibrated.toml`` (``--out``), or None.
    trials : Mapping[str, tuple[float, ...]] or None
        values per parameter (default :data:`mbs_jitter.budget.calibrate.TRIALS`).
    paper : bool
        the reference case's calibration (``--paper``) instead of the gearbox grid; then
        ``duration_s`` is the short stage's record and the full stage runs the budget table's.
    record : Path or None
        with ``paper``, the record's JSON file (``--record``), or None.
    top : int
        with ``paper``, screened points simulated in the short stage (``--top``), >= 1.
    """

    duration_s: float = 300.0
    settle_s: float = 100.0
    workers: int = 2
    out_dir: Path | None = None
    trials: Mapping[str, tuple[float, ...]] | None = None
    paper: bool = False
    record: Path | None = None
    top: int = 3

    def __post_init__(self) -> None:
        check_number("--duration-s", self.duration_s, low=1.0, high=MAX_CASE_DURATION_S, low_open=True, unit="s")
        check_number("--settle-s", self.settle_s, low=0.0, unit="s")
        if self.settle_s + 1.0 >= self.duration_s:
            raise OptionError("--settle-s", self.settle_s, f"below --duration-s less 1 s, {self.duration_s - 1.0:g} s")
        check_number("--workers", self.workers, low=1, integer=True)
        check_number("--top", self.top, low=1, integer=True)
        if self.record is not None:
            if not self.paper:
                raise OptionError("--record", str(self.record), "given with --paper only (the gearbox grid writes --out)")
            object.__setattr__(self, "record", Path(self.record))
        if self.paper and (self.out_dir is not None or self.trials is not None):
            raise OptionError("--paper", True, "used without --out and trial values (its record goes to --record)")
        if self.out_dir is not None:
            object.__setattr__(self, "out_dir", Path(self.out_dir))
        from mbs_jitter.budget.calibrate import check_trials

        if self.trials is not None:
            try:  # its one documented error: a parameter or a value outside its range (a plain ValueError)
                trials = check_trials(self.trials)
            except ValueError as exc:
                raise InputError(f"trials: {exc}") from None
            object.__setattr__(self, "trials", trials)


@dataclass(frozen=True)
class CalibrationResult(JobResult):
    """The calibration record and the files written.

    The record is a :class:`mbs_jitter.budget.calibrate.Calibration`, with ``paper`` a
    :class:`mbs_jitter.budget.calibrate.PaperCalibration`.

    Attributes
    ----------
    calibration : Calibration or PaperCalibration
        the record.
    calibrated_scenario : str or None
        ``calibrated.toml`` when written, else None.
    record_file : str or None
        ``calibration.json`` when written, else None.
    """

    calibration: Any
    calibrated_scenario: str | None = None
    record_file: str | None = None

    @property
    def interrupted(self) -> bool:
        """The search was stopped early (Ctrl-C)."""
        return self.calibration.interrupted

    def to_dict(self) -> dict[str, Any]:
        """The record's JSON (:meth:`Calibration.to_dict`) and ``calibrated_scenario`` when written.

        Returns
        -------
        dict
            the mapping the summary line names.
        """
        out = self.calibration.to_dict()
        if self.calibrated_scenario is not None:
            out["calibrated_scenario"] = self.calibrated_scenario
        return out


def run_calibration(scenario, options: CalibrateOptions | None = None, *,
                    on_trial_done: Callable[[int, int], None] | None = None) -> CalibrationResult:
    """Calibrate the assumed gearbox values of ``scenario`` (a validated :class:`~mbs_jitter.scenario.Scenario`).

    Parameters
    ----------
    scenario : Scenario
        the scenario; its file (``scenario.source``) is the text the calibrated copy keeps.
    options : CalibrateOptions or None, optional
        :class:`CalibrateOptions` (None: the defaults).
    on_trial_done : Callable[[int, int], None] or None, optional
        progress, ``(n_done, n_total)`` trial cases.

    Returns
    -------
    CalibrationResult
        the record and the files written.

    Raises
    ------
    mbs_io.OutputPathError
        The output folder cannot be written (checked before any work).
    OptionError
        ``--out`` with a scenario not read from a file (the built-in reference case).
    """
    from mbs_io import check_output, write_json, write_text
    from mbs_jitter.budget.calibrate import calibrate, calibrate_paper, calibrated_scenario_text

    options = CalibrateOptions() if options is None else options
    if options.paper:
        if options.record is not None:
            check_output(options.record, kind="file", option="--record")
        progress = None if on_trial_done is None else (lambda stage, n, total: on_trial_done(n, total))
        record = calibrate_paper(scenario, short_s=options.duration_s, settle_s=options.settle_s,
                                 workers=options.workers, top=options.top, on_progress=progress)
        result = CalibrationResult(record, record_file=None if options.record is None else str(options.record))
        if options.record is not None:
            write_json(record.to_dict(), options.record)
        return result
    if options.out_dir is not None:
        check_output(options.out_dir, kind="dir", option="--out")
        if not Path(scenario.source).is_file():
            raise OptionError("--out", str(options.out_dir), f"given with a scenario read from a file "
                              f"({scenario.source!r} was not: there is no text to write calibrated.toml from)")
    record = calibrate(scenario, duration_s=options.duration_s, settle_s=options.settle_s, workers=options.workers,
                       trials=options.trials, on_trial_done=on_trial_done)
    result = CalibrationResult(record)
    if options.out_dir is None:
        return result
    # the file's own text, so that the calibrated copy keeps its comments (it was validated as ``scenario``)
    text = Path(scenario.source).read_text(encoding="utf-8")
    toml_path = write_text(options.out_dir / "calibrated.toml", calibrated_scenario_text(text, record.changed))
    result = CalibrationResult(record, calibrated_scenario=str(toml_path),
                               record_file=str(options.out_dir / "calibration.json"))
    write_json(result, options.out_dir / "calibration.json")
    return result


def run_probe_stage(scenario, options: CalibrateOptions):
    """The probe stage of the paper calibration (``calibrate --paper --record FILE --probes``).

    :func:`mbs_jitter.budget.calibrate.add_probe_stage` on ``scenario`` and the existing record
    ``options.record``: the findings not reproduced probed again, stored as its ``probes``.

    Parameters
    ----------
    scenario : Scenario
        the scenario the probes run on.
    options : CalibrateOptions
        with ``paper`` and ``record``, the record's file.

    Returns
    -------
    Path
        the record's file (:func:`mbs_jitter.budget.calibrate.add_probe_stage`).

    Raises
    ------
    OptionError
        Without ``paper`` and ``record``, or a record that does not exist.
    mbs_jitter.errors.InputError
        A record that is not JSON or not a paper calibration record (checked before the probes run).
    """
    import json

    from mbs_jitter.budget.calibrate import add_probe_stage

    if not options.paper or options.record is None:
        raise OptionError("--probes", True, "given with --paper and --record FILE (the record whose probes it runs)")
    if not Path(options.record).is_file():
        raise OptionError("--record", str(options.record), "an existing paper calibration record with --probes")
    try:
        rec = json.loads(Path(options.record).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:  # unreadable, not UTF-8 or not JSON
        raise InputError(f"{options.record}: not a paper calibration record (not a JSON file: {exc})") from None
    if not isinstance(rec, dict) or "verification" not in rec:
        raise InputError(f"{options.record}: not a paper calibration record (no 'verification' key)")
    return add_probe_stage(options.record, scenario)
