"""On-disk cache of meshes and reductions, keyed by the content of their inputs and of the code.

The folder is ``$MBS_JITTER_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/mbs-jitter``
(``~/.cache/mbs-jitter`` by default); entries live in its ``structures``
subfolder. Every entry is one ``.npz`` file written atomically (:func:`mbs_io.write_bytes`'
temporary file and rename), so a reader never sees a half-written entry. A corrupt or
unreadable entry is treated as absent (and rebuilt).

The key of an entry is a hash of its inputs and of the code that builds it: the syntax
trees of the source files of :data:`CODE_MODULES` without their docstrings, the Python
version and the versions of numpy, scipy and NGSolve (:func:`code_fingerprint`). Any change
of an element formulation, a reduction or the stored layout therefore gives new keys:
nothing is ever read from a model built by other code, and there is no version number to
remember to bump. A docstring, a comment or the layout of a line is not code: editing one
keeps the keys, so it does not rebuild the models (a rebuild is not bitwise reproducible).
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib.metadata
import importlib.util
import io
import json
import os
import sys
import zipfile
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from mbs_io import OutputPathError, write_bytes

__all__ = ["CACHE_ENV", "CODE_MODULES", "cache_dir", "cache_key", "code_fingerprint", "load", "store"]

CACHE_ENV = "MBS_JITTER_CACHE_DIR"
#: the modules whose source builds the cached meshes and models (their code is in every key)
CODE_MODULES = ("structures.beam", "structures.fem", "structures.solid", "structures.modal", "structures.hybrid",
                "structures.reference", "structures.cache")
#: the libraries whose versions are in every key (numerics may change between releases)
LIBRARIES = ("numpy", "scipy", "ngsolve")


def _version(dist: str) -> str:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return "absent"


def code_fingerprint(files: Iterable[str | Path] | None = None, libraries: Iterable[str] = LIBRARIES) -> str:
    """SHA-256 of the code of the source files, of the Python version and of the library versions.

    The code of a file is :func:`ast.dump` of its syntax tree without docstrings
    (:func:`_code_text`): comments, blank lines, line breaks and docstrings are not in it, so
    editing them keeps the fingerprint; any change of a statement, a constant or a name changes
    it. The dump of a tree may change between Python releases (the format of :mod:`ast` is the
    interpreter's), so the Python version (major.minor) is hashed too.

    Parameters
    ----------
    files : iterable[str or Path] or None, optional
        source files (default: those of :data:`CODE_MODULES`, found without importing them).
    libraries : iterable[str], optional
        distributions whose installed versions count.

    Returns
    -------
    str
        64 hex digits.

    Raises
    ------
    ValueError
        A file that does not parse as Python (named, with the line).
    """
    if files is None:
        return _default_fingerprint()
    h = hashlib.sha256()
    for f in files:
        data = _code_text(Path(f)).encode()
        h.update(Path(f).name.encode() + b"\0" + len(data).to_bytes(8, "little") + data)
    h.update(f"python=={sys.version_info.major}.{sys.version_info.minor}\n".encode())
    for lib in libraries:
        h.update(f"{lib}=={_version(lib)}\n".encode())
    return h.hexdigest()


def _code_text(path: Path) -> str:
    """:func:`ast.dump` of the module in ``path`` with every string-literal statement removed.

    A string literal standing alone as a statement does nothing when run; it is the docstring of
    a module, class or function when it comes first in its body, else an attribute docstring.
    Removing them all leaves the code. Positions (line, column) are not in the dump.

    A file that does not parse raises (no fallback to its bytes): it cannot be imported, so no
    model is built from it, and a key on its text would again move with its docstrings.
    """
    try:
        tree = ast.parse(path.read_bytes(), filename=str(path))
    except (SyntaxError, ValueError) as exc:  # ValueError: null bytes, undecodable text
        where = f", line {exc.lineno}" if isinstance(exc, SyntaxError) and exc.lineno else ""
        msg = exc.msg if isinstance(exc, SyntaxError) else str(exc)
        raise ValueError(f"structures.cache: {path} does not parse as Python ({msg}{where}); the cache key "
                         "is the code's syntax tree, so every file of the key must be valid Python source") from exc
    for node in ast.walk(tree):
        for field in ("body", "orelse", "finalbody"):
            block = getattr(node, field, None)
            if isinstance(block, list):
                block[:] = [s for s in block if not (isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant)
                                                     and isinstance(s.value.value, str))]
    return ast.dump(tree)


@functools.lru_cache(maxsize=1)
def _default_fingerprint() -> str:
    files = []
    for name in CODE_MODULES:
        spec = importlib.util.find_spec(name)
        if spec is None or spec.origin is None:
            raise ImportError(f"structures.cache: cannot find the source of {name}")
        files.append(spec.origin)
    return code_fingerprint(files)


def cache_dir() -> Path:
    """The cache folder for structural models (not created here).

    Returns
    -------
    Path
        ``$MBS_JITTER_CACHE_DIR/structures``, else ``$XDG_CACHE_HOME/mbs-jitter/structures``
        (``~/.cache/mbs-jitter/structures``).
    """
    env = os.environ.get(CACHE_ENV)
    if env:
        base = Path(env)
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        base = (Path(xdg) if xdg else Path.home() / ".cache") / "mbs-jitter"
    return base / "structures"


def cache_key(kind: str, inputs: dict, code: str | None = None) -> str:
    """Key of a cache entry: the kind and a hash of the inputs and of the code.

    Parameters
    ----------
    kind : str
        entry kind (a file-name prefix), e.g. ``"solid"``.
    inputs : dict
        JSON-serialisable inputs (sorted keys; non-JSON values by ``repr``).
    code : str or None, optional
        fingerprint of the code (default :func:`code_fingerprint` of :data:`CODE_MODULES`).

    Returns
    -------
    str
        ``"<kind>-<24 hex digits of SHA-256>"``.
    """
    code = code_fingerprint() if code is None else code
    text = json.dumps({"kind": kind, "code": code, "inputs": inputs}, sort_keys=True, default=repr)
    return f"{kind}-{hashlib.sha256(text.encode()).hexdigest()[:24]}"


def load(key: str) -> dict[str, np.ndarray] | None:
    """Read a cache entry.

    Parameters
    ----------
    key : str
        from :func:`cache_key`.

    Returns
    -------
    dict[str, ndarray] or None
        dict of the stored arrays, or ``None`` if absent or unreadable.
    """
    path = cache_dir() / f"{key}.npz"
    if _FALLBACK and not path.is_file():
        path = _FALLBACK[0] / f"{key}.npz"
    try:
        if not path.is_file():
            return None
    except OSError:          # a cache "folder" that is a file, or unreadable: nothing cached there
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError):
        return None


def store(key: str, arrays: dict[str, np.ndarray]) -> Path:
    """Write a cache entry atomically (:func:`mbs_io.write_bytes`: temporary file, then rename).

    Parameters
    ----------
    key : str
        from :func:`cache_key`.
    arrays : dict[str, ndarray]
        arrays to store (numpy ``.npz``, no pickles).

    Returns
    -------
    Path
        Path of the entry.
    """
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    data = buf.getvalue()
    if _FALLBACK:
        return write_bytes(_FALLBACK[0] / f"{key}.npz", data)
    target = cache_dir()
    try:
        return write_bytes(target / f"{key}.npz", data)
    except (OSError, OutputPathError) as exc:
        return write_bytes(_fallback(target, exc) / f"{key}.npz", data)


#: the temporary cache folder of this process, once the configured one could not be written
_FALLBACK: list[Path] = []


def _fallback(target: Path, exc: Exception) -> Path:
    """A temporary cache folder for the rest of the process, said in one warning line: the
    configured folder is a file, read-only, under /proc, or HOME is read-only."""
    import sys
    import tempfile

    folder = Path(tempfile.mkdtemp(prefix="mbs-jitter-cache-")) / "structures"
    folder.mkdir()
    _FALLBACK.append(folder)
    why = str(exc)
    if isinstance(exc, OSError):
        why = exc.strerror or why
    else:  # "<path>: cannot be written (<reason>): ...": the reason alone, not the sentence around it
        import re

        found = re.search(r"cannot be written \((.+?)\)", why)
        why = found.group(1) if found else why.split(": ", 1)[-1]
    sys.stderr.write(f"warning: the finite-element cache {target} cannot be written ({why}): this run caches in "
                     f"{folder} (set {CACHE_ENV} to a writable folder to keep the models)\n")
    return folder
