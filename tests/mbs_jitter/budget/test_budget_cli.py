"""``mbs-jitter budget``, ``calibrate`` and ``demo``: the JSON, the report folder, the errors before any work."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from mbs_io import MANIFEST_NAME
from mbs_jitter.cli import app

runner = CliRunner()

#: the top-level keys of ``budget --json`` as the budget README documents them (plus the scenario's name)
DOCUMENTED_KEYS = {"scenario", "cases", "requirements", "window_s", "settle_s", "duration_s", "convention",
                   "assumptions", "wall_s", "interrupted", "missing"}
#: the keys of a case, as documented (``file`` when a report folder is written)
DOCUMENTED_CASE_KEYS = {"mu", "n_red", "ape_max_rad", "rpe_max_rad", "ape_ok", "rpe_ok", "rpe_rms_rad", "complete",
                        "simulated_s", "wall_s", "convention", "rpe_max_rad_by_convention", "rpe_rms_rad_by_convention"}


@pytest.fixture
def no_case_may_run(monkeypatch):
    """Any attempt to run a case fails the test (the errors must come before any work)."""
    import mbs_jitter.budget.study as study

    def refuse(*args, **kwargs):
        raise AssertionError("a case was run")

    monkeypatch.setattr(study, "run_sweep", refuse)
    monkeypatch.setattr(study, "run_case", refuse)


def test_budget_json_fields_and_report_folder(tmp_path):
    res = runner.invoke(app, ["budget", "--mu", "1,16", "--duration-s", "8", "--settle-s", "2", "--json",
                              "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    # with a report folder and the mu = 16 case, the frequency-domain check is added
    assert set(out) == DOCUMENTED_KEYS | {"frequency_check"}
    assert [c["mu"] for c in out["cases"]] == [1, 16]
    req = out["requirements"]
    # paper section 3: APE 180 urad, RPE 25 nrad over 100 ms
    assert (req["ape_rad"], req["rpe_rad"]) == pytest.approx((180e-6, 25e-9), rel=1e-12)
    assert out["window_s"] == pytest.approx(0.1, rel=1e-12)
    assert out["interrupted"] is False and out["missing"] == []
    for c in out["cases"]:
        assert set(c) == DOCUMENTED_CASE_KEYS | {"file"}
        assert set(c["rpe_max_rad"]) == {"x", "y", "z"} and set(c["ape_max_rad"]) == {"x", "y", "z"}
        assert c["rpe_ok"] == all(c["rpe_max_rad"][a] <= req["rpe_rad"] for a in ("x", "y"))
        assert c["ape_ok"] == all(c["ape_max_rad"][a] <= req["ape_rad"] for a in ("x", "y"))
        # issue 21: the default convention is "all" and decides; every convention is reported, "all" the largest
        assert c["convention"] == out["convention"] == "all"
        by = c["rpe_max_rad_by_convention"]
        assert set(by) == {"all", "centred", "trailing", "disjoint"}
        assert by["all"] == c["rpe_max_rad"] and c["rpe_rms_rad_by_convention"]["all"] == c["rpe_rms_rad"]
        for conv in ("centred", "trailing", "disjoint"):
            assert all(by[conv][a] <= by["all"][a] * (1 + 1e-12) for a in "xyz"), conv
    names = {p.name for p in tmp_path.iterdir()}
    assert {"budget.json", "budget_table.md", "budget_table.csv", "figure13.png", "torque_to_los.png",
            "summary.md", "cases", "figure13_paper.png", "conventions_nred180_mu1.png"} <= names
    assert len(list((tmp_path / "cases").glob("*.nc"))) == 2
    # no temporary file left; the manifest says the folder is this budget run's, file by file
    assert [p.name for p in tmp_path.rglob(".*")] == [MANIFEST_NAME]
    manifest = json.loads((tmp_path / MANIFEST_NAME).read_text())
    assert manifest["command"] == "budget" and manifest["complete"] is True
    assert sorted(manifest["files"]) == sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*")
                                               if p.is_file() and p.name != MANIFEST_NAME)
    saved = json.loads((tmp_path / "budget.json").read_text(encoding="utf-8"))
    assert set(saved) == set(out) and saved["cases"] == out["cases"]
    summary = (tmp_path / "summary.md").read_text(encoding="utf-8")
    assert summary.startswith("# Jitter budget: reference")
    assert "The paper's findings" in summary and "Assumptions" in summary
    assert "decided on the 'all' window convention" in summary and "RPE [nrad] by window convention" in summary
    table = (tmp_path / "budget_table.md").read_text(encoding="utf-8")
    assert "RPE y [nrad, all]" in table and "RPE met (all)" in table


def test_budget_table_output_and_bad_options(tmp_path):
    res = runner.invoke(app, ["budget", "--mu", "4", "--duration-s", "5", "--settle-s", "1"])
    assert res.exit_code == 0, res.output
    assert "| 180 | 4 |" in res.stdout
    bad = runner.invoke(app, ["budget", "--mu", "4,x"])
    assert bad.exit_code == 2 and bad.stderr.strip() == (
        "error: --mu must be a comma-separated list of ints, got '4,x'")
    missing = runner.invoke(app, ["budget", str(tmp_path / "nope.toml")])
    assert missing.exit_code == 2 and "nope.toml" in missing.stderr
    short = runner.invoke(app, ["budget", "--mu", "4", "--duration-s", "5"])  # settling 100 s > 5 s
    assert short.exit_code == 2
    assert short.stderr.startswith("error: --duration-s = 5.0: must be above settle_s + window_s = 100.1 s")


@pytest.mark.parametrize(("args", "message"), [
    (["--mu", "0"], "error: --mu = 0: must be a whole number in [1, 256]"),
    (["--mu", "4", "--n-red", "0.5"], "error: --n-red = 0.5: must be a number in [1, 100000]"),
    (["--duration-s", "-3"], "error: --duration-s = -3.0: must be a number in (0, 100000] s"),
    (["--duration-s", "20", "--settle-s", "25"], "error: --settle-s = 25.0: must be below --duration-s = 20 s"),
    (["--duration-s", "20", "--settle-s", "19.95"], "error: --settle-s = 19.95: must be below the duration less "
                                                    "the RPE window, 19.9 s"),
    (["--workers", "0"], "error: --workers = 0: must be a whole number in [1, inf)"),
    (["--convention", "middle"], ("error: --convention = 'middle': must be one of 'all', 'centred', 'trailing', "
                                  "'disjoint'")),
    # the mirror's switch-on (the table's 100 s) must leave 10 s of loop settling and one window (mbs_jitter.fsm.correction)
    (["--fsm", "--duration-s", "50", "--settle-s", "5"], "error: [budget] fsm_switch_on_s = 100 s: must be in [0, 39.9] s"),
])
def test_option_errors_are_one_line_naming_the_option(args, message, no_case_may_run):
    res = runner.invoke(app, ["budget", *args])
    assert res.exit_code == 2, res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(message), lines
    assert "pydantic" not in res.output and "validation error" not in res.output


@pytest.mark.parametrize("command", ["budget", "calibrate", "demo"])
def test_output_folder_checked_before_any_work(tmp_path, command, no_case_may_run):
    target = tmp_path / "a_file"
    target.write_text("not a folder\n", encoding="utf-8")
    res = runner.invoke(app, [command, "--out", str(target)])
    assert res.exit_code == 2, res.output
    assert res.stderr.strip() == f"error: --out {target}: exists and is not a folder"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]  # nothing written
    assert target.read_text(encoding="utf-8") == "not a folder\n"
    proc = runner.invoke(app, [command, "--out", "/proc/mbs-jitter-test"])
    assert proc.exit_code == 2 and proc.stderr.strip() == "error: --out /proc/mbs-jitter-test: cannot write under /proc"


def test_an_option_on_a_budget_key_is_the_command_the_job_and_the_table_only():
    """Each option that overrides a [budget] key: a command option, a BudgetOptions field, a table field; the
    workers take the table as applied (mbs_jitter.budget.study.SweepTables), never the scenario's again."""
    import dataclasses
    import inspect

    from mbs_jitter.budget import study
    from mbs_jitter.cli.budget import command
    from mbs_jitter.config.budget import BudgetConfig
    from mbs_jitter.jobs.budget import TABLE_OPTIONS, BudgetOptions

    options = {(getattr(p.default, "param_decls", None) or (None,))[0] for p in inspect.signature(command).parameters.values()}
    fields = {f.name for f in dataclasses.fields(BudgetOptions)}
    for key, option in TABLE_OPTIONS.items():
        assert option in options and key in fields and key in BudgetConfig.model_fields, key
    assert "--convention" in options and TABLE_OPTIONS["convention"] == "--convention"
    # the worker's path reads no table of the scenario: what the task carries is what runs
    for worker_side in (study.run_case, study.CaseTask):
        assert ".tables()" not in inspect.getsource(worker_side)
    assert {f.name for f in dataclasses.fields(study.CaseSpec)} == {"mu", "n_red", "keep_history"}


