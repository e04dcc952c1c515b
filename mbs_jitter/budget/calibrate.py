"""Calibration of the reference case's assumed values (never the paper's) to the paper's findings.

Two searches share this module.

``calibrate_paper`` (``mbs-jitter calibrate --paper``) is the reference case's calibration: the
hub, the antenna, the wings, the drive train and the camera each have a stated, physically
plausible range (:data:`PARAMETERS`, with the basis of each range); the varied ones are searched
for the paper's findings (:data:`FINDINGS`, the objective :func:`evaluate_findings`) in three
stages affordable on two cores:

1. ``screen``: every grid point (:data:`PAPER_GRID`) in the frequency domain
   (:mod:`mbs_jitter.budget.screen`: the drive's lines through the linear model, an RPE bound
   per case on the "all" convention), seconds per point;
2. ``short``: the best screened points simulated in the time domain on the decisive cases
   (mu = 2, 4, 8 at N_red = 180, mu = 64 at N_red = 160) for a shortened record;
3. ``full``: the chosen point on every case of the paper (mu = 1 ... 64 at N_red = 180 and
   mu = 64 at N_red = 160) over the budget table's full record (1000 s after 100 s).

In the first two stages a pass/fail finding counts only with the margin :data:`SEARCH_MARGIN`
(a short record's maximum is below the 1000 s one). The choice: the most findings, then the
smallest residual (:func:`evaluate_findings`), then the largest margin. The record
(:class:`PaperCalibration`) keeps every trial, the objective and the residuals; the committed one
is ``mbs_jitter/data/calibration/paper.json`` and the reference scenario's values are its
chosen point (a test checks it).

``calibrate`` (``mbs-jitter calibrate``) is the earlier grid over the gearbox alone, on three
decisive cases (mu = 2 and 4 at N_red = 180, mu = 64 at N_red = 160):

- ``k_gear_N_m_per_rad``, the gearbox output stiffness: :data:`RANGES` (its reference is the
  reference case's value);
- ``b_dyn_gear_N_m_s_per_rad``, the gearbox viscous friction: 0.5 to 8 N m s/rad.

The search takes every combination, simulates the decisive cases (mu = 2 and 4 at N_red = 180,
mu = 64 at N_red = 160) for a shortened duration on the project's parallel engine
(:func:`mbs_jitter.parallel.run_parallel`, the validated scenario sent once), and keeps the
combination closest to the reference values (in log distance) that reproduces the most
findings. Everything is recorded; :func:`calibrated_scenario_text` writes the chosen values into
the scenario's ``[sadm]`` table with tomlkit (comments and layout kept).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from mbs_jitter.config.limits import MAX_FSM_FRAME_RATE_HZ
from mbs_jitter.scenario import Scenario

__all__ = ["RANGES", "TRIALS", "DECISIVE", "TrialCase", "Trial", "Calibration", "TrialTask", "calibrate",
           "check_trials", "calibrated_scenario_text"]

#: parameter -> (low, reference, high), the stated plausible ranges
RANGES = {"k_gear_N_m_per_rad": (1.0e3, 1.0e3, 5.0e4), "b_dyn_gear_N_m_s_per_rad": (0.5, 2.0, 8.0)}
#: values tried per parameter (inside RANGES)
TRIALS = {"k_gear_N_m_per_rad": (1.0e3, 2.0e3, 5.0e3, 1.0e4), "b_dyn_gear_N_m_s_per_rad": (0.5, 2.0, 8.0)}
#: the decisive cases (mu, N_red) and whether the paper finds the RPE met
DECISIVE = ((2, 180.0, False), (4, 180.0, True), (64, 160.0, False))


@dataclass(frozen=True)
class TrialCase:
    """One decisive case of a trial: its RPE maximum on y [rad] and whether the RPE is met."""

    mu: int
    n_red: float
    rpe_y_rad: float
    rpe_ok: bool

    def to_dict(self) -> dict[str, Any]:
        """The case as JSON data."""
        return {"mu": self.mu, "n_red": self.n_red, "rpe_y_rad": self.rpe_y_rad, "rpe_ok": self.rpe_ok}


@dataclass(frozen=True)
class Trial:
    """One combination of trial values and what it gave on the decisive cases."""

    values: Mapping[str, float]
    findings_reproduced: int
    of: int
    log_distance: float
    cases: tuple[TrialCase, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", MappingProxyType(dict(self.values)))

    def to_dict(self) -> dict[str, Any]:
        """The trial as JSON data."""
        return {"values": dict(self.values), "findings_reproduced": self.findings_reproduced, "of": self.of,
                "log_distance": self.log_distance, "cases": [c.to_dict() for c in self.cases]}


@dataclass(frozen=True)
class Calibration:
    """The calibration's record.

    Attributes
    ----------
    duration_s, settle_s : simulated time and settling per trial case, s.
    trials : every combination whose decisive cases all finished.
    chosen : the values kept; changed : parameter -> ``{"from", "to"}`` of those that differ from the reference.
    why : the reason, in words; remaining_mismatch : the findings the chosen values miss.
    failed : ``"<values> mu=.., N_red=..: <error>"`` of the trial cases that failed.
    interrupted : stopped early (Ctrl-C): the record holds the trials finished.
    wall_s : wall time, s.
    """

    duration_s: float
    settle_s: float
    trials: tuple[Trial, ...]
    chosen: Mapping[str, float]
    changed: Mapping[str, Mapping[str, float]]
    why: str
    remaining_mismatch: tuple[str, ...]
    failed: tuple[str, ...]
    interrupted: bool
    wall_s: float

    def to_dict(self) -> dict[str, Any]:
        """The record as JSON data (keys of ``mbs-jitter calibrate --json``)."""
        return {
            "ranges": {n: {"low": lo, "reference": r, "high": hi} for n, (lo, r, hi) in RANGES.items()},
            "decisive_cases": [{"mu": m, "n_red": n, "paper_rpe_met": w} for m, n, w in DECISIVE],
            "duration_s": self.duration_s,
            "settle_s": self.settle_s,
            "trials": [t.to_dict() for t in self.trials],
            "chosen": dict(self.chosen),
            "changed": {k: dict(v) for k, v in self.changed.items()},
            "why": self.why,
            "remaining_mismatch": list(self.remaining_mismatch),
            "failed": list(self.failed),
            "interrupted": self.interrupted,
            "wall_s": self.wall_s,
        }


@dataclass(frozen=True)
class TrialTask:
    """The picklable task of the search: ``(values, mu, n_red) -> TrialCase`` with the scenario bound."""

    scenario: Scenario
    duration_s: float
    settle_s: float

    def __call__(self, item: tuple[Mapping[str, float], int, float]) -> TrialCase:
        from mbs_jitter.budget.closed_loop import simulate_case
        from mbs_jitter.scenario import build_spacecraft

        updates, mu, n_red = item
        sadm, aocs, budget = self.scenario.tables()
        budget = budget.with_updates(duration_s=self.duration_s, settle_s=self.settle_s)
        case = simulate_case(build_spacecraft(self.scenario), sadm.with_updates(**updates), aocs, budget,
                             mu=mu, n_red=n_red)
        return TrialCase(mu, float(n_red), float(case.rpe_max_rad["y"]), case.ok("rpe", budget.los_axes))


def check_trials(trials: Mapping[str, tuple[float, ...]] | None) -> dict[str, tuple[float, ...]]:
    """The trial values (default :data:`TRIALS`), each parameter known, in its range, the reference among them.

    Parameters
    ----------
    trials : values per parameter, or None.

    Returns
    -------
    dict of parameter -> tuple of floats.

    Raises
    ------
    ValueError
        Naming the parameter, its range and the values given.
    """
    grid = {n: tuple(float(v) for v in vals) for n, vals in (TRIALS if trials is None else trials).items()}
    for n, vals in grid.items():
        if n not in RANGES:
            raise ValueError(f"calibration parameter {n!r} unknown (allowed: {sorted(RANGES)})")
        lo, ref, hi = RANGES[n]
        bad = [v for v in vals if not lo <= v <= hi]
        if bad or ref not in vals:
            raise ValueError(f"trials of {n!r} must lie in [{lo}, {hi}] and include the reference {ref}, got {list(vals)}")
    return grid


def _mismatch(trial: Trial) -> tuple[str, ...]:
    return tuple(f"mu={c.mu}, N_red={c.n_red:g}: RPE y {1e9 * c.rpe_y_rad:.3g} nrad, "
                 f"paper: {'met' if want else 'not met'}"
                 for c, (_, _, want) in zip(trial.cases, DECISIVE) if c.rpe_ok != want)


def calibrate(scenario: Scenario, *, duration_s: float = 300.0, settle_s: float = 100.0, workers: int = 2,
              trials: Mapping[str, tuple[float, ...]] | None = None,
              on_trial_done: Callable[[int, int], None] | None = None) -> Calibration:
    """Run the search on ``scenario``; returns the record (trials, chosen values, what changed and why, mismatch).

    Parameters
    ----------
    scenario : the validated scenario (its ``[sadm]`` table is the reference).
    duration_s, settle_s : simulated time and settling of each trial case, s.
    workers : worker processes.
    trials : values per parameter of :data:`RANGES` (default :data:`TRIALS`), checked by :func:`check_trials`.
    on_trial_done : progress, called ``(n_done, n_total)`` before the first trial case (0) and after each.

    Returns
    -------
    Calibration
    """
    from mbs_jitter.parallel import run_parallel

    if not (duration_s > settle_s + 1.0):
        raise ValueError(f"duration_s = {duration_s} must exceed settle_s + 1 = {settle_s + 1} s")
    grid = check_trials(trials)
    t0 = time.perf_counter()
    names = list(grid)
    combos = [dict(zip(names, v)) for v in itertools.product(*(grid[n] for n in names))]
    items = [(c, mu, n) for c in combos for mu, n, _ in DECISIVE]
    count = [0]

    def done(outcome) -> None:
        count[0] += 1
        if on_trial_done is not None:
            on_trial_done(count[0], len(items))

    if on_trial_done is not None:
        on_trial_done(0, len(items))
    res = run_parallel(TrialTask(scenario, float(duration_s), float(settle_s)), items, workers=workers,
                       on_result=done, key_prefix="calibration-trial")
    failed = tuple(f"{items[i][0]} mu={items[i][1]}, N_red={items[i][2]:g}: {o.error}" for i, o in res.failed.items())
    scored = []
    for k, c in enumerate(combos):
        idx = range(k * len(DECISIVE), (k + 1) * len(DECISIVE))
        if not all(i in res.results for i in idx):
            continue
        cases = tuple(res.results[i] for i in idx)
        hits = sum(1 for r, (_, _, want) in zip(cases, DECISIVE) if r.rpe_ok == want)
        dist = math.sqrt(sum(math.log(c[n] / RANGES[n][1]) ** 2 for n in names))
        scored.append(Trial(c, hits, len(DECISIVE), dist, cases))
    reference = {n: RANGES[n][1] for n in names}
    ref = next((t for t in scored if dict(t.values) == reference), None)
    best = max(scored, key=lambda t: (t.findings_reproduced, -t.log_distance), default=None)
    if ref is None:
        chosen, changed, mismatch = reference, {}, ()
        why = "the reference values' trial did not finish (interrupted or failed): nothing changed"
    elif best is None or best.findings_reproduced <= ref.findings_reproduced:
        chosen, changed, mismatch = reference, {}, _mismatch(ref)
        why = "no combination reproduces more findings than the reference values: nothing changed"
    else:
        chosen = dict(best.values)
        changed = {n: {"from": RANGES[n][1], "to": chosen[n]} for n in names if chosen[n] != RANGES[n][1]}
        mismatch = _mismatch(best)
        why = (f"reproduces {best.findings_reproduced} of {len(DECISIVE)} decisive findings against "
               f"{ref.findings_reproduced} with the reference values, closest to them among such combinations")
    return Calibration(duration_s=float(duration_s), settle_s=float(settle_s), trials=tuple(scored),
                       chosen=MappingProxyType(dict(chosen)),
                       changed=MappingProxyType({k: MappingProxyType(v) for k, v in changed.items()}),
                       why=why, remaining_mismatch=mismatch, failed=failed, interrupted=res.interrupted,
                       wall_s=time.perf_counter() - t0)


def calibrated_scenario_text(text: str, changes: Mapping[str, Mapping[str, float]]) -> str:
    """The scenario TOML ``text`` with the calibration's ``changes`` written into its ``[sadm]`` table.

    Edited with tomlkit: the comments and layout of the file are kept. A key already in the
    table gets its new value, a new key is added to it (a missing table is appended); each
    changed value carries a comment saying it was calibrated and from which reference value.

    Parameters
    ----------
    text : the scenario file's text.
    changes : parameter -> ``{"from": reference, "to": calibrated}``.

    Returns
    -------
    str, the calibrated file's text.
    """
    import tomlkit

    doc = tomlkit.parse(text)
    if "sadm" not in doc:
        doc.add(tomlkit.nl())
        doc.add("sadm", tomlkit.table())
    table = doc["sadm"]
    for key, change in changes.items():
        item = tomlkit.item(float(change["to"]))
        item.comment(f"calibrated (mbs-jitter calibrate), reference {float(change['from'])!r}")
        table[key] = item
    return tomlkit.dumps(doc)


# --------------------------------------------------------------------------------------------
# The reference case's calibration to the paper's findings (``mbs-jitter calibrate --paper``)
# --------------------------------------------------------------------------------------------

__all__ += ["Parameter", "PARAMETERS", "PAPER_GRID", "PAPER_CASES", "DECISIVE_SHORT", "Finding", "FINDINGS",
            "SEARCH_MARGIN", "CaseFigures", "FindingResult", "Objective", "PaperTrial", "PaperCalibration",
            "evaluate_findings", "objective", "apply_values", "screen_point", "PaperCaseTask", "calibrate_paper",
            "parameter"]

#: the paper's requirements (section 3): APE 180 urad, RPE 25 nrad over 100 ms
_PAPER_RPE_Y_N160_MU64_RAD = 37.42e-9


@dataclass(frozen=True)
class Parameter:
    """One assumed value of the reference case, its plausible range and why.

    Attributes
    ----------
    name : ``"<where>.<key>"``: ``hub.``, ``sadm.``, ``antenna.``, ``wing.`` (the structure tables
        of the appendages), ``fsm.`` (the mirror's camera).
    unit : SI unit.
    prior : the value before this calibration (``reference-case.md``); None for an option absent
        from the reference case (rigid hinges).
    low, high : the plausible range.
    varied : searched by :func:`calibrate_paper` (its values: :data:`PAPER_GRID`).
    basis : the range's basis (catalogue or literature class).
    why_fixed : for a parameter not varied, why.
    """

    name: str
    unit: str
    prior: float | None
    low: float
    high: float
    varied: bool
    basis: str
    why_fixed: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The parameter as JSON data."""
        return {"name": self.name, "unit": self.unit, "prior": self.prior, "low": self.low, "high": self.high,
                "varied": self.varied, "basis": self.basis, "why_fixed": self.why_fixed}


_FE = "each value is another finite-element model of the wing (about a minute of meshing on two busy cores)"

#: the assumed values of the reference case, each with its plausible range and basis
PARAMETERS: tuple[Parameter, ...] = (
    Parameter("hub.mass_kg", "kg", 2500.0, 1500.0, 4000.0, False,
              "dry hub of a GEO observation platform of the 2 to 4 t launch class (propellant, arrays and antenna "
              "apart)",
              "the hub's translation reaches the attitude only through the appendages' offsets: no finding "
              "depends on it to first order"),
    Parameter("hub.j_yy_kg_m2", "kg m^2", 4000.0, 2000.0, 10000.0, True,
              "hub inertia about the array axis y_b, J_xx and J_zz scaled with it (the hub's shape kept): a box "
              "of 1.5 to 4 t, 2 to 3 m across and 2.5 to 5 m along the boresight z_b, m (a^2 + c^2) / 12 = "
              "2e3 to 1e4 kg m^2 (more with a telescope on the hub)"),
    Parameter("antenna.boom_length_m", "m", 1.5, 0.8, 2.0, True,
              "arm of a 1.2 m reflector on the hub's +x face (deployable arms of GEO antennas, 1 to 2 m)"),
    Parameter("antenna.boom_outer_diameter_m", "m", 0.05, 0.04, 0.10, True,
              "aluminium tube arm, wall 2 mm (40 to 100 mm tubes, first mode a few Hz deployed)"),
    Parameter("antenna.reflector_mass_kg", "kg", 15.0, 8.0, 25.0, False,
              "1.2 m CFRP reflector with its feed support (areal mass 5 to 15 kg/m^2 with the support)",
              "the arm's length and tube set its modes; the reflector's mass moves them the same way"),
    Parameter("wing.panel_e_pa", "Pa", 10.4e9, 3.0e9, 12.0e9, False,
              "equivalent homogeneous modulus of a 25 mm honeycomb sandwich with 0.15 to 0.5 mm CFRP face "
              "sheets (bending stiffness 4e3 to 1.5e4 N m)",
              _FE + "; it moves the wing's bending modes with its torsion, whose drive mode the gearbox "
                    "stiffness in series sets"),
    Parameter("wing.yoke_outer_diameter_m", "m", 0.08, 0.04, 0.10, False,
              "CFRP yoke tube, wall 1.5 to 3 mm",
              _FE + "; a 50 mm x 1.5 mm yoke (probed) lowers the wing's first bending mode to 0.37 Hz and its "
                    "torsion drive mode only to 1.6 Hz with a 2e3 N m/rad gearbox"),
    Parameter("wing.hinge_stiffness_Nm_rad", "N m/rad", None, 1.0e3, 1.0e5, False,
              "latched panel hinges about their hinge lines, 1e3 to 1e5 N m/rad",
              "deployed and latched (rigid) in the reference case; the hinge lines are about x_a, not the "
              "drive's axis"),
    Parameter("wing.zeta", "-", 0.005, 0.002, 0.02, False,
              "structural damping of deployed arrays, 0.2 to 2 % of critical",
              "no finding is made true by a damping value: kept at 0.5 %"),
    Parameter("sadm.k_gear_N_m_per_rad", "N m/rad", 1.0e4, 1.0e3, 5.0e4, True,
              "output torsional stiffness of the drive train: strain-wave gears of sizes 8 to 32 in their "
              "low-torque range (order 1e3 to 5e4 N m/rad), in series with the output shaft and the root "
              "interface"),
    Parameter("sadm.b_dyn_gear_N_m_s_per_rad", "N m s/rad", 2.0, 0.5, 8.0, False,
              "viscous friction of a greased gear and its bearings on the output (damping ratio of the drive "
              "mode 0.2 to 3 %)",
              "the earlier gearbox grid (this module's calibrate) found it changes the RPE by 1 to 3 %"),
    Parameter("sadm.j_gear_kg_m2", "kg m^2", 0.05, 0.01, 0.5, False,
              "output shaft, flange and slip-ring rotor turning with the array",
              "0.4 % of the array's 13.5 kg m^2 on the drive axis: moves the drive mode by 0.2 %"),
    Parameter("sadm.b_st_gear_N_m", "N m", 0.2, 0.05, 0.5, False,
              "Coulomb friction of the gear, bearings and slip rings on the output",
              "the output turns one way at the commanded 0.0042 deg/s: a constant torque the attitude "
              "control holds"),
    Parameter("sadm.k_detent_N_m", "N m", 0.02, 0.005, 0.05, False,
              "detent torque of a permanent-magnet stepper, 1 to 8 % of its holding torque (0.625 N m here)",
              "sets the line at the full-step frequency, the same at every micro-step ratio"),
    Parameter("fsm.frame_rate_hz", "Hz", 10.0, 10.0, MAX_FSM_FRAME_RATE_HZ, False,
              "the paper's 10 frames/s camera; 100 to 1000 frames/s for a fine-guidance sensor",
              "the mirror's camera is a parameter of the realisable camera model (mbs_jitter.fsm), not of "
              "this search: its findings (1, 10 ms met, 20 ms not) are evaluated by the fsm command"),
    Parameter("fsm.exposure_fraction", "-", 1.0, 0.5, 1.0, False,
              "exposure as a fraction of the frame period (a CCD integrating the whole frame or half of it)",
              "as fsm.frame_rate_hz"),
)


def parameter(name: str) -> Parameter:
    """The entry of :data:`PARAMETERS` called ``name``.

    Parameters
    ----------
    name : ``"<where>.<key>"``.

    Returns
    -------
    Parameter

    Raises
    ------
    ValueError
        Naming the known parameters.
    """
    for p in PARAMETERS:
        if p.name == name:
            return p
    raise ValueError(f"calibration parameter {name!r} unknown (known: {[p.name for p in PARAMETERS]})")


#: values searched per varied parameter (each inside its range)
PAPER_GRID: dict[str, tuple[float, ...]] = {
    "sadm.k_gear_N_m_per_rad": (1.0e3, 1.5e3, 2.0e3, 5.0e3, 1.0e4),
    "hub.j_yy_kg_m2": (4000.0, 6000.0, 8000.0),
    "antenna.boom_length_m": (1.0, 1.5),
    "antenna.boom_outer_diameter_m": (0.05, 0.08),
}

#: every case of the paper's findings (mu, N_red)
PAPER_CASES: tuple[tuple[int, float], ...] = tuple((m, 180.0) for m in (1, 2, 4, 8, 16, 32, 64)) + ((64, 160.0),)
#: the cases the short time-domain stage simulates
DECISIVE_SHORT: tuple[tuple[int, float], ...] = ((2, 180.0), (4, 180.0), (8, 180.0), (64, 160.0))
#: in the screen and short stages a pass (fail) counts only below (above) the requirement divided (multiplied) by this
SEARCH_MARGIN = 1.2


@dataclass(frozen=True)
class Finding:
    """One finding of the paper the reference case should reproduce.

    Attributes
    ----------
    name : key; text : the finding in words; cases : the (mu, N_red) it is read on.
    kind : ``"rpe_fails"``, ``"rpe_met"``, ``"ape_met"``, ``"y_worst"`` or ``"rpe_y_value"``.
    """

    name: str
    text: str
    cases: tuple[tuple[int, float], ...]
    kind: str

    def to_dict(self) -> dict[str, Any]:
        """The finding as JSON data."""
        return {"name": self.name, "text": self.text, "cases": [list(c) for c in self.cases], "kind": self.kind}


_N180 = tuple(c for c in PAPER_CASES if c[1] == 180.0)
#: the paper's findings (section 3, Fig. 13), on the default convention of the budget
FINDINGS: tuple[Finding, ...] = (
    Finding("rpe_not_met_full_step", "RPE not met at full step (mu = 1, N_red = 180)", ((1, 180.0),), "rpe_fails"),
    Finding("rpe_not_met_half_step", "RPE not met at 1/2 micro-step (mu = 2, N_red = 180)", ((2, 180.0),),
            "rpe_fails"),
    Finding("rpe_met_from_quarter", "RPE met from 1/4 micro-step on (mu = 4 ... 64, N_red = 180)",
            tuple(c for c in _N180 if c[0] >= 4), "rpe_met"),
    Finding("ape_met_every_mode", "APE met by every stepping mode (N_red = 180)", _N180, "ape_met"),
    Finding("y_worst_axis", "y (the drive axis) the worst axis of the RPE (N_red = 180)", _N180, "y_worst"),
    Finding("rpe_y_n160_mu64", "N_red = 160, mu = 64: RPE on y 37.42 nrad within 10 % (not met)",
            ((64, 160.0),), "rpe_y_value"),
)


@dataclass(frozen=True)
class CaseFigures:
    """One case's figures for the objective: RPE and APE maxima per axis [rad] (APE None: not computed)."""

    mu: int
    n_red: float
    rpe_rad: Mapping[str, float]
    ape_rad: Mapping[str, float] | None
    source: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "rpe_rad", MappingProxyType({a: float(self.rpe_rad[a]) for a in "xyz"}))
        if self.ape_rad is not None:
            object.__setattr__(self, "ape_rad", MappingProxyType({a: float(self.ape_rad[a]) for a in "xyz"}))

    def to_dict(self) -> dict[str, Any]:
        """The case as JSON data."""
        return {"mu": self.mu, "n_red": self.n_red, "rpe_rad": dict(self.rpe_rad),
                "ape_rad": None if self.ape_rad is None else dict(self.ape_rad), "source": self.source}


