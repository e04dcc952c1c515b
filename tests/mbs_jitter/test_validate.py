"""``mbs-jitter validate``: the rows' figures against their references, the exit rule, the tests they name.

The quick areas (the paper's findings, beam, plate, Nastran, SADM, fast drive, wheels, mirror: about
twenty seconds) run once through the command; each asserted reference is computed here again from its
source (Blevins' and Leissa's tables, Masterson's Eq. 1, the rigid-body nutation, the printed
f06 files, the calibration record), the tool's figures against it with the row's tolerance. The
whole ``--quick`` report (about four minutes on two busy cores) is the slow test.
"""

from __future__ import annotations

import ast
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from mbs_jitter.cli import app

ROOT = Path(__file__).resolve().parents[2]
CASES = ROOT / "mbs_jitter" / "validation" / "cases.py"
RECORD = ROOT / "mbs_jitter" / "data" / "calibration" / "paper.json"
REAL_RUNS = ROOT / "tests" / "data" / "nastran" / "real_runs"
HELD = re.compile(r'"(tests/[^"]+?\.py::\w+)"')
QUICK_AREAS = "paper,beam,plate,nastran,sadm,drive,wheels,mirror"


def _named_tests() -> set[str]:
    """Every ``path::name`` the cases' module names as holding a comparison."""
    return set(HELD.findall(CASES.read_text(encoding="utf-8")))


