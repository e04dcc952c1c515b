"""The ``lft`` job: one LFT over every tilt and the uncertain parameters, and its robustness verdict.

:func:`run_lft` builds the LFT of a scenario's spacecraft, checks it against the direct
builder, bounds mu of the PD attitude loop (lower bound from a destabilising perturbation
checked on the system, upper bound from the D-G scalings, the LMI where needed, on a grid
refined around the peaks), finds the worst tilt for the stability margin and for the
RPE-weighted drive torque -> line-of-sight gain, and simulates that worst case in the time
domain with the budget beside the nominal spacecraft. The figure files asked for (``plot``,
``mu_plot``: checked when the options are made, before the LFT's minutes) are written at the end
(:func:`mbs_jitter.lft.report.write_report`).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from mbs_io import to_jsonable
from mbs_jitter.config.limits import MAX_CASE_DURATION_S
from mbs_jitter.jobs._base import JobResult, OptionError, check_choice, check_number

__all__ = ["LftOptions", "LftReport", "TimeDomainCheck", "run_lft"]


@dataclass(frozen=True)
class LftOptions:
    """Options of :func:`run_lft` (names of the command's options in the messages).

    Attributes
    ----------
    n_freq : initial points of the mu sweep's grid (``--n-freq``), refined around each peak.
    mu_modes : modes per appendage in the mu sweep (``--mu-modes``).
    refine_levels : bisections of the grid around each local maximum (``--refine``).
    max_lmi_solves : SDP solves allowed in the sweep (``--lmi-solves``; 0: the descent only).
    solver : SDP solver of the LMI (``--solver``): SCS or CLARABEL.
    lmi_max_unknowns : the LMI is solved only when the sum of the squared repetitions is at most
        this (``--lmi-max-size``; the reference loop's is 1280: minutes per solve).
    bnb_boxes : sub-boxes allowed per grid point to the branch and bound over the parameter box, at
        the points whose bound is still above the target (``--bnb-boxes``; 0: not run).
        On by default: it is what proves the upper bound on a loop of the reference case's size.
    bnb_time_s : wall time allowed per grid point to the branch and bound, s (``--bnb-time-s``; 0: no limit).
    bnb_workers : processes of the branch and bound (``--bnb-workers``; 0: one per core).
    n_tilts : tilts of the worst-tilt searches over [-180, 180] deg (``--tilts``).
    time_domain : simulate the worst pointing case with the budget (``--time-domain/--no-time-domain``).
    duration_s, settle_s : length of that simulation and the transient left out, s
        (``--duration-s``, ``--settle-s``).
    envelope : compute the singular-value envelope over tilt and uncertainty (for ``--plot``).
    seed : random generator seed (``--seed``).
    plot : PNG file of that envelope (``--plot``; implies ``envelope``), or None.
    mu_plot : PNG file of the mu bounds over frequency (``--mu-plot``), or None.
    """

    n_freq: int = 60
    mu_modes: int = 4
    refine_levels: int = 3
    max_lmi_solves: int = 10
    solver: str = "SCS"
    lmi_max_unknowns: int = 400
    bnb_boxes: int = 20000
    bnb_time_s: float = 300.0
    bnb_workers: int = 0
    n_tilts: int = 13
    time_domain: bool = True
    duration_s: float = 110.0
    settle_s: float = 100.0
    envelope: bool = False
    seed: int = 0
    plot: Path | None = None
    mu_plot: Path | None = None

    def __post_init__(self) -> None:
        # a coarse grid misses the narrow peaks of lightly damped modes: its bound is no guarantee
        check_number("--n-freq", self.n_freq, low=20, high=2000, integer=True)
        check_number("--mu-modes", self.mu_modes, low=1, high=200, integer=True)
        check_number("--refine", self.refine_levels, low=0, high=12, integer=True)
        check_number("--lmi-solves", self.max_lmi_solves, low=0, high=1000, integer=True)
        check_choice("--solver", self.solver, ("SCS", "CLARABEL"))
        check_number("--lmi-max-size", self.lmi_max_unknowns, low=0, high=1e6, integer=True)
        check_number("--bnb-boxes", self.bnb_boxes, low=0, high=1e7, integer=True)
        check_number("--bnb-time-s", self.bnb_time_s, low=0.0, high=1e5, unit="s")
        check_number("--bnb-workers", self.bnb_workers, low=0, high=256, integer=True)
        check_number("--tilts", self.n_tilts, low=3, high=721, integer=True)
        check_number("--duration-s", self.duration_s, low=0.0, high=MAX_CASE_DURATION_S, low_open=True, unit="s")
        check_number("--settle-s", self.settle_s, low=0.0, high=MAX_CASE_DURATION_S, unit="s")
        check_number("--seed", self.seed, low=0, integer=True)
        if self.time_domain and self.settle_s >= self.duration_s:
            raise OptionError("--settle-s", self.settle_s, f"below --duration-s ({self.duration_s:g} s)")
        from mbs_io import check_output

        for name, option in (("plot", "--plot"), ("mu_plot", "--mu-plot")):
            if getattr(self, name) is not None:   # the files checked before the LFT's minutes
                check_output(getattr(self, name), kind="file", option=option)
                object.__setattr__(self, name, Path(getattr(self, name)))
        if self.plot is not None:
            object.__setattr__(self, "envelope", True)


@dataclass(frozen=True)
class TimeDomainCheck(JobResult):
    """The worst pointing case of the LFT simulated with the budget, beside the nominal spacecraft.

    Attributes
    ----------
    parameters : the physical parameter values of the worst case (tilt as ``tau``).
    tilt_deg : the worst case's tilt, deg.
    mu, n_red : the SADM case simulated.
    duration_s, settle_s : simulation length and transient left out, s.
    ape_max_rad, rpe_max_rad : per spacecraft (``nominal``, ``lft_worst_case``), per axis, rad.
    rpe_requirement_rad : the budget's RPE requirement, rad.
    rpe_ok : per spacecraft, the largest RPE within the requirement.
    wall_s : time of the two runs, s.
    """

    parameters: dict[str, float]
    tilt_deg: float
    mu: int
    n_red: float
    duration_s: float
    settle_s: float
    ape_max_rad: dict[str, dict[str, float]]
    rpe_max_rad: dict[str, dict[str, float]]
    rpe_requirement_rad: float
    rpe_ok: dict[str, bool]
    wall_s: float


@dataclass(frozen=True)
class LftReport(JobResult):
    """What :func:`run_lft` found.

    Attributes
    ----------
    name : the spacecraft's name.
    study : the LFT study (:class:`mbs_jitter.lft.study.LFTStudy`): repetitions, check, mu
        bounds, margins, worst tilts.
    time_domain : the worst case in the time domain, or None when not asked.
    envelope : the singular-value envelope (when asked), for the figure.
    figures : the PNG files written (``options.plot``, ``options.mu_plot``); not in :meth:`to_dict`.
    """

    name: str
    study: Any
    time_domain: TimeDomainCheck | None = None
    envelope: dict | None = None
    figures: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """Today's ``lft --json`` keys, and ``time_domain``."""
        out = self.study.to_dict()
        out["name"] = self.name
        out["time_domain"] = self.time_domain.to_dict() if self.time_domain is not None else None
        return to_jsonable(out)


def run_lft(scenario, options: LftOptions = LftOptions(), *,
            progress: Callable[[str], None] | None = None) -> LftReport:
    """Build, check and analyse the LFT of ``scenario`` (a :class:`mbs_jitter.scenario.Scenario`).

    Parameters
    ----------
    scenario : the validated scenario, with an ``[uncertainty]`` table.
    options : :class:`LftOptions` (the figure files to write among them).
    progress : called with a line of text as each stage ends, or None.

    Returns
    -------
    LftReport

    Raises
    ------
    mbs_jitter.errors.ScenarioError
        The scenario has no ``[uncertainty]`` table (which parameters the LFT carries).
    OptionError
        ``--settle-s`` plus the ``[budget]`` RPE window not below ``--duration-s`` (with the time domain).
    mbs_io.OutputWriteError
        A figure file that cannot be written.
    """
    import numpy as np

    from mbs_jitter.aocs import PDAttitudeControl
    from mbs_jitter.errors import ScenarioError
    from mbs_jitter.lft.study import envelope, run_lft_study
    from mbs_jitter.jobs.model import model_spacecraft

    if scenario.uncertainty is None:
        raise ScenarioError(f"{scenario.source}: the scenario has no [uncertainty] table "
                            "(which parameters the LFT carries)")
    say = progress or (lambda m: None)
    sadm, aocs, budget = scenario.tables()
    if options.time_domain and options.settle_s + budget.window_s >= options.duration_s:  # before the LFT's minutes
        raise OptionError("--settle-s", options.settle_s, f"below --duration-s less the RPE window, "
                          f"{options.duration_s - budget.window_s:g} s ([budget] window_s = {budget.window_s:g} s)")
    sc = model_spacecraft(scenario)  # the wheels' bias momentum on the hub, as the model and the budget
    study, L = run_lft_study(sc, scenario.uncertainty, PDAttitudeControl.from_config(aocs), n_freq=options.n_freq,
                             mu_modes=options.mu_modes, seed=options.seed, refine_levels=options.refine_levels,
                             max_lmi_solves=options.max_lmi_solves, solver=options.solver,
                             n_tilts=options.n_tilts, window_s=budget.window_s,
                             lmi_max_unknowns=options.lmi_max_unknowns, bnb_max_boxes=options.bnb_boxes,
                             bnb_time_s=options.bnb_time_s or None,
                             bnb_workers=options.bnb_workers or (os.cpu_count() or 1), progress=say)
    env = None
    if options.envelope:
        env = envelope(L, ["T_x", "T_y", "T_z"], ["att_x", "att_y", "att_z"],
                       np.logspace(np.log10(2 * np.pi * 1e-2), np.log10(2 * np.pi * 100), 300))
        say("envelope over tilt and uncertainty")
    td = None
    if options.time_domain and sc.joints:
        from mbs_jitter.budget.closed_loop import simulate_case

        t0 = time.perf_counter()
        wp = study.worst_pointing
        b = budget.with_updates(duration_s=float(options.duration_s), settle_s=float(options.settle_s))
        ape, rpe = {}, {}
        for label, craft in (("nominal", sc), ("lft_worst_case", L.build(wp.values))):
            case = simulate_case(craft, sadm, aocs, b, mu=sadm.mu, n_red=sadm.n_red)
            ape[label] = {a: float(case.ape_max_rad[a]) for a in "xyz"}
            rpe[label] = {a: float(case.rpe_max_rad[a]) for a in "xyz"}
            say(f"time domain: {label}")
        td = TimeDomainCheck(dict(wp.values), wp.worst_tilt_deg, int(sadm.mu), float(sadm.n_red),
                             float(options.duration_s), float(options.settle_s), ape, rpe,
                             float(budget.rpe_requirement_rad),
                             {k: max(v.values()) <= budget.rpe_requirement_rad for k, v in rpe.items()},
                             time.perf_counter() - t0)
    report = LftReport(sc.name, study, td, env)
    if options.plot is None and options.mu_plot is None:
        return report
    from dataclasses import replace

    from mbs_jitter.lft.report import write_report

    written = write_report(report, plot=options.plot, mu_plot=options.mu_plot, mu_modes=options.mu_modes)
    return replace(report, figures=tuple(written))
