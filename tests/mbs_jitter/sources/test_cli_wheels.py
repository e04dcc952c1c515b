"""``mbs-jitter wheels``: the sweep and the per-source budget on the command line; bad input in one line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from mbs_jitter.cli import app

runner = CliRunner()
EXAMPLES = Path(__file__).resolve().parents[3] / "examples"

SOURCES = """
[sources]
seed = 4
[sources.wheel_models.w]
polar_inertia_kg_m2 = 0.06
radial_force = { harmonics = [1.0, 2.0], coefficients = [1.0e-5, 1.0e-6], unit = "kg m" }
radial_torque = { harmonics = [1.0], coefficients = [2.0e-6], unit = "kg m^2" }
[sources.wheels.rw1]
model = "w"
position_m = [0.4, 0.4, -0.6]
axis = [0.0, 0.0, 1.0]
speed = { profile = "constant", rpm = 1200.0 }
[sources.wheels.rw2]
model = "w"
position_m = [-0.4, 0.4, -0.6]
axis = [1.0, 0.0, 0.0]
speed = { profile = "constant", rpm = 1370.0 }
[sources.harmonic.cryo]
kind = "force"
position_m = [0.0, 0.0, 1.2]
direction = [1.0, 0.0, 0.0]
fundamental_hz = 50.0
harmonics = [1.0]
amplitudes = [0.2]
"""


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    p = tmp_path_factory.mktemp("wheels") / "s.toml"
    p.write_text((EXAMPLES / "direct_entry.toml").read_text() + SOURCES)
    return p


def test_json_sweep_and_budget(scenario, tmp_path):
    r = runner.invoke(app, ["wheels", str(scenario), "--speeds-rpm", "300,900,2400", "--no-crossings", "--json",
                            "--plot", str(tmp_path)])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["sweep"]["speeds_rpm"] == [300.0, 900.0, 2400.0]
    assert d["sources"] == {"rw1": "wheel", "rw2": "wheel", "cryo": "harmonic", "sadm": "sadm"}
    c = {x["name"]: x for x in d["budget"]["contributions"]}
    assert c["sadm"]["kind"] == "sadm" and c["sadm"]["rpe_variance_rad2"]["y"] > 0.0
    for a in "xyz":  # the variances add up to the total's
        tot = d["budget"]["total"]["rpe_variance_rad2"][a]
        assert sum(x["rpe_variance_rad2"][a] for x in c.values()) == pytest.approx(tot, rel=1e-12)
    for a in "xyz":
        assert d["time_check"]["ratio_rpe_frequency_to_time"][a] == pytest.approx(1.0, abs=0.05)
    # the hub carries the wheels' momentum: I_p Omega per wheel along its axis
    h = np.array(d["angular_momentum_N_m_s"]["value"])
    w = 2 * np.pi / 60
    np.testing.assert_allclose(h, [0.06 * 1370 * w, 0.0, 0.06 * 1200 * w], rtol=1e-12)
    assert sorted(Path(f).name for f in d["figures"]) == ["sources_contributions.png", "wheels_campbell.png",
                                                          "wheels_speed_sweep.png"]
    assert all(Path(f).stat().st_size > 1000 for f in d["figures"])


def test_table(scenario):
    r = runner.invoke(app, ["wheels", str(scenario), "--speeds-rpm", "500,1000", "--no-time-check", "--no-sadm"])
    assert r.exit_code == 0, r.output
    assert "sadm " not in r.stdout.split("speed sweep:")[0].split("total")[0]
    assert "speed sweep:" in r.stdout and "rw1" in r.stdout and "total" in r.stdout
    assert "time-domain check" not in r.stdout


@pytest.mark.parametrize("args, text", [
    (["--speeds-rpm", "-5"], "--speeds-rpm = -5.0: must be a number in (0, 20000] rpm"),
    (["--speeds-rpm", "1,x"], "--speeds-rpm must be a comma-separated list"),
    (["--sadm-mu", "0"], "--sadm-mu = 0: must be a whole number in [1, 256]"),
])
def test_bad_options(scenario, args, text):
    r = runner.invoke(app, ["wheels", str(scenario)] + args)
    assert r.exit_code == 2
    assert text in r.output


def test_scenario_without_sources():
    r = runner.invoke(app, ["wheels", str(EXAMPLES / "direct_entry.toml")])
    assert r.exit_code == 2
    assert "no [sources] table" in r.output and len(r.output.strip().splitlines()) == 1


def test_ramp_has_no_frequency_budget(tmp_path):
    text = (EXAMPLES / "direct_entry.toml").read_text() + SOURCES.replace(
        'speed = { profile = "constant", rpm = 1200.0 }',
        'speed = { profile = "zero_crossing", rpm_start = -300.0, rpm_end = 300.0, start_s = 0.0, end_s = 10.0 }')
    p = tmp_path / "ramp.toml"
    p.write_text(text)
    r = runner.invoke(app, ["wheels", str(p), "--speeds-rpm", "400,800", "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["budget"] is None and d["time_check"] is None
    assert any("a wheel's speed is not constant" in a for a in d["assumptions"])
    assert d["sweep"]["speeds_rpm"][0] == 400.0
