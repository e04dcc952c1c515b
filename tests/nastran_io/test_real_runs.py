"""f06 reader against thirteen real runs, table by table, value by value.

The runs are those of ``shared/data/nastran/real_runs`` (its README gives their sources and
the constructs they print): the BSD-3-Clause and MIT ones are copied byte for byte into
``tests/data/nastran/real_runs`` (README there); the six GPL-3.0 misams runs are not copied and
are read from ``<repo>/../shared/data/nastran/real_runs`` when it is present (CI has it).

Every expected value is read from the same file, independently of the reader, by the
extractors of :mod:`mbs_jitter.validation.printed_f06` (the validation report's reference
side) and the eigenvalue one below: each finds a table's title line and takes the lines that
follow it, matched by a row regex, until a line that is neither a row, a blank line nor a page header
(``1 ... PAGE n`` and its two context lines, where ``SUPERELEMENT n`` and ``SUBCASE n`` are
read). A table continued on the next page (title repeated, or only the column header again
as MEFFMASS prints it) is joined. Every extractor checks what it found (row counts, mode
numbering, matrix shapes) and fails when a table it expects is absent, so that no
comparison passes on an empty set. Numbers compare at print precision (relative 1e-6).
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from mbs_jitter.validation import printed_f06 as pf
from nastran_io import NastranDataError, NastranParseError, read_f06

REPO = Path(__file__).resolve().parents[2]
LOCAL = REPO / "tests" / "data" / "nastran" / "real_runs"
SHARED = REPO.parent / "shared" / "data" / "nastran" / "real_runs"
RTOL = 1e-6  # seven significant digits printed: relative rounding 5e-7


@dataclass(frozen=True)
class Run:
    """What the data README says a run prints (the extractors check each claim)."""

    vectors: bool = False   # R E A L   E I G E N V E C T O R blocks
    weight: bool = False    # GPWG or WEIGHT CHECK output
    meff: bool = False      # MEFFMASS output
    modes: tuple = ()       # rows of each eigenvalue table, where the README gives them
    n_tables: int | None = None            # eigenvalue tables, where the README counts them
    vector_modes: int | None = None        # eigenvectors (modes), where given
    vector_grids: int | None = None        # grids of every eigenvector, where given
    vector_blocks: int | None = None       # eigenvector titles printed, where given


# shared/data/nastran/real_runs/README.md, "Files" table (one comment per run: its "what it is")
RUNS = {
    # MSC Nastran 2019.0, SOL 103, CBEAM cantilever, 10 modes + eigenvectors, GPWG, INPUT BULK DATA ECHO
    "cofe__svanberg_beam_modes.f06": Run(vectors=True, weight=True, modes=(10,), vector_modes=10),
    # Simcenter Nastran (3/22/19 build), SOL 103, superelement, MEFFMASS
    "misams__SOL103_SE.f06": Run(weight=True, meff=True),
    # MSC Nastran 2013.1.1, SOL 103 free-free, superelements, unsorted echo, MEFFMASS
    "misams__SOL103_free_MSC.f06": Run(vectors=True, weight=True, meff=True),
    # NX Nastran (5/5/15 build), SOL 103, 250 modes, MEFFMASS over continuation pages
    "misams__SOL103_multiple_of_50.f06": Run(weight=True, meff=True, modes=(250,)),
    # NX Nastran (5/5/15 build), SOL 103, 581 modes, MEFFMASS
    "misams__SOL103_response.f06": Run(meff=True, modes=(581,)),
    # MSC Nastran 2013.1.1, SOL 111, MEFFMASS, unsorted echo
    "misams__SOL111_MSC.f06": Run(weight=True, meff=True),
    # Simcenter Nastran (3/22/19 build), SOL 111, superelement, MEFFMASS
    "misams__SOL111_SE.f06": Run(weight=True, meff=True),
    # MSC Nastran 2012.2, SOL 145, 10 modes, 60 eigenvector blocks (structural + aero grids)
    "pynastran__BAH_Plane.f06": Run(vectors=True, modes=(10,), vector_modes=10, vector_blocks=60),
    # MSC Nastran 2008.0, SOL 145, 4 eigenvalue tables incl. (ACTUAL MODES USED IN THE DYNAMIC ANALYSIS)
    "pynastran__bah_plane_qhh.f06": Run(n_tables=4),
    # MSC Nastran 2005.1, SOL 146, residual vectors (18 before / 20 after), GPWG, 20 vectors under SUBCASE 10
    "pynastran__fmondsp.f06": Run(vectors=True, weight=True, modes=(18, 20), vector_modes=20),
    # NX Nastran 5.1, SOL 103 fictitious-mass modes, 35 modes, 35 eigenvectors x 413 grids, GPWG
    "pynastran__fict_mass.f06": Run(vectors=True, weight=True, modes=(35,), vector_modes=35,
                                     vector_grids=413),
    # MSC Nastran 2007.0, SOL 146 (modes step), 12 modes, 11 eigenvectors, GPWG with mass in Z only
    "pynastran__gloads_bah.f06": Run(vectors=True, weight=True, modes=(12,), vector_modes=11),
    # Simcenter Nastran 2020.2, SOL 111, superelements, 57/9/66 modes, WEIGHTCHECK with N/A rows
    "pyyeti__cla2020_residual.out": Run(weight=True, modes=(57, 9, 66)),
}
NAMES = sorted(RUNS)


def run_path(name: str) -> Path:
    """The run's file: tests/data for the copied runs, ../shared for the GPL-3.0 misams runs."""
    if name.startswith("misams__"):
        path = SHARED / name
        if not path.is_file():
            pytest.skip(f"{name} is GPL-3.0 (misams/f06ModalReader): not copied into the project, "
                        f"read only from {SHARED}, which is absent here")
        return path
    return LOCAL / name


