"""Regenerate docs/images/wing_mode.png: a wing mode of the reference case in headless Chromium.

    .venv/bin/python tests/mbs_jitter/viewer/make_readme_image.py [MODE]

The page is the command line's export (``mbs-jitter view --appendage north_wing --mode K --html``),
frozen at the mode's largest deflection; the overlay's mode table and meshcat's control bar are
hidden for the picture.
"""

from __future__ import annotations

import io
import shutil
import sys
import tempfile
import time
from pathlib import Path

from typer.testing import CliRunner

sys.path.insert(0, str(Path(__file__).parent))

from viewer_helpers import CHROMEDRIVER, CHROMIUM, REPO, wait_ready  # noqa: E402

OUT = REPO / "docs" / "images" / "wing_mode.png"


def main(mode: int = 2) -> Path:
    from PIL import Image
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    from mbs_jitter.cli import app

    tmp = Path(tempfile.mkdtemp(prefix="mbs-readme-"))
    try:
        page = tmp / "wing.html"
        r = CliRunner().invoke(app, ["view", "--appendage", "north_wing", "--mode", str(mode), "--scale", "0.12",
                                     "--html", str(page)])
        if r.exit_code != 0:
            raise SystemExit(r.output)
        opts = webdriver.ChromeOptions()
        for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                     "--disable-background-networking", "--disable-component-update", "--disable-sync",
                     "--window-size=900,640", f"--user-data-dir={tmp / 'profile'}"):
            opts.add_argument(flag)
        opts.binary_location = CHROMIUM
        d = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
        try:
            d.get(page.as_uri())
            wait_ready(d)
            d.execute_script("document.getElementById('mbs-modes').style.display = 'none';"
                             "document.querySelector('#mbs-panel details').style.display = 'none';"
                             "viewer.gui.domElement.style.display = 'none';"
                             "viewer.animator.pause(); viewer.animator.seek(0.5);")
            time.sleep(0.5)
            png = d.get_screenshot_as_png()
        finally:
            d.quit()
        img = Image.open(io.BytesIO(png)).convert("RGB").quantize(colors=128)
        OUT.parent.mkdir(parents=True, exist_ok=True)
        img.save(OUT, optimize=True)
        return OUT
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    print(main(int(sys.argv[1]) if len(sys.argv) > 1 else 2))