def _collected(test_id: str) -> bool:
    """pytest collects ``path::name``: a test module under tests/ defining a top-level function ``test_*``."""
    path, name = test_id.split("::")
    file = ROOT / path
    if not (file.is_file() and file.name.startswith("test_") and name.startswith("test_")):
        return False
    tree = ast.parse(file.read_text(encoding="utf-8"))
    return any(isinstance(n, ast.FunctionDef) and n.name == name for n in tree.body)


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("validate") / "report"
    r = CliRunner().invoke(app, ["validate", "--only", QUICK_AREAS, "--out", str(out), "--json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout), out


def _rows(report, area):
    return {row["compared"]: row for a in report["areas"] if a["area"] == area for row in a["rows"]}


def test_every_named_test_exists_and_is_collected():
    names = _named_tests()
    assert len(names) >= 15
    missing = sorted(t for t in names if not _collected(t))
    assert not missing, f"the report names tests that do not exist: {missing}"


def test_every_row_names_a_listed_test(quick_run):
    report, _ = quick_run
    names = _named_tests()
    for a in report["areas"]:
        for row in a["rows"]:
            assert row["held_by"] and set(row["held_by"]) <= names, row


def test_beam_rows_against_blevins(quick_run):
    # Blevins table 8-1: f_n = (beta_n L)^2 sqrt(E I / (rho A L^4)) / (2 pi), L = 2 m, E 70 GPa, rho 2700, A 1e-3
    rows = _rows(quick_run[0], "finite elements against closed forms")
    for plane, inertia in (("y", 2e-7), ("z", 5e-7)):
        for n, bl in enumerate((1.8751, 4.6941, 7.8548), start=1):
            ref = bl**2 * math.sqrt(70e9 * inertia / (2700.0 * 1e-3 * 2.0**4)) / (2 * math.pi)
            row = rows[f"cantilever beam, bending about {plane}, mode {n}"]
            assert row["reference"] == pytest.approx(ref, rel=1e-12) and row["unit"] == "Hz"
            assert row["tool"] == pytest.approx(ref, rel=5e-3) and row["status"] == "pass"
    # torsion: pi/2 sqrt(G J / (rho I_p L^2)), I_p = Iy + Iz = 7e-7, J = 3e-7, G = 26 GPa
    ref_t = math.pi / 2 * math.sqrt(26e9 * 3e-7 / (2700.0 * 7e-7 * 4.0)) / (2 * math.pi)
    assert rows["cantilever beam, first torsion mode"]["reference"] == pytest.approx(ref_t, rel=1e-12)


def test_plate_rows_against_leissa(quick_run):
    rows = _rows(quick_run[0], "finite elements against closed forms")
    for n, ref in enumerate((3.492, 8.525, 21.43), start=1):  # Leissa (1969), C-F-F-F square plate, nu = 0.3
        row = rows[f"cantilever square plate (solid), lambda_{n}"]
        assert row["reference"] == ref
        assert row["tool"] == pytest.approx(ref, rel=0.03) and row["tool"] != ref


def test_wheel_and_nutation_rows_against_hand_formulas(quick_run):
    rows = _rows(quick_run[0], "wheel lines and nutation against hand formulas")
    om = 1800.0 * 2 * math.pi / 60
    for h, c in ((1, 1.0e-5), (2, 1.0e-6), (5.3, 4.0e-7)):  # Masterson et al. (2002) Eq. 1: C_i Omega^2 at h_i Omega
        amp = rows[f"wheel at 1800 rpm, radial force line h = {h:g}: amplitude on r1"]
        assert amp["reference"] == pytest.approx(c * om**2, rel=1e-14)
        assert amp["tool"] == pytest.approx(c * om**2, rel=1e-12)
        freq = rows[f"wheel at 1800 rpm, radial force line h = {h:g}: frequency"]
        assert freq["tool"] == pytest.approx(h * 30.0, rel=1e-12)
    # Wie: h / sqrt(Jx Jy) for h along the principal axis z
    nut = rows["rigid spacecraft with h = [0.0, 0.0, 50.0] N m s: nutation"]
    assert nut["tool"] == pytest.approx(50.0 / math.sqrt(4500.0 * 4000.0) / (2 * math.pi), rel=1e-10)


def test_nastran_rows_cover_every_shipped_run(quick_run):
    rows = _rows(quick_run[0], "Nastran reads against the printed values")
    runs = sorted(p.name for p in REAL_RUNS.glob("*") if p.suffix in (".f06", ".out"))
    eig = {k: r for k, r in rows.items() if "eigenvalue rows" in k}
    assert len(runs) == 7 and sorted(k.split(":")[0] for k in eig) == runs
    # the runs' README: the CoFE beam prints 10 modes, fict_mass 35, the cla2020 run 57 + 9 + 66
    assert "cofe__svanberg_beam_modes.f06: 10 eigenvalue rows in 1 tables" in " ".join(rows)
    assert "pynastran__fict_mass.f06: 35 eigenvalue rows" in " ".join(rows)
    assert "pyyeti__cla2020_residual.out: 132 eigenvalue rows in 3 tables" in " ".join(rows)
    assert all(r["status"] == "pass" and r["tool"] <= 1e-6 for r in rows.values())


_FLOAT = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+)(?:[EeDd][-+]?\d+)?")


def _printed_vector_values(path: Path) -> int:
    """The values an f06 prints in its eigenvectors, counted line by line: six per grid row, those
    of each scalar-point row, and EIGENVALUE and CYCLES once per vector number."""
    lines = path.read_bytes().decode("latin-1").split("\n")
    grid = re.compile(r"^\s+\d+\s+G(\s+\S+){6}\s*$")
    scalar = re.compile(r"^\s+\d+\s+S(\s+\S+){1,6}\s*$")
    title = re.compile(r"R E A L   E I G E N V E C T O R   N O \.\s+(\d+)")
    vectors = {m.group(1) for line in lines if (m := title.search(line))}
    inside, count = False, 0
    for line in lines:
        line = line.rstrip("\r")
        if title.search(line):
            inside = True
        elif inside and grid.match(line):
            count += 6
        elif inside and scalar.match(line):
            count += len(line.split()) - 2
        elif inside and line.strip() and not line.lstrip().startswith(("POINT ID.", "EIGENVALUE")) \
                and not line.startswith(("1", "0")):
            inside = line.lstrip().startswith(("SUBCASE", "SUPERELEMENT"))
    return count + 2 * len(vectors)


def _printed_weight_values(path: Path) -> int:
    """The values of every weight output, counted line by line to the next page: each number of a
    ``* ... *`` matrix row, one per percent-change row (a percentage or N/A), four per X/Y/Z
    direction row."""
    lines = path.read_bytes().decode("latin-1").split("\n")
    count, inside = 0, False
    for line in lines:
        if "O U T P U T   F R O M" in line and "W E I G H T" in line:
            inside = True
            continue
        if inside and line.startswith("1"):
            inside = False
        if not inside:
            continue
        s = line.strip()
        if s.startswith("*") and s.endswith("*"):
            count += 1 if ("N/A" in s or "%" in s) else len(_FLOAT.findall(s))
        elif re.match(r"^[XYZ]\s", s):
            count += len(_FLOAT.findall(s))
    return count


def test_nastran_eigenvector_and_weight_rows_against_the_printed_files(quick_run):
    # the runs' README (tests/data/nastran/real_runs): eigenvectors in the CoFE beam, BAH_Plane,
    # fict_mass, fmondsp and gloads_bah; GPWG or WEIGHT CHECK in the CoFE beam, fict_mass, fmondsp,
    # gloads_bah and the cla2020 run; MEFFMASS in none of the shipped runs (the misams runs only)
    rows = _rows(quick_run[0], "Nastran reads against the printed values")
    vectors = {k.split(":")[0]: r for k, r in rows.items() if " eigenvectors in " in k}
    weights = {k.split(":")[0]: r for k, r in rows.items() if " weight outputs " in k}
    assert sorted(vectors) == ["cofe__svanberg_beam_modes.f06", "pynastran__BAH_Plane.f06",
                               "pynastran__fict_mass.f06", "pynastran__fmondsp.f06", "pynastran__gloads_bah.f06"]
    assert sorted(weights) == ["cofe__svanberg_beam_modes.f06", "pynastran__fict_mass.f06",
                               "pynastran__fmondsp.f06", "pynastran__gloads_bah.f06",
                               "pyyeti__cla2020_residual.out"]
    assert not any("MEFFMASS" in k for k in rows)
    # fict_mass: 35 vectors x 413 grids x 6 + 2 x 35 (the README's counts)
    assert f"over {35 * 413 * 6 + 2 * 35} printed values" in next(k for k in rows if k.startswith(
        "pynastran__fict_mass.f06: 35 eigenvectors"))
    for name, row in vectors.items():
        n = _printed_vector_values(REAL_RUNS / name)
        assert f"over {n} printed values" in row["compared"], (name, n, row["compared"])
        assert row["status"] == "pass" and row["tool"] <= 1e-6, row
    for name, row in weights.items():
        n = _printed_weight_values(REAL_RUNS / name)
        assert f"over {n} printed values" in row["compared"], (name, n, row["compared"])
        assert row["status"] == "pass" and row["tool"] <= 1e-6, row


def test_nastran_rows_catch_a_changed_printed_value(monkeypatch):
    # the printed side of every weight output with its M O [0, 0] scaled by 1.1: each weight row
    # then differs by |m - 1.1 m| / (1.1 m) = 0.1 / 1.1 relative and fails; the other rows pass,
    # gloads_bah's weight row among them: its M O [0, 0] is printed 0.0 (mass in Z only)
    from mbs_jitter.validation import cases, printed_f06

    original = printed_f06.weight_blocks

    def scaled(f):
        blocks = original(f)
        for b in blocks:
            b.parts["M0"][0][0] *= 1.1
        return blocks

    monkeypatch.setattr(printed_f06, "weight_blocks", scaled)
    case = cases.nastran_real_runs(runs_dir=REAL_RUNS)
    failed = [r for r in case.rows if r.status != "pass"]
    assert [r.compared.split(":")[0] for r in failed] == [
        "cofe__svanberg_beam_modes.f06", "pynastran__fict_mass.f06", "pynastran__fmondsp.f06",
        "pyyeti__cla2020_residual.out"]
    assert all(" weight outputs " in r.compared and r.status == "fail" for r in failed)
    assert all(r.tool == pytest.approx(0.1 / 1.1, rel=1e-9) for r in failed)


@pytest.mark.skipif(not (ROOT.parent / "shared" / "data" / "nastran" / "real_runs").is_dir(),
                    reason="the GPL-3.0 misams runs (MEFFMASS) are read only from ../shared")
def test_nastran_meffmass_rows_on_the_shared_runs():
    # the shared collection's README: MEFFMASS in the six misams runs; SOL103_response prints 581
    # modes, each PF / EM / EW row a frequency and six values, the fraction tables two per column
    from mbs_jitter.validation.cases import nastran_real_runs

    case = nastran_real_runs(runs_dir=ROOT.parent / "shared" / "data" / "nastran" / "real_runs")
    meff = {r.compared.split(":")[0]: r for r in case.rows if "MEFFMASS" in r.compared}
    assert sorted(meff) == ["misams__SOL103_SE.f06", "misams__SOL103_free_MSC.f06",
                            "misams__SOL103_multiple_of_50.f06", "misams__SOL103_response.f06",
                            "misams__SOL111_MSC.f06", "misams__SOL111_SE.f06"]
    assert all(r.status == "pass" and r.tool <= 1e-6 for r in case.rows)


def test_sadm_rows_against_the_closed_forms(quick_run):
    rows = _rows(quick_run[0], "SADM lines against their closed forms")
    # f_mu = mu w_SA N_red / alpha_full with the paper's w_SA 0.0042 deg/s, N_red 180, alpha_full 1 deg:
    # 0.756 Hz at full step, 3.024 Hz at mu = 4 (paper section 2)
    for mu, f in ((1, 0.756), (4, 3.024)):
        row = next(r for k, r in rows.items() if k.startswith(f"mu = {mu}: micro-steps per second"))
        assert row["reference"] == pytest.approx(f, rel=1e-12)
        assert abs(row["tool"] - f) <= 1.0 / 30.0 and row["status"] == "pass"  # one step over a window > 30 s
        speed = rows[f"mu = {mu}: mean output speed over whole periods"]
        assert speed["reference"] == 0.0042 and speed["tool"] == pytest.approx(0.0042, rel=1e-3)


def test_drive_rows_against_the_switched_drive(quick_run):
    from mbs_jitter.config.sadm import SadmConfig
    from mbs_jitter.sadm.simulate import simulate_rigid
    from mbs_jitter.sadm.study import harmonic_table

    rows = _rows(quick_run[0], "Fast drive level against the switched drive")
    assert len(rows) == 3 and all(r["status"] == "pass" for r in rows.values())
    # the reference is the switched drive's line, run again here (the simulation is deterministic)
    sw = harmonic_table(simulate_rigid(SadmConfig(n_wings=1, mu=64, duration_s=40.0, fidelity="switched")), 6, 8.0)
    main = int(np.argmax(sw))
    row = rows[f"mu = 64: largest micro-step torque line (harmonic {main + 1}), N m"]
    assert row["reference"] == sw[main]
    assert abs(row["tool"] / row["reference"] - 1.0) <= 0.01


def test_mirror_rows_against_the_quoted_designs(quick_run):
    rows = _rows(quick_run[0], "mirror margins against their definitions")
    assert len(rows) == 12
    # the paper's low-pass camera, 1 ms: PM 47.2 deg, GM 10.2 dB (tests/mbs_jitter/fsm/test_fsm_design.py)
    assert rows["delay 1 ms: phase margin"]["tool"] == pytest.approx(47.2, abs=0.05)
    assert rows["delay 1 ms: gain margin (exact delay vs Pade)"]["tool"] == pytest.approx(10.2, abs=0.05)
    assert rows["delay 1 ms: |L(j w_c)| at the crossover"]["reference"] == 1.0
    assert all(r["status"] == "pass" for r in rows.values())


def test_paper_rows_follow_the_calibration_record(quick_run):
    rec = json.loads(RECORD.read_text(encoding="utf-8"))
    rows = _rows(quick_run[0], "the paper's findings")
    for name in rec["met"]:
        assert rows[name]["status"] == "pass"
    for name in rec["not_met"]:
        assert rows[name]["status"] == "not reproduced" and rows[name]["reason"] == rec["why_not"][name]
    # the record's full-stage case N_red = 160, mu = 64: RPE y 11.2 nrad against the paper's 37.42
    case = next(c for c in rec["verification"]["cases"] if (c["mu"], c["n_red"]) == (64, 160.0))
    assert f"RPE y {1e9 * case['rpe_rad']['y']:.4g} nrad (paper 37.42)" == rows["rpe_y_n160_mu64"]["tool"]
    assert rows["mirror_corrects_n160_mu64"]["reason"] == rec["mirror_why_not"]
    # the thresholds are the paper's requirements: RPE 25 nrad, APE 180 urad (paper section 3)
    assert rows["rpe_met_from_quarter"]["tolerance"] == "largest RPE of x, y <= 25 nrad"
    assert rows["ape_met_every_mode"]["tolerance"] == "largest APE of x, y <= 180 urad"


def test_report_files(quick_run):
    report, out = quick_run
    assert report["passed"] and report["counts"]["fail"] == 0 and report["counts"]["not reproduced"] == 2
    assert json.loads((out / "validation.json").read_text())["areas"] == report["areas"]
    text = (out / "report.md").read_text()
    n_rows = sum(len(a["rows"]) for a in report["areas"])
    table_lines = [line for line in text.splitlines() if line.startswith("| ") and not line.startswith("| compared")]
    assert len(table_lines) == n_rows
    assert "Verdict: PASS." in text and "![finite elements against closed forms](fe_against_closed_forms.png)" in text
    assert (out / "fe_against_closed_forms.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    from mbs_io import MANIFEST_NAME

    manifest = json.loads((out / MANIFEST_NAME).read_text())
    assert manifest["command"] == "validate" and manifest["complete"] is True
    assert sorted(manifest["files"]) == sorted(["fe_against_closed_forms.png", "report.md", "validation.json"])


def test_a_failing_row_fails_the_report(tmp_path, monkeypatch):
    from mbs_jitter.validation import cases
    from mbs_jitter.validation.cases import Case
    from mbs_jitter.validation.rows import Row

    def wrong(quick):
        return Case("a wrong area", (Row("a wrong area", "one against two", 1.0, 2.0, "-", "relative 1e-3", "fail",
                                          ("tests/structures/test_beam.py::test_cantilever_euler_bernoulli",), "two"),))

    monkeypatch.setattr(cases, "AREAS", (("beam", wrong),))
    r = CliRunner().invoke(app, ["validate", "--out", str(tmp_path / "r")])
    assert r.exit_code == 1, r.output
    assert "verdict: FAIL" in r.stdout
    assert "Verdict: FAIL." in (tmp_path / "r" / "report.md").read_text()


def test_an_explained_row_needs_its_reason():
    from mbs_jitter.validation.rows import Row

    with pytest.raises(ValueError, match="needs its reason"):
        Row("a", "b", "x", "y", "-", "-", "not reproduced", (), "s")
    with pytest.raises(ValueError, match="status 'ok' is not one of"):
        Row("a", "b", 1.0, 1.0, "-", "-", "ok", (), "s")


def test_bad_input_is_one_line_before_any_work(tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    r = CliRunner().invoke(app, ["validate", "--out", str(f)])
    assert r.exit_code == 2
    assert r.output.startswith("error: --out") and str(f) in r.output and len(r.output.strip().splitlines()) == 1
    r = CliRunner().invoke(app, ["validate", "--only", "beam,plates", "--out", str(tmp_path / "r")])
    assert r.exit_code == 2
    assert r.output.strip() == ("error: --only = 'plates': must be one of paper, beam, plate, assembly, lft, mu, "
                                "nastran, exudyn, sadm, drive, wheels, mirror")
    assert not (tmp_path / "r").exists()


def test_area_names_are_the_cases():
    from mbs_jitter.jobs.validate import AREA_NAMES
    from mbs_jitter.validation.cases import AREAS

    assert AREA_NAMES == tuple(name for name, _ in AREAS)


@pytest.mark.slow
def test_the_quick_report_passes_every_row(tmp_path):
    r = CliRunner().invoke(app, ["validate", "--quick", "--json", "--out", str(tmp_path / "r")])
    assert r.exit_code == 0, r.output
    report = json.loads(r.stdout)
    names = _named_tests()
    rows = [row for a in report["areas"] for row in a["rows"]]
    assert {a["area"] for a in report["areas"]} >= {"LFT against the direct model", "mu bounds against brute force",
                                                     "Exudyn mesh path against the linear model",
                                                     "SADM lines against their closed forms"}
    assert all(row["status"] in ("pass", "not reproduced") for row in rows)
    assert all(set(row["held_by"]) <= names for row in rows)
    lft = next(row for row in rows if row["compared"].startswith("inverse model responses at 9 tilts"))
    assert lft["tool"] < 1e-8
