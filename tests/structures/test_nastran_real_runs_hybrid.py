"""The cantilever hybrid model of the real runs that are clamped, checked against what the runs
print and against computations that do not go through ``structures.nastran``.

Which of the thirteen runs of ``../shared/data/nastran/real_runs`` (README there) are clamped, from
their constraints and eigenvalues:

* ``cofe__svanberg_beam_modes``: SPC1 1 123456 1 (svanberg.bdf; f06 sorted echo card 35), SPC = 1:
  clamped at grid 1, ten bending, torsion and axial modes from 46.46 Hz. Built and checked here.
* ``pynastran__fict_mass``: SPC1 3 123456 4444 (f06 echo card 2411; grid 5001 is tied to it by
  RBAR 5001): clamped at grid 4444, first mode 0.913 Hz. No MEFFMASS and no mass matrix: L_P needs
  the deck's lumped mass, which does not reproduce the printed generalised masses (CSHEAR mass,
  CBAR offsets, 362 MPC): refused, saying so (test below, once the f06 reader reads the run).
* ``misams__SOL103_multiple_of_50`` and ``misams__SOL103_response`` (NX, SPC = 100, ECHO = NONE):
  constrained (first modes 1.775 Hz and 91.29 Hz, no rigid-body mode) but the constraint cards are
  not printed; MEFFMASS about the basic origin. Built at the basic origin (interface grid 0), checked
  against the printed MEFFMASS summary (GPL-3.0 files: read from ../shared, skipped without it).
* ``misams__SOL111_MSC`` and ``misams__SOL111_SE`` (SPC = 1, no echo): constrained, but MEFFMASS
  prints SUMMARY and FRACSUM only, no participation factor and no eigenvector: no L_P can be formed.
* Not clamped (rigid-body modes): misams SOL103_SE (``$SPC = 1`` commented out, negative
  eigenvalues), misams SOL103_free_MSC (four modes below 1.4e-3 Hz), pynastran BAH_Plane and
  bah_plane_qhh (SPC1 101 1246 1: a symmetric half aircraft, two modes below 3e-7 Hz), gloads_bah
  (GRID PS 12456 and SPC 14 11 4: plunge and pitch free), fmondsp (SUPORT 1 123456, zero
  eigenvalues), pyyeti cla2020_residual (modes from 2.3e-5 Hz).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla
from typer.testing import CliRunner

from mbs_jitter.cli import app
from nastran_io import NastranDataError, NastranParseError, read_bdf, read_f06
from structures.nastran import frame_from_deck, hybrid_from_nastran

REPO = Path(__file__).resolve().parents[2]
REAL = REPO / "tests" / "data" / "nastran" / "real_runs"          # BSD-3-Clause / MIT copies
SHARED = REPO.parent / "shared" / "data" / "nastran" / "real_runs"  # the GPL-3.0 misams runs stay there
COFE_F06 = REAL / "cofe__svanberg_beam_modes.f06"
COFE_DAT = REAL / "cofe__svanberg_beam_modes.dat"   # INCLUDE 'svanberg.bdf'
SVANBERG = REAL / "svanberg.bdf"

# svanberg.bdf: MAT1 501 rho = 5.37078819; PBEAM A = 15000, I1 = 2500, I2 = 250; five CBEAM of length 1
RHO, AREA, I1, I2, LE, N_EL = 5.37078819, 15000.0, 2500.0, 250.0, 1.0, 5


def _shared(name: str) -> Path:
    p = SHARED / name
    if not p.is_file():
        pytest.skip(f"{name} is GPL-3.0 and stays in ../shared/data/nastran/real_runs, absent here ({p})")
    return p


# ---- what the f06 prints, read by the test itself (not by nastran_io) -----------------------

_NUM = r"[-+]?\d\.\d+E[-+]\d+|0\.0"


def printed_eigenvalues(path: Path) -> np.ndarray:
    """(N, 5) EIGENVALUE, RADIANS, CYCLES, GENERALIZED MASS, GENERALIZED STIFFNESS of the first
    R E A L   E I G E N V A L U E S table (its pages joined: rows numbered 1, 2, ... N)."""
    lines = path.read_text(encoding="latin-1").splitlines()
    start = next(i for i, t in enumerate(lines) if "R E A L   E I G E N V A L U E S" in t)
    rows = []
    for t in lines[start + 1:]:
        m = re.match(rf"^\s+(\d+)\s+(\d+)\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s*$", t)
        if m:
            if int(m.group(1)) != len(rows) + 1:
                break  # the next table starts again at mode 1
            rows.append([float(m.group(k)) for k in range(3, 8)])
    return np.array(rows)


def printed_grid_blocks(path: Path, title: str) -> list[dict[int, np.ndarray]]:
    """The grid rows (T1..R3) of every block whose title line contains ``title``, in order."""
    out: list[dict[int, np.ndarray]] = []
    cur = None
    for t in path.read_text(encoding="latin-1").splitlines():
        if title in t:
            cur = {}
            out.append(cur)
            continue
        if cur is None:
            continue
        m = re.match(rf"^\s+(\d+)\s+G\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s*$", t)
        if m:
            cur[int(m.group(1))] = np.array([float(m.group(k)) for k in range(2, 8)])
        elif t.startswith("1") or "EIGENVALUE =" in t:
            cur = None
    return out


def skew(v) -> np.ndarray:
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rigid_modes(xyz: np.ndarray) -> np.ndarray:
    """(6n, 6) rigid-body motions about the origin (grid 1) of points xyz (n, 3)."""
    R = np.zeros((6 * len(xyz), 6))
    for i, p in enumerate(xyz):
        R[6 * i:6 * i + 6] = np.eye(6)
        R[6 * i:6 * i + 3, 3:] = -skew(p)
    return R


def svanberg_lumped_mass() -> np.ndarray:
    """Nastran's lumped mass of the svanberg beam, by hand: each CBEAM puts half of rho A L on the
    translations and half of rho (I1 + I2) L on the rotation about its axis (x) of each end."""
    M = np.zeros((36, 36))
    for e in range(N_EL):
        for g in (e, e + 1):
            M[6 * g:6 * g + 3, 6 * g:6 * g + 3] += 0.5 * RHO * AREA * LE * np.eye(3)
            M[6 * g + 3, 6 * g + 3] += 0.5 * RHO * (I1 + I2) * LE
    return M


XYZ = np.column_stack([np.arange(6.0), np.zeros(6), np.zeros(6)])  # GRID 1..6 at x = 0..5 (svanberg.bdf)


@pytest.fixture(scope="module")
def cofe():
    return hybrid_from_nastran(COFE_F06, bdf=COFE_DAT, interface_grid=1, units="SI", zeta=0.0)


def test_cofe_frequencies_are_the_printed_cycles(cofe):
    table = printed_eigenvalues(COFE_F06)
    assert table.shape == (10, 5) and cofe.n_modes == 10
    # cofe f06 REAL EIGENVALUES: CYCLES 4.646440E+01, 1.469333E+02, ..., 2.366242E+03 (7 digits)
    np.testing.assert_allclose(table[[0, 1, 9], 2], [46.46440, 146.9333, 2366.242], rtol=0, atol=0)
    np.testing.assert_allclose(cofe.omega_rad_s / (2 * np.pi), table[:, 2], rtol=1e-6, atol=0)
    np.testing.assert_allclose(cofe.omega_rad_s, table[:, 1], rtol=1e-12, atol=0)


def test_cofe_rigid_mass_is_the_printed_gpwg_and_the_deck(cofe):
    D = cofe.D_P
    # cofe f06, OUTPUT FROM GRID POINT WEIGHT GENERATOR, REFERENCE POINT = 0 (= grid 1, at the origin):
    # M0 diagonal 4.028091E+05 (x3), 7.384834E+04, 3.423877E+06 (x2), M0[1,5] = -M0[2,4] = 1.007023E+06
    np.testing.assert_allclose(np.diag(D), [4.028091e5] * 3 + [7.384834e4, 3.423877e6, 3.423877e6], rtol=1e-12)
    np.testing.assert_allclose([D[1, 5], -D[2, 4], D[5, 1], -D[4, 2]], 1.007023e6, rtol=1e-12)
    off = D.copy()
    for i, j in ((1, 5), (5, 1), (2, 4), (4, 2)):
        off[i, j] = 0.0
    np.testing.assert_array_equal(off - np.diag(np.diag(D)), 0.0)
    # the same from the deck by hand: mass rho A L = 5.37078819 x 15000 x 5 = 402809.1; first moment
    # about grid 1 at the mid-span x = 2.5; the lumped beam: half-element masses m_e / 2 at both ends,
    # I_yy = sum m x^2, I_xx = rho (I1 + I2) x 5 (CBEAM torsional lumped mass)
    m = RHO * AREA * LE * N_EL
    lumped = np.array([0.5, 1, 1, 1, 1, 0.5]) * RHO * AREA * LE
    assert np.isclose(lumped.sum(), m, rtol=1e-15)
    ref = np.zeros((6, 6))
    ref[:3, :3] = m * np.eye(3)
    ref[1, 5] = ref[5, 1] = m * 2.5
    ref[2, 4] = ref[4, 2] = -m * 2.5
    ref[3, 3] = RHO * (I1 + I2) * LE * N_EL
    ref[4, 4] = ref[5, 5] = float(lumped @ XYZ[:, 0] ** 2)
    np.testing.assert_allclose(D, ref, rtol=1e-6, atol=1e-6 * m)  # the GPWG prints 7 digits
    assert any("clamped at the interface grid 1 (SPC 123456" in a for a in cofe.assumptions)


def test_cofe_participation_factors_from_the_printed_vectors_and_lumped_mass(cofe):
    vectors = printed_grid_blocks(COFE_F06, "R E A L   E I G E N V E C T O R   N O .")
    assert len(vectors) == 10 and all(sorted(v) == [1, 2, 3, 4, 5, 6] for v in vectors)
    phi = np.array([np.concatenate([v[g] for g in range(1, 7)]) for v in vectors])  # (10, 36), m_gen 1.0
    M = svanberg_lumped_mass()
    # the hand-built mass is the run's: phi^T M phi = the printed GENERALIZED MASS 1.000000E+00
    np.testing.assert_allclose(np.einsum("ij,jk,ik->i", phi, M, phi), 1.0, rtol=2e-6)
    L = (phi @ M @ rigid_modes(XYZ)).T
    np.testing.assert_allclose(cofe.L_P, L, rtol=0, atol=1e-12 * np.abs(L).max())
    # mode 1 (46.46 Hz) bends in x-z: L_P T3 = 493.195 kg^1/2, R2 = -1821.73 kg^1/2 m
    np.testing.assert_allclose(cofe.L_P[[2, 4], 0], [493.195, -1821.73], rtol=1e-5)


def test_cofe_participation_factors_are_the_printed_spc_forces(cofe):
    """An independent route that needs no mass matrix: for a cantilever mode, the reaction at the
    clamp is K_bi phi = -omega^2 (Phi^T M R)^T, so L = -F_SPC / eigenvalue (F O R C E S   O F
    S I N G L E - P O I N T   C O N S T R A I N T of each mode, grid 1 at the origin)."""
    forces = printed_grid_blocks(COFE_F06, "F O R C E S   O F   S I N G L E - P O I N T   C O N S T R A I N T")
    assert len(forces) == 10 and all(list(f) == [1] for f in forces)
    lam = printed_eigenvalues(COFE_F06)[:, 0]
    L_spc = -np.array([f[1] for f in forces]).T / lam[None, :]
    # mode 1: F_SPC T3 -4.203578E+07, R2 1.552686E+08 at EIGENVALUE 8.523157E+04
    np.testing.assert_allclose(L_spc[[2, 4], 0], [4.203578e7 / 8.523157e4, -1.552686e8 / 8.523157e4], rtol=1e-12)
    big = np.abs(L_spc) > 1e-3 * np.abs(L_spc).max()
    np.testing.assert_allclose(cofe.L_P[big], L_spc[big], rtol=2e-6)
    np.testing.assert_allclose(cofe.L_P[~big], 0.0, atol=1e-9 * np.abs(L_spc).max())


def test_cofe_effective_masses_add_up_to_the_rigid_mass_with_all_modes(cofe):
    """The run prints 10 of the 20 modes the lumped beam has (30 free DOFs, 10 massless bending
    rotations). The deck rebuilt with the structures beam element gives all 20: their effective
    masses sum to D_P less the mass on the clamped grid 1, and its first 10 are the run's."""
    rb = frame_from_deck(read_bdf(COFE_DAT), "SI")
    K, M = rb.K.toarray(), rb.M.toarray()
    mu, X = sla.eigh(M, K)                      # M x = (1 / omega^2) K x, massless DOFs at mu = 0
    keep = mu > 1e-12 * mu.max()
    X, w2 = X[:, keep][:, ::-1], 1.0 / mu[keep][::-1]
    assert X.shape[1] == 20
    X = X / np.sqrt(np.einsum("ji,jk,ki->i", X, M, X))
    # the rebuild reproduces the run's CYCLES (4.4e-7 for beam_modes; here):
    np.testing.assert_allclose(np.sqrt(w2[:10]) / (2 * np.pi), printed_eigenvalues(COFE_F06)[:, 2], rtol=1e-6)
    grid = rb.dofs[:, 0]
    R = rigid_modes(XYZ)[[6 * (g - 1) + c - 1 for g, c in rb.dofs]]
    L_all = (X.T @ M @ R).T                   # (6, 20)
    grid1 = np.zeros((6, 6))
    grid1[:3, :3] = 0.5 * RHO * AREA * LE * np.eye(3)
    grid1[3, 3] = 0.5 * RHO * (I1 + I2) * LE
    assert np.all(grid > 1)
    np.testing.assert_allclose(L_all @ L_all.T, cofe.D_P - grid1, rtol=0, atol=2e-6 * cofe.D_P.max())
    # the first ten, up to each mode's sign (pairs of equal frequency: compare the captured mass)
    np.testing.assert_allclose(L_all[:, :10] @ L_all[:, :10].T, cofe.L_P @ cofe.L_P.T, rtol=0,
                               atol=2e-6 * cofe.D_P.max())
    frac = cofe.effective_mass_fraction()
    # the ten printed modes hold 87 % / 79 % / 90 % of the translational and 80 % / 100 % / 99.5 %
    # of the rotational rigid mass at grid 1 (the rest: modes 11-20 and grid 1's own mass)
    np.testing.assert_allclose(frac, [0.87431, 0.79305, 0.9, 0.79727, 1.0, 0.9952], atol=5e-5)


