"""Options may follow the SCENARIO argument of every command (``mbs-jitter sadm FILE --mu 4``).

Typer groups with a callback and no sub-command otherwise read the first option after the
argument as a sub-command name ("No such command '--mu'")."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from mbs_jitter.cli import app
from mbs_jitter.scenario import reference_scenario_path

REF = str(reference_scenario_path())
runner = CliRunner()


@pytest.mark.parametrize("args", [
    ["sadm", REF, "--mu", "0"],
    ["budget", REF, "--mu", "0"],
    ["calibrate", REF, "--duration-s", "-1"],
    ["campaign", REF, "--samples", "0"],
    ["hifi", REF, "--duration-s", "-1"],
    ["lft", REF, "--n-freq", "0"],
    ["model", REF, "--tilt-deg", "nan-value"],
    ["structure", REF, "--appendage", "no_such_appendage"],
])
def test_options_after_the_scenario_are_parsed(args):
    r = runner.invoke(app, args)
    assert r.exit_code != 0  # every one of these values is invalid ...
    assert "No such command" not in r.output  # ... and it is the option that is refused, not the order

