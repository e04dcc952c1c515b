"""On-disk cache of meshes and reductions, keyed by a hash of their inputs.

The folder is ``$MBS_JITTER_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/mbs-jitter``
(``~/.cache/mbs-jitter`` by default); entries live in its ``structures``
subfolder. Every entry is one ``.npz`` file written to a temporary name in the
same folder and renamed, so a reader never sees a half-written entry. A
corrupt or unreadable entry is treated as absent (and rebuilt).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np

__all__ = ["CACHE_ENV", "CACHE_VERSION", "cache_dir", "cache_key", "load", "store"]

CACHE_ENV = "MBS_JITTER_CACHE_DIR"
#: bumped whenever the element formulations or the stored layout change
CACHE_VERSION = "structures-1"


def cache_dir() -> Path:
    """The cache folder for structural models (not created here).

    Returns
    -------
    Path: ``$MBS_JITTER_CACHE_DIR/structures``, else ``$XDG_CACHE_HOME/mbs-jitter/structures``
    (``~/.cache/mbs-jitter/structures``).
    """
    env = os.environ.get(CACHE_ENV)
    if env:
        base = Path(env)
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        base = (Path(xdg) if xdg else Path.home() / ".cache") / "mbs-jitter"
    return base / "structures"


def cache_key(kind: str, inputs: dict) -> str:
    """Key of a cache entry: the kind and a hash of the cache version and the inputs.

    Parameters
    ----------
    kind : entry kind (a file-name prefix), e.g. ``"solid"``.
    inputs : JSON-serialisable inputs (sorted keys; non-JSON values by ``repr``).

    Returns
    -------
    str, ``"<kind>-<24 hex digits of SHA-256>"``.
    """
    text = json.dumps({"kind": kind, "version": CACHE_VERSION, "inputs": inputs}, sort_keys=True, default=repr)
    return f"{kind}-{hashlib.sha256(text.encode()).hexdigest()[:24]}"


def load(key: str) -> dict[str, np.ndarray] | None:
    """Read a cache entry.

    Parameters
    ----------
    key : from :func:`cache_key`.

    Returns
    -------
    dict of the stored arrays, or ``None`` if absent or unreadable.
    """
    path = cache_dir() / f"{key}.npz"
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError):
        return None


def store(key: str, arrays: dict[str, np.ndarray]) -> Path:
    """Write a cache entry atomically (temporary file in the folder, then rename).

    Parameters
    ----------
    key : from :func:`cache_key`.
    arrays : arrays to store (numpy ``.npz``, no pickles).

    Returns
    -------
    Path of the entry.
    """
    folder = cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{key}.npz"
    fd, tmp = tempfile.mkstemp(prefix=f".{key}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **arrays)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
