"""The campaign store: one JSON file per finished sample plus an index, every write atomic and every read verified.

Layout of ``OUT``: ``campaign.json`` (the campaign's definition with its ``sha256``, written once),
``samples/sample_<index>.json`` (one per finished sample, ``status`` ``ok`` or ``failed``) and
``index.json`` (index -> status). The sample files are the truth: the index is rebuilt from
them on opening, so a campaign stopped between a sample file and the index loses nothing; a
sample is written once (a second write of the same index is refused), so nothing is
duplicated. The index is rewritten at most once per ``index_interval_s`` while samples arrive
(rewriting it after each of 100000 samples would write it 100000 times) and by
:meth:`CampaignStore.flush` at the end of a run. Every file goes through :func:`mbs_io.write_json`
(atomic, mode 0644 under umask 022).

Every sample file carries ``plan`` (the campaign's identity: the ``digest`` of its definition, a
hash of the scenario's content and of the table with its parameters, seed and sample count) and
``sha256`` (of its own canonical content, its wall times aside, :func:`content_hash`). On opening, a sample file that is
not a JSON object, is empty, does not match its hash, belongs to another plan, holds another
index than its name's, or lies beyond the campaign's samples is not used: it is reported
(:attr:`CampaignStore.problems`, one line naming the file and why) and its sample is missing
again (run again by the next run); a stored sample count can never exceed the campaign's.
"""

from __future__ import annotations

import hashlib
import json
import re
import time
from pathlib import Path
from typing import Any, Mapping

from mbs_io import dumps, write_json
from mbs_jitter.errors import InputError

__all__ = ["CampaignStore", "StoreError", "content_hash", "plan_identity", "read_sample", "check_definition",
           "is_store_file", "SAMPLE_NAME"]

#: the name of a sample file: ``sample_`` and the index on seven digits
SAMPLE_NAME = re.compile(r"sample_(\d{7})\.json")
_STORE_FILE = re.compile(r"(time_check/|switched/)?(campaign\.json|index\.json|samples/sample_\d{7}\.json)")


class StoreError(InputError):
    """A store that does not belong to this campaign, a broken ``campaign.json``, or a sample written twice."""


#: keys outside a record's hash: the hash itself and the wall times (two runs of one sample differ in
#: those alone, and no figure is computed from them)
_UNHASHED = ("sha256", "wall_s", "task_wall_s")


def content_hash(record: Mapping[str, Any]) -> str:
    """``sha256:`` and the SHA-256 of ``record``'s canonical JSON (sorted keys, no spaces), its own
    ``sha256`` and its wall times (``wall_s``, ``task_wall_s``) aside: two runs of a sample that give
    the same results give the same hash.

    Parameters
    ----------
    record : Mapping[str, Any]
        a JSON-able record.

    Returns
    -------
    str
        ``sha256:`` and the hexadecimal digest.
    """
    body = {k: v for k, v in record.items() if k not in _UNHASHED}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False, ensure_ascii=True)
    return "sha256:" + hashlib.sha256(text.encode("utf-8")).hexdigest()


def plan_identity(definition: Mapping[str, Any]) -> str:
    """The identity of a campaign's plan: its definition's ``digest`` (the scenario's content and the
    table: parameters, seed, sample count), else the :func:`content_hash` of the definition.

    Parameters
    ----------
    definition : Mapping[str, Any]
        the campaign's definition.

    Returns
    -------
    str
        the plan's identity.
    """
    digest = definition.get("digest")
    return str(digest) if digest else content_hash(definition)


def is_store_file(relative: str) -> bool:
    """A path inside a campaign folder (``/``-separated) that is one of the store's own files
    (``campaign.json``, ``index.json``, ``samples/sample_NNNNNNN.json``, the same under ``time_check/`` and ``switched/``).

    Parameters
    ----------
    relative : str
        the path relative to the campaign folder, ``/``-separated.

    Returns
    -------
    bool
        whether it is one of the store's files.
    """
    return _STORE_FILE.fullmatch(relative) is not None


def _what(data: Any) -> str | None:
    """Why ``data`` (parsed JSON) is not a record: a list, an empty object, a scalar; None for an object."""
    if isinstance(data, dict):
        return "an empty JSON object, not a record" if not data else None
    if isinstance(data, list):
        return "a JSON list, not a record"
    return f"a JSON {type(data).__name__}, not a record"


