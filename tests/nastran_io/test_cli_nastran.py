"""``mbs-jitter nastran FILE [--deck] [--interface --units] [--wtmass] [--json]``: the summary, the MEFFMASS
tables per subcase and the weight checks in the JSON, skipped blocks in one warning line, the hybrid
model (from MEFFMASS too), the interface check, exit 2 naming file, line and block."""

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


# ---- runs with MEFFMASS and weight checks (nastran_io.synthetic: the real MSC / NX layouts)

def _run_file(tmp_path, name, **kw):
    from nastran_io.synthetic import chain_model, run_text

    model = chain_model(kw.pop("n_grids", 10), wtmass=kw.pop("wtmass", 1.0))
    p = tmp_path / name
    p.write_text(run_text(model, **kw), encoding="latin-1")
    return model, p


def test_json_meffmass_per_subcase_and_weight_checks(tmp_path):
    model, p = _run_file(tmp_path, "nx.f06", flavour="NX", weight_check=True)
    res = runner.invoke(app, ["nastran", str(p), "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    (sc,) = out["subcases"]
    m = sc["meffmass"]
    q = model.meffmass(np.zeros(3))
    assert m["n_modes"] == 54 and m["modes"] == list(range(1, 55))
    for key, exact in (("participation_factors", q["pf"]), ("effective_mass", q["em"]),
                       ("effective_weight", q["ew"]), ("effective_mass_fraction", q["fraction"])):
        assert np.array(m[key]).shape == (54, 6)
        np.testing.assert_allclose(m[key], exact, rtol=5.0000001e-7, atol=0)   # 7 printed digits
    assert np.array(m["total_effective_mass_fraction"]).shape == (6,)
    np.testing.assert_allclose(m["a_set_rigid_body_mass_matrix"], q["aset"], rtol=5.0000001e-7, atol=1e-300)
    assert np.array(m["effective_mass_matrix"]).shape == (6, 6)
    assert [w["set"] for w in out["weight_checks"]] == ["G", "N", "F", "A"]
    assert "mass" in out["weight_checks"][0] and "percent_change_matrix" in out["weight_checks"][2]
    np.testing.assert_allclose(out["weight_checks"][1]["mass_matrix"], model.weight_sets(np.zeros(3))["N"],
                               rtol=5.0000001e-7, atol=1e-300)
    # the skipped blocks: listed in the JSON, and one warning line on stderr
    assert {"name": "EIGENVALUE ANALYSIS SUMMARY", "line": out["blocks_skipped"][0]["line"]} in out["blocks_skipped"]
    assert res.stderr.count("warning:") == 1 and "EIGENVALUE ANALYSIS SUMMARY (line" in res.stderr
    # a run without MEFFMASS says null
    res = runner.invoke(app, ["nastran", str(DATA / "pynastran_beam_modes/beam_modes.f06"), "--json"])
    assert json.loads(res.stdout)["subcases"][0]["meffmass"] is None


def test_plain_table_lists_meffmass_and_weight_sets(tmp_path):
    _model, p = _run_file(tmp_path, "nx.f06", flavour="NX", weight_check=True)
    res = runner.invoke(app, ["nastran", str(p)])
    assert res.exit_code == 0, res.output
    assert "meffmass   subcase 1 (superelement 0): 54 modes" in res.stdout
    assert "weight     WEIGHT CHECK set F" in res.stdout and "change from the G set" in res.stdout


def test_hybrid_from_meffmass_and_wtmass_option(tmp_path):
    """No echo and no effective weight: WTMASS is unknown and the message says --wtmass; given, the
    GPWG M0 x WTMASS is the mass (chain mass 2.5e-2 deck units x WTMASS 0.00259)."""
    model, p = _run_file(tmp_path, "w.f06", flavour="MSC", reference_point=1, echo="none", wtmass=0.00259,
                         meffmass=("summary", "fraction", "pf", "em"))
    res = runner.invoke(app, ["nastran", str(p), "--interface", "1", "--units", "SI", "--json"])
    assert res.exit_code == 2 and "--wtmass" in res.output
    res = runner.invoke(app, ["nastran", str(p), "--interface", "1", "--units", "SI", "--wtmass", "0.00259", "--json"])
    assert res.exit_code == 0, res.output
    h = json.loads(res.stdout)["hybrid"]
    np.testing.assert_allclose(np.array(h["D_P"])[0, 0], 0.00259 * model.rigid_mass(model.xyz[0])[0, 0],
                               rtol=1e-6, atol=0)
    assert np.array(h["L_P"]).shape == (6, 54) and any("WTMASS = 0.00259 (given)" in a for a in h["assumptions"])
    res = runner.invoke(app, ["nastran", str(p), "--interface", "1", "--units", "SI", "--wtmass", "-1"])
    assert res.exit_code == 2 and "--wtmass" in res.output


def test_unclamped_interface_refused_or_warned(tmp_path):
    _model, p = _run_file(tmp_path, "c.f06", flavour="MSC", reference_point=1)
    res = runner.invoke(app, ["nastran", str(p), "--interface", "4", "--units", "SI"])
    assert res.exit_code == 2 and "interface grid 4 is not constrained" in res.output
    res = runner.invoke(app, ["nastran", str(p), "--interface", "4", "--units", "SI", "--allow-unclamped-interface",
                              "--json"])
    assert res.exit_code == 0, res.output
    assert "interface grid 4 is not constrained" in res.stderr
    assert any("interface grid 4" in w for w in json.loads(res.stdout)["warnings"])


def test_not_a_run_and_damaged_block_exit_2(tmp_path):
    p = tmp_path / "passwd"
    p.write_text("root:x:0:0:root:/root:/bin/bash\n")
    res = runner.invoke(app, ["nastran", str(p), "--json"])
    assert res.exit_code == 2 and str(p) in res.output and "not a Nastran f06" in res.output
    _model, q = _run_file(tmp_path, "d.f06", flavour="MSC")
    lines = q.read_text("latin-1").split("\n")
    k = next(i for i, t in enumerate(lines) if t.startswith("  20 ") and i > 300)   # a MEFFMASS row
    q.write_text("\n".join(lines[:k] + lines[k + 1:]), encoding="latin-1")
    res = runner.invoke(app, ["nastran", str(q), "--json"])
    assert res.exit_code == 2 and f"line {k + 1}" in res.output and "block MODAL" in res.output
    assert res.stdout == ""


def test_devices_fifos_and_folders_are_refused_without_waiting(tmp_path):
    # /dev/zero, a FIFO and a folder given as the f06, the deck or the punch file: exit 2 and one
    # line naming the file, at once (a FIFO would otherwise wait for a writer forever)
    import os
    import subprocess
    import sys

    fifo = tmp_path / "run.f06"
    os.mkfifo(fifo)
    good = Path(__file__).resolve().parents[1] / "data" / "nastran" / "pynastran_beam_modes" / "beam_modes.f06"
    for args, shown in (([str(fifo)], f"{fifo}, line 0, block file: is a FIFO"),
                        (["/dev/zero"], "/dev/zero, line 0, block file: is a character device"),
                        ([str(tmp_path)], "block file: is a folder"),
                        ([str(good), "--deck", "/dev/urandom", "--interface", "1", "--units", "in-lbf-s"],
                         "--deck = '/dev/urandom': must be an existing file")):
        res = subprocess.run([sys.executable, "-m", "mbs_jitter", "nastran", *args], capture_output=True, text=True,
                             timeout=60)
        assert res.returncode == 2, (args, res.stderr)
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and shown in lines[0], (args, res.stderr)
