"""Fuzzing with an integrity criterion: mutated copies of real and synthetic runs (cut, byte
flips, duplicated and deleted lines) either raise a documented error (NastranError naming
the file, a line and a block), or give exactly the undamaged file's result except for the
mutated values themselves: every value that differs must be printed on a mutated line (new
value) or have been printed on a line that was flipped or deleted (old value). A cut file
gives a prefix of the original (what is there is equal, blocks after the cut are missing)
and says it has no END OF JOB. Decks and punch files: a result whose grids are all located,
or a documented error. The fast run keeps the example count small; the slow one runs more.
"""

import math
import re
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nastran_io import NastranError, NastranParseError, parse_f06_text, read_bdf, read_dmig_punch
from nastran_io.results import F06Result
from nastran_io.synthetic import chain_model, run_text, write_superelement_f06

DATA = Path(__file__).resolve().parents[1] / "data" / "nastran"
F06_FILES = ["pynastran_beam_modes/beam_modes.f06", "pynastran_ha145e/ha145e.f06",
             "zhaowei_test_case/test_case.f06", "pynastran_actuator_tf/actuator_tf_modeling.f06",
             "pyyeti_rdop2gpwg/rdop2gpwg_2.f06", "pyyeti_inboard_weightcheck/inboard.out",
             # real runs of the constructs the reader once refused (real_runs/README.md): unsorted and
             # per-superelement bulk echoes, SOL 145 subtitles, SOL 146 vectors under another subcase,
             # mass in one direction only, weight checks with N/A rows
             "real_runs/cofe__svanberg_beam_modes.f06", "real_runs/pynastran__bah_plane_qhh.f06",
             "real_runs/pynastran__gloads_bah.f06", "real_runs/pyyeti__cla2020_residual.out"]
DECKS = ["pynastran_beam_modes/beam_modes.dat", "zhaowei_test_case/test_case.bdf",
         "pyyeti_with_se/with_se.dat", "pynastran_ha145e/ha145e_deck_from_f06_echo.bdf"]
SOURCES = {name: (DATA / name).read_bytes() for name in F06_FILES + DECKS + ["zhaowei_test_case/test_case.pch"]}


def _superelement_text() -> str:
    import io

    buf = io.StringIO()
    write_superelement_f06(buf, chain_model(5), chain_model(6), n_before=8, n_residual=3, n_system=12)
    return buf.getvalue()


# synthetic runs in the MSC and NX layouts (nastran_io.synthetic, from a model whose values are known):
# MEFFMASS tables over two pages, NX weight checks of four sets, eigenvectors, a superelement run
SOURCES["synthetic/msc_meffmass.f06"] = run_text(chain_model(10), flavour="MSC", vectors=3).encode("latin-1")
SOURCES["synthetic/nx_weightcheck.f06"] = run_text(chain_model(10), flavour="NX", vectors=2,
                                                   weight_check=True).encode("latin-1")
SOURCES["synthetic/superelement.f06"] = _superelement_text().encode("latin-1")
F06_FUZZED = F06_FILES + ["synthetic/msc_meffmass.f06", "synthetic/nx_weightcheck.f06",
                          "synthetic/superelement.f06"]
ORIGINAL = {name: parse_f06_text(SOURCES[name].decode("latin-1"), "fuzz.f06") for name in F06_FUZZED}

_SPLIT = re.compile(r"[\s*=,%()]+")


def _tokens(lines) -> tuple[set, str]:
    """Numbers printed on ``lines`` (as the reader converts them) and the lines' squeezed text."""
    nums: set = set()
    for text in lines:
        for tok in _SPLIT.split(text):
            if not tok:
                continue
            try:
                nums.add(float(tok))
            except ValueError:
                try:
                    from nastran_io.fields import nastran_float
                    nums.add(nastran_float(tok))
                except ValueError:
                    pass
    return nums, "\n".join(t.replace(" ", "").upper() for t in lines)


