"""f06 reader on runs written in the real MSC / NX layouts by nastran_io.synthetic, from a
model whose every value is known (ChainModel: exact modes, participation factors, effective
masses, A-set and G/N/F/A-set rigid-body masses, numpy eigh, nothing rounded but the
printing): the MEFFMASS tables of MSC and NX (the data README's section "MEFFMASS and
WEIGHTCHECK output as real MSC and NX runs print it"), over five pages for 250 modes, a
superelement run, NX weight checks of four DOF sets; the damage the issue lists (each an
error naming the line, or handled with the undamaged result); page breaks, CRLF, files that
are not Nastran runs; the fixed-column eigenvector kernel against float(token)."""

import io
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nastran_io.f06._kernel as f06_kernel
import nastran_io.f06._source as f06_source
import nastran_io.f06.eigenvectors as f06_vectors
from nastran_io import NastranParseError, parse_f06_text, read_f06
from nastran_io.synthetic import F06Writer, chain_model, run_text, write_modes_f06, write_superelement_f06

#: %13.6E prints 7 significant digits: the relative rounding is at most 5e-7 (half a unit of the
#: 7th digit of a mantissa >= 1)
PRINT = 5.0000001e-7


def _printed(got, exact):
    np.testing.assert_allclose(got, exact, rtol=PRINT, atol=0)


def _lines(text):
    return text.split("\n")


def _index(lines, start, after=0):
    """Index of the first line starting with ``start`` at or after ``after``."""
    return next(i for i in range(after, len(lines)) if lines[i].startswith(start))


def _title(lines, name):
    """Index of the title line ``name`` (the whole line, centred)."""
    return next(i for i, t in enumerate(lines) if t.strip() == name)


@pytest.fixture(scope="module")
def msc12():
    m = chain_model(12)
    return m, run_text(m, flavour="MSC", vectors=3)


def test_meffmass_msc_values_exact(msc12):
    """Every MEFFMASS table of a 66-mode MSC run equals the model's values to print precision."""
    m, text = msc12
    r = parse_f06_text(text)
    mm = r.meff()
    q = m.meffmass(np.zeros(3))
    assert (mm.superelement, mm.subcase, mm.n_modes, mm.reference_point) == (0, 1, 66, 0)
    np.testing.assert_array_equal(mm.modes, np.arange(1, 67))
    _printed(mm.frequencies_hz, np.sqrt(m.omega2) / (2 * np.pi))
    _printed(mm.participation_factors.values, q["pf"])       # Gamma = m_gen^-1 phi^T M R
    _printed(mm.effective_mass.values, q["em"])              # Gamma^2 m_gen
    _printed(mm.effective_weight.values, q["ew"])            # em / WTMASS
    _printed(mm.effective_mass_fraction.values, q["fraction"])  # em / diag(A-set)
    _printed(mm.effective_mass_fraction.sums, np.cumsum(q["fraction"], axis=0))
    _printed(mm.effective_mass.total, q["em"].sum(axis=0))
    _printed(mm.total_effective_mass_fraction, q["total_fraction"])
    _printed(mm.effective_mass_matrix, q["emm"])
    _printed(mm.a_set_rigid_body_mass_matrix, q["aset"])
    # the A-set matrix leaves out clamped grid 1 (mass 2.0e-3 deck units, WTMASS 1): GPWG - A-set = grid 1
    np.testing.assert_allclose(r.weight().M0[0, 0] - mm.a_set_rigid_body_mass_matrix[0, 0], m.mass,
                               rtol=1e-5, atol=0)
    assert mm.weight_per_mass == pytest.approx(1.0, rel=1e-6, abs=0)
    d = mm.to_dict()
    assert len(d["participation_factors"]) == 66 and len(d["effective_mass_fraction"][0]) == 6
    assert np.array(d["a_set_rigid_body_mass_matrix"]).shape == (6, 6)
    assert {"MODAL PARTICIPATION FACTORS", "MODAL EFFECTIVE MASS FRACTION", "MODAL EFFECTIVE WEIGHT",
            "A-SET RIGID BODY MASS MATRIX"} <= set(r.blocks_read)
    assert r.end_of_job and r.complete and r.flavour == "MSC" and r.version == "2018.0"


