"""The ``mbs-jitter view`` command: scenes written to HTML, mode lists, errors with exit status 2."""

from __future__ import annotations

import importlib.util
import json

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from mbs_jitter.cli import app
from mbs_jitter.hybrid_assembly import flexible_frequencies_hz
from mbs_jitter.scenario import build_spacecraft, load_scenario
from viewer_helpers import NASTRAN, REPO

runner = CliRunner()
DIRECT = REPO / "examples" / "direct_entry.toml"
BEAM = NASTRAN / "pynastran_beam_modes"


def test_coupled_modes_listed_and_page_written(tmp_path):
    out = tmp_path / "c.html"
    r = runner.invoke(app, ["view", str(DIRECT), "--coupled", "2", "--tilt-deg", "30", "--html", str(out), "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    sc = build_spacecraft(load_scenario(DIRECT), tilt_deg=30.0)
    ref = flexible_frequencies_hz(sc, locked=True)  # drives locked, the command's default
    np.testing.assert_allclose([m["frequency_hz"] for m in d["modes"]], ref, rtol=1e-9, atol=0)
    assert d["shown_mode"] == 2
    # typed-in modal data have no geometry: said so, drawn as sticks
    assert any("rigid stick" in n for n in d["notes"])
    assert out.stat().st_size > 500_000  # the inlined meshcat viewer script
    assert "spacecraft/north_wing/joint/body" in d["objects"]


def test_playback_from_a_file(tmp_path):
    t = np.linspace(0.0, 2.0, 21)
    # a result as the project writes it: every variable with its units, the dataset with its assumptions
    ds = xr.Dataset({"att_x": ("time", 1e-4 * t, {"units": "rad"}),
                     "antenna_eta1": ("time", np.sin(t), {"units": "kg^1/2 m"})},
                    coords={"time": ("time", t, {"units": "s"})}, attrs={"assumptions": "a test history"})
    res = tmp_path / "r.nc"
    ds.to_netcdf(res, engine="h5netcdf" if importlib.util.find_spec("h5py") else "netcdf4")
    r = runner.invoke(app, ["view", str(DIRECT), "--result", str(res), "--time-scale", "3", "--html", str(tmp_path / "p.html")])
    assert r.exit_code == 0, r.output
    assert "playback of 2 s" in r.stdout and "att_x, antenna_eta1" in r.stdout
    assert "time scale 3 display s per simulated s" in r.stdout


@pytest.mark.parametrize("args, message", [
    (["--mode", "1"], "--mode K needs --appendage"),
    (["--coupled", "1", "--mode", "1"], "at most one of --mode, --coupled, --result"),
    (["--appendage", "north_wing", "--mode", "1"], "no mode shapes on geometry"),
    (["--appendage", "nowhere"], "no appendage named 'nowhere'"),
    (["--coupled", "99"], "coupled mode 99 outside"),
])
def test_bad_requests_exit_2(args, message, tmp_path):
    r = runner.invoke(app, ["view", str(DIRECT), *args, "--html", str(tmp_path / "x.html")])
    assert r.exit_code == 2, r.output
    assert message in r.output
    assert not (tmp_path / "x.html").exists()


def test_nastran_needs_units_and_grid(tmp_path):
    r = runner.invoke(app, ["view", "--nastran", str(BEAM / "beam_modes.f06"), "--deck", str(BEAM / "beam_modes.dat"),
                            "--html", str(tmp_path / "n.html")])
    assert r.exit_code == 2 and "--interface-grid G and --units U" in r.output
    r = runner.invoke(app, ["view", "--nastran", str(BEAM / "beam_modes.f06"), "--deck", str(BEAM / "beam_modes.dat"),
                            "--interface-grid", "1", "--units", "SI", "--mode", "3", "--html", str(tmp_path / "n.html")])
    assert r.exit_code == 0, r.output
    # beam_modes.f06 (tests/data/nastran/README.md): third frequency printed 2.674588E+03 Hz
    assert "cantilever mode 3, 2674.59 Hz" in r.stdout
    assert "drawn: 9 CBAR, 1 CBEAM" in r.stdout


@pytest.mark.slow
def test_reference_case_finite_element_wing_mode(tmp_path):
    # the built-in reference case has finite-element appendages (meshed on first use, then cached)
    r = runner.invoke(app, ["view", "--appendage", "north_wing", "--mode", "2", "--html", str(tmp_path / "w.html"), "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    from structures.reference import north_wing

    w = north_wing()
    np.testing.assert_allclose(d["modes"][1]["frequency_hz"], w.omega_rad_s[1] / (2 * np.pi), rtol=1e-12, atol=0)
    assert any("not sent" in n for n in d["notes"])  # the solid's interior nodes


@pytest.mark.slow
def test_playback_of_an_exudyn_run(tmp_path):
    # a short nonlinear run of the high-fidelity model (mbs_jitter.hifi), saved to netCDF, played back
    r = runner.invoke(app, ["hifi", "--duration-s", "0.3", "--compare-tilts", "0", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    run = tmp_path / "hifi_run.nc"
    ds = xr.open_dataset(run)
    n_modes = ds.sizes["mode"]
    ds.close()
    r = runner.invoke(app, ["view", "--result", str(run), "--magnification", "100", "--html", str(tmp_path / "h.html"),
                            "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    played = next(n for n in d["notes"] if n.startswith("result variables played back"))
    # every modal coordinate and both joint angles of the run are read (stacked layout)
    assert played.count("_eta") == n_modes and "theta_north_wing" in played and "theta_south_wing" in played


@pytest.mark.parametrize("args, message", [
    (["--html", "/proc/v.html"], "error: --html /proc/v.html: cannot write under /proc"),
    (["--scale", "0"], "error: --scale = 0.0: must be a number in (0, 10]"),
    (["--joints", "loose"], "error: --joints = 'loose': must be one of 'locked', 'free'"),
    (["--tilt-deg", "nan"], "error: --tilt-deg = nan: must be a number in [-360, 360] deg"),
    (["--port", "70000"], "error: --port = 70000: must be a whole number in [0, 65535]"),
])
def test_bad_options_exit_2_before_the_work(args, message):
    r = runner.invoke(app, ["view", str(DIRECT), *args])
    assert r.exit_code == 2, r.output
    assert r.stderr.strip() == message and r.stdout == ""


def test_html_onto_a_folder_is_refused_and_a_page_has_the_usual_mode(tmp_path):
    r = runner.invoke(app, ["view", str(DIRECT), "--html", str(tmp_path)])
    assert r.exit_code == 2 and r.stderr.strip() == f"error: --html {tmp_path}: is a folder, expected a file name"
    out = tmp_path / "v.html"
    r = runner.invoke(app, ["view", str(DIRECT), "--html", str(out)])
    assert r.exit_code == 0, r.output
    from mbs_io import file_mode

    assert out.stat().st_mode & 0o777 == file_mode()  # 0644 under umask 022: a page to share
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.html"]


def test_nastran_with_a_scenario_is_refused(tmp_path):
    r = runner.invoke(app, ["view", str(DIRECT), "--nastran", str(BEAM / "beam_modes.f06"), "--deck",
                            str(BEAM / "beam_modes.dat"), "--interface-grid", "1", "--units", "SI"])
    assert r.exit_code == 2, r.output
    assert "must be given without SCENARIO" in r.stderr


def test_a_missing_result_file_is_named(tmp_path):
    missing = tmp_path / "none.nc"
    r = runner.invoke(app, ["view", str(DIRECT), "--result", str(missing), "--html", str(tmp_path / "x.html")])
    assert r.exit_code == 2, r.output
    assert str(missing) in r.stderr and not (tmp_path / "x.html").exists()
