"""``mbs-jitter nastran FILE [--deck] [--interface --units] [--json]``."""

import json
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from mbs_jitter.cli import app

DATA = Path(__file__).resolve().parents[1] / "data" / "nastran"
runner = CliRunner()


def test_json_summary_fields():
    res = runner.invoke(app, ["nastran", str(DATA / "pynastran_ha145e/ha145e.f06"), "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["flavour"] == "MSC" and out["version"] == "stamp 4/28/98"
    (sc,) = out["subcases"]
    # ha145e.f06: 37 eigenvalues, 4 eigenvectors, first 3.434399E+01 Hz; GPWG ref 17, mass 4.000018E-02
    assert (sc["id"], sc["n_modes"], sc["n_eigenvectors"]) == (1, 37, 4)
    np.testing.assert_allclose(sc["frequencies_hz"][0], 34.34399, rtol=1e-12, atol=0)
    assert out["gpwg"]["reference_point"] == 17
    np.testing.assert_allclose(out["gpwg"]["mass"], 4.000018e-02, rtol=1e-12, atol=0)
    assert out["meffmass"] is False and "REAL EIGENVECTOR" in out["blocks_seen"]


def test_interface_prints_hybrid_model():
    res = runner.invoke(app, ["nastran", str(DATA / "pynastran_beam_modes/beam_modes.f06"), "--deck",
                              str(DATA / "pynastran_beam_modes/beam_modes.dat"), "--interface", "1",
                              "--units", "in-lbf-s", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    D = np.array(out["hybrid"]["D_P"])
    # GPWG mass 2.610514E-02 lbf s^2/in x 175.1268 kg per (lbf s^2/in)
    np.testing.assert_allclose(D[0, 0], 2.610514e-02 * 4.4482216152605 / 0.0254, rtol=1e-6, atol=0)
    assert np.array(out["hybrid"]["L_P"]).shape == (6, 10)
    assert out["deck"]["grids"] == 12


def test_plain_text_table():
    res = runner.invoke(app, ["nastran", str(DATA / "pyyeti_with_se/with_se.out")])
    assert res.exit_code == 0, res.output
    assert "flavour    NX" in res.stdout and "superelement 200" in res.stdout


def test_parse_error_exits_2_with_file_line_block():
    path = DATA / "broken/beam_modes_TRUNCATED_mid_eigenvector4.f06"
    res = runner.invoke(app, ["nastran", str(path)])
    assert res.exit_code == 2
    assert str(path) in res.output and "line 540" in res.output and "REAL EIGENVECTOR" in res.output


def test_interface_without_units_exits_2():
    res = runner.invoke(app, ["nastran", str(DATA / "pynastran_beam_modes/beam_modes.f06"), "--interface", "1"])
    assert res.exit_code == 2 and "--units" in res.output
