"""bdf subset reader, DMIG punch reader and the lumped mass against the real runs."""

from pathlib import Path

import numpy as np
import pytest

from nastran_io import NastranDataError, NastranParseError, parse_bdf_lines, read_bdf, read_dmig_punch, read_f06
from nastran_io.modal import lumped_mass_matrix, participation_factors, rigid_body_modes, vectors_in_basic

DATA = Path(__file__).resolve().parents[1] / "data" / "nastran"


@pytest.mark.parametrize("deck, counts", [
    # grid and element counts: data README (read from the decks and the f06 sorted echoes)
    ("pynastran_beam_modes/beam_modes.dat", {"GRID": 12, "CBAR": 9, "CBEAM": 1, "CONM2": 1, "MAT1": 1,
                                             "PBARL": 1, "PBEAML": 1, "PROD": 1}),
    ("pynastran_ha145e/ha145e_deck_from_f06_echo.bdf", {"GRID": 40, "CQUAD4": 28, "MAT1": 1, "PSHELL": 1,
                                                        "ASET1": 4}),
    ("pynastran_mode_solid_shell_bar/mode_solid_shell_bar.bdf",
     {"GRID": 25, "CHEXA": 1, "CPENTA": 2, "CTETRA": 2, "CQUAD4": 4, "CTRIA3": 8, "CBAR": 1,
      "CBEAM": 1, "CROD": 2}),
    ("pynastran_actuator_tf/actuator_tf_modeling.bdf", {"GRID": 3, "CONM2": 3, "CELAS2": 2, "TF": 2}),
    ("pyyeti_rdop2gpwg/rdop2gpwg_1.dat", {"GRID": 10, "CBEAM": 9, "CONM2": 5, "MAT1": 1}),
    ("pyyeti_with_se/with_se.dat", {"GRID": 60, "CBAR": 117, "MAT1": 5, "PBAR": 5}),
    ("zhaowei_test_case/test_case.bdf", {"GRID": 5, "CBAR": 4, "CONM2": 1, "MAT1": 1}),
])
def test_card_counts(deck, counts):
    m = read_bdf(DATA / deck)
    for card, n in counts.items():
        assert m.count(card) == n, card
    assert len(m.grids) == counts["GRID"]


def test_mode_solid_shell_bar_counts_match_readme():
    # geom.inc: CQUAD4 6, 7 are PSHELL 4, CQUAD4 16, 17 are PCOMP (property not read, element kept)
    m = read_bdf(DATA / "pynastran_mode_solid_shell_bar/mode_solid_shell_bar.bdf")
    pshell = [e for e in m.elements.values() if e.type in ("CQUAD4", "CTRIA3") and e.pid == 4]
    assert sum(e.type == "CQUAD4" for e in pshell) == 2 and len(m.includes) == 1
    assert m.unsupported["PCOMP"] == 2 and "PSOLID" in m.unsupported
    assert m.elements[1].nodes == (2, 3, 4, 1, 8, 5, 6, 7)  # CHEXA continuation line joined