# ---------------------------------------------------------------------------------------------
# The file as lines, and the page-header context of every line
# ---------------------------------------------------------------------------------------------
_NUM = pf._NUM
_f = pf._f
_floats = pf._floats


@functools.cache
def text_of(name: str) -> pf.F06Lines:
    """The run's lines with their page contexts (every byte a character: cp1252 bullets in MSC runs)."""
    return pf.read_lines(run_path(name))


@functools.cache
def _read(name: str):
    try:
        return read_f06(run_path(name)), None
    except (ValueError, OSError) as exc:  # NastranError is a ValueError; kept: every test of the run
        return None, exc                  # reports the same refusal


def result(name: str):
    """The reader's result; a refusal fails the calling test with the reader's message."""
    r, exc = _read(name)
    if exc is not None:
        pytest.fail(f"read_f06 refused {name}: {type(exc).__name__}: {exc}", pytrace=False)
    return r


def _se_or_0(se: int | None) -> int:
    return 0 if se is None else se  # results.py: superelement 0 when the page header prints none


# ---------------------------------------------------------------------------------------------
# R E A L   E I G E N V A L U E S
# ---------------------------------------------------------------------------------------------
_EIG_TITLE = re.compile(r"^\s*R E A L   E I G E N V A L U E S\s*$")
_EIG_SUB = re.compile(r"^\s*\((.+)\)\s*$")
_EIG_ROW = re.compile(rf"^\s+(\d+)\s+(\d+)\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s*$")


@dataclass
class EigTable:
    line: int                # 1-based line of the (first) title
    subtitle: str            # "BEFORE AUGMENTATION OF RESIDUAL VECTORS", ... or ""
    se: int | None
    subcase: int | None
    rows: list[tuple]        # (mode, order, eigenvalue, radians, cycles, gen. mass, gen. stiffness)
    end: int                 # 0-based line after the last row

    @property
    def augmentation(self) -> str | None:
        """"before"/"after" when the subtitle says so, else None."""
        for word in ("BEFORE", "AFTER"):
            if self.subtitle.startswith(f"{word} AUGMENTATION"):
                return word.lower()
        return None


