"""Results files, sweeps on the parallel engine, the report's findings, the job's result."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from mbs_io import dumps, netcdf_engine, write_netcdf
from mbs_jitter.budget.closed_loop import ByConvention, CaseSummary, simulate_case
from mbs_jitter.results import PerAxis
from mbs_jitter.budget.report import findings
from mbs_jitter.budget.study import CaseSpec, SweepTables, case_file_name, run_sweep
from mbs_jitter.config.budget import BudgetConfig
from mbs_jitter.scenario import load_scenario


#: a case on a worker against the same case in this process: the workers' BLAS runs on one thread, this
#: process's may not; the structure's discretisation then differs in its last bits, which the switched
#: drive carries to about 1e-4 of the RPE (with one BLAS thread here too the two are bit-identical)
RTOL_PROCESSES = 1e-2


def _short(scenario, duration_s: float, settle_s: float, **changes) -> SweepTables:
    """The scenario's tables with a short ``[budget]`` (the sweep's, sent whole to the workers)."""
    _, _, budget = scenario.tables()
    return SweepTables.of(scenario, budget.with_updates(duration_s=duration_s, settle_s=settle_s, **changes))


@pytest.fixture(scope="module")
def case(reference):
    _, sc, sadm, aocs, budget = reference
    return simulate_case(sc, sadm, aocs, budget.with_updates(settle_s=5.0), mu=8, n_red=180.0, duration_s=12.0)


def test_dataset_carries_units_and_assumptions_and_round_trips(case, tmp_path):
    ds = case.to_dataset()
    for v in ds.data_vars:
        assert ds[v].attrs["units"] in ("rad", "rad/s", "N m"), v
    assert ds["time"].attrs["units"] == "s"
    a = json.loads(ds.attrs["assumptions_json"])
    assert a["structure_discretisation"].startswith("exact zero-order hold")
    s = json.loads(ds.attrs["summary_json"])
    assert s["rpe_max_rad"]["y"] == pytest.approx(case.rpe_max_rad["y"], rel=1e-15)
    path = write_netcdf(ds, tmp_path / "c.nc")
    with xr.open_dataset(path, engine=netcdf_engine()) as back:
        np.testing.assert_array_equal(back["att_y"].values, ds["att_y"].values)  # lossless compression
        assert back.attrs["mu"] == 8
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.nc"]


def test_case_maxima_are_per_axis_records_of_its_metrics(case):
    # the maxima are the metrics' own per-axis statistics, as a PerAxis record (the summary's type)
    assert isinstance(case.ape_max_rad, PerAxis) and isinstance(case.rpe_max_rad, PerAxis)
    assert case.ape_max_rad.to_dict() == case.metrics.ape.max_rad()
    assert dict(case.rpe_max_rad) == case.metrics.rpe.max_rad()
    row = case.summary()
    assert row.ape_max_rad == case.ape_max_rad and row.rpe_max_rad == case.rpe_max_rad


def test_case_plot_draws_the_histories_of_the_case(case):
    from matplotlib.figure import Figure

    fig = case.plot()
    assert isinstance(fig, Figure)
    assert type(fig.canvas).__name__ == "FigureCanvasBase"  # no backend chosen, no window: a bare canvas
    att, angle, sadm, wheel = fig.axes
    col = {n: j for j, n in enumerate(case.output_names)}
    inp = {n: j for j, n in enumerate(case.input_names)}
    lines = {ln.get_label(): ln for ln in att.get_lines()}
    for a in "xyz":
        np.testing.assert_array_equal(lines[f"att_{a}"].get_xdata(), case.t_store_s)
        np.testing.assert_array_equal(lines[f"att_{a}"].get_ydata(), 1e6 * case.outputs[:, col[f"att_{a}"]])
    for j, ln in zip(case.joints, angle.get_lines()):
        np.testing.assert_array_equal(ln.get_ydata(), np.rad2deg(case.outputs[:, col[f"theta_{j}"]]))
    for j, ln in zip(case.joints, sadm.get_lines()):
        # interval means, at the end of each storage interval
        np.testing.assert_array_equal(ln.get_xdata(), case.t_store_s[1:])
        np.testing.assert_array_equal(ln.get_ydata(), case.input_means[:, inp[f"Cm_{j}"]])
    assert len(sadm.get_lines()) == len(case.joints) >= 1
    np.testing.assert_array_equal(wheel.get_lines()[1].get_ydata(), case.input_means[:, inp["T_wheel_y"]])


def test_failed_write_leaves_nothing(case, tmp_path):
    ds = case.to_dataset()
    ds.attrs["bad"] = {"not": "storable"}  # netCDF attributes cannot be dictionaries
    with pytest.raises((TypeError, ValueError)):
        write_netcdf(ds, tmp_path / "c.nc")
    assert list(tmp_path.iterdir()) == []


def test_sweep_in_two_processes_writes_every_case(tmp_path):
    specs = [CaseSpec(1, 180.0), CaseSpec(32, 180.0)]
    seen = []
    scen = load_scenario(None)
    res = run_sweep(scen, specs, tmp_path, tables=_short(scen, 6.0, 2.0), workers=2, on_done=seen.append)
    assert not res.interrupted and res.missing == () and res.failed == ()
    assert [c.mu for c in res.cases] == [1, 32]
    assert len(seen) == 2
    for s, c in zip(specs, res.cases):
        path = tmp_path / "cases" / case_file_name(s.mu, s.n_red)
        assert path.is_file() and c.file == str(path)
    # paper Fig. 13 trend, already visible on a short run
    assert res.cases[0].rpe_max_rad.y > res.cases[1].rpe_max_rad.y


def _row(mu, n_red, rpe_y, ape_ok=True, req=25e-9):
    rpe = PerAxis(rpe_y / 100, rpe_y, rpe_y / 1000)
    rms = PerAxis(rpe_y / 300, rpe_y / 3, rpe_y / 3000)
    smaller = PerAxis(rpe_y / 200, rpe_y / 2, rpe_y / 2000)
    return CaseSummary(mu=mu, n_red=n_red, ape_max_rad=PerAxis(1e-9, 1e-6, 1e-9),
                       rpe_max_rad=rpe, ape_ok=ape_ok, rpe_ok=rpe_y <= req,
                       rpe_rms_rad=rms, complete=True, simulated_s=10.0, wall_s=1.0, convention="all",
                       rpe_max_rad_by_convention=ByConvention(rpe, smaller, rpe, smaller),
                       rpe_rms_rad_by_convention=ByConvention(rms, rms, rms, rms))


def test_findings_follow_the_paper_statements():
    # the paper's Fig. 13 pattern: not met at 1 and 2, met from 4 on, y worst, falling
    rows = [_row(m, 180.0, v) for m, v in zip((1, 2, 4, 8), (80e-9, 40e-9, 20e-9, 5e-9))]
    rows.append(_row(64, 160.0, 37.42e-9))
    f = findings(rows)
    assert all(ok for _, ok, _ in f)
    rows[2] = _row(4, 180.0, 30e-9)
    by = {t: ok for t, ok, _ in findings(rows)}
    assert by["RPE not met at full step and 1/2, met from 1/4 on"] is False


def test_a_case_is_checked_by_its_tables(reference):
    _, sc, sadm, aocs, budget = reference
    # the settling against the duration: the [budget] table's own check, where the options are applied
    with pytest.raises(ValueError, match="settle_s"):
        BudgetConfig(duration_s=10.0, settle_s=20.0)
    # a micro-step ratio out of the [sadm] table's bounds: the case's SADM table refuses it, naming mu
    with pytest.raises(ValueError, match="mu = 0"):
        simulate_case(sc, sadm, aocs, budget.with_updates(duration_s=10.0, settle_s=2.0), mu=0, n_red=180.0)
    # the duration and settling are the sweep's tables', not the case's: only (mu, n_red) is a case
    with pytest.raises(TypeError):
        CaseSpec(4, 180.0, 10.0, 2.0)


def test_interrupted_sweep_keeps_the_finished_cases(tmp_path):
    specs = [CaseSpec(4, 180.0), CaseSpec(8, 180.0)]

    def interrupt(row):
        raise KeyboardInterrupt  # Ctrl-C while the first finished case is reported

    scen = load_scenario(None)
    res = run_sweep(scen, specs, tmp_path, tables=_short(scen, 4.0, 1.0), workers=1, on_done=interrupt)
    assert res.interrupted
    # the engine runs the cases in any order: the one reported is kept and on disk, the other is missing
    assert len(res.cases) == 1 and len(res.missing) == 1
    kept, lost = res.cases[0], res.missing[0]
    assert {kept.mu, lost.mu} == {4, 8}
    assert sorted(p.name for p in (tmp_path / "cases").iterdir()) == [case_file_name(kept.mu, 180.0)]


def test_budget_result_json_keys_are_the_documented_ones():
    from mbs_jitter.budget.frequency_check import FrequencyCheck
    from mbs_jitter.jobs.budget import BudgetResult, MirrorCase
    from mbs_jitter.results import Requirements

    cases = (_row(1, 180.0, 80e-9), _row(4, 180.0, 20e-9))
    result = BudgetResult(scenario="s", cases=cases, requirements=Requirements(180e-6, 25e-9, ("x", "y")),
                          window_s=0.1, settle_s=100.0, duration_s=1000.0, convention="all",
                          assumptions={"spacecraft": ["a"]}, interrupted=False, missing=(), wall_s=3.0)
    doc = json.loads(json.dumps(result.to_dict()))
    # the budget README's list of ``budget --json`` keys
    assert set(doc) == {"scenario", "cases", "requirements", "window_s", "settle_s", "duration_s", "convention",
                        "assumptions", "wall_s", "interrupted", "missing"}
    assert set(doc["cases"][0]) == {"mu", "n_red", "ape_max_rad", "rpe_max_rad", "ape_ok", "rpe_ok", "rpe_rms_rad",
                                    "complete", "simulated_s", "wall_s", "convention", "rpe_max_rad_by_convention",
                                    "rpe_rms_rad_by_convention"}
    assert set(doc["cases"][1]["rpe_max_rad_by_convention"]) == {"all", "centred", "trailing", "disjoint"}
    assert doc["cases"][1]["rpe_max_rad_by_convention"]["centred"]["y"] == pytest.approx(10e-9, rel=1e-12)
    assert doc["cases"][1]["rpe_max_rad"] == {"x": pytest.approx(20e-11, rel=1e-12), "y": pytest.approx(20e-9, rel=1e-12),
                                              "z": pytest.approx(20e-12, rel=1e-12)}
    assert doc["requirements"] == {"ape_rad": 180e-6, "rpe_rad": 25e-9, "axes": ["x", "y"]}
    mirror = MirrorCase(mu=64, n_red=160.0, switch_on_s=100.0, designs=({"delay_ms": 1.0, "rpe_ok": True},))
    check = FrequencyCheck("mu = 16", 1e-9, 1.1e-9, 1.1, 2.0, 60.0, {"record_s": 60.0})
    import dataclasses

    full = dataclasses.replace(result, fsm=mirror, frequency_check=check).to_dict()
    assert set(full) == set(doc) | {"fsm", "frequency_check"}
    assert set(full["fsm"]) == {"mu", "n_red", "switch_on_s", "designs"}
    assert set(full["frequency_check"]) == {"case", "rms_rpe_y_time_domain_rad", "rms_rpe_y_frequency_domain_rad",
                                            "ratio_frequency_to_time", "frequency_domain_wall_s",
                                            "frequency_domain_record_s", "assumptions"}
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.wall_s = 0.0
    with pytest.raises(TypeError):
        result.assumptions["x"] = 1  # read-only


def test_budget_options_name_the_option_and_apply_to_the_table():
    from mbs_jitter.config.budget import BudgetConfig
    from mbs_jitter.jobs._base import OptionError
    from mbs_jitter.jobs.budget import BudgetOptions

    table = BudgetOptions(mu=[4, 8], duration_s=30.0, settle_s=5.0).table(BudgetConfig())
    assert table.mu == (4, 8) and table.n_red == (180.0,)
    assert (table.duration_s, table.settle_s) == pytest.approx((30.0, 5.0), rel=1e-15)
    with pytest.raises(OptionError) as e:
        BudgetOptions(duration_s=30.0).table(BudgetConfig())  # the table's 100 s settling
    assert e.value.option == "--duration-s" and "settle_s + window_s = 100.1 s" in str(e.value)
    # the bounds are the table's (config.BudgetConfig), the message names the option
    with pytest.raises(OptionError) as e:
        BudgetOptions(mu=(4, 2.5)).table(BudgetConfig())
    assert e.value.option == "--mu" and e.value.value == 2.5
    assert str(e.value) == "--mu = 2.5: must be a whole number in [1, 256]"
    with pytest.raises(OptionError) as e:
        BudgetOptions(convention="middle").table(BudgetConfig())
    assert str(e.value) == "--convention = 'middle': must be one of 'all', 'centred', 'trailing', 'disjoint'"
    assert BudgetOptions(convention="trailing", duration_s=30.0, settle_s=5.0).table(BudgetConfig()).convention == (
        "trailing")


def test_interrupted_budget_writes_the_report_of_the_finished_cases(tmp_path):
    from mbs_jitter.jobs.budget import BudgetOptions, run_budget

    def interrupt(case, n_done, n_total):
        if case is not None:
            raise KeyboardInterrupt  # Ctrl-C as the first case is reported

    result = run_budget(load_scenario(None), BudgetOptions(mu=(4, 8), duration_s=4.0, settle_s=1.0, workers=1,
                                                           out_dir=tmp_path), on_case_done=interrupt)
    assert result.interrupted and len(result.cases) == 1 and len(result.missing) == 1
    assert result.frequency_check is None
    # the reference case has no [sources]: the SADM alone, and the assumptions say so
    assert result.assumptions["disturbances"].startswith("SADM torques only")
    saved = json.loads((tmp_path / "budget.json").read_text(encoding="utf-8"))
    assert saved["interrupted"] is True and [c["mu"] for c in saved["cases"]] == [result.cases[0].mu]
    assert saved["missing"] == list(result.missing)
    assert (tmp_path / "summary.md").is_file() and (tmp_path / "budget_table.md").is_file()
    assert [p.name for p in (tmp_path / "cases").iterdir()] == [case_file_name(result.cases[0].mu, 180.0)]


def test_convention_table_names_the_deciding_and_the_largest_convention(tmp_path):
    from mbs_jitter.budget.report import convention_table_lines, table_lines, write_table

    rows = [_row(4, 180.0, 30e-9), _row(8, 180.0, 10e-9)]
    lines = convention_table_lines(rows)
    assert lines[0].startswith("| N_red | mu | all x | all y | centred x | centred y |")
    # _row: centred and disjoint are half of "all" (which trailing equals): "all" decides and is the largest
    assert lines[2] == "| 180 | 4 | 0.3 | 30 | 0.15 | 15 | 0.3 | 30 | 0.15 | 15 | all | all |"
    assert "RPE y [nrad, all]" in table_lines(rows)[0]
    write_table(rows, tmp_path)
    header, first = (tmp_path / "budget_table.csv").read_text().splitlines()[:2]
    cols = dict(zip(header.split(","), first.split(",")))
    assert cols["convention"] == "all"
    assert float(cols["rpe_max_centred_y_rad"]) == pytest.approx(15e-9, rel=1e-12)
    assert float(cols["rpe_max_all_y_rad"]) == pytest.approx(float(cols["rpe_max_y_rad"]), rel=0)


def test_workers_run_with_the_options_table(reference):
    """An option on a [budget] key (``--convention``) reaches every case on the worker processes."""
    from mbs_jitter.jobs.budget import BudgetOptions, run_budget

    scen, sc, sadm, aocs, budget = reference
    options = BudgetOptions(mu=(4, 16), duration_s=6.0, settle_s=2.0, convention="centred", workers=2)
    result = run_budget(scen, options)
    assert budget.convention == "all" and result.convention == "centred" and result.failed == ()
    assert [c.mu for c in result.cases] == [4, 16]
    table = options.table(budget)
    for case in result.cases:
        # the case was computed with the option's convention: the single-process case with it ...
        direct = simulate_case(sc, sadm, aocs, table, mu=case.mu, n_red=case.n_red).summary()
        assert case.convention == direct.convention == "centred"
        for a in "xyz":
            assert case.rpe_max_rad[a] == pytest.approx(direct.rpe_max_rad[a], rel=RTOL_PROCESSES)
            assert case.rpe_rms_rad[a] == pytest.approx(direct.rpe_rms_rad[a], rel=RTOL_PROCESSES)
        # ... not the file's: on "all" windows the RPE maximum is another (ten times larger or more here)
        as_file = simulate_case(sc, sadm, aocs, table.with_updates(convention=budget.convention), mu=case.mu,
                                n_red=case.n_red).summary()
        assert as_file.convention == "all"
        assert case.rpe_max_rad.y < 0.5 * as_file.rpe_max_rad.y
        assert case.rpe_ok == all(case.rpe_max_rad[a] <= table.rpe_requirement_rad for a in ("x", "y"))


def test_a_case_failing_on_its_worker_keeps_the_traceback(reference, tmp_path):
    """A case that raises on its worker: its error and the worker's traceback in the sweep and the JSON."""
    import dataclasses

    from mbs_jitter.jobs.budget import BudgetResult
    from mbs_jitter.results import Requirements

    scen, sc, sadm, aocs, budget = reference
    # every field of the tables travels: a window of 50 ms, which no option sets
    tables = _short(scen, 6.0, 2.0, window_s=0.05)
    specs = [CaseSpec(4, 180.0), CaseSpec(0, 180.0)]  # mu = 0: out of the [sadm] table's bounds
    res = run_sweep(scen, specs, tmp_path, tables=tables, workers=2)
    assert [c.mu for c in res.cases] == [4] and res.missing == (specs[1],)
    with xr.open_dataset(res.cases[0].file, engine=netcdf_engine()) as ds:
        assert json.loads(ds.attrs["metrics_json"])["assumptions"]["window_s"] == 0.05
    direct = simulate_case(sc, sadm, aocs, tables.budget, mu=4, n_red=180.0).summary()
    assert res.cases[0].rpe_max_rad.y == pytest.approx(direct.rpe_max_rad.y, rel=RTOL_PROCESSES)
    as_file = simulate_case(sc, sadm, aocs, tables.budget.with_updates(window_s=budget.window_s), mu=4,
                            n_red=180.0).summary()
    assert res.cases[0].rpe_max_rad.y < 0.7 * as_file.rpe_max_rad.y  # the file's 100 ms window: another RPE
    (failure,) = res.failed
    assert failure.spec == specs[1]
    assert failure.error.startswith("BudgetInputError: case mu = 0, n_red = 180.0")
    # the worker's own frames: the case's simulation where it raised
    assert failure.traceback.startswith("Traceback (most recent call last)")
    assert "simulate_case" in failure.traceback and "BudgetInputError" in failure.traceback
    assert str(failure) == "mu=0, N_red=180: " + failure.error
    # the job keeps it: budget --json (and budget.json) list it under "failed"
    result = BudgetResult(scenario="reference", cases=res.cases, requirements=Requirements(180e-6, 25e-9, ("x", "y")),
                          window_s=0.05, settle_s=2.0, duration_s=6.0, convention="all", assumptions={},
                          interrupted=False, missing=("mu=0, N_red=180 (failed: ...)",), failed=res.failed)
    doc = json.loads(dumps(result))  # the text of budget --json (mbs_jitter.cli._common.print_json)
    assert doc["failed"] == [{"case": "mu=0, N_red=180", "mu": 0, "n_red": 180.0, "error": failure.error,
                              "traceback": failure.traceback}]
    assert "failed" not in dataclasses.replace(result, failed=()).to_dict()
