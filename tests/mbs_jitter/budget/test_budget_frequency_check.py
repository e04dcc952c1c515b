"""The budget report's frequency-domain part: the loop built once, the torque response's grid, the
harmonics drawn on it, and the frequency check's case, settling, convention and ratio."""

from __future__ import annotations

import types

import numpy as np
import pytest

from mbs_jitter.budget import frequency_check as fc
from mbs_jitter.budget.closed_loop import ByConvention, CaseSummary, PerAxis


def _case(mu: int, n_red: float, rms_y_by_convention: dict[str, float]) -> CaseSummary:
    def axis(y):
        return PerAxis(y / 10, y, y / 100)

    rms = ByConvention.of({c: axis(v) for c, v in rms_y_by_convention.items()})
    return CaseSummary(mu=mu, n_red=n_red, ape_max_rad=axis(1e-6), rpe_max_rad=axis(1e-8), ape_ok=True,
                       rpe_ok=True, rpe_rms_rad=axis(rms_y_by_convention["all"]), complete=True, simulated_s=10.0,
                       wall_s=1.0, convention="all", rpe_max_rad_by_convention=rms, rpe_rms_rad_by_convention=rms)


RMS_Y = {"all": 3e-9, "centred": 1e-9, "trailing": 4e-9, "disjoint": 2e-9}


def test_loop_model_is_the_structure_and_gains_of_the_tables(reference):
    from mbs_jitter.aocs import PDAttitudeControl
    from mbs_jitter.budget.closed_loop import discretise_structure, with_gear_inertia

    scen, sc, sadm, aocs, budget = reference
    model = fc.loop_model(scen, sadm, aocs, budget)
    # the same steps by hand (the budget's J_Gear, structure step and PD design, Eq. 14)
    st = discretise_structure(with_gear_inertia(sc, sadm.j_gear_kg_m2), budget.structure_dt_s)
    kp, kv = PDAttitudeControl.from_config(aocs).gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
    assert model.structure.dt_s == budget.structure_dt_s
    assert model.structure.joints == st.joints
    np.testing.assert_array_equal(model.structure.ad, st.ad)
    np.testing.assert_array_equal(model.structure.bd, st.bd)
    np.testing.assert_array_equal(model.kp, kp)
    np.testing.assert_array_equal(model.kv, kv)


def test_torque_response_grid_and_axes(reference):
    from mbs_jitter.budget.frequency import torque_to_los_response

    scen, _, sadm, aocs, budget = reference
    model = fc.loop_model(scen, sadm, aocs, budget)
    f, mag = fc.torque_response(model)
    # log-spaced from 0.1 to 200 Hz, 1500 points: a constant ratio of 2000 ** (1 / 1499) between neighbours
    assert f.shape == (fc.RESPONSE_POINTS,) == (1500,)
    assert f[0] == pytest.approx(0.1, rel=1e-14) and f[-1] == pytest.approx(200.0, rel=1e-14)
    np.testing.assert_allclose(f[1:] / f[:-1], 2000.0 ** (1.0 / 1499.0), rtol=1e-12)
    assert sorted(mag) == ["x", "y"]
    # the line of sight's axes of the closed loop at two grid points, computed on their own
    direct = torque_to_los_response(model.structure, model.kp, model.kv, f[[0, 1000]])
    for a in "xy":
        np.testing.assert_allclose(mag[a][[0, 1000]], direct[a], rtol=1e-12)


def test_harmonic_lines_choose_the_coarsest_middle_finest_and_the_mirror_case(reference):
    _, _, sadm, _, budget = reference

    def f_mu(mu, n_red):  # reference-case.md: f_mu = mu w_SA N_red / alpha_full
        return mu * abs(sadm.omega_sa_deg_s) * n_red / sadm.alpha_full_deg

    lines = fc.harmonic_lines((16, 1, 64, 2), 180.0, sadm, budget)
    # coarsest 1, the one nearest mu = 4 (2), finest 64 at the main reduction; the mirror case of [budget]
    assert list(lines) == ["mu=1, N_red=180, harmonics 1-8", "mu=2, N_red=180, harmonics 1-6",
                           "mu=64, N_red=180, harmonics 1-4",
                           f"mu={budget.fsm_mu}, N_red={budget.fsm_n_red:g}, harmonics 1-4"]
    for label, (mu, n, k) in zip(lines, ((1, 180.0, 8), (2, 180.0, 6), (64, 180.0, 4),
                                         (budget.fsm_mu, budget.fsm_n_red, 4))):
        base = f_mu(mu, n)
        expected = base * np.arange(1, k + 1)
        expected = expected[expected <= fc.RESPONSE_F_MAX_HZ]
        np.testing.assert_allclose(lines[label], expected, rtol=1e-12)


