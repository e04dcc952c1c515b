"""A rigid-load run draws its own figures (``SadmRun.plot``): the lines are the run's signals."""

import numpy as np
import pytest
from matplotlib.figure import Figure


def test_torque_figure_draws_the_run_torques(rigid_run):
    run = rigid_run(mu=4, duration_s=2.0)
    fig = run.plot(label="1/4")
    assert isinstance(fig, Figure) and type(fig.canvas).__name__ == "FigureCanvasBase"  # nothing shown
    em, detent, motor = (fig.axes[i].get_lines()[0] for i in range(3))
    tem, tdet = run.signal("torque_em_N_m"), run.signal("torque_detent_N_m")
    for ln in (em, detent, motor):
        np.testing.assert_array_equal(ln.get_xdata(), run.time_s)
    np.testing.assert_array_equal(em.get_ydata(), tem)
    np.testing.assert_array_equal(detent.get_ydata(), tdet)
    np.testing.assert_array_equal(motor.get_ydata(), tem + tdet)  # motor torque = em + detent (Fig. 9)
    assert fig.axes[0].get_title(loc="left") == "1/4: electromagnetic"


def test_position_figure_draws_the_array_angle_and_rate_in_degrees(rigid_run):
    run = rigid_run(mu=4, duration_s=2.0)
    fig = run.plot("position", t_window_s=(0.5, 1.5))
    keep = (run.time_s >= 0.5) & (run.time_s <= 1.5)
    angle, rate = fig.axes[0].get_lines()[0], fig.axes[1].get_lines()[0]
    np.testing.assert_array_equal(angle.get_xdata(), run.time_s[keep])
    np.testing.assert_array_equal(angle.get_ydata(), np.degrees(run.signal("output_angle_rad")[keep]))
    np.testing.assert_array_equal(rate.get_ydata(), np.degrees(run.signal("output_rate_rad_s")[keep]))


def test_an_unknown_figure_is_refused_naming_the_allowed_ones(rigid_run):
    with pytest.raises(ValueError, match=r"kind = 'spectra': must be one of 'torques', 'position'"):
        rigid_run(mu=4, duration_s=2.0).plot("spectra")