def test_cofe_with_svanberg_bdf_alone_is_the_same_model(cofe):
    # svanberg.bdf has no case control: its only SPC set (SPC1 1) is taken
    h = hybrid_from_nastran(COFE_F06, bdf=SVANBERG, interface_grid=1, units="SI", zeta=0.0)
    np.testing.assert_array_equal(h.D_P, cofe.D_P)
    np.testing.assert_array_equal(h.L_P, cofe.L_P)


def test_cofe_interface_at_an_unclamped_grid_is_refused():
    with pytest.raises(NastranDataError, match=r"interface grid 6 is not constrained.*clamped grid 1"):
        hybrid_from_nastran(COFE_F06, bdf=COFE_DAT, interface_grid=6, units="SI", zeta=0.0)


def test_vectors_printed_under_another_subcase_are_those_of_the_table(cofe, tmp_path):
    """Construct 9 of the real-runs README (fmondsp, SOL 146: the eigenvalue table without SUBCASE,
    the vectors under SUBCASE 10): the cofe run's own values printed that way give the same model."""
    import io

    from nastran_io.synthetic import F06Writer

    r = read_f06(COFE_F06)
    t, v, w = r.modes(), r.vectors(), r.weight()
    buf = io.StringIO()
    wr = F06Writer(buf, subcase=None)
    wr.banner()
    wr.gpwg(w.M0, 0)
    wr.eigenvalues(t.eigenvalue, t.generalized_mass)
    wr.subcase = 10
    for i in range(v.n_modes):
        wr.eigenvector(i + 1, float(t.eigenvalue[i]), v.grid_ids, v.values[i])
    wr.end()
    p = tmp_path / "cofe_vectors_under_subcase_10.f06"
    p.write_text(buf.getvalue())
    h = hybrid_from_nastran(p, bdf=COFE_DAT, interface_grid=1, units="SI", zeta=0.0)
    assert any("eigenvectors printed under subcase 10" in a for a in h.assumptions)
    np.testing.assert_allclose(h.L_P, cofe.L_P, rtol=0, atol=1e-6 * np.abs(cofe.L_P).max())
    np.testing.assert_allclose(h.D_P, cofe.D_P, rtol=1e-12)


