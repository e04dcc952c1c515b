"""The I/O layer: atomic writes with the user's umask, JSON, output checks, report folders of one run."""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import os
import stat
import subprocess
import sys
from pathlib import Path
from types import MappingProxyType
from typing import Any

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


# ----------------------------------------------------------------------------- the one JSON converter


class _Colour(enum.Enum):
    RED = "red"
    DEEP = np.int64(3)


@dataclasses.dataclass(frozen=True)
class _Part:
    value: Any
    when_s: tuple = (1.0, 2.0)


class _Result:
    def to_dict(self):
        return {"a": np.float32(0.5), "nested": _Part(np.arange(2))}


@pytest.mark.parametrize("value,expected", [
    (np.float64(0.1), 0.1), (np.float32(0.5), 0.5), (np.int64(7), 7), (np.bool_(True), True),
    (np.array([[1.0, 2.0], [3.0, 4.0]]), [[1.0, 2.0], [3.0, 4.0]]),
    (np.array([1, 2], dtype=np.int32), [1, 2]),
    ((1, (2, 3)), [1, [2, 3]]),
    ({3, 1, 2}, [1, 2, 3]), (frozenset({"b", "a"}), ["a", "b"]),
    (Path("/tmp/x.json"), "/tmp/x.json"),
    (_Colour.RED, "red"), (_Colour.DEEP, 3),
    ("text", "text"), (None, None), (True, True), (3, 3),
])
def test_to_jsonable_turns_each_kind_into_plain_json_data(value, expected):
    out = mbs_io.to_jsonable(value)
    assert out == expected
    # the plain Python types json writes without a fallback, not numpy ones
    assert type(out) is type(expected)


def test_to_jsonable_expands_mappings_dataclasses_and_results_recursively():
    proxy = MappingProxyType({"x": np.float64(1.5), 2: (np.int64(4),)})
    assert mbs_io.to_jsonable(proxy) == {"x": 1.5, "2": [4]}  # keys as str, the mapping a dict
    assert type(mbs_io.to_jsonable(proxy)) is dict
    assert mbs_io.to_jsonable(_Part(np.float64(2.0))) == {"value": 2.0, "when_s": [1.0, 2.0]}
    # an object with to_dict(): its to_dict(), whose values are converted in turn
    out = mbs_io.to_jsonable(_Result())
    assert out == {"a": 0.5, "nested": {"value": [0, 1], "when_s": [1.0, 2.0]}}
    assert type(out["a"]) is float
    # a class is not a result (its to_dict is not bound)
    with pytest.raises(TypeError, match="type"):
        mbs_io.to_jsonable(_Result)


def test_to_jsonable_refuses_what_it_does_not_know_naming_the_type():
    with pytest.raises(TypeError, match="not JSON serialisable: complex"):
        mbs_io.to_jsonable(1 + 2j)
    with pytest.raises(TypeError, match="not JSON serialisable: object"):
        mbs_io.dumps({"a": [object()]})


def test_nan_and_infinities_are_kept_by_the_converter_and_refused_by_the_writer():
    # the converter keeps the float (a result may hold NaN: a statistic not computed); the JSON
    # writers refuse it rather than write the invalid token NaN (json.dumps' allow_nan=False)
    assert math.isnan(mbs_io.to_jsonable(np.float64("nan")))
    assert mbs_io.to_jsonable([np.inf]) == [math.inf]
    for bad in (float("nan"), np.float64("inf"), np.array([1.0, -np.inf]), MappingProxyType({"v": math.nan})):
        with pytest.raises(ValueError, match="JSON compliant"):
            mbs_io.dumps({"x": bad})


def test_dumps_uses_the_converter_for_results_and_numpy_values():
    text = mbs_io.dumps({"r": _Result(), "p": MappingProxyType({"k": np.int64(1)})}, indent=None)
    assert text == '{"r": {"a": 0.5, "nested": {"value": [0, 1], "when_s": [1.0, 2.0]}}, "p": {"k": 1}}'


# ----------------------------------------------------------------------------- frozen fields


@dataclasses.dataclass(frozen=True)
class _Frozen:
    t_s: Any
    counts: Any
    optional: Any
    table: Any

    def __post_init__(self):
        mbs_io.freeze_fields(self, ("t_s", "optional"), mappings=("table",))
        mbs_io.freeze_fields(self, ("counts",), dtype=None, copy=False)


def test_freeze_fields_makes_arrays_read_only_and_mappings_proxies():
    t = np.array([0.0, 1.0])
    counts = np.array([1, 2], dtype=np.int64)
    table = {"a": 1}
    f = _Frozen([0, 1], counts, None, table)
    assert f.t_s.dtype == np.float64 and not f.t_s.flags.writeable
    np.testing.assert_array_equal(f.t_s, t)
    with pytest.raises(ValueError, match="read-only"):
        f.t_s[0] = 5.0
    # copy=False with the dtype kept: the caller's array itself, frozen in place (no copy of a large record)
    assert f.counts is counts and f.counts.dtype == np.int64 and not counts.flags.writeable
    assert f.optional is None
    assert isinstance(f.table, MappingProxyType)
    table["a"] = 2  # a copy: the object does not see the caller's later change
    assert f.table == {"a": 1}
    with pytest.raises(TypeError):
        f.table["a"] = 3  # type: ignore[index]
