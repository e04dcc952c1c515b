"""Playback of a saved result: variable names, units, resampling, deformation targets."""

from __future__ import annotations

import re

import numpy as np
import pytest
import xarray as xr

from mbs_jitter.viewer import ViewerError, playback_scene, read_result
from mbs_jitter.viewer.scene import quaternion_xyzw, small_rotation
from mbs_jitter.spacecraft import Appendage, RevoluteJoint, RigidHub, Spacecraft
from viewer_helpers import plate_wing, small_spacecraft


def _result(n=201, t_end=10.0, n_modes=3, app="north_wing"):
    t = np.linspace(0.0, t_end, n)
    data = {"att_x": ("time", 1e-3 * np.sin(t), {"units": "rad"}),
            "att_y": ("time", 2e-4 * np.cos(2 * t), {"units": "rad"}),
            "theta_north_wing": ("time", 0.1 * t / t_end, {"units": "rad"})}
    for i in range(n_modes):
        data[f"{app}_eta{i + 1}"] = ("time", 0.01 * np.sin((i + 1) * t + i), {"units": "kg^1/2 m"})
    return xr.Dataset(data, coords={"time": ("time", t, {"units": "s"})})


def _track(scene, path):
    return next(t for t in scene.tracks if t.path == path)


def test_playback_follows_the_result():
    sc = small_spacecraft(0.0)
    ds = _result()
    scene = playback_scene(sc, ds, time_scale=2.0, magnification=50.0, attitude_magnification=100.0)
    hub = _track(scene, ("spacecraft",))
    # display time = simulated time x time scale (2 display s per simulated s)
    np.testing.assert_allclose(hub.times_s, 2.0 * ds.time.values, rtol=1e-12, atol=1e-12)
    att = np.stack([ds.att_x.values, ds.att_y.values, np.zeros(ds.time.size)], axis=1)
    want = np.array([quaternion_xyzw(small_rotation(100.0 * a)) for a in att])
    np.testing.assert_allclose(hub.quaternions, want, rtol=0, atol=1e-12)
    j = _track(scene, ("spacecraft", "north_wing", "joint"))
    want_j = np.array([quaternion_xyzw(small_rotation([0.0, th, 0.0])) for th in ds.theta_north_wing.values])
    np.testing.assert_allclose(j.quaternions, want_j, rtol=0, atol=1e-12)
    # the morph targets and influences rebuild magnification x sum_i eta_i(t) phi_i (3 modes <= 8 targets)
    mesh = next(i for i in scene.items if i.path == ("spacecraft", "north_wing", "joint", "body"))
    w = _track(scene, ("spacecraft", "north_wing", "joint", "body")).influences
    eta = np.stack([ds[f"north_wing_eta{i}"].values for i in (1, 2, 3)], axis=1)
    phi = sc.appendage("north_wing").modal.shapes.phi
    ref = 50.0 * np.einsum("ti,inc->tnc", eta, phi)
    got = np.einsum("kt,knc->tnc", w, mesh.morphs)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-10 * np.abs(ref).max())
    assert np.max(np.abs(w)) <= 1.0 + 1e-12
    # the south wing is not in the result: at rest, no track
    assert all("south_wing" not in t.path for t in scene.tracks)


def test_many_modes_compressed_to_eight_targets():
    wing = plate_wing("w", n_modes=3)
    # 12 modes with independent shapes: random fields on the plate
    rng = np.random.default_rng(3)
    from structures.hybrid import CantileverHybridModel, ModeShapes

    sh = wing.shapes
    phi = rng.normal(size=(12,) + sh.phi.shape[1:]) * 1e-2
    L = np.zeros((6, 12))
    big = CantileverHybridModel("w", wing.D_P, L, 2 * np.pi * np.arange(1.0, 13.0), np.full(12, 0.01), "test", (),
                                ModeShapes(sh.nodes_m, phi, sh.triangles, sh.edges))
    sc = Spacecraft(RigidHub(500.0, np.diag([300.0, 300.0, 300.0])),
                    (Appendage(big, [0.0, 1.0, 0.0], np.eye(3), RevoluteJoint(np.array([0.0, 1.0, 0.0]))),))
    t = np.linspace(0.0, 5.0, 300)
    ds = xr.Dataset({f"w_eta{i + 1}": ("time", np.sin((i + 1.3) * t) * rng.normal()) for i in range(12)},
                    coords={"time": t})
    scene = playback_scene(sc, ds)
    mesh = next(i for i in scene.items if i.path[-1] == "body")
    assert mesh.morphs.shape[0] == 8
    note = next(n for n in scene.notes if "leading singular" in n)
    share = float(note.split("carrying ")[1].split(" %")[0]) / 100.0
    w = _track(scene, ("spacecraft", "w", "joint", "body")).influences
    eta = np.stack([ds[f"w_eta{i + 1}"].values for i in range(12)], axis=1)
    ref = np.einsum("ti,inc->tnc", eta, phi)
    got = np.einsum("kt,knc->tnc", w, mesh.morphs)
    # Eckart-Young: the truncated SVD leaves the squared norm of the dropped singular values
    np.testing.assert_allclose(np.sum((ref - got) ** 2) / np.sum(ref**2), 1.0 - share, rtol=1e-3, atol=1e-12)