@functools.cache
def eigenvalue_tables(name: str) -> tuple[EigTable, ...]:
    f = text_of(name)
    lines, n = f.lines, len(f.lines)
    segments: list[EigTable] = []
    k = 0
    while k < n:
        if not _EIG_TITLE.match(lines[k]):
            k += 1
            continue
        j = k + 1
        m = _EIG_SUB.match(lines[j])
        subtitle = m.group(1).strip() if m else ""
        j += bool(m)
        assert lines[j].split()[:2] == ["MODE", "EXTRACTION"], f"{name}:{j + 1}: column header {lines[j]!r}"
        assert lines[j + 1].split()[:2] == ["NO.", "ORDER"], f"{name}:{j + 2}: column header {lines[j + 1]!r}"
        j += 2
        rows = []
        while j < n:
            m = _EIG_ROW.match(lines[j])
            if m:
                g = m.groups()
                rows.append((int(g[0]), int(g[1]), *(_f(x) for x in g[2:])))
            elif lines[j].strip():
                break
            j += 1
        assert rows, f"{name}:{k + 1}: REAL EIGENVALUES title without rows"
        segments.append(EigTable(k + 1, subtitle, *f.ctx(k), rows, j))
        k = j
    # a page of a table continues the previous one: same subtitle and page context, nothing but
    # page headers between them, and its first mode the next number
    tables: list[EigTable] = []
    for s in segments:
        p = tables[-1] if tables else None
        if (p is not None and (p.subtitle, p.se, p.subcase) == (s.subtitle, s.se, s.subcase)
                and s.rows[0][0] == p.rows[-1][0] + 1 and f.only_headers(p.end, s.line - 1)):
            p.rows.extend(s.rows)
            p.end = s.end
        else:
            tables.append(s)
    for t in tables:
        assert [r[0] for r in t.rows] == list(range(1, len(t.rows) + 1)), f"{name}:{t.line}: modes not 1..N"
    # every line shaped like an eigenvalue row belongs to a table found (none orphaned on a page
    # whose title was not recognised)
    shaped = sum(1 for line in lines if _EIG_ROW.match(line))
    assert shaped == sum(len(t.rows) for t in tables), f"{name}: eigenvalue-shaped rows outside the tables found"
    assert tables, f"{name}: no R E A L   E I G E N V A L U E S table found"
    return tuple(tables)


# ---------------------------------------------------------------------------------------------
# R E A L   E I G E N V E C T O R   N O .  k
# ---------------------------------------------------------------------------------------------
@functools.cache
def eigenvector_sets(name: str) -> tuple[pf.VectorSet, ...]:
    return pf.eigenvector_sets(text_of(name))


@functools.cache
def weight_blocks(name: str) -> tuple[pf.WeightBlock, ...]:
    return pf.weight_blocks(text_of(name))


@functools.cache
def meff_blocks(name: str) -> tuple[pf.MeffBlock, ...]:
    return pf.meff_blocks(text_of(name))


# ---------------------------------------------------------------------------------------------
# Banner, page stamp, titled blocks
# ---------------------------------------------------------------------------------------------
_B_SIMCENTER = re.compile(r"^\s*\*\s\*\s+Simcenter Nastran\s+(\S+)\s+\*\s\*\s*$")
_B_MSC_VERSION = re.compile(r"^\s*\*\s\*\s+Version\s+(\S+)\s+\*\s\*\s*$")
_B_NX_VERSION = re.compile(r"^\s*\*\s\*\s+VERSION\s+-\s+(\S(?:.*\S)?)\s+\*\s\*\s*$")
_B_NX = re.compile(r"^\s*\*\s\*\s+N X   N a s t r a n\s+\*\s\*\s*$")
_B_MSC = re.compile(r"^\s*\*\s\*\s+M S C\s*[. ]\s*N a s t r a n\s+\*\s\*\s*$")
_STAMP = re.compile(r"(SIMCENTER NASTRAN|NX NASTRAN|MSC\.NASTRAN|MSC Nastran)\s+\d+/\s*\d+/\s*\d+\s+PAGE")


