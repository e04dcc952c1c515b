"""The command line swallows only the error hierarchy (``cli/_common.run_job``, ``mbs_jitter/errors.py``).

Bad input and a failed run end a command with exit 2 and one ``error:`` line (a failed run's
line says the run failed, not the input); anything else is a bug: exit 1 and its traceback.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from mbs_jitter.cli import app
from mbs_jitter.errors import SimulationError
from mbs_jitter.scenario import reference_scenario_path

runner = CliRunner()
F06 = Path(__file__).resolve().parents[1] / "data" / "nastran" / "pynastran_beam_modes" / "beam_modes.f06"


def _error_lines(res) -> list[str]:
    return [ln for ln in res.stderr.splitlines() if ln.strip()]


def test_a_bad_option_exits_2_with_one_line():
    res = runner.invoke(app, ["nastran", str(F06), "--units", "SI"])
    assert res.exit_code == 2, (res.output, res.exception)
    assert _error_lines(res) == ["error: --units = 'SI': must be given with --interface GRID (it is used only by the "
                                 "hybrid model at that grid)"]
    assert res.stdout == ""


def test_an_output_path_that_cannot_be_written_exits_2_with_one_line():
    res = runner.invoke(app, ["model", "--plot", "/proc/mbs-jitter-test.png"])
    assert res.exit_code == 2, (res.output, res.exception)
    assert _error_lines(res) == ["error: --plot /proc/mbs-jitter-test.png: cannot write under /proc"]


@pytest.mark.parametrize("bug", [np.linalg.LinAlgError("Singular matrix"), KeyError("subcase"),
                                 ValueError("operands could not be broadcast together with shapes (3,) (4,)"),
                                 IndexError("index 6 is out of bounds for axis 0 with size 6")],
                         ids=lambda e: type(e).__name__)
def test_an_internal_bug_exits_1_and_is_not_reported_as_bad_input(monkeypatch, bug):
    # numpy's LinAlgError and a bare ValueError are ValueErrors: they once passed for bad input (exit 2)
    import mbs_jitter.jobs.nastran as job

    def broken(*args, **kwargs):
        raise bug

    monkeypatch.setattr(job, "run_nastran", broken)
    res = runner.invoke(app, ["nastran", str(F06)])
    assert res.exit_code == 1, (res.output, res.exception)
    assert res.exception is bug  # not turned into a one-line input error
    assert not any(ln.startswith("error:") for ln in _error_lines(res)), res.stderr
    import traceback

    assert "in broken" in "".join(traceback.format_exception(*res.exc_info))


def test_an_internal_bug_prints_its_traceback(tmp_path):
    # the console script's path (mbs_jitter.cli.main), in a process of its own: Python prints the traceback
    code = ("import sys, numpy\n"
            "import mbs_jitter.jobs.nastran as job\n"
            "def broken(*args, **kwargs):\n"
            "    raise numpy.linalg.LinAlgError('Singular matrix')\n"
            "job.run_nastran = broken\n"
            f"sys.argv = ['mbs-jitter', 'nastran', {str(F06)!r}]\n"
            "from mbs_jitter.cli import main\n"
            "main()\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode == 1, out.stderr
    assert "Traceback (most recent call last)" in out.stderr
    assert 'in broken' in out.stderr
    assert out.stderr.strip().splitlines()[-1] == "numpy.linalg.LinAlgError: Singular matrix"
    assert "error:" not in out.stderr


def test_a_diverged_run_exits_2_saying_the_run_failed(tmp_path):
    # a current bound of 1 A is crossed in the first milliseconds of the start-up (tests/mbs_jitter/sadm/
    # test_sadm_kernel.py): the input is valid, the run fails
    text = reference_scenario_path().read_text(encoding="utf-8")
    scenario = tmp_path / "diverging.toml"
    scenario.write_text(text.replace("\n[sadm]\n", "\n[sadm]\ncurrent_bound_A = 1.0\n", 1), encoding="utf-8")
    res = runner.invoke(app, ["sadm", str(scenario), "--n-wings", "1"])
    assert res.exit_code == 2, (res.output, res.exception)
    (line,) = _error_lines(res)
    assert line.startswith("error: the run failed, not the input: SADM simulation diverged at t = ")
    assert "current_bound_A = 1.0 A" in line


def test_a_simulation_error_of_any_job_exits_2_with_one_line(monkeypatch):
    import mbs_jitter.jobs.nastran as job

    def diverges(*args, **kwargs):
        raise SimulationError("high-fidelity run: the Newton iterations of the step at t = 1.5 s did not converge")

    monkeypatch.setattr(job, "run_nastran", diverges)
    res = runner.invoke(app, ["nastran", str(F06)])
    assert res.exit_code == 2, (res.output, res.exception)
    assert _error_lines(res) == ["error: the run failed, not the input: high-fidelity run: the Newton iterations of "
                                 "the step at t = 1.5 s did not converge"]


def test_an_option_the_table_refuses_exits_2_with_one_line(tmp_path):
    # --metric fast against a campaign table with the mirror stage: the table's validation, said in one line
    # (it once came out as pydantic's multi-line text)
    table = tmp_path / "c.toml"
    table.write_text('[campaign]\nsamples = 2\nmirror = true\nfsm_delay_ms = 10.0\n[campaign.parameters]\n'
                     '"sadm.mu" = { values = [8] }\n', encoding="utf-8")
    res = runner.invoke(app, ["campaign", "--campaign", str(table), "--metric", "fast", "--out", str(tmp_path / "out")])
    assert res.exit_code == 2, (res.output, res.exception)
    (line,) = _error_lines(res)
    assert line.startswith("error: command line: key 'campaign': the mirror stage acts on the time-domain line of "
                           "sight: metric = \"time\" or \"both\" (not \"fast\")")
    assert not (tmp_path / "out").exists()  # refused before any work


def test_a_time_domain_window_the_table_refuses_is_an_option_error_before_the_lft():
    # --settle-s plus the [budget] RPE window (0.1 s) must stay below --duration-s: refused before the
    # LFT's minutes of work, naming the option (it once came after them, as pydantic's text)
    res = runner.invoke(app, ["lft", "--duration-s", "100.05", "--settle-s", "100"])
    assert res.exit_code == 2, (res.output, res.exception)
    assert _error_lines(res) == ["error: --settle-s = 100.0: must be below --duration-s less the RPE window, 99.95 s "
                                 "([budget] window_s = 0.1 s)"]


def test_a_figure_on_a_full_disk_exits_2_with_one_line_naming_the_file(tmp_path):
    # "model --plot" onto a full file system ended in the write error's traceback (exit 1): the
    # figure was written outside the command's error handling
    import os
    import shlex
    import shutil

    if shutil.which("unshare") is None:
        pytest.skip("no 'unshare' command: a small file system cannot be mounted for the full-disk case")
    disk = tmp_path / "disk"
    disk.mkdir()
    root = Path(__file__).resolve().parents[2]
    cmd = [sys.executable, "-m", "mbs_jitter", "model", str(root / "examples" / "direct_entry.toml"),
           "--plot", str(disk / "fig4.png")]
    res = subprocess.run(["unshare", "-m", "sh", "-c",
                          f"mount -t tmpfs -o size=16k tmpfs {shlex.quote(str(disk))} || exit 97\n"
                          f"echo mounted\nexec {shlex.join(cmd)}"], capture_output=True, text=True, timeout=300,
                         env={**os.environ, "PYTHONPATH": str(root)})
    if not res.stdout.startswith("mounted"):
        pytest.skip(f"a small tmpfs cannot be mounted here (needs root): {res.stderr.strip()[:200]}")
    assert res.returncode == 2, res.stderr
    assert res.stderr.count("\n") == 1, res.stderr
    assert res.stderr.startswith(f"error: {disk}/fig4.png: could not be written (No space left on device, after ")
    assert res.stderr.strip().endswith("the partial file was removed, it does not exist")
