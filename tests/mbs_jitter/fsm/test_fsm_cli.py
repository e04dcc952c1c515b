"""Tests of the ``mbs-jitter fsm`` and ``mbs-jitter fsm-identify`` commands."""

from __future__ import annotations

import json
import math

import pytest
from typer.testing import CliRunner

from mbs_jitter.cli import app
from mbs_jitter.fsm.bench import simulate_bench, write_io_csv
from mbs_jitter.fsm.model import identified_parameters
from mbs_jitter.scenario import reference_scenario_path

runner = CliRunner()


def test_fsm_design_json_and_plot(tmp_path):
    res = runner.invoke(app, ["fsm", "--delays-ms", "10", "--json", "--plot", str(tmp_path), "--designs-only"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    (d,) = out["designs"]
    assert {"delay_ms", "kp", "ki", "pm_deg", "gm_db", "crossover_hz"} <= set(d)
    assert d["delay_ms"] == pytest.approx(10.0, rel=1e-12)
    assert d["pm_deg"] >= 45.0 - 1e-6 and d["gm_db"] >= 6.0 - 1e-6  # paper section 4.3
    assert d["rpe_max_rad"] is None and d["rpe_ok"] is None and "designs-only" in out["budget"]
    assert (tmp_path / "fsm_open_loop_bode_nichols.png").stat().st_size > 10_000
    assert [p.name for p in tmp_path.iterdir()] == ["fsm_open_loop_bode_nichols.png"]


def test_fsm_corrected_pointing_of_the_budget_case(tmp_path):
    scen = tmp_path / "s.toml"
    scen.write_text(reference_scenario_path().read_text(encoding="utf-8"), encoding="utf-8")
    res = runner.invoke(app, ["fsm", str(scen), "--delays-ms", "1,20", "--duration-s", "32", "--switch-on-s", "15",
                              "--json", "--plot", str(tmp_path)])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    b = out["budget"]
    # paper section 4.3: the mirror case is N_red = 160, mu = 64
    assert (b["mu"], b["n_red"], b["switch_on_s"]) == (64, 160.0, 15.0)
    assert b["scenario"] == str(scen)
    req = b["requirements"]["rpe_rad"]
    assert req == pytest.approx(25e-9, rel=1e-12)
    # the default camera (sampled, the [budget] frame rate: the paper's 10 frames/s) and the RPE before/after
    assert (out["camera_model"], out["frame_rate_hz"]) == ("sampled", 10.0)
    for d in out["designs"]:
        assert set(d["rpe_max_rad"]) == {"x", "y"} and set(d["ape_max_rad"]) == {"x", "y"}
        assert d["rpe_ok"] == all(v <= req for v in d["rpe_max_rad"].values())
        assert d["rpe_open_max_rad"] == b["rpe_open_max_rad"] and d["camera_model"] == "sampled"
    # delays 1 and 20 ms only: no paper pattern (it needs 1, 10 and 20 ms), one warning per delay where the
    # mirror raises the RPE above the uncorrected line of sight's
    raised = [d["delay_ms"] for d in out["designs"]
              if max(d["rpe_max_rad"].values()) > max(d["rpe_open_max_rad"].values())]
    assert [f["finding"] for f in out["paper_findings"]] == [
        f"the mirror raises the RPE at {ms:g} ms CCD delay" for ms in raised]
    d1, d20 = out["designs"]
    # the shorter camera delay gives the higher loop bandwidth (design table): it removes more of the
    # slow line-of-sight error
    assert d1["crossover_hz"] > d20["crossover_hz"]
    assert d1["ape_max_rad"]["y"] < d20["ape_max_rad"]["y"]
    assert (tmp_path / "fsm_fig17.png").stat().st_size > 10_000
    text = runner.invoke(app, ["fsm", "--delays-ms", "10", "--duration-s", "22", "--switch-on-s", "5"])
    assert text.exit_code == 0, text.output
    assert "corrected line of sight" in text.output and "rpe_ok" in text.output
    missing = runner.invoke(app, ["fsm", str(tmp_path / "nope.toml"), "--designs-only"])
    assert missing.exit_code == 2 and "nope.toml" in missing.output
    late = runner.invoke(app, ["fsm", "--delays-ms", "10", "--duration-s", "30", "--switch-on-s", "25"])
    assert late.exit_code == 2 and "--switch-on-s" in late.output


def test_fsm_design_table_and_bad_delays():
    res = runner.invoke(app, ["fsm", "--delays-ms", "20", "--designs-only"])
    assert res.exit_code == 0, res.output
    assert "crossover_hz" in res.output and "note:" in res.output
    bad = runner.invoke(app, ["fsm", "--delays-ms", "1,x"])
    assert bad.exit_code == 2
    assert bad.output.startswith("error: --delays-ms") and len(bad.output.strip().splitlines()) == 1


@pytest.mark.parametrize("delays", ["1e9", "1e4", "100.5", "-1", "nan", "inf"])
def test_fsm_delay_bounds_refused_at_once(delays, tmp_path):
    # a delay beyond one frame of the 10 Hz camera (100 ms) is refused before any design or simulation:
    # 1e9 ms used to try to allocate terabytes, 1e4 ms to run for minutes
    res = runner.invoke(app, ["fsm", "--delays-ms", f"1,{delays}", "--plot", str(tmp_path / "figs")])
    assert res.exit_code == 2, res.output
    assert res.output.startswith("error: --delays-ms") and "[0, 100] ms" in res.output
    assert len(res.output.strip().splitlines()) == 1
    assert not (tmp_path / "figs").exists()


def test_fsm_delay_not_a_whole_number_of_structure_steps():
    # the loop's delay line runs at the budget's structure step (0.2 ms in the reference case)
    res = runner.invoke(app, ["fsm", "--delays-ms", "1.1", "--duration-s", "22", "--switch-on-s", "5"])
    assert res.exit_code == 2, res.output
    assert "--delays-ms = 1.1" in res.output and "0.2 ms" in res.output


@pytest.mark.parametrize("args,value", [
    (["--duration-s", "30", "--switch-on-s", "25"], "25"),       # 10 s of settling + 0.1 s window do not fit
    (["--duration-s", "30", "--switch-on-s", "19.95"], "19.95"),  # just past the latest allowed, 19.9 s
    (["--duration-s", "50"], "100"),                              # the [budget] default (100 s) past the end
])
def test_fsm_switch_on_refused_with_the_allowed_range(args, value):
    res = runner.invoke(app, ["fsm", "--delays-ms", "10", *args])
    assert res.exit_code == 2, res.output
    assert res.output.startswith("error: --switch-on-s") and f"= {value} s" in res.output
    assert "must be in [0, " in res.output
    assert len(res.output.strip().splitlines()) == 1


def test_fsm_designs_only_validates_the_whole_scenario(tmp_path):
    # --designs-only does not use the budget, but the scenario it is given is still loaded and validated
    text = reference_scenario_path().read_text(encoding="utf-8").replace("window_s = 0.1", "window_s = -1.0")
    assert "window_s = -1.0" in text
    bad = tmp_path / "bad.toml"
    bad.write_text(text, encoding="utf-8")
    res = runner.invoke(app, ["fsm", str(bad), "--designs-only"])
    assert res.exit_code == 2, res.output
    assert str(bad) in res.output and "window_s" in res.output


def test_fsm_bad_mirror_named():
    res = runner.invoke(app, ["fsm", "--mirror", "ideal", "--designs-only"])
    assert res.exit_code == 2
    assert "--mirror" in res.output and "'identified'" in res.output


def test_fsm_identify_recovers_eq17(tmp_path):
    p = identified_parameters()
    path = write_io_csv(tmp_path / "bench.csv", simulate_bench(p, duration_s=0.3, seed=21))
    res = runner.invoke(app, ["fsm-identify", str(path), "--poles", "3", "--zeros", "0", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    est = out["fsm_parameters"]["parameters"]
    for name in ("g_pz_rad_per_V", "tau_amp_s", "zeta_pz", "omega_pz_rad_s"):
        assert est[name] == pytest.approx(getattr(p, name), rel=0.02)  # Eq. (17), issue 8: within 2 %
        assert out["fsm_parameters"]["std"][name] > 0
    assert out["estimate"]["fit_percent"] > 98.0
    text = runner.invoke(app, ["fsm-identify", str(path), "--poles", "3", "--zeros", "0"])
    assert text.exit_code == 0 and "+-" in text.output and "fit:" in text.output


def test_fsm_identify_bad_file_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,u,y\n0,1,2\n0.1,1\n", encoding="utf-8")
    res = runner.invoke(app, ["fsm-identify", str(bad), "--poles", "3", "--zeros", "0"])
    assert res.exit_code == 2
    assert f"{bad}:3:" in res.output


def test_fsm_identify_bad_orders_named(tmp_path):
    path = write_io_csv(tmp_path / "bench.csv", simulate_bench(identified_parameters(), duration_s=0.05, seed=3))
    res = runner.invoke(app, ["fsm-identify", str(path), "--poles", "3", "--zeros", "4"])
    assert res.exit_code == 2
    assert res.output.startswith("error: --zeros = 4") and "[0, 3]" in res.output


def test_fsm_job_options_and_frozen_result(tmp_path):
    # the job directly: options check their own bounds (OptionError naming the option as typed), the
    # result is frozen and its to_dict() is the command's JSON
    import dataclasses

    from mbs_jitter.jobs._base import OptionError
    from mbs_jitter.jobs.fsm import FsmOptions, run_fsm
    from mbs_jitter.scenario import load_scenario

    with pytest.raises(OptionError, match=r"^--delays-ms = 150"):
        FsmOptions(delays_ms=(1.0, 150.0))
    with pytest.raises(OptionError, match=r"^--duration-s = 0"):
        FsmOptions(duration_s=0.0)
    taken = tmp_path / "file"
    taken.write_text("x")
    with pytest.raises(ValueError, match="--plot"):
        FsmOptions(plot_dir=taken)
    res = run_fsm(load_scenario(None), FsmOptions(delays_ms=(10.0,), designs_only=True))
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.designs = ()  # type: ignore[misc]
    d = json.loads(json.dumps(res.to_dict()))
    assert d["budget"].startswith("rpe_max_rad, ape_max_rad and rpe_ok not computed")
    assert d["designs"][0]["delay_ms"] == pytest.approx(10.0, rel=1e-12) and d["designs"][0]["rpe_ok"] is None
    assert d["paper_findings"] == []  # nothing corrected, nothing found
    assert res.case is None and res.corrections == ()


def test_fsm_json_reports_the_camera_and_what_it_allows():
    # a fine-guidance sensor's rate (100 frames/s): the camera, its Nyquist limit (50 Hz), the crossover below
    # it and the jitter left at the mirror case's SADM lines: f_mu = mu w_SA N_red / alpha_full
    # = 64 x 0.0042 x 160 / 1 = 43.008 Hz (issue 21; reference-case.md) and its harmonics
    res = runner.invoke(app, ["fsm", "--delays-ms", "1,20", "--frame-rate-hz", "100", "--designs-only", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    assert (out["camera_model"], out["frame_rate_hz"]) == ("sampled", 100.0)
    assert out["exposure_s"] == pytest.approx(0.01, rel=1e-12) and out["camera"]["nyquist_hz"] == 50.0
    assert out["ccd_bandwidth_hz"] is None and "unit circle" in out["margins"]
    assert out["line_frequencies_hz"] == pytest.approx([43.008, 86.016, 129.024], rel=1e-12)
    for d in out["designs"]:
        assert d["camera_model"] == "sampled" and d["nyquist_hz"] == 50.0
        assert d["crossover_hz"] < 50.0 and d["met"]
        assert d["crossover_over_nyquist"] == pytest.approx(d["crossover_hz"] / 50.0, rel=1e-12)
        rows = d["line_rejection"]
        assert [r["frequency_hz"] for r in rows] == pytest.approx(out["line_frequencies_hz"], rel=1e-12)
        for r in rows:
            assert r["rejected"] == (r["residual_ratio"] < 1.0)
            assert r["residual_db"] == pytest.approx(20 * math.log10(r["residual_ratio"]), rel=1e-12)
            # 43 Hz is below 50 Hz: seen at its own frequency; 86 Hz aliases to 100 - 86 = 14 Hz
            assert r["above_nyquist"] == (r["frequency_hz"] > 50.0)
        assert rows[1]["alias_hz"] == pytest.approx(100.0 - 86.016, rel=1e-9)
    text = runner.invoke(app, ["fsm", "--delays-ms", "1", "--frame-rate-hz", "100", "--designs-only"])
    assert text.exit_code == 0 and "Nyquist 50 Hz" in text.output and "43.01 Hz" in text.output


def test_fsm_paper_lowpass_camera_gives_the_former_design():
    # the paper's literal reading: a 10 Hz first-order low-pass and a pure delay; crossover 53.9 Hz at 1 ms
    # (README, the designs before the sampled camera) although 10 frames/s cannot support a loop above 5 Hz
    res = runner.invoke(app, ["fsm", "--delays-ms", "1", "--camera", "paper-lowpass", "--designs-only", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    (d,) = out["designs"]
    assert out["camera_model"] == "paper-lowpass" and out["ccd_bandwidth_hz"] == 10.0 and out["exposure_s"] is None
    assert d["crossover_hz"] == pytest.approx(53.9, abs=0.05) and "exact delay" in out["margins"]


@pytest.mark.parametrize("args,option", [
    (["--frame-rate-hz", "0"], "--frame-rate-hz"),
    (["--frame-rate-hz", "2000"], "--frame-rate-hz"),
    (["--camera", "ideal"], "--camera"),
    (["--exposure-fraction", "1.5"], "--exposure-fraction"),
    # 300 frames/s: a frame period of 3.33 ms is not a whole number of 0.2 ms structure steps; refused before
    # any design or simulation
    (["--frame-rate-hz", "300", "--duration-s", "22", "--switch-on-s", "5"], "--frame-rate-hz"),
    (["--frame-rate-hz", "100", "--exposure-fraction", "0.33", "--duration-s", "22", "--switch-on-s", "5"],
     "--exposure-fraction"),
])
def test_fsm_bad_camera_options_refused_in_one_line(args, option):
    res = runner.invoke(app, ["fsm", "--delays-ms", "1", *args])
    assert res.exit_code == 2, res.output
    assert res.output.startswith(f"error: {option}") and len(res.output.strip().splitlines()) == 1


@pytest.mark.parametrize("line,key", [
    ("fsm_frame_rate_hz = 300.0", "fsm_frame_rate_hz"),       # 3.33 ms: not a whole number of 0.2 ms steps
    ("fsm_frame_rate_hz = 5000.0", "fsm_frame_rate_hz"),      # above 1000 frames/s
    ("fsm_camera = \"ideal\"", "fsm_camera"),
    ("fsm_exposure_fraction = 0.0", "fsm_exposure_fraction"),
])
def test_budget_camera_keys_validated_naming_the_file_and_key(tmp_path, line, key):
    text = reference_scenario_path().read_text(encoding="utf-8")
    assert "\n[budget]\n" in text
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("\n[budget]\n", f"\n[budget]\n{line}\n", 1), encoding="utf-8")
    res = runner.invoke(app, ["fsm", str(bad), "--designs-only"])
    assert res.exit_code == 2, res.output
    assert str(bad) in res.output and key in res.output


def test_budget_camera_keys_are_the_fsm_defaults(tmp_path):
    # [budget] fsm_frame_rate_hz and fsm_camera set the designs when no option is given
    text = reference_scenario_path().read_text(encoding="utf-8")
    scen = tmp_path / "s.toml"
    scen.write_text(text.replace("\n[budget]\n", "\n[budget]\nfsm_frame_rate_hz = 100.0\nfsm_exposure_fraction = 0.5\n",
                                 1), encoding="utf-8")
    res = runner.invoke(app, ["fsm", str(scen), "--delays-ms", "10", "--designs-only", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    assert (out["camera_model"], out["frame_rate_hz"]) == ("sampled", 100.0)
    assert out["exposure_s"] == pytest.approx(0.005, rel=1e-12)


def test_fsm_identify_a_constant_output_is_refused_naming_the_file(tmp_path):
    # a disconnected sensor (y = 0 throughout) was identified: poles at -6e-4 rad/s, "fit: nan %"
    data = simulate_bench(identified_parameters(), duration_s=0.05, seed=3)
    path = write_io_csv(tmp_path / "bench.csv", type(data)(t_s=data.t_s, u=data.u, y=0.0 * data.y, source="test"))
    res = runner.invoke(app, ["fsm-identify", str(path), "--poles", "3", "--zeros", "0"])
    assert res.exit_code == 2, res.output
    assert res.output.strip() == f"error: {path}: the output y is constant: nothing to identify (a sensor not connected?)"
