"""The ``structure`` job: one appendage's finite-element model and its cantilever modal model.

:func:`run_structure` takes the validated scenario and the appendage's name, follows
``model_of`` once to the appendage whose ``structure`` table describes it, builds (or reads
from the disk cache) the finite-element model and its cantilever reduction at the interface
point P, and returns the mass properties at P, the frequencies and the effective masses.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

from mbs_jitter.jobs._base import JobResult, OptionError, check_number

__all__ = ["StructureOptions", "StructureReport", "run_structure"]


@dataclass(frozen=True)
class StructureOptions:
    """Options of :func:`run_structure`.

    Attributes
    ----------
    appendage : str
        the appendage's name in the scenario (e.g. ``north_wing``, ``south_wing``, ``antenna``).
    modes : int or None
        keep exactly this many cantilever modes, 1 to 500 (None: the parameter set's choice).
    """

    appendage: str
    modes: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.appendage, str) or not self.appendage.strip():
            raise OptionError("--appendage", self.appendage, "an appendage name of the scenario")
        if self.modes is not None:
            check_number("--modes", self.modes, low=1, high=500, integer=True)  # min_modes' range


@dataclass(frozen=True)
class StructureReport(JobResult):
    """An appendage's cantilever modal model at its interface point P (frame Ra), SI units.

    Attributes
    ----------
    name : str
        the appendage.
    n_nodes, n_dof : int
        finite-element nodes and physical DOFs (before rigid links and the clamp).
    mass_kg : float
        mass [kg].
    com_m : tuple[float, ...]
        centre of mass from P [m].
    inertia_at_p_kg_m2 : tuple[tuple[float, ...], ...], shape (3, 3)
        inertia about P [kg m^2].
    frequencies_hz : tuple[float, ...]
        cantilever frequencies [Hz].
    zeta : tuple[float, ...]
        modal damping ratios [-].
    effective_mass_fraction : tuple[float, ...], shape (6,)
        fraction of the rigid mass the kept modes capture (x, y, z, rx, ry, rz).
    mesh : str
        the mesh and its elements, in words.
    source : str
        where the model comes from.
    assumptions : tuple[str, ...]
        what the model rests on.
    warnings : tuple[str, ...]
        effective-mass warnings of the reduction.
    """

    name: str
    n_nodes: int
    n_dof: int
    mass_kg: float
    com_m: tuple[float, ...]
    inertia_at_p_kg_m2: tuple[tuple[float, ...], ...]
    frequencies_hz: tuple[float, ...]
    zeta: tuple[float, ...]
    effective_mass_fraction: tuple[float, ...]
    mesh: str
    source: str
    assumptions: tuple[str, ...]
    warnings: tuple[str, ...] = ()


def _structure_params(scenario, name: str):
    """The ``structure`` table describing appendage ``name`` (``model_of`` followed once)."""
    apps = scenario.appendages
    if name not in apps:
        raise OptionError("--appendage", name, f"an appendage of {scenario.source}: {', '.join(apps) or '(none)'}")
    src, cfg = name, apps[name]
    if cfg.model_of is not None:
        src, cfg = cfg.model_of, apps[cfg.model_of]
    if cfg.structure is None:
        given = "typed in (modal)" if cfg.modal is not None else "from a Nastran run (nastran)"
        with_fe = [n for n, a in apps.items() if a.structure is not None
                   or (a.model_of is not None and apps[a.model_of].structure is not None)]
        raise OptionError("--appendage", name,
                          f"an appendage with a finite-element 'structure' table ({', '.join(with_fe) or 'none'} in "
                          f"{scenario.source}); the modal data of appendages.{src} are {given}")
    return cfg.structure


def run_structure(scenario, options: StructureOptions) -> StructureReport:
    """Build one appendage's finite-element model and cantilever modal model.

    Parameters
    ----------
    scenario : Scenario
        validated :class:`mbs_jitter.scenario.Scenario`.
    options : StructureOptions
        :class:`StructureOptions` (the appendage and the number of modes).

    Returns
    -------
    StructureReport
        the appendage's model and its modes.

    Raises
    ------
    OptionError
        No such appendage, or one without a ``structure`` table (names those that have one).
    """
    from structures.modal import EffectiveMassWarning
    from structures.reference import build_appendage

    params = _structure_params(scenario, options.appendage)
    modes = options.modes
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", EffectiveMassWarning)
        result = build_appendage(options.appendage, params)
        if modes is not None and modes > result.hybrid.n_modes:
            # more modes than the parameter set keeps: rebuild with a larger minimum
            result = build_appendage(options.appendage, type(params).model_validate({**params.model_dump(), "min_modes": modes}))
    if modes is not None:
        result = type(result)(result.hybrid.truncated(min(modes, result.hybrid.n_modes)), result.n_nodes,
                              result.n_dof, result.mesh)
    s: dict[str, Any] = result.summary()
    return StructureReport(
        name=s["name"], n_nodes=int(s["n_nodes"]), n_dof=int(s["n_dof"]), mass_kg=float(s["mass_kg"]),
        com_m=tuple(s["com_m"]), inertia_at_p_kg_m2=tuple(tuple(r) for r in s["inertia_at_p_kg_m2"]),
        frequencies_hz=tuple(s["frequencies_hz"]), zeta=tuple(s["zeta"]),
        effective_mass_fraction=tuple(s["effective_mass_fraction"]), mesh=s["mesh"], source=s["source"],
        assumptions=tuple(s["assumptions"]),
        warnings=tuple(str(w.message) for w in caught if issubclass(w.category, EffectiveMassWarning)))
