"""The campaign store: one JSON file per finished sample plus an index, every write atomic.

Layout of ``OUT``: ``campaign.json`` (the campaign's definition, written once), ``samples/
sample_<index>.json`` (one per finished sample, ``status`` ``ok`` or ``failed``) and
``index.json`` (index -> status, rewritten after each sample). The sample files are the
truth: the index is rebuilt from them on opening, so a campaign stopped between a sample file
and the index loses nothing; a sample is written once (a second write of the same index is
refused), so nothing is duplicated.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Mapping

__all__ = ["CampaignStore", "StoreError", "atomic_write_json"]


class StoreError(ValueError):
    """A store that does not belong to this campaign, or a sample written twice."""


def atomic_write_json(obj: Any, path: Path) -> Path:
    """Write ``obj`` as JSON to a temporary file in ``path``'s folder, then rename it onto ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}-", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(obj, f, indent=1, allow_nan=True)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


class CampaignStore:
    """The results folder of one campaign.

    Parameters
    ----------
    out_dir : the folder (created if absent).
    definition : JSON-able definition of the campaign (scenario, table); a folder that holds
        another campaign's definition is refused with :class:`StoreError`.
    """

    def __init__(self, out_dir: str | Path, definition: Mapping[str, Any]) -> None:
        self.out_dir = Path(out_dir)
        self.samples_dir = self.out_dir / "samples"
        self.samples_dir.mkdir(parents=True, exist_ok=True)
        dpath = self.out_dir / "campaign.json"
        definition = json.loads(json.dumps(definition))
        if dpath.exists():
            old = json.loads(dpath.read_text(encoding="utf-8"))
            if old != definition:
                diff = sorted(k for k in set(old) | set(definition) if old.get(k) != definition.get(k))
                raise StoreError(f"{dpath}: the folder holds another campaign (differs in {', '.join(diff)}); "
                                 f"use another --out")
        else:
            atomic_write_json(definition, dpath)
        self.definition = definition
        self._status = {int(p.stem.split("_")[1]): json.loads(p.read_text(encoding="utf-8"))["status"]
                        for p in self.samples_dir.glob("sample_*.json")}
        self._write_index()

    def sample_path(self, index: int) -> Path:
        return self.samples_dir / f"sample_{int(index):07d}.json"

    def done(self) -> set[int]:
        """Indices of the stored samples (ok or failed)."""
        return set(self._status)

    def missing(self, n: int) -> list[int]:
        """Indices in ``0 .. n - 1`` not stored yet, ascending."""
        return [i for i in range(n) if i not in self._status]

    def write(self, index: int, record: Mapping[str, Any]) -> None:
        """Store sample ``index`` (its file, then the index); a second write is refused."""
        index = int(index)
        if index in self._status or self.sample_path(index).exists():
            raise StoreError(f"sample {index} is already stored in {self.samples_dir}")
        if record.get("status") not in ("ok", "failed"):
            raise StoreError(f"sample {index}: status must be 'ok' or 'failed', got {record.get('status')!r}")
        atomic_write_json({**record, "index": index}, self.sample_path(index))
        self._status[index] = record["status"]
        self._write_index()

    def _write_index(self) -> None:
        atomic_write_json({"samples": {str(i): s for i, s in sorted(self._status.items())}},
                          self.out_dir / "index.json")

    def records(self) -> list[dict]:
        """Every stored sample record, by ascending index."""
        return [json.loads(self.sample_path(i).read_text(encoding="utf-8")) for i in sorted(self._status)]
