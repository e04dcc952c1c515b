"""The ``fsm`` jobs: PI designs of the mirror loop per CCD delay and the corrected pointing; identification.

:func:`run_fsm` designs one PI per camera delay (exact-delay margins, paper section 4.3) and,
unless ``designs_only``, simulates the scenario's mirror case of the jitter budget (``[budget]``
``fsm_mu``, ``fsm_n_red``: N_red = 160, mu = 64 in the reference case) and applies each design's
loop to its line of sight from the switch-on time (:func:`mbs_jitter.fsm.correction.correct_line_of_sight`,
the policy shared with the budget and the high-fidelity run). Every option is checked before the
simulation starts. :func:`run_identify` estimates a continuous-time transfer function from a
(time, input, output) CSV file by SRIVC.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mbs_io import to_jsonable
from mbs_jitter.config.limits import CAMERA_MODELS, MAX_CASE_DURATION_S, MAX_FSM_DELAY_MS, MAX_FSM_FRAME_RATE_HZ
from mbs_jitter.jobs._base import JobResult, OptionError, check_choice, check_number

__all__ = ["FsmOptions", "FsmCase", "FsmResult", "run_fsm", "IdentifyOptions", "IdentifyResult", "run_identify",
           "MIRRORS", "DESIGNS_ONLY", "LINE_HARMONICS"]

#: harmonics of the mirror case's SADM line reported per design (the fundamental and the next two)
LINE_HARMONICS = 3
#: the mirror parameter sets: Eq. (17) identified, Eq. (16) theoretical
MIRRORS = ("identified", "theoretical")
#: the note of a run without the jitter budget
DESIGNS_ONLY = "rpe_max_rad, ape_max_rad and rpe_ok not computed: --designs-only skips the jitter budget"


def _check_delays(name: str, delays_ms) -> tuple[float, ...]:
    vals = tuple(delays_ms)
    if not vals:
        raise OptionError(name, list(vals), "a non-empty list of CCD delays in ms")
    for d in vals:
        try:
            check_number(name, d, low=0.0, high=MAX_FSM_DELAY_MS, unit="ms")
        except OptionError:
            raise OptionError(name, d, f"a CCD delay in [0, {MAX_FSM_DELAY_MS:g}] ms") from None
    return tuple(float(d) for d in vals)


@dataclass(frozen=True)
class FsmOptions:
    """Options of :func:`run_fsm`; ``None`` keeps the scenario's ``[budget]`` value.

    Attributes
    ----------
    delays_ms : CCD delays, ms, each in [0, :data:`~mbs_jitter.config.limits.MAX_FSM_DELAY_MS`] (default:
        ``[budget] fsm_delays_ms``).
    mirror : ``"identified"`` (Eq. 17) or ``"theoretical"`` (Eq. 16).
    duration_s : simulated time of the mirror case, s, in (0, 1e5] (default: ``[budget] duration_s``).
    switch_on_s : mirror switched on, s, >= 0 (default: ``[budget] fsm_switch_on_s``); it must leave the
        loop's settling time plus one RPE window of the record after it (checked before the simulation).
    designs_only : only the PI designs (the scenario is still loaded and validated by the caller).
    plot_dir : folder for the Bode/Nichols and Fig. 17 figures (checked before any work).
    frame_rate_hz : camera frames per second, in (0, 1000] (default: ``[budget] fsm_frame_rate_hz``).
    camera : ``"sampled"`` or ``"paper-lowpass"`` (default: ``[budget] fsm_camera``).
    exposure_fraction : exposure over frame period, in (0, 1] (default: ``[budget] fsm_exposure_fraction``).
    """

    delays_ms: tuple[float, ...] | None = None
    mirror: str = "identified"
    duration_s: float | None = None
    switch_on_s: float | None = None
    designs_only: bool = False
    plot_dir: Path | None = None
    frame_rate_hz: float | None = None
    camera: str | None = None
    exposure_fraction: float | None = None

    def __post_init__(self) -> None:
        if self.delays_ms is not None:
            object.__setattr__(self, "delays_ms", _check_delays("--delays-ms", self.delays_ms))
        check_choice("--mirror", self.mirror, MIRRORS)
        if self.duration_s is not None:
            check_number("--duration-s", self.duration_s, low=0.0, low_open=True, high=MAX_CASE_DURATION_S, unit="s")
        if self.switch_on_s is not None:
            check_number("--switch-on-s", self.switch_on_s, low=0.0, high=MAX_CASE_DURATION_S, unit="s")
        if self.frame_rate_hz is not None:
            check_number("--frame-rate-hz", self.frame_rate_hz, low=0.0, low_open=True, high=MAX_FSM_FRAME_RATE_HZ,
                         unit="frames/s")
        if self.camera is not None:
            check_choice("--camera", self.camera, CAMERA_MODELS)
        if self.exposure_fraction is not None:
            check_number("--exposure-fraction", self.exposure_fraction, low=0.0, low_open=True, high=1.0)
        if self.plot_dir is not None:
            from mbs_io import check_output

            check_output(self.plot_dir, kind="dir", option="--plot")


@dataclass(frozen=True)
class FsmCase(JobResult):
    """The mirror case of the jitter budget the designs were applied to.

    Attributes
    ----------
    scenario : the scenario's source; tables_absent_reference_used : tables taken from the reference case.
    mu, n_red : micro-step ratio and gearbox reduction of the case.
    duration_s, switch_on_s, statistics_from_s : the record's length, the switch-on time and the start
        of the corrected statistics, s.
    window_s, convention : the RPE window (s) and convention.
    ape_requirement_rad, rpe_requirement_rad : requirements, rad.
    rpe_open_max_rad : RPE of the uncorrected line of sight over the corrected statistics' samples, per axis, rad.
    case_rpe_max_rad : the case's own RPE (after its settling time), per axis, rad.
    wall_s : wall-clock time of the case's simulation, s.
    assumptions : what the case rests on.
    """

    scenario: str
    tables_absent_reference_used: tuple[str, ...]
    mu: int
    n_red: float
    duration_s: float
    switch_on_s: float
    statistics_from_s: float
    window_s: float
    convention: str
    ape_requirement_rad: float
    rpe_requirement_rad: float
    rpe_open_max_rad: dict[str, float] | None
    case_rpe_max_rad: dict[str, float]
    wall_s: float
    assumptions: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        """The ``budget`` entry of ``mbs-jitter fsm --json``."""
        out = super().to_dict()
        out["requirements"] = {"ape_rad": out.pop("ape_requirement_rad"), "rpe_rad": out.pop("rpe_requirement_rad")}
        return out


@dataclass(frozen=True)
class FsmResult(JobResult):
    """What :func:`run_fsm` found.

    Attributes
    ----------
    designs : one :class:`~mbs_jitter.fsm.design.PiDesign` per delay.
    corrections : one :class:`~mbs_jitter.fsm.correction.FsmCorrection` per design (empty with ``designs_only``).
    mirror : the mirror parameters (:class:`~mbs_jitter.fsm.model.FsmParameters`).
    requirements : the design requirements (:class:`~mbs_jitter.fsm.design.DesignRequirements`).
    case : the jitter budget's mirror case, or None with ``designs_only``.
    figures : the figure files written.
    line_frequencies_hz : the mirror case's SADM line frequencies the rejection is given at, Hz.
    line_rejection : per design, :func:`mbs_jitter.fsm.design.line_rejection` at those frequencies.
    """

    designs: tuple
    corrections: tuple
    mirror: Any
    requirements: Any
    case: FsmCase | None
    figures: tuple[str, ...] = ()
    line_frequencies_hz: tuple[float, ...] = ()
    line_rejection: tuple = ()

    def rows(self) -> list[dict[str, Any]]:
        """One row per design: camera, gains, margins, line rejection and (unless designs only) the
        corrected pointing (RPE before/after, rpe_ok)."""
        if self.corrections:
            rows = [c.to_dict() for c in self.corrections]
        else:
            rows = [{**d.to_dict(), "rpe_max_rad": None, "ape_max_rad": None, "rpe_ok": None, "rpe_open_max_rad": None}
                    for d in self.designs]
        for r, rej in zip(rows, self.line_rejection):
            r["line_rejection"] = list(rej)
        return rows

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``mbs-jitter fsm --json``."""
        req = self.requirements
        ccd = self.designs[0].loop.ccd if self.designs else None
        camera = None
        if ccd is not None:
            camera = {k: v for k, v in ccd.to_dict().items() if k not in ("ccd_delay_s", "delay_frames")}
        from mbs_jitter.budget.report import mirror_findings

        rows = self.rows()
        # the paper's finding (and any delay where the mirror adds jitter), on the corrected cases only
        findings = [] if not self.corrections else [
            {"finding": text, "reproduced": ok, "detail": detail} for text, ok, detail in mirror_findings(rows)]
        return to_jsonable({
            "designs": rows,
            "paper_findings": findings,
            "mirror": self.mirror.to_dict(),
            "camera": camera,
            "camera_model": ccd.model if ccd else None,
            "frame_rate_hz": ccd.frame_rate_hz if ccd else None,
            "exposure_s": ccd.exposure_s if ccd is not None and ccd.sampled else None,
            "ccd_bandwidth_hz": ccd.bandwidth_hz if ccd is not None and not ccd.sampled else None,
            "line_frequencies_hz": list(self.line_frequencies_hz),
            "requirements": {"pm_min_deg": req.pm_min_deg, "gm_min_db": req.gm_min_db, "damping_min": req.damping_min},
            "margins": ("discrete on the unit circle at the frame rate (exposure, fraction of a frame exact in the "
                        "lifted plant, whole frames as z^-m)" if ccd is not None and ccd.sampled
                        else "exact delay in the frequency domain"),
            "budget": DESIGNS_ONLY if self.case is None else self.case.to_dict(),
            "figure": self.figures[0] if self.figures else None,
            "figures": list(self.figures),
        })


