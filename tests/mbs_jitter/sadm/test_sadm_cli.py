"""Tests of ``mbs-jitter sadm`` (mbs_jitter.cli.sadm, mbs_jitter.jobs.sadm)."""

import json
import math

import pytest
from typer.testing import CliRunner

from mbs_io import file_mode
from mbs_jitter.cli import app
from mbs_jitter.scenario import load_scenario, reference_scenario_path

runner = CliRunner()
REFERENCE_TEXT = reference_scenario_path().read_text(encoding="utf-8")


def _scenario(tmp_path, sadm_lines: str, name: str = "s.toml"):
    """The reference scenario with ``sadm_lines`` in its ``[sadm]`` table."""
    p = tmp_path / name
    p.write_text(REFERENCE_TEXT.replace("\n[sadm]\n", "\n[sadm]\n" + sadm_lines, 1), encoding="utf-8")
    return p


def test_json_output_has_the_figures_of_merit():
    res = runner.invoke(app, ["sadm", "--mu", "4", "--duration-s", "30", "--n-wings", "1", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    for key in ("fundamental_hz", "mean_output_speed_deg_s", "torque_peaks", "steps_per_s", "wall_s", "assumptions"):
        assert key in out
    assert math.isclose(out["fundamental_hz"], 3.024, rel_tol=1e-12)  # paper: 4 micro-steps -> 3.024 Hz
    assert math.isclose(out["mean_output_speed_deg_s"], 0.0042, rel_tol=5e-3)
    amps = [p["amp_N_m"] for p in out["torque_peaks"]]
    assert amps == sorted(amps, reverse=True) and all(0 < p["f_hz"] <= 60 for p in out["torque_peaks"])
    # the reference case's gearbox stiffness (reference.toml: calibrated to 1e3 N m/rad), an assumption
    assert out["assumptions"]["k_gear_N_m_per_rad"] == 1e3 and "r_ohm" not in out["assumptions"]
    assert out["figures"] == [] and out["mu"] == 4 and out["duration_s"] == 30.0


def test_n_red_and_fidelity_options():
    res = runner.invoke(app, ["sadm", "--mu", "64", "--n-red", "160", "--duration-s", "10", "--fidelity", "averaged",
                              "--n-wings", "1", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert math.isclose(out["fundamental_hz"], 43.008, rel_tol=1e-12)  # reference-case.md, N_red = 160
    assert out["fidelity"] == "averaged"


def test_text_output_and_scenario_file(tmp_path):
    sc = _scenario(tmp_path, "mu = 2\nn_wings = 1\nduration_s = 10.0\n")
    res = runner.invoke(app, ["sadm", str(sc)])
    assert res.exit_code == 0, res.output
    assert "fundamental_hz" in res.stdout and "1.512" in res.stdout  # 2 x 0.756 Hz
    assert "assumptions:" in res.stdout


def test_bad_input_exits_with_a_named_error(tmp_path):
    res = runner.invoke(app, ["sadm", "--mu", "0", "--duration-s", "1"])
    assert res.exit_code == 2 and res.stderr.strip() == "error: --mu = 0: must be a whole number in [1, 256]"
    res = runner.invoke(app, ["sadm", "--fidelity", "exact"])
    assert res.exit_code == 2
    assert "--fidelity = 'exact': must be one of 'switched', 'averaged', 'ideal', 'averaged-multirate'" in res.stderr
    sc = _scenario(tmp_path, "\nk_gear = 5.0\n", "bad.toml")
    line = 1 + REFERENCE_TEXT.split("\n[sadm]\n")[0].count("\n") + 3  # two lines below [sadm]
    res = runner.invoke(app, ["sadm", str(sc)])
    assert res.exit_code == 2, res.output
    assert f"{sc}:{line}: unknown key 'sadm.k_gear'" in res.stderr


@pytest.mark.parametrize("text, words", [
    ("", "missing value for key 'name'"),                                          # an empty file
    ('name = "x"\n[hub]\nmass_kg = -3.0\ninertia_kg_m2 = [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]\n[sadm]\nmu = 2\n',
     "key 'hub.mass_kg'"),                                                         # the rest of the file counts too
    ('name = "x"\ncolour = "red"\n[hub]\nmass_kg = 3.0\ninertia_kg_m2 = [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]\n',
     "unknown key 'colour'"),
])
def test_the_whole_scenario_is_validated(tmp_path, text, words):
    sc = tmp_path / "s.toml"
    sc.write_text(text, encoding="utf-8")
    res = runner.invoke(app, ["sadm", str(sc), "--duration-s", "10"])
    assert res.exit_code == 2, res.output
    assert words in res.stderr and str(sc) in res.stderr
    assert "Traceback" not in res.output and "pydantic" not in res.output


def test_too_short_a_duration_says_the_shortest_that_works():
    # electrical period 4 / f_full = 4 / (0.0042 deg/s x 180 / 1 deg) = 5.29 s (reference-case.md);
    # with 20 % skipped the run needs 5.29 / 0.8 = 6.61 s, rounded up to 6.7 s
    res = runner.invoke(app, ["sadm", "--duration-s", "1"])
    assert res.exit_code == 2, res.output
    assert res.stderr.startswith("error: --duration-s = 1.0: must be >= 6.7 s: the analysis needs one whole "
                                 "electrical period (5.29 s")
    assert res.stderr.count("\n") == 1
    res = runner.invoke(app, ["sadm", "--duration-s", "1", "--skip-s", "0.2"])
    assert res.exit_code == 2 and "must be >= 5.5 s" in res.stderr  # 0.2 + 5.29 s, rounded up
    res = runner.invoke(app, ["sadm", "--duration-s", "6.7", "--n-wings", "1", "--json"])
    assert res.exit_code == 0, res.output  # the duration it proposes works


def test_speed_schedule_of_the_scenario_is_read(tmp_path):
    sc = load_scenario(_scenario(tmp_path, "speed_schedule = [[50.0, -0.0042]]\nmu = 16\n"))
    assert sc.tables()[0].speed_schedule == ((50.0, -0.0042),) and sc.tables()[0].mu == 16


def test_plot_path_checked_before_the_work(tmp_path):
    existing = tmp_path / "figures"
    existing.write_text("not a folder", encoding="utf-8")
    res = runner.invoke(app, ["sadm", "--duration-s", "30", "--plot", str(existing)])
    assert res.exit_code == 2
    assert res.stderr.strip() == f"error: --plot {existing}: exists and is not a folder"
    assert res.stdout == ""  # nothing was simulated or printed
    res = runner.invoke(app, ["sadm", "--plot", "/proc/sadm_figures"])
    assert res.exit_code == 2 and "--plot /proc/sadm_figures: cannot write under /proc" in res.stderr


def test_plot_writes_the_figures(tmp_path):
    res = runner.invoke(app, ["sadm", "--mu", "4", "--duration-s", "8", "--n-wings", "1", "--skip-s", "2", "--json",
                              "--plot", str(tmp_path / "fig")])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    names = sorted(p.name for p in (tmp_path / "fig").iterdir())
    assert names == ["sadm_position_rate.png", "sadm_spectra.png", "sadm_torques.png"]
    assert len(out["figures"]) == 3
    for p in (tmp_path / "fig").iterdir():
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert p.stat().st_mode & 0o777 == file_mode()  # an ordinary file's mode (0644 under umask 022)