def test_resampled_to_max_frames():
    scene = playback_scene(small_spacecraft(), _result(n=2001), max_frames=100)
    assert _track(scene, ("spacecraft",)).times_s.size == 100
    assert any("resampled to 100 frames" in n for n in scene.notes)


@pytest.mark.parametrize("bad, match", [
    ({"antenna_eta1": ("time", np.zeros(5))}, "no appendage 'antenna'"),
    ({"north_wing_eta4": ("time", np.zeros(5))}, "has 3 modes"),
    ({"theta_boom": ("time", np.zeros(5))}, "not a revolute joint"),
    ({"att_x": ("time", np.zeros(5), {"units": "deg"})}, "units 'deg', expected 'rad'"),
    ({"other": ("time", np.zeros(5))}, "none of the variables"),
    # a variable of strings: named, not a bare conversion error (a bug's exit 1)
    ({"att_x": ("time", np.array(["a", "b", "c", "d", "e"]), {"units": "rad"})}, r"'att_x' holds <U1 values, not numbers"),
])
def test_bad_results_are_named(bad, match):
    ds = xr.Dataset(bad, coords={"time": np.linspace(0, 1, 5)})
    with pytest.raises(ViewerError, match=match):
        playback_scene(small_spacecraft(), ds)


def test_time_must_increase_and_factors_positive():
    ds = xr.Dataset({"att_x": ("time", np.zeros(3))}, coords={"time": [0.0, 1.0, 1.0]})
    with pytest.raises(ViewerError, match="strictly increasing"):
        playback_scene(small_spacecraft(), ds)
    with pytest.raises(ViewerError, match="time_scale"):
        playback_scene(small_spacecraft(), _result(), time_scale=0.0)


def test_read_result_round_trip(tmp_path):
    from mbs_io import write_netcdf

    ds = _result(n=11).assign_attrs(assumptions="a test history")
    p = tmp_path / "run.nc"
    write_netcdf(ds, p)
    back = read_result(p)
    np.testing.assert_allclose(back.att_x.values, ds.att_x.values, rtol=0, atol=0)
    with pytest.raises(ViewerError, match="missing.nc: no such file"):
        read_result(tmp_path / "missing.nc")


def test_only_the_projects_own_results_are_played(tmp_path):
    # a netCDF file of another tool (no 'assumptions', variables without units) is refused saying
    # what it holds; a time axis of dates ("seconds since 2000-01-01", decoded by default to
    # datetimes) is refused instead of being played as nanoseconds
    import importlib.util

    engine = "h5netcdf" if importlib.util.find_spec("h5py") else "netcdf4"
    other = tmp_path / "other.nc"
    xr.Dataset({"temperature": ("x", np.arange(3.0))}).to_netcdf(other, engine=engine)
    with pytest.raises(ViewerError, match=r"other.nc: not a result file of mbs-jitter \(no 'assumptions' attribute; "
                                          r"it holds temperature\)"):
        read_result(other)
    dated = tmp_path / "dated.nc"
    ds = _result(n=11).assign_attrs(assumptions="a test history")
    ds["time"].attrs = {"units": "seconds since 2000-01-01"}
    ds.to_netcdf(dated, engine=engine)
    with pytest.raises(ViewerError, match=r"result 'time' has units 'seconds since 2000-01-01', expected 's'"):
        playback_scene(small_spacecraft(), read_result(dated))


