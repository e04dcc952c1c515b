"""The paper's studies at full length (1000 s, 100 s settling): slow tests (``make test-all``)."""

from __future__ import annotations

import pytest

from mbs_jitter.budget.closed_loop import simulate_case
from mbs_jitter.budget.report import findings
from mbs_jitter.budget.study import CaseSpec, run_sweep
from mbs_jitter.scenario import load_scenario

pytestmark = pytest.mark.slow


def test_paper_sweep_findings():
    specs = [CaseSpec(m, 180.0) for m in (1, 2, 4, 8, 16, 32, 64)]
    specs.append(CaseSpec(64, 160.0))
    res = run_sweep(load_scenario(None), specs, None, workers=2)  # the [budget] table's 1000 s, 100 s settling
    by = {text: ok for text, ok, _ in findings(res.cases)}
    # paper section 3 (Fig. 13): reproduced by the reference case
    assert by["APE met by every stepping mode (N_red = 180)"]
    assert by["y is the worst axis"]
    assert by["RPE falls as mu grows"]
    rows = {(c.mu, c.n_red): c for c in res.cases}
    req = 25e-9  # paper section 3
    # on the default convention ("all": every window and every instant in it) full step and 1/2 miss the
    # 25 nrad RPE (paper Fig. 13)
    assert all(c.convention == "all" for c in res.cases)
    assert not rows[(1, 180.0)].rpe_ok and not rows[(2, 180.0)].rpe_ok
    # ... and 1/4 and finer meet it: the reference case as calibrated to this finding
    # (mbs_jitter/data/calibration/paper.json, `mbs-jitter calibrate --paper`)
    assert all(rows[(m, 180.0)].rpe_ok for m in (4, 8, 16, 32, 64))
    assert by["RPE not met at full step and 1/2, met from 1/4 on"]
    # on centred windows (the former default) 1/8 and finer meet it with these assumptions (budget README)
    assert all(max(rows[(m, 180.0)].rpe_max_rad_by_convention["centred"][a] for a in "xy") <= req
               for m in (8, 16, 32, 64))
    # "all" bounds the other conventions on every case and axis (pointing-metrics.md)
    for c in res.cases:
        b = c.rpe_max_rad_by_convention
        assert all(b[conv][a] <= b["all"][a] * (1 + 1e-12) for conv in ("centred", "trailing", "disjoint")
                   for a in "xyz")


def test_halving_the_structure_step_changes_the_rpe_by_under_1_percent(reference):
    _, sc, sadm, aocs, budget = reference
    h = budget.structure_dt_s
    r = [simulate_case(sc, sadm, aocs, budget, mu=4, n_red=180.0, structure_dt_s=s) for s in (h, h / 2)]
    # the convergence criterion on the maximum over 1000 s, and on the RMS and the 99.73rd percentile
    for stat in (lambda c: c.rpe_max_rad["y"], lambda c: c.metrics.rpe.rms_rad()["y"],
                 lambda c: c.metrics.rpe["y"].percentile(99.73)):
        assert stat(r[0]) == pytest.approx(stat(r[1]), rel=0.01)
