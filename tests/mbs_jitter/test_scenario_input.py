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


# ----------------------------------------------------------------------------- the reliability issue's inputs


def _scenario_with(tmp_path, old: str, new: str, name: str = "bad.toml", count: int = 1):
    text = DIRECT.read_text(encoding="utf-8")
    assert old in text
    text = text.replace(old, new, count)
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p, text


def _one_error(p: Path) -> str:
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    msg = str(info.value)
    assert msg.startswith("invalid scenario:\n  "), msg
    lines = msg.splitlines()[1:]
    assert len(lines) == 1, msg
    return lines[0].strip()


@pytest.mark.parametrize("old,new,needle,expected", [
    ("mass_kg = 2500.0", "mass_kg = true", "mass_kg = true",
     "key 'hub.mass_kg': must be a number, not a boolean (got true)"),
    ("tilt_deg = 0.0", "tilt_deg = false", "tilt_deg = false",
     "key 'appendages.north_wing.joint.tilt_deg': must be a number, not a boolean (got false)"),
])
def test_a_boolean_where_a_number_is_expected_is_refused(tmp_path, old, new, needle, expected):
    p, text = _scenario_with(tmp_path, old, new)
    line = _line_of(text, rf"^.*{re.escape(needle)}")
    assert _one_error(p) == f"{p}:{line}: {expected}"


@pytest.mark.parametrize("table,expected", [
    ("[budget]\nwindow_s = true", "key 'budget.window_s': must be a number, not a boolean (got true)"),
    ("[budget]\nmu = [1, true]", "key 'budget.mu.1': must be a whole number, not a boolean (got true)"),
    ("[sadm]\nmu = true", "key 'sadm.mu': must be a whole number, not a boolean (got true)"),
    ("[aocs]\nattitude_reference_rad = [0.0, false, 0.0]",
     "key 'aocs.attitude_reference_rad.1': must be a number, not a boolean (got false)"),
])
def test_a_boolean_in_a_table_is_refused(tmp_path, table, expected):
    text = DIRECT.read_text(encoding="utf-8") + "\n" + table + "\n"
    p = tmp_path / "bad.toml"
    p.write_text(text, encoding="utf-8")
    line = len(text.splitlines())
    assert _one_error(p) == f"{p}:{line}: {expected}"


def test_micro_step_entries_beyond_the_limit_are_refused_at_once(tmp_path):
    import time

    from mbs_jitter.config.limits import MAX_LIST_ENTRIES

    text = DIRECT.read_text(encoding="utf-8") + "\n[budget]\nmu = [" + ", ".join(["4"] * 100_000) + "]\n"
    p = tmp_path / "bad.toml"
    p.write_text(text, encoding="utf-8")
    t0 = time.perf_counter()
    msg = _one_error(p)
    assert time.perf_counter() - t0 < 10.0
    assert msg.startswith(f"{p}:{len(text.splitlines())}: key 'budget.mu': must have at most {MAX_LIST_ENTRIES} item(s)")


@pytest.mark.parametrize("key", ["mu", "n_red"])
def test_a_repeated_sweep_entry_is_refused_naming_it(tmp_path, key):
    value = {"mu": "[1, 4, 4]", "n_red": "[160.0, 180.0, 160.0]"}[key]
    text = DIRECT.read_text(encoding="utf-8") + f"\n[budget]\n{key} = {value}\n"
    p = tmp_path / "bad.toml"
    p.write_text(text, encoding="utf-8")
    repeated = {"mu": "4", "n_red": "160"}[key]
    got = {"mu": "[1, 4, 4]", "n_red": "[160.0, 180.0, 160.0]"}[key]
    assert _one_error(p) == (f"{p}:{len(text.splitlines())}: key 'budget.{key}': repeats {repeated}: give each entry "
                             f"once (got {got})")


def test_a_wheel_series_of_too_many_harmonics_is_refused(tmp_path):
    from mbs_jitter.config.limits import MAX_HARMONICS

    n = 1000
    text = ('name = "w"\n[hub]\nmass_kg = 100.0\ninertia_kg_m2 = [[10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 10.0]]\n'
            "[sources.wheel_models.m]\npolar_inertia_kg_m2 = 0.05\n"
            f"radial_force = {{ harmonics = [{', '.join(str(1 + i * 0.01) for i in range(n))}], "
            f"coefficients = [{', '.join(['1e-6'] * n)}], unit = \"kg m\" }}\n")
    p = tmp_path / "bad.toml"
    p.write_text(text, encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    lines = [ln.strip().split(" (got ")[0] for ln in str(info.value).splitlines()[1:]]
    assert lines == [
        f"{p}:7: key 'sources.wheel_models.m.radial_force.harmonics': must have at most {MAX_HARMONICS} item(s)",
        f"{p}:7: key 'sources.wheel_models.m.radial_force.coefficients': must have at most {MAX_HARMONICS} item(s)"]


def test_a_coefficient_file_of_too_many_harmonics_is_refused(tmp_path):
    from mbs_jitter.config.limits import MAX_HARMONICS

    text = ('name = "w"\n[hub]\nmass_kg = 100.0\ninertia_kg_m2 = [[10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 10.0]]\n'
            '[sources.wheel_models.m]\npolar_inertia_kg_m2 = 0.05\nradial_force = { file = "rf.csv", unit = "kg m" }\n')
    (tmp_path / "rf.csv").write_text("h,c\n" + "".join(f"{1 + i * 0.01},1e-6\n" for i in range(1000)))
    p = tmp_path / "s.toml"
    p.write_text(text, encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    assert str(info.value) == f"{tmp_path / 'rf.csv'}: 1000 harmonics: at most {MAX_HARMONICS} in a series"


def test_too_many_typed_in_modes_are_refused(tmp_path):
    from mbs_jitter.config.limits import MAX_MODES

    n = 100_000
    text = DIRECT.read_text(encoding="utf-8")
    data = tomllib.loads(text)
    modal = data["appendages"]["antenna"]["modal"]
    lines = text.splitlines()
    start = lines.index("[appendages.antenna.modal]")
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("[")), len(lines))
    lines[start + 1:end] = [
        f"mass_kg = {modal['mass_kg']}", f"com_m = {modal['com_m']}", f"inertia_com_kg_m2 = {modal['inertia_com_kg_m2']}",
        "frequencies_hz = [" + ", ".join(["10.0"] * n) + "]", "zeta = 0.01",
        "participation = [" + ", ".join(["[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]"] * n) + "]"]
    p = tmp_path / "bad.toml"
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    got = [ln.strip().split(" (got ")[0] for ln in str(info.value).splitlines()[1:]]
    assert got == [f"{p}:{start + 5}: key 'appendages.antenna.modal.frequencies_hz': must have at most {MAX_MODES} "
                   "item(s)",
                   f"{p}:{start + 7}: key 'appendages.antenna.modal.participation': must have at most {MAX_MODES} "
                   "item(s)"]


