"""The ``sadm`` job: the drive mechanism on its rigid load (paper section 2, Fig. 8-10).

:func:`run_sadm` takes the scenario's ``[sadm]`` table (the reference case's when the file
has none), applies the options, checks that the run will hold one whole electrical period
after the start-up time (before any simulation), simulates and reduces the run to its
figures of merit. With ``figures=True`` (or a ``plot_dir``) it also runs the micro-step sweep of
Fig. 8 and the two short runs of Fig. 9-10 and returns their data; with a ``plot_dir`` (checked
when the options are made, before any simulation) it writes the figures there
(:func:`mbs_jitter.sadm.report.write_report`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mbs_io import to_jsonable
from mbs_jitter.config.limits import FIDELITIES, MAX_MU, MAX_N_RED, MAX_N_WINGS, MAX_SADM_DURATION_S, MIN_MU, MIN_N_RED
from mbs_jitter.jobs._base import JobResult, OptionError, check_choice, check_number

__all__ = ["SadmOptions", "SadmFigureData", "SadmReport", "run_sadm", "shortest_duration_s"]


@dataclass(frozen=True)
class SadmOptions:
    """Options of :func:`run_sadm`; ``None`` keeps the scenario's value.

    Attributes
    ----------
    mu : micro-steps per full step, 1 (full step) to 256.
    n_red : gearbox reduction N_red, 1 to 1e5.
    duration_s : simulated duration [s], in (0, 1e6].
    fidelity : driver fidelity, ``"switched"``, ``"averaged"`` or ``"ideal"``.
    n_wings : motors fed by the driver, 1 or 2.
    skip_s : start-up time excluded from the analysis [s] (default: 20 % of the run).
    figures : also compute the data of Fig. 8-10 (the micro-step sweep and two short runs).
    plot_dir : folder of the PNG figures of Fig. 8-10 (``--plot``; implies ``figures``), or None.
    """

    mu: int | None = None
    n_red: float | None = None
    duration_s: float | None = None
    fidelity: str | None = None
    n_wings: int | None = None
    skip_s: float | None = None
    figures: bool = False
    plot_dir: Path | None = None

    def __post_init__(self) -> None:
        if self.mu is not None:
            check_number("--mu", self.mu, low=MIN_MU, high=MAX_MU, integer=True)
        if self.n_red is not None:
            check_number("--n-red", self.n_red, low=MIN_N_RED, high=MAX_N_RED)
        if self.duration_s is not None:
            check_number("--duration-s", self.duration_s, low=0.0, low_open=True, high=MAX_SADM_DURATION_S, unit="s")
        if self.fidelity is not None:
            check_choice("--fidelity", self.fidelity, FIDELITIES)
        if self.n_wings is not None:
            check_number("--n-wings", self.n_wings, low=1, high=MAX_N_WINGS, integer=True)
        if self.skip_s is not None:
            check_number("--skip-s", self.skip_s, low=0.0, high=MAX_SADM_DURATION_S, unit="s")
        if self.plot_dir is not None:  # the folder checked before any simulation
            from mbs_io import check_output

            check_output(self.plot_dir, kind="dir", option="--plot")
            object.__setattr__(self, "plot_dir", Path(self.plot_dir))
            object.__setattr__(self, "figures", True)

    def overrides(self) -> dict[str, Any]:
        """The ``[sadm]`` fields the options replace."""
        pairs = (("mu", self.mu), ("n_red", self.n_red), ("duration_s", self.duration_s),
                 ("fidelity", self.fidelity), ("n_wings", self.n_wings))
        return {k: (float(v) if k in ("n_red", "duration_s") else v) for k, v in pairs if v is not None}


@dataclass(frozen=True)
class SadmFigureData:
    """What Fig. 8-10 draw (not part of the JSON).

    Attributes
    ----------
    spectra : mu -> output torque amplitude spectrum [N m], one wing (Fig. 8).
    drive_train_mode_hz : the drive-train mode marked on Fig. 8 [Hz].
    runs : label -> short rigid-load run (full step and 1/64 micro-step, Fig. 9-10).
    window_s : time window of Fig. 9-10 [s] (four full steps), or None.
    """

    spectra: Mapping[int, Any]
    drive_train_mode_hz: float
    runs: Mapping[str, Any]
    window_s: tuple[float, float] | None


@dataclass(frozen=True)
class SadmReport(JobResult):
    """The figures of merit of one rigid-load run and the parameters it ran with.

    Attributes
    ----------
    summary : :class:`mbs_jitter.sadm.study.RigidLoadSummary` (fundamental, speed, torque peaks, ...).
    mu : micro-steps per full step.
    n_red : gearbox reduction.
    fidelity : driver fidelity.
    duration_s : simulated duration asked for [s].
    commanded_output_speed_deg_s : commanded array speed [deg/s].
    interrupted_at_s : simulated time at which Ctrl-C stopped the run [s], or None (ran to the end).
    tables_from_reference : ``["sadm"]`` when the scenario has no ``[sadm]`` table (the reference values).
    figure_data : the data of Fig. 8-10 when asked for (not in :meth:`to_dict`).
    figures : the PNG files written (``plot_dir``), in :meth:`to_dict` as ``figures``.
    """

    summary: Any
    mu: int
    n_red: float
    fidelity: str
    duration_s: float
    commanded_output_speed_deg_s: float
    interrupted_at_s: float | None = None
    tables_from_reference: tuple[str, ...] = ()
    figure_data: SadmFigureData | None = None
    figures: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``mbs-jitter sadm --json`` (``figures``: the files written, last)."""
        out = self.summary.to_dict()
        out.update(mu=self.mu, n_red=self.n_red, fidelity=self.fidelity, duration_s=self.duration_s,
                   commanded_output_speed_deg_s=self.commanded_output_speed_deg_s)
        if self.interrupted_at_s is not None:
            out["interrupted_at_s"] = self.interrupted_at_s
        if self.tables_from_reference:
            out["tables_from_reference"] = list(self.tables_from_reference)
        out["figures"] = list(self.figures)
        return to_jsonable(out)


