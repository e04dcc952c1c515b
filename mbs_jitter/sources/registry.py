"""The registry of source kinds: kind -> its ``[sources]`` sub-table, its table class and its model's builder.

A kind is registered once (:func:`register`): its sub-table joins ``[sources]``
(:data:`mbs_jitter.config.sources.SOURCE_TABLES`: the file's validation, the source names and
their uniqueness) and its builder :func:`mbs_jitter.sources.sources.source_set`. The built-in
kinds register themselves in their modules (``wheel``: :mod:`mbs_jitter.sources.wheel`;
``harmonic`` and ``broadband``: :mod:`mbs_jitter.sources.generic`). A new kind needs its table
class, its model (a :class:`~mbs_jitter.sources.model.Source`) and one :func:`register` call.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from mbs_jitter.config.sources import (SOURCE_TABLES, SourcesConfig, SourceTable, register_source_table,
                                       unregister_source_table)
from mbs_jitter.sources.model import Source

__all__ = ["SourceKind", "KINDS", "register", "unregister", "kind_of_table", "Builder"]

#: builds one source: ``(name, its validated table, the whole [sources] table, its index in its sub-table)``
Builder = Callable[[str, Any, SourcesConfig, int], Source]


@dataclass(frozen=True)
class SourceKind:
    """One kind of source.

    Attributes
    ----------
    kind : str
        The kind's name (``Source.kind`` of its models).
    table : str
        Its sub-table of ``[sources]`` (``[sources.<table>.<name>]``).
    config : type
        The table class of one source (a :class:`mbs_jitter.config._table.Table`).
    build : callable
        ``build(name, cfg, sources_cfg, index) -> Source``: the model of the source ``name`` from its
        table ``cfg``, the whole ``[sources]`` table (its ``seed``, the wheel models) and its
        position in its sub-table.
    """

    kind: str
    table: str
    config: type
    build: Builder


#: the registered kinds, in the order their sources are listed (kind -> entry)
KINDS: dict[str, SourceKind] = {}


def register(kind: SourceKind, *, replace: bool = False) -> SourceKind:
    """Register a kind: its sub-table joins ``[sources]`` and its builder :func:`~mbs_jitter.sources.source_set`.

    Parameters
    ----------
    kind : SourceKind
        the kind, its sub-table, its table class and its builder.
    replace : bool, optional
        replace a kind of the same name (else a second registration is refused).

    Returns
    -------
    SourceKind
        ``kind``.

    Raises
    ------
    ValueError
        A kind or a sub-table already registered (without ``replace``), or a sub-table that is not a
        free key of ``[sources]``.
    """
    if kind.kind in KINDS and not replace:
        raise ValueError(f"source kind {kind.kind!r} is already registered (table {KINDS[kind.kind].table!r})")
    if replace and kind.kind in KINDS:
        unregister_source_table(KINDS[kind.kind].table)
    register_source_table(SourceTable(kind.table, kind.kind, kind.config), replace=replace)
    KINDS[kind.kind] = kind
    return kind


def unregister(kind: str) -> None:
    """Remove a registered kind and its sub-table (a kind registered for a while, e.g. by a test).

    Parameters
    ----------
    kind : str
        the kind's name; an unknown name is ignored.
    """
    entry = KINDS.pop(kind, None)
    if entry is not None:
        unregister_source_table(entry.table)


def kind_of_table(table: str) -> SourceKind:
    """The registered kind of the sub-table ``table`` (:data:`mbs_jitter.config.sources.SOURCE_TABLES`).

    Parameters
    ----------
    table : str
        a key of :data:`~mbs_jitter.config.sources.SOURCE_TABLES`.

    Returns
    -------
    SourceKind
        the kind whose sub-table is ``table``.

    Raises
    ------
    KeyError
        A sub-table whose kind has no builder registered here.
    """
    return KINDS[SOURCE_TABLES[table].kind]