@dataclass(frozen=True)
class FindingResult:
    """A finding evaluated on some cases.

    Attributes
    ----------
    name : the finding's key; evaluated : its cases (all or some) were there.
    met : the finding holds on the cases there (with the margin asked).
    residual : 0 when met; else by how much it is missed, sum over its cases of the log ratio
        to the threshold (for the 37.42 nrad finding: beyond the 10 % band).
    margin : for a met pass/fail finding, the smallest log ratio to the requirement; else None.
    cases : the cases used; detail : the figures in words.
    """

    name: str
    evaluated: bool
    met: bool
    residual: float
    margin: float | None
    cases: tuple[tuple[int, float], ...]
    detail: str

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON data."""
        return {"name": self.name, "evaluated": self.evaluated, "met": self.met, "residual": self.residual,
                "margin": self.margin, "cases": [list(c) for c in self.cases], "detail": self.detail}


def evaluate_findings(figures: Mapping[tuple[int, float], CaseFigures], *, rpe_req_rad: float, ape_req_rad: float,
                      los_axes: tuple[str, ...] = ("x", "y"), margin: float = 1.0,
                      findings: tuple[Finding, ...] = FINDINGS) -> tuple[FindingResult, ...]:
    """Each finding on the cases of ``figures`` there (a finding without any of its cases: not evaluated).

    Parameters
    ----------
    figures : (mu, N_red) -> the case's figures.
    rpe_req_rad, ape_req_rad : the requirements, rad.
    los_axes : the line-of-sight axes the requirements apply to.
    margin : a pass needs ``value <= req / margin``, a fail ``value >= req * margin`` (1: the bare requirement).
    findings : the findings (default :data:`FINDINGS`).

    Returns
    -------
    tuple of FindingResult, in the order of ``findings``.
    """
    if not margin >= 1.0:
        raise ValueError(f"margin = {margin!r} must be >= 1")
    lm = math.log(margin)
    out = []
    for fd in findings:
        cases = tuple(c for c in fd.cases if c in figures)
        if fd.kind == "ape_met":
            cases = tuple(c for c in cases if figures[c].ape_rad is not None)
        if not cases:
            out.append(FindingResult(fd.name, False, False, 0.0, None, (), "no case of this finding was computed"))
            continue
        res, logs, words = 0.0, [], []
        for c in cases:
            f = figures[c]
            rpe = max(f.rpe_rad[a] for a in los_axes)
            if fd.kind == "rpe_fails":
                r = math.log(rpe / rpe_req_rad)
                res += max(0.0, lm - r)
                logs.append(r)
                words.append(f"mu={c[0]}: RPE {1e9 * rpe:.3g} nrad")
            elif fd.kind == "rpe_met":
                r = math.log(rpe_req_rad / rpe)
                res += max(0.0, lm - r)
                logs.append(r)
                words.append(f"mu={c[0]}: RPE {1e9 * rpe:.3g} nrad")
            elif fd.kind == "ape_met":
                ape = max(f.ape_rad[a] for a in los_axes)
                r = math.log(ape_req_rad / ape)
                res += max(0.0, -r)
                logs.append(r)
                words.append(f"mu={c[0]}: APE {1e6 * ape:.3g} urad")
            elif fd.kind == "y_worst":
                other = max(f.rpe_rad["x"], f.rpe_rad["z"])
                r = math.log(f.rpe_rad["y"] / other) if other > 0.0 else math.inf
                res += max(0.0, -r)
                logs.append(r)
                words.append(f"mu={c[0]}: y/max(x, z) {math.exp(min(r, 50.0)):.3g}")
            elif fd.kind == "rpe_y_value":
                r = abs(math.log(f.rpe_rad["y"] / _PAPER_RPE_Y_N160_MU64_RAD))
                res += max(0.0, r - math.log(1.1))
                logs.append(math.log(1.1) - r)
                words.append(f"RPE y {1e9 * f.rpe_rad['y']:.4g} nrad (paper 37.42)")
            else:
                raise ValueError(f"finding {fd.name!r}: unknown kind {fd.kind!r}")
        met = res == 0.0 and all(x >= (lm if fd.kind in ("rpe_fails", "rpe_met") else 0.0) for x in logs)
        mg = min(logs) if met and fd.kind in ("rpe_fails", "rpe_met") else None
        out.append(FindingResult(fd.name, True, met, float(res), mg, cases, "; ".join(words)))
    return tuple(out)


@dataclass(frozen=True)
class Objective:
    """A trial's score: findings met (of those evaluated), total residual, smallest margin of the met ones."""

    met: int
    evaluated: int
    residual: float
    margin: float

    def key(self) -> tuple[float, float, float]:
        """Sort key, larger is better: most findings met, then smallest residual, then largest margin."""
        return (float(self.met), -self.residual, self.margin)

    def to_dict(self) -> dict[str, Any]:
        """The objective as JSON data."""
        return {"met": self.met, "evaluated": self.evaluated, "residual": self.residual, "margin": self.margin}