def _leaves(r: F06Result) -> dict:
    """Every value of a result, keyed by its path; line numbers left out (they shift)."""
    out: dict = {}

    def arr(prefix, a):
        if a is None:
            out[prefix] = None
            return
        a = np.asarray(a)
        for idx in np.ndindex(a.shape):
            out[prefix + idx] = a[idx].item()

    for k, t in enumerate(r.eigenvalues):
        p = ("eig", k)
        out[p + ("key",)] = (t.superelement, t.subcase, t.augmentation, t.subtitle)
        for name in ("mode", "extraction_order", "eigenvalue", "radians", "cycles", "generalized_mass",
                     "generalized_stiffness"):
            arr(p + (name,), getattr(t, name))
    for k, v in enumerate(r.eigenvectors):
        p = ("vec", k)
        out[p + ("key",)] = (v.superelement, v.subcase, v.grid_groups)
        for name in ("mode", "eigenvalue", "cycles", "grid_ids", "values", "scalar_ids", "scalar_values"):
            arr(p + (name,), getattr(v, name))
    for k, w in enumerate(r.gpwg):
        p = ("w", k)
        out[p + ("key",)] = (w.kind, w.dof_set, w.superelement, w.subcase, w.reference_point)
        for name in ("M0", "S", "direction_mass", "direction_cg", "I_S", "I_Q", "Q", "percent_change"):
            arr(p + (name,), getattr(w, name))
    for k, m in enumerate(r.meffmass):
        p = ("meff", k)
        out[p + ("key",)] = (m.superelement, m.subcase, m.reference_point)
        for name in ("participation_factors", "effective_mass", "effective_weight", "effective_mass_fraction"):
            t = getattr(m, name)
            if t is None:
                out[p + (name,)] = None
                continue
            for a in ("mode", "frequency_hz", "values", "total", "sums"):
                arr(p + (name, a), getattr(t, a))
        for name in ("total_effective_mass_fraction", "effective_mass_matrix", "a_set_rigid_body_mass_matrix"):
            arr(p + (name,), getattr(m, name))
    for k, c in enumerate(r.complex_eigenvalues):
        for name in ("root", "extraction_order", "real", "imag", "cycles", "damping"):
            arr(("cplx", k, name), getattr(c, name))
    for se, lines in r.bulk_echoes:
        for k, line in enumerate(lines):
            out[("echo", se, k)] = line
    for k, line in enumerate(r.case_control):
        out[("cc", k)] = line
    out[("meta",)] = (r.flavour, r.product, r.version)
    out[("end_of_job",)] = r.end_of_job
    return out


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def _explained(value, nums, text) -> bool:
    """``value`` is printed on the given lines (a number among their tokens, text in their text)."""
    if value is None:
        return False
    if isinstance(value, tuple):
        return any(_explained(v, nums, text) for v in value)
    if isinstance(value, bool):
        return "ENDOFJOB" in text
    if isinstance(value, (int, float)):
        return (isinstance(value, float) and math.isnan(value)) is False and float(value) in nums
    s = str(value).replace(" ", "").upper()
    return bool(s) and s in text


def _meta_explained(new_lines, old_lines) -> bool:
    return any("* *" in t or "PAGE" in t for t in new_lines + old_lines)


#: the title and column header of each MEFFMASS table (squeezed), by its key in the leaves
_MEFF_TITLES = {"participation_factors": "MODALPARTICIPATIONFACTORS", "effective_mass": "MODALEFFECTIVEMASS",
                "effective_weight": "MODALEFFECTIVEWEIGHT"}


def _table_erased(key, old_text: str) -> bool:
    """A MEFFMASS table gone because its title and its column header were both deleted: its
    rows stand under no title and are read as those of a block not read. The one loss the
    reader cannot see (README, "Not checked"); a title deleted alone is refused."""
    if len(key) < 3 or key[0] != "meff" or key[2] not in _MEFF_TITLES:
        return False
    lines = old_text.split("\n")
    return any(t.lstrip("0") == _MEFF_TITLES[key[2]] for t in lines) and \
        any(t.lstrip("0").startswith("MODEFREQUENCYT1T2T3R1R2R3") for t in lines)


def _check_f06(name: str, case) -> None:
    blob, new_lines, old_lines, cut = case
    try:
        r = parse_f06_text(blob.decode("latin-1"), "fuzz.f06")
    except NastranError as exc:
        assert exc.file == "fuzz.f06" and exc.line >= 0 and exc.block
        return
    assert isinstance(r, F06Result)
    r.summary()  # the summary of whatever was read must be formable too
    ref, new = _leaves(ORIGINAL[name]), _leaves(r)
    new_nums, new_text = _tokens(new_lines)
    old_nums, old_text = _tokens(old_lines)
    if cut:
        # a prefix of the original: every value present equals it; what is missing is after the cut
        assert not r.end_of_job or ORIGINAL[name].end_of_job
        for key, value in new.items():
            if key == ("end_of_job",):
                continue
            if key == ("meta",) and _meta_explained(new_lines, old_lines):
                continue
            if value is None:
                continue  # a part of a block printed after the cut
            if key not in ref or not _same(ref[key], value):
                assert _explained(value, new_nums, new_text) or \
                    (key in ref and _explained(ref[key], old_nums, old_text)), (name, key, ref.get(key), value)
        return
    for key in set(ref) | set(new):
        a, b = ref.get(key, "<absent>"), new.get(key, "<absent>")
        if _same(a, b):
            continue
        if key == ("meta",) and _meta_explained(new_lines, old_lines):
            continue
        ok = (b != "<absent>" and _explained(b, new_nums, new_text)) or \
             (a != "<absent>" and _explained(a, old_nums, old_text)) or \
             (b in ("<absent>", None) and _table_erased(key, old_text))
        assert ok, f"{name}: silent change at {key}: {a!r} -> {b!r}"
    # skipped blocks: only names printed on a mutated line may appear or go
    names_ref = sorted(n for n, _ in ORIGINAL[name].blocks_skipped)
    names_new = sorted(n for n, _ in r.blocks_skipped)
    for n in set(names_ref) ^ set(names_new):
        assert _explained(n, set(), new_text + old_text), (name, n)


