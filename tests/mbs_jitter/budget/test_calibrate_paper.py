"""The reference case's calibration to the paper (``mbs-jitter calibrate --paper``): objective, ranges, record."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from mbs_jitter.budget import calibrate as cal
from mbs_jitter.budget.calibrate import CaseFigures, evaluate_findings, objective

RPE, APE = 25e-9, 180e-6
RECORD = Path(cal.__file__).resolve().parents[2] / "data" / "calibration" / "paper.json"


def _figs(rpe_y_nrad: dict, ape_y_urad: float = 1.0, x_share: float = 0.01):
    """Synthetic figures: RPE on y per case as given, x a share of it, z zero, APE the same for all."""
    return {c: CaseFigures(c[0], c[1], {"x": x_share * 1e-9 * v, "y": 1e-9 * v, "z": 0.0},
                           {"x": 0.0, "y": 1e-6 * ape_y_urad, "z": 0.0}, "synthetic")
            for c, v in rpe_y_nrad.items()}


PAPER_LIKE = {(1, 180.0): 300.0, (2, 180.0): 60.0, (4, 180.0): 15.0, (8, 180.0): 6.0, (16, 180.0): 4.0,
              (32, 180.0): 3.0, (64, 180.0): 3.0, (64, 160.0): 37.42}


def _by_name(results):
    return {r.name: r for r in results}


def test_a_paper_like_set_meets_every_finding_with_no_residual():
    res = _by_name(evaluate_findings(_figs(PAPER_LIKE), rpe_req_rad=RPE, ape_req_rad=APE))
    assert all(r.evaluated and r.met for r in res.values()), res
    assert all(r.residual == 0.0 for r in res.values())
    obj = objective(tuple(res.values()))
    assert (obj.met, obj.evaluated, obj.residual) == (6, 6, 0.0)
    # the smallest margin of the met pass/fail findings: mu = 4 at 15 nrad against 25 (log ratio)
    assert obj.margin == pytest.approx(math.log(25.0 / 15.0), rel=1e-12)


def test_each_pass_fail_finding_fails_on_its_own_case_with_the_log_ratio_as_residual():
    # 1/4 at 26 nrad: "met from 1/4 on" is missed by ln(26/25); the others stay met
    res = _by_name(evaluate_findings(_figs({**PAPER_LIKE, (4, 180.0): 26.0}), rpe_req_rad=RPE, ape_req_rad=APE))
    assert not res["rpe_met_from_quarter"].met
    assert res["rpe_met_from_quarter"].residual == pytest.approx(math.log(26.0 / 25.0), rel=1e-12)
    assert res["rpe_not_met_half_step"].met and res["rpe_not_met_full_step"].met
    # 1/2 at 20 nrad (met, the paper says not): missed by ln(25/20)
    res = _by_name(evaluate_findings(_figs({**PAPER_LIKE, (2, 180.0): 20.0}), rpe_req_rad=RPE, ape_req_rad=APE))
    assert not res["rpe_not_met_half_step"].met
    assert res["rpe_not_met_half_step"].residual == pytest.approx(math.log(25.0 / 20.0), rel=1e-12)
    # an APE of 200 urad misses "APE met by every mode" by ln(200/180) per case
    res = _by_name(evaluate_findings(_figs(PAPER_LIKE, ape_y_urad=200.0), rpe_req_rad=RPE, ape_req_rad=APE))
    assert not res["ape_met_every_mode"].met
    assert res["ape_met_every_mode"].residual == pytest.approx(7 * math.log(200.0 / 180.0), rel=1e-12)


def test_the_search_margin_asks_a_factor_on_either_side_of_the_requirement():
    figs = _figs({**PAPER_LIKE, (4, 180.0): 22.0, (2, 180.0): 28.0})
    bare = _by_name(evaluate_findings(figs, rpe_req_rad=RPE, ape_req_rad=APE))
    assert bare["rpe_met_from_quarter"].met and bare["rpe_not_met_half_step"].met
    strict = _by_name(evaluate_findings(figs, rpe_req_rad=RPE, ape_req_rad=APE, margin=1.2))
    # 22 > 25 / 1.2 = 20.8 and 28 < 25 * 1.2 = 30: neither counts with the margin
    assert not strict["rpe_met_from_quarter"].met and not strict["rpe_not_met_half_step"].met
    assert strict["rpe_met_from_quarter"].residual == pytest.approx(math.log(1.2) - math.log(25.0 / 22.0), rel=1e-12)
    with pytest.raises(ValueError, match="margin"):
        evaluate_findings(figs, rpe_req_rad=RPE, ape_req_rad=APE, margin=0.9)


def test_the_37_nrad_finding_is_a_10_percent_band_and_y_must_be_the_worst_axis():
    for value, met in ((37.42, True), (41.0, True), (34.1, True), (41.3, False), (33.9, False), (0.3, False)):
        res = _by_name(evaluate_findings(_figs({**PAPER_LIKE, (64, 160.0): value}), rpe_req_rad=RPE,
                                         ape_req_rad=APE))["rpe_y_n160_mu64"]
        assert res.met is met, value
        expected = max(0.0, abs(math.log(value / 37.42)) - math.log(1.1))
        assert res.residual == pytest.approx(expected, rel=1e-12, abs=1e-15)
    # x larger than y on every case: y is not the worst axis
    res = _by_name(evaluate_findings(_figs(PAPER_LIKE, x_share=2.0), rpe_req_rad=RPE, ape_req_rad=APE))
    assert not res["y_worst_axis"].met
    assert res["y_worst_axis"].residual == pytest.approx(7 * math.log(2.0), rel=1e-12)


def test_a_finding_without_its_cases_is_not_evaluated_and_the_objective_ranks_met_then_residual():
    part = {c: v for c, v in PAPER_LIKE.items() if c in ((2, 180.0), (4, 180.0))}
    res = _by_name(evaluate_findings(_figs(part), rpe_req_rad=RPE, ape_req_rad=APE))
    assert not res["rpe_not_met_full_step"].evaluated and not res["rpe_y_n160_mu64"].evaluated
    assert res["rpe_met_from_quarter"].evaluated and res["rpe_met_from_quarter"].cases == ((4, 180.0),)
    a = cal.Objective(met=5, evaluated=6, residual=0.5, margin=0.1)
    b = cal.Objective(met=5, evaluated=6, residual=0.2, margin=0.0)
    c = cal.Objective(met=4, evaluated=6, residual=0.0, margin=0.9)
    assert sorted([a, b, c], key=lambda o: o.key(), reverse=True) == [b, a, c]


def test_every_parameter_has_a_range_a_basis_and_the_grid_lies_inside():
    names = [p.name for p in cal.PARAMETERS]
    assert len(names) == len(set(names))
    for p in cal.PARAMETERS:
        assert p.low < p.high and p.basis, p
        assert p.prior is None or p.low <= p.prior <= p.high, p
        assert p.varied or p.why_fixed, p
    assert set(cal.PAPER_GRID) == {p.name for p in cal.PARAMETERS if p.varied}
    for name, vals in cal.PAPER_GRID.items():
        p = cal.parameter(name)
        assert all(p.low <= v <= p.high for v in vals), name
    with pytest.raises(ValueError, match="unknown"):
        cal.parameter("hub.colour")


def test_apply_values_sets_the_scenario_and_refuses_values_outside_their_range():
    from mbs_jitter.scenario import load_scenario

    scen = load_scenario(None)
    j0 = np.array(scen.hub.inertia_kg_m2, dtype=float)
    out = cal.apply_values(scen, {"hub.j_yy_kg_m2": 2.0 * j0[1, 1], "sadm.k_gear_N_m_per_rad": 2.0e3,
                                  "antenna.boom_length_m": 1.2})
    # the whole inertia matrix scaled (shape kept), the drive's stiffness and the boom set
    assert np.allclose(np.array(out.hub.inertia_kg_m2), 2.0 * j0, rtol=1e-15)
    assert out.tables()[0].k_gear_N_m_per_rad == 2.0e3
    assert out.appendages["antenna"].structure.boom_length_m == 1.2
    assert out.source == scen.source
    with pytest.raises(ValueError, match=r"sadm.k_gear_N_m_per_rad = 100.0 N m/rad outside its range"):
        cal.apply_values(scen, {"sadm.k_gear_N_m_per_rad": 100.0})
    with pytest.raises(ValueError, match="not a scenario value"):
        cal.apply_values(scen, {"fsm.frame_rate_hz": 100.0})


def _record():
    return json.loads(RECORD.read_text(encoding="utf-8"))


def test_the_committed_record_chose_the_reference_scenario_values():
    from mbs_jitter.scenario import load_scenario

    rec = _record()
    scen = load_scenario(None)
    sadm = scen.tables()[0]
    now = {"hub.j_yy_kg_m2": float(scen.hub.inertia_kg_m2[1][1]),
           "sadm.k_gear_N_m_per_rad": sadm.k_gear_N_m_per_rad,
           "antenna.boom_length_m": scen.appendages["antenna"].structure.boom_length_m,
           "antenna.boom_outer_diameter_m": scen.appendages["antenna"].structure.boom_outer_diameter_m}
    assert rec["chosen"] == pytest.approx(now, rel=1e-12)
    # every trial's values inside the ranges the record states, and those are the module's
    ranges = {p["name"]: (p["low"], p["high"]) for p in rec["parameters"]}
    assert ranges == {p.name: (p.low, p.high) for p in cal.PARAMETERS}
    for t in rec["trials"]:
        assert all(ranges[k][0] <= v <= ranges[k][1] for k, v in t["values"].items()), t["values"]
    assert {t["stage"] for t in rec["trials"]} == {"screen", "short", "full"}
    assert len([t for t in rec["trials"] if t["stage"] == "screen"]) == math.prod(len(v) for v in rec["grid"].values())


def test_the_record_findings_follow_from_its_cases():
    rec = _record()
    full = rec["verification"]
    assert full["stage"] == "full" and full["values"] == rec["chosen"]
    figs = {(c["mu"], c["n_red"]): CaseFigures(c["mu"], c["n_red"], c["rpe_rad"], c["ape_rad"], c["source"])
            for c in full["cases"]}
    assert set(figs) == set(cal.PAPER_CASES)
    again = evaluate_findings(figs, rpe_req_rad=RPE, ape_req_rad=APE)
    assert [r.to_dict() for r in again] == full["findings"]
    assert rec["met"] == [r.name for r in again if r.met] and rec["not_met"] == [r.name for r in again if not r.met]
    assert set(rec["why_not"]) == set(rec["not_met"])
    # the full stage ran the budget's record on the default convention
    assert rec["full_s"] == 1000.0 and rec["settle_s"] == 100.0 and rec["convention"] == "all"


@pytest.mark.slow
def test_one_decisive_case_of_the_record_is_reproduced_by_the_budget():
    from mbs_jitter.budget.closed_loop import simulate_case
    from mbs_jitter.scenario import build_spacecraft, load_scenario

    rec = _record()
    case = next(c for c in rec["verification"]["cases"] if (c["mu"], c["n_red"]) == (4, 180.0))
    scen = load_scenario(None)
    sadm, aocs, budget = scen.tables()
    res = simulate_case(build_spacecraft(scen), sadm, aocs, budget, mu=4, n_red=180.0)
    # the record's full stage ran this deterministic simulation (same values and steps); 2 % leaves room
    # for changes of the budget since, a larger difference means the record is to be regenerated
    assert res.rpe_max_rad["y"] == pytest.approx(case["rpe_rad"]["y"], rel=0.02)
    assert res.ok("rpe", budget.los_axes)


@pytest.mark.parametrize("args, message", [
    (["--record", "r.json"], "error: --record = 'r.json': must be given with --paper only"),
    (["--paper", "--top", "0"], "error: --top = 0: must be a whole number in [1, inf)"),
    (["--paper", "--out", "d"], "error: --paper = True: must be used without --out and trial values"),
])
def test_paper_option_errors_are_one_line_before_any_work(args, message, tmp_path, monkeypatch):
    from typer.testing import CliRunner

    from mbs_jitter.cli import app

    def refuse(*a, **k):
        raise AssertionError("no calibration may start on bad options")

    monkeypatch.setattr(cal, "calibrate_paper", refuse)
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, ["calibrate", *args])
    assert res.exit_code == 2, res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(message), lines
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_the_record_probes_the_mechanisms_the_search_missed_and_its_why_not_quotes_them():
    rec = _record()
    probes = rec["probes"]
    assert probes["command"] == cal.PROBE_COMMAND and probes["convention"] == "all"
    ranges = {p.name: (p.low, p.high) for p in cal.PARAMETERS}
    assert [t["mechanism"] for t in probes["trials"]] == [p.mechanism for p in cal.PAPER_PROBES]
    rpe = {}
    for t, p in zip(probes["trials"], cal.PAPER_PROBES):
        assert t["values"] == dict(p.values) and t["stage"] == "probe" and not t["failed"]
        assert all(ranges[k][0] <= v <= ranges[k][1] for k, v in t["values"].items()), t["values"]
        assert {(c["mu"], c["n_red"]) for c in t["cases"]} == set(p.cases)
        rpe.update({(p.mechanism, c["mu"], c["n_red"]): c["rpe_rad"]["y"] for c in t["cases"]})
    # the paper's pattern needs RPE(160, 64) >= 0.9 x 37.42 nrad with RPE(180, 4) <= 25 nrad; no probe has both
    for t in probes["trials"]:
        both = {(c["mu"], c["n_red"]): c["rpe_rad"]["y"] for c in t["cases"]}
        if (4, 180.0) in both:
            assert not (both[(64, 160.0)] >= 0.9 * 37.42e-9 and both[(4, 180.0)] <= RPE)
    # the why_not states the largest N_red = 160 figure of the probes, as measured (3 digits)
    best = max(v for (m, mu, n), v in rpe.items() if (mu, n) == (64, 160.0))
    assert f"{1e9 * best:.1f} nrad" in rec["why_not"]["rpe_y_n160_mu64"]
    assert rec["why_not"]["rpe_y_n160_mu64"] == cal.NOT_REACHABLE["rpe_y_n160_mu64"]
    # the line shares are the line amplitudes times |H_y| times the window weight, largest first
    for case in probes["lines"]["cases"]:
        shares = [r["rpe_y_rad"] for r in case["largest"]]
        assert shares == sorted(shares, reverse=True)
        assert all(r["rpe_y_rad"] == pytest.approx(r["u_rad"] * r["h_y_rad_per_rad"] * r["weight"], rel=1e-12)
                   for r in case["largest"])
    # the mirror's designs per frame rate: each meets the margins, and the residual of a line grows with the delay
    rows = probes["mirror"]["designs"]
    assert sorted({r["frame_rate_hz"] for r in rows}) == sorted(cal.PROBE_FRAME_RATES_HZ)
    for fr in cal.PROBE_FRAME_RATES_HZ:
        by = sorted((r for r in rows if r["frame_rate_hz"] == fr), key=lambda r: r["delay_ms"])
        assert [r["delay_ms"] for r in by] == [1.0, 10.0, 20.0]
        assert all(r["pm_deg"] >= 45.0 and r["gm_db"] >= 6.0 - 1e-3 for r in by)
        res = [r["residual_ratio"]["1.344"] for r in by]
        assert res == sorted(res)
    assert rec["mirror_why_not"] == cal.MIRROR_NOT_REACHABLE


def test_the_probe_stage_refuses_a_file_that_is_not_a_paper_record(tmp_path):
    bad = tmp_path / "other.json"
    bad.write_text(json.dumps({"trials": []}), encoding="utf-8")
    with pytest.raises(ValueError, match=r"other.json: not a paper calibration record \(no 'verification' key\)"):
        cal.add_probe_stage(bad)
    assert json.loads(bad.read_text(encoding="utf-8")) == {"trials": []}


def test_the_probes_option_needs_the_paper_record(tmp_path):
    # `calibrate --probes` runs the probe stage on an existing record only: exit 2 and one line naming
    # the option otherwise, before any simulation
    from typer.testing import CliRunner

    from mbs_jitter.cli import app

    runner = CliRunner()
    res = runner.invoke(app, ["calibrate", "--probes"])
    assert res.exit_code == 2 and "--probes" in res.output and "--paper and --record" in res.output
    res = runner.invoke(app, ["calibrate", "--paper", "--record", str(tmp_path / "none.json"), "--probes"])
    assert res.exit_code == 2 and "--record" in res.output and "existing paper calibration record" in res.output
    bad = tmp_path / "other.json"
    bad.write_text("{}", encoding="utf-8")
    res = runner.invoke(app, ["calibrate", "--paper", "--record", str(bad), "--probes"])
    assert res.exit_code == 2 and "not a paper calibration record" in res.output