def test_nx_layout_reads_the_same_numbers(msc12):
    """NX prints the fraction tables without the (FOR TRANSLATIONAL / ROTATIONAL ...) subtitle."""
    m, text_msc = msc12
    text_nx = run_text(m, flavour="NX", vectors=3)
    assert "(FOR TRANSLATIONAL DEGREES OF FREEDOM)" in text_msc
    assert "(FOR TRANSLATIONAL DEGREES OF FREEDOM)" not in text_nx and "(FOR ROTATIONAL" not in text_nx
    a, b = parse_f06_text(text_msc).meff(), parse_f06_text(text_nx).meff()
    for t in ("participation_factors", "effective_mass", "effective_weight", "effective_mass_fraction"):
        np.testing.assert_array_equal(getattr(a, t).values, getattr(b, t).values)
    np.testing.assert_array_equal(a.effective_mass_matrix, b.effective_mass_matrix)
    r = parse_f06_text(text_nx)
    assert (r.flavour, r.product, r.version) == ("NX", "NX Nastran", "10.2")


@pytest.mark.parametrize("flavour, product, version", [("MSC2013", "MSC Nastran", "2013.1.0"),
                                                       ("SIMCENTER", "Simcenter Nastran", "2019.1")])
def test_other_versions(flavour, product, version):
    r = parse_f06_text(run_text(chain_model(6), flavour=flavour))
    assert (r.product, r.version, r.meff().n_modes) == (product, version, 30)


@pytest.fixture(scope="module")
def run250():
    m = chain_model(43)
    return m, run_text(m, flavour="MSC", n_modes=250)


def test_250_modes_meffmass_over_five_pages(run250):
    """Every MEFFMASS table breaks every 50 modes: the continuation pages repeat the column header
    but not the title (README); all 250 rows are read and equal the model's."""
    m, text = run250
    assert text.count("MODAL PARTICIPATION FACTORS") == 1
    assert text.count("MODE     FREQUENCY               T1") == 3 * 5     # PF, EM, EW: 5 pages each
    assert text.count("MODE    FREQUENCY                      T1") == 5  # translational fractions
    r = parse_f06_text(text, "run250.f06")
    mm = r.meff()
    q = m.meffmass(np.zeros(3), 250)
    for t, key in ((mm.participation_factors, "pf"), (mm.effective_mass, "em"), (mm.effective_weight, "ew"),
                   (mm.effective_mass_fraction, "fraction")):
        np.testing.assert_array_equal(t.mode, np.arange(1, 251))
        _printed(t.values, q[key])
    t = r.modes()
    np.testing.assert_array_equal(t.mode, np.arange(1, 251))   # the eigenvalue table over five pages
    _printed(t.eigenvalue, m.omega2[:250])


def test_superelement_run_before_and_after_augmentation():
    comp, system = chain_model(5), chain_model(6)
    buf = io.StringIO()
    write_superelement_f06(buf, comp, system, n_before=8, n_residual=3, n_system=12)
    r = parse_f06_text(buf.getvalue())
    assert [(t.superelement, t.subcase, t.augmentation, t.n_modes) for t in r.eigenvalues] == [
        (100, 1, "before", 8), (100, 1, "", 3), (100, 1, "after", 11), (0, 2, "", 12)]
    se = r.meff(subcase=1, superelement=100)
    assert se.n_modes == 11          # the MEFFMASS tables follow the table after augmentation
    _printed(se.participation_factors.values, comp.meffmass(np.zeros(3), 11)["pf"])
    res = r.meff()                   # default: the residual structure
    assert (res.superelement, res.subcase, res.n_modes) == (0, 2, 12)
    _printed(res.effective_mass.values, system.meffmass(np.zeros(3), 12)["em"])
    assert r.modes().superelement == 0 and r.modes(superelement=100).augmentation == "after"


