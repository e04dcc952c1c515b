"""The modes of the real Nastran runs in the viewer (no browser): the scene holds the run's grids
and elements, the mode shapes are the printed eigenvectors; the geometry from the deck, or from
the f06's sorted bulk echo when no deck is given. The browser test is test_viewer_browser_real_runs.py."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from mbs_jitter.cli import app
from mbs_jitter.viewer import appendage_mode_scene, nastran_appendage_modes
from nastran_io import NastranDataError
from viewer_helpers import NASTRAN

REAL = NASTRAN / "real_runs"
COFE_F06 = REAL / "cofe__svanberg_beam_modes.f06"
COFE_DAT = REAL / "cofe__svanberg_beam_modes.dat"   # INCLUDE 'svanberg.bdf'
runner = CliRunner()

_NUM = r"[-+]?\d\.\d+E[-+]\d+|0\.0"


def printed_vectors(path: Path) -> list[dict[int, np.ndarray]]:
    """Grid rows (T1..R3) of each R E A L   E I G E N V E C T O R   N O . block, read from the text."""
    out, cur = [], None
    for t in path.read_text(encoding="latin-1").splitlines():
        if "R E A L   E I G E N V E C T O R   N O ." in t:
            cur = {}
            out.append(cur)
        elif cur is not None:
            m = re.match(rf"^\s+(\d+)\s+G\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s*$", t)
            if m:
                cur[int(m.group(1))] = np.array([float(m.group(k)) for k in range(2, 8)])
            elif t.startswith("1"):
                cur = None
    return out


def test_cofe_modes_on_the_deck_grids():
    modes, report = nastran_appendage_modes(COFE_F06, COFE_DAT, interface_grid=1, units="SI")
    # cofe f06 REAL EIGENVALUES: CYCLES 4.646440E+01 ... 2.366242E+03 (10 modes, 10 eigenvectors)
    np.testing.assert_allclose(modes.frequencies_hz[[0, 1, 9]], [46.46440, 146.9333, 2366.242], rtol=1e-6)
    sh = modes.shapes
    # svanberg.bdf: GRID 1..6 at x = 0, 1, ..., 5 m (SI run), grid 1 the origin of Ra; 5 CBEAM 1-2 ... 5-6
    np.testing.assert_allclose(sh.nodes_m, np.column_stack([np.arange(6.0), np.zeros(6), np.zeros(6)]), atol=0)
    assert sorted(map(tuple, np.sort(sh.edges, axis=1))) == [(0, 1), (1, 2), (2, 3), (3, 4), (4, 5)]
    assert sh.triangles.shape == (0, 3)
    # the shapes are the printed translations (generalised mass 1.000000E+00: no scaling)
    vec = printed_vectors(COFE_F06)
    assert len(vec) == 10
    printed = np.array([[v[g][:3] for g in range(1, 7)] for v in vec])
    np.testing.assert_allclose(sh.phi, printed, rtol=1e-12, atol=0)
    # eigenvector 1 (4.646440E+01 Hz) bends in x-z: grid 6 T3 = 3.102603E-03, T1 and T2 below 1e-17
    np.testing.assert_allclose(sh.phi[0, 5], [-4.736124e-20, -5.618393e-18, 3.102603e-03], rtol=1e-12)
    assert report.drawn == {"CBEAM": 5}
    assert any("clamped at the interface grid 1 (SPC 123456" in n for n in modes.notes)
    assert any(n == f"geometry: deck {COFE_DAT}" for n in modes.notes)


def test_cofe_geometry_from_the_f06_bulk_echo_is_the_same():
    a, _ = nastran_appendage_modes(COFE_F06, COFE_DAT, interface_grid=1, units="SI")
    b, _ = nastran_appendage_modes(COFE_F06, None, interface_grid=1, units="SI")
    np.testing.assert_array_equal(a.shapes.nodes_m, b.shapes.nodes_m)
    np.testing.assert_array_equal(a.shapes.phi, b.shapes.phi)
    np.testing.assert_array_equal(a.shapes.edges, b.shapes.edges)
    assert "geometry: f06 sorted bulk data echo" in b.notes


def test_cofe_scene_animates_the_printed_shape():
    modes, _ = nastran_appendage_modes(COFE_F06, COFE_DAT, interface_grid=1, units="SI")
    scene = appendage_mode_scene(modes, 3, scale=0.1)
    (item,) = scene.items
    assert item.path == ("appendage", "cofe__svanberg_beam_modes", "body")
    # mode 3 (2.790229E+02 Hz): the morph target is the printed shape scaled so that the largest
    # displacement is 0.1 of the 5 m beam
    morph = item.morphs[0]
    printed = np.array([printed_vectors(COFE_F06)[2][g][:3] for g in range(1, 7)])
    k = 0.5 / np.abs(printed).max()
    np.testing.assert_allclose(morph, k * printed, rtol=1e-12, atol=1e-15)
    assert scene.title == "cofe__svanberg_beam_modes: cantilever mode 3, 279.023 Hz"


def test_view_command_cofe_json(tmp_path):
    page = tmp_path / "cofe.html"
    r = runner.invoke(app, ["view", "--nastran", str(COFE_F06), "--deck", str(COFE_DAT), "--interface-grid", "1",
                            "--units", "SI", "--mode", "2", "--html", str(page), "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["shown_mode"] == 2 and len(d["modes"]) == 10
    np.testing.assert_allclose(d["modes"][1]["frequency_hz"], 146.9333, rtol=1e-6)
    assert d["objects"] == ["appendage/cofe__svanberg_beam_modes/body"]
    assert "drawn: 5 CBEAM" in d["notes"]
    assert page.stat().st_size > 500_000


def test_view_command_without_deck_uses_the_echo_and_warns_of_an_unclamped_grid(tmp_path):
    # BAH_Plane (f06 sorted echo: 5 CBAR of the wing stick, SPC1 101 1246 1): a free half aircraft,
    # drawn all the same, with the warning that grid 1 is not clamped
    f06 = REAL / "pynastran__BAH_Plane.f06"
    r = runner.invoke(app, ["view", "--nastran", str(f06), "--interface-grid", "1", "--units", "in-lbf-s",
                            "--html", str(tmp_path / "bah.html"), "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert "drawn: 5 CBAR" in d["notes"] and "geometry: f06 sorted bulk data echo" in d["notes"]
    assert any(n.startswith("WARNING:") and "constrained in 1246 only" in n for n in d["notes"])
    # BAH_Plane.f06 REAL EIGENVALUES: mode 3 CYCLES 2.454016E+00 (modes 1 and 2: rigid, 3.7e-8 and 2.2e-7 Hz)
    np.testing.assert_allclose(d["modes"][2]["frequency_hz"], 2.454016, rtol=1e-6)


def test_view_without_deck_nor_echo_says_give_the_deck(tmp_path):
    f06 = REAL / "pynastran__bah_plane_qhh.f06"   # ECHO not printed
    with pytest.raises(NastranDataError, match=r"prints no sorted bulk data echo: give the deck \(--deck BDF\)"):
        nastran_appendage_modes(f06, None, interface_grid=1, units="in-lbf-s")
    r = runner.invoke(app, ["view", "--nastran", str(f06), "--interface-grid", "1", "--units", "in-lbf-s",
                            "--html", str(tmp_path / "x.html")])
    assert r.exit_code == 2 and "--deck BDF" in r.output