def objective(results: tuple[FindingResult, ...]) -> Objective:
    """The score of the evaluated findings.

    Parameters
    ----------
    results : the findings evaluated (:func:`evaluate_findings`).

    Returns
    -------
    Objective
    """
    ev = [r for r in results if r.evaluated]
    margins = [r.margin for r in ev if r.margin is not None]
    return Objective(sum(r.met for r in ev), len(ev), float(sum(r.residual for r in ev)),
                     float(min(margins)) if margins else 0.0)


def apply_values(scenario: Scenario, values: Mapping[str, float]) -> Scenario:
    """``scenario`` with ``values`` (names of :data:`PARAMETERS`) applied, validated again.

    ``hub.j_yy_kg_m2`` scales the whole hub inertia matrix (shape kept); ``antenna.*`` and
    ``wing.*`` set the structure table of the appendages ``antenna`` and ``north_wing`` (the south
    wing is its model); ``sadm.*`` the drive's table.

    Parameters
    ----------
    scenario : the validated scenario.
    values : parameter name -> value (SI units, :data:`PARAMETERS`).

    Returns
    -------
    Scenario
        A new scenario (``scenario`` is unchanged), with the same ``source``.

    Raises
    ------
    ValueError
        A name unknown, a value outside its range, or the scenario without the appendage.
    """
    data = scenario.model_dump(exclude_unset=True)
    for name, v in values.items():
        p = parameter(name)
        if not p.low <= float(v) <= p.high:
            raise ValueError(f"calibration parameter {name} = {v!r} {p.unit} outside its range [{p.low}, {p.high}]")
        where, key = name.split(".", 1)
        if where == "hub" and key == "j_yy_kg_m2":
            jm = [[float(x) for x in row] for row in data["hub"]["inertia_kg_m2"]]
            s = float(v) / jm[1][1]
            data["hub"]["inertia_kg_m2"] = [[x * s for x in row] for row in jm]
        elif where == "hub":
            data["hub"][key] = float(v)
        elif where == "sadm":
            data["sadm"] = {**(data.get("sadm") or {}), key: float(v)}
        elif where in ("antenna", "wing"):
            app = "antenna" if where == "antenna" else "north_wing"
            table = (data.get("appendages") or {}).get(app, {}).get("structure")
            if table is None:
                raise ValueError(f"calibration parameter {name}: the scenario has no appendage {app!r} with a "
                                 "structure table")
            table[key] = float(v)
        else:
            raise ValueError(f"calibration parameter {name}: not a scenario value (set by its own command)")
    return Scenario.model_validate(data).model_copy(update={"source": scenario.source})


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

