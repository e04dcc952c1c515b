"""The error root of :mod:`mbs_io`.

Every error :mod:`mbs_io` raises for a path the user gave is a :class:`PathError`: an output
that cannot be written (``OutputPathError``; ``FolderInUseError`` for a report folder that
holds what another run or the user put there, ``OutputWriteError`` for a write that failed), an
input that cannot be read as a file (``InputFileError``). It is a ``ValueError``, so callers
that catch ``ValueError`` keep working. :mod:`mbs_jitter.errors` counts it among the input
errors the command line reports in one line.
"""

from __future__ import annotations

__all__ = ["PathError"]


class PathError(ValueError):
    """A path the project cannot use (an output not writable, an input not a readable file): names it and why."""
