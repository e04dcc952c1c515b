"""End to end in Debian's headless Chromium: the exported page and the live server's page.

Screenshots are kept under test-artifacts/viewer/ (git-ignored).
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from mbs_jitter.viewer import (appendage_mode_scene, appendage_modes, coupled_mode_scene, coupled_modes,
                               playback_scene)
from mbs_jitter.viewer import meshcat_adapter as mc
from viewer_helpers import NASTRAN, SCENE_TREE_JS, plate_wing, screenshot_stats, small_spacecraft, wait_ready

pytestmark = pytest.mark.browser

SOLID = NASTRAN / "pynastran_mode_solid_shell_bar"


def _open(browser, url, artifacts, name, ready="return !!(window.mbsScene && window.mbsScene.ready)"):
    browser.get(url)
    wait_ready(browser, ready)
    time.sleep(1.0)  # let the animation run a few frames
    png = browser.get_screenshot_as_png()
    (artifacts / f"{name}.png").write_bytes(png)
    return set(browser.execute_script(SCENE_TREE_JS)), screenshot_stats(png)


def test_exported_coupled_mode_page(browser, tmp_path, artifacts):
    scene = coupled_mode_scene(coupled_modes(small_spacecraft(0.3), "free"), 1, frames=True, drive_axes=True)
    page = mc.write_html(scene, tmp_path / "coupled.html")
    tree, stats = _open(browser, page.as_uri(), artifacts, "coupled_mode_small")
    for p in ("/meshcat/spacecraft/hub/<object>", "/meshcat/spacecraft/north_wing/joint/body/<object>",
              "/meshcat/spacecraft/south_wing/joint/body/<object>", "/meshcat/spacecraft/north_wing/drive_axis/<object>"):
        assert p in tree, p
    # the canvas is drawn: a visible share of non-white pixels, and colour-mapped (saturated) ones
    assert stats["non_white"] > 0.02, stats
    assert stats["coloured"] > 0.005, stats
    # the mode is animated: the wing's morph influence and the hub's orientation change with time
    get = ("var o = viewer.scene_tree.find(['meshcat','spacecraft','north_wing','joint','body','<object>']).object;"
           "var h = viewer.scene_tree.find(['meshcat','spacecraft']).object;"
           "return [o.morphTargetInfluences[0], h.quaternion.x, h.quaternion.y, h.quaternion.z];")
    a = browser.execute_script(get)
    time.sleep(0.35)
    b = browser.execute_script(get)
    assert abs(a[0] - b[0]) > 1e-3, (a, b)
    assert max(abs(x - y) for x, y in zip(a[1:], b[1:])) > 0.0, (a, b)


def test_exported_mode_page_colours(browser, tmp_path, artifacts):
    scene = appendage_mode_scene(appendage_modes(plate_wing("w")), 1, scale=0.2)
    page = mc.write_html(scene, tmp_path / "mode.html")
    tree, stats = _open(browser, page.as_uri(), artifacts, "plate_mode_1")
    assert "/meshcat/appendage/w/body/<object>" in tree
    # colour by displacement: both ends of the colour map are on screen (blue root, red tip)
    assert stats["red"] > 1e-4 and stats["blue"] > 1e-4, stats
    assert browser.execute_script("return window.mbsScene.modes.length") == 3


def test_exported_playback_page(browser, tmp_path, artifacts):
    import xarray as xr

    t = np.linspace(0.0, 4.0, 81)
    ds = xr.Dataset({"att_z": ("time", 0.05 * np.sin(t)), "north_wing_eta1": ("time", 2.0 * np.sin(3 * t))},
                    coords={"time": t})
    scene = playback_scene(small_spacecraft(), ds, time_scale=0.5)
    page = mc.write_html(scene, tmp_path / "play.html")
    tree, stats = _open(browser, page.as_uri(), artifacts, "playback_small")
    assert "/meshcat/spacecraft/north_wing/joint/body/<object>" in tree
    assert stats["non_white"] > 0.02, stats
    dur = browser.execute_script("return viewer.animator.duration")
    np.testing.assert_allclose(dur, 2.0, rtol=1e-6, atol=0)  # 4 s simulated x 0.5 display s per s


def test_live_server_page(browser, artifacts):
    # the command line serves a Nastran run's mode on 127.0.0.1 and prints its address
    cmd = [sys.executable, "-c", "from mbs_jitter.cli import app; app()", "view", "--nastran", str(SOLID / "mode_solid_shell_bar.f06"),
           "--deck", str(SOLID / "mode_solid_shell_bar.bdf"), "--interface-grid", "22", "--units", "SI",
           "--mode", "1", "--port", "0"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        url = None
        t0 = time.time()
        while url is None and time.time() - t0 < 60:
            line = proc.stdout.readline()
            if not line:
                if proc.poll() is not None:
                    pytest.fail(f"view exited: {proc.stderr.read()}")
                continue
            m = re.match(r"serving (http://127\.0\.0\.1:\d+/static/) ", line)
            url = m.group(1) if m else None
        assert url is not None
        ready = ("try { return !!viewer.scene_tree.find(['meshcat','appendage','mode_solid_shell_bar','body','<object>'])"
                 ".object.geometry; } catch (e) { return false; }")
        tree, stats = _open(browser, url, artifacts, "live_server_nastran_mode", ready=ready)
        assert "/meshcat/appendage/mode_solid_shell_bar/body/lines/<object>" in tree  # the CBAR/CBEAM/CROD lines
        assert stats["non_white"] > 0.005, stats
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)  # the server started by this test, by its own process group
            proc.wait(timeout=10)


@pytest.mark.slow
def test_reference_spacecraft_coupled_mode_page(browser, tmp_path, artifacts):
    # the built-in reference case (finite-element wings and antenna), exported by the command line
    from typer.testing import CliRunner

    from mbs_jitter.cli import app

    page = tmp_path / "ref.html"
    r = CliRunner().invoke(app, ["view", "--coupled", "1", "--tilt-deg", "30", "--frames", "--drive-axes",
                                 "--html", str(page)])
    assert r.exit_code == 0, r.output
    tree, stats = _open(browser, page.as_uri(), artifacts, "reference_coupled_mode_1")
    for name in ("north_wing", "south_wing", "antenna"):
        assert f"/meshcat/spacecraft/{name}/joint/body/<object>" in tree or \
            f"/meshcat/spacecraft/{name}/joint/body/lines/<object>" in tree, name
    assert "/meshcat/spacecraft/hub/<object>" in tree
    assert stats["non_white"] > 0.02 and stats["coloured"] > 0.005, stats