def test_job_checks_its_output_folder_before_any_case(tmp_path, no_case_may_run):
    from mbs_io import OutputPathError
    from mbs_jitter.jobs.budget import BudgetOptions, run_budget
    from mbs_jitter.scenario import load_scenario

    target = tmp_path / "f"
    target.write_text("", encoding="utf-8")
    with pytest.raises(OutputPathError, match="--out"):
        run_budget(load_scenario(None), BudgetOptions(out_dir=target))


def test_calibrate_with_the_reference_values_only_changes_nothing(tmp_path):
    from mbs_jitter.budget.calibrate import calibrate
    from mbs_jitter.jobs.calibrate import CalibrateOptions, run_calibration
    from mbs_jitter.scenario import load_scenario, reference_scenario_path

    scen = load_scenario(None)
    # the reference case's values (reference.toml: K_Gear calibrated to 1e3 N m/rad, B_dynGear 2)
    reference_only = {"k_gear_N_m_per_rad": (1.0e3,), "b_dyn_gear_N_m_s_per_rad": (2.0,)}
    result = run_calibration(scen, CalibrateOptions(duration_s=6.0, settle_s=2.0, workers=1, out_dir=tmp_path,
                                                    trials=reference_only))
    rec = result.calibration
    assert dict(rec.changed) == {} and not rec.interrupted and rec.failed == ()
    assert dict(rec.chosen) == {"k_gear_N_m_per_rad": 1.0e3, "b_dyn_gear_N_m_s_per_rad": 2.0}
    assert len(rec.trials) == 1 and len(rec.trials[0].cases) == 3
    doc = json.loads((tmp_path / "calibration.json").read_text(encoding="utf-8"))
    assert {"ranges", "decisive_cases", "duration_s", "settle_s", "trials", "chosen", "changed", "why",
            "remaining_mismatch", "wall_s", "calibrated_scenario"} <= set(doc)
    assert doc == json.loads(json.dumps(result.to_dict()))
    # nothing changed: the calibrated copy is the scenario file itself, comments included
    assert (tmp_path / "calibrated.toml").read_text(encoding="utf-8") == reference_scenario_path().read_text(
        encoding="utf-8")
    with pytest.raises(ValueError, match="k_gear_N_m_per_rad"):
        calibrate(scen, duration_s=6.0, settle_s=2.0, trials={"k_gear_N_m_per_rad": (1.0e6,)})
    with pytest.raises(ValueError, match="include the reference"):
        CalibrateOptions(trials={"k_gear_N_m_per_rad": (5.0e3,)})  # without the reference 1e3


