"""f06 reader on text written in the real layout by nastran_io.synthetic: MEFFMASS
tables, page breaks inside tables, CRLF endings, normalisations, round trips."""

import io

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nastran_io import NastranParseError, parse_f06_text
from nastran_io.synthetic import F06Writer, write_modes_f06


def _model(n_modes=5, n_grids=7, seed=0):
    rng = np.random.default_rng(seed)
    omega2 = np.sort(rng.uniform(1e2, 1e6, n_modes))
    gm = rng.uniform(0.1, 3.0, n_modes)
    vecs = rng.normal(size=(n_modes, n_grids, 6))
    vecs[:, 0, :] = 0.0  # a clamped grid prints 0.0
    return omega2, gm, np.arange(101, 101 + n_grids), vecs


def _text(**kw) -> str:
    buf = io.StringIO()
    write_modes_f06(buf, **kw)
    return buf.getvalue()


def test_round_trip_values_as_printed():
    omega2, gm, ids, vecs = _model()
    r = parse_f06_text(_text(omega2=omega2, generalized_mass=gm, grid_ids=ids, vectors=vecs))
    t = r.modes()
    # the f06 prints 7 significant digits (%13.6E): relative 5e-7
    np.testing.assert_allclose(t.eigenvalue, omega2, rtol=5e-7, atol=0)
    np.testing.assert_allclose(t.generalized_mass, gm, rtol=5e-7, atol=0)
    np.testing.assert_allclose(t.cycles, np.sqrt(omega2) / (2 * np.pi), rtol=5e-7, atol=0)
    v = r.vectors()
    np.testing.assert_array_equal(v.grid_ids, ids)
    np.testing.assert_allclose(v.values, vecs, rtol=5e-7, atol=1e-300)
    np.testing.assert_allclose(v.values[:, 0, :], 0.0, rtol=0, atol=0)
    assert (r.flavour, r.version) == ("MSC", "2013.0.0")


def test_tables_across_page_breaks_and_crlf():
    omega2, gm, ids, vecs = _model(n_modes=120, n_grids=23, seed=1)
    buf = io.StringIO()
    w = F06Writer(buf, lines_per_page=30)
    w.eigenvalues(omega2, gm)  # 120 rows on 22-row pages
    for i in range(3):
        w.eigenvector(i + 1, omega2[i], ids, vecs[i], rows_per_page=5)  # each vector over 5 pages
    text = buf.getvalue().replace("\n", "\r\n")
    r = parse_f06_text(text)
    (t,) = r.eigenvalues
    np.testing.assert_array_equal(t.mode, np.arange(1, 121))
    v = r.vectors()
    assert v.values.shape == (3, 23, 6)
    np.testing.assert_allclose(v.values, vecs[:3], rtol=5e-7, atol=1e-300)


def test_meffmass_tables_read():
    omega2, gm, ids, vecs = _model(n_modes=4)
    rng = np.random.default_rng(3)
    gamma = rng.normal(size=(4, 6))
    eff = gamma ** 2 * gm[:, None]
    r = parse_f06_text(_text(omega2=omega2, generalized_mass=gm, grid_ids=ids, vectors=vecs,
                             participation=gamma, effective_mass=eff))
    m = r.meff()
    assert m is not None and m.effective_mass_fraction is None
    np.testing.assert_array_equal(m.participation_factors.mode, [1, 2, 3, 4])
    np.testing.assert_allclose(m.participation_factors.values, gamma, rtol=5e-7, atol=0)
    np.testing.assert_allclose(m.effective_mass.values, eff, rtol=5e-7, atol=0)
    assert "MODAL EFFECTIVE MASS SUMMARY" in r.blocks_seen
    assert r.summary()["meffmass"] is True


def test_gpwg_written_and_read_back():
    rng = np.random.default_rng(5)
    m, c = 12.5, np.array([0.3, -1.2, 2.0])
    A = rng.normal(size=(3, 3))
    J = A @ A.T + np.eye(3)
    S = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    M0 = np.block([[m * np.eye(3), -m * S], [m * S, J - m * S @ S]])  # rigid mass about the origin
    buf = io.StringIO()
    F06Writer(buf).gpwg(M0, reference_point=0)
    w = parse_f06_text(buf.getvalue()).weight()
    np.testing.assert_allclose(w.M0, M0, rtol=5e-7, atol=1e-12)
    np.testing.assert_allclose(w.cg_from_reference, c, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(w.I_S, J, rtol=5e-6, atol=1e-9)


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 30), st.integers(1, 12), st.integers(0, 10_000))
def test_round_trip_shapes_invariant(n_modes, n_grids, seed):
    # invariant: whatever the sizes, every mode and grid printed is read back
    omega2, gm, ids, vecs = _model(n_modes, n_grids, seed)
    r = parse_f06_text(_text(omega2=omega2, generalized_mass=gm, grid_ids=ids, vectors=vecs))
    assert r.modes().n_modes == n_modes
    assert r.vectors().values.shape == (n_modes, n_grids, 6)
    np.testing.assert_allclose(r.vectors().values, vecs, rtol=5e-7, atol=1e-300)


def test_scalar_points_in_real_eigenvectors():
    # layout of a real eigenvector with scalar points: "id  S  v1 v2 ..." (up to 6 a line)
    buf = io.StringIO()
    w = F06Writer(buf)
    w.eigenvector(1, 4.0, [1, 2], np.ones((2, 6)))
    text = buf.getvalue() + "          1001      S      1.000000E+00   2.000000E+00   0.0\n"
    v = parse_f06_text(text).vectors()
    np.testing.assert_array_equal(v.scalar_ids, [1001, 1002, 1003])
    np.testing.assert_allclose(v.scalar_values, [[1.0, 2.0, 0.0]], rtol=0, atol=0)
    assert v.values.shape == (1, 2, 6)


def test_cut_row_inside_eigenvalue_table_is_an_error():
    omega2, gm, ids, vecs = _model()
    lines = _text(omega2=omega2, generalized_mass=gm, grid_ids=ids, vectors=vecs).split("\n")
    k = next(i for i, line in enumerate(lines) if line.startswith("        3 "))
    lines[k] = lines[k][:40]
    with pytest.raises(NastranParseError) as info:
        parse_f06_text("\n".join(lines), "cut.f06")
    assert (info.value.line, info.value.block) == (k + 1, "REAL EIGENVALUES")
    part = parse_f06_text("\n".join(lines), "cut.f06", partial=True)
    assert not part.complete and part.eigenvalues == ()