def test_small_large_free_field_and_params():
    ha = read_bdf(DATA / "pynastran_ha145e/ha145e_deck_from_f06_echo.bdf")
    np.testing.assert_allclose(ha.wtmass, 0.0025901, rtol=0, atol=0)  # PARAM WTMASS .0025901
    assert ha.grdpnt == 17
    np.testing.assert_allclose(ha.grids[18].xyz, (1.24677, 0.7893, 0.0), rtol=0, atol=0)
    np.testing.assert_allclose(ha.properties[1].t, 0.041, rtol=0, atol=0)  # PSHELL t = .041
    spc1 = [(c.grid, c.components) for c in ha.constraints if c.type == "SPC1" and c.components == "12345"]
    assert sorted(spc1) == [(9, "12345"), (25, "12345")]  # root: SPC1 12345 at grids 9 and 25
    assert sum(c.components == "6" for c in ha.constraints) == 40  # SPC1 6 on 1 THRU 40
    rd = read_bdf(DATA / "pyyeti_rdop2gpwg/rdop2gpwg_1.dat")
    np.testing.assert_allclose(rd.wtmass, 0.00259, rtol=0, atol=0)  # PARAM,WTMASS,.00259
    tc = read_bdf(DATA / "zhaowei_test_case/test_case.bdf")
    # MAT1* large field: E = 7.+10, G = 2.69231+10, nu .3, rho 2700.
    mat = tc.materials[1]
    np.testing.assert_allclose([mat.E, mat.G, mat.nu, mat.rho], [7e10, 2.69231e10, 0.3, 2700.0], rtol=1e-12, atol=0)
    assert tc.params["EXTOUT"] == ("matrixpch",)  # free field, value kept as text
    assert tc.grids[1].ps == "1256"  # GRDSET default
    sup = [c for c in tc.constraints if c.type == "SUPORT"]
    assert [(c.grid, c.components) for c in sup] == [(3, "34")]
    # PBARL BAR .1 x .1: A = 0.01, I1 = w h^3 / 12 (MSC QRG PBARL BAR figure)
    p = tc.properties[1]
    np.testing.assert_allclose([p.A, p.I1, p.I2], [0.01, 0.1 ** 4 / 12, 0.1 ** 4 / 12], rtol=1e-12, atol=0)
    bm = read_bdf(DATA / "pynastran_beam_modes/beam_modes.dat")
    # PBARL ROD r = 1: A = pi, J = pi / 2; CONM2 inertia 2.59E-3 on the diagonal
    np.testing.assert_allclose([bm.properties[1].A, bm.properties[1].J], [np.pi, np.pi / 2], rtol=1e-12, atol=0)
    np.testing.assert_allclose(np.diag(bm.masses[21].inertia), 2.59e-3, rtol=1e-12, atol=0)
    assert bm.unsupported == {"EIGRL": 1, "USET": 1}
    assert bm.includes and bm.includes[0].endswith("cbar_cbeam.blk")


def test_free_field_replication_with_se():
    # with_se.dat: GRID,1,,0.,0.,300. then =,*1,,*300.,== and =6 -> grids 2..8 at x = 300 .. 2100
    m = read_bdf(DATA / "pyyeti_with_se/with_se.dat")
    xs = [m.grids[g].xyz[0] for g in range(1, 9)]
    np.testing.assert_allclose(xs, 300.0 * np.arange(8), rtol=0, atol=1e-9)
    np.testing.assert_allclose(m.grids[8].xyz[1:], (0.0, 300.0), rtol=0, atol=0)
    # GRID,35,,150.,-30.,150. / =,36,,=,330.,== / =,*1,,=,*300.,== / =3 -> grid 40 at y = 1530
    np.testing.assert_allclose(m.grids[40].xyz, (150.0, 1530.0, 150.0), rtol=0, atol=1e-9)
    # PBAR,102,302,== copies the fields of PBAR 101
    np.testing.assert_allclose(m.properties[102].A, 201.06, rtol=0, atol=0)
    assert m.elements[107].g0 == 48


def test_cord2r_grids_and_continuations():
    lines = [
        "CORD2R,1,0,1.,0.,0.,1.,0.,1.",
        "+,2.,0.,0.",
        "CORD2R         2       1     0.0     0.0     0.0     1.0     0.0     0.0+",
        "+            0.0     1.0     0.0",
        "GRID,10,1,1.,2.,3.",
        "GRID*                 11               2             1.0             0.0",
        "*                    0.0               0",
    ]
    m = parse_bdf_lines(lines)
    # frame 1: origin (1,0,0), z along basic z, x along basic x -> grid 10 at (2, 2, 3)
    np.testing.assert_allclose(m.grid_basic(10), [2.0, 2.0, 3.0], rtol=0, atol=1e-12)
    # frame 2 in frame 1: z along frame-1 x, xz-plane through frame-1 y -> x2 = y1; 1.0 along x2 -> y1
    np.testing.assert_allclose(m.grid_basic(11), [1.0, 1.0, 0.0], rtol=0, atol=1e-12)