@pytest.mark.parametrize("body", ["a = " + "[" * 1000 + "]" * 1000, "a = " + "{ b = " * 1000 + "1" + " }" * 1000,
                                  "a = " + "[" * 40 + "]" * 40])
def test_a_deeply_nested_file_is_refused_in_one_line(tmp_path, body):
    from mbs_jitter.config.limits import MAX_TOML_DEPTH

    p = tmp_path / "deep.toml"
    p.write_text(body + "\n", encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    assert str(info.value) == (f"{p}: tables and arrays nested more than {MAX_TOML_DEPTH} levels deep: a scenario "
                               "nests a few (e.g. appendages.<name>.modal.participation)")


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_a_device_as_a_scenario_is_refused_unread(device):
    with pytest.raises(ScenarioError) as info:
        load_scenario(device)
    assert str(info.value) == f"{device}: cannot read the scenario file: is a character device, not a file"


def _fifo(path: Path) -> Path:
    import os

    os.mkfifo(path)
    return path


FIFO_REASON = "is a FIFO (named pipe): reading it could wait forever, not a file"


def test_a_fifo_as_a_scenario_is_refused_without_waiting(tmp_path):
    import signal

    p = _fifo(tmp_path / "pipe.toml")

    def _hung(signum, frame):
        raise AssertionError("the FIFO was opened: the loader waits for a writer")

    old = signal.signal(signal.SIGALRM, _hung)
    signal.alarm(20)
    try:
        with pytest.raises(ScenarioError) as info:
            load_scenario(p)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    assert str(info.value) == f"{p}: cannot read the scenario file: {FIFO_REASON}"


@pytest.mark.parametrize("kind", ["fifo", "/dev/zero", "/dev/urandom"])
def test_a_fifo_or_a_device_as_a_coefficient_file_is_refused(tmp_path, kind):
    target = _fifo(tmp_path / "rf.csv") if kind == "fifo" else Path(kind)
    reason = FIFO_REASON if kind == "fifo" else "is a character device, not a file"
    text = ('name = "w"\n[hub]\nmass_kg = 100.0\ninertia_kg_m2 = [[10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 10.0]]\n'
            f'[sources.wheel_models.m]\npolar_inertia_kg_m2 = 0.05\nradial_force = {{ file = "{target}", unit = "kg m" }}\n')
    p = tmp_path / "s.toml"
    p.write_text(text, encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    assert str(info.value) == (f"{p}: sources.wheel_models.m.radial_force: cannot read the coefficient file "
                               f"{tmp_path / target}: {reason}")


@pytest.mark.parametrize("name", ["ant/enna", "ant enna", "ant:enna", "../antenna"])
def test_an_appendage_name_that_cannot_be_a_file_name_is_refused(tmp_path, name):
    p, text = _scenario_with(tmp_path, "appendages.antenna", f'appendages."{name}"', count=-1)
    line = _line_of(text, r'^\[appendages\."[^"]+"\]$')
    assert _one_error(p) == (f"{p}:{line}: key 'appendages.{name}': the name {name!r} is not a safe file name: an "
                             f"appendage name holds only letters, digits, '_' and '-' (got {name!r})")


def test_a_scenario_whose_file_name_holds_dots_loads(tmp_path):
    p = tmp_path / "my.case.toml"
    p.write_text(DIRECT.read_text(encoding="utf-8"), encoding="utf-8")
    s = load_scenario(p)
    assert s.source == str(p)
    assert build_spacecraft(s).name == s.name


def test_a_scenario_named_with_a_dot_builds_its_model(tmp_path):
    # python-control reserves '.' in system names: a scenario named "my.case" was refused by the
    # linear model (then exit 1 with a traceback); its systems are named "my_case", the scenario keeps its name
    from mbs_jitter import linear
    from mbs_jitter.scenario import build_spacecraft, load_scenario

    src = Path(__file__).resolve().parents[2] / "examples" / "direct_entry.toml"
    path = tmp_path / "dotted.toml"
    path.write_text(src.read_text().replace('name = "reference-direct-entry"', 'name = "my.case"', 1))
    sc = build_spacecraft(load_scenario(path))
    assert sc.name == "my.case"
    g = linear.inverse_model(sc)
    assert "my_case" in g.name and g.nstates > 0
