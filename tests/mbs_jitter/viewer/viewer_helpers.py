"""Shared pieces of the viewer tests: a small spacecraft whose wings are meshed plates with
analytic mode shapes, and the browser checks."""

from __future__ import annotations

import io
import time
from pathlib import Path

import numpy as np

from mbs_jitter.spacecraft import Appendage, RevoluteJoint, RigidConnection, RigidHub, Spacecraft
from structures.hybrid import CantileverHybridModel, ModeShapes, rigid_mass_matrix

REPO = Path(__file__).resolve().parents[3]
ARTIFACTS = REPO / "test-artifacts" / "viewer"
NASTRAN = REPO / "tests" / "data" / "nastran"
CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"

SCENE_TREE_JS = """
function walk(n, pre, out) { for (const k in n.children) { out.push(pre + '/' + k); walk(n.children[k], pre + '/' + k, out); } return out; }
return walk(viewer.scene_tree, '', []);
"""


def plate_shapes(n_span: int = 8, n_chord: int = 3, span_m: float = 4.0, chord_m: float = 1.0,
                 n_modes: int = 3) -> ModeShapes:
    """A flat plate along +y (span) and x (chord), clamped at y = 0, with shapes
    phi_k = (y / span)^(k+1) along z (a smooth cantilever-like family), triangles and a root edge."""
    y = np.linspace(0.0, span_m, n_span + 1)
    x = np.linspace(-chord_m / 2, chord_m / 2, n_chord + 1)
    X, Y = np.meshgrid(x, y, indexing="ij")
    nodes = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], axis=1)
    idx = np.arange(X.size).reshape(X.shape)
    tri = []
    for i in range(n_chord):
        for j in range(n_span):
            a, b, c, d = idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]
            tri += [(a, b, c), (a, c, d)]
    phi = np.zeros((n_modes, X.size, 3))
    for k in range(n_modes):
        phi[k, :, 2] = (nodes[:, 1] / span_m) ** (k + 1)
    edges = np.array([[idx[i, 0], idx[i + 1, 0]] for i in range(n_chord)])
    return ModeShapes(nodes, phi, np.array(tri), edges)


def plate_wing(name: str, n_modes: int = 3, **kw) -> CantileverHybridModel:
    """A 20 kg plate wing at P with small participation factors (consistent D_P - L L^T >= 0)."""
    shapes = plate_shapes(n_modes=n_modes, **kw)
    span = float(shapes.nodes_m[:, 1].max())
    D = rigid_mass_matrix(20.0, [0.0, span / 2, 0.0], np.diag([20 * span**2 / 12, 2.0, 20 * span**2 / 12]))
    L = np.zeros((6, n_modes))
    L[2, :] = 1.0
    L[3, :] = 1.0 * span / 2
    return CantileverHybridModel(name, D, L, 2 * np.pi * np.array([0.5, 1.5, 3.0][:n_modes]),
                                 np.full(n_modes, 0.005), "test plate", ("test plate wing",), shapes)


def small_spacecraft(tilt_rad: float = 0.0) -> Spacecraft:
    """Hub of 1000 kg, two plate wings on revolute joints about y (south turned by 180 deg about z)."""
    hub = RigidHub(1000.0, np.diag([800.0, 600.0, 700.0]))
    Rz = np.diag([-1.0, -1.0, 1.0])
    north = Appendage(plate_wing("north_wing"), [0.0, 1.0, 0.0], np.eye(3), RevoluteJoint(np.array([0.0, 1.0, 0.0]), tilt_rad))
    south = Appendage(plate_wing("south_wing"), [0.0, -1.0, 0.0], Rz, RevoluteJoint(np.array([0.0, 1.0, 0.0]), tilt_rad))
    return Spacecraft(hub, (north, south), name="small")


def rigid_spacecraft() -> Spacecraft:
    """One plate appendage rigidly attached (no joint)."""
    hub = RigidHub(1000.0, np.diag([800.0, 600.0, 700.0]))
    return Spacecraft(hub, (Appendage(plate_wing("boom"), [0.0, 1.0, 0.0], np.eye(3), RigidConnection()),), name="rigid")


def wait_ready(driver, expr: str = "return !!(window.mbsScene && window.mbsScene.ready)", timeout_s: float = 30.0) -> None:
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        if driver.execute_script(expr):
            return
        time.sleep(0.2)
    raise TimeoutError(f"page not ready after {timeout_s} s: {expr}")


def screenshot_stats(png: bytes) -> dict:
    """Pixel statistics of a screenshot: fraction of non-white pixels, of saturated (coloured) pixels."""
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float) / 255.0
    non_white = np.any(img < 0.94, axis=2)
    sat = img.max(axis=2) - img.min(axis=2)
    red = (img[..., 0] > 0.7) & (img[..., 1] < 0.4) & (img[..., 2] < 0.4)
    blue = (img[..., 2] > 0.7) & (img[..., 0] < 0.3) & (img[..., 1] < 0.4)
    return {"non_white": float(non_white.mean()), "coloured": float((sat > 0.5).mean()),
            "red": float(red.mean()), "blue": float(blue.mean()), "shape": img.shape}
