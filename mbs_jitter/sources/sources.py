"""The scenario's disturbance sources as one set: built from the ``[sources]`` table."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

import mbs_jitter.sources.generic  # noqa: F401  (registers the harmonic and broadband kinds)
from mbs_jitter.config.sources import SOURCE_TABLES, SourcesConfig
from mbs_jitter.sources.model import Source, SourceInputError
from mbs_jitter.sources.registry import kind_of_table
from mbs_jitter.sources.wheel import SpeedProfile, Wheel

__all__ = ["Source", "SourceSet", "source_set"]

@dataclass(frozen=True)
class SourceSet:
    """The disturbance sources of a scenario (every registered kind: wheels, harmonic, broadband, ...), by name.

    Attributes
    ----------
    sources : tuple of Source
        the sources, sub-table by sub-table.
    seed : int
        the seed of the ``[sources]`` table.
    """

    sources: tuple[Source, ...]
    seed: int = 0

    @property
    def names(self) -> tuple[str, ...]:
        """Source names, sub-table by sub-table (wheels, harmonic, broadband, then the kinds registered since)."""
        return tuple(s.name for s in self.sources)

    @property
    def wheels(self) -> tuple[Wheel, ...]:
        """The wheels."""
        return tuple(s for s in self.sources if isinstance(s, Wheel))

    def kind(self, name: str) -> str:
        """The kind of the source ``name`` (``"wheel"``, ``"harmonic"``, ``"broadband"`` or a registered one).

        Parameters
        ----------
        name : str
            the source's name.

        Returns
        -------
        str
            its kind.
        """
        return self[name].kind

    def __getitem__(self, name: str) -> Source:
        for s in self.sources:
            if s.name == name:
                return s
        raise KeyError(name)

    def __len__(self) -> int:
        return len(self.sources)

    @property
    def stationary(self) -> bool:
        """True when every source is stationary (every wheel at a constant speed)."""
        return all(s.stationary for s in self.sources)

    def select(self, names) -> "SourceSet":
        """The sources named (``"wheels"`` selects every wheel).

        Parameters
        ----------
        names : iterable of str
            source names, or ``"wheels"``.

        Returns
        -------
        SourceSet
            the sources named, in the set's order.

        Raises
        ------
        SourceInputError
            A name that is neither a source nor ``"wheels"``.
        """
        want: list[str] = []
        for n in names:
            if n == "wheels":
                want += [w.name for w in self.wheels]
            elif n in self.names:
                want.append(n)
            else:
                raise SourceInputError(f"no source named {n!r} (known: {', '.join(('wheels',) + self.names)})")
        return replace(self, sources=tuple(s for s in self.sources if s.name in want))

    def with_wheel_speeds(self, rpm: float) -> "SourceSet":
        """Every wheel at the constant speed ``rpm`` (its sign kept: a wheel turning backwards stays so).

        Parameters
        ----------
        rpm : float
            the speed, rpm.

        Returns
        -------
        SourceSet
            the set with its wheels at that speed, the other sources unchanged.
        """
        out = []
        for s in self.sources:
            if isinstance(s, Wheel):
                sign = -1.0 if (s.speed.w0_rad_s < 0.0 and s.speed.stationary) else 1.0
                s = s.with_speed(SpeedProfile.constant(sign * abs(rpm)))
            out.append(s)
        return replace(self, sources=tuple(out))

    def angular_momentum_N_m_s(self, t_s: float = 0.0) -> np.ndarray:
        """Sum of the wheels' angular momenta ``I_p Omega a`` at ``t_s`` (hub frame), N m s.

        Parameters
        ----------
        t_s : float, optional
            the instant, s.

        Returns
        -------
        ndarray, shape (3,)
            the angular momentum, N m s.
        """
        h = np.zeros(3)
        for w in self.wheels:
            h += w.angular_momentum_N_m_s(t_s)
        return h

    def assumptions(self) -> tuple[str, ...]:
        """Every source's assumptions.

        Returns
        -------
        tuple of str
            the sources' statements, source by source.
        """
        out: list[str] = []
        for s in self.sources:
            out += list(s.assumptions())
        return tuple(out)


def source_set(cfg: SourcesConfig | None) -> SourceSet:
    """The :class:`SourceSet` of a ``[sources]`` table.

    Parameters
    ----------
    cfg : SourcesConfig or None
        the validated table, or None (no source).

    Returns
    -------
    SourceSet
        Every sub-table's sources built by its registered kind
        (:data:`mbs_jitter.sources.registry.KINDS`), sub-table by sub-table: wheels (phases drawn
        from ``(seed, index)`` where the model gives none), harmonic and broadband sources (seeds
        ``seed + 1000 + index``), then the kinds registered since.
    """
    if cfg is None:
        return SourceSet(())
    out: list[Source] = []
    for table in SOURCE_TABLES:
        kind = kind_of_table(table)
        for i, (name, c) in enumerate(cfg.table(table).items()):
            out.append(kind.build(name, c, cfg, i))
    return SourceSet(tuple(out), cfg.seed)