def run_fsm(scenario, options: FsmOptions = FsmOptions(), *,
            progress: Callable[[str], None] | None = None) -> FsmResult:
    """PI design per CCD delay and, unless ``options.designs_only``, the corrected pointing of the mirror case.

    Parameters
    ----------
    scenario : the validated :class:`~mbs_jitter.scenario.Scenario`.
    options : :class:`FsmOptions`.
    progress : optional callable told the stage (``"designs"``, ``"budget case"``, ``"mirror loops"``, ``"figures"``).

    Raises
    ------
    OptionError
        A delay that is not a whole number of the structure step (before any simulation).
    mbs_jitter.fsm.correction.SwitchOnError
        A switch-on time that leaves less than the loop's settling time plus one RPE window of the
        record after it (before any simulation).
    mbs_jitter.fsm.model.FsmParameterError
        No PI gain meets the requirements for a delay.
    """
    from mbs_jitter.budget.frequency import harmonics_hz
    from mbs_jitter.fsm.correction import LOOP_SETTLE_S, check_switch_on, correct_line_of_sight
    from mbs_jitter.fsm.design import DesignRequirements, line_rejection, synthesize_pi_per_delay
    from mbs_jitter.fsm.model import identified_parameters, theoretical_parameters

    def stage(name: str) -> None:
        if progress is not None:
            progress(name)

    sadm, aocs, budget = scenario.tables()
    delays_ms = options.delays_ms
    if delays_ms is None:
        delays_ms = _check_delays("[budget] fsm_delays_ms", budget.fsm_delays_ms)
    params = identified_parameters() if options.mirror == "identified" else theoretical_parameters()
    req = DesignRequirements()
    frame_rate = budget.fsm_frame_rate_hz if options.frame_rate_hz is None else float(options.frame_rate_hz)
    camera = budget.fsm_camera if options.camera is None else options.camera
    exposure = budget.fsm_exposure_fraction if options.exposure_fraction is None else float(options.exposure_fraction)
    on = None
    if not options.designs_only:
        duration = budget.duration_s if options.duration_s is None else float(options.duration_s)
        on = budget.fsm_switch_on_s if options.switch_on_s is None else float(options.switch_on_s)
        name = "--switch-on-s" if options.switch_on_s is not None else "--switch-on-s (default: [budget] fsm_switch_on_s)"
        check_switch_on(on, 0.0, duration, window_s=budget.window_s, name=name)
        # the case's own statistics start at the switch-on at the latest (the record may be short)
        budget = budget.with_updates(duration_s=duration, settle_s=min(budget.settle_s, on))
        dt_ms = 1e3 * budget.structure_dt_s
        for d in delays_ms:
            if abs(d / dt_ms - round(d / dt_ms)) > 1e-6 * max(1.0, d / dt_ms):
                raise OptionError("--delays-ms", d, f"a whole multiple of the structure step {dt_ms:g} ms "
                                                    "([budget] structure_dt_s): the loop's delay line runs at that step")
        if camera == "sampled":
            for opt, given, period_ms in (("--frame-rate-hz", frame_rate, 1e3 / frame_rate),
                                          ("--exposure-fraction", exposure, 1e3 * exposure / frame_rate)):
                r = period_ms / dt_ms
                if r < 1.0 - 1e-9 or abs(r - round(r)) > 1e-6 * max(1.0, r):
                    what = "frame period" if opt == "--frame-rate-hz" else "exposure"
                    raise OptionError(opt, given, f"a value giving a {what} ({period_ms:g} ms here) that is a whole "
                                                  f"multiple of the structure step {dt_ms:g} ms ([budget] structure_dt_s)")
    stage("designs")
    designs = synthesize_pi_per_delay(params, [1e-3 * d for d in delays_ms], requirements=req,
                                      frame_rate_hz=frame_rate, camera_model=camera, exposure_fraction=exposure)
    # the SADM line k f_mu of the mirror case, f_mu = mu w_SA N_red / alpha_full (harmonics_hz)
    f_mu = budget.fsm_mu * abs(sadm.omega_sa_deg_s) * budget.fsm_n_red / sadm.alpha_full_deg
    f_line = harmonics_hz(budget.fsm_mu, budget.fsm_n_red, sadm.omega_sa_deg_s, sadm.alpha_full_deg,
                          LINE_HARMONICS * f_mu * (1.0 + 1e-9))
    lines = tuple(float(f) for f in f_line[:LINE_HARMONICS])
    rejection = tuple(tuple(line_rejection(d, lines)) for d in designs)
    corrections: tuple = ()
    case_info = None
    if not options.designs_only:
        from mbs_jitter.budget.closed_loop import simulate_case
        from mbs_jitter.budget.sources import simulate_case_with_sources, source_selection
        from mbs_jitter.scenario import build_spacecraft

        stage("budget case")
        select = source_selection(scenario, None)  # every source of the scenario with the SADM, as the budget
        if select is None:
            case = simulate_case(build_spacecraft(scenario), sadm, aocs, budget, mu=budget.fsm_mu,
                                 n_red=budget.fsm_n_red)
        else:
            case = simulate_case_with_sources(scenario, sadm, aocs, budget, mu=budget.fsm_mu, n_red=budget.fsm_n_red,
                                              select=select)
        stage("mirror loops")
        corrections = correct_line_of_sight(
            case.t_s, case.att_rad, designs=designs, ape_requirement_rad=budget.ape_requirement_rad,
            rpe_requirement_rad=budget.rpe_requirement_rad, window_s=budget.window_s, convention=budget.convention,
            switch_on_s=on, switch_on_name="--switch-on-s")
        case_info = FsmCase(
            scenario=str(scenario.source), tables_absent_reference_used=tuple(scenario.absent_tables()),
            mu=budget.fsm_mu, n_red=budget.fsm_n_red, duration_s=budget.duration_s, switch_on_s=on,
            statistics_from_s=on + LOOP_SETTLE_S, window_s=budget.window_s, convention=budget.convention,
            ape_requirement_rad=budget.ape_requirement_rad, rpe_requirement_rad=budget.rpe_requirement_rad,
            rpe_open_max_rad=corrections[0].rpe_open_max_rad if corrections else None,
            case_rpe_max_rad=dict(case.rpe_max_rad), wall_s=case.wall_s,
            assumptions={k: v for k, v in case.assumptions.items() if k != "spacecraft_assumptions"})
    figures: tuple[str, ...] = ()
    if options.plot_dir is not None:
        stage("figures")
        from mbs_jitter.fsm.report import write_report

        figures = write_report(options.plot_dir, designs, corrections, budget)
    return FsmResult(designs=tuple(designs), corrections=tuple(corrections), mirror=params, requirements=req,
                     case=case_info, figures=figures, line_frequencies_hz=lines, line_rejection=rejection)


