"""The campaign store: one JSON file per finished sample plus an index, every write atomic.

Layout of ``OUT``: ``campaign.json`` (the campaign's definition, written once), ``samples/
sample_<index>.json`` (one per finished sample, ``status`` ``ok`` or ``failed``) and
``index.json`` (index -> status). The sample files are the truth: the index is rebuilt from
them on opening, so a campaign stopped between a sample file and the index loses nothing; a
sample is written once (a second write of the same index is refused), so nothing is
duplicated. The index is rewritten at most once per ``index_interval_s`` while samples arrive
(rewriting it after each of 100000 samples would write it 100000 times) and by
:meth:`CampaignStore.flush` at the end of a run. Every file goes through :func:`mbs_io.write_json`
(atomic, mode 0644 under umask 022).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any, Mapping

from mbs_io import dumps, write_json
from mbs_jitter.errors import InputError

__all__ = ["CampaignStore", "StoreError"]


class StoreError(InputError):
    """A store that does not belong to this campaign, or a sample written twice."""


class CampaignStore:
    """The results folder of one campaign.

    Parameters
    ----------
    out_dir : the folder (created if absent).
    definition : JSON-able definition of the campaign (scenario, table); a folder that holds
        another campaign's definition is refused with :class:`StoreError`. When it has a
        ``digest`` (the content of the validated scenario and table), the digest alone identifies
        the campaign (the other keys say where it came from) and the error names both digests.
    index_interval_s : least time between two rewrites of ``index.json`` while samples arrive [s]
        (0: after every sample).
    """

    def __init__(self, out_dir: str | Path, definition: Mapping[str, Any], *, index_interval_s: float = 1.0) -> None:
        self.out_dir = Path(out_dir)
        self.samples_dir = self.out_dir / "samples"
        self.samples_dir.mkdir(parents=True, exist_ok=True)
        dpath = self.out_dir / "campaign.json"
        definition = json.loads(dumps(definition))
        if dpath.exists():
            old = json.loads(dpath.read_text(encoding="utf-8"))
            if "digest" in definition and old.get("digest") != definition["digest"]:
                raise StoreError(
                    f"{dpath}: the folder holds another campaign: stored digest {old.get('digest') or '(none)'} "
                    f"(scenario {old.get('scenario', '?')}), this campaign's {definition['digest']} (scenario "
                    f"{definition.get('scenario', '?')}): the scenario or the [campaign] table changed; use another "
                    f"--out")
            if "digest" not in definition and old != definition:
                diff = sorted(k for k in set(old) | set(definition) if old.get(k) != definition.get(k))
                raise StoreError(f"{dpath}: the folder holds another campaign (differs in {', '.join(diff)}); "
                                 f"use another --out")
        else:
            write_json(definition, dpath)
        self.definition = definition
        self.index_interval_s = float(index_interval_s)
        self._index_written = -float("inf")
        self._status = {int(p.stem.split("_")[1]): json.loads(p.read_text(encoding="utf-8"))["status"]
                        for p in self.samples_dir.glob("sample_*.json")}
        self.flush()

    def sample_path(self, index: int) -> Path:
        """The file of sample ``index``."""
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
        write_json({**record, "index": index}, self.sample_path(index))
        self._status[index] = record["status"]
        if time.monotonic() - self._index_written >= self.index_interval_s:
            self.flush()

    def flush(self) -> None:
        """Rewrite ``index.json`` from the samples stored (call at the end of a run)."""
        write_json({"samples": {str(i): s for i, s in sorted(self._status.items())}}, self.out_dir / "index.json")
        self._index_written = time.monotonic()

    def records(self) -> list[dict]:
        """Every stored sample record, by ascending index."""
        return [json.loads(self.sample_path(i).read_text(encoding="utf-8")) for i in sorted(self._status)]
