"""The modes of real Nastran runs in Debian's headless Chromium: the page ``mbs-jitter view --nastran``
writes holds the run's grids and elements, animates the printed eigenvector with its sign, and draws it.

Screenshots are kept under test-artifacts/viewer/ (git-ignored).
"""

from __future__ import annotations

import io
import re
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from mbs_jitter.cli import app
from viewer_helpers import NASTRAN, SCENE_TREE_JS, wait_ready

pytestmark = pytest.mark.browser

REAL = NASTRAN / "real_runs"
COFE_F06 = REAL / "cofe__svanberg_beam_modes.f06"
COFE_DAT = REAL / "cofe__svanberg_beam_modes.dat"   # INCLUDE 'svanberg.bdf'
_NUM = r"[-+]?\d\.\d+E[-+]\d+|0\.0"


def printed_vector(path: Path, mode: int) -> dict[int, np.ndarray]:
    """Grid rows (T1..R3) of R E A L   E I G E N V E C T O R   N O . ``mode``, read from the text."""
    rows, inside = {}, False
    for t in path.read_text(encoding="latin-1").splitlines():
        m = re.search(r"R E A L   E I G E N V E C T O R   N O \.\s+(\d+)", t)
        if m:
            inside = int(m.group(1)) == mode
        elif inside:
            r = re.match(rf"^\s+(\d+)\s+G\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s*$", t)
            if r:
                rows[int(r.group(1))] = np.array([float(r.group(k)) for k in range(2, 8)])
            elif t.startswith("1"):
                inside = False
    return rows


def _pixels(png: bytes) -> dict:
    """Centroids (row, column) and counts of the red (largest displacement) and blue (none) pixels."""
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float) / 255.0
    red = (img[..., 0] > 0.7) & (img[..., 1] < 0.5) & (img[..., 2] < 0.4)
    blue = (img[..., 2] > 0.7) & (img[..., 0] < 0.3) & (img[..., 1] < 0.5)
    out = {}
    for name, mask in (("red", red), ("blue", blue)):
        r, c = np.nonzero(mask)
        out[name] = (int(r.size), float(r.mean()) if r.size else np.nan, float(c.mean()) if c.size else np.nan)
    return out


def _write_page(tmp_path, f06, *extra) -> Path:
    page = tmp_path / f"{f06.stem}.html"
    r = CliRunner().invoke(app, ["view", "--nastran", str(f06), *extra, "--html", str(page)])
    assert r.exit_code == 0, r.output
    return page


def _at(browser, t_s: float, name: str, artifacts) -> tuple[float, dict]:
    """Pause the animation at display time ``t_s``; (morph influence, pixel centroids) there, the
    overlay panel hidden (its legend and the shown mode's row are red and blue too)."""
    browser.execute_script("document.getElementById('mbs-panel').style.display = 'none';"
                           f"viewer.animator.pause(); viewer.animator.seek({t_s});")
    time.sleep(0.4)
    infl = browser.execute_script(
        "return viewer.scene_tree.find(['meshcat','appendage','cofe__svanberg_beam_modes','body','lines',"
        "'<object>']).object.morphTargetInfluences[0]")
    png = browser.get_screenshot_as_png()
    (artifacts / f"{name}.png").write_bytes(png)
    return infl, _pixels(png)


