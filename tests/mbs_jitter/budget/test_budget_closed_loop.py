"""Short closed-loop runs of the budget (20-40 s): kinematics, interruption, convergence, trends."""

from __future__ import annotations

import numpy as np
import pytest

from mbs_jitter.budget.closed_loop import CHUNK_S, BudgetInputError, simulate_case


@pytest.fixture(scope="module")
def short_case(reference):
    _, sc, sadm, aocs, budget = reference
    b = budget.with_updates(settle_s=10.0)
    return simulate_case(sc, sadm, aocs, b, mu=16, n_red=180.0, duration_s=30.0)


def test_joints_follow_the_commanded_speed(short_case, reference):
    _, _, sadm, _, _ = reference
    c = short_case
    names = list(c.output_names)
    t_end = c.t_store_s[-1]
    # Table 1: w_SA = 0.0042 deg/s; one driver, both wings the same way about y_b (south axis is -y_b);
    # the joint lags the motor by the gearbox spring's wind-up that holds the gear friction,
    # (B_stGear + B_dynGear w) / K_Gear (2e-4 rad with the reference case's K_Gear = 1e3 N m/rad)
    w = np.deg2rad(sadm.omega_sa_deg_s)
    expected = w * t_end - (sadm.b_st_gear_N_m + sadm.b_dyn_gear_N_m_s_per_rad * w) / sadm.k_gear_N_m_per_rad
    th_n = c.outputs[-1, names.index("theta_north_wing")]
    th_s = c.outputs[-1, names.index("theta_south_wing")]
    assert th_n == pytest.approx(expected, rel=0.03)
    assert th_s == pytest.approx(-expected, rel=0.03)


def test_wheel_torque_respects_the_saturation(short_case, reference):
    _, _, _, aocs, _ = reference
    tw = short_case.input_means[:, :3]
    assert np.max(np.abs(tw)) <= aocs.torque_limit_N_m * (1 + 1e-12)


def test_y_is_the_worst_axis_and_the_result_is_labelled(short_case):
    rpe = short_case.rpe_max_rad
    # paper section 3: the SADM axis y is the worst axis
    assert rpe["y"] > 10.0 * rpe["x"] and rpe["y"] > 10.0 * rpe["z"]
    row = short_case.summary()
    assert set(row.to_dict()) >= {"mu", "n_red", "ape_max_rad", "rpe_max_rad", "ape_ok", "rpe_ok"}
    assert row.rpe_ok == (max(rpe["x"], rpe["y"]) <= 25e-9)
    assert row.rpe_max_rad.y == pytest.approx(rpe["y"], rel=1e-15)
    assert "structure_dt_s" in short_case.assumptions and short_case.complete
    with pytest.raises(TypeError):
        short_case.assumptions["x"] = 1  # read-only


def test_interrupted_run_is_the_prefix_of_the_full_run(reference, short_case):
    _, sc, sadm, aocs, budget = reference
    b = budget.with_updates(settle_s=1.0)
    calls = []
    part = simulate_case(sc, sadm, aocs, b, mu=16, n_red=180.0, duration_s=30.0,
                         progress=calls.append, stop=lambda: True)
    assert not part.complete
    assert part.t_s[-1] == pytest.approx(CHUNK_S, rel=1e-12)
    assert calls == [pytest.approx(CHUNK_S, rel=1e-12)]
    n = part.att_rad.shape[0]
    # the compiled loop split into calls gives the same numbers as one run (deterministic kernel)
    np.testing.assert_array_equal(part.att_rad, short_case.att_rad[:n])


def test_rpe_falls_with_the_micro_step_ratio(reference, short_case):
    _, sc, sadm, aocs, budget = reference
    b = budget.with_updates(settle_s=10.0)
    full = simulate_case(sc, sadm, aocs, b, mu=1, n_red=180.0, duration_s=30.0)
    # paper Fig. 13: full step far worse than 1/16
    assert full.rpe_max_rad["y"] > 5.0 * short_case.rpe_max_rad["y"]
    assert not full.ok("rpe") and full.ok("ape")


