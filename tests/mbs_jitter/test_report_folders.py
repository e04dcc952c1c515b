"""A report folder belongs to one run: a folder holding other files is refused before any work.

``budget --out``, ``hifi --out``, ``demo --out`` and ``validate --out`` claim their folder through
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
    ["validate", "--only", "beam"],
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


def test_a_case_written_onto_a_full_disk_is_one_line_and_the_folder_holds_only_its_manifest(tmp_path):
    # a full file system while a case is written (reported: a segfault or a traceback): exit 2, one
    # line naming the case file, the bytes written and what is kept; no partial file is left. A
    # 16 kB tmpfs in a mount namespace of the test's own; skipped, saying why, where mounting is
    # not allowed (the file-size limit of tests/mbs_io stays the tested path then)
    import json
    import os
    import shlex
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    if shutil.which("unshare") is None:
        pytest.skip("no 'unshare' command: a small file system cannot be mounted for the full-disk case")
    disk = tmp_path / "disk"
    disk.mkdir()
    root = Path(__file__).resolve().parents[2]
    cmd = [sys.executable, "-m", "mbs_jitter", "budget", str(root / "examples" / "direct_entry.toml"), "--mu", "4",
           "--duration-s", "0.6", "--settle-s", "0.1", "--workers", "1", "--out", str(disk / "report")]
    script = (f"mount -t tmpfs -o size=16k tmpfs {shlex.quote(str(disk))} || exit 97\necho mounted\n"
              f"{shlex.join(cmd)}\necho rc=$?\n"
              f"ls -A {shlex.quote(str(disk / 'report'))} {shlex.quote(str(disk / 'report' / 'cases'))}\n"
              f"cat {shlex.quote(str(disk / 'report' / MANIFEST_NAME))}\n")
    res = subprocess.run(["unshare", "-m", "sh", "-c", script], capture_output=True, text=True, timeout=600,
                         env={**os.environ, "PYTHONPATH": str(root)})
    if not res.stdout.startswith("mounted"):
        pytest.skip(f"a small tmpfs cannot be mounted here (needs root): {res.stderr.strip()[:200]}")
    out = res.stdout.splitlines()
    assert out[1] == "rc=2", res.stdout + res.stderr
    errors = [ln for ln in res.stderr.splitlines() if ln.startswith("error:")]
    assert len(errors) == 1 and "Traceback" not in res.stderr, res.stderr
    case = disk / "report" / "cases" / "case_nred180_mu4.nc"
    assert errors[0].startswith(f"error: {case}: could not be written (No space left on device, after ")
    assert errors[0].endswith("the partial file was removed, it does not exist")
    listing = "\n".join(out[2:])
    assert ".nc" not in listing and ".tmp" not in listing          # no partial case, no temporary file
    manifest = json.loads(listing[listing.index("{"):])
    assert manifest["command"] == "budget" and manifest["files"] == []