def test_cofe_command_line_json():
    r = CliRunner().invoke(app, ["nastran", str(COFE_F06), "--deck", str(COFE_DAT), "--interface-grid", "1",
                                 "--units", "SI", "--json"])
    assert r.exit_code == 0, r.output
    h = json.loads(r.stdout)["hybrid"]
    ref = hybrid_from_nastran(COFE_F06, bdf=COFE_DAT, interface_grid=1, units="SI", zeta=0.0)
    np.testing.assert_allclose(h["D_P"], ref.D_P, rtol=1e-15, atol=0)
    np.testing.assert_allclose(h["L_P"], ref.L_P, rtol=1e-15, atol=0)
    np.testing.assert_allclose(np.array(h["omega_rad_s"]) / (2 * np.pi), printed_eigenvalues(COFE_F06)[:, 2],
                               rtol=1e-6)
    assert h["interface_grid"] == 1 and h["n_modes"] == 10


def test_fict_mass_is_clamped_at_4444_and_its_lumped_mass_is_refused():
    path = REAL / "pynastran__fict_mass.f06"
    try:
        r = read_f06(path)
    except NastranParseError as exc:
        pytest.skip(f"the f06 reader does not read {path.name} yet: {exc}")
    # the run's constraints, from its case-control and sorted bulk echoes (f06 lines 109, 2821)
    assert any(re.sub(r"\s+", "", t) == "SPC=3" for t in r.case_control)
    assert "SPC1    3       123456  4444" in r.bulk_echo
    # no MEFFMASS, no mass matrix printed: L_P would need the deck's lumped mass, and the echo's deck
    # is not one this project reproduces (PBARL T sections; with their PBAR equivalents of USER
    # INFORMATION MESSAGE 4379 the lumped mass gives 0.71 to 2.13 times the printed generalised
    # masses: no CSHEAR mass, CBAR offsets, 362 MPC): refused, naming why
    assert r.meff() is None
    with pytest.raises((NastranDataError, NastranParseError)) as info:
        hybrid_from_nastran(path, interface_grid=4444, units="SI", zeta=0.0)
    text = str(info.value)
    assert ("PBARL" in text and "'T'" in text) or "generalized mass" in text, text


