"""Model factories shared by the linear-model tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mbs_jitter.spacecraft import Appendage, RevoluteJoint, RigidHub, Spacecraft
from structures.hybrid import CantileverHybridModel, rigid_mass_matrix


#: the direct-entry example scenario (typed-in modal data; fast, no finite elements)
EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "direct_entry.toml"


def random_hybrid(name: str, n_modes: int, mass: float, com, inertia, rng, fill: float = 0.8,
                  f_lo_hz: float = 0.5, f_hi_hz: float = 30.0, zeta: float = 0.01) -> CantileverHybridModel:
    """A consistent random cantilever model: L = D^1/2 U diag(s) V^T with U (6 x k), V (n x k)
    orthonormal, k = min(6, n), 0 < s <= fill < 1.

    Then D - L L^T = D^1/2 (I - U diag(s^2) U^T) D^1/2 is positive definite by construction.
    """
    D = rigid_mass_matrix(mass, com, inertia)
    w, V = np.linalg.eigh(D)
    Dh = V @ np.diag(np.sqrt(w)) @ V.T
    k = min(6, n_modes)
    U, _ = np.linalg.qr(rng.normal(size=(6, k)))
    V, _ = np.linalg.qr(rng.normal(size=(n_modes, k)))
    s = fill * rng.uniform(0.3, 1.0, size=k)
    L = Dh @ U @ np.diag(s) @ V.T
    f = np.sort(rng.uniform(f_lo_hz, f_hi_hz, size=n_modes))
    return CantileverHybridModel(name, D, L, 2 * np.pi * f, np.full(n_modes, zeta))


def asymmetric_spacecraft(tilt_rad: float = 0.61, seed: int = 1) -> Spacecraft:
    """A hub with two revolute arrays (different, asymmetric models) and a rigid antenna."""
    rng = np.random.default_rng(seed)
    hub = RigidHub(2500.0, [[4500.0, 30.0, -12.0], [30.0, 4000.0, 8.0], [-12.0, 8.0, 3000.0]], [0.02, -0.01, 0.05])
    north = random_hybrid("north", 5, 61.0, [0.05, 4.3, 0.02], np.diag([230.0, 13.5, 243.0]), rng)
    south = random_hybrid("south", 4, 58.0, [-0.03, 4.1, -0.01], np.diag([220.0, 12.9, 231.0]), rng)
    ant = random_hybrid("antenna", 3, 16.2, [1.44, 0.0, 0.05], np.diag([1.35, 2.2, 3.6]), rng)
    rz180 = np.diag([-1.0, -1.0, 1.0])
    return Spacecraft(hub, (
        Appendage(north, [0.0, 1.25, 0.0], np.eye(3), RevoluteJoint([0.0, 1.0, 0.0], tilt_rad)),
        Appendage(south, [0.0, -1.25, 0.1], rz180, RevoluteJoint([0.0, 1.0, 0.0], -0.8 * tilt_rad)),
        Appendage(ant, [1.0, 0.0, 0.8]),
    ), name="asymmetric")