def test_bad_supported_card_names_file_line_card(tmp_path):
    p = tmp_path / "bad.bdf"
    p.write_text("BEGIN BULK\nGRID           1       0     0.0     abc     0.0\nENDDATA\n")
    with pytest.raises(NastranParseError) as info:
        read_bdf(p)
    assert (info.value.line, info.value.block) == (2, "GRID") and "abc" in str(info.value)


def test_missing_include_is_reported(tmp_path):
    p = tmp_path / "main.bdf"
    p.write_text("BEGIN BULK\nINCLUDE 'nothere.blk'\nENDDATA\n")
    with pytest.raises(NastranParseError) as info:
        read_bdf(p)
    assert info.value.block == "INCLUDE" and info.value.line == 2


def test_recursive_include_stops(tmp_path):
    p = tmp_path / "self.blk"
    p.write_text("INCLUDE 'self.blk'\n")
    with pytest.raises(NastranParseError, match="nesting"):
        read_bdf(p)


def test_incomplete_original_deck_reads_with_tabs():
    # ha145.bdf stops after MAT1 (no RHO): 40 grids, 28 CQUAD4, no PSHELL
    m = read_bdf(DATA / "broken/ha145_INCOMPLETE_original.bdf")
    assert len(m.grids) == 40 and m.count("CQUAD4") == 28 and not m.properties
    np.testing.assert_allclose(m.materials[1].rho, 0.0, rtol=0, atol=0)


def test_lumped_mass_reproduces_gpwg():
    # beam_modes and rdop2gpwg use lumped mass (no COUPMASS): R^T M R must equal the printed M0
    for deck, run in [("pynastran_beam_modes/beam_modes.dat", "pynastran_beam_modes/beam_modes.f06"),
                      ("pyyeti_rdop2gpwg/rdop2gpwg_1.dat", "pyyeti_rdop2gpwg/rdop2gpwg_1.f06")]:
        m = read_bdf(DATA / deck)
        w = read_f06(DATA / run).weight()
        ids, M = lumped_mass_matrix(m)
        _, xyz = m.grids_basic(ids)
        M0 = rigid_body_modes(xyz, np.zeros(3)).T @ M @ rigid_body_modes(xyz, np.zeros(3))
        np.testing.assert_allclose(M0, w.M0, rtol=0, atol=1e-6 * np.abs(w.M0).max())


def test_lumped_mass_reproduces_generalized_mass_beam_modes():
    # phi^T M phi of the printed (MAX-normalised) vectors = GENERALIZED MASS column of beam_modes.f06
    m = read_bdf(DATA / "pynastran_beam_modes/beam_modes.dat")
    r = read_f06(DATA / "pynastran_beam_modes/beam_modes.f06")
    v = r.vectors()
    _, M = lumped_mass_matrix(m, v.grid_ids)
    phi = vectors_in_basic(v, m).reshape(v.n_modes, -1)
    gm = np.einsum("ij,jk,ik->i", phi, M, phi)
    np.testing.assert_allclose(gm, r.modes().generalized_mass, rtol=1e-5, atol=0)