def test_halving_the_structure_step_changes_the_rms_rpe_by_under_1_percent(reference):
    _, sc, sadm, aocs, budget = reference
    b = budget.with_updates(settle_s=10.0)
    h = budget.structure_dt_s
    # mu = 16: at mu = 64 the 15 s maximum is one peak, whose value moved by 1.5 % between two
    # meshings of the same wings (equal frequencies to 6 digits); at mu = 16 it is a steady line
    r = [simulate_case(sc, sadm, aocs, b, mu=16, n_red=180.0, duration_s=25.0, structure_dt_s=s) for s in (h, h / 2)]
    # the convergence criterion on the default step (the 1000 s mu = 4 case in the slow test)
    for stat in (lambda c: c.metrics.rpe.rms_rad()["y"], lambda c: c.rpe_max_rad["y"]):
        assert stat(r[0]) == pytest.approx(stat(r[1]), rel=0.01)


def test_bad_case_inputs_are_refused(reference):
    _, sc, sadm, aocs, budget = reference
    with pytest.raises(BudgetInputError, match="duration_s"):
        simulate_case(sc, sadm, aocs, budget, mu=4, n_red=180.0, duration_s=50.0)
    with pytest.raises(BudgetInputError, match="mu"):
        simulate_case(sc, sadm, aocs, budget.with_updates(settle_s=1.0), mu=0, n_red=180.0, duration_s=5.0)
    with pytest.raises(BudgetInputError, match="multiple"):
        simulate_case(sc, sadm, aocs, budget.with_updates(settle_s=1.0), mu=4, n_red=180.0, duration_s=5.0,
                      structure_dt_s=1.5e-5)


def test_metrics_come_from_every_structure_step_under_every_convention(short_case, reference):
    # issue 21: a 100 ms window holds 500 samples at the 0.2 ms structure step and 10 at the 10 ms storage
    # step; the metrics use the structure-rate attitude, decimated only for storage.
    _, _, _, _, budget = reference
    c = short_case
    a = c.metrics.assumptions
    assert a.dt_s == pytest.approx(budget.structure_dt_s, rel=1e-9)
    assert a.convention == budget.convention == "all"
    assert a.n_samples == pytest.approx((30.0 - 10.0) / budget.structure_dt_s + 1, abs=1)
    assert c.t_s.size - 1 == round(30.0 / budget.structure_dt_s)
    assert c.assumptions["metrics_record"].startswith(f"attitude at every structure step ({budget.structure_dt_s:g} s)")
    # the by-convention RPE is that of pointing_metrics on the same record, "all" the largest on every axis
    from mbs_jitter.pointing import CONVENTIONS, pointing_metrics

    row = c.summary()
    assert row.convention == "all" and row.rpe_max_rad_by_convention is not None
    for conv in CONVENTIONS:
        ref = pointing_metrics(c.t_s, c.att_rad, window_s=a.window_s, settle_s=a.settle_s, convention=conv)
        for ax in "xyz":
            assert row.rpe_max_rad_by_convention[conv][ax] == pytest.approx(ref.rpe.max_rad()[ax], rel=1e-12)
            assert row.rpe_rms_rad_by_convention[conv][ax] == pytest.approx(ref.rpe.rms_rad()[ax], rel=1e-9)
            assert row.rpe_max_rad_by_convention[conv][ax] <= row.rpe_max_rad_by_convention["all"][ax] * (1 + 1e-12)
    assert row.rpe_max_rad.to_dict() == row.rpe_max_rad_by_convention["all"].to_dict()
    assert row.rpe_max_rad_by_convention.decides() == "all"
    # the histories per convention carry the same maxima
    hs = c.convention_histories(("y",))
    assert set(hs) == set(CONVENTIONS)
    for conv, h in hs.items():
        assert np.max(np.abs(h.rpe_rad[:, 0])) == pytest.approx(row.rpe_max_rad_by_convention[conv].y, rel=1e-12)
    with pytest.raises(BudgetInputError, match="axes"):
        c.convention_histories(("q",))


