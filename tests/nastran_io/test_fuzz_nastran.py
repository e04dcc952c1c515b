"""Fuzzing: mutated copies of the real files (cut, byte flips, duplicated and deleted
lines) give a result or a documented error (NastranError), never another exception
or a hang. The fast run keeps the example count small; the slow one runs more."""

import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nastran_io import NastranError, parse_f06_text, read_bdf, read_dmig_punch
from nastran_io.results import F06Result

DATA = Path(__file__).resolve().parents[1] / "data" / "nastran"
F06_FILES = ["pynastran_beam_modes/beam_modes.f06", "pynastran_ha145e/ha145e.f06",
             "zhaowei_test_case/test_case.f06", "pynastran_actuator_tf/actuator_tf_modeling.f06",
             "pyyeti_rdop2gpwg/rdop2gpwg_2.f06"]
DECKS = ["pynastran_beam_modes/beam_modes.dat", "zhaowei_test_case/test_case.bdf",
         "pyyeti_with_se/with_se.dat", "pynastran_ha145e/ha145e_deck_from_f06_echo.bdf"]
SOURCES = {name: (DATA / name).read_bytes() for name in F06_FILES + DECKS + ["zhaowei_test_case/test_case.pch"]}


@st.composite
def mutated(draw, names):
    name = draw(st.sampled_from(names))
    data = bytearray(SOURCES[name])
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["cut", "flip", "dup", "delete"]))
        if not data:
            break
        if kind == "cut":
            data = data[: draw(st.integers(0, len(data)))]
        elif kind == "flip":
            for _ in range(draw(st.integers(1, 8))):
                if data:
                    i = draw(st.integers(0, len(data) - 1))
                    data[i] = draw(st.integers(0, 255))
        else:
            lines = bytes(data).split(b"\n")
            i = draw(st.integers(0, len(lines) - 1))
            if kind == "dup":
                lines.insert(i, lines[i])
            else:
                del lines[i]
            data = bytearray(b"\n".join(lines))
    return name, bytes(data)


def _check_f06(blob: bytes) -> None:
    try:
        r = parse_f06_text(blob.decode("latin-1"), "fuzz.f06")
    except NastranError as exc:
        assert exc.line >= 0 and exc.block
        return
    assert isinstance(r, F06Result)
    r.summary()  # the summary of whatever was read must be formable too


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
                read_dmig_punch(p)
            else:
                m = read_bdf(p)
                m.grids_basic()
        except NastranError:
            return


FUZZ = settings(max_examples=40, deadline=5000, suppress_health_check=[HealthCheck.too_slow])


@FUZZ
@given(mutated(F06_FILES))
def test_f06_mutations_give_result_or_documented_error(case):
    _check_f06(case[1])


@FUZZ
@given(mutated(DECKS + ["zhaowei_test_case/test_case.pch"]))
def test_deck_mutations_give_result_or_documented_error(case):
    _check_deck(*case)


@pytest.mark.slow
@settings(max_examples=600, deadline=10000, suppress_health_check=[HealthCheck.too_slow])
@given(mutated(F06_FILES))
def test_f06_mutations_long(case):
    _check_f06(case[1])


@pytest.mark.slow
@settings(max_examples=600, deadline=10000, suppress_health_check=[HealthCheck.too_slow])
@given(mutated(DECKS + ["zhaowei_test_case/test_case.pch"]))
def test_deck_mutations_long(case):
    _check_deck(*case)