def _tidy_up(x: float) -> float:
    """``x`` rounded up to two significant digits (6.614 -> 6.7, 0.1234 -> 0.13)."""
    exponent = math.floor(math.log10(x)) - 1
    step = 10.0 ** exponent
    return round(math.ceil(x / step - 1e-9) * step, max(0, -exponent))


def _window_fits(cfg, skip_s: float | None) -> bool:
    from mbs_jitter.sadm.study import default_skip_s, electrical_hz

    skip = default_skip_s(cfg) if skip_s is None else skip_s
    n_out = cfg.n_steps // cfg.steps_per_output
    avail = (n_out - int(math.ceil(skip * cfg.output_rate_hz))) / cfg.output_rate_hz
    return avail * electrical_hz(cfg) >= 1.0 - 1e-9


def shortest_duration_s(cfg, skip_s: float | None = None) -> float:
    """The shortest tidy duration [s] whose analysis window holds one whole electrical period.

    The window starts after ``skip_s`` (default 20 % of the run) and must span one period of
    the phase currents, 4 / f_full_step (:func:`mbs_jitter.sadm.study.electrical_hz`).

    Parameters
    ----------
    cfg : :class:`mbs_jitter.config.sadm.SadmConfig` with a non-zero speed command.
    skip_s : start-up time excluded [s], or None for 20 % of the run.

    Returns
    -------
    float
        The duration [s], rounded up to two significant digits (6.7 s for the reference case).
    """
    from mbs_jitter.sadm.study import electrical_hz

    period = 1.0 / electrical_hz(cfg)
    d = _tidy_up(1.25 * period if skip_s is None else skip_s + period)
    step = 10.0 ** (math.floor(math.log10(d)) - 1)
    while not _window_fits(cfg.with_updates(duration_s=d), skip_s):  # sampling rounds the record down
        d = _tidy_up(d + step)
    return d


