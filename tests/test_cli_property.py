"""Property test of the command line: a hostile option value gives exit 2 and one line, never a traceback.

For every command registered in :data:`mbs_jitter.cli.app` and every option that takes a
value, values no option can mean (NaN, infinities, 1e300, text where a number is expected,
paths under /proc) must be refused before any work: exit status 2, an ``error:`` line (or
click's usage error) that names the option, no traceback, and well within a time limit (a
value accepted silently would start the work and hit the limit). Random scenario mutations
are covered by ``tests/mbs_jitter/test_scenario_input.py``; this file covers the options.
The normal suite draws a short sample of the combinations, ``make test-all`` a long one.
"""

from __future__ import annotations

import signal
from contextlib import contextmanager
from pathlib import Path

import pytest
import typer.main
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from mbs_jitter.cli import app

COMMAND = typer.main.get_command(app)

#: values no numeric option can mean
BAD_NUMBERS = ("nan", "inf", "-inf", "1e300", "-1e300", "abc", "")
#: values no comma-separated list of numbers can mean
BAD_LISTS = ("abc", "nan", "1e300", ",", "", "1,,x")
#: output paths that cannot be written
BAD_OUTPUTS = ("/proc/mbs-jitter-test/out", "/proc/mbs-jitter-test.png")
#: input files that do not exist
MISSING_INPUT = "/nonexistent/mbs-jitter/input.toml"

#: options whose value is an output path, an input file, a free text, or a list of numbers
OUTPUT_OPTIONS = {"--out", "--plot", "--html", "--mu-plot"}
INPUT_OPTIONS = {"--campaign", "--deck", "--punch", "--result", "--nastran", "--space"}
LIST_OPTIONS = {"--mu", "--n-red", "--delays-ms", "--compare-tilts", "--tilts"}
#: options whose value names something of the scenario or a choice: an unknown name must be refused
NAME_OPTIONS = {"--appendage", "--units", "--mirror", "--fidelity", "--plan", "--metric", "--solver", "--bodies",
                "--joints", "--intersample", "--rerun", "--only"}
#: options left out, with the reason
SKIPPED = {
    "--scheduler": "an address: refusing a bad one means trying to connect (tested in the campaign's tests)",
    "--port": "a server port: binding is tested in the viewer's tests",
}


def _cases() -> list[tuple[str, str, str]]:
    cases = []
    for name, cmd in sorted(COMMAND.commands.items()):
        for p in cmd.params:
            if p.param_type_name != "option" or getattr(p, "is_flag", False) or p.name == "help":
                continue
            opt = max(p.opts, key=len)
            if opt in SKIPPED:
                continue
            if opt in OUTPUT_OPTIONS:
                values = BAD_OUTPUTS
            elif opt in INPUT_OPTIONS:
                values = (MISSING_INPUT,)
            elif opt in LIST_OPTIONS:
                values = BAD_LISTS
            elif opt in NAME_OPTIONS:
                values = ("no-such-name-xyz", "")
            else:  # numbers (every other option of the command line takes a number)
                values = BAD_NUMBERS
            cases += [(name, opt, v) for v in values]
    return cases


CASES = _cases()
#: the positional argument each command needs to reach its options
REQUIRED_ARGS = {"nastran": [str(Path(__file__).parent / "data" / "nastran" / "pynastran_beam_modes" / "beam_modes.f06")],
                 "fsm-identify": [MISSING_INPUT],
                 # a page, not a server that would wait for the browser
                 "view": ["--html", "/tmp/mbs-jitter-property-view.html"]}


@contextmanager
def _time_limit(seconds: int):
    def _raise(signum, frame):
        raise TimeoutError(f"no answer within {seconds} s: the value was accepted and the work started")

    old = signal.signal(signal.SIGALRM, _raise)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _check(command: str, option: str, value: str) -> None:
    args = [command] + REQUIRED_ARGS.get(command, []) + [option, value]
    with _time_limit(90):
        res = CliRunner().invoke(app, args)
    text = res.output + (res.stderr if res.stderr_bytes is not None else "")
    assert res.exit_code == 2, f"{args}: exit {res.exit_code}\n{text}\n{res.exception!r}"
    assert "Traceback" not in text, f"{args}: traceback\n{text}"
    assert not isinstance(res.exception, Exception) or isinstance(res.exception, SystemExit), (args, res.exception)
    lines = [ln for ln in text.splitlines() if ln.strip()]
    assert len(lines) <= 12, f"{args}: {len(lines)} lines of error\n{text}"
    if command != "fsm-identify":  # its missing DATA file is reported first
        assert option in text or option.lstrip("-") in text or "Invalid value" in text, f"{args}: option not named\n{text}"


def test_every_command_has_cases():
    named = {c for c, _, _ in CASES}
    assert named == {n for n, c in COMMAND.commands.items()
                     if any(p.param_type_name == "option" and not getattr(p, "is_flag", False)
                            and max(p.opts, key=len) not in SKIPPED for p in c.params)}
    assert len(CASES) > 100


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=st.sampled_from(CASES))
def test_hostile_option_value_exits_2_with_one_line(case):
    _check(*case)


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]} {c[1]} {c[2]!r}")
def test_every_hostile_option_value_exits_2(case):
    _check(*case)


#: commands that take a SCENARIO argument first
SCENARIO_COMMANDS = sorted(n for n, c in COMMAND.commands.items()
                           if any(p.param_type_name == "argument" and p.name == "scenario" for p in c.params))


