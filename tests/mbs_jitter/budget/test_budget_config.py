"""The [aocs] and [budget] scenario tables: reference values, validation with file, key and line."""

from __future__ import annotations

import pytest

from mbs_jitter.config.budget import AocsConfig, BudgetConfig, control_every
from mbs_jitter.errors import ScenarioError
from mbs_jitter.scenario import load_scenario, reference_scenario_path


def test_reference_tables_hold_the_paper_values():
    scen = load_scenario(None)
    # paper section 3, Eq. (14): w_des = 0.06 rad/s, zeta = 0.7, saturation 0.01 N m
    assert scen.aocs.w_des_rad_s == pytest.approx(0.06, rel=1e-12)
    assert scen.aocs.zeta == pytest.approx(0.7, rel=1e-12)
    assert scen.aocs.torque_limit_N_m == pytest.approx(0.01, rel=1e-12)
    # paper section 3: APE 180 urad, RPE 25 nrad over 100 ms, 1000 s with 100 s settling
    b = scen.budget
    assert (b.ape_requirement_rad, b.rpe_requirement_rad) == pytest.approx((180e-6, 25e-9), rel=1e-12)
    assert (b.window_s, b.settle_s, b.duration_s) == pytest.approx((0.1, 100.0, 1000.0), rel=1e-12)
    assert b.mu == (1, 2, 4, 8, 16, 32, 64)
    assert BudgetConfig().sources()["rpe_requirement_rad"] == "paper"
    assert "control_rate_hz" in AocsConfig().assumptions()


def _write(tmp_path, extra: str):
    text = reference_scenario_path().read_text(encoding="utf-8")
    path = tmp_path / "s.toml"
    path.write_text(text.replace('mu = [1, 2, 4, 8, 16, 32, 64]', extra), encoding="utf-8")
    return path, path.read_text(encoding="utf-8").splitlines()


def test_bad_budget_value_names_file_key_and_line(tmp_path):
    path, lines = _write(tmp_path, "mu = [0, 4]")
    line = next(i for i, t in enumerate(lines, 1) if t.startswith("mu = [0, 4]"))
    with pytest.raises(ScenarioError) as e:
        load_scenario(path)
    msg = str(e.value)
    assert f"{path}:{line}" in msg and "budget" in msg


def test_unknown_budget_key_is_refused(tmp_path):
    path, lines = _write(tmp_path, "mu = [4]\nwindow_ms = 100")
    line = next(i for i, t in enumerate(lines, 1) if t.startswith("window_ms"))
    with pytest.raises(ScenarioError) as e:
        load_scenario(path)
    assert f"{path}:{line}" in str(e.value) and "window_ms" in str(e.value)


def test_inconsistent_budget_values_are_refused():
    with pytest.raises(ValueError, match="settle_s"):
        BudgetConfig(duration_s=50.0, settle_s=100.0)
    with pytest.raises(ValueError, match="store_dt_s"):
        BudgetConfig(structure_dt_s=1e-3, store_dt_s=1.5e-3)
    with pytest.raises(ValueError, match="los_axes"):
        BudgetConfig(los_axes=("q",))


def test_control_rate_must_divide_the_structure_rate():
    assert control_every(AocsConfig(control_rate_hz=100.0), 2e-4) == 50  # 0.01 s / 0.2 ms
    with pytest.raises(ValueError, match="control_rate_hz"):
        control_every(AocsConfig(control_rate_hz=300.0), 1e-3)


# ----------------------------------------------------------------------------- repeated entries, sizes, window


def test_a_repeated_sweep_entry_or_a_boolean_is_refused_by_the_table_and_the_options():
    from pydantic import ValidationError

    from mbs_jitter.config.budget import BudgetConfig
    from mbs_jitter.jobs._base import OptionError
    from mbs_jitter.jobs.budget import BudgetOptions

    for changes, text in (({"mu": (1, 4, 4)}, "repeats 4: give each entry once"),
                          ({"n_red": (160.0, 160.0)}, "repeats 160: give each entry once"),
                          ({"fsm_delays_ms": (1.0, 1.0)}, "repeats 1: give each entry once"),
                          ({"mu": tuple(range(1, 66))}, "at most 64 items"),
                          ({"window_s": True}, "Input should be a valid number")):
        with pytest.raises(ValidationError, match=text):
            BudgetConfig(**changes)
    with pytest.raises(OptionError) as info:
        BudgetOptions(mu=(4, 4)).table(BudgetConfig())
    assert str(info.value) == "--mu = [4, 4]: must be a comma-separated list that gives each entry once"
    with pytest.raises(OptionError) as info:
        BudgetOptions(mu=tuple(range(1, 66))).table(BudgetConfig())
    assert str(info.value).endswith(": must be a comma-separated list of at most 64 entries")


def test_the_rpe_window_needs_two_structure_steps():
    from pydantic import ValidationError

    from mbs_jitter.config.budget import BudgetConfig

    with pytest.raises(ValidationError, match=r"window_s = 1e-09 s is 5e-06 structure step\(s\) of structure_dt_s = "
                                              r"0\.0002 s: the RPE window needs at least 2 steps \(window_s >= 0\.0004 s\)"):
        BudgetConfig(window_s=1e-9)
    assert BudgetConfig(window_s=4e-4).window_s == 4e-4