def test_calibrated_scenario_text_writes_the_sadm_table_and_keeps_the_comments(tmp_path):
    from mbs_jitter.budget.calibrate import calibrated_scenario_text
    from mbs_jitter.scenario import load_scenario, reference_scenario_path

    text = reference_scenario_path().read_text(encoding="utf-8")
    changes = {"k_gear_N_m_per_rad": {"from": 1.0e4, "to": 5.0e3}}
    out = calibrated_scenario_text(text, changes)
    path = tmp_path / "c.toml"
    path.write_text(out, encoding="utf-8")
    scen = load_scenario(path)
    assert scen.sadm.k_gear_N_m_per_rad == pytest.approx(5.0e3, rel=1e-15)
    assert scen.sadm.n_red == pytest.approx(load_scenario(None).sadm.n_red, rel=1e-15)  # nothing else changed
    comments = [ln.strip() for ln in text.splitlines() if ln.strip().startswith("#")]
    assert comments and all(c in out for c in comments)  # tomlkit keeps every comment line
    assert "calibrated (mbs-jitter calibrate), reference 10000.0" in out
    # a second calibration replaces the value instead of adding another line
    again = calibrated_scenario_text(out, {"k_gear_N_m_per_rad": {"from": 1.0e4, "to": 2.0e4}})
    assert again.count("k_gear_N_m_per_rad =") == 1
    # a file without a [sadm] table gets one, after its own lines
    bare = calibrated_scenario_text('name = "x"  # the name\n', changes)
    assert bare.startswith('name = "x"  # the name\n') and "[sadm]" in bare


def test_calibrate_option_errors_are_one_line(no_case_may_run):
    res = runner.invoke(app, ["calibrate", "--duration-s", "50", "--settle-s", "60"])
    assert res.exit_code == 2
    assert res.stderr.strip() == "error: --settle-s = 60.0: must be below --duration-s less 1 s, 49 s"


@pytest.mark.slow
def test_demo_on_short_cases_writes_the_model_and_the_budget(tmp_path):
    out = tmp_path / "demo"
    res = runner.invoke(app, ["demo", "--out", str(out), "--budget-duration-s", "12"])
    assert res.exit_code == 0, res.output
    assert {"model.json", "singular_values.png", "summary.md", "budget"} <= {p.name for p in out.iterdir()}
    budget = json.loads((out / "budget" / "budget.json").read_text(encoding="utf-8"))
    # the [budget] table's sweep (mu = 1 ... 64 at N_red = 180) and the mirror case (mu = 64, N_red = 160)
    assert [(c["mu"], c["n_red"]) for c in budget["cases"]] == [(m, 180.0) for m in (1, 2, 4, 8, 16, 32, 64)] + [
        (64, 160.0)]
    assert [d["delay_ms"] for d in budget["fsm"]["designs"]] == pytest.approx([1.0, 10.0, 20.0], rel=1e-12)
    assert (out / "budget" / "fsm_fig17.png").is_file()
    summary = (out / "summary.md").read_text(encoding="utf-8")
    # one document: the model's title, then the budget's sections one level down
    assert summary.startswith("# reference: linear model")
    assert "\n## Jitter budget: reference\n" in summary and "\n### The paper's findings\n" in summary
    assert "\n## Cases\n" not in summary and "--budget-duration-s" in summary