def _read_object(path: Path) -> tuple[dict | None, str | None]:
    """The JSON object in ``path``, or None and why not (unreadable, empty, truncated, not an object)."""
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        return None, "not UTF-8 text (not a JSON file)"
    except OSError as exc:
        return None, f"cannot be read ({exc.strerror or exc})"
    if not text.strip():
        return None, "an empty file (truncated?)"
    try:
        data = json.loads(text)
    except ValueError as exc:
        return None, f"not valid JSON (truncated?): {exc}"
    why = _what(data)
    return (None, why) if why else (data, None)


def read_sample(path: str | Path, plan: str, index: int, n_samples: int | None = None) -> tuple[dict | None, str | None]:
    """The verified record of sample ``index`` in ``path``, or None and why it is not used.

    The file must hold a JSON object whose ``sha256`` matches its content (:func:`content_hash`),
    whose ``plan`` is ``plan``, whose ``index`` is ``index`` (within ``0 .. n_samples - 1`` when
    given) and whose ``status`` is ``ok`` or ``failed``.

    Parameters
    ----------
    path : str or Path
        the sample file.
    plan : str
        the campaign's plan identity (:func:`plan_identity`).
    index : int
        the sample the file stands for.
    n_samples : int or None, optional
        the campaign's samples; None: unbounded.

    Returns
    -------
    record : dict or None
        the record, None when it is not used.
    why : str or None
        why it is not used, None when it is.
    """
    rec, why = _read_object(Path(path))
    if rec is None:
        return None, why
    if n_samples is not None and not 0 <= index < n_samples:
        return None, f"sample {index} is beyond the campaign's {n_samples} samples (0 .. {n_samples - 1})"
    if "sha256" not in rec:
        return None, "no content hash (sha256): written by hand or by an earlier version"
    try:
        ok = rec["sha256"] == content_hash(rec)
    except (TypeError, ValueError):
        ok = False
    if not ok:
        return None, "its content does not match its sha256 (edited after it was written?)"
    if rec.get("plan") != plan:
        return None, f"belongs to another campaign (plan {rec.get('plan')!r}, this campaign's {plan})"
    if rec.get("index") != index:
        return None, f"holds sample {rec.get('index')!r}, not {index} (a copy of another sample?)"
    if rec.get("status") not in ("ok", "failed"):
        return None, f"status {rec.get('status')!r}, not 'ok' or 'failed'"
    return rec, None


_REMEDY = "remove the folder (its samples cannot be attributed to a campaign) or use another --out"


def check_definition(out_dir: str | Path, definition: Mapping[str, Any]) -> bool:
    """Check, writing nothing, that ``out_dir/campaign.json`` (when present) is this campaign's.

    When ``definition`` has a ``digest`` (the content of the validated scenario and table), the
    digest alone identifies the campaign (the other keys say where it came from) and the error
    names both digests.

    Parameters
    ----------
    out_dir : str or Path
        the campaign folder.
    definition : Mapping[str, Any]
        the JSON-able definition of the campaign.

    Returns
    -------
    bool
        whether the file is present.

    Raises
    ------
    StoreError
        A ``campaign.json`` that is not a JSON object (truncated, emptied, a list), does not match its
        ``sha256``, or holds another campaign: naming the file and what to do.
    """
    dpath = Path(out_dir) / "campaign.json"
    if not dpath.exists():
        return False
    definition = json.loads(dumps(definition))
    old, why = _read_object(dpath)
    if old is not None and "sha256" in old and old["sha256"] != content_hash(old):
        why = "its content does not match its sha256 (edited after it was written?)"
    if old is not None and "digest" in definition and not isinstance(old.get("digest"), str):
        why = "not a campaign definition (no digest)"
    if why is not None:
        raise StoreError(f"{dpath}: {why}: {_REMEDY}")
    old = {k: v for k, v in old.items() if k != "sha256"}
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
    return True