def test_nx_weight_check_of_four_sets():
    """WEIGHTCHECK(PRINT,SET=(ALL)): G like GPWG; N, F, A the M O and the percent change on the
    diagonal instead of S (README). The model: G = N (no MPC), F = A = G without clamped grid 1."""
    m = chain_model(10)
    r = parse_f06_text(run_text(m, flavour="NX", weight_check=True))
    sets = {w.dof_set: w for w in r.weight_checks()}
    assert list(sets) == ["G", "N", "F", "A"]
    exact = m.weight_sets(np.zeros(3))
    for k in "GNFA":
        _printed(sets[k].M0[np.abs(exact[k]) > 0], exact[k][np.abs(exact[k]) > 0])
    g = sets["G"]
    np.testing.assert_allclose(g.S, np.eye(3), rtol=0, atol=0)
    _printed(g.direction_mass, exact["G"][0, 0] * np.ones(3))
    assert sets["N"].S is None and sets["N"].direction_mass is None
    np.testing.assert_array_equal(sets["N"].percent_change, np.zeros(6))
    # printed as integers: rint(100 (M_F,ii / M_G,ii - 1)); translations: grid 1 holds 2e-3 of the
    # 2.5e-2 of the chain (masses 2e-3 (1 + s / 2), s = 0 .. 1 over 10 grids): -8 %
    expect = np.rint(100 * (np.diag(exact["F"]) / np.diag(exact["G"]) - 1))
    np.testing.assert_array_equal(sets["F"].percent_change, expect)
    assert expect[0] == -8.0 == np.rint(-100 * 2e-3 / (2e-3 * (10 + 0.5 * 5)))
    assert r.weight() is g and r.weight().is_g_set
    d = r.summary()["weight_checks"]
    assert [w["set"] for w in d] == ["G", "N", "F", "A"]
    assert d[2]["percent_change_matrix"][0][0] == -8.0 and d[2]["percent_change_matrix"][0][1] == 0.0


# ---- the damage the issue lists: each an error naming the line, or handled

def test_deleted_eigenvalue_row_is_an_error(run250):
    _m, text = run250
    lines = _lines(text)
    k = _index(lines, "       43        43")
    with pytest.raises(NastranParseError) as info:
        parse_f06_text("\n".join(lines[:k] + lines[k + 1:]), "d.f06")
    # numbering jumps 42 -> 44: the line of the row of mode 44 (now line k + 1)
    assert (info.value.line, info.value.block) == (k + 1, "REAL EIGENVALUES")
    assert "mode 44 where mode 43" in info.value.message


def test_deleted_participation_factor_row_is_an_error(run250):
    _m, text = run250
    lines = _lines(text)
    k = _index(lines, "  77 ", _title(lines, "MODAL PARTICIPATION FACTORS"))
    with pytest.raises(NastranParseError) as info:
        parse_f06_text("\n".join(lines[:k] + lines[k + 1:]), "d.f06")
    assert (info.value.line, info.value.block) == (k + 1, "MODAL PARTICIPATION FACTORS")


def test_deleted_and_nul_filled_eigenvector_rows_are_errors(msc12):
    _m, text = msc12
    lines = _lines(text)
    v2 = _index(lines, "          CYCLES", _index(lines, "          CYCLES") + 1)   # vector 2
    k = _index(lines, "             5      G", v2)
    with pytest.raises(NastranParseError) as info:
        parse_f06_text("\n".join(lines[:k] + lines[k + 1:]), "d.f06")
    assert (info.value.line, info.value.block) == (k + 1, "REAL EIGENVECTOR")
    assert "grid 6 where the first eigenvector of the subcase has grid 5" in info.value.message
    nul = lines[:k] + ["\x00" * len(lines[k]), "\x00" * len(lines[k + 1])] + lines[k + 2:]
    with pytest.raises(NastranParseError) as info:
        parse_f06_text("\n".join(nul), "d.f06")
    assert (info.value.line, info.value.block) == (k + 1, "REAL EIGENVECTOR")
    assert "control byte 0x00" in info.value.message


