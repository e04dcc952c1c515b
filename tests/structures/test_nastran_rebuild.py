"""Rebuilding Nastran decks with the structures elements (structures.nastran.frame_from_deck,
plate_solid_from_deck, structures.solid.mesh_flat_plate), checked against the runs' f06."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nastran_io import NastranDataError, parse_bdf_lines, read_bdf, read_f06
from nastran_io.units import NastranUnits
from nastran_io.modal import lumped_mass_matrix, shell_thickness_means
from structures.nastran import frame_from_deck, plate_solid_from_deck, spc_components
from structures.solid import SolidError, SolidMaterial, mesh_flat_plate

DATA = Path(__file__).resolve().parents[1] / "data" / "nastran"
BEAM_F06 = DATA / "pynastran_beam_modes/beam_modes.f06"
BEAM_DAT = DATA / "pynastran_beam_modes/beam_modes.dat"
HA_F06 = DATA / "pynastran_ha145e/ha145e.f06"
HA_BDF = DATA / "pynastran_ha145e/ha145e_deck_from_f06_echo.bdf"
IN_LBF_S = NastranUnits.preset("in-lbf-s")
SLINCH = 4.4482216152605 / 0.0254  # kg per lbf s^2/in (definition of the pound-force and inch)
#: netgen mesh size of the ha145e solid: 8 plate thicknesses (PSHELL T = .041 in)
HA_MAXH_M = 8 * 0.041 * 0.0254


@pytest.fixture(scope="module")
def ha_plate():
    return plate_solid_from_deck(read_bdf(HA_BDF), IN_LBF_S, maxh_m=HA_MAXH_M)


def test_ha145e_first_three_frequencies_within_3_percent(ha_plate):
    """The issue's check: the ha145e swept plate rebuilt as a thin solid, first three frequencies
    within 3 % of the f06 (CYCLES 3.434399E+01, 2.100004E+02, 2.604287E+02; measured +0.7 %,
    -1.1 %, -1.5 %). The run has PARAM COUPMASS 1 (coupled mass); the solid's consistent mass is
    the matching comparison."""
    f = ha_plate.frequencies_hz(3)
    f06 = read_f06(HA_F06).modes().cycles[:3]
    np.testing.assert_allclose(f, f06, rtol=0.03, atol=0)


def test_ha145e_solid_mass_is_the_gpwg_mass(ha_plate):
    """The solid carries the deck's mass, tapered leading and trailing rows included (corner
    thicknesses 0 / .041 on CQUAD4 1-7 and 22-28): GPWG of ha145e.f06, mass 4.000018E-02 with
    WTMASS .0025901 divided out (lbf s^2/in)."""
    M = ha_plate.mesh.M
    m_x = float(M[0::3, 0::3].sum())
    np.testing.assert_allclose(m_x, 4.000018e-02 * 0.0025901 * SLINCH, rtol=2e-6, atol=0)
    # the clamped grids 9 and 25 keep no DOF; the free root grids 1, 17, 33 keep T1..R2 (R3 is in
    # SPC1 6 on every grid)
    grid_dofs = ha_plate.dofs[ha_plate.dofs[:, 0] > 0]
    assert set(map(tuple, grid_dofs)) == {(g, c) for g in (1, 17, 33) for c in range(1, 6)}
    assert any("follow the shell edge" in a for a in ha_plate.assumptions)


def test_ha145e_constraints_of_the_case_control_set():
    # ha145e deck: SPC = 1; SPC1 1 12345 at grids 9 and 25, SPC1 1 6 on grids 1 THRU 40
    spc = spc_components(read_bdf(HA_BDF))
    assert spc[9] == spc[25] == "123456"
    assert set(spc) == set(range(1, 41)) and all(spc[g] == "6" for g in spc if g not in (9, 25))
    with pytest.raises(NastranDataError, match="SPC set 7"):
        spc_components(read_bdf(HA_BDF), 7)
    # mode_solid_shell_bar: SPC = 2 is an SPCADD of set 123456; SPCADD is not read: a named error
    with pytest.raises(NastranDataError, match="SPCADD"):
        spc_components(read_bdf(DATA / "pynastran_mode_solid_shell_bar/mode_solid_shell_bar.bdf"))


def test_lumped_mass_of_tapered_shells_is_the_gpwg_mass():
    # the deck's lumped mass with the corner thicknesses: ha145e GPWG mass 4.000018E-02 (WTMASS divided
    # out, as the deck's masses); with the PSHELL T alone it would be 14 % heavy
    ids, M = lumped_mass_matrix(read_bdf(HA_BDF))
    np.testing.assert_allclose(M[0::6, 0::6].sum(), 4.000018e-02, rtol=2e-6, atol=0)


def test_interior_clamp_is_refused_before_meshing():
    deck = read_bdf(HA_BDF)
    extra = parse_bdf_lines(["SPC1    1       123     19"]).constraints
    bad = replace(deck, constraints=deck.constraints + extra)
    with pytest.raises(NastranDataError, match="grid 19 .* not on a free edge"):
        plate_solid_from_deck(bad, IN_LBF_S, maxh_m=HA_MAXH_M)
    with pytest.raises(NastranDataError, match="CQUAD4 / CTRIA3 only"):
        plate_solid_from_deck(read_bdf(BEAM_DAT), IN_LBF_S, maxh_m=HA_MAXH_M)


@pytest.mark.slow
def test_ha145e_whole_root_clamp_is_stiffer():
    """The clamp mapping matters: clamping every root grid (1, 9, 17, 25, 33) in 12345 instead of
    the deck's two raises the first frequency more than 5 % above the run's 3.434399E+01 Hz."""
    deck = read_bdf(HA_BDF)
    extra = parse_bdf_lines([f"SPC1    1       12345   {g}" for g in (1, 17, 33)]).constraints
    f = plate_solid_from_deck(replace(deck, constraints=deck.constraints + extra), IN_LBF_S,
                              maxh_m=HA_MAXH_M).frequencies_hz(1)
    assert f[0] > 1.05 * 3.434399e01


def test_flat_plate_cantilever_square_plate_leissa():
    """A square cantilever plate (a = 1 m, h = 25 mm, nu = 0.3) meshed from 2 x 2 facets:
    omega_1 = lambda_1 / a^2 sqrt(D / (rho h)), lambda_1 = 3.492 (Leissa, NASA SP-160, table 4.60);
    the consistent mass is rho h a^2 exactly."""
    mat = SolidMaterial(70e9, 0.3, 2700.0)
    a, h = 1.0, 0.025
    q = [np.array([[i, j, 0.0], [i + 0.5, j, 0.0], [i + 0.5, j + 0.5, 0.0], [i, j + 0.5, 0.0]])
         for i in (0.0, 0.5) for j in (0.0, 0.5)]
    sm = mesh_flat_plate(q, h, mat, 0.1)
    np.testing.assert_allclose(float(sm.M[0::3, 0::3].sum()), 2700.0 * h * a * a, rtol=1e-10, atol=0)
    assert np.allclose(sm.nodes_m[:, 2].min(), -h / 2, atol=1e-12) and np.allclose(sm.nodes_m[:, 2].max(), h / 2)
    import scipy.sparse.linalg as spla

    free = np.flatnonzero(np.repeat(np.abs(sm.nodes_m[:, 0]) > 1e-9, 3))  # clamped along x = 0
    lam = spla.eigsh(sm.K[free][:, free], k=1, M=sm.M[free][:, free], sigma=0.0, which="LM")[0]
    D = 70e9 * h ** 3 / (12 * (1 - 0.3 ** 2))
    expected = 3.492 / a ** 2 * np.sqrt(D / (2700.0 * h))
    np.testing.assert_allclose(np.sqrt(lam[0]), expected, rtol=0.02, atol=0)


def test_flat_plate_bad_input():
    mat = SolidMaterial(70e9, 0.3, 2700.0)
    tri = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    with pytest.raises(SolidError, match="not in one plane"):
        mesh_flat_plate([tri, np.array([[1.0, 0, 0], [1, 1, 0.1], [0, 1, 0]])], 0.01, mat, 0.1)
    with pytest.raises(SolidError, match="thickness_m"):
        mesh_flat_plate([tri], 0.0, mat, 0.1)
    with pytest.raises(SolidError, match="shape"):
        mesh_flat_plate([tri[:2]], 0.01, mat, 0.1)
    with pytest.raises(SolidError, match="degenerate"):
        mesh_flat_plate([tri, np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])], 0.01, mat, 0.1)
    with pytest.raises(SolidError, match="one per facet"):
        mesh_flat_plate([tri], 0.01, [mat, mat], 0.1)


@settings(max_examples=40, deadline=None)
@given(st.floats(0.2, 3.0), st.floats(-1.0, 1.0), st.floats(0.2, 3.0),
       st.lists(st.floats(0.0, 2.0), min_size=4, max_size=4))
def test_thickness_means_of_parallelograms_and_triangles(a, shear, b, t):
    """Mean of a bilinear thickness over a parallelogram = mean of the corners (the bilinear
    term integrates to 0 on it); over a triangle with linear thickness, likewise; a constant
    thickness gives t and t^3 exactly."""
    P = np.array([[0.0, 0, 0], [a, 0, 0], [a + shear, b, 0], [shear, b, 0]])
    tc = np.array(t)
    t_m, t3 = shell_thickness_means(P, tc)
    np.testing.assert_allclose(t_m, tc.mean(), rtol=1e-12, atol=1e-12)
    assert t3 >= t_m ** 3 - 1e-12  # Jensen: mean of t^3 >= (mean t)^3
    t_m, t3 = shell_thickness_means(P[:3], tc[:3])
    np.testing.assert_allclose(t_m, tc[:3].mean(), rtol=1e-12, atol=1e-12)
    t_m, t3 = shell_thickness_means(P, np.full(4, t[0]))
    np.testing.assert_allclose([t_m, t3], [t[0], t[0] ** 3], rtol=1e-12, atol=1e-15)


def _rotation(ax, ay, az):
    cx, sx, cy, sy, cz, sz = np.cos(ax), np.sin(ax), np.cos(ay), np.sin(ay), np.cos(az), np.sin(az)
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


@settings(max_examples=10, deadline=None)
@given(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_frame_rebuild_is_invariant_under_rotation_of_the_deck(ax, ay, az):
    """Turning the whole beam_modes deck (grids and orientation vectors; the tip CONM2 inertia is
    isotropic) leaves the frequencies unchanged."""
    deck = read_bdf(BEAM_DAT)
    R = _rotation(ax, ay, az)
    grids = {k: replace(g, xyz=tuple(R @ np.asarray(g.xyz))) for k, g in deck.grids.items()}
    elems = {k: replace(e, orientation=tuple(R @ np.asarray(e.orientation))) for k, e in deck.elements.items()}
    f0 = frame_from_deck(deck, IN_LBF_S).frequencies_hz(8)
    f = frame_from_deck(replace(deck, grids=grids, elements=elems), IN_LBF_S).frequencies_hz(8)
    np.testing.assert_allclose(f, f0, rtol=1e-8, atol=0)


def test_shear_factors_read_from_the_cards():
    """PBAR K1/K2 (third line; blank or 0.0 = infinite, QRG PBAR remark 4); PBEAM K1/K2 after end
    A's stress line and the stations (blank = 1.0, the PBEAM default); PBARL ROD 0.9 as printed in
    beam_modes.f06 (USER INFORMATION MESSAGE 4379: K1 = K2 = 9.0000E-01)."""
    deck = parse_bdf_lines([
        "PBAR,1,1,2.0,1.0,1.0,0.5",
        ",0.,0.,0.,0.,0.,0.,0.,0.",
        ",0.85,0.",
        "PBAR,2,1,2.0,1.0,1.0,0.5",
        "PBEAM,3,1,2.0,1.0,1.0,0.,0.5,0.",
        ",0.,0.,0.,0.,0.,0.,0.,0.",
        ",YESA,1.0,2.0,1.0,1.0,0.,0.5,0.",
        ",0.6,,0.,0.",
        "PBEAM,4,1,2.0,1.0,1.0,0.,0.5,0.",
    ])
    p = deck.properties
    assert (p[1].k1, p[1].k2) == (0.85, None) and (p[2].k1, p[2].k2) == (None, None)
    assert (p[3].k1, p[3].k2) == (0.6, 1.0) and (p[4].k1, p[4].k2) == (1.0, 1.0)
    beam = read_bdf(BEAM_DAT).properties
    assert beam[1].k1 == beam[1].k2 == beam[3].k1 == 0.9
    text = BEAM_F06.read_text(encoding="latin-1")
    assert "9.0000E-01  9.0000E-01" in text


def test_structures_nastran_public_api_is_documented():
    """Every public name of structures.nastran has a numpydoc docstring (Parameters and Returns
    sections for functions), as the other structures modules (test_structures_api_docs.py)."""
    import inspect

    import structures.nastran as m

    missing = []
    for name in m.__all__:
        obj = getattr(m, name)
        doc = inspect.getdoc(obj) or ""
        if not doc.strip():
            missing.append(f"{name}: no docstring")
        elif inspect.isfunction(obj) and inspect.signature(obj).parameters and "Parameters" not in doc:
            missing.append(f"{name}: no Parameters section")
        elif inspect.isfunction(obj) and "Returns" not in doc:
            missing.append(f"{name}: no Returns section")
    assert not missing, missing
