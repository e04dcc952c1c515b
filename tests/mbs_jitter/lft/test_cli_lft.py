"""The ``mbs-jitter lft`` command."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from mbs_jitter.cli import app

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "direct_entry.toml"
runner = CliRunner()


def test_lft_json_fields(tmp_path):
    text = EXAMPLE.read_text(encoding="utf-8") + """
[uncertainty]
tilt = "synchronised"
[uncertainty.appendages.north_wing]
frequency = { relative = 0.2, parameter = "array_frequency" }
[uncertainty.appendages.south_wing]
frequency = { relative = 0.2, parameter = "array_frequency" }
"""
    p = tmp_path / "s.toml"
    p.write_text(text, encoding="utf-8")
    png = tmp_path / "env.png"
    r = runner.invoke(app, ["lft", str(p), "--json", "--n-freq", "8", "--mu-modes", "1", "--plot", str(png)])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert set(d["blocks"]) == {"tau", "array_frequency"}
    for v in d["blocks"].values():
        assert 0 < v["after"] <= v["before"]
    assert d["max_eval_error"] < 1e-8
    assert d["mu_peak_upper"] >= d["mu_peak_lower"] >= 0
    assert d["worst_case_gain"]["gain"] >= d["worst_case_gain"]["nominal_gain"] * (1 - 1e-9)
    assert set(d["worst_case_gain"]["parameters"]) == {"tau", "array_frequency"}
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_lft_needs_an_uncertainty_table():
    r = runner.invoke(app, ["lft", str(EXAMPLE), "--json"])
    assert r.exit_code == 2
    assert "no [uncertainty] table" in r.stderr