def test_repeated_page_header_inside_tables_is_handled(run250):
    """A page-header line printed twice inside the eigenvalue table and inside a MEFFMASS table:
    no mode lost (the undamaged result)."""
    _m, text = run250
    lines = _lines(text)
    ref = parse_f06_text(text)
    k = _index(lines, "       30        30")
    j = _index(lines, "  20 ", _title(lines, "MODAL EFFECTIVE MASS"))
    page = next(t for t in lines if t.startswith("1    SYNTHETIC RUN"))
    damaged = lines[:k] + [page] + lines[k:j] + [page] + lines[j:]
    r = parse_f06_text("\n".join(damaged))
    np.testing.assert_array_equal(r.modes().mode, np.arange(1, 251))
    np.testing.assert_array_equal(r.modes().cycles, ref.modes().cycles)
    np.testing.assert_array_equal(r.meff().effective_mass.values, ref.meff().effective_mass.values)


def test_nul_byte_at_the_start_of_an_eigenvalue_row_is_an_error(run250):
    _m, text = run250
    lines = _lines(text)
    k = _index(lines, "      200       200")
    lines[k] = "\x00" + lines[k][1:]
    with pytest.raises(NastranParseError) as info:
        parse_f06_text("\n".join(lines), "d.f06")
    assert (info.value.line, info.value.block) == (k + 1, "REAL EIGENVALUES")


@pytest.mark.parametrize("what, edit, block, message", [
    ("a SUM that is not the running total", ("   7", 3, "9.9"), "MODAL EFFECTIVE MASS FRACTION", "SUM"),
    ("a participation factor whose square is not the effective mass", ("   7", 2, "9.9"),
     "MODAL PARTICIPATION FACTORS", "PARTICIPATION FACTOR^2"),
    ("a TOTAL row not the column sums", ("              TOTAL", 1, "9.9"), "MODAL EFFECTIVE MASS", "TOTAL"),
])
def test_inconsistent_meffmass_tables_are_errors(msc12, what, edit, block, message):
    _m, text = msc12
    lines = _lines(text)
    start, tok, new = edit
    k = _index(lines, start, _title(lines, block))
    toks = lines[k].split()
    old = toks[tok]
    lines[k] = lines[k].replace(old, new + old[3:], 1)   # a changed mantissa, same width
    with pytest.raises(NastranParseError) as info:
        parse_f06_text("\n".join(lines), "d.f06")
    # the effective mass table is the one named when the factors do not square to it
    named = "MODAL EFFECTIVE MASS" if block == "MODAL PARTICIPATION FACTORS" else block
    assert info.value.block == named and message in info.value.message, what


def test_damaged_title_and_cut_file_are_errors(msc12):
    _m, text = msc12
    lines = _lines(text)
    k = next(i for i, t in enumerate(lines) if "R E A L   E I G E N V A L U E S" in t)
    bad = lines[:k] + [lines[k].replace("V A L", "V X L")] + lines[k + 1:]
    with pytest.raises(NastranParseError) as info:
        parse_f06_text("\n".join(bad), "d.f06")
    # the damaged title itself is named (a line within two or three letters of a title read)
    assert (info.value.line, info.value.block) == (k + 1, "REAL EIGENVALUES")
    assert "damaged title" in info.value.message
    # with the title gone, its column header stands alone: that line is named
    with pytest.raises(NastranParseError) as info:
        parse_f06_text("\n".join(lines[:k] + lines[k + 1:]), "d.f06")
    assert (info.value.line, info.value.block) == (k + 1, "REAL EIGENVALUES")
    assert "column header without its title" in info.value.message
    # the total effective mass fraction's title gone: its reference point line is named, not skipped
    # (a hypothesis mutation found the six fractions dropped silently)
    t = _title(lines, "TOTAL EFFECTIVE MASS FRACTION")
    with pytest.raises(NastranParseError) as info:
        parse_f06_text("\n".join(lines[:t] + lines[t + 1:]), "d.f06")
    assert info.value.block == "TOTAL EFFECTIVE MASS FRACTION" and info.value.line == t + 1
    assert "without its title" in info.value.message
    j = _index(lines, "  30 ", _title(lines, "MODAL PARTICIPATION FACTORS"))
    with pytest.raises(NastranParseError, match="file ends inside the MODAL PARTICIPATION FACTORS") as info:
        parse_f06_text("\n".join(lines[:j + 1]), "d.f06")
    part = parse_f06_text("\n".join(lines[:j + 1]), "d.f06", partial=True)
    assert not part.complete and part.modes().n_modes == 66


