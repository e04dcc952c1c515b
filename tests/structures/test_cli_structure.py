"""Tests of ``mbs-jitter structure`` (mbs_jitter.cli_structure)."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from mbs_jitter.cli import app
from structures import cache

runner = CliRunner()


@pytest.fixture(autouse=True)
def tmp_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path / "cache"))


def test_antenna_json_fields():
    res = runner.invoke(app, ["structure", "--appendage", "antenna", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    for key in ("n_nodes", "n_dof", "mass_kg", "com_m", "inertia_at_p_kg_m2", "frequencies_hz",
                "effective_mass_fraction", "mesh"):
        assert key in out
    # boom rho A L + 15 kg reflector (reference-case.md)
    boom = 2700.0 * np.pi / 4 * (0.05**2 - 0.046**2) * 1.5
    np.testing.assert_allclose(out["mass_kg"], boom + 15.0, rtol=1e-10)
    assert len(out["effective_mass_fraction"]) == 6
    assert np.shape(out["inertia_at_p_kg_m2"]) == (3, 3)


def test_scenario_structure_table_and_model_of(tmp_path):
    scen = tmp_path / "s.toml"
    scen.write_text(
        "[appendages.north_wing.structure]\nkind = \"wing\"\nmodel = \"beam\"\nmin_modes = 4\n"
        "[appendages.south_wing]\nmodel_of = \"north_wing\"\n",
        encoding="utf-8",
    )
    res = runner.invoke(app, ["structure", str(scen), "--appendage", "south_wing", "--modes", "3", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert len(out["frequencies_hz"]) == 3
    assert "frame beams a panel" in out["mesh"]
    # the table view prints the same mass
    res2 = runner.invoke(app, ["structure", str(scen), "--appendage", "north_wing"])
    assert res2.exit_code == 0 and f"{out['mass_kg']:.6g}" in res2.stdout


def test_bad_scenario_names_the_key(tmp_path):
    scen = tmp_path / "bad.toml"
    scen.write_text("[appendages.north_wing.structure]\nkind = \"wing\"\npanel_thick = 0.02\n", encoding="utf-8")
    res = runner.invoke(app, ["structure", str(scen), "--appendage", "north_wing"])
    assert res.exit_code == 2
    assert "panel_thick" in res.output and "bad.toml" in res.output
    res = runner.invoke(app, ["structure", "--appendage", "boom"])
    assert res.exit_code == 2 and "boom" in res.output
