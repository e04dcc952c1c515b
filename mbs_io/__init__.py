"""The one I/O layer under every package of the project (numpy only; xarray imported lazily).

Every file the project writes goes through here:

- :func:`atomic_path`, :func:`write_text`, :func:`write_bytes`, :func:`save_figure`: a temporary file in the
  target's folder, renamed onto the target only when it is complete (nothing half-written is
  ever seen), with the mode an ordinary ``open`` would give under the user's umask (0644 under
  umask 022), so a colleague can read the report;
- :func:`write_json`, :func:`to_jsonable`, :func:`dumps`: JSON with numpy values, paths, mappings,
  dataclasses and frozen result objects (anything with ``to_dict()``), the project's one converter;
- :func:`write_netcdf`, :func:`netcdf_engine`: netCDF-4/HDF5 files of xarray datasets, whose
  variables carry their ``units`` and the dataset its ``assumptions`` (checked here);
- :func:`toml_key_line`: the line of a key in a TOML text, for errors naming file, key and line;
- :func:`read_only`, :func:`freeze_fields`: a read-only numpy array, and the read-only arrays and
  mappings of a frozen result or model object;
- :func:`check_output`: an output path checked before any work starts;
- :func:`check_input_file`: an input path checked before it is opened (a regular file of a stated size:
  no FIFO, device, socket or folder);
- :func:`claim_folder`, :func:`seal_folder`: a report folder belongs to one run (a manifest of what it wrote,
  a lock held while the run writes).

``structures`` and ``nastran_io`` may use it: it imports nothing of the project.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import os
import stat
import tempfile
from collections.abc import Mapping
from contextlib import contextmanager
from pathlib import Path
from types import MappingProxyType
from typing import Any, Iterable, Iterator

import numpy as np

from mbs_io.errors import PathError

__all__ = [
    "atomic_path", "write_text", "write_bytes", "save_figure", "write_json", "to_jsonable", "fields_to_jsonable", "dumps", "file_mode",
    "write_netcdf", "netcdf_engine", "toml_key_line", "read_only", "freeze_fields", "check_output", "OutputPathError",
    "claim_folder", "seal_folder", "FolderInUseError", "MANIFEST_NAME", "check_input_file", "InputFileError", "OutputWriteError", "release_folder", "LOCK_NAME",
    "MAX_INPUT_BYTES",
]


def file_mode() -> int:
    """The mode a new file gets from ``open`` under the process's umask (``0o666 & ~umask``).

    Returns
    -------
    int
        the mode bits.
    """
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path``, renamed onto it only if the block completes.

    The folder is created if needed. The temporary file has the target's suffix (writers that
    choose a format by suffix work) and, once renamed, the mode of :func:`file_mode`. On any
    exception (Ctrl-C included) the temporary file is removed and ``path`` is untouched.

    Parameters
    ----------
    path : str or Path
        the target file.

    Yields
    ------
    Path
        the temporary file to write.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f".tmp{path.suffix}", dir=path.parent)
    except OSError as exc:
        raise OutputWriteError(f"{path}: cannot be written ({exc.strerror or exc}): nothing was written") from None
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, file_mode())
        os.replace(tmp_path, path)
    except OSError as exc:
        try:
            written = tmp_path.stat().st_size
        except OSError:
            written = 0
        kept = "its previous content is kept" if path.exists() else "it does not exist"
        raise OutputWriteError(f"{path}: could not be written ({exc.strerror or exc}, after {written} bytes): "
                               f"the partial file was removed, {kept}") from None
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (:func:`atomic_path`); returns ``path``.

    Parameters
    ----------
    path : str or Path
        the file.
    data : bytes
        its content.

    Returns
    -------
    Path
        the path written.
    """
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically (:func:`atomic_path`); returns ``path``.

    Parameters
    ----------
    path : str or Path
        the file.
    text : str
        its content.

    Returns
    -------
    Path
        the path written.
    """
    return write_bytes(path, text.encode("utf-8"))


def save_figure(fig: Any, path: str | Path, *, dpi: int = 120) -> Path:
    """Save a matplotlib figure as PNG to ``path`` atomically (:func:`atomic_path`); returns ``path``.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        the figure.
    path : str or Path
        the PNG file.
    dpi : int, optional
        the resolution, dots per inch.

    Returns
    -------
    Path
        the path written.
    """
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    return Path(path)


def to_jsonable(obj: Any) -> Any:
    """``obj`` as plain JSON data (dicts, lists, str, int, float, bool, None), recursively.

    - an object with ``to_dict()`` (a result; not a class): its ``to_dict()``, converted in turn;
    - a dataclass without one: its fields by name (:func:`fields_to_jsonable`);
    - a mapping (``dict``, ``MappingProxyType``, ...): a ``dict``, keys as ``str`` (a ``str`` key kept);
    - a list or tuple: a list; a set or frozenset: a sorted list;
    - a numpy array: nested lists (``tolist``); a numpy scalar: the Python scalar (``item``);
    - an enum member: its value, converted in turn;
    - a path (``os.PathLike``): its ``str``;
    - ``str``, ``int``, ``float``, ``bool``, ``None``: unchanged. NaN and infinities are kept as floats
      here; :func:`dumps` and :func:`write_json` refuse them (no invalid JSON is written).

    It is also the ``default`` of :func:`dumps` (``json`` calls it on what it cannot encode).

    Parameters
    ----------
    obj : object
        the value: a result, a container of values, a numpy value, a path, ...

    Returns
    -------
    object
        plain JSON data: a dict, a list, a str, an int, a float, a bool or None.

    Raises
    ------
    TypeError
        For anything else, naming its type (never a silent ``str``).
    """
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    if obj is None or isinstance(obj, (str, bool, int, float)):
        return obj
    if isinstance(obj, enum.Enum):
        return to_jsonable(obj.value)
    to_dict = getattr(obj, "to_dict", None)
    if callable(to_dict) and not isinstance(obj, type):
        return to_jsonable(to_dict())
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return fields_to_jsonable(obj)
    if isinstance(obj, Mapping):
        return {k if isinstance(k, str) else str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, (set, frozenset)):
        return [to_jsonable(v) for v in sorted(obj)]
    if isinstance(obj, os.PathLike):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def fields_to_jsonable(obj: Any) -> dict[str, Any]:
    """The fields of the dataclass instance ``obj`` by name, each through :func:`to_jsonable`.

    The ``to_dict()`` of a frozen result whose JSON is its fields.

    Parameters
    ----------
    obj : dataclass instance
        the result.

    Returns
    -------
    dict
        field name -> the field's value as plain JSON data.
    """
    return {f.name: to_jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}


def dumps(obj: Any, *, indent: int | None = 2) -> str:
    """JSON text of ``obj`` with :func:`to_jsonable` as fallback. NaN and infinities are refused.

    Parameters
    ----------
    obj : object
        the value.
    indent : int or None, optional
        the indentation (None: one line).

    Returns
    -------
    str
        the JSON text.
    """
    return json.dumps(obj, default=to_jsonable, indent=indent, allow_nan=False)


def write_json(obj: Any, path: str | Path) -> Path:
    """Write ``obj`` as JSON (:func:`dumps`, newline-terminated) to ``path`` atomically.

    Parameters
    ----------
    obj : object
        the value.
    path : str or Path
        the JSON file.

    Returns
    -------
    Path
        the path written.
    """
    return write_text(path, dumps(obj) + "\n")


def netcdf_engine() -> str:
    """The xarray engine for netCDF-4/HDF5: ``h5netcdf`` when h5py is installed, else ``netcdf4``.

    Returns
    -------
    str
        the engine's name.
    """
    import importlib.util

    return "h5netcdf" if importlib.util.find_spec("h5py") is not None else "netcdf4"


def write_netcdf(ds: Any, path: str | Path, *, compress: bool = True) -> Path:
    """Write an xarray Dataset to ``path`` (netCDF-4/HDF5) atomically.

    Every data variable must carry a ``units`` attribute and the dataset an ``assumptions``
    attribute: results carry their units and what they rest on.

    Parameters
    ----------
    ds : xarray.Dataset
        the dataset.
    path : str or Path
        the netCDF file.
    compress : bool, optional
        compress the data variables.

    Returns
    -------
    Path
        the path written.

    Raises
    ------
    ValueError
        Naming the variables without units, or the missing ``assumptions``.
    """
    no_units = [str(v) for v in ds.data_vars if "units" not in ds[v].attrs]
    if no_units:
        raise ValueError(f"{path}: data variables without a 'units' attribute: {no_units}")
    if not any(k.startswith("assumptions") for k in ds.attrs):
        raise ValueError(f"{path}: the dataset has no 'assumptions' attribute")
    enc = {v: {"zlib": True, "complevel": 4} for v in ds.data_vars} if compress else None
    engine = netcdf_engine()
    if engine == "h5netcdf":
        # built in memory, then written by Python: a full disk or a file-size limit is then an
        # error that names the file (HDF5 writing straight to a full disk can end the process)
        return write_bytes(path, bytes(ds.to_netcdf(engine=engine, encoding=enc)))
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine=engine, encoding=enc)
    return Path(path)


def _key_parts(key: str) -> list[str]:
    """The parts of a (dotted) TOML key; a quoted part keeps its dots (``"a.b".c`` is two parts)."""
    parts, cur, quote = [], "", None
    for ch in key.strip():
        if quote:
            if ch == quote:
                quote = None
            else:
                cur += ch
        elif ch in "\"'":
            quote = ch
        elif ch == ".":
            parts.append(cur.strip())
            cur = ""
        else:
            cur += ch
    parts.append(cur.strip())
    return parts


def toml_key_line(text: str, loc: tuple) -> int | None:
    """Line number (1-based) of the key at ``loc`` in a TOML text, or ``None``.

    ``loc`` is a key path such as ``("sadm", "mu")`` or ``("appendages", "north", "modal",
    "participation", 3)``; integer parts (list indices) are ignored. Tables (``[a.b]``),
    arrays of tables (``[[a]]``), dotted keys and inline keys are found; when the key itself
    is absent, the line of its nearest enclosing table or key is returned (an error about a
    missing key then points at the table that lacks it).

    Parameters
    ----------
    text : str
        the TOML text.
    loc : tuple
        the key path.

    Returns
    -------
    int or None
        the line number, 1-based; None when not even an enclosing table is found.
    """
    keys = [str(k) for k in loc if not isinstance(k, int)]
    if not keys:
        return None
    table: list[str] = []
    best = None
    for i, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if line.startswith("[") and line.endswith("]"):
            table = _key_parts(line.strip("[]"))
            if table == keys:
                best = i
            continue
        if "=" in line:
            key = line.split("=", 1)[0]
            path = table + _key_parts(key)
            if path == keys:
                return i
            if best is None and path[: len(keys)] == keys:
                best = i
    if best is None and len(keys) > 1:
        return toml_key_line(text, tuple(keys[:-1]))
    return best


def read_only(a: Any, dtype: Any = float, *, copy: bool = True) -> np.ndarray:
    """``a`` as a read-only numpy array of ``dtype`` (``None`` keeps the dtype).

    With ``copy=False`` an array that already has the dtype is frozen in place (large result
    arrays of a reader are not copied); anything else is converted first.

    Parameters
    ----------
    a : array_like
        the values.
    dtype : data-type or None, optional
        the array's dtype (None: kept).
    copy : bool, optional
        copy an array that already has the dtype (False: freeze it in place).

    Returns
    -------
    ndarray
        the read-only array.
    """
    arr = np.array(a, dtype=dtype, copy=True) if copy else np.asarray(a, dtype=dtype)
    arr.setflags(write=False)
    return arr


def freeze_fields(obj: Any, arrays: Iterable[str] = (), *, mappings: Iterable[str] = (), dtype: Any = float,
                  copy: bool = True) -> None:
    """Freeze fields of the frozen dataclass instance ``obj`` in place (its ``__post_init__``).

    Each field named in ``arrays`` becomes :func:`read_only` of its value (``dtype`` and ``copy`` as
    there; a field holding None stays None); each named in ``mappings`` a ``MappingProxyType`` of a
    ``dict`` copy of its value (later changes to the mapping given do not reach the object).

    Parameters
    ----------
    obj : dataclass instance
        the frozen object, from its ``__post_init__``.
    arrays : iterable of str, optional
        the names of the fields made read-only arrays.
    mappings : iterable of str, optional
        the names of the fields made read-only mappings.
    dtype : data-type or None, optional
        the arrays' dtype (None: each keeps its own), as in :func:`read_only`.
    copy : bool, optional
        copy an array that already has the dtype (False: freeze it in place), as in :func:`read_only`.
    """
    for name in arrays:
        value = getattr(obj, name)
        if value is not None:
            object.__setattr__(obj, name, read_only(value, dtype, copy=copy))
    for name in mappings:
        object.__setattr__(obj, name, MappingProxyType(dict(getattr(obj, name))))


class OutputPathError(PathError):
    """An output path that cannot be written: names the path and why."""


class OutputWriteError(OutputPathError):
    """A file that could not be written whole (a full disk, a file-size limit, an I/O error): names
    the file, the error, the bytes written before it and what is kept; no partial file is left."""


class InputFileError(PathError):
    """An input path that is not a readable regular file of a stated size: names the path and why.

    ``path`` and ``reason`` (e.g. ``"is a character device, not a file"``) are kept apart, so a
    reader can word the error its own way without parsing the message.

    Parameters
    ----------
    what : str
        what the file is (e.g. ``"f06 file"``), first in the message.
    path : str or path-like
        the path.
    reason : str
        why it cannot be read.
    """

    def __init__(self, what: str, path: Any, reason: str) -> None:
        self.what, self.path, self.reason = what, str(path), reason
        super().__init__(f"{what} {path}: {reason}".lstrip())

    def __reduce__(self):  # the three-part signature survives pickling (a worker's error)
        return (type(self), (self.what, self.path, self.reason))


#: the largest input file read by default, bytes (an f06 of a large model is a few GB at most)
MAX_INPUT_BYTES = 8 * 1024 ** 3

_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe): reading it could wait forever"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def check_input_file(path: str | Path, *, what: str = "input", max_bytes: int = MAX_INPUT_BYTES) -> Path:
    """Check, before reading, that ``path`` is a regular file of at most ``max_bytes``.

    A FIFO, a device (``/dev/zero``, ``/dev/urandom``), a socket or a folder is refused without
    being opened (reading a FIFO waits for a writer; a device never ends); so is a file larger
    than ``max_bytes``.

    Parameters
    ----------
    path : str or Path
        the input file.
    what : str, optional
        what the file is, named in the error.
    max_bytes : int, optional
        the largest size accepted, bytes.

    Returns
    -------
    Path
        the path.

    Raises
    ------
    InputFileError
        Naming ``what``, the path and the reason (the size and the limit for a large file).
    """
    p = Path(path).expanduser()
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise InputFileError(what, path, "no such file") from None
    except OSError as exc:
        raise InputFileError(what, path, f"cannot be read ({exc.strerror or exc})") from None
    for test, kind in _KINDS:
        if test(st.st_mode):
            raise InputFileError(what, path, f"is {kind}, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise InputFileError(what, path, "is not a regular file")
    if st.st_size > max_bytes:
        raise InputFileError(what, path, f"{st.st_size} bytes, more than the {max_bytes} bytes read at most")
    return p


_SYSTEM_TREES = ("/proc", "/sys", "/dev")
#: the folders of the system trees that are ordinary writable file systems (``/dev/shm``: a tmpfs)
_WRITABLE_SYSTEM_TREES = ("/dev/shm",)


def _under(path: str, trees: tuple[str, ...]) -> bool:
    return any(path == t or path.startswith(t + "/") for t in trees)


def check_output(path: str | Path, *, kind: str = "file", option: str = "output") -> Path:
    """Check, before any work starts, that ``path`` can be written as a ``kind`` (``"file"`` or ``"dir"``).

    A file target must not be an existing folder; a folder target must not be an existing file;
    neither may lie under /proc, /sys or /dev (but for the tmpfs /dev/shm); the nearest existing parent must be
    a writable folder. Nothing is created.

    Parameters
    ----------
    path : str or Path
        the output.
    kind : {'file', 'dir'}, optional
        what is written there.
    option : str, optional
        the option that gave the path, named in the error.

    Returns
    -------
    Path
        the path.

    Raises
    ------
    OutputPathError
        Naming ``option``, the path and the reason.
    """
    p = Path(path).expanduser()
    absolute = p.resolve(strict=False)
    if _under(str(absolute), _SYSTEM_TREES) and not _under(str(absolute), _WRITABLE_SYSTEM_TREES):
        raise OutputPathError(f"{option} {path}: cannot write under /{absolute.parts[1]}")
    if kind == "file" and p.is_dir():
        raise OutputPathError(f"{option} {path}: is a folder, expected a file name")
    if kind == "dir" and p.exists() and not p.is_dir():
        raise OutputPathError(f"{option} {path}: exists and is not a folder")
    parent = absolute if kind == "dir" and p.is_dir() else absolute.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise OutputPathError(f"{option} {path}: {parent} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputPathError(f"{option} {path}: {parent} is not writable")
    return p


#: the file by which a report folder says which command wrote it and what it holds
MANIFEST_NAME = ".mbs-jitter-manifest.json"


class FolderInUseError(OutputPathError):
    """A report folder that holds what another command (or the user) put there."""


def _manifest(path: Path) -> dict | None:
    try:
        data = json.loads((path / MANIFEST_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("files"), list) else None


#: the lock a run holds on its report folder from :func:`claim_folder` to :func:`seal_folder`
LOCK_NAME = ".mbs-jitter-lock"
_HELD: dict[str, int] = {}     # folder -> file descriptor of its lock, in this process


def _entries(path: Path) -> list[Path]:
    return sorted(p for p in path.rglob("*") if p.is_file() and p.name not in (MANIFEST_NAME, LOCK_NAME))


def _lock(folder: Path, option: str, path: Any) -> None:
    """Take the folder's lock (an exclusive ``flock`` on its lock file, released by
    :func:`seal_folder` or when the process ends, however it ends); a folder another run holds
    is refused, naming that run's process."""
    import fcntl

    key = str(folder.resolve())
    if key in _HELD:
        return
    lock = folder / LOCK_NAME
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        try:
            holder = os.read(fd, 64).decode("ascii", "replace").strip() or "?"
        except OSError:
            holder = "?"
        os.close(fd)
        raise FolderInUseError(f"{option} {path}: another run (process {holder}) is writing into this folder: wait "
                               "for it to end, or give another folder") from None
    os.ftruncate(fd, 0)
    os.write(fd, f"{os.getpid()}\n".encode())
    _HELD[key] = fd


