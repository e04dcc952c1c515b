"""The I/O layer: atomic writes with the user's umask, JSON, output checks, report folders of one run."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mbs_io
from mbs_io import FolderInUseError, OutputPathError, claim_folder, seal_folder


def test_written_files_get_the_mode_of_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        p = mbs_io.write_text(tmp_path / "a.txt", "x")
        q = mbs_io.write_json({"v": np.float64(1.5)}, tmp_path / "b.json")
    finally:
        os.umask(old)
    # 0o666 & ~0o022 = 0o644: readable by the group and others, as open() would make it
    assert stat.S_IMODE(p.stat().st_mode) == 0o644
    assert stat.S_IMODE(q.stat().st_mode) == 0o644
    assert json.loads(q.read_text()) == {"v": 1.5}


def test_atomic_path_leaves_nothing_when_the_block_fails(tmp_path):
    target = tmp_path / "r.json"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with mbs_io.atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("interrupted")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.json"]


def test_json_refuses_nan_instead_of_writing_invalid_json(tmp_path):
    with pytest.raises(ValueError):
        mbs_io.write_json({"x": float("nan")}, tmp_path / "n.json")
    assert not (tmp_path / "n.json").exists()


@pytest.mark.parametrize("path,kind,reason", [("/proc/x/y.png", "file", "cannot write under /proc"),
                                              ("/etc/passwd", "dir", "exists and is not a folder")])
def test_check_output_refuses_before_any_work(path, kind, reason):
    with pytest.raises(OutputPathError, match=reason):
        mbs_io.check_output(path, kind=kind, option="--out")


def test_toml_key_line_finds_tables_dotted_and_nested_keys():
    text = "[a]\nx = 1\n[b.c]\ny.z = 2\nw = [1, 2]\n"
    assert mbs_io.toml_key_line(text, ("a", "x")) == 2
    assert mbs_io.toml_key_line(text, ("b", "c", "y", "z")) == 4
    assert mbs_io.toml_key_line(text, ("b", "c", "w", 1)) == 5
    assert mbs_io.toml_key_line(text, ("b", "c", "missing")) == 3  # the table that lacks it


def test_a_report_folder_belongs_to_one_run(tmp_path):
    out = tmp_path / "report"
    claim_folder(out, command="budget")
    (out / "cases").mkdir()
    (out / "cases" / "case_mu1.nc").write_text("mu 1")
    (out / "budget.json").write_text("{}")
    seal_folder(out, command="budget")
    # the same command again: the earlier run's files are gone, the folder is the new run's
    claim_folder(out, command="budget")
    assert [p.name for p in out.rglob("*") if p.is_file() and p.name != mbs_io.LOCK_NAME] == [mbs_io.MANIFEST_NAME]
    # another command's folder, or the user's files: refused, then replaced only when asked
    (out / "budget.json").write_text("{}")
    seal_folder(out, command="budget")
    with pytest.raises(FolderInUseError, match=r"--out .*report of 'budget'.*--overwrite"):
        claim_folder(out, command="hifi")
    claim_folder(out, command="hifi", overwrite=True)      # asked: the other report's files go, only those
    assert [p.name for p in out.rglob("*") if p.is_file() and p.name != mbs_io.LOCK_NAME] == [mbs_io.MANIFEST_NAME]
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    # the user's files are never removed, not even with overwrite
    for overwrite in (False, True):
        with pytest.raises(FolderInUseError, match=r"1 file\(s\) that mbs-jitter did not write \(e.g. notes.txt\)"):
            claim_folder(mine, command="budget", overwrite=overwrite)
        assert (mine / "notes.txt").read_text() == "keep"


def test_files_added_by_hand_to_a_report_folder_are_not_deleted(tmp_path):
    out = tmp_path / "r"
    claim_folder(out, command="budget")
    (out / "budget.json").write_text("{}")
    seal_folder(out, command="budget")
    (out / "my_notes.md").write_text("by hand")
    with pytest.raises(FolderInUseError, match="did not write"):
        claim_folder(out, command="budget")
    assert (out / "my_notes.md").read_text() == "by hand"
    assert (out / "budget.json").read_text() == "{}"  # refused before anything was removed


def test_a_run_that_died_before_sealing_is_still_its_commands(tmp_path):
    out = tmp_path / "r"
    claim_folder(out, command="hifi")
    (out / "hifi_run.nc").write_text("partial")  # the run died here: no seal_folder
    claim_folder(out, command="hifi")
    assert not (out / "hifi_run.nc").exists()
    (out / "hifi_run.nc").write_text("partial again")
    with pytest.raises(FolderInUseError, match="report of 'hifi'"):
        claim_folder(out, command="budget")
    (out / "hifi_run.nc").unlink()
    claim_folder(out, command="budget")  # only a manifest left: any command may take it


def test_toml_key_line_keeps_the_dots_of_quoted_keys():
    # a campaign parameter is a quoted dotted key: its own line, not its table's
    text = '[campaign.parameters]\ntilt_deg = { low = 0 }\n"appendages.x.mass_scale" = { low = 1 }\n[a."b.c"]\nd = 1\n'
    assert mbs_io.toml_key_line(text, ("campaign", "parameters", "appendages.x.mass_scale", "low")) == 3
    assert mbs_io.toml_key_line(text, ("a", "b.c", "d")) == 5


@pytest.mark.parametrize("where", ["cwd", "parent of cwd", "home", "parent of home"])
def test_a_folder_holding_the_working_directory_or_home_is_never_emptied(tmp_path, monkeypatch, where):
    # "budget --out .. --overwrite" from a subfolder once emptied the parent: the working directory,
    # HOME and their parents (and /) are refused whatever they hold, and nothing is removed
    base = tmp_path / "base"
    sub = base / "work"
    sub.mkdir(parents=True)
    claim_folder(base, command="budget")          # even a report folder of the same command
    (base / "budget.json").write_text("{}")
    seal_folder(base, command="budget")
    (sub / "data.txt").write_text("the user's")
    if where.endswith("cwd"):
        monkeypatch.chdir(sub if where == "parent of cwd" else base)
    else:
        monkeypatch.setenv("HOME", str(sub if where == "parent of home" else base))
    for overwrite in (False, True):
        with pytest.raises(FolderInUseError, match="a report folder is never emptied there"):
            claim_folder(base, command="budget", overwrite=overwrite)
    assert (base / "budget.json").is_file() and (sub / "data.txt").read_text() == "the user's"


def test_a_folder_that_cannot_be_emptied_is_not_half_emptied(tmp_path, monkeypatch):
    # an undeletable file (immutable, another mount; root's permissions do not stop it): the removal
    # renames every file first and puts them all back on the first failure
    out = tmp_path / "r"
    claim_folder(out, command="budget")
    for name in ("a.nc", "b.nc", "c.nc"):
        (out / name).write_text(name)
    seal_folder(out, command="budget")
    real = os.rename

    def rename(src, dst):
        if Path(src).name == "b.nc":
            raise PermissionError(1, "Operation not permitted")
        return real(src, dst)

    monkeypatch.setattr(os, "rename", rename)
    with pytest.raises(FolderInUseError, match=r"b.nc cannot be removed \(Operation not permitted\): nothing was removed"):
        claim_folder(out, command="budget")
    assert sorted(p.name for p in out.iterdir() if p.name != mbs_io.LOCK_NAME) == [mbs_io.MANIFEST_NAME, "a.nc", "b.nc",
                                                                                "c.nc"]
    assert (out / "a.nc").read_text() == "a.nc"
    monkeypatch.setattr(os, "rename", real)
    claim_folder(out, command="budget")
    assert [p.name for p in out.iterdir() if p.name != mbs_io.LOCK_NAME] == [mbs_io.MANIFEST_NAME]


def test_inputs_that_are_not_regular_files_are_refused_before_being_opened(tmp_path):
    # a FIFO waits forever for a writer, /dev/zero and /dev/urandom never end: refused by their
    # kind from os.stat, without being opened; a file over the limit by its size
    fifo = tmp_path / "scenario.toml"
    os.mkfifo(fifo)
    for path, why in ((fifo, "is a FIFO"), (Path("/dev/zero"), "is a character device"),
                      (Path("/dev/urandom"), "is a character device"), (tmp_path, "is a folder"),
                      (tmp_path / "absent.toml", "no such file")):
        with pytest.raises(mbs_io.InputFileError, match=f"scenario {path}: {why}"):
            mbs_io.check_input_file(path, what="scenario")
    big = tmp_path / "big.f06"
    big.write_bytes(b"x" * 2048)
    with pytest.raises(mbs_io.InputFileError, match=r"2048 bytes, more than the 1024 bytes read at most"):
        mbs_io.check_input_file(big, max_bytes=1024)
    assert mbs_io.check_input_file(big) == big


def test_a_write_past_a_file_size_limit_is_one_error_naming_the_file(tmp_path):
    # RLIMIT_FSIZE (what a full disk also gives, as ENOSPC): with SIGXFSZ ignored (the command
    # line does it) the write fails with EFBIG; the error names the file, the bytes written and
    # what is kept, and no partial or temporary file is left; netCDF is built in memory first,
    # so HDF5 never writes to the limited file itself
    code = ("import resource, signal, sys\n"
            "import numpy as np, xarray as xr\n"
            "import mbs_io\n"
            "signal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n"
            f"out = {str(tmp_path)!r}\n"
            "mbs_io.write_text(out + '/old.json', 'previous')\n"
            "resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))\n"
            "for name, write in (('old.json', lambda p: mbs_io.write_text(p, 'x' * 100000)),\n"
            "                    ('case.nc', lambda p: mbs_io.write_netcdf(xr.Dataset({'a': ('t', np.random.rand(20000), {'units': 'rad'})}, attrs={'assumptions': 'test'}), p, compress=False))):\n"
            "    try:\n"
            "        write(out + '/' + name)\n"
            "    except mbs_io.OutputWriteError as exc:\n"
            "        print(exc)\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.strip().splitlines()
    assert len(lines) == 2, res.stdout
    assert lines[0].startswith(f"{tmp_path}/old.json: could not be written (File too large, after 4096 bytes)")
    assert lines[0].endswith("its previous content is kept")
    assert lines[1].startswith(f"{tmp_path}/case.nc: could not be written (File too large")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.json"]
    assert (tmp_path / "old.json").read_text() == "previous"


def test_two_runs_into_one_folder_the_second_is_refused_naming_the_first(tmp_path):
    # two "budget --out" at once used to leave one run's report beside the other's cases: the
    # folder's lock is held from the claim to the seal (or the process's end, however it ends)
    out = tmp_path / "report"
    code = ("import sys, time, mbs_io\n"
            f"mbs_io.claim_folder({str(out)!r}, command='budget')\n"
            "print('claimed', flush=True)\n"
            "time.sleep(30)\n")
    first = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert first.stdout.readline().strip() == "claimed"
        with pytest.raises(FolderInUseError, match=rf"another run \(process {first.pid}\) is writing into this folder"):
            claim_folder(out, command="budget")
        assert sorted(p.name for p in out.iterdir()) == sorted([mbs_io.LOCK_NAME, mbs_io.MANIFEST_NAME])
    finally:
        first.kill()
        first.wait()
    # the first run was killed: its lock went with it, and its folder is taken
    claim_folder(out, command="budget")
    (out / "budget.json").write_text("{}")
    seal_folder(out, command="budget")
    assert not (out / mbs_io.LOCK_NAME).exists()
    assert json.loads((out / mbs_io.MANIFEST_NAME).read_text())["files"] == ["budget.json"]


def test_a_refused_folder_is_left_as_it_was(tmp_path):
    # the lock taken to inspect a folder goes when the folder is refused: the user's folder holds
    # exactly what it held
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    with pytest.raises(FolderInUseError):
        claim_folder(mine, command="budget", overwrite=True)
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]


def test_check_output_allows_the_tmpfs_dev_shm_but_not_the_rest_of_dev():
    if not os.path.isdir("/dev/shm") or not os.access("/dev/shm", os.W_OK):
        pytest.skip("no writable /dev/shm")
    assert mbs_io.check_output("/dev/shm/mbs-jitter-plot.png", kind="file", option="--plot") == \
        Path("/dev/shm/mbs-jitter-plot.png")
    assert mbs_io.check_output("/dev/shm/mbs-jitter-report", kind="dir", option="--plot")
    for path in ("/dev/null-folder/x.png", "/dev/shmx/x.png"):
        with pytest.raises(mbs_io.OutputPathError) as info:
            mbs_io.check_output(path, kind="file", option="--plot")
        assert str(info.value) == f"--plot {path}: cannot write under /dev"


def test_an_input_file_error_keeps_its_reason_apart_and_pickles():
    # readers word the error their own way from .reason (no parsing of the message); a worker's
    # error crosses the process boundary whole
    import pickle

    with pytest.raises(mbs_io.InputFileError) as info:
        mbs_io.check_input_file("/dev/zero", what="scenario")
    exc = info.value
    assert (exc.path, exc.reason) == ("/dev/zero", "is a character device, not a file")
    back = pickle.loads(pickle.dumps(exc))
    assert str(back) == str(exc) == "scenario /dev/zero: is a character device, not a file"
    assert back.reason == exc.reason


def run_on_a_small_disk(script: str, disk: Path, size: str = "64k") -> subprocess.CompletedProcess:
    """``script`` (sh) run with a tmpfs of ``size`` mounted on ``disk``, in a mount namespace of its
    own (the mount goes with the process however it ends); skips when the machine does not allow it
    (mounting needs root, and ``unshare``)."""
    import shlex
    import shutil

    if shutil.which("unshare") is None:
        pytest.skip("no 'unshare' command: a small file system cannot be mounted for the full-disk case")
    disk.mkdir(exist_ok=True)
    res = subprocess.run(["unshare", "-m", "sh", "-c",
                          f"mount -t tmpfs -o size={size} tmpfs {shlex.quote(str(disk))} || exit 97\n"
                          f"echo mounted\n{script}"], capture_output=True, text=True, timeout=300)
    if not res.stdout.startswith("mounted"):
        pytest.skip(f"a small tmpfs cannot be mounted here (needs root): {res.stderr.strip()[:200]}")
    return res


def test_a_full_disk_is_one_error_naming_the_file_and_keeps_what_was_there(tmp_path):
    # a real full file system (ENOSPC, where the file-size limit above gives EFBIG): the error
    # names the file, the bytes written and what is kept; no partial or temporary file is left
    disk = tmp_path / "disk"
    code = ("import os, sys\n"
            "import numpy as np, xarray as xr\n"
            "import mbs_io\n"
            "out = sys.argv[1]\n"
            "mbs_io.write_text(out + '/old.json', 'previous')\n"
            "for name, write in (('old.json', lambda p: mbs_io.write_text(p, 'x' * 200000)),\n"
            "                    ('case.nc', lambda p: mbs_io.write_netcdf(xr.Dataset({'a': ('t', np.random.rand(40000), {'units': 'rad'})}, attrs={'assumptions': 'test'}), p, compress=False))):\n"
            "    try:\n"
            "        write(out + '/' + name)\n"
            "    except mbs_io.OutputWriteError as exc:\n"
            "        print(exc)\n"
            "print(sorted(os.listdir(out)), open(out + '/old.json').read())\n")
    import shlex

    res = run_on_a_small_disk(f"exec {shlex.quote(sys.executable)} -c {shlex.quote(code)} {shlex.quote(str(disk))}",
                              disk)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.strip().splitlines()[1:]
    assert len(lines) == 3, res.stdout
    assert lines[0].startswith(f"{disk}/old.json: could not be written (No space left on device, after ")
    assert lines[0].endswith("the partial file was removed, its previous content is kept")
    assert lines[1].startswith(f"{disk}/case.nc: could not be written (No space left on device, after ")
    assert lines[1].endswith("the partial file was removed, it does not exist")
    assert lines[2] == "['old.json'] previous"