def test_stacked_layout_of_the_exudyn_runs():
    # mbs_jitter.hifi stores theta on (time, joint) and eta on (time, mode): same scene as the flat names
    flat = _result(n=31)
    t = flat.time.values
    stacked = xr.Dataset(
        {"att_x": flat.att_x, "att_y": flat.att_y,
         "theta": (("time", "joint"), np.stack([flat.theta_north_wing.values, np.zeros(t.size)], axis=1), {"units": "rad"}),
         "eta": (("time", "mode"), np.stack([flat[f"north_wing_eta{i}"].values for i in (1, 2, 3)], axis=1))},
        coords={"time": flat.time, "joint": ["north_wing", "south_wing"],
                "mode": ["north_wing_eta1", "north_wing_eta2", "north_wing_eta3"]})
    a = playback_scene(small_spacecraft(), flat)
    b = playback_scene(small_spacecraft(), stacked)
    ja, jb = _track(a, ("spacecraft", "north_wing", "joint")), _track(b, ("spacecraft", "north_wing", "joint"))
    np.testing.assert_allclose(jb.quaternions, ja.quaternions, rtol=0, atol=1e-15)
    ma = next(i for i in a.items if i.path == ("spacecraft", "north_wing", "joint", "body"))
    mb = next(i for i in b.items if i.path == ("spacecraft", "north_wing", "joint", "body"))
    np.testing.assert_allclose(mb.morphs, ma.morphs, rtol=0, atol=1e-15)


def _engine():
    import importlib.util

    return "h5netcdf" if importlib.util.find_spec("h5py") else "netcdf4"


def test_a_result_too_large_is_refused_before_being_read(tmp_path, monkeypatch):
    # a compressed file of a few kB can declare variables of many GB: the file was loaded whole
    # (its time index is read at opening), and the process ran out of memory. The sizes are
    # checked before anything is read; the limit is lowered here so that the old reading would
    # only take 4 MB
    h5netcdf = pytest.importorskip("h5netcdf")
    import mbs_jitter.viewer.playback as playback

    monkeypatch.setattr(playback, "MAX_RESULT_BYTES", 1024 ** 2)
    path = tmp_path / "huge.nc"
    n = 2 * 1024 ** 2 // 8
    with h5netcdf.File(path, "w") as f:
        f.dimensions = {"time": n}
        for name, units, dtype in (("time", "s", "f4"), ("att_x", "rad", "f8")):
            v = f.create_variable(name, ("time",), dtype, compression="gzip", chunks=(4096,))
            v.attrs["units"] = units
        f.attrs["assumptions_json"] = "{}"
    assert path.stat().st_size < 100_000
    with pytest.raises(ViewerError) as err:
        read_result(path)
    assert str(err.value) == (f"{path}: the result's variables hold {12 * n} bytes decoded (the largest, 'att_x', "
                              f"{8 * n} bytes on ('time',)): at most {1024 ** 2} bytes are played back")


def test_a_bad_variable_of_a_result_file_names_the_file(tmp_path):
    # the playback's refusals named the variable but not the file it came from
    ds = _result(n=11).assign_attrs(assumptions="a test history")
    strings = ds.assign(att_y=("time", np.array(["a"] * 11, dtype=object), {"units": "rad"}))
    path = tmp_path / "strings.nc"
    strings.to_netcdf(path, engine=_engine())
    with pytest.raises(ViewerError) as err:
        playback_scene(small_spacecraft(), read_result(path))
    assert re.fullmatch(rf"{re.escape(str(path))}: result variable 'att_y' holds \S+ values, not numbers", str(err.value))


def test_a_value_beyond_a_double_squared_is_refused_naming_variable_and_instant():
    # an attitude of 1e300 rad overflowed in the scene's rotation: a bare ValueError, exit 1
    ds = _result(n=11)
    att = ds.att_x.values.copy()
    att[5] = 1e300
    with pytest.raises(ViewerError, match=r"^result variable 'att_x' holds 1e\+300 at time index 5: beyond 1e\+100"):
        playback_scene(small_spacecraft(), ds.assign(att_x=("time", att, {"units": "rad"})))
