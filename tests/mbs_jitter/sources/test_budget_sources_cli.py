"""``mbs-jitter budget`` with the scenario's sources: per-case contributions, ``--sources`` selection."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from mbs_jitter.cli import app

runner = CliRunner()
EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
SOURCES = """
[sources.wheel_models.w]
polar_inertia_kg_m2 = 0.06
radial_force = { harmonics = [1.0], coefficients = [1.0e-5], unit = "kg m" }
[sources.wheels.rw1]
model = "w"
position_m = [0.4, 0.4, -0.6]
axis = [0.0, 0.0, 1.0]
speed = { profile = "constant", rpm = 1200.0 }
"""
ARGS = ["--duration-s", "12", "--settle-s", "2", "--mu", "16", "--workers", "1", "--json"]


def test_unknown_source_refused_before_any_case():
    r = runner.invoke(app, ["budget", "--sources", "sadm,nope"] + ARGS)
    assert r.exit_code == 2
    assert "--sources = 'sadm,nope': no source named 'nope'; known: sadm, wheels" in r.output


@pytest.mark.slow
def test_contributions_per_case(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text((EXAMPLES / "direct_entry.toml").read_text() + SOURCES)
    r = runner.invoke(app, ["budget", str(p)] + ARGS)
    assert r.exit_code == 0, r.output
    case = json.loads(r.stdout)["cases"][0]
    assert set(case["contributions"]) == {"sadm", "rw1"}
    # the total's RMS RPE^2 is about the sum of the two independent sources' (lines apart)
    for a in "xy":
        s = sum(c["rpe_rms_rad"][a] ** 2 for c in case["contributions"].values())
        assert case["rpe_rms_rad"][a] ** 2 == pytest.approx(s, rel=0.15)
    r = runner.invoke(app, ["budget", str(p), "--sources", "wheels"] + ARGS)
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    case = doc["cases"][0]
    assert set(case["contributions"]) == {"rw1"}
    assert doc["assumptions"]["disturbances"].startswith("selected sources: rw1 (the SADM drives not simulated)")
    assert case["rpe_max_rad"]["x"] == pytest.approx(case["contributions"]["rw1"]["rpe_max_rad"]["x"], rel=1e-12)
