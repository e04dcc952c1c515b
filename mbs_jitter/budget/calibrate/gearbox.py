"""The gearbox grid (``mbs-jitter calibrate`` without ``--paper``): the earlier search over the gearbox alone.

On three decisive cases (mu = 2 and 4 at N_red = 180, mu = 64 at N_red = 160) two values of the
``[sadm]`` table are tried:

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