@dataclass(frozen=True)
class IdentifyOptions:
    """Options of :func:`run_identify`.

    Attributes
    ----------
    poles : number of poles, 1 to 10; zeros : number of zeros, 0 to ``poles``.
    delay_s : known input delay, s, >= 0.
    estimate_delay : estimate the input delay.
    intersample : input between samples, ``"zoh"`` or ``"foh"``.
    """

    poles: int
    zeros: int
    delay_s: float = 0.0
    estimate_delay: bool = False
    intersample: str = "zoh"

    def __post_init__(self) -> None:
        check_number("--poles", self.poles, low=1, high=10, integer=True)
        check_number("--zeros", self.zeros, low=0, high=self.poles, integer=True)
        check_number("--delay-s", self.delay_s, low=0.0, unit="s")
        check_choice("--intersample", self.intersample, ("zoh", "foh"))


@dataclass(frozen=True)
class IdentifyResult(JobResult):
    """What :func:`run_identify` estimated.

    Attributes
    ----------
    file : the CSV file read; samples : its number of rows.
    poles, zeros : the model orders.
    estimate : the SRIVC estimate (:class:`~mbs_jitter.fsm.ident.TfEstimate`).
    fsm_parameters : with 3 poles and no zero, the Eq. (15) parameters
        (:class:`~mbs_jitter.fsm.ident.FsmParameterEstimate`), or why not (str); else None.
    """

    file: str
    samples: int
    poles: int
    zeros: int
    estimate: Any
    fsm_parameters: Any = None

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``mbs-jitter fsm-identify --json``."""
        out: dict[str, Any] = {"file": self.file, "samples": self.samples, "estimate": self.estimate.to_dict()}
        if self.fsm_parameters is not None:
            fp = self.fsm_parameters
            out["fsm_parameters"] = fp if isinstance(fp, str) else fp.to_dict()
        return to_jsonable(out)


def run_identify(data: Path, options: IdentifyOptions) -> IdentifyResult:
    """SRIVC estimate of a continuous-time transfer function from the (time, input, output) CSV ``data``.

    Raises
    ------
    mbs_jitter.fsm.bench.CsvFormatError
        A malformed file (names the file and the line).
    mbs_jitter.fsm.ident.IdentificationError
        An estimate that fails.
    """
    from mbs_jitter.fsm.bench import read_io_csv
    from mbs_jitter.fsm.ident import IdentificationError, fsm_parameters_from_estimate, srivc

    io = read_io_csv(data)
    try:
        est = srivc(io.t_s, io.u, io.y, options.poles, options.zeros, delay_s=options.delay_s,
                    estimate_delay=options.estimate_delay, intersample=options.intersample)
    except IdentificationError as exc:   # the data's fault: the message names the file
        raise IdentificationError(f"{data}: {exc}") from None
    phys: Any = None
    if options.poles == 3 and options.zeros == 0:
        try:
            phys = fsm_parameters_from_estimate(est, source=f"SRIVC on {data}")
        except IdentificationError as exc:
            phys = f"not of the form of Eq. (15): {exc}"
    return IdentifyResult(file=str(data), samples=int(io.t_s.size), poles=options.poles, zeros=options.zeros,
                          estimate=est, fsm_parameters=phys)
