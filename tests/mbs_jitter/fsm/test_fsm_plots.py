"""Tests of the mirror-loop figures (data in, Figure out, nothing shown)."""

from __future__ import annotations


import numpy as np
import pytest

from mbs_jitter.fsm.design import open_loop_frequency_response, synthesize_pi
from mbs_jitter.fsm.loop import CcdParameters, simulate_fsm_loop
from mbs_jitter.fsm.model import FsmParameterError, identified_parameters
from mbs_jitter.fsm.plots import bode_nichols_figure, envelope, fig17_figure, los_correction_figure


def test_bode_nichols_marks_the_margins():
    d = synthesize_pi(identified_parameters(), CcdParameters(10e-3, model="paper-lowpass"), omega_z_rad_s=[30.0, 60.0, 120.0])
    fig = bode_nichols_figure([open_loop_frequency_response(d)])
    ax_mag, ax_ph, ax_n = fig.axes
    assert "PM" in ax_mag.get_legend().get_texts()[0].get_text()
    # the gain-margin marker sits at -GM dB on the magnitude plot, at the phase crossover (Hz)
    marker = [ln for ln in ax_mag.get_lines() if ln.get_marker() == "s"][0]
    assert marker.get_xdata()[0] == pytest.approx(d.margins.phase_crossover_rad_s / (2 * np.pi), rel=1e-12)
    assert marker.get_ydata()[0] == pytest.approx(-d.margins.gm_db, rel=1e-12)
    with pytest.raises(FsmParameterError, match="at least one"):
        bode_nichols_figure([])


def test_los_correction_figure_one_panel_per_axis():
    d = synthesize_pi(identified_parameters(), CcdParameters(10e-3, model="paper-lowpass"), omega_z_rad_s=[60.0])
    t = np.arange(0.0, 1.0, 1e-3)
    res = simulate_fsm_loop(d.loop, t, np.column_stack([np.sin(t), np.cos(t)]) * 1e-6, switch_on_s=0.5)
    fig = los_correction_figure(res)
    assert len(fig.axes) == 2
    np.testing.assert_allclose(fig.axes[0].get_lines()[1].get_ydata(), 1e6 * res.los_rad[:, 0], rtol=1e-12)


def _loop_result(model: str = "paper-lowpass"):
    d = synthesize_pi(identified_parameters(), CcdParameters(10e-3, model=model), omega_z_rad_s=[60.0])
    t = np.arange(0.0, 1.0, 1e-3)
    return simulate_fsm_loop(d.loop, t, np.column_stack([np.sin(t), np.cos(t)]) * 1e-6, switch_on_s=0.5)


def test_loop_result_plot_draws_both_lines_of_sight():
    from matplotlib.figure import Figure

    res = _loop_result()
    fig = res.plot()
    assert isinstance(fig, Figure) and type(fig.canvas).__name__ == "FigureCanvasBase"  # nothing shown
    assert len(fig.axes) == len(res.axes) == 2
    for j, ax in enumerate(fig.axes):
        open_line, corrected = ax.get_lines()[:2]
        np.testing.assert_array_equal(open_line.get_xdata(), res.t_s)
        np.testing.assert_array_equal(open_line.get_ydata(), 1e6 * res.los_open_rad[:, j])
        np.testing.assert_array_equal(corrected.get_ydata(), 1e6 * res.los_rad[:, j])
        assert ax.get_ylabel() == f"LOS {res.axes[j]} (urad)"


@pytest.mark.parametrize("model", ["paper-lowpass", "sampled"])
def test_loop_result_dataset_holds_the_histories_with_units(model):
    import json

    res = _loop_result(model)
    ds = res.to_dataset()
    assert list(ds["axis"].values) == list(res.axes)
    np.testing.assert_array_equal(ds["time"].values, res.t_s)
    for name, unit in (("los_open_rad", "rad"), ("los_rad", "rad"), ("mirror_angle_rad", "rad"), ("voltage_V", "V")):
        np.testing.assert_array_equal(ds[name].values, getattr(res, name))
        assert ds[name].attrs["units"] == unit
    assert ("measured_rad" in ds) == (res.measured_rad is not None) == (model == "sampled")
    if res.measured_rad is not None:
        np.testing.assert_array_equal(ds["measured_rad"].values, res.measured_rad)  # NaN where no frame: equal
    assert ds.attrs["switch_on_s"] == res.switch_on_s and ds.attrs["delay_steps"] == res.delay_steps
    assert json.loads(ds.attrs["assumptions_json"]) == json.loads(json.dumps(dict(res.assumptions), default=str))


def test_envelope_keeps_every_blocks_peak():
    t = np.arange(10.0)
    v = np.array([[1.0, -5.0], [-3.0, 0.0], [2.0, 1.0], [0.0, 4.0], [9.0, 0.0], [0.0, -7.0],
                  [0.0, 0.0], [-8.0, 1.0], [1.0, 1.0], [0.0, 0.0]])
    tt, vv = envelope(t, v, max_points=5)  # blocks of two samples
    np.testing.assert_array_equal(vv, [[-3.0, -5.0], [2.0, 4.0], [9.0, -7.0], [-8.0, 1.0], [1.0, 1.0]])
    np.testing.assert_array_equal(tt[:, 0], [1.0, 2.0, 4.0, 7.0, 8.0])


def test_fig17_layout_nominal_and_per_delay():
    # paper Fig. 17: APE and RPE about x and y, the mirror off and one curve per CCD delay, switch-on marked
    from mbs_jitter.fsm.correction import correct_line_of_sight

    dt = 1e-3
    t = dt * np.arange(int(16.0 / dt) + 1)
    att = np.column_stack([1e-7 * np.sin(2 * np.pi * 0.5 * t), 5e-8 * np.sin(2 * np.pi * 3.1 * t), 0 * t])
    corr = correct_line_of_sight(t, att, [1e-3, 20e-3], ape_requirement_rad=1e-6, rpe_requirement_rad=25e-9,
                                 switch_on_s=4.0, loop_settle_s=2.0, frame_rate_hz=100.0)
    fig = fig17_figure(corr, window_s=0.1, convention="all", ape_requirement_rad=1e-6, rpe_requirement_rad=25e-9)
    axs = fig.axes
    assert len(axs) == 4
    assert [a.get_title() for a in axs[:2]] == ["APE about x", "APE about y"]
    assert axs[2].get_title().startswith("RPE about x") and axs[3].get_title().startswith("RPE about y")
    labels = [ln.get_label() for ln in axs[2].get_lines() if not ln.get_label().startswith("_")]
    assert labels[0] == "FSM off (nominal)" and len(labels) == 3 and "20 ms" in labels[2]
    # requirement lines at +-25 nrad on the RPE axes, switch-on at 4 s
    ys = {round(ln.get_ydata()[0], 9) for ln in axs[3].get_lines() if ln.get_linestyle() == "--"}
    assert ys == {25.0, -25.0}
    xs = {ln.get_xdata()[0] for ln in axs[3].get_lines() if ln.get_linestyle() == ":"}
    assert xs == {4.0}
    # the nominal curve's APE peak is the uncorrected line of sight's (mirror off: APE = LOS, rad -> urad)
    nominal = axs[0].get_lines()[0]
    assert np.max(np.abs(nominal.get_ydata())) == pytest.approx(1e6 * np.max(np.abs(att[:, 0])), rel=1e-9)
    with pytest.raises(FsmParameterError, match="at least one"):
        fig17_figure([], window_s=0.1, convention="all", ape_requirement_rad=1e-6, rpe_requirement_rad=25e-9)
