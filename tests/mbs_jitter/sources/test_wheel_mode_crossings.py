"""The speed sweep's crossings with the wheel's own modes, against the crossing solved by hand.

Rocking mode (``k = I_t (2 pi f_0)^2``): the forward whirl ``w`` solves ``I_t w^2 - I_p Omega w - k = 0``
(:mod:`mbs_jitter.sources.wheel`); on the line ``w = h Omega`` this is ``Omega^2 (I_t h^2 - I_p h) = k``.
With ``f_0 = 60 Hz``, ``I_t = 0.04``, ``I_p = 0.02 kg m^2``: ``h = 1`` gives ``Omega = 2 pi 60 sqrt(2)`` rad/s
(5091.2 rpm), ``h = 2`` gives ``Omega = 2 pi 60 / sqrt(3)`` rad/s (2078.5 rpm). A radial translation
mode at 50 Hz meets the radial force's ``h = 1`` line at 3000 rpm.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mbs_jitter.budget.sources import speed_sweep, wheel_mode_crossings, wrench_response
from mbs_jitter.config.budget import AocsConfig
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.config.sources import SourcesConfig
from mbs_jitter.scenario import Scenario, build_spacecraft
from mbs_jitter.sources import source_set, whirl_frequencies_hz

MODEL = {"polar_inertia_kg_m2": 0.02,
         "radial_force": {"harmonics": [1.0], "coefficients": [1e-5], "unit": "kg m"},
         "radial_torque": {"harmonics": [1.0, 2.0], "coefficients": [1e-6, 1e-7], "unit": "kg m^2"},
         "rocking": {"frequency_hz": 60.0, "zeta": 0.02, "transverse_inertia_kg_m2": 0.04},
         "radial_translation": {"frequency_hz": 50.0, "zeta": 0.05}}
SOURCES = {"wheel_models": {"m": MODEL},
           "wheels": {"rw": {"model": "m", "position_m": [0.3, 0.0, 0.0], "axis": [0.0, 0.0, 1.0],
                             "speed": {"profile": "constant", "rpm": 1000.0}}}}
RPM = 60.0 / (2.0 * math.pi)


def test_crossings_solved_by_hand():
    ss = source_set(SourcesConfig.model_validate(SOURCES))
    got = wheel_mode_crossings(ss, 100.0, 6000.0)
    w0 = 2 * math.pi * 60.0
    expected = sorted([(w0 / math.sqrt(3.0) * RPM, "rocking forward whirl", 2.0),
                       (3000.0, "radial translation", 1.0),
                       (w0 * math.sqrt(2.0) * RPM, "rocking forward whirl", 1.0)])
    assert [(c["mode"], c["h"]) for c in got] == [(m, h) for _, m, h in expected]
    for c, (rpm, _, h) in zip(got, expected):
        assert c["speed_rpm"] == pytest.approx(rpm, rel=1e-12)
        assert c["frequency_hz"] == pytest.approx(h * rpm / 60.0, rel=1e-12)
    # at the rocking crossings the model's own forward whirl is the harmonic's frequency
    rock = ss.wheels[0].model.rocking
    for c in got:
        if c["mode"].startswith("rocking"):
            fw, _ = whirl_frequencies_hz(rock, 0.02, c["speed_rpm"] / RPM)
            assert float(fw) == pytest.approx(c["frequency_hz"], rel=1e-12)
    (only,) = wheel_mode_crossings(ss, 2500.0, 4000.0)
    assert only["speed_rpm"] == pytest.approx(3000.0, rel=1e-12)


def test_the_sweep_adds_them():
    sc = Scenario.model_validate({"name": "hub", "hub": {"mass_kg": 2500.0, "com_m": [0.0, 0.0, 0.0],
                                  "inertia_kg_m2": [[4500.0, 0, 0], [0, 4000.0, 0], [0, 0, 3000.0]]},
                                  "sources": SOURCES})
    ss = source_set(sc.sources)
    resp = wrench_response(build_spacecraft(sc), SadmConfig(), AocsConfig())
    s = speed_sweep(resp, ss, [500.0, 4000.0], window_s=0.1, requirement_rad=25e-9)
    np.testing.assert_allclose(s.speeds_rpm, [500.0, 2 * math.pi * 60.0 / math.sqrt(3.0) * RPM, 3000.0, 4000.0],
                               rtol=1e-12)
    assert [c["mode"] for c in s.to_dict()["wheel_mode_crossings"]] == ["rocking forward whirl", "radial translation"]
    off = speed_sweep(resp, ss, [500.0, 4000.0], window_s=0.1, requirement_rad=25e-9, crossings=False)
    assert off.speeds_rpm.tolist() == [500.0, 4000.0] and off.wheel_mode_crossings == ()