# ---- misams runs (GPL-3.0, read from ../shared): constrained, MEFFMASS about the basic origin ----

def mm_t_s_to_si(D) -> np.ndarray:
    """A 6x6 rigid mass of a mm-t-s run (t, t mm, t mm^2) in SI (kg, kg m, kg m^2)."""
    s = np.sqrt(1e3) * np.array([1.0, 1.0, 1.0, 1e-3, 1e-3, 1e-3])
    return s[:, None] * np.asarray(D, float) * s[None, :]


def test_misams_multiple_of_50_at_the_meffmass_reference_point():
    path = _shared("misams__SOL103_multiple_of_50.f06")
    h = hybrid_from_nastran(path, interface_grid=0, units="mm-t-s", zeta=0.0)
    assert h.n_modes == 250
    # f06 line 1043 on, WEIGHT CHECK, DEGREES OF FREEDOM SET = G, REFERENCE POINT = 0, M O (WTMASS 1):
    g_set = np.array([
        [7.181204E+03, 2.775558E-17, 1.624941E-17, 4.476938E-15, 1.628356E+07, -2.614887E+06],
        [2.775558E-17, 7.181204E+03, -2.031197E-14, -1.628356E+07, -1.685439E-12, 2.294775E+05],
        [1.624941E-17, -2.031197E-14, 7.181204E+03, 2.614887E+06, -2.294775E+05, 1.680962E-12],
        [4.476938E-15, -1.628356E+07, 2.614887E+06, 6.411031E+10, -3.117642E+08, -8.042679E+08],
        [1.628356E+07, -1.685439E-12, -2.294775E+05, -3.117642E+08, 6.161225E+10, -7.747655E+09],
        [-2.614887E+06, 2.294775E+05, 1.680962E-12, -8.042679E+08, -7.747655E+09, 1.019988E+10]])
    ref = mm_t_s_to_si(g_set)
    np.testing.assert_allclose(h.D_P, ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    # TOTAL EFFECTIVE MASS FRACTION 1.000000E+00 in T1..R3 (line 1491): the 250 modes hold it all, and
    # the EFFECTIVE MASS MATRIX (line 1501) is sum L L^T: [0,0] 7.181204E+03, [0,4] 1.628356E+07,
    # [3,4] -3.117642E+08, [5,5] 1.019988E+10
    np.testing.assert_allclose(h.effective_mass_fraction(), 1.0, atol=2e-6)
    LL = h.L_P @ h.L_P.T
    emm = np.zeros((6, 6))
    emm[0, 0], emm[0, 4], emm[3, 4], emm[5, 5] = 7.181204e3, 1.628356e7, -3.117642e8, 1.019988e10
    emm = mm_t_s_to_si(emm)
    for i, j in ((0, 0), (0, 4), (3, 4), (5, 5)):
        np.testing.assert_allclose(LL[i, j], emm[i, j], rtol=2e-6)
    np.testing.assert_allclose(h.omega_rad_s / (2 * np.pi), printed_eigenvalues(path)[:, 2], rtol=1e-6)
    assert any("basic origin (grid 0)" in a for a in h.assumptions)


def test_misams_command_line_interface_0_is_the_basic_origin():
    path = _shared("misams__SOL103_multiple_of_50.f06")
    r = CliRunner().invoke(app, ["nastran", str(path), "--interface", "0", "--units", "mm-t-s", "--json"])
    assert r.exit_code == 0, r.output
    h = json.loads(r.stdout)["hybrid"]
    assert h["interface_grid"] == 0 and h["n_modes"] == 250
    # WEIGHT CHECK G set mass 7.181204E+03 t (f06 line 1046)
    np.testing.assert_allclose(h["D_P"][0][0], 7.181204e6, rtol=1e-7)
    # an interface grid needs its position, which a run printed with ECHO = NONE does not give
    r = CliRunner().invoke(app, ["nastran", str(path), "--interface", "1", "--units", "mm-t-s"])
    assert r.exit_code == 2 and "position of interface grid 1 is needed" in r.output and "give the deck" in r.output


def test_misams_response_rigid_mass_is_the_a_set_matrix():
    path = _shared("misams__SOL103_response.f06")
    h = hybrid_from_nastran(path, interface_grid=0, units="mm-t-s", zeta=0.0)
    assert h.n_modes == 581
    # no weight check printed: D_P is the A-SET RIGID BODY MASS MATRIX (line 1366 on, t mm units)
    aset = np.array([
        [7.431059E+01, -1.109130E-16, 2.238444E-15, -1.403686E-13, 8.361877E+04, 2.137810E+04],
        [-1.109130E-16, 7.431059E+01, -5.696832E-15, -8.361877E+04, -9.265168E-12, -8.311718E+04],
        [2.274439E-15, -5.854692E-15, 7.431059E+01, -2.137810E+04, 8.311718E+04, 9.796779E-12],
        [-1.624066E-13, -8.361877E+04, -2.137810E+04, 1.042004E+08, -2.352614E+07, 9.321239E+07],
        [8.361877E+04, -9.645753E-12, 8.311718E+04, -2.352614E+07, 2.252562E+08, 2.406600E+07],
        [2.137810E+04, -8.311718E+04, 9.804773E-12, 9.321239E+07, 2.406600E+07, 1.395135E+08]])
    ref = mm_t_s_to_si(0.5 * (aset + aset.T))
    np.testing.assert_allclose(h.D_P, ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    # TOTAL EFFECTIVE MASS FRACTION (line 1346 on): the 581 modes (a THRESH-limited MEFFMASS) leave
    # 7 to 13 % of the rigid mass as residual mass
    np.testing.assert_allclose(h.effective_mass_fraction(),
                               [9.077187e-01, 9.081700e-01, 8.725769e-01, 9.307610e-01, 9.002152e-01, 8.719147e-01],
                               rtol=2e-6)
    assert any("excludes the mass on the constrained degrees of freedom" in a for a in h.assumptions)


# ---- the runs that are not clamped are refused, saying why ------------------------------------

@pytest.mark.parametrize("name, grid, units", [
    ("pynastran__gloads_bah.f06", 11, "in-lbf-s"),      # GRID PS 12456, SPC 14 11 4: plunge and pitch free
    ("pynastran__BAH_Plane.f06", 1, "in-lbf-s"),        # SPC1 101 1246 1: symmetric half aircraft, free
    ("pynastran__bah_plane_qhh.f06", 1, "in-lbf-s"),    # same model, SOL 145
    ("pyyeti__cla2020_residual.out", 1, "SI"),          # free-free superelement run
    ("misams__SOL103_SE.f06", 1, "mm-t-s"),             # $SPC = 1 commented out: negative eigenvalues
    ("misams__SOL103_free_MSC.f06", 1, "mm-t-s"),       # free-free with SUPORT1
])
def test_runs_with_rigid_body_modes_are_refused(name, grid, units):
    path = REAL / name if name.startswith(("pynastran", "pyyeti", "cofe")) else _shared(name)
    # each run's first eigenvalue, as printed (REAL EIGENVALUES): 5.329071E-14 (BAH_Plane), -1.939822E-14
    # (gloads_bah), -6.262424E-03 (SOL103_SE), -6.862267E-05 (SOL103_free_MSC), ...: not a cantilever
    lam1 = printed_eigenvalues(path)[0, 0]
    assert abs(lam1) < 1e-12 * np.median(np.abs(printed_eigenvalues(path)[:, 0])) or lam1 < 0
    with pytest.raises(NastranDataError, match=r"a rigid-body mode .* not a cantilever"):
        hybrid_from_nastran(path, interface_grid=grid, units=units, zeta=0.0)


def test_fmondsp_is_supported_not_clamped():
    path = REAL / "pynastran__fmondsp.f06"
    # SUPORT 1 123456 (f06 sorted echo card 409) and EIGENVALUE 0.0 for the first modes
    assert printed_eigenvalues(path)[0, 0] == 0.0
    with pytest.raises((NastranDataError, NastranParseError), match=r"zero frequency|rigid-body mode|PBEAML"):
        hybrid_from_nastran(path, interface_grid=1, units="in-lbf-s", zeta=0.0)