def release_folder(path: str | Path) -> None:
    """Release this process's lock on a report folder (:func:`seal_folder` does; a run that
    stops without sealing may call it, or let the process's end release it).

    Parameters
    ----------
    path : str or Path
        the report folder.
    """
    import fcntl

    fd = _HELD.pop(str(Path(path).resolve()), None)
    if fd is not None:
        try:
            os.unlink(Path(path) / LOCK_NAME)
        except OSError:
            pass
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)


def _protected(folder: Path) -> str | None:
    """Why ``folder`` may never be emptied: it is, or holds, the working directory, HOME or /."""
    target = folder.resolve()
    places = {"/": Path("/")}
    try:
        places["the working directory"] = Path.cwd().resolve()
    except OSError:
        pass
    home = os.environ.get("HOME")
    if home:
        places["HOME"] = Path(home).resolve()
    for what, place in places.items():
        if place == target:
            return f"it is {what}" if what != "/" else "it is /"
        if place.is_relative_to(target):
            return f"it holds {what} ({place})"
    return None


_TRASH_PREFIX = ".mbs-jitter-removing-"


def _remove_all_or_none(files: list[Path], folder: Path, option: str, path: Any) -> None:
    """Remove ``files`` (inside ``folder``) all, or none of them: each is first renamed into one
    hidden folder inside ``folder`` (a rename fails where a removal would: a read-only folder,
    an immutable file, another mount); on the first failure the renamed ones are put back and
    the folder is refused, naming the file; then that hidden folder is deleted (a run
    interrupted meanwhile leaves it, and the next claim deletes it: it holds only files the
    project was removing)."""
    import shutil

    trash = Path(tempfile.mkdtemp(prefix=_TRASH_PREFIX, dir=folder))
    moved: list[tuple[Path, Path]] = []
    for k, f in enumerate(files):
        dest = trash / str(k)
        try:
            os.rename(f, dest)
        except OSError as exc:
            for orig, tmp in reversed(moved):
                os.rename(tmp, orig)
            trash.rmdir()
            raise FolderInUseError(
                f"{option} {path}: {f.relative_to(folder)} cannot be removed ({exc.strerror or exc}): nothing was "
                "removed; give another folder") from None
        moved.append((f, dest))
    shutil.rmtree(trash)