class CampaignStore:
    """The results folder of one campaign.

    Parameters
    ----------
    out_dir : str or Path
        the folder (created if absent).
    definition : Mapping[str, Any]
        JSON-able definition of the campaign (scenario, table); a folder that holds
        another campaign's definition, or a broken ``campaign.json``, is refused with
        :class:`StoreError` (:func:`check_definition`).
    index_interval_s : float, optional
        least time between two rewrites of ``index.json`` while samples arrive [s]
        (0: after every sample).
    n_samples : int or None, optional
        the campaign's samples (None: the definition's ``campaign.samples`` when it has
        one, else unbounded); a stored sample beyond them is reported and not used.

    Attributes
    ----------
    problems : list of str
        one line per store file not used (naming the file and why), in file order.
    plan : str
        the plan's identity every sample carries (:func:`plan_identity`).
    """

    def __init__(self, out_dir: str | Path, definition: Mapping[str, Any], *, index_interval_s: float = 1.0,
                 n_samples: int | None = None) -> None:
        self.out_dir = Path(out_dir)
        self.samples_dir = self.out_dir / "samples"
        definition = json.loads(dumps(definition))
        present = check_definition(self.out_dir, definition)
        self.samples_dir.mkdir(parents=True, exist_ok=True)
        if not present:
            write_json({**definition, "sha256": content_hash(definition)}, self.out_dir / "campaign.json")
        self.definition = definition
        self.plan = plan_identity(definition)
        if n_samples is None and isinstance(definition.get("campaign"), dict):
            n_samples = definition["campaign"].get("samples")
        self.n_samples = None if n_samples is None else int(n_samples)
        self.index_interval_s = float(index_interval_s)
        self._index_written = -float("inf")
        self.problems: list[str] = []
        self._rejected: set[int] = set()   # indices whose file is there but not used (written over by a re-run)
        self._records: dict[int, dict] = {}
        self._status: dict[int, str] = {}
        for p in sorted(self.samples_dir.glob("sample_*.json")):
            m = SAMPLE_NAME.fullmatch(p.name)
            if m is None:
                self.problems.append(f"{p}: not a sample file of this store (its name is not sample_NNNNNNN.json): "
                                     "not used")
                continue
            index = int(m.group(1))
            rec, why = read_sample(p, self.plan, index, self.n_samples)
            if rec is None:
                beyond = self.n_samples is not None and index >= self.n_samples
                self.problems.append(f"{p}: {why}: {'not used' if beyond else 'not used, the sample is run again'}")
                self._rejected.add(index)
                continue
            self._records[index] = rec
            self._status[index] = rec["status"]
        self.flush()

    def sample_path(self, index: int) -> Path:
        """The file of sample ``index``.

        Parameters
        ----------
        index : int
            the sample.

        Returns
        -------
        Path
            ``samples/sample_<index>.json`` in the store's folder.
        """
        return self.samples_dir / f"sample_{int(index):07d}.json"

    def done(self) -> set[int]:
        """Indices of the stored (verified) samples, ok or failed.

        Returns
        -------
        set of int
            the indices.
        """
        return set(self._status)

    def missing(self, n: int) -> list[int]:
        """Indices in ``0 .. n - 1`` not stored yet (or whose file did not verify), ascending.

        Parameters
        ----------
        n : int
            samples of the campaign.

        Returns
        -------
        list of int
            the indices.
        """
        return [i for i in range(n) if i not in self._status]

    def write(self, index: int, record: Mapping[str, Any]) -> None:
        """Store sample ``index`` (its file with its plan and hash, then the index); a second write is
        refused (a file that did not verify is written over).

        Parameters
        ----------
        index : int
            the sample.
        record : Mapping[str, Any]
            its JSON-able record; ``index``, ``plan`` and ``sha256`` are added.

        Raises
        ------
        StoreError
            The sample is already stored, lies beyond the campaign's samples, or its ``status`` is
            neither ``ok`` nor ``failed``.
        ValueError
            The record holds a NaN or an infinite value (not storable as JSON).
        """
        index = int(index)
        if index in self._status or (self.sample_path(index).exists() and index not in self._rejected):
            raise StoreError(f"sample {index} is already stored in {self.samples_dir}")
        if self.n_samples is not None and not 0 <= index < self.n_samples:
            raise StoreError(f"sample {index} is beyond the campaign's {self.n_samples} samples")
        if record.get("status") not in ("ok", "failed"):
            raise StoreError(f"sample {index}: status must be 'ok' or 'failed', got {record.get('status')!r}")
        rec = json.loads(dumps({**record, "index": index, "plan": self.plan}))  # ValueError for NaN
        rec["sha256"] = content_hash(rec)
        write_json(rec, self.sample_path(index))
        self._rejected.discard(index)
        self._records[index] = rec
        self._status[index] = rec["status"]
        if time.monotonic() - self._index_written >= self.index_interval_s:
            self.flush()

    def flush(self) -> None:
        """Rewrite ``index.json`` from the samples stored (call at the end of a run)."""
        write_json({"samples": {str(i): s for i, s in sorted(self._status.items())}}, self.out_dir / "index.json")
        self._index_written = time.monotonic()

    def records(self) -> list[dict]:
        """Every stored (verified) sample record, by ascending index.

        Returns
        -------
        list of dict
            copies of the records.
        """
        return [dict(self._records[i]) for i in sorted(self._records)]