def test_files_that_are_not_nastran_runs(tmp_path):
    p = tmp_path / "passwd"
    p.write_text("root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin\n")
    with pytest.raises(NastranParseError, match="not a Nastran f06") as info:
        read_f06(p)
    assert info.value.file == str(p)
    if os.path.isfile("/etc/passwd"):
        with pytest.raises(NastranParseError) as info:
            read_f06("/etc/passwd")
        assert info.value.file == "/etc/passwd"
    q = tmp_path / "random.bin"
    q.write_bytes(np.random.default_rng(7).integers(0, 256, 4096, dtype=np.uint8).tobytes())
    with pytest.raises(NastranParseError) as info:
        read_f06(q)
    assert info.value.file == str(q)
    e = tmp_path / "empty.f06"
    e.write_bytes(b"")
    with pytest.raises(NastranParseError, match="not a Nastran f06"):
        read_f06(e)


# ---- layout robustness

def test_crlf_reads_the_same(msc12):
    _m, text = msc12
    a, b = parse_f06_text(text), parse_f06_text(text.replace("\n", "\r\n"))
    np.testing.assert_array_equal(a.vectors().values, b.vectors().values)
    np.testing.assert_array_equal(a.meff().effective_mass_matrix, b.meff().effective_mass_matrix)


def test_vectors_split_over_pages_and_round_trip():
    m = chain_model(30)
    buf = io.StringIO()
    w = F06Writer(buf, lines_per_page=30)
    w.banner()
    w.eigenvalues(m.omega2, m.generalized_mass)
    for i in range(3):
        w.eigenvector(i + 1, m.omega2[i], m.grid_ids, m.phi[i], rows_per_page=7)  # each vector over 5 pages
    w.end()
    v = parse_f06_text(buf.getvalue()).vectors()
    assert v.values.shape == (3, 30, 6)
    _printed(v.values[:, 1:], m.phi[:3, 1:])
    np.testing.assert_array_equal(v.values[:, 0], 0.0)   # clamped grid 1 prints 0.0


def test_fast_kernel_and_per_token_path_agree(monkeypatch, msc12):
    """The fixed-column kernel and the per-token conversion give identical arrays (real runs with
    24 grids or more, and a synthetic one)."""
    from pathlib import Path
    data = Path(__file__).resolve().parents[1] / "data" / "nastran"
    texts = [(data / "pynastran_ha145e/ha145e.f06").read_text("latin-1"),
             (data / "pynastran_mode_solid_shell_bar/mode_solid_shell_bar.f06").read_text("latin-1"),
             run_text(chain_model(30), vectors=4)]
    fast = [parse_f06_text(t).vectors().values for t in texts]
    monkeypatch.setattr(f06_vectors, "_grid_rows_fast", lambda rows: None)
    for t, a in zip(texts, fast):
        np.testing.assert_array_equal(parse_f06_text(t).vectors().values, a)