@pytest.mark.parametrize("command", SCENARIO_COMMANDS)
def test_every_command_refuses_a_binary_scenario_in_one_line(tmp_path, command):
    bad = tmp_path / "scenario.toml"
    bad.write_bytes(bytes(range(256)) * 4)
    extra = {"view": ["--html", str(tmp_path / "v.html")], "structure": ["--appendage", "north_wing"]}
    args = [command, str(bad)] + extra.get(command, [])
    with _time_limit(90):
        res = CliRunner().invoke(app, args)
    assert res.exit_code == 2, (args, res.output, res.exception)
    assert res.stderr.strip().splitlines() == [f"error: {bad}: not a text file (byte 0x80 at offset 128 is not "
                                               "UTF-8): a scenario is a TOML text file"]


_DIRECT = Path(__file__).resolve().parents[1] / "examples" / "direct_entry.toml"


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(line=st.integers(min_value=0, max_value=200), junk=st.sampled_from(
    ["= 1", "mass_kg = -1", "[hub]", "x = nan", "attachment_m = [1e300, 0, 0]", "frequencies_hz = []",
     "zeta = 2.0", "tilt_deg = inf", "\"", "[appendages.ghost]", "model_of = \"nobody\"", ""]))
def test_model_on_a_mutated_scenario_gives_a_model_or_one_error(tmp_path, line, junk):
    lines = _DIRECT.read_text(encoding="utf-8").splitlines()
    at = min(line, len(lines))
    if junk and at < len(lines) and line % 2:
        lines[at] = junk  # a line replaced
    else:
        lines.insert(at, junk)  # a line added
    p = tmp_path / "mutated.toml"
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with _time_limit(90):
        res = CliRunner().invoke(app, ["model", str(p), "--json"])
    assert res.exit_code in (0, 2), (res.output, res.exception)
    assert "Traceback" not in res.output + res.stderr
    if res.exit_code == 2:
        assert "mutated.toml" in res.stderr


# ----------------------------------------------------------------------------- list options, windows, outputs

_runner = CliRunner()


@pytest.fixture
def no_case_runs(monkeypatch):
    """Fail the test if a budget case starts."""
    import mbs_jitter.budget.study as study

    def _ran(*args, **kwargs):
        raise AssertionError("a case ran")

    monkeypatch.setattr(study, "run_sweep", _ran)


def _errors(res) -> list[str]:
    return [ln for ln in res.stderr.splitlines() if ln.strip()]


@pytest.mark.parametrize("args,expected", [
    (["--mu", "4,4"], "error: --mu repeats 4: give each entry once"),
    (["--mu", "1,4,16,4"], "error: --mu repeats 4: give each entry once"),
    (["--n-red", "160,180,160.0"], "error: --n-red repeats 160.0: give each entry once"),
    (["--mu", ",".join(["4"] * 1000)], "error: --mu has 1000 entries: at most 64"),
])
def test_a_repeated_or_oversized_list_option_exits_2_before_any_case(no_case_runs, args, expected):
    res = _runner.invoke(app, ["budget", *args, "--duration-s", "20", "--settle-s", "5"])
    assert res.exit_code == 2, (res.output, res.exception)
    assert _errors(res) == [expected]
    assert res.stdout == ""


def test_a_window_shorter_than_two_structure_steps_exits_2_before_any_case(tmp_path, no_case_runs):
    from mbs_jitter.scenario import reference_scenario_path

    p = tmp_path / "w.toml"
    text = reference_scenario_path().read_text(encoding="utf-8")
    assert "\nwindow_s = 0.1\n" in text
    p.write_text(text.replace("\nwindow_s = 0.1\n", "\nwindow_s = 1e-9\n", 1), encoding="utf-8")
    line = p.read_text(encoding="utf-8").splitlines().index("[budget]") + 1
    res = _runner.invoke(app, ["budget", str(p), "--mu", "4", "--duration-s", "20", "--settle-s", "5"])
    assert res.exit_code == 2, (res.output, res.exception)
    assert [ln.strip() for ln in _errors(res)] == [
        "error: invalid scenario:",
        f"{p}:{line}: key 'budget': window_s = 1e-09 s is 5e-06 structure step(s) of structure_dt_s = 0.0002 s: the "
        "RPE window needs at least 2 steps (window_s >= 0.0004 s)"]


def test_a_scenario_file_name_with_dots_is_accepted(tmp_path):
    from mbs_jitter.scenario import reference_scenario_path

    p = tmp_path / "my.case.toml"
    p.write_text(reference_scenario_path().read_text(encoding="utf-8"), encoding="utf-8")
    res = _runner.invoke(app, ["model", str(p), "--json"])
    assert res.exit_code == 0, (res.output, res.exception)


def test_a_plot_into_dev_shm_is_accepted(tmp_path):
    import os
    import uuid

    if not os.path.isdir("/dev/shm") or not os.access("/dev/shm", os.W_OK):
        pytest.skip("no writable /dev/shm")
    target = Path("/dev/shm") / f"mbs-jitter-test-{uuid.uuid4().hex}.png"
    try:
        res = _runner.invoke(app, ["model", "--plot", str(target)])
        assert res.exit_code == 0, (res.output, res.exception)
        assert target.is_file()
    finally:
        target.unlink(missing_ok=True)
    res = _runner.invoke(app, ["model", "--plot", "/dev/mbs-jitter-test.png"])
    assert res.exit_code == 2
    assert _errors(res) == ["error: --plot /dev/mbs-jitter-test.png: cannot write under /dev"]
