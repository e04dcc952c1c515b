"""The reference case's calibration to the paper's findings (``mbs-jitter calibrate --paper``).

The varied values of :data:`~mbs_jitter.budget.calibrate.parameters.PARAMETERS` are searched
over :data:`PAPER_GRID` for the paper's findings (the objective,
:mod:`mbs_jitter.budget.calibrate.findings`) in three stages affordable on two cores:

1. ``screen``: every grid point (:data:`PAPER_GRID`) in the frequency domain
   (:mod:`mbs_jitter.budget.screen`: the drive's lines through the linear model, an RPE bound
   per case on the "all" convention), seconds per point;
2. ``short``: the best screened points simulated in the time domain on the decisive cases
   (mu = 2, 4, 8 at N_red = 180, mu = 64 at N_red = 160) for a shortened record;
3. ``full``: the chosen point on every case of the paper (mu = 1 ... 64 at N_red = 180 and
   mu = 64 at N_red = 160) over the budget table's full record (1000 s after 100 s).

In the first two stages a pass/fail finding counts only with the margin :data:`SEARCH_MARGIN`
(a short record's maximum is below the 1000 s one). The choice: the most findings, then the
smallest residual (:func:`~mbs_jitter.budget.calibrate.findings.evaluate_findings`), then the
largest margin. The record (:class:`PaperCalibration`) keeps every trial, the objective and the
residuals; the committed one is ``mbs_jitter/data/calibration/paper.json`` and the reference
scenario's values are its chosen point (a test checks it). :data:`NOT_REACHABLE` says why a
finding the chosen point misses cannot be reached within the ranges.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from mbs_jitter.budget.calibrate.findings import (FINDINGS, PAPER_CASES, CaseFigures, Finding, FindingResult,
                                                  Objective, evaluate_findings, objective)
from mbs_jitter.budget.calibrate.parameters import PARAMETERS, Parameter, apply_values, parameter
from mbs_jitter.scenario import Scenario

__all__ = ["PAPER_GRID", "DECISIVE_SHORT", "SEARCH_MARGIN", "screen_point", "PaperCaseTask", "PaperTrial",
           "NOT_REACHABLE", "PaperCalibration", "calibrate_paper"]

#: values searched per varied parameter (each inside its range)
PAPER_GRID: dict[str, tuple[float, ...]] = {
    "sadm.k_gear_N_m_per_rad": (1.0e3, 1.5e3, 2.0e3, 5.0e3, 1.0e4),
    "hub.j_yy_kg_m2": (4000.0, 6000.0, 8000.0),
    "antenna.boom_length_m": (1.0, 1.5),
    "antenna.boom_outer_diameter_m": (0.05, 0.08),
}

#: the cases the short time-domain stage simulates
DECISIVE_SHORT: tuple[tuple[int, float], ...] = ((2, 180.0), (4, 180.0), (8, 180.0), (64, 160.0))
#: in the screen and short stages a pass (fail) counts only below (above) the requirement divided (multiplied) by this
SEARCH_MARGIN = 1.2


def screen_point(scenario: Scenario, values: Mapping[str, float],
                 cases: tuple[tuple[int, float], ...] = PAPER_CASES) -> tuple[CaseFigures, ...]:
    """The frequency-domain RPE bound of ``cases`` at ``values`` (:func:`mbs_jitter.budget.screen.screen_rpe`).

    Parameters
    ----------
    scenario : the validated scenario; values : the parameters to apply (:func:`apply_values`).
    cases : (mu, N_red) of the cases.

    Returns
    -------
    tuple of CaseFigures, one a case (``ape_rad`` None: the screen does not bound the APE).
    """
    from mbs_jitter.budget.screen import drive_model, screen_rpe
    from mbs_jitter.scenario import build_spacecraft

    sc = apply_values(scenario, values)
    sadm, _, budget = sc.tables()
    model = drive_model(build_spacecraft(sc), sadm)
    return tuple(CaseFigures(m, n, screen_rpe(model, sadm, m, n, budget.window_s), None, "screen") for m, n in cases)


@dataclass(frozen=True)
class PaperCaseTask:
    """Picklable task: ``(kind, values, mu, n_red)`` -> figures; kind ``"screen"`` (all cases) or ``"time"``."""

    scenario: Scenario
    duration_s: float
    settle_s: float

    def __call__(self, item: tuple[str, Mapping[str, float], int, float]):
        from mbs_jitter.budget.closed_loop import simulate_case
        from mbs_jitter.scenario import build_spacecraft

        kind, values, mu, n_red = item
        if kind == "screen":
            return screen_point(self.scenario, values)
        sc = apply_values(self.scenario, values)
        sadm, aocs, budget = sc.tables()
        budget = budget.with_updates(duration_s=self.duration_s, settle_s=self.settle_s)
        case = simulate_case(build_spacecraft(sc), sadm, aocs, budget, mu=mu, n_red=n_red)
        return CaseFigures(mu, float(n_red), case.rpe_max_rad, case.ape_max_rad,
                           f"time domain, {self.duration_s:g} s after {self.settle_s:g} s, {budget.convention}")


@dataclass(frozen=True)
class PaperTrial:
    """One point of the search and what one stage gave there.

    Attributes
    ----------
    stage : ``"screen"``, ``"short"`` or ``"full"``; values : the varied parameters.
    cases : the figures; findings : each finding on them; objective : the score.
    """

    stage: str
    values: Mapping[str, float]
    cases: tuple[CaseFigures, ...]
    findings: tuple[FindingResult, ...]
    objective: Objective

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", MappingProxyType(dict(self.values)))

    def to_dict(self) -> dict[str, Any]:
        """The trial as JSON data."""
        return {"stage": self.stage, "values": dict(self.values), "objective": self.objective.to_dict(),
                "findings": [f.to_dict() for f in self.findings], "cases": [c.to_dict() for c in self.cases]}


#: why a finding the reference case does not reproduce cannot be, within the ranges (the record's words)
NOT_REACHABLE = {
    "rpe_y_n160_mu64": (
        "At N_red = 160 and mu = 64 the drive's lines are the 43.0 Hz micro-step staircase (steps of "
        "alpha_full / (mu N_red) = 1.7e-6 rad on the output, fundamental 5.4e-7 rad), the detent line at the "
        "full-step frequency 0.672 Hz (K_D / (p K_t I_peak N_red) = 2.2e-6 rad) and its harmonics. Through the "
        "linear model the 43 Hz line gives 0.03 nrad on y: 37 nrad there needs about 9 N m at 43 Hz on a "
        "4000 kg m^2 hub (theta = T / (J (2 pi f)^2)), a thousand times what the gearbox spring passes, and a "
        "structural mode at 43 Hz (zeta 0.005) amplifies the hub's response by at most its modal inertia over "
        "the hub's times 1 / (2 zeta), about 1 for the antenna or a wing mode. The rotor's own mode on the field "
        "stiffness (179 Hz) would need 15 times the rotor inertia to sit at 43 Hz and a rotor swing beyond a "
        "full step to give the torque. The detent line reaches 37 nrad only with the drive's torsion mode just "
        "below 0.672 Hz (0.62 to 0.66 Hz, where N_red = 180's 0.756 Hz line stays lower), i.e. a torsional "
        "stiffness of about 2.3e2 N m/rad on the 13.5 kg m^2 array: below any gearbox in the range and below "
        "the wing's own torsion. "
        "Probed after the search (the record's probes: the drive's measured lines, then each point 200 s after "
        "100 s on the 'all' convention). The measured lines at N_red = 160, mu = 64 (rigid-load SADM run) are the "
        "full-step harmonics 0.672 Hz (2.2e-6 rad on the output), 1.344 Hz (1.4e-7 rad), 2.016 Hz (1.3e-8 rad) "
        "and 2.688 Hz (6.7e-9 rad); the electrical harmonics between them (k x 0.168 Hz) stay below 8e-9 rad. "
        "Through the linear model they bound the RPE on y at 13.5 nrad (11.2 simulated), 9.2 nrad of it from the "
        "1.344 Hz line on the drive's torsion mode (1.315 Hz, damping 0.8 %), which N_red = 180's lines miss "
        "(0.756, 1.512 Hz). Alone a line gives 37 nrad with |H_y| = 37 nrad / (u w) of 0.63 at 1.344 Hz, 4.6 at "
        "2.016 Hz (the hub turning 4.6 times the commanded output angle) and more beyond; outside 1.2 to 1.6 Hz "
        "(the drive's torsion mode) |H_y| stays below 0.04 from 0.3 to 10 Hz (0.014 above 1.6 Hz), so only "
        "the drive's torsion mode on the 0.672 or 1.344 Hz "
        "line can. (i) That mode on 1.344 Hz (K_Gear 1020, 1040, 1060 N m/rad; the wing's torsion in series, or "
        "J_Gear, moves it the same way): 12.9, 13.9, 13.8 nrad simulated against a linear peak of 24.8 nrad: the "
        "gearbox's Coulomb friction (0.2 N m, a thousand times the line's torque K_Gear u) keeps the joint's rate "
        "oscillation below the array's sliding speed (7.3e-5 rad/s) and the hub's rate below 2 J_SA / J_y times "
        "it. With the range's least damping (B_dynGear 0.5 N m s/rad) 16.6 nrad; with the detent at the range's "
        "top as well (K_D 0.05 N m, the full-step lines x 2.5) 28.3 nrad, but N_red = 180, mu = 4 then gives "
        "33.2 nrad (the retained case fails); with J_yy 3000 kg m^2 as well 37.5 nrad, against 43.8 at mu = 4 "
        "and 25.7, 25.8 nrad at mu = 8, 64 (N_red = 180). These scale together as 1 / J_y: the hub cannot "
        "separate them, and the paper's pattern needs RPE(160, 64) / RPE(180, 4) >= 33.7 / 25 = 1.35 where the "
        "probes give 0.52 (the chosen point) to 0.86 (1.14 with the antenna's absorber of (ii)). (ii) An "
        "antenna mode on the 1.344 Hz line (2.0 m arm, 40 mm "
        "tube, the range's ends: cantilever 1.305 and 1.337 Hz) absorbs the hub's motion there instead (the "
        "appendage's apparent inertia grows at its cantilever frequency): 6.4 nrad simulated (6.9 linear). Used "
        "that way on the 1/4 fundamental 3.024 Hz (1.45 m, 50 mm, with the 37.5 nrad point) it lowers mu = 4 to "
        "32.3 nrad and keeps 36.9 nrad at N_red = 160, but mu = 8 and 64 stay at 25.3 and 25.3 nrad: the "
        "detent's 0.756 Hz line, raised with N_red = 160's, fails them. (iii) The wing's bending modes (0.55 and "
        "1.01 Hz cantilever) turn the hub about x_b and z_b, not y_b (the wing lies along y_b); its torsion acts "
        "through the drive's mode of (i). So no point measured reproduces this finding with the others: the "
        "record's chosen point is the nearest that keeps every other finding (its residual says by how much), "
        "and the nearest at 37 nrad misses the RPE from 1/4 on by 29 % at mu = 4 and 1 % at mu = 8 and 64 "
        "(200 s). Not searched further: a "
        "closer point would need four values tuned together at their range ends (the drive's mode within 1 % "
        "of a line, the antenna's within 0.5 % of another, the detent and the gear damping at the ends)."),
}


@dataclass(frozen=True)
class PaperCalibration:
    """The record of :func:`calibrate_paper` (keys of ``mbs-jitter calibrate --paper --json``).

    Attributes
    ----------
    parameters : :data:`PARAMETERS`; grid : :data:`PAPER_GRID` as searched; findings : :data:`FINDINGS`.
    short_s, settle_s, full_s : records of the short and full stages, s (settling the same).
    trials : every trial of every stage; chosen : the varied parameters' chosen values.
    verification : the full stage's trial (None if it did not run).
    met, not_met : finding names at the chosen point (full stage); why_not : finding -> the reason.
    convention : the RPE convention of the time-domain stages.
    failed : ``"<stage> <values> <case>: <error>"``; interrupted : stopped early; wall_s : per stage and total, s.
    """

    parameters: tuple[Parameter, ...]
    grid: Mapping[str, tuple[float, ...]]
    findings: tuple[Finding, ...]
    short_s: float
    settle_s: float
    full_s: float
    convention: str
    trials: tuple[PaperTrial, ...]
    chosen: Mapping[str, float]
    verification: PaperTrial | None
    met: tuple[str, ...]
    not_met: tuple[str, ...]
    why_not: Mapping[str, str]
    failed: tuple[str, ...]
    interrupted: bool
    wall_s: Mapping[str, float]

    def to_dict(self) -> dict[str, Any]:
        """The record as JSON data."""
        return {
            "objective": ("the paper's findings (section 3, Fig. 13) on the budget's default convention: most "
                          "findings met, then smallest residual, then largest margin; screen and short stages "
                          f"count a pass or fail only with a factor {SEARCH_MARGIN} to the requirement"),
            "regenerate": ("mbs-jitter calibrate --paper --duration-s 200 --record "
                           "mbs_jitter/data/calibration/paper.json"),
            "parameters": [p.to_dict() for p in self.parameters],
            "grid": {k: list(v) for k, v in self.grid.items()},
            "findings": [f.to_dict() for f in self.findings],
            "short_s": self.short_s, "settle_s": self.settle_s, "full_s": self.full_s,
            "convention": self.convention,
            "chosen": dict(self.chosen),
            "verification": None if self.verification is None else self.verification.to_dict(),
            "met": list(self.met), "not_met": list(self.not_met), "why_not": dict(self.why_not),
            "trials": [t.to_dict() for t in self.trials],
            "failed": list(self.failed), "interrupted": self.interrupted, "wall_s": dict(self.wall_s),
        }


def _grid_points(grid: Mapping[str, tuple[float, ...]]) -> list[dict[str, float]]:
    for name, vals in grid.items():
        p = parameter(name)
        if not p.varied:
            raise ValueError(f"calibration parameter {name} is not varied (why: {p.why_fixed})")
        bad = [v for v in vals if not p.low <= float(v) <= p.high]
        if bad or not vals:
            raise ValueError(f"grid of {name}: values {list(vals)} must be given and lie in [{p.low}, {p.high}]")
    names = list(grid)
    return [dict(zip(names, (float(x) for x in combo))) for combo in itertools.product(*(grid[n] for n in names))]


def calibrate_paper(scenario: Scenario, *, grid: Mapping[str, tuple[float, ...]] | None = None, top: int = 3,
                    short_s: float = 200.0, settle_s: float = 100.0, full_s: float | None = None, workers: int = 2,
                    on_progress: Callable[[str, int, int], None] | None = None) -> PaperCalibration:
    """The reference case's calibration to the paper's findings (module docstring): screen, short, full.

    Parameters
    ----------
    scenario : the validated scenario the values are applied to (:func:`apply_values`).
    grid : values per varied parameter (default :data:`PAPER_GRID`).
    top : screened points simulated in the short stage.
    short_s, settle_s : record and settling of the short stage, s (settling also of the full stage).
    full_s : record of the full stage, s (default: the budget table's ``duration_s``).
    workers : worker processes (:func:`mbs_jitter.parallel.run_parallel`).
    on_progress : ``(stage, n_done, n_total)`` after each task.

    Returns
    -------
    PaperCalibration
    """
    from mbs_jitter.parallel import run_parallel

    grid = dict(PAPER_GRID if grid is None else {k: tuple(float(x) for x in v) for k, v in grid.items()})
    points = _grid_points(grid)
    _, _, budget = scenario.tables()
    full_s = float(budget.duration_s if full_s is None else full_s)
    if not (short_s > settle_s + budget.window_s and full_s > settle_s + budget.window_s):
        raise ValueError(f"short_s = {short_s} and full_s = {full_s} s must exceed settle_s + window_s = "
                         f"{settle_s + budget.window_s} s")
    if top < 1:
        raise ValueError(f"top = {top!r} must be >= 1")
    req = {"rpe_req_rad": budget.rpe_requirement_rad, "ape_req_rad": budget.ape_requirement_rad,
           "los_axes": budget.los_axes}
    trials: list[PaperTrial] = []
    failed: list[str] = []
    wall: dict[str, float] = {}
    interrupted = False

    def stage(name: str, task: PaperCaseTask, items: list) -> dict[int, Any]:
        nonlocal interrupted
        t0 = time.perf_counter()
        count = [0]

        def done(_outcome) -> None:
            count[0] += 1
            if on_progress is not None:
                on_progress(name, count[0], len(items))

        res = run_parallel(task, items, workers=workers, on_result=done, key_prefix=f"calibration-{name}")
        failed.extend(f"{name} {items[i][1]} mu={items[i][2]}, N_red={items[i][3]:g}: {o.error}"
                      for i, o in res.failed.items())
        interrupted = interrupted or res.interrupted
        wall[name] = time.perf_counter() - t0
        return dict(res.results)

    # 1. screen: every grid point in the frequency domain
    out = stage("screen", PaperCaseTask(scenario, short_s, settle_s), [("screen", p, 0, 0.0) for p in points])
    screened = []
    for i, p in enumerate(points):
        if i in out:
            figs = {(c.mu, c.n_red): c for c in out[i]}
            fr = evaluate_findings(figs, margin=SEARCH_MARGIN, **req)
            t = PaperTrial("screen", p, tuple(out[i]), fr, objective(fr))
            trials.append(t)
            screened.append(t)
    best = sorted(screened, key=lambda t: t.objective.key(), reverse=True)[:top]
    # 2. short time-domain runs of the decisive cases at the best screened points
    shorts = []
    if best and not interrupted:
        items = [("time", dict(t.values), m, n) for t in best for m, n in DECISIVE_SHORT]
        out = stage("short", PaperCaseTask(scenario, float(short_s), float(settle_s)), items)
        for k, t in enumerate(best):
            idx = range(k * len(DECISIVE_SHORT), (k + 1) * len(DECISIVE_SHORT))
            figs = {(out[i].mu, out[i].n_red): out[i] for i in idx if i in out}
            if len(figs) < len(DECISIVE_SHORT):
                continue
            fr = evaluate_findings(figs, margin=SEARCH_MARGIN, **req)
            s = PaperTrial("short", t.values, tuple(figs.values()), fr, objective(fr))
            trials.append(s)
            shorts.append(s)
    chosen_trial = max(shorts, key=lambda t: t.objective.key(), default=None)
    verification = None
    if chosen_trial is not None and not interrupted:
        items = [("time", dict(chosen_trial.values), m, n) for m, n in PAPER_CASES]
        out = stage("full", PaperCaseTask(scenario, full_s, float(settle_s)), items)
        figs = {(out[i].mu, out[i].n_red): out[i] for i in range(len(items)) if i in out}
        fr = evaluate_findings(figs, **req)
        verification = PaperTrial("full", chosen_trial.values, tuple(figs.values()), fr, objective(fr))
        trials.append(verification)
    chosen = dict(chosen_trial.values) if chosen_trial is not None else {}
    met = tuple(f.name for f in verification.findings if f.met) if verification else ()
    not_met = tuple(f.name for f in verification.findings if not f.met) if verification else ()
    wall["total"] = sum(wall.values())
    return PaperCalibration(
        parameters=PARAMETERS, grid=MappingProxyType(grid), findings=FINDINGS, short_s=float(short_s),
        settle_s=float(settle_s), full_s=full_s, convention=budget.convention, trials=tuple(trials),
        chosen=MappingProxyType(chosen), verification=verification, met=met, not_met=not_met,
        why_not=MappingProxyType({n: NOT_REACHABLE.get(n, "missed at the chosen point: see its residual")
                                  for n in not_met}),
        failed=tuple(failed), interrupted=interrupted, wall_s=MappingProxyType(wall))
