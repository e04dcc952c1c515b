"""Tests of the two-port (TITOP-like) Craig-Bampton super-elements (structures.superelement)."""

import warnings

import numpy as np
import pytest

from structures import cache
from structures.beam import BeamSection
from structures.fem import FEModelBuilder
from structures.modal import EffectiveMassWarning, cantilever_modes
from structures.reference import WingStructure, wing_fe_model
from structures.modal import cantilever_hybrid
from structures.superelement import (SuperElementError, assemble_chain, chain_hybrid, chain_modes, craig_bampton,
                                     wing_chain)

TUBE = BeamSection.tube(0.05, 0.002, 70e9, 26e9, 2700.0)


def beam_body(x0: float, x1: float, n_el: int, two_ports: bool = True):
    b = FEModelBuilder()
    x = np.linspace(x0, x1, n_el + 1)
    n = b.add_nodes(np.c_[x, np.zeros_like(x), np.zeros_like(x)], 6)
    b.add_frame(n, np.c_[n[:-1], n[1:]], TUBE, [0, 0, 1])
    return b.build("beam"), int(n[0]), int(n[-1]) if two_ports else None


def test_rigidly_joined_super_elements_match_the_one_piece_beam():
    # Craig-Bampton is exact for the static part and converges with the kept modes (Craig & Bampton 1968):
    # two halves of a cantilever joined rigidly reproduce the one-piece beam's first 8 frequencies.
    whole, p, _ = beam_body(0.0, 2.0, 20)
    ref = cantilever_modes(whole, p, 8).omega_rad_s
    m1, p1, c1 = beam_body(0.0, 1.0, 10)
    m2, p2, _ = beam_body(1.0, 2.0, 10, two_ports=False)
    bodies = [craig_bampton(m1, p1, c1, 30, "inner"), craig_bampton(m2, p2, None, 30, "outer")]
    np.testing.assert_allclose(chain_modes(bodies, [None], 8), ref, rtol=1e-4)
    # a stiff spring junction (compliance 1e-8 against the beam's L / EI = 1.3e-4 rad/(N m)) tends to the rigid one
    stiff = chain_modes(bodies, [[1e8] * 6], 8)
    np.testing.assert_allclose(stiff, ref, rtol=1e-3)
    assert np.all(stiff <= chain_modes(bodies, [None], 8) * (1 + 1e-9))


def test_chain_checks_ports():
    m1, p1, c1 = beam_body(0.0, 1.0, 4)
    m2, p2, _ = beam_body(1.5, 2.0, 4)
    a = craig_bampton(m1, p1, c1, 4, "a")
    b = craig_bampton(m2, p2, None, 4, "b")
    with pytest.raises(SuperElementError, match="not at the parent"):
        assemble_chain([a, b], [None])
    with pytest.raises(SuperElementError, match="joints"):
        assemble_chain([a, b], [])


@pytest.fixture()
def tmp_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path))


def test_hinged_wing_chain_against_one_piece_model(tmp_cache):
    # The check: the reference wing as a chain yoke -> panel -> panel -> panel with the
    # 2.0e4 N m/rad hinge springs (reference-case.md), reduced body by body, against the same
    # wing and springs assembled in one FE model: first 12 frequencies within 0.5 %.
    p = WingStructure(hinge_stiffness_Nm_rad=2.0e4, mesh_size_m=0.3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", EffectiveMassWarning)
        model, p_node = wing_fe_model(p)
        one_piece = cantilever_hybrid(model, p_node, "wing", 0.005, n_modes=12, with_shapes=False)
    full = one_piece.omega_rad_s
    bodies, joints = wing_chain(p, 10)
    assert [b.name for b in bodies] == ["yoke", "panel1", "panel2", "panel3"]
    np.testing.assert_allclose(chain_modes(bodies, joints, 12), full, rtol=5e-3)
    # the chain's hybrid model at P: the same rigid mass (exact in Craig-Bampton coordinates) and
    # the same effective masses of the kept modes
    h = chain_hybrid(bodies, joints, "wing", 0.005, 12)
    np.testing.assert_allclose(h.D_P, one_piece.D_P, rtol=1e-8, atol=1e-8 * np.abs(one_piece.D_P).max())
    np.testing.assert_allclose(h.effective_mass_fraction(), one_piece.effective_mass_fraction(), rtol=0, atol=5e-3)
    # the hinges soften the wing: first frequency below the latched wing's
    rigid, rp = wing_fe_model(WingStructure(mesh_size_m=0.3))
    assert full[0] < cantilever_modes(rigid, rp, 1).omega_rad_s[0]
