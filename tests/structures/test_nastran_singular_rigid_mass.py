"""A hybrid model whose rigid-body mass D_P is singular (construct 13 of the real-runs README): the
refusal says which directions lack mass or inertia, why, and what to give; ``interface_mass`` gives it.

None of the real runs shows it on a clamped model: the clamped cofe beam is of CBEAMs, whose lumped
mass carries rho (I1 + I2) L about the axis (GPWG I_xx 7.384834E+04); the misams weight checks and
A-set matrices are of full rank; gloads_bah's GPWG has mass in z only but the run is free (refused
earlier, for its rigid-body modes). So the test writes the case: a planar CBAR cantilever along x,
clamped at grid 1, with Nastran's lumped mass (no torsional inertia), its modes computed with the
structures beam element and printed as Nastran does (``nastran_io.synthetic.write_modes_f06``), with
the GPWG M0 of the deck's lumped mass.
"""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
import scipy.linalg as sla
from typer.testing import CliRunner

from mbs_jitter.cli import app
from nastran_io import NastranDataError, read_bdf
from nastran_io.modal import lumped_mass_matrix, rigid_body_modes
from nastran_io.synthetic import write_modes_f06
from structures.nastran import frame_from_deck, hybrid_from_nastran, hybrid_from_source

# five CBAR of 0.4 m along x, PBAR A = 1e-4 m^2, MAT1 rho = 2700 kg/m^3 (SI): mass 0.54 kg
DECK = """SOL 103
CEND
SPC = 1
METHOD = 1
BEGIN BULK
EIGRL,1,,,8
GRID,1,,0.0,0.0,0.0
GRID,2,,0.4,0.0,0.0
GRID,3,,0.8,0.0,0.0
GRID,4,,1.2,0.0,0.0
GRID,5,,1.6,0.0,0.0
GRID,6,,2.0,0.0,0.0
CBAR,1,10,1,2,0.0,0.0,1.0
CBAR,2,10,2,3,0.0,0.0,1.0
CBAR,3,10,3,4,0.0,0.0,1.0
CBAR,4,10,4,5,0.0,0.0,1.0
CBAR,5,10,5,6,0.0,0.0,1.0
PBAR,10,20,1.0E-4,1.0E-9,2.0E-9,3.0E-9
MAT1,20,7.0E10,,0.33,2700.0
SPC1,1,123456,1
ENDDATA
"""
MASS = 2700.0 * 1.0e-4 * 2.0


@pytest.fixture(scope="module")
def planar(tmp_path_factory):
    """(deck path, f06 path, L (6, N) computed here, omega^2 (N,))."""
    d = tmp_path_factory.mktemp("planar_cbar")
    bdf = d / "planar_cbar.bdf"
    bdf.write_text(DECK)
    deck = read_bdf(bdf)
    rb = frame_from_deck(deck, "SI")
    K, M = rb.K.toarray(), rb.M.toarray()
    mu, X = sla.eigh(M, K)               # the lumped CBAR mass has no rotational terms: massless DOFs
    keep = mu > 1e-12 * mu.max()
    X, w2 = X[:, keep][:, ::-1], 1.0 / mu[keep][::-1]
    X = X / np.sqrt(np.einsum("ji,jk,ki->i", X, M, X))
    vec = np.zeros((w2.size, 6, 6))
    for k, (g, c) in enumerate(rb.dofs):
        vec[:, g - 1, c - 1] = X[k]
    ids, Ml = lumped_mass_matrix(deck)
    _, xyz = deck.grids_basic(ids)
    R = rigid_body_modes(xyz, np.zeros(3))
    M0 = R.T @ Ml @ R
    assert M0[3, 3] == 0.0 and np.isclose(M0[0, 0], MASS, rtol=1e-14)
    buf = io.StringIO()
    write_modes_f06(buf, w2, np.ones(w2.size), ids, vec, M0=M0)
    f06 = d / "planar_cbar.f06"
    f06.write_text(buf.getvalue())
    R_free = R[[6 * (g - 1) + c - 1 for g, c in rb.dofs]]
    return bdf, f06, (X.T @ M @ R_free).T, w2


def test_singular_rigid_mass_says_why_and_what_to_give(planar):
    bdf, f06, _, _ = planar
    with pytest.raises(NastranDataError) as info:
        hybrid_from_nastran(f06, bdf=bdf, interface_grid=1, units="SI", zeta=0.0)
    text = str(info.value)
    assert "D_P at grid 1 (GRID POINT WEIGHT GENERATOR M0 x WTMASS) is singular" in text
    # which direction: no inertia about x, through the centre of mass at mid-span (1, 0, 0) m
    assert "no rotational inertia about x through the centre of mass, at (1, 0, 0) from grid 1" in text
    assert "no mass along" not in text
    # why: a straight beam with Nastran's lumped CBAR mass; the deck's elements named
    assert "a CBAR's lumped mass has no torsional inertia" in text and "has 5 CBAR" in text
    # what to give
    assert "interface_mass = (M, I11, I22, I33)" in text and "--interface-mass M,I11,I22,I33" in text
    assert "CONM2" in text


