"""The probe stage of the paper calibration: the mechanisms the search could not reach, measured point by point.

``mbs-jitter calibrate --paper --record FILE --probes`` (:data:`PROBE_COMMAND`) adds to an existing
record (:func:`add_probe_stage`) what :func:`probe_paper` measures: the drive's lines
(:func:`mbs_jitter.budget.screen.drive_lines`, their shares of the linear RPE bound,
:func:`mbs_jitter.budget.screen.line_contributions`), the points of :data:`PAPER_PROBES` in the
time domain (:data:`PROBE_S` after the record's settling) and the mirror's PI designs per camera
frame rate (:data:`PROBE_FRAME_RATES_HZ`, :func:`mbs_jitter.fsm.design.line_rejection`).
:data:`MIRROR_NOT_REACHABLE` says why the paper's mirror finding is not reproduced.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from mbs_jitter.budget.calibrate.findings import evaluate_findings, objective
from mbs_jitter.budget.calibrate.paper import NOT_REACHABLE, PaperCaseTask, PaperTrial
from mbs_jitter.scenario import Scenario

__all__ = ["Probe", "PAPER_PROBES", "PROBE_S", "PROBE_FRAME_RATES_HZ", "PROBE_COMMAND", "probe_paper",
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
