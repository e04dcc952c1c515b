"""Scenario files as users bring them on a bad day: not text, absurd values, random mutations.

Every case must give a :class:`ScenarioError` naming the file (and the key and line where
there is one) or a valid scenario; never another exception. The bounds are those stated in
:mod:`mbs_jitter.scenario` (``MAX_*``).
"""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mbs_jitter import scenario as scn
from mbs_jitter.errors import ScenarioError
from mbs_jitter.scenario import build_spacecraft, load_scenario

ROOT = Path(__file__).resolve().parents[2]
DIRECT = ROOT / "examples" / "direct_entry.toml"


def _line_of(text: str, pattern: str) -> int:
    return next(i for i, ln in enumerate(text.splitlines(), 1) if re.match(pattern, ln))


def test_binary_file_is_refused_naming_the_file(tmp_path):
    p = tmp_path / "picture.toml"
    p.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00binary")
    with pytest.raises(ScenarioError, match=r"picture\.toml: not a text file \(byte 0x89 at offset 0"):
        load_scenario(p)


def test_nul_byte_is_refused_with_its_line(tmp_path):
    text = DIRECT.read_text(encoding="utf-8").replace("[hub]", "[hub]\x00", 1)
    p = tmp_path / "nul.toml"
    p.write_text(text, encoding="utf-8")
    line = _line_of(text, r"^\[hub\]")
    with pytest.raises(ScenarioError, match=rf"nul\.toml:{line}: NUL byte"):
        load_scenario(p)


@pytest.mark.parametrize("key,value,expected", [
    ("mass_kg", "1e300", r"key 'hub\.mass_kg': must be <= 1e\+06 kg \(got 1e\+300\)"),
    ("mass_kg", "nan", r"key 'hub\.mass_kg': must be a finite number"),
    ("mass_kg", "-5.0", r"key 'hub\.mass_kg': must be > 0 kg"),
    ("inertia_kg_m2", "[[nan, 0, 0], [0, 1, 0], [0, 0, 1]]", r"key 'hub\.inertia_kg_m2\.0\.0': must be a finite number"),
    ("inertia_kg_m2", "[[1e300, 0, 0], [0, 1, 0], [0, 0, 1]]", r"key 'hub\.inertia_kg_m2\.0\.0': must be <= 1e\+09"),
    ("com_m", "[1e300, 0, 0]", r"key 'hub\.com_m\.0': must be <= 1000 m"),
])
def test_hub_values_beyond_physical_bounds_name_key_line_and_bound(tmp_path, key, value, expected):
    text = DIRECT.read_text(encoding="utf-8")
    lines = text.splitlines()
    hub = lines.index("[hub]")
    at = next((i for i in range(hub + 1, len(lines)) if lines[i].startswith(key + " ")), None)
    if at is None:  # the key is optional in the file: add it to the table
        lines.insert(hub + 1, f"{key} = {value}")
        at = hub + 1
    else:
        lines[at] = f"{key} = {value}"
    p = tmp_path / "bad.toml"
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    msg = str(info.value)
    assert f"bad.toml:{at + 1}:" in msg, msg
    assert re.search(expected, msg), msg
    assert "pydantic" not in msg and "Input should" not in msg


def test_attachment_beyond_a_kilometre_is_refused_before_any_linear_algebra(tmp_path):
    text = DIRECT.read_text(encoding="utf-8")
    data = tomllib.loads(text)
    name = next(iter(data["appendages"]))
    old = data["appendages"][name]["attachment_m"]
    pattern = r"^attachment_m\s*="
    lines = text.splitlines()
    start = lines.index(f"[appendages.{name}]")
    at = next(i for i in range(start, len(lines)) if re.match(pattern, lines[i]))
    lines[at] = f"attachment_m = [1e300, {old[1]}, {old[2]}]"
    p = tmp_path / "far.toml"
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(ScenarioError, match=rf"far\.toml:{at + 1}: key 'appendages\.{name}\.attachment_m\.0': "
                                            r"must be <= 1000 m"):
        load_scenario(p)


def _mutations():
    """(key path, new value) pairs over the direct-entry scenario's scalar and list values."""
    data = tomllib.loads(DIRECT.read_text(encoding="utf-8"))
    paths = []

    def walk(node, path):
        if isinstance(node, dict):
            for k, v in node.items():
                walk(v, path + (k,))
        elif isinstance(node, list) and node and not isinstance(node[0], (dict, list)):
            paths.append(path)
            for i in range(len(node)):
                paths.append(path + (i,))
        else:
            paths.append(path)

    walk(data, ())
    values = st.one_of(
        st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**12, 10**12), st.text(max_size=5),
        st.booleans(), st.lists(st.floats(-1e6, 1e6), max_size=4), st.just("<deleted>"),
    )
    return data, st.tuples(st.sampled_from(paths), values)


_DATA, _MUTATION = _mutations()


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f'"{k}" = {_toml_value(x)}' for k, x in v.items()) + "}"
    return repr(v)


def _dump(data: dict) -> str:
    """A small TOML writer for the mutated data (tables as inline tables under their top-level key)."""
    return "\n".join(f"{k} = {_toml_value(v)}" for k, v in data.items()) + "\n"


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mutations=st.lists(_MUTATION, min_size=1, max_size=3))
def test_random_mutations_give_a_scenario_or_a_scenario_error(tmp_path, mutations):
    import copy

    data = copy.deepcopy(_DATA)
    for path, value in mutations:
        node = data
        try:
            for k in path[:-1]:
                node = node[k]
            if value == "<deleted>":
                del node[path[-1]]
            else:
                node[path[-1]] = value
        except (KeyError, IndexError, TypeError):
            continue
    p = tmp_path / "mutated.toml"
    p.write_text(_dump(data), encoding="utf-8")
    try:
        s = load_scenario(p)
    except ScenarioError as exc:
        assert "mutated.toml" in str(exc) and "Traceback" not in str(exc)
        return
    try:
        sc = build_spacecraft(s)
    except ScenarioError as exc:
        assert "mutated.toml" in str(exc)
        return
    assert math.isfinite(sc.mass_properties().mass_kg)


def test_stated_bounds_are_the_ones_enforced():
    # the module's documented bounds (docstring) and its constants agree
    doc = scn.__doc__
    assert "1e6 kg" in doc and scn.MAX_MASS_KG == 1.0e6
    assert "1e9" in doc and scn.MAX_INERTIA_KG_M2 == 1.0e9
    assert "1 km" in doc and scn.MAX_LENGTH_M == 1.0e3
    assert "1e5 Hz" in doc and scn.MAX_MODE_FREQUENCY_HZ == 1.0e5
    assert "360 deg" in doc and scn.MAX_ANGLE_DEG == 360.0