def test_dmig_punch_and_participation_factors_zhaowei():
    mats = read_dmig_punch(DATA / "zhaowei_test_case/test_case.pch")
    assert set(mats) == {"KAAX", "MAAX", "VAX"}
    M = mats["MAAX"]
    assert M.values.shape == (10, 10) and M.form == 6
    np.testing.assert_allclose(M.values, M.values.T, rtol=0, atol=0)
    # D exponents: MAAX(1T3, 1T3) = 1.002857214D+01; CONM2 1080 at grid 3 T3 -> 1.100057144D+03
    np.testing.assert_allclose(M.values[0, 0], 10.02857214, rtol=1e-12, atol=0)
    np.testing.assert_allclose(M.values[M.index_of(3, 3), M.index_of(3, 3)], 1100.057144, rtol=1e-12, atol=0)
    r = read_f06(DATA / "zhaowei_test_case/test_case.f06")
    deck = read_bdf(DATA / "zhaowei_test_case/test_case.bdf")
    v = r.vectors()
    dofs = M.row_dofs
    phi = np.array([[v.values[k, v.grid_index(g), c - 1] for g, c in dofs] for k in range(v.n_modes)])
    gm = r.modes().generalized_mass
    # the a-set mass matrix reproduces the printed generalized masses (MASS normalisation: 1.0)
    np.testing.assert_allclose(np.einsum("ij,jk,ik->i", phi, M.values, phi), gm, rtol=1e-5, atol=0)
    xyz = np.array([deck.grid_basic(int(g)) for g in dofs[:, 0]])
    R = rigid_body_modes(xyz, np.zeros(3)).reshape(-1, 6, 6)[np.arange(len(dofs)), dofs[:, 1] - 1]
    L = participation_factors(phi / np.sqrt(gm)[:, None], M.values, R)
    eff = L ** 2  # (6, N) effective masses of each mode
    rigid = np.diag(R.T @ M.values @ R)
    assert np.all(eff >= 0.0)
    # complete a-set basis: the effective masses sum to the rigid mass (T3: 1080 + beam), never more
    assert np.all(eff.sum(axis=1) <= rigid * (1 + 1e-5) + 1e-9)
    np.testing.assert_allclose(eff.sum(axis=1)[[2, 3]], rigid[[2, 3]], rtol=1e-4, atol=0)
    np.testing.assert_allclose(rigid[2], 1080.0 + 2700.0 * 0.01 * 4.0, rtol=1e-6, atol=0)


@pytest.mark.parametrize("run, deck, counts", [
    # README: with_se echo 60 GRID, 117 CBAR, 5 MAT1/PBAR; actuator 3 GRID, 3 CONM2, 2 CELAS2, SPOINT,
    # EPOINT, 2 TF, MPC; beam_modes and ha145e as their decks
    ("pyyeti_with_se/with_se.out", "pyyeti_with_se/with_se.dat", {"GRID": 60, "CBAR": 117, "MAT1": 5, "PBAR": 5}),
    ("pynastran_actuator_tf/actuator_tf_modeling.f06", "pynastran_actuator_tf/actuator_tf_modeling.bdf",
     {"GRID": 3, "CONM2": 3, "CELAS2": 2, "SPOINT": 1, "EPOINT": 1, "TF": 2, "MPC": 1}),
    ("pynastran_beam_modes/beam_modes.f06", "pynastran_beam_modes/beam_modes.dat", {"GRID": 12, "CBAR": 9, "CBEAM": 1}),
    ("pynastran_ha145e/ha145e.f06", "pynastran_ha145e/ha145e_deck_from_f06_echo.bdf", {"GRID": 40, "CQUAD4": 28}),
])
def test_sorted_bulk_echo_is_a_deck(run, deck, counts):
    echo = parse_bdf_lines(read_f06(DATA / run).bulk_echo, "echo")
    original = read_bdf(DATA / deck)
    for card, n in counts.items():
        assert echo.count(card) == n == original.count(card), card
    ids, xyz = original.grids_basic()
    np.testing.assert_allclose(echo.grids_basic(ids)[1], xyz, rtol=1e-6, atol=1e-9)


def test_eigenvectors_rotated_from_displacement_frames():
    # CORD2R 1: z along basic x, x along basic y (A origin, B on +x, C on +y); grid 5 with CD = 1
    deck = parse_bdf_lines(["CORD2R,1,0,0.,0.,0.,1.,0.,0.", "+,0.,1.,0.", "GRID,5,,0.,0.,0.,1"])
    from nastran_io.results import Eigenvectors

    vals = np.zeros((1, 1, 6))
    vals[0, 0, 0] = 1.0  # T1 of the cd frame = basic y
    vals[0, 0, 5] = 2.0  # R3 of the cd frame = about basic x
    v = Eigenvectors(0, 1, np.array([1]), np.array([1.0]), np.array([0.1]), np.array([5]), vals,
                     np.zeros(0, int), np.zeros((1, 0)), 1)
    out = vectors_in_basic(v, deck)
    np.testing.assert_allclose(out[0, 0], [0, 1, 0, 2, 0, 0], rtol=0, atol=1e-12)


