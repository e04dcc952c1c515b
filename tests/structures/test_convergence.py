"""Mesh convergence of the reference wing (slow: a fine mesh of about 75 000 DOFs)."""

import warnings

import numpy as np
import pytest

from structures import cache
from structures.modal import EffectiveMassWarning
from structures.reference import WingStructure, build_appendage


@pytest.mark.slow
def test_reference_wing_mesh_is_converged(tmp_path, monkeypatch):
    # Convergence check of the reference mesh (maxh 0.12 m) against a finer one (0.08 m): the
    # first 12 cantilever frequencies (up to about 50 Hz) agree within 1 %, the first 6 within 0.2 %.
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", EffectiveMassWarning)
        ref = build_appendage("north_wing", WingStructure(), use_cache=False).hybrid.omega_rad_s[:12]
        fine = build_appendage("north_wing", WingStructure(mesh_size_m=0.08), use_cache=False).hybrid.omega_rad_s[:12]
    np.testing.assert_allclose(ref, fine, rtol=0.01)
    np.testing.assert_allclose(ref[:6], fine[:6], rtol=0.002)
    # quadratic tetrahedra converge from above (a Ritz method): the coarser mesh is stiffer
    assert np.all(ref >= fine * (1 - 1e-6))