def _take(p: Path, command: str, overwrite: bool, option: str, path: Any, keep: Any = None) -> None:
    """The checks and removals of :func:`claim_folder` on an existing folder ``p`` (locked)."""
    if any(c.name not in (MANIFEST_NAME, LOCK_NAME) for c in p.iterdir()):
        why = _protected(p)
        if why is not None:
            raise FolderInUseError(f"{option} {path}: {why}: a report folder is never emptied there; give a new "
                                   "or empty folder")
        import shutil

        for stale in p.glob(_TRASH_PREFIX + "*"):   # an interrupted removal's files: the project's own
            shutil.rmtree(stale, ignore_errors=True)
        man = _manifest(p)
        if man is not None and man.get("command") != command and not overwrite:
            raise FolderInUseError(f"{option} {path}: the folder holds the report of '{man.get('command')}': give "
                                   "--overwrite to replace it, or another folder")
        entries = _entries(p)
        kept: set[str] = set()
        if keep is not None and (man is None or man.get("command") == command):
            kept = {f.relative_to(p).as_posix() for f in entries if keep(f.relative_to(p).as_posix())}
        if man is None:
            listed: set[str] = set()
        elif man.get("complete"):
            listed = {str(f) for f in man["files"]}
        else:
            # an incomplete manifest is a run that died while writing into the folder it had claimed
            listed = {f.relative_to(p).as_posix() for f in entries}
        extra = [f for f in entries if f.relative_to(p).as_posix() not in listed | kept]
        if extra:  # refused before anything is removed
            whose = "that the earlier run did not write" if man is not None else "that mbs-jitter did not write"
            raise FolderInUseError(
                f"{option} {path}: holds {len(extra)} file(s) {whose} (e.g. {extra[0].relative_to(p)}): "
                "mbs-jitter removes only what it wrote (even with --overwrite); move them, or give another folder")
        doomed = [p / rel for rel in sorted(listed - kept)]
        doomed = [f for f in doomed if f.is_file() and f.resolve().is_relative_to(p.resolve())]
        _remove_all_or_none(doomed, p, option, path)
        # the sub-folders the removed files were in, when that left them empty (no other folder)
        parents = {d for f in doomed for d in f.parents if d != p and d.is_relative_to(p)}
        for d in sorted(parents, key=lambda d: len(d.parts), reverse=True):
            if d.is_dir() and not any(d.iterdir()):
                d.rmdir()