@st.composite
def mutated(draw, names):
    """(name, (bytes, new mutated lines, old texts of flipped / deleted lines, cut?))."""
    name = draw(st.sampled_from(names))
    lines = SOURCES[name].split(b"\n")
    flags = [False] * len(lines)
    old: list[bytes] = []
    cut = False
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["cut", "flip", "dup", "delete"]))
        if not lines:
            break
        i = draw(st.integers(0, len(lines) - 1))
        if kind == "cut":
            j = draw(st.integers(0, len(lines[i])))
            old.append(lines[i])
            lines, flags = lines[:i] + [lines[i][:j]], flags[:i] + [True]
            cut = True
        elif kind == "flip":
            for _ in range(draw(st.integers(1, 8))):
                i = draw(st.integers(0, len(lines) - 1))
                j = draw(st.integers(0, len(lines[i])))
                b = draw(st.integers(0, 255))
                old.append(lines[i])
                if j == len(lines[i]):       # the line ending: the line and the next one joined
                    if i + 1 < len(lines):
                        old.append(lines[i + 1])
                        lines[i:i + 2] = [lines[i] + bytes([b]) + lines[i + 1]]
                        flags[i:i + 2] = [True]
                    continue
                ln = bytearray(lines[i])
                ln[j] = b
                parts = bytes(ln).split(b"\n")
                lines[i:i + 1] = parts
                flags[i:i + 1] = [True] * len(parts)
        elif kind == "dup":
            lines.insert(i, lines[i])
            flags[i:i + 1] = [True, True]
        else:
            old.append(lines[i])
            del lines[i]
            del flags[i]
    new_lines = [ln.decode("latin-1") for ln, f in zip(lines, flags) if f]
    return name, (b"\n".join(lines), new_lines, [o.decode("latin-1") for o in old], cut)


def _check_deck(name: str, blob: bytes) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        # keep the include beside the deck, as in the data folder
        for inc in ("cbar_cbeam.blk",):
            src = DATA / Path(name).parent / inc
            if src.is_file():
                (Path(tmp) / inc).write_bytes(src.read_bytes())
        p = Path(tmp) / Path(name).name
        p.write_bytes(blob)
        try:
            if name.endswith(".pch"):
                mats = read_dmig_punch(p)
                for m in mats.values():
                    # a matrix read is whole: its values fill its DOF lists
                    assert np.asarray(m.values).shape == (len(m.row_dofs), len(m.col_dofs))
                    assert np.all(np.isfinite(m.values))
            else:
                m = read_bdf(p)
                ids, xyz = m.grids_basic()
                assert len(ids) == len(m.grids) and np.all(np.isfinite(xyz))
        except NastranError as exc:
            # a parse error names its file (attribute), a data error in its message
            assert (exc.file if isinstance(exc, NastranParseError) else str(p) in str(exc)), exc
            return


FUZZ = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FUZZ
@given(mutated(F06_FUZZED))
def test_f06_mutations_give_the_original_or_an_error(case):
    _check_f06(*case)


@FUZZ
@given(mutated(DECKS + ["zhaowei_test_case/test_case.pch"]))
def test_deck_mutations_give_result_or_documented_error(case):
    name, (blob, _new, _old, _cut) = case
    _check_deck(name, blob)


def test_unmutated_files_give_their_result():
    # the criterion's reference: every source reads whole (END OF JOB where the file has it)
    for name in F06_FUZZED:
        r = ORIGINAL[name]
        assert r.complete and r.eigenvalues, name
        assert r.end_of_job == (b"END OF JOB" in SOURCES[name]), name


@pytest.mark.slow
@settings(max_examples=1500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated(F06_FUZZED))
def test_f06_mutations_long(case):
    _check_f06(*case)


@pytest.mark.slow
@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated(DECKS + ["zhaowei_test_case/test_case.pch"]))
def test_deck_mutations_long(case):
    name, (blob, _new, _old, _cut) = case
    _check_deck(name, blob)