def banner(name: str) -> dict:
    """Product and version from the banner box of the first 120 lines, flavour from the page stamp."""
    head = text_of(name).lines[:120]
    out = {}
    for text in head:
        for key, rx in (("simcenter", _B_SIMCENTER), ("msc_version", _B_MSC_VERSION),
                        ("nx_version", _B_NX_VERSION)):
            m = rx.match(text)
            if m and key not in out:
                out[key] = m.group(1)
        if _B_NX.match(text):
            out["product"] = "NX"
        if _B_MSC.match(text):
            out["product"] = "MSC"
    if "simcenter" in out:
        out["product"] = "Simcenter"
    stamp = next(m.group(1) for t in text_of(name).lines if (m := _STAMP.search(t)))
    out["flavour"] = "MSC" if stamp.upper().startswith("MSC") else "NX"
    assert "product" in out, f"{name}: no banner product line"
    return out


_SPACED_TITLE = re.compile(r"^[01 ]?\s+((?:[A-Z0-9/().-] ){2,}[A-Z0-9/().-](?: {2,4}(?:[A-Z0-9/().-] )*[A-Z0-9/().-])*)"
                           r"(?:\s+(?:\(READ MODULE\)|NO\.\s+\d+|[A-Z]+\s*=\s*\S+))?\s*$")
_END_OF_JOB = re.compile(r"^1?\s*\* \* \* END OF JOB \* \* \*\s*$")
_PLAIN_TITLES = (re.compile(r"^0?\s+(OLOAD)\s+(RESULTANT)\s*$"),)
# blocks the reader reads (nastran_io/f06/__init__.py, BLOCKS_READ): squeezed titles
_READ_BLOCKS = {"REALEIGENVALUES", "OUTPUTFROMGRIDPOINTWEIGHTGENERATOR", "OUTPUTFROMWEIGHTCHECK",
                "MODALEFFECTIVEMASSSUMMARY", "COMPLEXEIGENVALUESUMMARY", "CASECONTROLECHO",
                "CASECONTROLDECKECHO", "SORTEDBULKDATAECHO"}


def _squeeze(title: str) -> str:
    """A title without its spaces and a trailing ``(...)`` group, for comparing names."""
    s = title.replace(" ", "").upper()
    return re.sub(r"\([^()]*\)$", "", s) or s


@functools.cache
def unread_blocks(name: str) -> dict[str, int]:
    """Letter-spaced block titles (and OLOAD RESULTANT) not among the blocks read: squeezed
    title -> first line."""
    out: dict[str, int] = {}
    for k, text in enumerate(text_of(name).lines):
        if _END_OF_JOB.match(text):  # what follows is the run's log, not printed output
            break
        m = _SPACED_TITLE.match(text)
        if m and text.lstrip()[:1] != "*":
            key = _squeeze(m.group(1))
        else:
            m = next((mp for rx in _PLAIN_TITLES if (mp := rx.match(text))), None)
            key = _squeeze("".join(m.groups())) if m else None
        if key and len(key) >= 6 and key not in _READ_BLOCKS:
            out.setdefault(key, k + 1)
    return out


# =============================================================================================
# The tests
# =============================================================================================
def _close(actual, desired, what: str) -> None:
    np.testing.assert_allclose(np.asarray(actual, dtype=float), np.asarray(desired, dtype=float),
                               rtol=RTOL, atol=0, err_msg=what)