#: why the paper's mirror finding (RPE met at 1 and 10 ms CCD delay, not at 20 ms) is not reproduced
MIRROR_NOT_REACHABLE = (
    "The paper's mirror corrects a case that fails uncorrected (N_red = 160, mu = 64, 37.42 nrad); here that "
    "case meets the requirement (11.2 nrad, why_not of rpe_y_n160_mu64) and a mirror can only keep or spoil it: "
    "on the paper's 10 frames/s camera it raises the RPE to 17.1, 18.1 and 19.5 nrad, met at all three delays. "
    "The frame rate, probed (the record's probes.mirror: the sampled camera, whole-frame exposure, one PI per "
    "delay): the loop leaves of the 1.344 Hz line 0.79, 0.90, 1.06 at 10 frames/s (1, 10, 20 ms), 0.40, 0.56, "
    "0.71 at 20, 0.32, 0.48, 0.63 at 25, 0.17, 0.33, 0.46 at 50 and 0.10, 0.23, 0.36 at 100 frames/s. A 37.42 "
    "nrad case made of that line would be corrected to about 15, 21 and 27 nrad at 20 frames/s (the paper's "
    "pattern, at the requirement's edge) and met at every delay from 25 frames/s on. In the time domain the "
    "mirror does less than on the line (mbs-jitter fsm --json --frame-rate-hz 20 --duration-s 400, statistics "
    "from 110 s): the 11.2 nrad case goes to 8.0, 9.2 and 10.5 nrad at 20 frames/s (1, 10, 20 ms) and 6.4, 7.7 "
    "and 8.9 nrad at 25, all met. The pattern needs the failing uncorrected case first, so the camera stays the "
    "paper's 10 frames/s.")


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