def test_harmonic_lines_draw_a_case_once(reference):
    _, _, sadm, _, budget = reference
    # one micro-step ratio is the coarsest, middle and finest: its first 8 harmonics, once
    lines = fc.harmonic_lines((budget.fsm_mu,), budget.fsm_n_red, sadm, budget)
    assert list(lines) == [f"mu={budget.fsm_mu}, N_red={budget.fsm_n_red:g}, harmonics 1-8"]


def test_frequency_check_needs_the_stationary_case_at_the_main_reduction(reference):
    _, _, sadm, _, budget = reference
    model = types.SimpleNamespace()  # not used: no SADM run without the case
    assert fc.frequency_check([_case(4, 180.0, RMS_Y)], 180.0, model, sadm, budget) is None
    assert fc.frequency_check([_case(16, 160.0, RMS_Y)], 180.0, model, sadm, budget) is None


@pytest.mark.parametrize("convention, compared", [("all", "disjoint"), ("centred", "centred"),
                                                  ("disjoint", "disjoint")])
def test_frequency_check_compares_like_with_like(monkeypatch, reference, convention, compared):
    import mbs_jitter.budget.frequency as frequency
    import mbs_jitter.sadm.simulate as simulate

    _, _, sadm, _, table = reference
    budget = table.with_updates(convention=convention, settle_s=30.0, duration_s=100.0)
    asked = {}
    t = np.linspace(0.0, 90.0, 901)

    def fake_run(cfg, **kwargs):
        asked["cfg"] = cfg
        return types.SimpleNamespace(time_s=t, signal=lambda name: np.sin(t) if name == "rotor_angle_rad" else None)

    def fake_budget(structure, kp, kv, cfg, t_s, u, *, window_s, convention):
        asked.update(t_s=t_s, window_s=window_s, convention=convention)
        rms = types.SimpleNamespace(rms_exact=lambda: {"x": 0.0, "y": 5e-9, "z": 0.0})
        return types.SimpleNamespace(metrics=types.SimpleNamespace(rpe=rms), assumptions={"record_s": 60.0})

    monkeypatch.setattr(simulate, "simulate_rigid", fake_run)
    monkeypatch.setattr(frequency, "frequency_budget", fake_budget)
    model = fc.LoopModel(structure=None, kp=np.zeros(3), kv=np.zeros(3))
    check = fc.frequency_check([_case(4, 180.0, RMS_Y), _case(16, 180.0, RMS_Y)], 180.0, model, sadm, budget)
    cfg = asked["cfg"]
    # the run: mu = 16 at the main reduction, one wing, the budget's 30 s settling (below the 60 s cap) + 60 s
    assert (cfg.mu, cfg.n_red, cfg.n_wings) == (16, 180.0, 1)
    assert cfg.duration_s == pytest.approx(30.0 + fc.FREQUENCY_CHECK_RECORD_S)
    assert asked["t_s"][0] == pytest.approx(30.0) and asked["window_s"] == budget.window_s
    # "all" has no frequency weighting: its RMS is compared on disjoint windows; others with themselves
    assert asked["convention"] == compared
    assert check.rms_rpe_y_time_domain_rad == RMS_Y[compared]
    assert check.rms_rpe_y_frequency_domain_rad == 5e-9
    assert check.ratio_frequency_to_time == pytest.approx(5e-9 / RMS_Y[compared], rel=1e-15)
    assert f"RMS RPE on {compared} windows" in check.case
    assert check.to_dict()["assumptions"] == {"record_s": 60.0}


def test_frequency_check_caps_the_settling_of_its_run(monkeypatch, reference):
    import mbs_jitter.budget.frequency as frequency
    import mbs_jitter.sadm.simulate as simulate

    _, _, sadm, _, table = reference   # the reference case settles 100 s: the check's run settles 60 s
    assert table.settle_s > fc.FREQUENCY_CHECK_MAX_SETTLE_S
    asked = {}
    t = np.linspace(0.0, 120.0, 1201)

    def fake_run(cfg, **kwargs):
        asked["cfg"] = cfg
        return types.SimpleNamespace(time_s=t, signal=lambda name: np.cos(t))

    def fake_budget(structure, kp, kv, cfg, t_s, u, *, window_s, convention):
        asked["t_s"] = t_s
        rms = types.SimpleNamespace(rms_exact=lambda: {"y": 0.0})
        return types.SimpleNamespace(metrics=types.SimpleNamespace(rpe=rms), assumptions={})

    monkeypatch.setattr(simulate, "simulate_rigid", fake_run)
    monkeypatch.setattr(frequency, "frequency_budget", fake_budget)
    model = fc.LoopModel(structure=None, kp=np.zeros(3), kv=np.zeros(3))
    check = fc.frequency_check([_case(16, 180.0, RMS_Y)], 180.0, model, sadm, table)
    assert asked["cfg"].duration_s == pytest.approx(60.0 + 60.0)
    assert asked["t_s"][0] == pytest.approx(60.0)
    assert check.ratio_frequency_to_time == 0.0
