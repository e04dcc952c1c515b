"""Benchmarks run in parts: the parts the environment asks for, and the figures of the others carried over.

A benchmark with long parts (``bench_campaign``, ``bench_drive``) runs the parts named in its
environment variable (comma-separated; default all). The figures of a part not run are taken from
``benchmarks/results.json``, and ``carried_over`` names those parts with the date of their run, so
that one part can be measured again without the others. A figure belongs to the part with the
longest of its key prefixes that the figure's key starts with.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

RESULTS = Path(__file__).parent / "results.json"


def asked_parts(env_var: str, parts: tuple[str, ...]) -> tuple[str, ...]:
    """The parts named in ``env_var`` (all of ``parts`` when unset); an unknown name stops the run, naming it."""
    asked = tuple(p.strip() for p in os.environ.get(env_var, ",".join(parts)).split(",") if p.strip())
    if set(asked) - set(parts):
        raise SystemExit(f"{env_var} = {os.environ[env_var]!r}: the parts are among {parts}")
    return asked


def _owner(key: str, part_keys: dict[str, tuple[str, ...]]) -> str | None:
    best, length = None, -1
    for part, prefixes in part_keys.items():
        for prefix in prefixes:
            if key.startswith(prefix) and len(prefix) > length:
                best, length = part, len(prefix)
    return best


def carry_over(figures: dict, benchmark: str, parts: tuple[str, ...], asked: tuple[str, ...],
               part_keys: dict[str, tuple[str, ...]]) -> None:
    """Add to ``figures`` the previous figures of the parts not in ``asked``, and ``carried_over``."""
    skipped = [p for p in parts if p not in asked]
    if not skipped:
        return
    results = json.loads(RESULTS.read_text(encoding="utf-8")) if RESULTS.exists() else {}
    previous = results.get("benchmarks", {}).get(benchmark, {})
    # the parts run now are no longer carried over, whatever the previous results said
    carried = {k: v for k, v in previous.get("carried_over", {}).items() if k not in asked}
    when = results.get("dates", {}).get(benchmark, results.get("date"))
    for part in skipped:
        keys = [k for k in previous if _owner(k, part_keys) == part]
        figures.update({k: previous[k] for k in keys})
        if keys:
            carried[part] = carried.get(part, when)
    figures["carried_over"] = carried
