"""A nonlinear run's result: its histories are its dataset (``HifiRun.to_dataset``)."""

import numpy as np
import xarray as xr

from mbs_jitter.hifi.simulate import HifiRun


def test_run_dataset_is_its_labelled_record_and_gives_the_line_of_sight():
    t = np.linspace(0.0, 1.0, 5)
    ds = xr.Dataset({"att_x": ("time", 1e-6 * t), "att_y": ("time", -2e-6 * t), "att_z": ("time", 0 * t)},
                    coords={"time": t}, attrs={"duration_s": 1.0})
    run = HifiRun(ds, wall_s=0.5, wall_prestep_s=0.1, cpu_s=0.4)
    assert run.to_dataset() is ds
    t_s, los = run.line_of_sight()
    np.testing.assert_array_equal(t_s, t)
    np.testing.assert_array_equal(los, np.column_stack([1e-6 * t, -2e-6 * t]))  # x_b, y_b of the hub attitude
    assert run.real_time_factor == 2.0  # 1 s simulated in 0.5 s