def test_fast_kernel_exact_for_every_exponent():
    """Against float(token): mantissas 1.000000 .. 9.999999, exponents -99 .. 99, signs, zeros."""
    rng = np.random.default_rng(11)
    mant = rng.integers(1_000_000, 10_000_000, size=(3000, 6)) / 1e6
    vals = mant * 10.0 ** rng.integers(-99, 100, size=(3000, 6)) * rng.choice([-1.0, 1.0], size=(3000, 6))
    vals[::7, 3] = 0.0
    rows = [(f"{i + 1:14d}      G     " + "  ".join(" 0.0         " if x == 0 else f"{x:13.6E}" for x in v))
            .rstrip().encode() + b"\n" for i, v in enumerate(vals)]
    ids, got = f06_kernel._grid_rows_fast(rows)
    np.testing.assert_array_equal(ids, np.arange(1, 3001))
    np.testing.assert_array_equal(got, np.array([[float(t) for t in r.split()[2:]] for r in rows]))
    # rows the kernel must not vouch for: a letter in a value, a missing value, a shifted value
    for bad in (rows[5].replace(b"E", b"X", 1), rows[5].rsplit(b" ", 1)[0] + b"\n",
                rows[5][:40] + b" " + rows[5][40:]):
        assert f06_kernel._grid_rows_fast(rows[:5] + [bad] + rows[6:30]) is None


def test_scalar_points_in_real_eigenvectors():
    # layout of a real eigenvector with scalar points: "id  S  v1 v2 ..." (up to 6 a line)
    buf = io.StringIO()
    w = F06Writer(buf)
    w.eigenvalues([4.0], [1.0])
    w.eigenvector(1, 4.0, [1, 2], np.ones((2, 6)))
    buf.write("          1001      S      1.000000E+00   2.000000E+00   0.0\n")
    w.end()
    v = parse_f06_text(buf.getvalue()).vectors()
    np.testing.assert_array_equal(v.scalar_ids, [1001, 1002, 1003])
    np.testing.assert_allclose(v.scalar_values, [[1.0, 2.0, 0.0]], rtol=0, atol=0)
    assert v.values.shape == (1, 2, 6)


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 30), st.integers(1, 40), st.integers(0, 10_000))
def test_round_trip_shapes_invariant(n_modes, n_grids, seed):
    # invariant: whatever the sizes, every mode and grid printed is read back
    rng = np.random.default_rng(seed)
    omega2 = np.sort(rng.uniform(1e2, 1e6, n_modes))
    gm = rng.uniform(0.1, 3.0, n_modes)
    vecs = rng.normal(size=(n_modes, n_grids, 6))
    buf = io.StringIO()
    write_modes_f06(buf, omega2, gm, np.arange(101, 101 + n_grids), vecs)
    r = parse_f06_text(buf.getvalue())
    assert r.modes().n_modes == n_modes
    assert r.vectors().values.shape == (n_modes, n_grids, 6)
    _printed(r.vectors().values, vecs)
    _printed(r.modes().generalized_mass, gm)


def test_cut_row_inside_eigenvalue_table_is_an_error(msc12):
    _m, text = msc12
    lines = _lines(text)
    k = _index(lines, "        3         3")
    lines[k] = lines[k][:40]
    with pytest.raises(NastranParseError) as info:
        parse_f06_text("\n".join(lines), "cut.f06")
    assert (info.value.line, info.value.block) == (k + 1, "REAL EIGENVALUES")
    part = parse_f06_text("\n".join(lines), "cut.f06", partial=True)
    assert not part.complete and part.eigenvalues == ()


@pytest.mark.parametrize("chunk", [1, 7, 100, 4096])
def test_buffer_boundaries_anywhere(monkeypatch, chunk):
    """The reader's buffer may end anywhere in a line (here every 1 to 4096 bytes): same result,
    same line count, LF or CR LF, with or without the last line ending."""
    text = run_text(chain_model(30), vectors=3)
    ref = parse_f06_text(text)
    monkeypatch.setattr(f06_source, "_CHUNK", chunk)
    for t in (text, text.replace("\n", "\r\n"), text.rstrip("\n")):
        r = parse_f06_text(t)
        np.testing.assert_array_equal(r.vectors().values, ref.vectors().values)
        np.testing.assert_array_equal(r.meff().participation_factors.values, ref.meff().participation_factors.values)
        assert r.n_lines == ref.n_lines and r.end_of_job
