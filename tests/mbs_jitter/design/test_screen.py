"""The robust screen of one design against the calibration's screen, the mirror's line rejection and the samples."""

import numpy as np
import pytest

from mbs_jitter.config.design import DesignConfig
from mbs_jitter.design.screen import design_sadm, evaluate_design, uncertainty_samples


@pytest.fixture(scope="module")
def reference():
    from mbs_jitter.scenario import load_scenario

    return load_scenario()


@pytest.mark.parametrize("mu", [2, 4, 16])
def test_the_nominal_figure_is_the_calibrations_screen_of_the_same_case(reference, mu):
    # mbs_jitter.budget.screen.screen_rpe called directly on the reference spacecraft (an independent path:
    # the scenario built here, the lines summed by that function)
    from mbs_jitter.budget.screen import drive_model, screen_rpe
    from mbs_jitter.scenario import build_spacecraft

    sadm, _, budget = reference.tables()
    rec = evaluate_design(reference, DesignConfig(), ({},), {"mu": float(mu), "n_red": 180.0})
    want = screen_rpe(drive_model(build_spacecraft(reference), sadm.with_updates(mu=mu)), sadm.with_updates(mu=mu),
                      mu, 180.0, budget.window_s)
    assert rec["nominal_rpe_rad"] == pytest.approx(max(want.values()), rel=1e-12)
    assert rec["rpe_margin"] == pytest.approx(budget.rpe_requirement_rad / max(want.values()) - 1.0, rel=1e-12)


def test_the_robust_figure_is_the_worst_of_the_samples_and_the_verdicts_follow_the_margins(reference):
    samples = uncertainty_samples(reference, 4, 1)
    rec = evaluate_design(reference, DesignConfig(), samples, {"mu": 4.0})
    per = [evaluate_design(reference, DesignConfig(), (s,), {"mu": 4.0})["rpe_rad"] for s in samples]
    assert rec["rpe_rad"] == pytest.approx(max(per), rel=1e-12)
    assert rec["worst_sample"] == int(np.argmax(per))
    assert rec["nominal_rpe_rad"] == pytest.approx(per[0], rel=1e-12)
    # the margin asked: met at 0 (margin +0.44 on the reference drive), missed at 1
    assert rec["feasible"] and rec["violation"]["rpe"] < 0
    strict = evaluate_design(reference, DesignConfig(rpe_margin=1.0), samples, {"mu": 4.0})
    assert not strict["feasible"] and strict["violation"]["rpe"] == pytest.approx(1.0 - rec["rpe_margin"], rel=1e-12)


def test_the_uncertainty_samples_are_the_nominal_case_and_the_box(reference):
    s = uncertainty_samples(reference, 8, 3)
    assert s[0] == {} and len(s) == 9
    for v in s[1:]:   # the reference [uncertainty]: +-20 % on both wings' frequencies (shared), a synchronised tilt
        assert 0.8 <= v["appendages.north_wing.frequency_scale"] <= 1.2
        assert v["appendages.north_wing.frequency_scale"] == v["appendages.south_wing.frequency_scale"]
        assert 0.0 <= v["tilt_deg"] <= 360.0
    assert uncertainty_samples(reference, 8, 3) == s
    assert uncertainty_samples(reference, 0, 3) == ({},)


def test_the_mirror_multiplies_each_line_by_what_its_loop_leaves(reference):
    # the lines, the weights and the loop's residual ratios computed here (fsm.design.line_rejection) and summed
    from mbs_jitter.budget.screen import command_lines, drive_model, drive_response, rpe_all_weight
    from mbs_jitter.fsm.design import line_rejection, synthesize_pi
    from mbs_jitter.fsm.loop import CcdParameters
    from mbs_jitter.fsm.model import identified_parameters
    from mbs_jitter.scenario import build_spacecraft

    sadm, _, budget = reference.tables()
    params = {"mu": 8.0, "mirror": 1.0, "fsm_delay_ms": 1.0, "fsm_frame_rate_hz": 200.0}
    rec = evaluate_design(reference, DesignConfig(), ({},), params)
    d = design_sadm(sadm, params)
    f, a = command_lines(d, 8, d.n_red)
    h = np.abs(drive_response(drive_model(build_spacecraft(reference), d), f))
    pi = synthesize_pi(identified_parameters(), CcdParameters(1e-3, 200.0, budget.fsm_camera,
                                                              budget.fsm_exposure_fraction))
    r = np.array([row["residual_ratio"] for row in line_rejection(pi, list(f))])
    want = np.max((a * rpe_all_weight(f, budget.window_s) * r) @ h)
    assert rec["rpe_rad"] == pytest.approx(want, rel=1e-10)
    assert rec["mirror"] == 1
    without = evaluate_design(reference, DesignConfig(), ({},), {"mu": 8.0})
    assert without["mirror"] == 0 and without["rpe_rad"] != rec["rpe_rad"]


def test_a_point_the_drive_refuses_raises_its_error(reference):
    from mbs_jitter.config.sadm import SadmConfigError

    with pytest.raises(SadmConfigError):
        evaluate_design(reference, DesignConfig(), ({},), {"alpha_full_deg": 0.7})
