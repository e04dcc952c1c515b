"""Sample plans and summary statistics against hand computation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mbs_jitter.config.campaign import CampaignConfig
from mbs_jitter.campaign.plan import plan_values, sample_values, unit_plan
from mbs_jitter.campaign.summary import spearman_ranking, summarise, wilson_interval


@given(n=st.integers(1, 40), d=st.integers(1, 4), seed=st.integers(0, 2**31))
@settings(max_examples=25, deadline=None)
def test_lhs_reproduces_and_stratifies(n, d, seed):
    u = unit_plan("lhs", n, d, seed)
    np.testing.assert_array_equal(u, unit_plan("lhs", n, d, seed))  # same seed, same plan
    # Latin hypercube (McKay, Beckman & Conover 1979): exactly one point in each of the n strata of every axis
    for j in range(d):
        np.testing.assert_array_equal(np.sort(np.floor(u[:, j] * n).astype(int)), np.arange(n))


def test_random_plan_reproduces_and_seeds_differ():
    a, b, c = unit_plan("random", 50, 3, 1), unit_plan("random", 50, 3, 1), unit_plan("random", 50, 3, 2)
    np.testing.assert_array_equal(a, b)
    assert np.max(np.abs(a - c)) > 0.1
    np.testing.assert_array_equal(a, np.random.default_rng(1).random((50, 3)))  # numpy's seeded generator


def test_grid_is_the_cell_centres():
    u = unit_plan("grid", 9, 2, 0)
    # k = 3 levels per axis, centres (j + 0.5) / 3, lexicographic order
    c = (np.arange(3) + 0.5) / 3
    expected = np.array([[a, b] for a in c for b in c])
    np.testing.assert_allclose(u, expected, rtol=0, atol=1e-15)


def test_values_map_the_distributions():
    cfg = CampaignConfig.model_validate({"parameters": {
        "tilt_deg": {"low": 10.0, "high": 30.0},
        "hub.inertia_scale": {"mean": 1.0, "std": 0.05},
        "sadm.mu": {"values": [4, 8, 16]}}, "samples": 300, "plan": "lhs", "seed": 3})
    v = plan_values(cfg)  # columns in sorted name order: hub.inertia_scale, sadm.mu, tilt_deg
    assert v.shape == (300, 3)
    assert 10.0 <= v[:, 2].min() and v[:, 2].max() <= 30.0
    # LHS of a uniform: the sample mean is within 1/n of the true mean (20) times the range
    assert abs(v[:, 2].mean() - 20.0) < 20.0 / 300 + 1e-12
    assert abs(v[:, 0].mean() - 1.0) < 0.01 and abs(v[:, 0].std() - 0.05) < 0.005
    counts = {m: int(np.sum(v[:, 1] == m)) for m in (4.0, 8.0, 16.0)}
    assert counts == {4.0: 100, 8.0: 100, 16.0: 100}  # LHS strata map onto the three equal cells
    assert sample_values(cfg, 17) == pytest.approx(dict(zip(["hub.inertia_scale", "sadm.mu", "tilt_deg"], v[17])),
                                                   rel=0, abs=0)
    with pytest.raises(ValueError, match="outside"):
        sample_values(cfg, 300)


# Newcombe (1998), "Two-sided confidence intervals for the single proportion", Stat. Med. 17:857,
# Table I, method 3 (Wilson score, no continuity correction), 95 %.
@pytest.mark.parametrize("k,n,lo,hi", [(81, 263, 0.2553, 0.3662), (15, 148, 0.0624, 0.1605),
                                       (0, 20, 0.0, 0.1611), (1, 29, 0.0061, 0.1718)])
def test_wilson_interval_against_published_values(k, n, lo, hi):
    a, b = wilson_interval(k, n, 0.95)
    assert a == pytest.approx(lo, rel=0, abs=6e-5)
    assert b == pytest.approx(hi, rel=0, abs=6e-5)


def test_wilson_interval_hand_computation_and_errors():
    # 8 of 10 at 95 %, z = 1.959964: (0.8 + z^2/20 -+ z sqrt(0.016 + z^2/400)) / (1 + z^2/10)
    z = 1.959963984540054
    c = (0.8 + z * z / 20) / (1 + z * z / 10)
    h = z * math.sqrt(0.8 * 0.2 / 10 + z * z / 400) / (1 + z * z / 10)
    assert wilson_interval(8, 10) == pytest.approx((c - h, c + h), rel=1e-12, abs=0)
    with pytest.raises(ValueError, match="successes"):
        wilson_interval(11, 10)
    with pytest.raises(ValueError, match="confidence"):
        wilson_interval(1, 10, 1.5)


def test_wilson_interval_covers_the_true_value_on_a_synthetic_case():
    rng = np.random.default_rng(11)
    p_true, n, trials = 0.3, 100, 400
    hits = 0
    for _ in range(trials):
        lo, hi = wilson_interval(int(rng.binomial(n, p_true)), n, 0.95)
        hits += lo <= p_true <= hi
    # nominal 95 %; the binomial standard error of the coverage over 400 trials is about 1.1 %
    assert 0.92 <= hits / trials <= 0.98


def _records():
    recs = []
    for i, (t, r_y) in enumerate([(10.0, 5e-9), (20.0, 30e-9), (30.0, 12e-9), (40.0, 40e-9), (50.0, 20e-9)]):
        recs.append({"index": i, "status": "ok", "parameters": {"tilt_deg": t, "noise": float((-1) ** i)},
                     "rpe_rad": {"x": r_y / 10, "y": r_y, "z": 0.0}, "ape_rad": {"x": 1e-6, "y": 2e-6 * i, "z": 0.0}})
    recs.append({"index": 5, "status": "failed", "error": "RuntimeError: x"})
    return recs


def test_summary_against_hand_computation():
    s = summarise(_records(), ["noise", "tilt_deg"], {"ape_rad": 180e-6, "rpe_rad": 25e-9}, n_samples=6, n_worst=2)
    assert (s.n_samples, s.n_done, s.n_ok, s.n_failed) == (6, 6, 5, 1)
    assert [f.to_dict() for f in s.failed] == [{"index": 5, "error": "RuntimeError: x"}]
    # RPE y values 5, 30, 12, 40, 20 nrad: median 20, max 40, mean 21.4 (hand computation)
    y = s.metrics.rpe_rad.y
    assert y.p50 == pytest.approx(20e-9, rel=1e-12) and y.p100 == pytest.approx(40e-9, rel=1e-12)
    assert y.mean == pytest.approx(21.4e-9, rel=1e-12)
    # 3 of 5 samples meet 25 nrad; the APE all meet
    p = s.prob_rpe_ok
    assert (p.met, p.of) == (3, 5) and p.estimate == pytest.approx(0.6, rel=0, abs=1e-15)
    assert list(p.interval) == pytest.approx(list(wilson_interval(3, 5)), rel=1e-12)
    assert s.prob_ape_ok.estimate == pytest.approx(1.0, rel=0, abs=0)
    assert [w.index for w in s.worst] == [3, 1]  # 40 then 30 nrad
    # Spearman of tilt (ranks 1..5) with RPE (ranks 1, 4, 2, 5, 3), d^2 = 0, 4, 1, 1, 4:
    # 1 - 6 sum d^2 / (n (n^2 - 1)) = 1 - 6*10/120 = 0.5
    sens = {d.parameter: d.spearman_rho for d in s.sensitivity}
    assert sens["tilt_deg"] == pytest.approx(0.5, rel=1e-12)
    # "noise" (+1, -1, +1, -1, +1; tied ranks 4, 1.5, ...): Pearson of the ranks = -7.5 / sqrt(7.5 * 10) = -sqrt(3)/2
    assert sens["noise"] == pytest.approx(-math.sqrt(3) / 2, rel=1e-12)
    assert [d.parameter for d in s.sensitivity] == ["noise", "tilt_deg"]  # by decreasing |rho|
    # the JSON keeps the keys of the --json output and summary.json
    d = s.to_dict()
    assert d["metrics"]["rpe_rad"]["y"]["p50"] == pytest.approx(20e-9, rel=1e-12)
    assert d["prob_rpe_ok"]["interval"] == pytest.approx(list(wilson_interval(3, 5)), rel=1e-12)
    assert d["worst"][0]["rpe_rad"] == {"x": 40e-9 / 10, "y": 40e-9, "z": 0.0} and d["failed"][0]["index"] == 5


def test_summary_of_failed_samples_only():
    s = summarise([{"index": 0, "status": "failed", "error": "E: x"}], ["tilt_deg"],
                  {"ape_rad": 1.0, "rpe_rad": 1.0}, n_samples=1)
    assert (s.n_ok, s.n_failed, s.metrics, s.prob_rpe_ok, s.worst) == (0, 1, None, None, ())
    assert s.to_dict()["metrics"] == {}


def test_spearman_constant_parameter_has_no_rho():
    out = spearman_ranking(np.array([[1.0, 0.0], [1.0, 1.0], [1.0, 2.0]]), ["const", "lin"], np.array([3.0, 2.0, 1.0]))
    assert out[0]["parameter"] == "lin" and out[0]["spearman_rho"] == pytest.approx(-1.0, rel=1e-12)
    assert out[1]["spearman_rho"] is None


def test_plots_return_figures_with_the_data():
    from mbs_jitter.campaign.plots import plot_histograms, plot_rpe_scatter

    recs = _records()
    fig = plot_histograms(recs, {"ape_rad": 180e-6, "rpe_rad": 25e-9})
    assert len(fig.axes) == 6 and fig.axes[4].get_xlabel() == "RPE y [nrad]"
    sc = plot_rpe_scatter(recs, "tilt_deg", 25e-9)
    offsets = sc.axes[0].collections[0].get_offsets()
    np.testing.assert_allclose(offsets[:, 1], [5.0, 30.0, 12.0, 40.0, 20.0], rtol=1e-12, atol=0)  # nrad, ok samples only
    assert sc.axes[0].get_xlabel() == "tilt_deg"


def test_truncated_normal_and_shared_quantiles():
    from scipy.stats import truncnorm

    cfg = CampaignConfig.model_validate({"parameters": {
        "appendages.north_wing.frequency_scale": {"distribution": "truncated_normal", "mean": 1.0, "std": 0.1,
                                                  "low": 0.9, "high": 1.2, "shared": "wings"},
        "appendages.south_wing.frequency_scale": {"low": 0.8, "high": 1.2, "shared": "wings"},
        "tilt_deg": {"low": 0.0, "high": 90.0}}, "samples": 400, "plan": "lhs", "seed": 4})
    from mbs_jitter.campaign.plan import plan_columns

    assert plan_columns(cfg) == ("tilt_deg", "wings")  # one axis for the two wings
    v = plan_values(cfg)  # columns: north, south, tilt
    assert 0.9 <= v[:, 0].min() and v[:, 0].max() <= 1.2
    # the same quantile: the south wing's uniform value maps back to the north wing's truncated normal one
    u = (v[:, 1] - 0.8) / 0.4
    np.testing.assert_allclose(v[:, 0], truncnorm.ppf(u, -1.0, 2.0, loc=1.0, scale=0.1), rtol=1e-10, atol=0)
    # mean of N(1, 0.1) truncated to [-1, 2] sigma (scipy's truncnorm.mean), LHS within a few 1e-3
    assert v[:, 0].mean() == pytest.approx(truncnorm.mean(-1.0, 2.0, loc=1.0, scale=0.1), abs=3e-3)
    assert np.corrcoef(v[:, 0], v[:, 2])[0, 1] == pytest.approx(0.0, abs=0.15)  # tilt independent


def test_check_indices_take_the_worst_and_the_borderline():
    from mbs_jitter.campaign.screen import check_indices
    from mbs_jitter.results import Requirements

    req = Requirements(1.0, 1.0)
    rpe = [100.0, 50.0, 2.0, 0.5, 0.34, 0.01, 1.5, 0.2]  # borderline: within a factor 3 of 1
    recs = [{"status": "ok", "index": i, "rpe_rad": {"x": r, "y": 0.0, "z": 0.0},
             "ape_rad": {"x": 1e-3, "y": 0.0, "z": 0.0}} for i, r in enumerate(rpe)]
    recs.append({"status": "failed", "index": 8})
    assert check_indices(recs, req, 2) == (0, 2)  # the worst, then the top of the borderline band (2.0 .. 0.34)
    assert check_indices(recs, req, 4) == (0, 1, 2, 4)  # 2 worst, the borderline band's two ends
    assert check_indices(recs, req, 20) == tuple(range(8))  # everything ok, never a failed sample
    assert check_indices(recs, req, 0) == ()


def test_samples_needed_for_an_interval_width():
    from mbs_jitter.campaign.summary import samples_for_width, wilson_width

    n = samples_for_width(0.5, 0.1)
    assert wilson_width(0.5, n) <= 0.1 < wilson_width(0.5, n - 1)  # the fewest
    # the normal approximation's n = z^2 p (1 - p) / (w / 2)^2 = 384.1 at p = 0.5, w = 0.1; Wilson's is close
    assert 380 <= n <= 390
    lo, hi = wilson_interval(round(0.5 * n), n)
    assert hi - lo == pytest.approx(wilson_width(round(0.5 * n) / n, n), rel=1e-12, abs=0)
    assert samples_for_width(0.9, 0.1) < n  # a proportion near 1 needs fewer samples
    with pytest.raises(ValueError, match="width"):
        samples_for_width(0.5, 0.0)


def test_bootstrap_spearman_interval():
    from mbs_jitter.campaign.summary import bootstrap_spearman

    rng = np.random.default_rng(7)
    x = rng.random(200)
    assert bootstrap_spearman(x, x ** 3) == pytest.approx((1.0, 1.0), rel=0, abs=1e-12)  # monotone: rho = 1 always
    lo, hi = bootstrap_spearman(x, rng.random(200))
    # independent: rho's standard error about 1.03 / sqrt(n - 3) (Fieller, Hartley and Pearson 1957), so the
    # 95 % interval holds 0 and is about 2 x 1.96 x 0.0734 = 0.29 wide
    assert lo < 0.0 < hi and (hi - lo) == pytest.approx(0.29, rel=0.25)
    assert bootstrap_spearman(x[:2], x[:2]) is None
    y = rng.random(200)
    assert bootstrap_spearman(x, y) == bootstrap_spearman(x, y)  # seeded: reproducible


def test_summary_carries_the_interval_and_samples_needed():
    recs = [{"status": "ok", "index": i, "parameters": {"a": float(i)},
             "rpe_rad": {"x": 1e-9 * (i + 1), "y": 0.0, "z": 0.0}, "ape_rad": {"x": 0.0, "y": 0.0, "z": 0.0}}
            for i in range(20)]
    s = summarise(recs, ["a"], {"ape_rad": 1.0, "rpe_rad": 10.5e-9}, n_samples=20, interval_width=0.2)
    p = s.prob_rpe_ok
    assert (p.met, p.of, p.target_width) == (10, 20, 0.2)
    from mbs_jitter.campaign.summary import samples_for_width

    assert p.samples_needed == samples_for_width(0.5, 0.2)
    (sens,) = s.sensitivity
    assert sens.spearman_rho == pytest.approx(1.0, rel=0, abs=1e-12) and sens.interval == pytest.approx((1.0, 1.0))
    assert sens.n_bootstrap == 1000