def test_readme_boundary_conditions_and_sections():
    """Data README, BCs column and model column: beam_modes SPC 123456 at grid 1 (case control
    SPC = 1); mode_solid_shell_bar SPC1 123456 at grids 22-25 and SPC1 456 at grids 5-13 (set
    123456, selected through an SPCADD, which is counted as unsupported); test_case PBARL BAR."""
    beam = read_bdf(DATA / "pynastran_beam_modes/beam_modes.dat")
    assert [(c.type, c.sid, c.grid, c.components) for c in beam.constraints] == [("SPC", 1, 1, "123456")]
    assert "SPC = 1" in beam.case_control
    msb = read_bdf(DATA / "pynastran_mode_solid_shell_bar/mode_solid_shell_bar.bdf")
    clamp = sorted(c.grid for c in msb.constraints if c.components == "123456")
    rot = sorted(c.grid for c in msb.constraints if c.components == "456")
    assert clamp == [22, 23, 24, 25] and rot == list(range(5, 14))
    assert msb.unsupported["SPCADD"] == 1
    tc = read_bdf(DATA / "zhaowei_test_case/test_case.bdf")
    (p,) = tc.properties.values()
    assert (p.type, p.section) == ("PBARL", "BAR")
    # ha145e: the tapered leading / trailing rows carry corner thicknesses (CQUAD4 continuation)
    ha = read_bdf(DATA / "pynastran_ha145e/ha145e_deck_from_f06_echo.bdf")
    assert ha.elements[1].thickness == (0.0, 0.0, 0.041, 0.041) and ha.elements[22].thickness == (0.041, 0.041, 0.0, 0.0)
    assert ha.elements[10].thickness is None


def test_replication_in_a_named_free_field_card_that_is_not_a_number(tmp_path):
    # a named free-field card copying the card above with an increment "*1" of a field that is
    # not a number (found by the deck fuzzing: a damaged card name before "=,*1,,=,*-300.,=="):
    # a NastranParseError naming the file and the line, not a bare ValueError
    deck = tmp_path / "rep.bdf"
    deck.write_text("BEGIN BULK\nPARAM,WTMASS,.0025\nPARAM,*1,=\nENDDATA\n")
    with pytest.raises(NastranParseError) as info:
        read_bdf(deck)
    assert info.value.line == 3 and "replication" in str(info.value)


def test_large_field_names_and_continuations_as_real_echoes_print_them():
    # MSC 2019 and Simcenter 2020 sorted echoes print large-field cards as "MAT1   *" and
    # "GRID   *3 ..." with a continuation "*000000F..." (cofe__svanberg_beam_modes.f06 line 225,
    # pyyeti__cla2020_residual.out echo card 82): the name is MAT1 / GRID, the continuation four
    # 16-character fields after its marker
    lines = ["MAT1   *501             1.44+9                          .33",
             "*       5.37078819",
             "GRID   *3               0               0.600000000E+03 0.000000000E+00  000000F",
             "*000000F0.300000000E+03 0               0               0                000000G"]
    d = parse_bdf_lines(lines, "echo")
    assert d.materials[501].rho == pytest.approx(5.37078819, rel=1e-12)
    assert d.materials[501].E == pytest.approx(1.44e9, rel=1e-12)
    assert d.grids[3].xyz == pytest.approx((600.0, 0.0, 300.0), rel=1e-12)
    assert not d.unsupported


def test_pbarl_section_not_read_is_counted_and_named_where_used(tmp_path):
    # NX 5.1 fict_mass prints PBARL T sections (f06 echo): the deck reads (the geometry stands),
    # the section is counted as unsupported, and the lumped mass that needs it names it
    from nastran_io.modal import lumped_mass_matrix

    deck = tmp_path / "t.bdf"
    deck.write_text("BEGIN BULK\nGRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nCBAR,1,7,1,2,0.,1.,0.\n"
                    "MAT1,3,7.+10,,.3,2700.\nPBARL,7,3,,T\n,.1,.2,.01,.01\nENDDATA\n")
    m = read_bdf(deck)
    assert m.unsupported == {"PBARL T": 1} and 7 not in m.properties and len(m.grids) == 2
    with pytest.raises(NastranDataError, match="property 7, a PBARL 7 of section type 'T'"):
        lumped_mass_matrix(m)
