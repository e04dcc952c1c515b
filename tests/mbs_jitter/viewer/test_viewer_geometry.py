"""Geometry pipeline: surfaces, mode shapes on the right nodes, units, decimation, unsupported elements."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from mbs_jitter.viewer import ViewerError, displacement_colours, nastran_appendage_modes, surface_from_shapes
from mbs_jitter.viewer.geometry import nastran_mesh_report
from nastran_io import read_bdf, read_f06
from structures.hybrid import ModeShapes
from viewer_helpers import NASTRAN, plate_shapes

BEAM = NASTRAN / "pynastran_beam_modes"
SOLID = NASTRAN / "pynastran_mode_solid_shell_bar"


def test_unused_nodes_dropped_and_shapes_follow_their_nodes():
    sh = plate_shapes()
    n = sh.nodes_m.shape[0]
    # append 5 interior nodes (as a solid mesh has) with their own shapes: they must not be sent
    rng = np.random.default_rng(1)
    nodes = np.vstack([sh.nodes_m, rng.normal(size=(5, 3))])
    phi = np.concatenate([sh.phi, rng.normal(size=(sh.phi.shape[0], 5, 3))], axis=1)
    mesh = surface_from_shapes("w", ModeShapes(nodes, phi, sh.triangles, sh.edges))
    assert mesh.vertices_m.shape[0] == n
    assert np.all(mesh.node_index < n)
    np.testing.assert_allclose(mesh.vertices_m, nodes[mesh.node_index], rtol=0, atol=0)
    np.testing.assert_allclose(mesh.shapes, phi[:, mesh.node_index], rtol=0, atol=0)
    # the triangles still join the same nodes
    np.testing.assert_array_equal(np.sort(mesh.node_index[mesh.triangles], axis=1), np.sort(sh.triangles, axis=1))
    assert any("5 of" in s and "not sent" in s for s in mesh.notes)


def test_faces_shared_by_two_solids_are_dropped():
    # two tetrahedra glued on face (1, 2, 3): 8 faces, the shared one twice -> 6 outer faces
    nodes = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], float)
    faces = [(0, 1, 2), (0, 1, 3), (1, 2, 3), (0, 2, 3), (4, 1, 2), (4, 1, 3), (4, 3, 2), (3, 2, 1)]
    mesh = surface_from_shapes("t", ModeShapes(nodes, np.zeros((1, 5, 3)), np.array(faces)))
    assert mesh.triangles.shape == (6, 3)
    assert not any(sorted(t) == [1, 2, 3] for t in mesh.node_index[mesh.triangles].tolist())


@settings(max_examples=15, deadline=None)
@given(limit=st.integers(min_value=40, max_value=1500))
def test_decimation_respects_the_limit_and_averages_linear_shapes_exactly(limit):
    sh = plate_shapes(n_span=40, n_chord=20, span_m=4.0)  # 1600 triangles
    mesh = surface_from_shapes("w", sh, max_triangles=limit)
    assert 0 < mesh.triangles.shape[0] <= limit
    if limit < 1600:
        assert any("decimated" in s for s in mesh.notes)
    # mode 1 is linear in y (phi_z = y / span): a merged vertex (mean position, mean shape) keeps it exactly
    np.testing.assert_allclose(mesh.shapes[0, :, 2], mesh.vertices_m[:, 1] / 4.0, rtol=1e-12, atol=1e-12)


def test_nothing_to_draw_is_a_clear_error():
    with pytest.raises(ViewerError, match="no triangles and no line elements"):
        surface_from_shapes("bare", ModeShapes(np.zeros((3, 3)), np.zeros((1, 3, 3))))


def test_colours_blue_at_rest_red_at_the_largest():
    c = displacement_colours([0.0, 0.5, 2.0])
    np.testing.assert_allclose(c[0], [0.0, 0.0, 1.0], rtol=0, atol=0)
    np.testing.assert_allclose(c[2], [1.0, 0.0, 0.0], rtol=0, atol=0)
    np.testing.assert_allclose(c[1], [0.0, 1.0, 1.0], rtol=0, atol=1e-12)  # 0.25 of the max: cyan stop
    np.testing.assert_allclose(displacement_colours(np.zeros(2)), [[0, 0, 1], [0, 0, 1]], rtol=0, atol=0)


def _printed(f06, deck, interface):
    """Reference from the files themselves: per grid with a printed eigenvector, its position from P
    (deck) and its translations / sqrt(generalised mass) (f06 eigenvalue table)."""
    res = read_f06(f06)
    table = res.modes()
    vecs = res.vectors(table.subcase, table.superelement)
    ids = [int(g) for g in vecs.grid_ids if int(g) in deck.grids]
    cols = [vecs.grid_index(g) for g in ids]
    P = np.asarray(deck.grid_basic(interface))
    xyz = np.array([deck.grid_basic(g) for g in ids]) - P
    gm = table.generalized_mass[: vecs.n_modes]
    return ids, xyz, vecs.values[:, cols, :3] / np.sqrt(gm)[:, None, None], table.cycles


def test_nastran_mode_shapes_on_the_right_grids():
    # pyNastran beam_modes run (tests/data/nastran/README.md): cantilever at grid 1, 12 grids, grid 12 unconnected
    deck = read_bdf(BEAM / "beam_modes.dat")
    modes, report = nastran_appendage_modes(BEAM / "beam_modes.f06", BEAM / "beam_modes.dat", interface_grid=1, units="SI")
    ids, xyz, phi, cycles = _printed(BEAM / "beam_modes.f06", deck, 1)
    mesh = surface_from_shapes(modes.name, modes.shapes)
    drawn = [ids[i] for i in mesh.node_index]
    assert 12 not in drawn and len(drawn) == 11  # the unconnected grid is not drawn
    np.testing.assert_allclose(mesh.vertices_m, xyz[mesh.node_index], rtol=0, atol=1e-12)
    np.testing.assert_allclose(mesh.shapes, phi[: modes.n_modes, mesh.node_index], rtol=1e-12, atol=0)
    np.testing.assert_allclose(modes.frequencies_hz, cycles[: modes.n_modes], rtol=1e-5, atol=0)
    # 9 CBAR and 1 CBEAM drawn as lines (README facts of the run)
    assert dict(report.drawn) == {"CBAR": 9, "CBEAM": 1}
    assert report.not_drawn["CONM2"] == 1


def test_nastran_units_inches_to_metres():
    f06, bdf = BEAM / "beam_modes.f06", BEAM / "beam_modes.dat"
    si, _ = nastran_appendage_modes(f06, bdf, interface_grid=1, units="SI")
    inch, _ = nastran_appendage_modes(f06, bdf, interface_grid=1, units="in-lbf-s")
    # 1 in = 0.0254 m exactly; the in-lbf-s mass unit is lbf s^2 / in = 0.45359237 * 9.80665 / 0.0254 kg;
    # a mass-normalised shape is displacement per modal coordinate (mass^1/2 length): kg^-1/2, so its
    # numbers scale as 1 / sqrt(mass unit), the length cancelling
    np.testing.assert_allclose(inch.shapes.nodes_m, 0.0254 * si.shapes.nodes_m, rtol=1e-12, atol=1e-15)
    m_unit = 0.45359237 * 9.80665 / 0.0254
    np.testing.assert_allclose(inch.shapes.phi, si.shapes.phi / np.sqrt(m_unit), rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(inch.frequencies_hz, si.frequencies_hz, rtol=1e-12, atol=0)


def test_solid_shell_bar_deck_reports_what_is_not_drawn():
    # mode_solid_shell_bar (README: CHEXA 1, CPENTA 2, CTETRA 2, CQUAD4 4, CTRIA3 8, CBAR 1, CBEAM 1, CROD 2)
    modes, report = nastran_appendage_modes(SOLID / "mode_solid_shell_bar.f06", SOLID / "mode_solid_shell_bar.bdf",
                                            interface_grid=22, units="SI")
    assert dict(report.drawn) == {"CHEXA": 1, "CPENTA": 2, "CTETRA": 2, "CQUAD4": 4, "CTRIA3": 8,
                                  "CBAR": 1, "CBEAM": 1, "CROD": 2}
    assert "PCOMP" in report.not_drawn
    assert any(s.startswith("not drawn") for s in modes.notes)


def test_unsupported_element_reported_not_crashed(tmp_path):
    deck_text = """BEGIN BULK
GRID,1,,0.,0.,0.
GRID,2,,1.,0.,0.
GRID,3,,1.,1.,0.
GRID,4,,0.,1.,0.
GRID,5,,0.5,0.,0.
CQUAD4,10,1,1,2,3,4
CQUAD8,11,1,1,2,3,4,5
CELAS2,12,100.,3,3
ENDDATA
"""
    p = tmp_path / "deck.bdf"
    p.write_text(deck_text)
    deck = read_bdf(p)
    rep = nastran_mesh_report(deck, [1, 2, 3, 4, 5])
    assert dict(rep.drawn) == {"CQUAD4": 1}
    assert rep.not_drawn["CQUAD8"] == 1 and rep.not_drawn["CELAS2"] == 1
    assert any("CQUAD8" in s for s in rep.lines())
    # an element on a grid without mode shapes is counted as skipped
    rep2 = nastran_mesh_report(deck, [1, 2, 3])
    assert dict(rep2.skipped) == {"CQUAD4": 1}
