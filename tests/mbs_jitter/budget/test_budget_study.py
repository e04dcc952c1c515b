"""Results files, sweeps in parallel processes, the report's findings."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from mbs_jitter.budget.closed_loop import simulate_case
from mbs_jitter.budget.report import findings
from mbs_jitter.budget.study import CaseSpec, case_dataset, case_file_name, netcdf_engine, run_sweep, write_dataset


@pytest.fixture(scope="module")
def case(reference):
    _, sc, sadm, aocs, budget = reference
    return simulate_case(sc, sadm, aocs, budget.with_updates(settle_s=5.0), mu=8, n_red=180.0, duration_s=12.0)


def test_dataset_carries_units_and_assumptions_and_round_trips(case, tmp_path):
    ds = case_dataset(case)
    for v in ds.data_vars:
        assert ds[v].attrs["units"] in ("rad", "rad/s", "N m"), v
    assert ds["time"].attrs["units"] == "s"
    a = json.loads(ds.attrs["assumptions_json"])
    assert a["structure_discretisation"].startswith("exact zero-order hold")
    s = json.loads(ds.attrs["summary_json"])
    assert s["rpe_max_rad"]["y"] == pytest.approx(case.rpe_max_rad["y"], rel=1e-15)
    path = write_dataset(ds, tmp_path / "c.nc")
    with xr.open_dataset(path, engine=netcdf_engine()) as back:
        np.testing.assert_array_equal(back["att_y"].values, ds["att_y"].values)  # lossless compression
        assert back.attrs["mu"] == 8
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.nc"]


def test_failed_write_leaves_nothing(case, tmp_path):
    ds = case_dataset(case)
    ds.attrs["bad"] = {"not": "storable"}  # netCDF attributes cannot be dictionaries
    with pytest.raises((TypeError, ValueError)):
        write_dataset(ds, tmp_path / "c.nc")
    assert list(tmp_path.iterdir()) == []


def test_sweep_in_two_processes_writes_every_case(tmp_path):
    specs = [CaseSpec(1, 180.0, 6.0, 2.0), CaseSpec(32, 180.0, 6.0, 2.0)]
    seen = []
    res = run_sweep(None, specs, tmp_path, workers=2, on_done=seen.append)
    assert not res.interrupted and res.missing == ()
    assert [r["mu"] for r in res.rows] == [1, 32]
    assert len(seen) == 2
    for s in specs:
        assert (tmp_path / "cases" / case_file_name(s.mu, s.n_red)).is_file()
    # paper Fig. 13 trend, already visible on a short run
    assert res.rows[0]["rpe_max_rad"]["y"] > res.rows[1]["rpe_max_rad"]["y"]


def _row(mu, n_red, rpe_y, ape_ok=True, req=25e-9):
    return {"mu": mu, "n_red": n_red, "ape_max_rad": {"x": 1e-9, "y": 1e-6, "z": 1e-9},
            "rpe_max_rad": {"x": rpe_y / 100, "y": rpe_y, "z": rpe_y / 1000}, "ape_ok": ape_ok,
            "rpe_ok": rpe_y <= req}


def test_findings_follow_the_paper_statements():
    # the paper's Fig. 13 pattern: not met at 1 and 2, met from 4 on, y worst, falling
    rows = [_row(m, 180.0, v) for m, v in zip((1, 2, 4, 8), (80e-9, 40e-9, 20e-9, 5e-9))]
    rows.append(_row(64, 160.0, 37.42e-9))
    f = findings(rows)
    assert all(ok for _, ok, _ in f)
    rows[2] = _row(4, 180.0, 30e-9)
    by = {t: ok for t, ok, _ in findings(rows)}
    assert by["RPE not met at full step and 1/2, met from 1/4 on"] is False


def test_case_spec_is_checked():
    with pytest.raises(ValueError, match="settle_s"):
        CaseSpec(4, 180.0, 10.0, 20.0)
    with pytest.raises(ValueError, match="mu"):
        CaseSpec(0, 180.0, 10.0, 2.0)


def test_interrupted_sweep_keeps_the_finished_cases(tmp_path):
    specs = [CaseSpec(4, 180.0, 4.0, 1.0), CaseSpec(8, 180.0, 4.0, 1.0)]

    def interrupt(row):
        raise KeyboardInterrupt  # Ctrl-C while the first finished case is reported

    res = run_sweep(None, specs, tmp_path, workers=1, on_done=interrupt)
    assert res.interrupted
    assert [r["mu"] for r in res.rows] == [4] and [s.mu for s in res.missing] == [8]
    assert sorted(p.name for p in (tmp_path / "cases").iterdir()) == [case_file_name(4, 180.0)]