# --------------------------------------------------------------------------------------------
# The probe stage: the mechanisms the search could not reach, measured point by point
# --------------------------------------------------------------------------------------------

__all__ += ["Probe", "PAPER_PROBES", "PROBE_S", "PROBE_FRAME_RATES_HZ", "PROBE_COMMAND", "probe_paper",
            "add_probe_stage", "MIRROR_NOT_REACHABLE"]

#: record of the probe stage's time-domain runs, s (after the record's settling)
PROBE_S = 200.0
#: camera frame rates of the mirror's probe, frames/s (the paper's 10 to a fine-guidance sensor's 100)
PROBE_FRAME_RATES_HZ = (10.0, 20.0, 25.0, 50.0, 100.0)
#: the command that adds the probe stage to the committed record
PROBE_COMMAND = "mbs-jitter calibrate --paper --record mbs_jitter/data/calibration/paper.json --probes"


@dataclass(frozen=True)
class Probe:
    """One point probed for a finding the search missed.

    Attributes
    ----------
    mechanism : what the point tests, in words; values : parameters of :data:`PARAMETERS` (each in
    its range); cases : the (mu, N_red) simulated.
    """

    mechanism: str
    values: Mapping[str, float]
    cases: tuple[tuple[int, float], ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", MappingProxyType(dict(self.values)))


_N160 = ((64, 160.0),)
_BOTH = ((64, 160.0), (4, 180.0))
_FOUR = ((64, 160.0), (4, 180.0), (8, 180.0), (64, 180.0))
_LOUD = {"sadm.k_gear_N_m_per_rad": 1040.0, "sadm.b_dyn_gear_N_m_s_per_rad": 0.5, "sadm.k_detent_N_m": 0.05,
         "hub.j_yy_kg_m2": 3000.0}
_ON_LINE = "the drive's torsion mode (1.315 Hz at the reference point) moved onto the 1.344 Hz line"
#: the probe stage: the full-step harmonics of N_red = 160 on the drive's torsion mode and on an antenna mode
PAPER_PROBES: tuple[Probe, ...] = (
    Probe(_ON_LINE + " by K_Gear (below it)", {"sadm.k_gear_N_m_per_rad": 1020.0}, _N160),
    Probe(_ON_LINE + " by K_Gear (on it: the linear peak)", {"sadm.k_gear_N_m_per_rad": 1040.0}, _BOTH),
    Probe(_ON_LINE + " by K_Gear (above it)", {"sadm.k_gear_N_m_per_rad": 1060.0}, _N160),
    Probe(_ON_LINE + ", its damping at the range's low end (gear viscous friction 0.5 N m s/rad)",
          {"sadm.k_gear_N_m_per_rad": 1040.0, "sadm.b_dyn_gear_N_m_s_per_rad": 0.5}, _BOTH),
    Probe(_ON_LINE + ", least damped, and the detent at the range's top (0.05 N m: the full-step lines x 2.5)",
          {"sadm.k_gear_N_m_per_rad": 1040.0, "sadm.b_dyn_gear_N_m_s_per_rad": 0.5, "sadm.k_detent_N_m": 0.05},
          _BOTH),
    Probe(_ON_LINE + ", least damped, the detent at the top and the hub's J_yy lowered to 3000 kg m^2",
          _LOUD, _FOUR),
    Probe("the previous point with the antenna arm's y mode on the 1/4 fundamental 3.024 Hz, where it absorbs "
          "the hub's motion (1.45 m arm, 50 mm tube: cantilever 2.88 and 3.01 Hz)",
          {**_LOUD, "antenna.boom_length_m": 1.45, "antenna.boom_outer_diameter_m": 0.05}, _FOUR),
    Probe("the antenna arm's y modes on the 1.344 Hz line (2.0 m arm, 40 mm tube: cantilever 1.305 and 1.337 Hz)",
          {"antenna.boom_length_m": 2.0, "antenna.boom_outer_diameter_m": 0.04}, _BOTH),
)


def probe_paper(scenario: Scenario, probes: tuple[Probe, ...] = PAPER_PROBES, *, duration_s: float = PROBE_S,
                settle_s: float = 100.0, workers: int = 2, frame_rates_hz: tuple[float, ...] = PROBE_FRAME_RATES_HZ,
                on_progress: Callable[[str, int, int], None] | None = None) -> dict[str, Any]:
    """The probe stage: the drive's measured lines, the probes in the time domain, the mirror per frame rate.

    1. ``lines``: the measured lines of the drive's output angle
       (:func:`mbs_jitter.budget.screen.drive_lines`) at N_red = 160, mu = 64 and N_red = 180,
       mu = 4 and 64, each line's share of the linear RPE bound on y at the scenario's values
       (:func:`mbs_jitter.budget.screen.line_contributions`, the six largest) and the drive model's
       modes below 6 Hz;
    2. ``trials``: each probe's cases simulated for ``duration_s`` after ``settle_s`` (the findings
       evaluated on the cases it has, on the bare requirement);
    3. ``mirror``: per camera frame rate (the ``sampled`` camera, whole-frame exposure), the PI
       design at 1, 10 and 20 ms CCD delay and what it leaves of the 0.672 and 1.344 Hz lines
       (:func:`mbs_jitter.fsm.design.line_rejection`).

    Parameters
    ----------
    scenario : the validated scenario (the reference point); probes : the points.
    duration_s, settle_s : record and settling of the time-domain runs, s.
    workers : worker processes; frame_rates_hz : the mirror's frame rates, frames/s.
    on_progress : ``(part, n_done, n_total)`` after each time-domain run.

    Returns
    -------
    dict (JSON data): ``command``, ``duration_s``, ``settle_s``, ``lines``, ``trials``, ``mirror``, ``wall_s``.
    """
    import numpy as np

    from mbs_jitter.aocs import PDAttitudeControl
    from mbs_jitter.budget.closed_loop import discretise_structure, with_gear_inertia
    from mbs_jitter.budget.screen import drive_lines, drive_model, drive_modes, line_contributions
    from mbs_jitter.fsm.design import line_rejection, synthesize_pi_per_delay
    from mbs_jitter.fsm.model import identified_parameters
    from mbs_jitter.parallel import run_parallel
    from mbs_jitter.scenario import build_spacecraft

    if not duration_s > settle_s + 1.0:
        raise ValueError(f"duration_s = {duration_s} must exceed settle_s + 1 = {settle_s + 1} s")
    t0 = time.perf_counter()
    sadm, aocs, budget = scenario.tables()
    sc = build_spacecraft(scenario)
    st = discretise_structure(with_gear_inertia(sc, sadm.j_gear_kg_m2), budget.structure_dt_s)
    kp, kv = PDAttitudeControl.from_config(aocs).gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
    lines = []
    for mu, n_red in ((64, 160.0), (64, 180.0), (4, 180.0)):
        f, a = drive_lines(sadm, mu, n_red)
        rows = line_contributions(st, kp, kv, sadm, mu, n_red, f, a, budget.window_s)
        lines.append({"mu": mu, "n_red": n_red, "rpe_y_bound_rad": float(sum(r["rpe_y_rad"] for r in rows)),
                      "largest": rows[:6]})
    modes = [{"frequency_hz": fz, "damping": z} for fz, z in drive_modes(drive_model(sc, sadm), 6.0)]
    t_lines = time.perf_counter() - t0
    items = [("time", dict(p.values), m, n) for p in probes for m, n in p.cases]
    count = [0]

    def done(_outcome) -> None:
        count[0] += 1
        if on_progress is not None:
            on_progress("probe", count[0], len(items))

    res = run_parallel(PaperCaseTask(scenario, float(duration_s), float(settle_s)), items, workers=workers,
                       on_result=done, key_prefix="calibration-probe")
    req = {"rpe_req_rad": budget.rpe_requirement_rad, "ape_req_rad": budget.ape_requirement_rad,
           "los_axes": budget.los_axes}
    trials, k = [], 0
    for p in probes:
        idx = range(k, k + len(p.cases))
        k += len(p.cases)
        figs = {(res.results[i].mu, res.results[i].n_red): res.results[i] for i in idx if i in res.results}
        fr = evaluate_findings(figs, **req)
        t = PaperTrial("probe", p.values, tuple(figs.values()), fr, objective(fr))
        trials.append({"mechanism": p.mechanism, **t.to_dict(),
                       "failed": [f"mu={items[i][2]}, N_red={items[i][3]:g}: {res.failed[i].error}"
                                  for i in idx if i in res.failed]})
    t_time = time.perf_counter() - t0 - t_lines
    mirror = []
    delays_s = (1e-3, 10e-3, 20e-3)
    for fr_hz in frame_rates_hz:
        designs = synthesize_pi_per_delay(identified_parameters(), list(delays_s), frame_rate_hz=float(fr_hz),
                                          camera_model="sampled", exposure_fraction=1.0)
        for d in designs:
            dd = d.to_dict()
            mirror.append({"frame_rate_hz": float(fr_hz), "delay_ms": dd["delay_ms"], "pm_deg": dd["pm_deg"],
                           "gm_db": dd["gm_db"], "crossover_hz": dd["crossover_hz"],
                           "residual_ratio": {f"{r['frequency_hz']:g}": r["residual_ratio"]
                                              for r in line_rejection(d, [0.672, 1.344])}})
    return {"command": PROBE_COMMAND, "duration_s": float(duration_s), "settle_s": float(settle_s),
            "convention": budget.convention,
            "lines": {"record": "rigid-load SADM run, 100 s after 20 s, one wing (screen.drive_lines)",
                      "cases": lines, "drive_modes": modes},
            "trials": trials, "mirror": {"camera": "sampled, exposure over the whole frame", "designs": mirror},
            "interrupted": bool(res.interrupted),
            "wall_s": {"lines": t_lines, "time": t_time, "mirror": time.perf_counter() - t0 - t_lines - t_time}}


def add_probe_stage(record_path, scenario: Scenario | None = None, **kwargs) -> Any:
    """Run :func:`probe_paper` on ``scenario`` (default: the built-in reference); store it as the record's ``probes``.

    The record (``calibrate --paper --record``) is read, its ``probes`` key set, its ``why_not``
    texts taken again from :data:`NOT_REACHABLE` (which quote the probes) and ``mirror_why_not``
    set to :data:`MIRROR_NOT_REACHABLE`; the file is written again atomically
    (:func:`mbs_io.write_json`); nothing else of it changes.

    Parameters
    ----------
    record_path : the record's JSON file; scenario : the scenario; kwargs : of :func:`probe_paper`.

    Returns
    -------
    pathlib.Path of the record.

    Raises
    ------
    ValueError
        The file is not a paper calibration record (no ``verification`` key).
    """
    import json
    from pathlib import Path

    from mbs_io import write_json
    from mbs_jitter.scenario import load_scenario

    path = Path(record_path)
    rec = json.loads(path.read_text(encoding="utf-8"))
    if not isinstance(rec, dict) or "verification" not in rec:
        raise ValueError(f"{path}: not a paper calibration record (no 'verification' key)")
    rec["probes"] = probe_paper(load_scenario(None) if scenario is None else scenario, **kwargs)
    rec["why_not"] = {n: NOT_REACHABLE.get(n, rec["why_not"][n]) for n in rec["why_not"]}
    rec["mirror_why_not"] = MIRROR_NOT_REACHABLE
    return write_json(rec, path)