def _check_window(cfg, skip_s: float | None) -> None:
    if cfg.full_step_hz <= 0.0 or cfg.speed_schedule or _window_fits(cfg, skip_s):
        return  # no stepping or a schedule: study.summarize says why it cannot analyse the run
    from mbs_jitter.sadm.study import electrical_hz

    skip = "20 % of the run" if skip_s is None else f"--skip-s {skip_s:g} s"
    raise OptionError("--duration-s", cfg.duration_s,
                      f">= {shortest_duration_s(cfg, skip_s):g} s: the analysis needs one whole electrical period "
                      f"({1.0 / electrical_hz(cfg):.3g} s at mu = {cfg.mu}, N_red = {cfg.n_red:g}) after the "
                      f"start-up time ({skip})")


def run_sadm(scenario, options: SadmOptions = SadmOptions(), *,
             progress: Callable[[float], None] | None = None) -> SadmReport:
    """Simulate the scenario's SADM on its rigid load and reduce the run to its figures of merit.

    Parameters
    ----------
    scenario : validated :class:`mbs_jitter.scenario.Scenario`.
    options : :class:`SadmOptions`.
    progress : optional callback receiving the simulated time [s] of the main run.

    Returns
    -------
    SadmReport

    Raises
    ------
    OptionError
        A duration too short for the analysis window (says the shortest that works).
    mbs_io.OutputWriteError
        A figure of ``options.plot_dir`` that cannot be written.
    mbs_jitter.config.sadm.SadmConfigError
        The options make the ``[sadm]`` table inconsistent, or its speed command (a schedule, zero)
        leaves nothing to analyse.
    mbs_jitter.sadm.simulate.SadmDivergenceError
        The run diverged (names the time and the state).
    """
    from mbs_jitter.config.sadm import make_config
    from mbs_jitter.sadm.simulate import simulate_rigid
    from mbs_jitter.sadm.study import PAPER_MUS, spectra_by_mu, summarize

    sadm_table = scenario.tables()[0]
    overrides = options.overrides()
    cfg = make_config({**sadm_table.model_dump(), **overrides}, where="command line") if overrides else sadm_table
    if options.skip_s is not None and options.skip_s >= cfg.duration_s:
        raise OptionError("--skip-s", options.skip_s, f"below the run's duration ({cfg.duration_s:g} s): it is the "
                                                      "start-up time excluded from the analysis")
    _check_window(cfg, options.skip_s)
    run = simulate_rigid(cfg, progress=progress)
    summary = summarize(run, options.skip_s)
    interrupted_at = (float(run.time_s[-1]) if run.time_s.size else 0.0) if run.interrupted else None
    figure_data = None
    if options.figures:
        one = cfg.with_updates(n_wings=1)
        sweep = spectra_by_mu(one, PAPER_MUS, options.skip_s)
        short = min(cfg.duration_s, 20.0)
        runs = {"full step": simulate_rigid(one.with_updates(mu=1, duration_s=short)),
                "1/64 micro-step": simulate_rigid(one.with_updates(mu=64, duration_s=short))}
        window = (0.0, min(short, 4.0 / cfg.full_step_hz)) if cfg.full_step_hz > 0 else None
        figure_data = SadmFigureData({mu: s.spectrum for mu, s in sweep.items()}, cfg.drive_train_mode_hz, runs,
                                     window)
    figures: list[str] = []
    if options.plot_dir is not None and figure_data is not None:
        from mbs_jitter.sadm.report import write_report

        figures = write_report(figure_data, options.plot_dir)
    return SadmReport(summary=summary, mu=cfg.mu, n_red=cfg.n_red, fidelity=cfg.fidelity, duration_s=cfg.duration_s,
                      commanded_output_speed_deg_s=cfg.omega_sa_deg_s, interrupted_at_s=interrupted_at,
                      tables_from_reference=tuple(t for t in scenario.absent_tables() if t == "sadm"),
                      figure_data=figure_data, figures=tuple(figures))
