"""The mesh path: the wings' flexible bodies from their finite-element mesh, through Exudyn's FEM module.

The hybrid-data path (:func:`mbs_jitter.hifi.ffrf.invariants_from_hybrid`) feeds Exudyn the
linear model's own modal data, so the linearised Exudyn model agrees with the linear model by
construction. This path is independent of it: each wing of a scenario built from geometry
(``[appendages.<name>.structure]``, ``kind = "wing"``) is meshed as 3-DOF-a-node solids
(:func:`structures.solid_rod.wing_rod_mesh`: the equivalent yoke rod, the panel solid of
``structures``, a penalty RBE2-like link) and reduced by Exudyn itself
(:func:`mbs_jitter.hifi.exudyn_adapter.ffrf_body_from_mesh`: ``FEMinterface``, Hurty-Craig-Bampton
with the interface at P, ``ObjectFFRFreducedOrderInterface`` with every inertia invariant).
What it checks that the hybrid path cannot: the structural model (beam yoke against a solid
rod), the reduction (Exudyn's against ``structures.modal``'s) and, in a run, the second-order
invariants the linear model neglects.

Appendages without a wing structure (the antenna's lumped reflector, modal data typed in, a
Nastran run) keep the hybrid-data body; :class:`MeshBodies` says which appendage took which.
The reduced bodies are cached on disk (:mod:`structures.cache`), keyed by the wing's parameters,
the mesh size, the mode count and the code of this path.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from mbs_io import read_only
from mbs_jitter.hifi.ffrf import FfrfInvariants
from structures import cache
from structures.beam import BeamSection
from structures.solid_rod import ROD_ELEMENTS_ACROSS, equivalent_square_rod, wing_rod_mesh

__all__ = ["MeshBodies", "mesh_bodies", "wing_body", "with_gear_inertia_body", "run_model", "PATH_HYBRID",
           "PATH_MESH", "PATHS"]

#: the names of the two paths to the flexible bodies, as results and ``--bodies`` name them
PATH_HYBRID = "hybrid"
PATH_MESH = "mesh"
PATHS = (PATH_HYBRID, PATH_MESH)

_FIELDS = ("com_m", "inertia_P_kg_m2", "mode_mass", "mode_stiffness", "mode_damping", "m_phit_psi",
           "m_xref_tilde_psi", "m_psi_tilde_psi", "m_psi_tilde_psi_tilde", "m_phit_psi_tilde",
           "m_xref_tilde_psi_tilde", "nodes_m", "mode_basis", "triangles")


@dataclass(frozen=True)
class MeshBodies:
    """The flexible bodies of the mesh path for a scenario.

    Attributes
    ----------
    bodies : dict
        appendage name -> FFRF invariants from the mesh (wings with a structure table).
    hybrid : dict
        appendages that keep the hybrid-data body (no wing structure), with the reason.
    n_modes : int
        fixed-interface modes kept per mesh body.
    description : dict
        per mesh body, the mesh it was reduced from.
    """

    bodies: dict
    hybrid: dict
    n_modes: int
    description: dict

    def label(self) -> str:
        """One line saying which path each appendage took.

        Returns
        -------
        str
            the line.
        """
        parts = [f"{n}: mesh ({self.n_modes} Exudyn HCB modes)" for n in self.bodies]
        parts += [f"{n}: hybrid data ({why})" for n, why in self.hybrid.items()]
        return "; ".join(parts)


def _code_fingerprint() -> str:
    here = Path(__file__).resolve().parent
    files = [here / "mesh_path.py", here / "exudyn_adapter.py", here / "ffrf.py"]
    for mod in cache.CODE_MODULES + ("structures.solid_rod",):
        spec = importlib.util.find_spec(mod)
        if spec is not None and spec.origin:
            files.append(Path(spec.origin))
    return cache.code_fingerprint(files)


def wing_body(name: str, params, n_modes: int, *, rod_maxh_m: float | None = None,
              use_cache: bool = True) -> FfrfInvariants:
    """The FFRF body of one wing from its mesh, reduced by Exudyn (cached on disk).

    Parameters
    ----------
    name : str
        appendage name.
    params : WingStructure
        the wing's structure.
    n_modes : int
        fixed-interface modes kept.
    rod_maxh_m : float or None, optional
        mesh size of the equivalent yoke rod, m (None: its side / ``ROD_ELEMENTS_ACROSS``).
    use_cache : bool, optional
        read and write the disk cache.

    Returns
    -------
    FfrfInvariants
        FfrfInvariants (every invariant Exudyn's, ``second_order_exact``).
    """
    from mbs_jitter.hifi.exudyn_adapter import exudyn_version, ffrf_body_from_mesh

    if rod_maxh_m is None:  # the key holds the mesh size used
        tube = BeamSection.tube(params.yoke_outer_diameter_m, params.yoke_wall_m, params.yoke_e_pa, params.yoke_g_pa,
                                params.yoke_rho_kg_m3)
        rod_maxh_m = equivalent_square_rod(tube).side_m / ROD_ELEMENTS_ACROSS
    inputs = {"wing": params.model_dump(mode="json"), "n_modes": int(n_modes), "rod_maxh_m": float(rod_maxh_m),
              "exudyn": exudyn_version()}
    key = cache.cache_key("hifi-mesh-body", inputs, code=_code_fingerprint())
    hit = cache.load(key) if use_cache else None
    if hit is not None:
        meta = [str(s) for s in hit["assumptions"]]
        kw = {k: read_only(np.array(hit[k])) for k in _FIELDS if k != "triangles"}
        return FfrfInvariants(name=name, mass_kg=float(hit["mass_kg"]), triangles=np.array(hit["triangles"], int),
                              second_order_exact=True, assumptions=tuple(meta), **kw)
    mesh = wing_rod_mesh(params, rod_maxh_m=rod_maxh_m, use_cache=use_cache)
    inv = ffrf_body_from_mesh(name, mesh.nodes_m, mesh.M, mesh.K, mesh.root_nodes, int(n_modes), params.zeta,
                              triangles=mesh.triangles, assumptions=(mesh.description,) + mesh.assumptions)
    if use_cache:
        arrays = {k: np.asarray(getattr(inv, k)) for k in _FIELDS}
        arrays["mass_kg"] = np.array(inv.mass_kg)
        arrays["assumptions"] = np.array(inv.assumptions)
        cache.store(key, arrays)
    return inv


def with_gear_inertia_body(inv: FfrfInvariants, axis, j_gear_kg_m2: float) -> FfrfInvariants:
    """The body with a gearbox output inertia ``J a a^T`` about its joint axis ``a`` (in Ra) added at P.

    The counterpart for mesh bodies of :func:`mbs_jitter.hifi.analysis.with_gear_inertia`.

    Parameters
    ----------
    inv : FfrfInvariants
        the body.
    axis : array_like, shape (3,)
        the joint axis ``a`` in Ra.
    j_gear_kg_m2 : float
        the gearbox output inertia J, kg m^2.

    Returns
    -------
    FfrfInvariants
        the body with the inertia added.
    """
    if not (np.isfinite(j_gear_kg_m2) and j_gear_kg_m2 >= 0.0):
        raise ValueError(f"j_gear_kg_m2 = {j_gear_kg_m2!r} kg m^2 must be >= 0")
    if j_gear_kg_m2 == 0.0:
        return inv
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    th = np.asarray(inv.inertia_P_kg_m2) + j_gear_kg_m2 * np.outer(a, a)
    return replace(inv, inertia_P_kg_m2=read_only(th), assumptions=inv.assumptions + (
        f"gearbox output inertia {j_gear_kg_m2:g} kg m^2 about the joint axis added at P",))


def mesh_bodies(scenario, n_modes: int = 10, *, rod_maxh_m: float | None = None,
                use_cache: bool = True) -> MeshBodies:
    """The mesh-path bodies of a scenario's wings (appendages with a ``kind = "wing"`` structure).

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    n_modes : int, optional
        fixed-interface modes kept per wing.
    rod_maxh_m : float or None, optional
        mesh size of the equivalent yoke rod, m (None: its side / ``ROD_ELEMENTS_ACROSS``).
    use_cache : bool, optional
        read and write the disk cache.

    Returns
    -------
    MeshBodies
        MeshBodies (an appendage with ``model_of`` shares its target's body, renamed).
    """
    from structures.reference import WingStructure

    bodies: dict[str, FfrfInvariants] = {}
    hybrid: dict[str, str] = {}
    desc: dict[str, str] = {}
    made: dict[str, FfrfInvariants] = {}
    for name, cfg in scenario.appendages.items():
        src = name if cfg.model_of is None else cfg.model_of
        scfg = scenario.appendages[src]
        params = scfg.structure
        if not isinstance(params, WingStructure):
            hybrid[name] = "no wing structure table" if params is None else f"{params.kind} structure (lumped reflector)"
            continue
        if params.model != "solid" or params.hinge_stiffness_Nm_rad is not None:
            hybrid[name] = "wing with beam panels or hinge springs (mesh path: solid panels, rigid hinges)"
            continue
        if src not in made:
            made[src] = wing_body(src, params, n_modes, rod_maxh_m=rod_maxh_m, use_cache=use_cache)
        inv = made[src]
        bodies[name] = inv if inv.name == name else replace(inv, name=name, assumptions=inv.assumptions + (
            f"same mesh body as the appendage {src!r}",))
        desc[name] = inv.assumptions[0] if inv.assumptions else ""
    return MeshBodies(bodies, hybrid, int(n_modes), desc)


def run_model(sc, j_gear_kg_m2: float, bodies=None):
    """The Exudyn model of a run: ``sc`` with the gearbox inertia on every revolute joint, and its bodies.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft (joints at the run's initial tilts).
    j_gear_kg_m2 : float
        gearbox output inertia about each drive axis, kg m^2 (``[sadm] j_gear_kg_m2``).
    bodies : mapping[str, FfrfInvariants] or None, optional
        appendage name -> mesh-path FFRF invariants (None: the hybrid-data path).

    Returns
    -------
    HifiModel
        the model, what :func:`~mbs_jitter.hifi.simulate.simulate` takes.
    """
    from mbs_jitter.hifi.analysis import with_gear_inertia
    from mbs_jitter.hifi.exudyn_adapter import build_model

    given = None
    if bodies is not None:
        given = {}
        for n, b in bodies.items():
            app = sc.appendage(n)
            given[n] = with_gear_inertia_body(b, app.connection.axis, j_gear_kg_m2) if app.is_revolute else b
    return build_model(with_gear_inertia(sc, j_gear_kg_m2), bodies=given)