def claim_folder(path: str | Path, *, command: str, overwrite: bool = False, option: str = "--out",
                 keep: Any = None) -> Path:
    """Make ``path`` the report folder of one run of ``command``, before any work starts.

    A report folder belongs to one run: files of an earlier run must not sit beside the new
    ones, and nothing the project did not write is ever removed. An absent or empty folder is
    taken as it is. A folder whose manifest says ``command`` wrote it has the files of that
    manifest removed (only those); another command's report is refused unless ``overwrite``,
    which then removes the files of its manifest (only those). A file that no manifest lists
    (the user's, or added by hand) is refused, with or without ``overwrite``: it is named, and
    nothing is removed. Before anything is removed, every file to remove is checked to be
    removable (a folder that cannot be emptied is not half emptied), and a folder that is or
    holds the working directory, HOME or / is refused. The run takes the folder's lock first
    (another run writing into it is refused, naming its process; the lock goes with the
    process however it ends, and :func:`seal_folder` releases it). The manifest is written at
    once (marked incomplete), so an interrupted run's folder is still recognised;
    :func:`seal_folder` completes it.

    ``keep`` (a predicate on a file's ``/``-separated path inside the folder) names the files of a
    store the run resumes (e.g. a campaign's samples): in a folder of ``command`` (or without a
    manifest) they are neither refused nor removed; every other file follows the rule above.

    Parameters
    ----------
    path : str or Path
        the report folder.
    command : str
        the command whose run claims it.
    overwrite : bool, optional
        take a folder another command wrote (only its manifest's files are removed).
    option : str, optional
        the option that gave the folder, named in an error.
    keep : callable or None, optional
        a predicate on a file's ``/``-separated path inside the folder: the files of a store
        the run resumes.

    Returns
    -------
    Path
        the folder.

    Raises
    ------
    FolderInUseError
        Naming ``option``, the folder, what it holds and the way out.
    """
    p = check_output(path, kind="dir", option=option)
    if p.is_dir():
        _lock(p, option, path)   # before looking at what it holds: a run writing into it is left alone
        try:
            _take(p, command, overwrite, option, path, keep)
        except BaseException:
            release_folder(p)    # refused: the folder is left as it was (no lock file either)
            raise
    p.mkdir(parents=True, exist_ok=True)
    _lock(p, option, path)
    write_json({"command": command, "complete": False, "files": []}, p / MANIFEST_NAME)
    return p


def seal_folder(path: str | Path, *, command: str) -> Path:
    """Write the manifest of a report folder claimed by :func:`claim_folder`: every file it now holds.

    Parameters
    ----------
    path : str or Path
        the report folder.
    command : str
        the command that claimed it.

    Returns
    -------
    Path
        the manifest written (the folder's lock is then released).
    """
    p = Path(path)
    files = [f.relative_to(p).as_posix() for f in _entries(p)]
    out = write_json({"command": command, "complete": True, "files": files}, p / MANIFEST_NAME)
    release_folder(p)
    return out
