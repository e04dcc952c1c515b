"""A report folder belongs to one run: a folder holding other files is refused before any work.

``budget --out``, ``hifi --out`` and ``demo --out`` claim their folder through
:func:`mbs_io.claim_folder` (the mechanics, replacing an earlier run of the same command, are
tested in ``tests/mbs_io``); here: the commands refuse, with exit 2 and one line, a folder of
files they did not write and remove nothing, with or without ``--overwrite`` (which replaces
only another command's report).
"""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from mbs_io import MANIFEST_NAME, claim_folder
from mbs_jitter.cli import app


@pytest.mark.parametrize("args", [
    ["budget", "--mu", "4", "--duration-s", "0.6", "--settle-s", "0.1"],
    ["hifi", "--duration-s", "0", "--compare-tilts", "0"],
    ["demo", "--budget-duration-s", "1"],
])
def test_a_folder_of_other_files_is_refused_before_any_work(tmp_path, args):
    out = tmp_path / "report"
    out.mkdir()
    (out / "notes.md").write_text("the user's own notes")
    res = CliRunner().invoke(app, args + ["--out", str(out)])
    assert res.exit_code == 2, res.output
    err = res.stderr.strip().splitlines()
    assert err == [f"error: --out {out}: holds 1 file(s) that mbs-jitter did not write (e.g. notes.md): "
                   "mbs-jitter removes only what it wrote (even with --overwrite); move them, or give another "
                   "folder"], res.stderr
    assert sorted(p.name for p in out.iterdir()) == ["notes.md"]
    # --overwrite does not remove the user's files either
    res = CliRunner().invoke(app, args + ["--out", str(out), "--overwrite"])
    assert res.exit_code == 2 and "removes only what it wrote" in res.stderr, res.output
    assert sorted(p.name for p in out.iterdir()) == ["notes.md"]


def test_another_commands_report_is_refused_naming_it(tmp_path):
    out = tmp_path / "report"
    claim_folder(out, command="hifi")
    (out / "hifi_table.md").write_text("a hifi report")
    res = CliRunner().invoke(app, ["budget", "--mu", "4", "--duration-s", "0.6", "--settle-s", "0.1", "--out", str(out)])
    assert res.exit_code == 2
    assert "the folder holds the report of 'hifi'" in res.stderr
    assert (out / "hifi_table.md").read_text() == "a hifi report" and (out / MANIFEST_NAME).is_file()
