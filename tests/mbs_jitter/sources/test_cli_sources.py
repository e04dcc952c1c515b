"""``mbs-jitter sources``: any scenario's per-source budget (no wheel needed); ``wheels`` is its other name.

The scenario is a rigid hub (no appendage: its centre of mass is the hub's) with a cryocooler,
so the lines' wrench at the centre of mass is a closed form: a force ``A`` along x_b at
``p = (0, 0, 1.2) m`` puts ``F = (A, 0, 0)`` and ``T = p x F = (0, 1.2 A, 0)``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from mbs_jitter.cli import app

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "examples"

HUB = """
name = "hub with a cryocooler"
[hub]
mass_kg = 2500.0
inertia_kg_m2 = [[4500.0, 0.0, 0.0], [0.0, 4000.0, 0.0], [0.0, 0.0, 3000.0]]
com_m = [0.0, 0.0, 0.0]
[sources.harmonic.cryo]
kind = "force"
position_m = [0.0, 0.0, 1.2]
direction = [1.0, 0.0, 0.0]
fundamental_hz = 50.0
harmonics = [1.0, 2.0]
amplitudes = [0.2, 0.05]
"""


@pytest.fixture(scope="module")
def cryo_only(tmp_path_factory):
    p = tmp_path_factory.mktemp("cryo") / "cryo.toml"
    p.write_text(HUB)
    return p


def test_a_cryocooler_without_wheel(cryo_only, tmp_path):
    r = runner.invoke(app, ["sources", str(cryo_only), "--json", "--no-time-check", "--plot", str(tmp_path)])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["sweep"] is None and d["sources"] == {"cryo": "harmonic"}
    (c,) = d["budget"]["contributions"]
    lines = c["lines"]
    assert lines["freq_hz"] == [50.0, 100.0]
    for amp, force, torque in zip((0.2, 0.05), lines["force_amplitude_N"], lines["torque_amplitude_N_m"]):
        np.testing.assert_allclose(force, [amp, 0.0, 0.0], rtol=1e-15, atol=0.0)
        np.testing.assert_allclose(torque, [0.0, 1.2 * amp, 0.0], rtol=1e-15, atol=1e-18)
    # the line of sight of the torque line about y: A_T / (J_y |w^2 - W^2 + 2 i zeta w W|), the PD of Eq. (14)
    w, zeta = 0.06, 0.7
    for f, amp, los in zip((50.0, 100.0), (0.2, 0.05), lines["los_amplitude_rad"]):
        big_w = 2 * math.pi * f
        assert los[1] == pytest.approx(1.2 * amp / (4000.0 * abs(w * w - big_w ** 2 + 2j * zeta * w * big_w)),
                                       rel=1e-9)
    assert [Path(f).name for f in d["figures"]] == ["sources_contributions.png"]


def test_wheels_is_the_same_command(cryo_only):
    a = runner.invoke(app, ["sources", str(cryo_only), "--json", "--no-time-check"])
    b = runner.invoke(app, ["wheels", str(cryo_only), "--json", "--no-time-check"])
    assert a.exit_code == b.exit_code == 0
    da, db = json.loads(a.stdout), json.loads(b.stdout)
    da.pop("wall_s"), db.pop("wall_s")
    assert da == db
    h = runner.invoke(app, ["wheels", "--help"])
    assert "Another name of the sources command" in " ".join(h.stdout.split())
    assert "Also named wheels" in " ".join(runner.invoke(app, ["sources", "--help"]).stdout.split())


def test_a_scenario_without_sources():
    r = runner.invoke(app, ["sources", str(EXAMPLES / "direct_entry.toml")])
    assert r.exit_code == 2
    assert "no [sources] table" in r.output and "direct_entry.toml" in r.output
    assert len(r.output.strip().splitlines()) == 1


def test_the_figures_are_built_without_pyplot(cryo_only, tmp_path):
    import ast

    import matplotlib
    import matplotlib.pyplot as plt

    from mbs_jitter.budget import source_plots
    from mbs_jitter.jobs.sources import SourcesOptions, run_sources
    from mbs_jitter.scenario import load_scenario

    # the module neither imports pyplot nor switches the backend (a global side effect of a library call)
    tree = ast.parse(Path(source_plots.__file__).read_text())
    names = {a.name for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom)) for a in n.names}
    mods = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert "matplotlib.pyplot" not in names | mods and "pyplot" not in names
    assert not [n for n in ast.walk(tree) if isinstance(n, ast.Attribute) and n.attr == "use"]
    backend, before = matplotlib.get_backend(), plt.get_fignums()
    r = run_sources(load_scenario(cryo_only), SourcesOptions(time_check=False))
    assert [Path(f).name for f in source_plots.write_report(r, tmp_path)] == ["sources_contributions.png"]
    # no figure left open in pyplot's registry, the backend as it was
    assert plt.get_fignums() == before and matplotlib.get_backend() == backend
    assert (tmp_path / "sources_contributions.png").stat().st_size > 1000