@pytest.mark.parametrize("name", NAMES)
def test_extraction_against_the_data_readme(name):
    # the extraction alone (no reader): the counts the collection's README gives for each run
    # (RUNS above) and its MEFFMASS layout, "every one of these tables breaks every 50 modes"
    run, tables, sets = RUNS[name], eigenvalue_tables(name), eigenvector_sets(name)
    if run.modes:
        assert tuple(len(t.rows) for t in tables) == run.modes
    if run.n_tables is not None:
        assert len(tables) == run.n_tables
    if run.vector_modes is not None:
        assert sum(len(s.modes) for s in sets) == run.vector_modes
    if run.vector_grids is not None:
        assert {len(v["grids"]) for s in sets for v in s.modes.values()} == {run.vector_grids}
    if run.vector_blocks is not None:
        assert sum(s.n_blocks for s in sets) == run.vector_blocks
    assert bool(sets) == run.vectors and bool(weight_blocks(name)) == run.weight
    assert bool(meff_blocks(name)) == run.meff
    for b in meff_blocks(name):
        for t in b.tables.values():
            assert t.pages == -(-len(t.modes) // 50), f"{t.title} of line {t.line}: {t.pages} pages"


@pytest.mark.parametrize("name", NAMES)
def test_reads_without_error(name):
    # the run ends normally: it prints "* * * END OF JOB * * *" (grep of each file)
    assert any(_END_OF_JOB.match(line) for line in text_of(name).lines), "extraction: no END OF JOB"
    try:
        r = read_f06(run_path(name))
    except NastranParseError as exc:
        pytest.fail(f"read_f06 refused {name}: {exc}", pytrace=False)
    assert r.complete and r.error is None
    assert r.end_of_job


@pytest.mark.parametrize("name", NAMES)
def test_eigenvalue_tables(name):
    # every R E A L   E I G E N V A L U E S table of the file, pages joined, in print order
    tables = eigenvalue_tables(name)
    r = result(name)
    got = r.eigenvalues
    assert len(got) == len(tables), (f"{len(tables)} tables printed (lines {[t.line for t in tables]}), "
                                     f"reader: {[(t.superelement, t.subcase, t.augmentation, t.n_modes) for t in got]}")
    for t, g in zip(tables, got):
        where = f"table of line {t.line} ({t.subtitle or 'no subtitle'})"
        assert g.line == t.line, where
        assert g.subtitle == t.subtitle, where
        assert g.superelement == _se_or_0(t.se), where
        if t.subcase is not None:
            assert g.subcase == t.subcase, where
        if t.augmentation is not None:
            assert g.augmentation == t.augmentation, where
        else:  # no subtitle, or (ACTUAL MODES USED IN THE DYNAMIC ANALYSIS)
            assert g.augmentation not in ("before", "after"), where
        rows = np.array(t.rows)
        assert g.n_modes == len(rows), where
        np.testing.assert_array_equal(g.mode, rows[:, 0].astype(int), err_msg=where)
        np.testing.assert_array_equal(g.extraction_order, rows[:, 1].astype(int), err_msg=where)
        for col, attr in enumerate(("eigenvalue", "radians", "cycles", "generalized_mass",
                                    "generalized_stiffness"), start=2):
            _close(getattr(g, attr), rows[:, col], f"{where}: {attr}")


@pytest.mark.parametrize("name", NAMES)
def test_eigenvectors(name):
    sets = eigenvector_sets(name)
    if not RUNS[name].vectors:
        # the data README lists no eigenvector output for this run; the file has none
        assert not sets
        assert not result(name).eigenvectors
        return
    assert sets, f"{name}: the README lists eigenvectors, none found in the file"
    got = result(name).eigenvectors
    assert len(got) == len(sets), f"vector sets printed under {[(s.se, s.subcase) for s in sets]}"
    for s, v in zip(sets, got):
        where = f"vectors of superelement {s.se}, subcase {s.subcase}"
        assert v.line == s.line, where
        # the modes printed again for other grids (BAH_Plane: grids 1-20 of modes 1-10, then
        # grids 601-928 of modes 1-10): one vector per mode with all its grids
        assert v.grid_groups == s.groups, where
        assert v.superelement == _se_or_0(s.se), where
        if s.subcase is not None:
            assert v.subcase == s.subcase, where
        modes = list(s.modes)
        np.testing.assert_array_equal(v.mode, modes, err_msg=where)
        _close(v.eigenvalue, [s.modes[m]["eigenvalue"] for m in modes], f"{where}: EIGENVALUE =")
        _close(v.cycles, [s.modes[m]["cycles"] for m in modes], f"{where}: CYCLES =")
        # grids in the order of the first vector, then those only later vectors print
        order: list[int] = []
        for m in modes:
            order.extend(g for g in s.modes[m]["grids"] if g not in order)
        np.testing.assert_array_equal(v.grid_ids, order, err_msg=where)
        assert v.values.shape == (len(modes), len(order), 6), where
        col = {g: i for i, g in enumerate(order)}
        for i, m in enumerate(modes):
            grids = s.modes[m]["grids"]
            printed = np.zeros(len(order), dtype=bool)
            printed[[col[g] for g in grids]] = True
            _close(v.values[i, [col[g] for g in grids]], list(grids.values()),
                   f"{where}: vector {m}, T1..R3 of every grid row")
            assert np.isnan(v.values[i, ~printed]).all(), f"{where}: vector {m}: values for grids not printed"
        scalars: list[int] = []
        for m in modes:
            scalars.extend(p for p in s.modes[m]["scalars"] if p not in scalars)
        np.testing.assert_array_equal(v.scalar_ids, scalars, err_msg=where)
        if scalars:
            want = np.array([[s.modes[m]["scalars"].get(p, np.nan) for p in scalars] for m in modes])
            np.testing.assert_allclose(v.scalar_values, want, rtol=RTOL, atol=0, equal_nan=True,
                                       err_msg=f"{where}: scalar points")


def _weight_expect(w: pf.WeightBlock) -> dict:
    p = w.parts
    d = np.array([row[1:] for row in w.direction]) if w.direction else None
    return {
        "M0": np.array(p["M0"]), "S": np.array(p["S"]) if "S" in p else None,
        "direction_mass": None if d is None else d[:, 0], "direction_cg": None if d is None else d[:, 1:],
        "I_S": np.array(p["I_S"]) if "I_S" in p else None,
        "I_Q": np.array(p["I_Q"]).ravel() if "I_Q" in p else None,
        "Q": np.array(p["Q"]) if "Q" in p else None,
        "percent_change": np.array(p["percent"]) if "percent" in p else None,
    }


@pytest.mark.parametrize("name", NAMES)
def test_weight_checks(name):
    blocks = weight_blocks(name)
    if not RUNS[name].weight:
        assert not blocks  # no GPWG / WEIGHT CHECK title in the file
        assert not result(name).weight_checks()
        return
    assert blocks, f"{name}: the README lists weight output, none found in the file"
    got = result(name).weight_checks()
    assert len(got) == len(blocks), f"weight outputs printed at lines {[b.line for b in blocks]}"
    for b, g in zip(blocks, got):
        where = f"{b.kind} of line {b.line}"
        assert g.line == b.line, where
        assert g.kind == b.kind, where
        assert g.dof_set == b.dof_set, where
        assert g.reference_point == b.reference_point, where
        assert g.superelement == _se_or_0(b.se), where
        if b.subcase is not None:
            assert g.subcase == b.subcase, where
        for attr, want in _weight_expect(b).items():
            have = getattr(g, attr)
            if want is None:
                assert have is None, f"{where}: {attr} is not printed"
                continue
            assert have is not None, f"{where}: {attr} is printed"
            np.testing.assert_allclose(have, want, rtol=RTOL, atol=0, equal_nan=True, err_msg=f"{where}: {attr}")


@pytest.mark.parametrize("name", [n for n in NAMES if RUNS[n].weight])
def test_weight_total_mass(name):
    # results.py, F06Result.weight(): the last GPWG or G-set weight check, of superelement 0 when
    # there is one. Its masses are the printed MASS column; with mass in some directions only
    # (gloads_bah, lines 1601-1603: X 0.0, Y 0.0, Z 4.191900E+04, and M O [0, 0] = 0.0) there is
    # no single total mass: GridPointWeight.mass raises instead of returning M O [0, 0] = 0.
    blocks = [b for b in weight_blocks(name) if b.dof_set in (None, "G")]
    assert blocks, f"{name}: no whole-model weight output in the file"
    blocks = [b for b in blocks if _se_or_0(b.se) == 0] or blocks
    b = blocks[-1]
    w = result(name).weight()
    assert w.line == b.line, f"weight() is the output of line {b.line}"
    printed = np.array([d[1] for d in b.direction])
    assert printed.shape == (3,), "extraction: the G set prints the MASS column"
    _close(w.translational_masses, printed, "MASS column X, Y, Z")
    if np.ptp(printed) <= 1e-6 * printed.max():
        _close(w.mass, printed[0], "total mass")
        assert w.mass > 0
    else:
        assert printed.max() > 0 and not w.mass_same_in_every_direction
        with pytest.raises(NastranDataError, match="some directions only"):
            _ = w.mass


@pytest.mark.parametrize("name", NAMES)
def test_meffmass(name):
    blocks = meff_blocks(name)
    if not RUNS[name].meff:
        assert not blocks  # no MEFFMASS title in the file
        assert not result(name).meffmass
        return
    assert blocks, f"{name}: the README lists MEFFMASS, none found in the file"
    got = result(name).meffmass
    assert len(got) == len(blocks), f"MEFFMASS printed under {[(b.se, b.subcase) for b in blocks]}"
    tables = eigenvalue_tables(name)
    for b, g in zip(blocks, got):
        where = f"MEFFMASS of superelement {b.se}, subcase {b.subcase}"
        assert g.superelement == _se_or_0(b.se), where
        if b.subcase is not None:
            assert g.subcase == b.subcase, where
        # the number of modes, counted in the file: the rows of the subcase's last eigenvalue table
        same = [t for t in tables if (t.se, t.subcase) == (b.se, b.subcase)]
        assert same, f"extraction: no eigenvalue table printed under the context of the {where}"
        n_modes = len(same[-1].rows)
        for key, attr in (("PF", "participation_factors"), ("EM", "effective_mass"),
                          ("EW", "effective_weight")):
            t = b.tables.get(key)
            have = getattr(g, attr)
            if t is None:
                assert have is None, f"{where}: {attr} is not printed"
                continue
            assert have is not None, f"{where}: {t.title} (line {t.line}) is printed"
            assert have.line == t.line, f"{where}: {t.title}"
            assert len(t.modes) == n_modes, f"extraction: {t.title} rows against the eigenvalue table"
            np.testing.assert_array_equal(have.mode, t.modes, err_msg=f"{where}: {t.title}")
            _close(have.frequency_hz, t.freq, f"{where}: {t.title} FREQUENCY")
            _close(have.values, t.values, f"{where}: {t.title} T1..R3")
            if t.total is None:
                assert have.total is None, f"{where}: {t.title} prints no TOTAL row"
            else:
                _close(have.total, t.total, f"{where}: {t.title} TOTAL")
        ft, fr = b.tables.get("FT"), b.tables.get("FR")
        assert (ft is None) == (fr is None), "extraction: one MODAL EFFECTIVE MASS FRACTION table only"
        if ft is not None:
            frac = g.effective_mass_fraction
            assert frac is not None, f"{where}: MODAL EFFECTIVE MASS FRACTION (line {ft.line}) is printed"
            assert frac.line == ft.line, f"{where}: the first (translational) fraction table's title"
            assert ft.modes == fr.modes and ft.freq == fr.freq
            assert len(ft.modes) == n_modes, "extraction: fraction rows against the eigenvalue table"
            np.testing.assert_array_equal(frac.mode, ft.modes, err_msg=where)
            _close(frac.frequency_hz, ft.freq, f"{where}: fraction FREQUENCY")
            v = np.hstack([np.array(ft.values), np.array(fr.values)])  # FRACTION, SUM pairs, T1 .. R3
            _close(frac.values, v[:, 0::2], f"{where}: FRACTION columns T1 T2 T3 R1 R2 R3")
            assert frac.sums is not None, f"{where}: SUM columns are printed"
            _close(frac.sums, v[:, 1::2], f"{where}: SUM columns T1 T2 T3 R1 R2 R3")
        # the six runs print "REFERENCE POINT AT ORIGIN OF BASIC COORDINATE SYSTEM": point 0, the
        # basic origin (as the weight output's REFERENCE POINT = 0)
        if b.reference is not None:
            m = re.search(r"REFERENCE POINT\s*(?:=\s*)?(\d+)", b.reference)
            assert m or "AT ORIGIN OF BASIC" in b.reference, f"extraction: {b.reference!r}"
            assert g.reference_point == (int(m.group(1)) if m else 0), where
        for attr, want in (("total_effective_mass_fraction", b.total_fraction),
                           ("effective_mass_matrix", b.matrices.get("EFFECTIVE MASS MATRIX")),
                           ("a_set_rigid_body_mass_matrix", b.matrices.get("A-SET RIGID BODY MASS MATRIX"))):
            have = getattr(g, attr)
            if want is None:
                assert have is None, f"{where}: {attr} is not printed"
            else:
                assert have is not None, f"{where}: {attr} is printed"
                _close(have, want, f"{where}: {attr}")


@pytest.mark.parametrize("name", NAMES)
def test_version_banner(name):
    b = banner(name)
    r = result(name)
    assert r.flavour == b["flavour"]
    assert b["product"].upper() in r.product.upper().replace(".", " ")
    if "simcenter" in b:      # "* *     Simcenter Nastran 2019.1    * *": the release
        assert r.version == b["simcenter"]
    elif "nx_version" in b:   # "* *        VERSION -   10.2         * *" (NX): as printed
        assert r.version == b["nx_version"]
    else:                     # "* *     Version 2013.1.1-CL256445   * *" (MSC): with or without the build
        v = b["msc_version"]
        assert v.startswith(r.version) and r.version.startswith(v.split("-")[0]), (r.version, v)


@pytest.mark.parametrize("name", NAMES)
def test_blocks_not_read_are_skipped_and_listed(name):
    # every letter-spaced block title the reader does not read (INPUT BULK DATA ECHO, MODEL
    # SUMMARY, COMPLEX EIGENVECTOR, element output ...) and OLOAD RESULTANT: listed with its first line
    want = unread_blocks(name)
    assert want, f"{name}: no unread block title found"
    r = result(name)
    listed: dict[str, int] = {}
    for n, line in r.blocks_skipped:  # a title printed with several suffixes: its first line
        listed[_squeeze(n)] = min(line, listed.get(_squeeze(n), line))
    missing = {k: v for k, v in want.items() if k not in listed}
    assert not missing, f"blocks printed and not listed in blocks_skipped (title: first line): {missing}"
    wrong = {k: (listed[k], v) for k, v in want.items() if listed[k] != v}
    assert not wrong, f"blocks_skipped first line (reader, file): {wrong}"
    assert not {_squeeze(n) for n, _ in r.blocks_skipped} & {_squeeze(n) for n in r.blocks_read}


def test_copies_are_the_shared_files():
    # tests/data/nastran/real_runs holds byte-for-byte copies: the SHA-256 table of its README,
    # and the shared files themselves where ../shared is present
    import hashlib

    readme = (LOCAL / "README.md").read_text(encoding="utf-8")
    digests = dict(re.findall(r"^\| (\S+) \| \d+ \| ([0-9a-f]{64}) \|$", readme, flags=re.MULTILINE))
    copied = sorted(p.name for p in LOCAL.iterdir() if p.suffix in (".f06", ".out", ".dat", ".bdf"))
    assert copied == sorted([n for n in NAMES if not n.startswith("misams__")]
                            + ["cofe__svanberg_beam_modes.dat", "svanberg.bdf"])
    assert sorted(digests) == copied
    assert not list(LOCAL.glob("misams__*")) and not list(LOCAL.glob("*.op2"))  # GPL-3.0 runs, op2 twins
    for n in copied:
        assert hashlib.sha256((LOCAL / n).read_bytes()).hexdigest() == digests[n], n
    if not SHARED.is_dir():
        pytest.skip(f"{SHARED} is absent: the copies are checked against their SHA-256 only")
    for n in copied:
        assert (LOCAL / n).read_bytes() == (SHARED / n).read_bytes(), n
