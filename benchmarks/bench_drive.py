"""The fast drive fidelity against the switched one: accuracy and wall time of full budget cases.

Goal (issue 29): a 1000 s case of the time-domain budget with ``[sadm] fidelity =
"averaged-multirate"`` within 2 % of the switched 100 kHz run in APE and RPE per axis, its torque
lines within 1 % in frequency and amplitude, on every case of the Fig. 13 sweep (N_red 180 with
mu 1 to 64, N_red 160 with mu 64) and at the range ends of the calibration's SADM parameters;
the case at most a fifth of the switched one's wall time.

Per case, in one process, one after the other (ratios on the same machine state): the switched
and the fast case (``budget.closed_loop.simulate_case``, the reference spacecraft, histories
stored every 1 ms for the lines; the metrics use every structure step either way), the APE and
RPE maxima per axis and their relative differences, the torque lines of the first wing's joint
torque ``Cm`` (amplitudes at the first four harmonics of the micro-step frequency on a whole
number of its periods after the settling time, and the three largest spectral peaks, frequency
and amplitude), the wall times and their ratio. The kernel-level ratio is the SADM kernel alone
on its rigid load (two wings, the budget's 2e-4 s macro step as output interval, so the same
block length). The calibration's range ends run at mu = 4, N_red = 180 on ``CAL_DURATION_S``.

The reference's own discretisation: every case also runs the switched level at ``REFINED_DT_S``
(500 kHz, the carrier's half period 25 fine steps instead of 5). Its difference from the 100 kHz run
is the 100 kHz reference's own step error on each figure, and the fast level is reported against
both (``relative_difference`` against 100 kHz, ``relative_difference_refined`` against 500 kHz).

The gearbox's range (``gear_range_200s``): the same three runs over 200 s at mu = 4 for K_Gear =
1e3 to 5e4 N m/rad (``GEAR_RANGE``; the stiff half is where the local joint gets its sub-steps,
``mbs_jitter.sadm.multirate.joint_substeps``), and at the calibration's prior K_Gear = 1e4 N m/rad for
mu = 8 to 64 (``PRIOR_SWEEP``), where the averaging itself is off the switched drive.

``MBS_JITTER_BENCH_DRIVE_PARTS`` (comma-separated among ``kernel``, ``fig13``, ``calibration``,
``gear_range``; default all) runs some parts only: the figures of a part not run are carried over from
``benchmarks/results.json`` (``carried_over`` names the parts and the date of their run), and the
largest differences are taken over every case present.
"""

from __future__ import annotations

import os
import time

import numpy as np
from _parts import asked_parts, carry_over

FIG13 = [(1, 180.0), (2, 180.0), (4, 180.0), (8, 180.0), (16, 180.0), (32, 180.0), (64, 180.0), (64, 160.0)]
DURATION_S = 1000.0
CAL_DURATION_S = 200.0
#: the switched level's refined step, the check of its 100 kHz run's own discretisation
REFINED_DT_S = 2e-6
CAL_PARAMETERS = ("sadm.k_gear_N_m_per_rad", "sadm.b_dyn_gear_N_m_s_per_rad", "sadm.j_gear_kg_m2",
                  "sadm.b_st_gear_N_m", "sadm.k_detent_N_m")
#: K_Gear [N m/rad] of the gearbox-range part (mu = 4, N_red = 180)
GEAR_RANGE = (1e3, 5e3, 1e4, 2e4, 3e4, 3.5e4, 4e4, 4.5e4, 5e4)
#: (mu, N_red) at the calibration's prior K_Gear = 1e4 N m/rad
PRIOR_SWEEP = ((8, 180.0), (16, 180.0), (32, 180.0), (64, 180.0), (64, 160.0))
PRIOR_K_GEAR = 1e4
PARTS = ("kernel", "fig13", "calibration", "gear_range")
_ASKED = asked_parts("MBS_JITTER_BENCH_DRIVE_PARTS", PARTS)
#: the key prefixes of each part's figures
_PART_KEYS = {"kernel": ("kernel_",), "fig13": ("fig13_cases_1000s", "case_wall_ratio_switched_over_fast_fig13"),
              "calibration": ("calibration_range_ends_mu4_200s",), "gear_range": ("gear_range_200s",)}


def _lines(r, cfg, mu: int, n_red: float, settle_s: float) -> dict:
    from mbs_jitter.sadm.spectra import amplitude_spectrum, find_peaks, harmonic_amplitudes, periodic_window

    cm = np.asarray(r.input_means[:, 6])
    fs = 1.0 / (r.t_store_s[1] - r.t_store_s[0])
    f0 = mu * abs(cfg.omega_sa_deg_s) * n_red / cfg.alpha_full_deg
    sl = periodic_window(cm.size, fs, f0, settle_s)
    harm = harmonic_amplitudes(cm[sl], fs, f0, 4)
    spec = amplitude_spectrum(cm[int(settle_s * fs):], fs, f_max_hz=0.45 * fs)
    peaks = find_peaks(spec, n=3, f_min_hz=0.05)
    return {"f0_hz": f0, "harmonics_N_m": [float(a) for a in harm],
            "peaks_hz_N_m": [(float(p.f_hz), float(p.amp)) for p in peaks]}


