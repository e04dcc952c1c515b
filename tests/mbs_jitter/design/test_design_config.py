"""The [design] table and the space's checks: bad input named, refused before any evaluation."""

import pytest

from mbs_jitter.config.design import DesignConfig, DesignSpaceError, check_space
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.errors import InputError, ScenarioError


def _space(**variables):
    return DesignConfig.model_validate({"variables": variables})


@pytest.mark.parametrize("variables,expected", [
    ({"pole_count": {"values": [2, 4]}}, "design.variables.pole_count: the drive model has no variable 'pole_count'"),
    ({"mu": {"low": 1, "high": 8}}, "design.variables.mu: must be a set of values"),
    ({"mu": {"values": [2, 4.5]}}, "design.variables.mu: 4.5 must be a whole number"),
    ({"mu": {"values": [4, 512]}}, "design.variables.mu: 512 - is not accepted by the drive model"),
    ({"k_gear_N_m_per_rad": {"low": 1e3, "high": 2e9}}, "design.variables.k_gear_N_m_per_rad: 2e+09 N m/rad is not "
                                                       "accepted by the drive model"),
    ({"alpha_full_deg": {"values": [1.0, 0.7]}}, "design.variables.alpha_full_deg: 0.7 deg is not accepted by the "
                                                "drive model"),
    ({"i_peak_A": {"low": -1.0, "high": 2.0}}, "design.variables.i_peak_A: -1 A is not accepted"),
    ({"mirror": {"values": [0, 2]}}, "design.variables.mirror: 2 must be 0 (no mirror) or 1"),
    ({"fsm_delay_ms": {"values": [1, 10]}}, "fsm_delay_ms and fsm_frame_rate_hz vary the mirror"),
])
def test_a_space_the_model_cannot_evaluate_is_refused_naming_the_variable(variables, expected):
    with pytest.raises(DesignSpaceError) as exc:
        check_space(_space(**variables), SadmConfig())
    assert expected in str(exc.value)
    assert isinstance(exc.value, InputError)


@pytest.mark.parametrize("spec,expected", [
    ({"low": 5.0, "high": 1.0}, "empty range: low = 5 must be below high = 1"),
    ({"low": 1.0, "high": 1.0}, "empty range"),
    ({"values": []}, "values is empty"),
    ({"values": [1.0, 1.0]}, "values repeats an entry"),
    ({"values": [1.0], "low": 0.0, "high": 2.0}, "not both"),
    ({"low": 0.0, "high": 2.0, "log": True}, "a logarithmic range needs low > 0"),
    ({"low": 1.0}, "both low and high"),
])
def test_an_empty_or_malformed_variable_is_refused_by_the_table(spec, expected):
    with pytest.raises(ValueError) as exc:
        _space(i_peak_A=spec)
    assert expected in str(exc.value)


def test_the_default_space_is_the_papers_variables_and_passes_its_checks():
    cfg = DesignConfig()
    assert set(cfg.variables) == {"mu", "n_red", "alpha_full_deg", "i_peak_A", "k_detent_N_m", "k_gear_N_m_per_rad"}
    assert cfg.variables["mu"].values == (1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0)
    assert 180.0 in cfg.variables["n_red"].values      # the paper's N_red of the micro-step finding
    check_space(cfg, SadmConfig())


def test_a_bad_design_table_in_a_scenario_file_names_the_file_key_and_line(tmp_path):
    from mbs_jitter.scenario import load_scenario, reference_scenario_path

    text = reference_scenario_path().read_text(encoding="utf-8")
    bad = tmp_path / "s.toml"
    bad.write_text(text + "\n[design]\nevaluations = 0\n", encoding="utf-8")
    with pytest.raises(ScenarioError) as exc:
        load_scenario(bad)
    n = len(text.splitlines()) + 3
    assert f"{bad}:{n}: key 'design.evaluations': must be >= 1" in str(exc.value)


def test_a_space_file_error_names_the_file_and_line(tmp_path):
    from mbs_jitter.jobs.design import read_space_file

    p = tmp_path / "space.toml"
    p.write_text("[design]\n[design.variables]\nk_gear_N_m_per_rad = { low = 5e4, high = 1e3 }\n", encoding="utf-8")
    with pytest.raises(ScenarioError) as exc:
        read_space_file(p)
    assert str(exc.value).startswith(f"{p}:3: key 'design.variables.k_gear_N_m_per_rad': empty range")
    (tmp_path / "none.toml").write_text("[campaign]\n", encoding="utf-8")
    with pytest.raises(ScenarioError, match="no \\[design\\] table"):
        read_space_file(tmp_path / "none.toml")


def test_a_design_table_leaves_a_campaigns_identity_unchanged(tmp_path):
    # the campaign's store is keyed on the scenario's content; a [design] table, which no campaign sample
    # reads, must not change it, so that stored campaigns keep resuming (the reference case's digest was
    # also checked equal to the one main's code gives without the table, by hand)
    from mbs_jitter.campaign.study import content_digest
    from mbs_jitter.campaign.tables import select_table
    from mbs_jitter.scenario import load_scenario, reference_scenario_path

    ref = load_scenario()
    before = content_digest(ref, select_table(ref).config)
    text = reference_scenario_path().read_text(encoding="utf-8")
    for k, extra in enumerate(("\n[design]\nevaluations = 10\n",
                               "\n[design]\nseed = 7\n[design.variables]\nmu = { values = [4, 8] }\n")):
        p = tmp_path / f"with_design_{k}.toml"
        p.write_text(text + extra, encoding="utf-8")
        with_design = load_scenario(p)
        assert with_design.design is not None
        assert content_digest(with_design, select_table(with_design).config) == before
    # while a value a sample reads does change it
    p = tmp_path / "other.toml"
    p.write_text(text.replace("k_gear_N_m_per_rad = 1000.0", "k_gear_N_m_per_rad = 2000.0"), encoding="utf-8")
    other = load_scenario(p)
    assert content_digest(other, select_table(other).config) != before