def test_convention_figures(short_case):
    # the figures the demo calls: Fig. 13 in the paper's layout, the conventions side by side
    from mbs_jitter.budget import plots

    row = short_case.summary()
    f13 = plots.figure13_paper([row], 180e-6, 25e-9)
    assert len(f13.axes) == 6 and "'all' windows" in f13._suptitle.get_text()
    bar = plots.conventions_bar_figure(row, 25e-9)
    heights = sorted(p.get_height() for p in bar.axes[0].patches)
    expected = sorted(max(row.rpe_max_rad_by_convention[c][a], 1e-16) * 1e9
                      for c in ("all", "centred", "trailing", "disjoint") for a in "xyz")
    np.testing.assert_allclose(heights, expected, rtol=1e-12)
    hist = plots.conventions_histories_figure(short_case.convention_histories(("x", "y")), 25e-9)
    assert len(hist.axes) == 4
    import dataclasses

    with pytest.raises(ValueError, match="per convention"):
        plots.conventions_bar_figure(dataclasses.replace(row, rpe_max_rad_by_convention=None), 25e-9)


def test_compiled_loop_advances_the_steppers_own_record():
    # The closed-loop kernel takes SadmStepper.kernel_args() whole (one CosimKernelArgs record, no copy):
    # it must advance the stepper's own arrays. Reference: the same loop in Python, one drive on a rigid
    # inertia J on a fixed hub (x = [theta, thetad]; its exact zero-order hold over H,
    # theta += H thetad + H^2 Cm / (2 J), thetad += H Cm / J, with the step's mean torque Cm), driven by
    # SadmStepper.advance on a second stepper with the "local" scheme, J_loc = J and no rest torque (the
    # compiled loop's rest torque is zero here: no joint-acceleration row of the state, D_ii = 1 / J).
    from mbs_jitter._kernels import sadm as K
    from mbs_jitter._kernels.closed_loop import ControlArrays, OutputArrays, run_closed_loop, structure_arrays
    from mbs_jitter.config.sadm import SadmConfig
    from mbs_jitter.sadm.cosim import SadmStepper

    cfg = SadmConfig(mu=4, n_wings=1)
    h, n = 1e-3, 1500
    j = cfg.j_load_kg_m2
    ad = np.array([[1.0, h], [0.0, 1.0]])
    bd = np.zeros((2, 4))
    bd[:, 3] = [0.5 * h * h / j, h / j]
    c_out = np.zeros((8, 2))
    c_out[6, 0] = c_out[7, 1] = 1.0
    d_dd = np.zeros((1, 4))
    d_dd[0, 3] = 1.0 / j
    structure = structure_arrays(np.array([0, 2], np.int64), ad[None], bd, c_out, np.zeros((1, 2)), d_dd,
                                 np.zeros((1, 2)), np.zeros((1, 4)), np.array([j]), np.array([1.0]),
                                 np.array([[0.0, 0.0, 1.0]]))
    control = ControlArrays(np.zeros(3), np.zeros(3), 1.0, np.zeros(3), 1)
    stepper = SadmStepper(cfg, h, "local", j)
    record = stepper.kernel_args()
    assert isinstance(record, K.CosimKernelArgs)
    x, carry = np.zeros(2), np.zeros(7)
    out = OutputArrays(np.zeros((n + 1, 3)), np.zeros((n + 1, 8)), np.zeros((n, 7)), np.zeros(1, np.int64))
    assert run_closed_loop(structure, control, record, x, carry, record.step0, n, 1, out) == K.ST_OK

    ref = SadmStepper(cfg, h, "local", j)
    xr = np.zeros(2)
    cm, theta = np.zeros(n), np.zeros(n + 1)
    b0, b1 = bd[0, 3], bd[1, 3]
    for k in range(n):
        cm[k] = ref.advance(xr[0], xr[1], rest_torque_N_m=0.0).torque_mean_N_m[0]
        xr = np.array([xr[0] + h * xr[1] + b0 * cm[k], xr[1] + b1 * cm[k]])  # the kernel's order of the sums
        theta[k + 1] = xr[0]
    # the same arithmetic on the same arrays: equal to the last bit (the switched drive would amplify any
    # rounding difference over the run)
    np.testing.assert_array_equal(out.store_u[:, 6], cm)
    np.testing.assert_array_equal(x, xr)
    np.testing.assert_array_equal(out.store_y[:, 6], theta)
    # the stepper's own state and energies moved with the compiled run, as the reference stepper's did
    np.testing.assert_array_equal(stepper.snapshot().state, ref.snapshot().state)
    for name, e in ref.energies_J().items():
        np.testing.assert_array_equal(stepper.energies_J()[name], e, err_msg=name)
    assert abs(xr[0]) > 5e-5 and np.max(np.abs(cm)) > 1e-3  # the drive did turn the load
