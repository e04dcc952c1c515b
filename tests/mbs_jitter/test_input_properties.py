"""Property tests over what users hand the tool: any value at any key of the scenario's tables,
any content of a campaign sample file. The criterion: a valid value is read as written; anything
else is a documented input error whose every line names the file (and the key); never another
exception, never a value silently changed."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mbs_jitter.campaign.store import content_hash, read_sample
from mbs_jitter.errors import INPUT_ERRORS
from mbs_jitter.scenario import load_scenario, reference_scenario_path

REFERENCE = reference_scenario_path().read_text()

#: keys of the reference case's tables, with their table, as a user edits them
KEYS = [("sadm", "mu"), ("sadm", "n_red"), ("sadm", "k_gear_N_m_per_rad"), ("sadm", "i_peak_A"),
        ("sadm", "omega_sa_deg_s"), ("sadm", "fidelity"), ("aocs", "w_des_rad_s"), ("aocs", "zeta"),
        ("aocs", "torque_limit_N_m"), ("budget", "window_s"), ("budget", "rpe_requirement_rad"),
        ("budget", "mu"), ("budget", "convention"), ("budget", "settle_s"), ("hub", "mass_kg")]

toml_scalars = st.one_of(
    st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True, width=64), st.booleans(),
    st.text(alphabet="abcdefghijklmnopqrstuvwxyz _-", max_size=12))
toml_values = st.one_of(toml_scalars, st.lists(toml_scalars, max_size=4))


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)
    return "[" + ", ".join(_toml(v) for v in value) + "]"


def _with(table: str, key: str, value) -> str:
    """The reference scenario with ``[table] key = value`` set (the table appended when absent)."""
    lines = REFERENCE.splitlines()
    head = f"[{table}]"
    if head in lines:
        i = lines.index(head) + 1
        j = i
        while j < len(lines) and not lines[j].startswith("["):
            j += 1
        body = [ln for ln in lines[i:j] if not ln.split("=")[0].strip() == key]
        lines[i:j] = body + [f"{key} = {_toml(value)}"]
    else:
        lines += ["", head, f"{key} = {_toml(value)}"]
    return "\n".join(lines) + "\n"


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(where=st.sampled_from(KEYS), value=toml_values)
def test_any_value_at_any_key_is_read_as_written_or_refused_in_one_line(tmp_path, where, value):
    table, key = where
    path = tmp_path / "case.toml"
    path.write_text(_with(table, key, value))
    try:
        sc = load_scenario(path)
    except INPUT_ERRORS as exc:
        # "invalid scenario:" then one line per error, each naming the file, its line and the key
        lines = str(exc).strip().splitlines()
        body = lines[1:] if lines[0].rstrip(":") == "invalid scenario" else lines
        assert body and all(str(path) in ln for ln in body), str(exc)
        # the key, or its table when the error is the table's consistency (settle_s + window_s ...)
        assert any(f"'{table}.{key}'" in ln or f"'{table}.{key}." in ln or f"'{table}'" in ln
                   for ln in body), str(exc)
        return
    # accepted: the value is the one written (no bool read as a number, no silent default)
    assert not isinstance(value, bool) or key in ()
    got = {"sadm": lambda: sc.tables()[0], "aocs": lambda: sc.tables()[1], "budget": lambda: sc.tables()[2],
           "hub": lambda: sc.hub}[table]()
    read = getattr(got, key)
    if isinstance(value, list):
        assert list(read) == pytest.approx(list(value)) if all(isinstance(v, (int, float)) for v in value) \
            else [str(r) for r in read] == [str(v) for v in value]
    elif isinstance(value, (int, float)):
        assert float(read) == pytest.approx(float(value), rel=1e-12)
    else:
        assert str(read) == value


json_values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-10**9, 10**9), st.floats(allow_nan=False), st.text(max_size=8)),
    lambda children: st.one_of(st.lists(children, max_size=4), st.dictionaries(st.text(max_size=6), children,
                                                                               max_size=5)),
    max_leaves=12)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(content=st.one_of(json_values.map(json.dumps), st.binary(max_size=64).map(lambda b: b.decode("latin-1"))))
def test_any_sample_file_is_used_only_when_it_verifies(tmp_path, content):
    # a sample file of any content: the store uses it only if it is this campaign's record of this
    # index with a matching hash; otherwise it says why, in one line, and never raises
    path = tmp_path / "sample_0000003.json"
    path.write_text(content, encoding="latin-1")
    rec, why = read_sample(path, "plan-1", 3, n_samples=6)
    if rec is None:
        assert isinstance(why, str) and why and "\n" not in why
    else:
        assert rec.get("plan") == "plan-1" and rec.get("index") == 3 and rec.get("sha256") == content_hash(rec)


def test_a_verifying_sample_is_used():
    # the property above must also see the accepting branch: a record as the store writes it
    import tempfile

    rec = {"index": 3, "plan": "plan-1", "status": "ok", "rpe_rad": {"y": 1e-8}}
    rec["sha256"] = content_hash(rec)
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "sample_0000003.json"
        p.write_text(json.dumps(rec))
        got, why = read_sample(p, "plan-1", 3, n_samples=6)
    assert why is None and got["rpe_rad"] == {"y": 1e-8}