def test_cofe_beam_mode_page(browser, tmp_path, artifacts):
    page = _write_page(tmp_path, COFE_F06, "--deck", str(COFE_DAT), "--interface-grid", "1", "--units", "SI",
                       "--mode", "1")
    browser.get(page.as_uri())
    wait_ready(browser)
    tree = set(browser.execute_script(SCENE_TREE_JS))
    base = "/meshcat/appendage/cofe__svanberg_beam_modes/body"
    assert f"{base}/lines/<object>" in tree      # the 5 CBEAM as lines
    assert f"{base}/<object>" not in tree        # no shell or solid: no triangles
    geo = browser.execute_script(
        "var o = viewer.scene_tree.find(['meshcat','appendage','cofe__svanberg_beam_modes','body','lines',"
        "'<object>']).object; return [o.type, Array.from(o.geometry.attributes.position.array),"
        "Array.from(o.geometry.index.array), Array.from(o.geometry.morphAttributes.position[0].array)];")
    kind, pos, index, morph = geo[0], np.reshape(geo[1], (-1, 3)), np.reshape(geo[2], (-1, 2)), np.reshape(geo[3], (-1, 3))
    assert kind == "LineSegments"
    # svanberg.bdf: GRID 1..6 at x = 0, 1, ..., 5 (m, SI run), relative to the interface grid 1;
    # CBEAM 1..5 join consecutive grids
    np.testing.assert_allclose(pos, np.column_stack([np.arange(6.0), np.zeros(6), np.zeros(6)]), atol=1e-6)
    assert sorted(map(tuple, np.sort(index, axis=1))) == [(0, 1), (1, 2), (2, 3), (3, 4), (4, 5)]
    # the morph target is the printed eigenvector 1 (translations), scaled so that the largest
    # displacement is 0.08 of the 5 m beam: grid 6 T3 3.102603E-03 -> +0.4 m, same sign
    vec = printed_vector(COFE_F06, 1)
    printed = np.array([vec[g][:3] for g in range(1, 7)])
    assert printed[5, 2] == 3.102603e-03
    np.testing.assert_allclose(morph, printed * (0.4 / printed[5, 2]), rtol=0, atol=1e-6)
    # the animation: influence +1 a quarter period in (display period 2 s), -1 at three quarters;
    # the tip (red: largest displacement) is drawn higher at +1 than at -1 (world z is up on the
    # screen), the clamped root (blue) stays where it is
    up, p_up = _at(browser, 0.5, "cofe_beam_mode_1_up", artifacts)
    down, p_down = _at(browser, 1.5, "cofe_beam_mode_1_down", artifacts)
    np.testing.assert_allclose([up, down], [1.0, -1.0], atol=1e-6)
    for p in (p_up, p_down):
        assert p["red"][0] >= 10 and p["blue"][0] >= 10, p  # the beam is drawn, both ends of the colour map
    assert p_down["red"][1] - p_up["red"][1] > 20.0, (p_up, p_down)     # tip rows: up is smaller
    assert abs(p_down["blue"][1] - p_up["blue"][1]) < 5.0, (p_up, p_down)


def test_bah_plane_page_from_the_bulk_echo(browser, tmp_path, artifacts):
    # no deck: the geometry of the f06's sorted bulk data echo (5 CBAR of the wing stick); mode 3
    # (2.454016E+00 Hz, the first elastic one of this free half aircraft)
    f06 = REAL / "pynastran__BAH_Plane.f06"
    page = _write_page(tmp_path, f06, "--interface-grid", "1", "--units", "in-lbf-s", "--mode", "3")
    browser.get(page.as_uri())
    wait_ready(browser)
    time.sleep(1.0)
    tree = set(browser.execute_script(SCENE_TREE_JS))
    assert "/meshcat/appendage/pynastran__BAH_Plane/body/lines/<object>" in tree
    n = browser.execute_script(
        "return viewer.scene_tree.find(['meshcat','appendage','pynastran__BAH_Plane','body','lines','<object>'])"
        ".object.geometry.index.count")
    assert n == 2 * 5
    notes = browser.execute_script("return document.getElementById('mbs-notes').textContent")
    assert "geometry: f06 sorted bulk data echo" in notes and "constrained in 1246 only" in notes
    browser.execute_script("document.getElementById('mbs-panel').style.display = 'none'")
    png = browser.get_screenshot_as_png()
    (artifacts / "bah_plane_mode_3.png").write_bytes(png)
    p = _pixels(png)
    assert p["red"][0] >= 5 and p["blue"][0] >= 5, p