def _case(sc, sadm, aocs, budget, mu: int, n_red: float, duration_s: float) -> dict:
    from mbs_jitter.budget.closed_loop import simulate_case

    out: dict = {}
    for fid in ("switched", "averaged-multirate", "switched-refined"):
        cfg = (sadm.with_updates(fidelity="switched", dt_s=REFINED_DT_S) if fid == "switched-refined"
               else sadm.with_updates(fidelity=fid))
        t0 = time.perf_counter()
        r = simulate_case(sc, cfg, aocs, budget, mu=mu, n_red=n_red, duration_s=duration_s)
        wall = time.perf_counter() - t0
        out[fid] = {"wall_s": round(wall, 2), "kernel_loop_wall_s": round(r.wall_s, 2),
                    "ape_rad": {k: float(v) for k, v in r.ape_max_rad.items()},
                    "rpe_rad": {k: float(v) for k, v in r.rpe_max_rad.items()},
                    "lines": _lines(r, cfg, mu, n_red, budget.settle_s)}
    s, f, sr = out["switched"], out["averaged-multirate"], out["switched-refined"]

    def _rel(a: dict, b: dict) -> dict:
        return {m: {k: round(a[m][k] / b[m][k] - 1.0, 5) for k in b[m]} for m in ("ape_rad", "rpe_rad")}

    def _harm(a: dict, b: dict) -> list:
        return [round(x / y - 1.0, 5) for x, y in zip(a["lines"]["harmonics_N_m"], b["lines"]["harmonics_N_m"])]

    rel = _rel(f, s)
    rel_ref = _rel(f, sr)
    rel_own = _rel(sr, s)
    harm_rel = _harm(f, s)
    peak_rel = [(round(pf[0] / ps[0] - 1.0, 5), round(pf[1] / ps[1] - 1.0, 5))
                for pf, ps in zip(f["lines"]["peaks_hz_N_m"], s["lines"]["peaks_hz_N_m"])]
    worst_metric = max(abs(v) for m in rel.values() for v in m.values())
    worst_metric_y = max(abs(rel[m][k]) for m in rel for k in ("x", "y"))
    los = ("x", "y")
    return {"mu": mu, "n_red": n_red, "duration_s": duration_s, "switched": s, "fast": f, "switched_refined": sr,
            "relative_difference": rel, "harmonics_relative_difference": harm_rel,
            "relative_difference_refined": rel_ref, "harmonics_relative_difference_refined": _harm(f, sr),
            "switched_refined_over_switched": rel_own, "harmonics_switched_refined_over_switched": _harm(sr, s),
            "largest_metric_difference_los_axes_refined": max(abs(rel_ref[m][k]) for m in rel_ref for k in los),
            "largest_switched_step_effect_los_axes": max(abs(rel_own[m][k]) for m in rel_own for k in los),
            "peaks_relative_difference_f_amp": peak_rel,
            "largest_metric_difference_any_axis": worst_metric,
            "largest_metric_difference_los_axes": worst_metric_y,
            "largest_line_difference": max([abs(v) for v in harm_rel] + [abs(v) for p in peak_rel for v in p]),
            "wall_ratio_switched_over_fast": round(s["wall_s"] / f["wall_s"], 3),
            "load_average_1min": round(os.getloadavg()[0], 2)}


def _kernel_ratio() -> dict:
    from mbs_jitter.config.sadm import SadmConfig
    from mbs_jitter.sadm.simulate import simulate_rigid

    walls = {}
    for fid in ("switched", "averaged", "averaged-multirate"):
        cfg = SadmConfig(mu=4, fidelity=fid, n_wings=2, duration_s=100.0, output_rate_hz=5e3)
        walls[fid] = min(simulate_rigid(cfg, chunk_steps=10_000_000).wall_s for _ in range(2))
    return {"kernel_100s_two_wings_wall_s": {k: round(v, 3) for k, v in walls.items()},
            "kernel_ratio_switched_over_fast": round(walls["switched"] / walls["averaged-multirate"], 3),
            "kernel_ratio_averaged_over_fast": round(walls["averaged"] / walls["averaged-multirate"], 3)}


def _gear_range(scen, budget) -> list:
    from mbs_jitter.budget.calibrate.parameters import apply_values
    from mbs_jitter.scenario import build_spacecraft

    cases = []
    sweep = [(k, 4, 180.0) for k in GEAR_RANGE] + [(PRIOR_K_GEAR, mu, nr) for mu, nr in PRIOR_SWEEP]
    for k_gear, mu, n_red in sweep:
        s2 = apply_values(scen, {"sadm.k_gear_N_m_per_rad": k_gear})
        sadm2, aocs2, budget2 = s2.tables()
        budget2 = budget2.model_copy(update={"store_dt_s": budget.store_dt_s})
        c = _case(build_spacecraft(s2), sadm2, aocs2, budget2, mu, n_red, CAL_DURATION_S)
        c["parameter"] = {"sadm.k_gear_N_m_per_rad": k_gear}
        cases.append(c)
        print(f"  K_Gear {k_gear:g} mu {mu} N_red {n_red}: against 500 kHz {c['relative_difference_refined']}; "
              f"500 kHz against 100 kHz {c['switched_refined_over_switched']}", flush=True)
    return cases


