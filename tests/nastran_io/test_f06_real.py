"""f06 reader against the real runs in tests/data/nastran (facts from its README, read
from the files themselves: eigenvalue tables, eigenvector blocks, GPWG output)."""

import re
from pathlib import Path

import numpy as np
import pytest

from nastran_io import NastranParseError, parse_f06_text, read_f06

DATA = Path(__file__).resolve().parents[1] / "data" / "nastran"


def f06(rel: str):
    return read_f06(DATA / rel)


def test_beam_modes_simcenter():
    # beam_modes.f06: Simcenter Nastran 2019.2, 10 modes (EIGRL MAX norm), 10 vectors x 12 grids,
    # GPWG ref 0, mass 2.610514E-02, X-CG 5.496071; first Hz 4.566603E+02 x2, 2.674588E+03
    r = f06("pynastran_beam_modes/beam_modes.f06")
    assert (r.flavour, r.product, r.version) == ("NX", "Simcenter Nastran", "2019.2")
    t = r.modes()
    assert t.n_modes == 10
    np.testing.assert_allclose(t.cycles[:3], [4.566603e2, 4.566603e2, 2.674588e3], rtol=1e-12, atol=0)
    np.testing.assert_allclose(t.generalized_mass[0], 8.801022e-03, rtol=1e-12, atol=0)  # MAX norm: not 1
    v = r.vectors()
    assert v.values.shape == (10, 12, 6)
    np.testing.assert_array_equal(v.grid_ids, np.arange(1, 13))
    # eigenvector 1, grid 11 T3 is the MAX-normalised 1.0; grid 12 (unconnected) prints 0.0
    np.testing.assert_allclose(v.values[0, 10, 2], 1.0, rtol=0, atol=0)
    np.testing.assert_allclose(v.values[:, 11, :], 0.0, rtol=0, atol=0)
    np.testing.assert_allclose(v.eigenvalue[0], 8.232777e6, rtol=1e-12, atol=0)
    w = r.weight()
    assert w.reference_point == 0
    np.testing.assert_allclose(w.mass, 2.610514e-02, rtol=1e-12, atol=0)
    np.testing.assert_allclose(w.direction_cg[1, 0], 5.496071, rtol=1e-12, atol=0)
    np.testing.assert_allclose(w.cg_from_reference, [5.496071, 0.0, 0.0], rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(w.M0, w.M0.T, rtol=0, atol=1e-12)
    assert {"REAL EIGENVALUES", "REAL EIGENVECTOR", "GRID POINT WEIGHT GENERATOR"} <= set(r.blocks_read)
    assert "SORTED BULK DATA ECHO" in r.blocks_seen and "MODEL SUMMARY" in r.blocks_seen
    assert r.complete and not r.meffmass


def test_ha145e_headerless_msc():
    # ha145e.f06: MSC/NASTRAN stamp 4/28/98, no banner, no END OF JOB; 37 eigenvalues, modes 5-37 with
    # generalized mass 0.0; vectors for modes 1-4 x 40 grids; GPWG reference point 17, mass 4.000018E-02
    r = f06("pynastran_ha145e/ha145e.f06")
    assert r.flavour == "MSC" and r.version == "stamp 4/28/98"
    t = r.modes()
    assert t.n_modes == 37
    np.testing.assert_allclose(t.cycles[:3], [3.434399e1, 2.100004e2, 2.604287e2], rtol=1e-12, atol=0)
    np.testing.assert_allclose(t.generalized_mass[4:], 0.0, rtol=0, atol=0)
    assert np.all(t.generalized_mass[:4] > 0)
    v = r.vectors()
    assert v.values.shape == (4, 40, 6)
    w = r.weight()
    assert w.reference_point == 17
    np.testing.assert_allclose(w.mass, 4.000018e-02, rtol=1e-12, atol=0)
    # the sorted bulk echo is kept: it holds PARAM WTMASS .0025901 (README)
    assert any(line.startswith("PARAM   WTMASS") for line in r.bulk_echo)


def test_mode_solid_shell_bar_interleaved_tables():
    # MSC.Nastran 2005 (Version 2005.1.0): 3 modes x 25 grids, vectors interleaved with stress tables
    r = f06("pynastran_mode_solid_shell_bar/mode_solid_shell_bar.f06")
    assert (r.flavour, r.version) == ("MSC", "2005.1.0")
    np.testing.assert_allclose(r.modes().cycles, [7.126832e1, 7.595746e1, 1.257872e2], rtol=1e-12, atol=0)
    v = r.vectors()
    assert v.values.shape == (3, 25, 6) and np.all(np.isfinite(v.values))
    assert not r.gpwg and not r.meffmass
    assert "STRESSES IN HEXAHEDRON SOLID ELEMENTS (HEXA)" in r.blocks_seen


def test_actuator_complex_summary_and_augmentation():
    # SOL 110: 3 real roots (BEFORE AUGMENTATION), 7 complex roots; CYCLES as printed in the README
    r = f06("pynastran_actuator_tf/actuator_tf_modeling.f06")
    t = r.modes()
    assert t.augmentation == "before"
    np.testing.assert_allclose(t.cycles, [0.0, 7.957747e-02, 2.756644e-01], rtol=1e-12, atol=0)
    (c,) = r.complex_eigenvalues
    np.testing.assert_allclose(
        c.cycles, [7.375123e-02, 7.375123e-02, 2.714688e-01, 2.714688e-01, 0.0, 2.757223, 2.757223],
        rtol=1e-12, atol=0)
    np.testing.assert_array_equal(c.extraction_order, [3, 4, 5, 6, 7, 1, 2])
    np.testing.assert_allclose(c.real[4], -10.0, rtol=1e-12, atol=0)
    assert "COMPLEX EIGENVECTOR" in r.blocks_seen and "COMPLEX EIGENVECTOR" not in r.blocks_read
    assert not r.eigenvectors  # only complex vectors are printed


@pytest.mark.parametrize("name, kind", [("rdop2gpwg_1.f06", "GRID POINT WEIGHT GENERATOR"),
                                        ("rdop2gpwg_2.f06", "WEIGHT CHECK")])
def test_rdop2gpwg_weight_blocks(name, kind):
    # 18 modes, 6 rigid (unsorted), first elastic 2.227347E+01 ..., GPWG/WEIGHT CHECK mass 5.005019E+01
    r = f06(f"pyyeti_rdop2gpwg/{name}")
    t = r.modes()
    assert t.n_modes == 18
    np.testing.assert_allclose(t.cycles[:3], [2.286826e-06, 1.487154e-06, 1.757003e-06], rtol=1e-12, atol=0)
    np.testing.assert_allclose(t.cycles[6:9], [2.227347e1, 2.467419e1, 2.788453e1], rtol=1e-12, atol=0)
    w = r.weight()
    assert w.kind == kind and w.reference_point == 0
    np.testing.assert_allclose(w.mass, 5.005019e1, rtol=1e-12, atol=0)
    assert not r.eigenvectors


def test_with_se_superelements_and_residual_vectors():
    # NX Nastran 9.1, superelements 100-400 + residual; system modes SUBCASE 5, SE 0: 16 modes, 6 rigid
    r = f06("pyyeti_with_se/with_se.out")
    assert (r.flavour, r.version) == ("NX", "9.1")
    sys_t = r.modes()
    assert (sys_t.superelement, sys_t.subcase, sys_t.n_modes) == (0, 5, 16)
    np.testing.assert_allclose(sys_t.cycles[:3], [1.557361e-05, 1.374138e-05, 3.564857e-06], rtol=1e-12, atol=0)
    np.testing.assert_allclose(sys_t.cycles[6:9], [1.698802, 1.767596, 1.861064], rtol=1e-12, atol=0)
    se200 = [t for t in r.eigenvalues if t.superelement == 200]
    # before augmentation (126 modes over 3 pages), the residual-vector table, after augmentation (44)
    assert [(t.augmentation, t.n_modes) for t in se200] == [("before", 126), ("", 6), ("after", 44)]
    before = se200[0]
    np.testing.assert_array_equal(before.mode, np.arange(1, 127))
    np.testing.assert_array_equal(before.extraction_order[:3], [8, 7, 9])  # order is not the mode number
    assert r.modes(subcase=2).augmentation == "after"
    assert {t.superelement for t in r.eigenvalues} == {0, 100, 200, 300, 400}
    assert {t.subcase for t in r.eigenvalues} == {1, 2, 3, 4, 5}  # 5 subcases, one per superelement


def test_zhaowei_cp1252_and_extraction_order():
    # MSC Nastran 2013 (Version 2013.0.0), bytes 0x95/0x96 not UTF-8; 10 modes, 2 rigid, order 7,10,9,...
    raw = (DATA / "zhaowei_test_case/test_case.f06").read_bytes()
    assert b"\x95" in raw or b"\x96" in raw
    r = f06("zhaowei_test_case/test_case.f06")
    assert r.flavour == "MSC" and r.version.startswith("2013.0.0")
    t = r.modes()
    np.testing.assert_array_equal(t.extraction_order[:4], [7, 10, 9, 8])
    np.testing.assert_allclose(t.cycles[:3], [0.0, 0.0, 2.114057e1], rtol=1e-12, atol=0)
    v = r.vectors()
    assert v.values.shape == (10, 5, 6)
    np.testing.assert_allclose(v.values[0, :, 2], 2.901294e-02, rtol=1e-12, atol=0)


def test_truncated_file_names_file_line_block_and_keeps_partial():
    path = DATA / "broken/beam_modes_TRUNCATED_mid_eigenvector4.f06"
    with pytest.raises(NastranParseError) as info:
        read_f06(path)
    err = info.value
    # the file stops inside line 540 (README: lines 1-539 plus 48 characters of line 540)
    assert (err.line, err.block) == (540, "REAL EIGENVECTOR")
    assert err.file == str(path) and str(path) in str(err)
    assert err.partial is not None and err.partial.modes().n_modes == 10
    part = read_f06(path, partial=True)
    assert not part.complete and isinstance(part.error, NastranParseError)
    # vectors 1-3 complete, vector 4 up to grid 6
    v = part.vectors()
    np.testing.assert_array_equal(v.mode, [1, 2, 3, 4])
    assert np.all(np.isfinite(v.values[:3])) and np.isnan(v.values[3, 6:]).all()


def test_missing_file_is_parse_error(tmp_path):
    with pytest.raises(NastranParseError) as info:
        read_f06(tmp_path / "none.f06")
    assert info.value.block == "file"


def test_crlf_copy_reads_the_same(tmp_path):
    # some f06 files in the wild use CR LF endings (data README): same result as the LF original
    src = (DATA / "pynastran_beam_modes/beam_modes.f06").read_bytes()
    p = tmp_path / "crlf.f06"
    p.write_bytes(src.replace(b"\n", b"\r\n"))
    a, b = read_f06(DATA / "pynastran_beam_modes/beam_modes.f06"), read_f06(p)
    np.testing.assert_array_equal(b.vectors().values, a.vectors().values)
    np.testing.assert_array_equal(b.weight().M0, a.weight().M0)
    assert b.blocks_seen == a.blocks_seen and b.bulk_echo == a.bulk_echo


def test_wtmass_from_sorted_echo():
    # ha145e echo: PARAM WTMASS .0025901; beam_modes echo: no WTMASS (default 1.0); rdop2gpwg: no echo
    assert read_f06(DATA / "pynastran_ha145e/ha145e.f06").wtmass == 0.0025901
    assert read_f06(DATA / "pynastran_beam_modes/beam_modes.f06").wtmass == 1.0
    assert read_f06(DATA / "pyyeti_rdop2gpwg/rdop2gpwg_1.f06").wtmass is None


def test_inboard_weight_check_of_five_sets():
    # inboard.out (pyyeti, NX Nastran 9.1): WEIGHTCHECK(SET=ALL) prints the G, N, F, A and V sets
    # (data README); G mass 1.755052E+00; V set M O 1.458716E+00 and -17 -16 -16 -17 -5 -5 %
    r = f06("pyyeti_inboard_weightcheck/inboard.out")
    assert (r.flavour, r.version) == ("NX", "9.1")
    sets = [w.dof_set for w in r.weight_checks()]
    assert sets == ["G", "N", "F", "A", "V"]
    g, v = r.weight_checks()[0], r.weight_checks()[4]
    np.testing.assert_allclose(g.mass, 1.755052, rtol=1e-12, atol=0)
    np.testing.assert_allclose(g.direction_cg[1, 0], 1.039998e03, rtol=1e-12, atol=0)   # Y direction X-C.G.
    np.testing.assert_allclose(v.M0[0, 0], 1.458716, rtol=1e-12, atol=0)
    np.testing.assert_array_equal(v.percent_change, [-17, -16, -16, -17, -5, -5])
    for w in r.weight_checks()[1:4]:
        np.testing.assert_array_equal(w.percent_change, np.zeros(6))
        assert w.S is None and w.I_S is None
    assert r.weight() is g   # the whole-model (G-set) output
    # before augmentation (3 modes, 6.129345E+00 Hz first), the residual vectors (6), after (9)
    assert [(t.augmentation, t.n_modes) for t in r.eigenvalues] == [("before", 3), ("", 6), ("after", 9)]
    np.testing.assert_allclose(r.modes().cycles[0], 6.129345, rtol=1e-12, atol=0)


def test_blocks_skipped_with_their_first_line():
    # beam_modes.f06: M O D E L   S U M M A R Y at line 208, E I G E N V A L U E  A N A L Y S I S
    # S U M M A R Y (READ MODULE) at line 410 (grep -n of the file)
    r = f06("pynastran_beam_modes/beam_modes.f06")
    skipped = dict(r.blocks_skipped)
    assert skipped["MODEL SUMMARY"] == 208 and skipped["EIGENVALUE ANALYSIS SUMMARY"] == 410
    assert not set(skipped) & set(r.blocks_read)
    js = r.summary()["blocks_skipped"]
    assert {"name": "MODEL SUMMARY", "line": 208} in js
    # the case-control echo is read (its line 14 selects the SPC set: "SPC = 1")
    assert r.case_control[13] == "SPC = 1" and r.case_control[-1] == "BEGIN BULK"
    assert r.end_of_job and r.complete


@pytest.mark.parametrize("rel", ["pynastran_beam_modes/beam_modes.f06", "pynastran_ha145e/ha145e.f06",
                                 "pyyeti_with_se/with_se.out", "zhaowei_test_case/test_case.f06",
                                 "pynastran_mode_solid_shell_bar/mode_solid_shell_bar.f06",
                                 "pynastran_actuator_tf/actuator_tf_modeling.f06",
                                 "pyyeti_rdop2gpwg/rdop2gpwg_1.f06", "pyyeti_inboard_weightcheck/inboard.out"])
def test_every_real_run_passes_the_cross_checks(rel):
    # the consistency checks (eigenvalue columns, numbering, vectors against the table, echo
    # numbering, weight-check percentages) hold in every real run of the data folder
    r = f06(rel)
    assert r.complete and r.eigenvalues
    for t in r.eigenvalues:
        np.testing.assert_array_equal(t.mode, np.arange(1, t.n_modes + 1))


def test_nx_banner_versions_with_a_maintenance_pack():
    # NX banners print "VERSION -   9.1" (inboard.out line 65) and, with a maintenance pack,
    # "VERSION -  8.5 MP1" (the NX 8.5 banner layout, seen in real runs): the whole label is the version
    text = (DATA / "pyyeti_inboard_weightcheck/inboard.out").read_text("latin-1")
    assert read_f06(DATA / "pyyeti_inboard_weightcheck/inboard.out").version == "9.1"
    line = next(t for t in text.splitlines() if "VERSION -" in t)
    patched = text.replace(line, line.replace("VERSION -   9.1    ", "VERSION -  8.5 MP1 "), 1)
    assert "VERSION -  8.5 MP1" in patched
    r = parse_f06_text(patched, "nx85.out")
    assert (r.flavour, r.version) == ("NX", "8.5 MP1")


def test_buckling_vectors_print_no_cycles():
    # SOL 105 prints "R E A L   E I G E N V E C T O R   N O .  n" without "CYCLES =" (MSC 2005
    # sbuckl2a); the same run without CYCLES in its titles: the same vectors, CYCLES not printed
    # (NaN), matched to the table by mode number and EIGENVALUE
    path = DATA / "pynastran_beam_modes/beam_modes.f06"
    text = path.read_text("latin-1")
    ref = read_f06(path).vectors()
    cut = "\n".join(re.sub(r"^( +)CYCLES = +\S+(?= +R E A L   E I G E N V E C T O R)",
                           lambda m: " " * len(m.group(0)), t) for t in text.split("\n"))
    assert cut.count("CYCLES =") == text.count("CYCLES =") - 10
    v = parse_f06_text(cut, "buckling.f06").vectors()
    np.testing.assert_array_equal(v.values, ref.values)
    np.testing.assert_array_equal(v.eigenvalue, ref.eigenvalue)
    assert np.isnan(v.cycles).all() and "buckling" in v.matched
    # a damaged EIGENVALUE line then matches no row: refused, not read under a wrong table
    bad = cut.replace("EIGENVALUE =  8.232777E+06", "EIGENVALUE =  8.232787E+06", 1)
    with pytest.raises(NastranParseError, match="matches no row"):
        parse_f06_text(bad, "buckling.f06")


def test_subcase_label_with_text_after_it():
    # a LABEL comment cut at the page width after the subcase label ("SUBCASE 4 $ ADDED FO",
    # MSC 2005 sbuckl2a): the label still names the subcase of the page
    from nastran_io.synthetic import chain_model, run_text

    text = run_text(chain_model(10), flavour="MSC", vectors=3)
    r0 = parse_f06_text(text)
    i = text.index("R E A L   E I G E N V E C T O R")
    i = text.rindex("SUBCASE 1\n", 0, i)               # the page header of the first vector
    j = min(text.index(t, i) for t in ("MODAL PARTICIPATION", "MODAL EFFECTIVE", "END OF JOB") if t in text[i:])
    j = text.rindex("SUBCASE 1\n", 0, j)               # the vectors' pages only (MEFFMASS keeps its subcase)
    mid = text[i:j].replace("SUBCASE 1\n", "SUBCASE 7 $ ADDED FO\n")
    r = parse_f06_text(text[:i] + mid + text[j:])
    v = r.vectors()
    assert v.subcase == 7 and r0.vectors().subcase == 1
    np.testing.assert_array_equal(v.values, r0.vectors().values)
    assert "subcase 7, which has no table of its own" in v.matched
