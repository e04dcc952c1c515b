"""The [sources] table: CSV coefficient files with file and line errors, physical bounds, references."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from mbs_jitter.config.limits import RPM_TO_RAD_S
from mbs_jitter.config.sources import SourcesConfig
from mbs_jitter.errors import ScenarioError
from mbs_jitter.scenario import load_scenario

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"

HEAD = """name = "t"
[hub]
mass_kg = 100.0
inertia_kg_m2 = [[10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 10.0]]

[sources.wheel_models.m]
polar_inertia_kg_m2 = 0.05
radial_force = { file = "rf.csv", unit = "N/rpm^2" }

[sources.wheels.rw1]
model = "m"
position_m = [0.0, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
speed = { profile = "constant", rpm = 1000.0 }
"""


def _write(tmp_path, csv_text, toml_text=HEAD):
    (tmp_path / "rf.csv").write_text(csv_text)
    p = tmp_path / "s.toml"
    p.write_text(toml_text)
    return p


def test_csv_read_relative_to_the_scenario(tmp_path):
    p = _write(tmp_path, "# comment\nh,c\n1.0,1.0e-7\n2.9,5.0e-9\n")
    s = load_scenario(p)
    rf = s.sources.wheel_models["m"].radial_force
    assert rf.harmonics == (1.0, 2.9)
    np.testing.assert_allclose(rf.coefficients_si(), np.array([1.0e-7, 5.0e-9]) / RPM_TO_RAD_S ** 2, rtol=1e-14)
    assert str(tmp_path / "rf.csv") in rf.source


@pytest.mark.parametrize("csv_text, where, what", [
    ("h,c\n1.0,1e-7\n2.0,abc\n", ":3:", "not a number"),
    ("h,c\n1.0,1e-7\n-2.0,1e-9\n", ":3:", "h = -2.0 must be in (0, 100]"),
    ("h,c\n1.0,1.0\n", ":2:", "c = 1.0 N/rpm^2 must be in [0, "),
    ("x,y\n1.0,1e-7\n", ":1:", "header must be 'h,c'"),
    ("h,c\n1.0\n", ":2:", "1 values, the header has 2"),
])
def test_csv_errors_name_file_and_line(tmp_path, csv_text, where, what):
    p = _write(tmp_path, csv_text)
    with pytest.raises(ScenarioError) as exc:
        load_scenario(p)
    msg = str(exc.value)
    assert f"rf.csv{where}" in msg and what in msg


def test_missing_file_and_unit(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(HEAD)
    with pytest.raises(ScenarioError, match="cannot read the coefficient file"):
        load_scenario(p)
    p.write_text(HEAD.replace(', unit = "N/rpm^2"', ""))
    with pytest.raises(ScenarioError, match="sources.wheel_models.m.radial_force: missing value for key 'unit'"):
        load_scenario(p)


def test_toml_errors_name_key_and_line(tmp_path):
    p = _write(tmp_path, "h,c\n1.0,1e-7\n", HEAD.replace("rpm = 1000.0", "rpm = 1.0e6"))
    with pytest.raises(ScenarioError) as exc:
        load_scenario(p)
    msg = str(exc.value)
    assert "s.toml:14" in msg and "sources.wheels.rw1.speed.rpm" in msg and "20000" in msg
    p = _write(tmp_path, "h,c\n1.0,1e-7\n", HEAD.replace('model = "m"', 'model = "nope"'))
    with pytest.raises(ScenarioError, match="no such \\[sources.wheel_models\\] table"):
        load_scenario(p)


def test_bounds_of_typed_in_series():
    base = {"polar_inertia_kg_m2": 0.05}
    with pytest.raises(ValueError, match="beyond the physical bound"):
        SourcesConfig.model_validate({"wheel_models": {"m": {**base, "radial_force": {
            "harmonics": [1.0], "coefficients": [0.5], "unit": "kg m"}}}})
    with pytest.raises(ValueError, match="a radial torque is in"):
        SourcesConfig.model_validate({"wheel_models": {"m": {**base, "radial_torque": {
            "harmonics": [1.0], "coefficients": [1e-6], "unit": "kg m"}}}})
    with pytest.raises(ValueError, match="I_p <= 2 I_t"):
        SourcesConfig.model_validate({"wheel_models": {"m": {**base, "radial_force": {
            "harmonics": [1.0], "coefficients": [1e-6], "unit": "kg m"},
            "rocking": {"frequency_hz": 80.0, "zeta": 0.02, "transverse_inertia_kg_m2": 0.01}}}})


def test_example_scenario():
    s = load_scenario(EXAMPLES / "wheels.toml")
    assert sorted(s.sources.wheels) == ["rw1", "rw2", "rw3", "rw4"]
    assert set(s.sources.harmonic) == {"cryocooler"} and set(s.sources.broadband) == {"mechanisms"}
    # pyramid: every wheel axis 54.74 deg from z_b
    for w in s.sources.wheels.values():
        assert np.degrees(np.arccos(w.unit_axis()[2])) == pytest.approx(54.7356, abs=1e-3)


def test_source_names_are_safe_names():
    # a source name becomes signal, variable and report names, as an appendage's does: a name with
    # a slash or a dot is refused naming the table and the allowed set
    from mbs_jitter.config.sources import SourcesConfig

    good = {"harmonic": {"cryo_1": {"kind": "force", "direction": [0.0, 0.0, 1.0], "fundamental_hz": 40.0,
                                    "harmonics": [1.0], "amplitudes": [0.1]}}}
    assert SourcesConfig.model_validate(good).names == ("cryo_1",)
    for bad in ("cry/o", "cryo.1", "cryo 1"):
        with pytest.raises(ValueError, match=rf"harmonic\.'{re.escape(bad)}': a source name holds only letters, digits"):
            SourcesConfig.model_validate({"harmonic": {bad: good["harmonic"]["cryo_1"]}})