def run() -> dict:
    from mbs_jitter.budget.calibrate.parameters import apply_values, parameter
    from mbs_jitter.budget.closed_loop import BudgetInputError
    from mbs_jitter.scenario import build_spacecraft, load_scenario
    from mbs_jitter.sadm.simulate import warm_up

    warm_up()
    figures: dict = {"load_average_1min_start": round(os.getloadavg()[0], 2)}
    if "kernel" in _ASKED:
        figures.update(_kernel_ratio())
    scen = load_scenario(None)
    sadm, aocs, budget = scen.tables()
    budget = budget.model_copy(update={"store_dt_s": 1e-3})
    sc = build_spacecraft(scen)
    # compiles the closed loop of each level (not timed)
    _case(sc, sadm, aocs, budget.model_copy(update={"settle_s": 0.5}), 4, 180.0, 1.0)
    if "fig13" in _ASKED:
        cases = []
        for mu, n_red in FIG13:
            cases.append(_case(sc, sadm, aocs, budget, mu, n_red, DURATION_S))
            print(f"  case mu {mu} N_red {n_red}: {cases[-1]['relative_difference']}, lines "
                  f"{cases[-1]['harmonics_relative_difference']}, ratio {cases[-1]['wall_ratio_switched_over_fast']}; "
                  f"against 500 kHz {cases[-1]['relative_difference_refined']}, lines "
                  f"{cases[-1]['harmonics_relative_difference_refined']}", flush=True)
        figures["fig13_cases_1000s"] = cases
        figures["case_wall_ratio_switched_over_fast_fig13"] = [c["wall_ratio_switched_over_fast"] for c in cases]
    if "calibration" in _ASKED:
        cal = []
        for name in CAL_PARAMETERS:
            p = parameter(name)
            for end in (p.low, p.high):
                s2 = apply_values(scen, {name: end})
                sadm2, aocs2, budget2 = s2.tables()
                budget2 = budget2.model_copy(update={"store_dt_s": 1e-3})
                try:
                    c = _case(build_spacecraft(s2), sadm2, aocs2, budget2, 4, 180.0, CAL_DURATION_S)
                except BudgetInputError as exc:  # the fast level refuses a joint that sticks at the fine step
                    cal.append({"parameter": {name: end}, "refused": str(exc)})
                    print(f"  {name} = {end}: refused: {exc}", flush=True)
                    continue
                c["parameter"] = {name: end}
                cal.append(c)
                print(f"  {name} = {end}: {c['relative_difference']}, lines {c['harmonics_relative_difference']}",
                      flush=True)
        figures["calibration_range_ends_mu4_200s"] = cal
    if "gear_range" in _ASKED:
        figures["gear_range_200s"] = _gear_range(scen, budget)
    carry_over(figures, "drive", PARTS, _ASKED, _PART_KEYS)
    allc = [c for key in ("fig13_cases_1000s", "calibration_range_ends_mu4_200s", "gear_range_200s")
            for c in figures.get(key, []) if "refused" not in c]
    if allc:
        figures["largest_metric_difference_los_axes"] = max(c["largest_metric_difference_los_axes"] for c in allc)
        figures["largest_metric_difference_any_axis"] = max(c["largest_metric_difference_any_axis"] for c in allc)
        figures["largest_harmonic_difference"] = max(max(abs(v) for v in c["harmonics_relative_difference"])
                                                     for c in allc)
        figures["largest_metric_difference_los_axes_refined"] = max(c["largest_metric_difference_los_axes_refined"]
                                                                    for c in allc)
        figures["largest_harmonic_difference_refined"] = max(
            max(abs(v) for v in c["harmonics_relative_difference_refined"]) for c in allc)
        figures["largest_switched_step_effect_los_axes"] = max(c["largest_switched_step_effect_los_axes"]
                                                               for c in allc)
    gear = figures.get("gear_range_200s", [])
    if gear:
        figures["gear_range_largest_difference_los_axes_refined_mu4"] = max(
            c["largest_metric_difference_los_axes_refined"] for c in gear if c["mu"] == 4)
        figures["prior_k_gear_largest_difference_los_axes_refined_mu8_to_64"] = max(
            c["largest_metric_difference_los_axes_refined"] for c in gear if c["mu"] >= 8)
        figures["prior_k_gear_largest_switched_step_effect_los_axes"] = max(
            c["largest_switched_step_effect_los_axes"] for c in gear if c["mu"] >= 8)
    figures["load_average_1min_end"] = round(os.getloadavg()[0], 2)
    return figures


if __name__ == "__main__":
    for key, value in run().items():
        print(f"{key}: {value}")
