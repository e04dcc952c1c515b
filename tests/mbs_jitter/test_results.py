"""The shapes the results share: a figure per axis and the pointing requirements (mbs_jitter.results)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mbs_io import dumps
from mbs_jitter.campaign.summary import Distribution
from mbs_jitter.results import AXES, PerAxis, Requirements


def test_per_axis_reads_an_axis_and_reads_as_a_mapping():
    p = PerAxis.of({"x": np.float64(1.0), "y": 3, "z": 2.0, "ignored": 9.0})
    assert (p.x, p.y, p.z) == (1.0, 3.0, 2.0)
    assert all(type(v) is float for v in p.values())  # float() by default
    assert p["y"] == 3.0
    with pytest.raises(KeyError):
        p["w"]
    assert p.keys() == AXES == ("x", "y", "z")
    assert p.items() == (("x", 1.0), ("y", 3.0), ("z", 2.0))
    assert dict(p) == {"x": 1.0, "y": 3.0, "z": 2.0}
    assert p.to_dict() == dict(p)
    with pytest.raises(KeyError, match="z"):
        PerAxis.of({"x": 1.0, "y": 2.0})


def test_per_axis_worst_axis_and_maximum_over_chosen_axes():
    p = PerAxis(1.0, 3.0, 5.0)
    assert p.max() == 5.0 and p.worst_axis() == "z"
    # the line of sight only (x, y): the budget's rule
    assert p.max(("x", "y")) == 3.0 and p.worst_axis(("x", "y")) == "y"
    assert PerAxis(2.0, 2.0, 1.0).worst_axis() == "x"  # the first on ties


def test_per_axis_of_parts_expands_them_in_its_json():
    d = Distribution(1.0, 2.0, 3.0, 4.0, 5.0, 2.5)
    p = PerAxis(d, d, d)
    assert p.to_dict()["y"] == {"p5": 1.0, "p50": 2.0, "p95": 3.0, "p99": 4.0, "p100": 5.0, "mean": 2.5}
    assert json.loads(dumps(p)) == p.to_dict()
    # a convert other than float keeps what it is given
    assert PerAxis.of({"x": "a", "y": "b", "z": "c"}, convert=str).to_dict() == {"x": "a", "y": "b", "z": "c"}


def test_requirements_name_their_axes_only_when_they_have_them():
    budget = Requirements(180e-6, 25e-9, ("x", "y"))
    assert budget.to_dict() == {"ape_rad": 180e-6, "rpe_rad": 25e-9, "axes": ["x", "y"]}
    every_axis = Requirements(180e-6, 25e-9)  # the campaign's: every axis of the figure
    assert every_axis.axes is None
    assert every_axis.to_dict() == {"ape_rad": 180e-6, "rpe_rad": 25e-9}