def test_interface_mass_completes_the_rigid_mass_and_leaves_the_modes(planar):
    bdf, f06, L_ref, w2 = planar
    ixx = 2.0e-4  # kg m^2 (e.g. a solid rod of radius 2.7 cm: m r^2 / 2)
    h = hybrid_from_nastran(f06, bdf=bdf, interface_grid=1, units="SI", zeta=0.0, interface_mass=(0.0, ixx, 0.0, 0.0))
    # D_P: the beam's lumped rigid mass (mass 0.54 kg, centre of mass at x = 1 m, I_yy = I_zz = sum m x^2
    # of the lumped masses 0.054, 0.108 x 4, 0.054 at x = 0 .. 2 m) plus I_xx at the interface
    lumped = np.array([0.5, 1, 1, 1, 1, 0.5]) * MASS / 5
    x = np.linspace(0.0, 2.0, 6)
    ref = np.zeros((6, 6))
    ref[:3, :3] = MASS * np.eye(3)
    ref[1, 5] = ref[5, 1] = MASS * 1.0
    ref[2, 4] = ref[4, 2] = -MASS * 1.0
    ref[3, 3] = ixx
    ref[4, 4] = ref[5, 5] = lumped @ x ** 2
    np.testing.assert_allclose(h.D_P, ref, rtol=1e-6, atol=1e-9)  # the f06 prints M0 with 7 digits
    # L_P and the frequencies are those computed here: the added mass is on the clamped grid
    assert h.n_modes == w2.size == 15
    np.testing.assert_allclose(np.abs(h.L_P), np.abs(L_ref), rtol=0, atol=2e-6 * np.abs(L_ref).max())
    np.testing.assert_allclose(h.omega_rad_s ** 2, w2, rtol=2e-6)
    # no torsion mode (no torsional mass): L_P R1 row is zero; the residual mass about x is the added ixx
    np.testing.assert_allclose(h.L_P[3], 0.0, atol=1e-12)
    np.testing.assert_allclose(h.residual_mass[3, 3], ixx, rtol=1e-9)
    assert any("interface mass added to D_P at grid 1" in a for a in h.assumptions)


def test_interface_mass_from_a_scenario_table(planar):
    bdf, f06, _, _ = planar
    h = hybrid_from_source("boom", {"f06": str(f06), "bdf": str(bdf), "interface_grid": 1, "zeta": 0.01,
                                    "units": "SI", "interface_mass": [0.0, 2.0e-4, 0.0, 0.0]})
    assert h.D_P[3, 3] == pytest.approx(2.0e-4, rel=1e-12)


@pytest.mark.parametrize("value, message", [
    ((0.0, 0.0, 0.0, 0.0), "not all zero"),
    ((0.0, -1.0, 0.0, 0.0), ">= 0"),
    ((1.0, 2.0), "four numbers"),
    ((float("nan"), 1.0, 1.0, 1.0), ">= 0"),
])
def test_bad_interface_mass_names_the_field(planar, value, message):
    bdf, f06, _, _ = planar
    with pytest.raises(NastranDataError, match=r"interface_mass = .*" + message):
        hybrid_from_nastran(f06, bdf=bdf, interface_grid=1, units="SI", zeta=0.0, interface_mass=value)


def test_command_line_refusal_then_interface_mass(planar):
    bdf, f06, _, _ = planar
    runner = CliRunner()
    base = ["nastran", str(f06), "--deck", str(bdf), "--interface-grid", "1", "--units", "SI"]
    r = runner.invoke(app, base + ["--json"])
    assert r.exit_code == 2
    assert "no rotational inertia about x" in r.output and "--interface-mass" in r.output
    r = runner.invoke(app, base + ["--interface-mass", "0,2e-4,0,0", "--json"])
    assert r.exit_code == 0, r.output
    D = np.array(json.loads(r.stdout)["hybrid"]["D_P"])
    assert D[3, 3] == pytest.approx(2.0e-4, rel=1e-12)
    for bad, message in (("0,1e-4,0", "four numbers separated by commas"), ("0,-1,0,0", "--interface-mass"),
                         ("a,b,c,d", "four numbers")):
        r = runner.invoke(app, base + ["--interface-mass", bad])
        assert r.exit_code == 2 and message in r.output, (bad, r.output)
    r = runner.invoke(app, ["nastran", str(f06), "--interface-mass", "0,1,0,0"])
    assert r.exit_code == 2 and "given with --interface GRID" in r.output
