"""The reference case's appendages from their geometry and materials.

Each appendage is modelled in its own frame Ra, origin at its interface point P
(``../shared/spec/reference-case.md`` restated in the README):

* **Wing** (north and south are the same model; the spacecraft places the south
  one rotated by 180 deg about z_b): span along +y_a (the shaft axis, the
  revolute joint axis), chord along x_a, panel normal z_a. A CFRP tube yoke
  (3D frame beams) from y_a = 0 to the yoke length, then panels of an equivalent
  homogeneous plate meshed as one glued solid of quadratic tetrahedra (one
  region a panel). The yoke tip is rigidly linked (RBE2-like) to every node of
  the first panel's root face. Optional hinge springs: each panel is meshed
  alone, its end faces rigidly linked to hinge nodes on the shaft axis, and the
  hinge nodes joined by a spring of the given stiffness about x_a (stiff in the
  other five directions).
* **Antenna**: an aluminium tube boom along +x_a (frame beams) and, at its tip,
  a rigid reflector (a lumped mass with inertia, like CONM2).

``model="beam"`` replaces the panel solid by equivalent frame beams on the shaft
axis: a fast, coarse variant for quick tests, not the reference.

Every function takes validated parameter sets (pydantic models with extra keys
forbidden and ranges checked, to be embedded in a scenario file) and returns
project types. Reductions are cached on disk (:mod:`structures.cache`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Annotated, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, model_validator

from structures import cache
from structures.beam import BeamSection
from structures.errors import StructuresInputError
from structures.fem import FEModel, FEModelBuilder
from structures.hybrid import CantileverHybridModel, ModeShapes
from structures.modal import EFFECTIVE_MASS_THRESHOLD, EffectiveMassWarning, cantilever_hybrid

__all__ = [
    "WingStructure",
    "AntennaStructure",
    "AppendageStructure",
    "APPENDAGE_NAMES",
    "StructureParams",
    "parse_structure",
    "hybrid_from_table",
    "wing_fe_model",
    "wing_solid_mesh",
    "wing_panel_meshes",
    "antenna_fe_model",
    "build_appendage",
    "default_structure",
    "north_wing",
    "south_wing",
    "antenna",
    "reference_appendages",
]

APPENDAGE_NAMES = ("north_wing", "south_wing", "antenna")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class WingStructure(_Strict):
    """Geometry, materials and discretisation of a solar array wing (reference-case values).

    Attributes
    ----------
    kind : {'wing'}
        the structure's kind.
    yoke_length_m : float
        length of the yoke tube along y_a, m.
    yoke_outer_diameter_m, yoke_wall_m : float
        its outer diameter and wall thickness, m.
    yoke_e_pa, yoke_g_pa : float
        its Young's and shear moduli, Pa.
    yoke_rho_kg_m3 : float
        its density, kg/m^3.
    n_panels : int
        the number of panels.
    panel_span_m, panel_chord_m, panel_thickness_m : float
        a panel's span (along y_a), chord (along x_a) and thickness, m.
    panel_e_pa : float
        Young's modulus of the equivalent homogeneous plate, Pa.
    panel_nu : float
        its Poisson ratio.
    panel_rho_kg_m3 : float
        its density, kg/m^3.
    hinge_stiffness_Nm_rad : float or None
        stiffness of the hinge springs about x_a, N m/rad (None: rigid hinges, one solid).
    zeta : float
        modal damping ratio of every mode.
    max_frequency_hz : float
        every cantilever mode up to this frequency is kept, Hz.
    min_modes : int
        at least this many modes are kept.
    min_effective_mass_fraction : float or None
        modes are added until every direction reaches this effective-mass fraction.
    model : {'solid', 'beam'}
        panels as a solid (the reference) or as equivalent frame beams.
    mesh_size_m : float
        the solid's mesh size, m.
    yoke_elements : int
        frame beams of the yoke.
    beam_elements_per_panel : int
        frame beams of a panel (``model = "beam"``).
    """

    kind: Literal["wing"] = "wing"
    yoke_length_m: float = Field(1.0, gt=0.0, le=10.0)
    yoke_outer_diameter_m: float = Field(0.08, gt=0.0, le=1.0)
    yoke_wall_m: float = Field(0.002, gt=0.0, le=0.1)
    yoke_e_pa: float = Field(120e9, gt=1e8, le=1e12)
    yoke_g_pa: float = Field(45e9, gt=1e8, le=1e12)
    yoke_rho_kg_m3: float = Field(1600.0, gt=0.0, le=2e4)
    n_panels: int = Field(3, ge=1, le=8)
    panel_span_m: float = Field(2.2, gt=0.0, le=20.0)
    panel_chord_m: float = Field(1.64, gt=0.0, le=20.0)
    panel_thickness_m: float = Field(0.025, gt=0.0, le=0.5)
    panel_e_pa: float = Field(10.4e9, gt=1e6, le=1e12)
    panel_nu: float = Field(0.3, ge=0.0, lt=0.5)
    panel_rho_kg_m3: float = Field(222.0, gt=0.0, le=2e4)
    hinge_stiffness_Nm_rad: float | None = Field(None, gt=0.0, le=1e12)
    zeta: float = Field(0.005, ge=0.0, lt=1.0)
    max_frequency_hz: float = Field(100.0, gt=0.0, le=1e4)
    min_modes: int = Field(10, ge=1, le=500)
    min_effective_mass_fraction: float | None = Field(0.9, gt=0.0, le=1.0)
    model: Literal["solid", "beam"] = "solid"
    mesh_size_m: float = Field(0.12, gt=0.0, le=5.0)
    yoke_elements: int = Field(4, ge=1, le=200)
    beam_elements_per_panel: int = Field(8, ge=1, le=500)

    @model_validator(mode="after")
    def _wall(self) -> "WingStructure":
        if not self.yoke_wall_m < self.yoke_outer_diameter_m / 2.0:
            raise ValueError(
                f"yoke_wall_m = {self.yoke_wall_m} must be < yoke_outer_diameter_m / 2 = {self.yoke_outer_diameter_m / 2}"
            )
        return self


class AntennaStructure(_Strict):
    """Geometry, materials and discretisation of the antenna (reference-case values).

    Attributes
    ----------
    kind : {'antenna'}
        the structure's kind.
    boom_length_m : float
        length of the boom tube along x_a, m.
    boom_outer_diameter_m, boom_wall_m : float
        its outer diameter and wall thickness, m.
    boom_e_pa, boom_g_pa : float
        its Young's and shear moduli, Pa.
    boom_rho_kg_m3 : float
        its density, kg/m^3.
    reflector_mass_kg : float
        the rigid reflector's mass, kg.
    reflector_inertia_axis_kg_m2 : float
        its inertia about its axis (z_a), kg m^2.
    reflector_inertia_diameter_kg_m2 : float
        its inertia about a diameter, kg m^2.
    reflector_offset_m : tuple[float, float, float]
        its centre of mass relative to the boom tip, m.
    zeta : float
        modal damping ratio of every mode.
    max_frequency_hz : float
        every cantilever mode up to this frequency is kept, Hz.
    min_modes : int
        at least this many modes are kept.
    min_effective_mass_fraction : float or None
        modes are added until every direction reaches this effective-mass fraction.
    boom_elements : int
        frame beams of the boom.
    """

    kind: Literal["antenna"] = "antenna"
    boom_length_m: float = Field(1.5, gt=0.0, le=20.0)
    boom_outer_diameter_m: float = Field(0.05, gt=0.0, le=1.0)
    boom_wall_m: float = Field(0.002, gt=0.0, le=0.1)
    boom_e_pa: float = Field(70e9, gt=1e8, le=1e12)
    boom_g_pa: float = Field(26e9, gt=1e8, le=1e12)
    boom_rho_kg_m3: float = Field(2700.0, gt=0.0, le=2e4)
    reflector_mass_kg: float = Field(15.0, gt=0.0, le=1e4)
    reflector_inertia_axis_kg_m2: float = Field(2.7, ge=0.0, le=1e4)
    reflector_inertia_diameter_kg_m2: float = Field(1.35, ge=0.0, le=1e4)
    reflector_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    zeta: float = Field(0.005, ge=0.0, lt=1.0)
    max_frequency_hz: float = Field(100.0, gt=0.0, le=1e4)
    min_modes: int = Field(4, ge=1, le=500)
    min_effective_mass_fraction: float | None = Field(0.9, gt=0.0, le=1.0)
    boom_elements: int = Field(10, ge=1, le=1000)

    @model_validator(mode="after")
    def _checks(self) -> "AntennaStructure":
        if not self.boom_wall_m < self.boom_outer_diameter_m / 2.0:
            raise ValueError(
                f"boom_wall_m = {self.boom_wall_m} must be < boom_outer_diameter_m / 2 = {self.boom_outer_diameter_m / 2}"
            )
        # a thin rigid disc satisfies the triangle inequality J_axis <= 2 J_diameter
        if self.reflector_inertia_axis_kg_m2 > 2.0 * self.reflector_inertia_diameter_kg_m2 + 1e-12:
            raise ValueError(
                "reflector_inertia_axis_kg_m2 must be <= 2 * reflector_inertia_diameter_kg_m2 "
                "(principal moments of a physical body)"
            )
        return self


StructureParams = Annotated[Union[WingStructure, AntennaStructure], Field(discriminator="kind")]
_STRUCTURE_ADAPTER = TypeAdapter(StructureParams)


def parse_structure(table: dict) -> WingStructure | AntennaStructure:
    """Validate a structure table (e.g. ``[appendages.NAME.structure]`` of a scenario).

    Parameters
    ----------
    table : dict
        mapping with ``kind = "wing"`` or ``"antenna"`` and any fields of the parameter set.

    Returns
    -------
    WingStructure or AntennaStructure
        WingStructure or AntennaStructure. Unknown keys and values out of range raise
        :class:`pydantic.ValidationError` (a ValueError) naming the key.
    """
    return _STRUCTURE_ADAPTER.validate_python(table)


def default_structure(name: str) -> WingStructure | AntennaStructure:
    """The reference-case parameter set of a reference appendage.

    Parameters
    ----------
    name : str
        ``"north_wing"``, ``"south_wing"`` or ``"antenna"``.

    Returns
    -------
    WingStructure or AntennaStructure
        WingStructure or AntennaStructure with the reference-case values.
    """
    if name not in APPENDAGE_NAMES:
        raise StructuresInputError(f"appendage name {name!r} is not a reference-case appendage {APPENDAGE_NAMES}")
    return AntennaStructure() if name == "antenna" else WingStructure()


@dataclass(frozen=True)
class AppendageStructure:
    """A reduced appendage with what was used to build it.

    Attributes
    ----------
    hybrid : CantileverHybridModel
        the cantilever hybrid model at P (frame Ra).
    n_nodes : int
        number of FE nodes.
    n_dof : int
        number of physical FE DOFs (before rigid links and the clamp).
    mesh : str
        description of the mesh and elements.
    """

    hybrid: CantileverHybridModel
    n_nodes: int
    n_dof: int
    mesh: str

    def summary(self) -> dict:
        """JSON-ready figures: mass, centre of mass, inertia at P, frequencies, effective mass.

        Returns
        -------
        dict
            the figures, SI units.
        """
        h = self.hybrid
        m = h.mass_kg
        D = h.D_P
        c = _com_from_D(D)
        return {
            "name": h.name,
            "n_nodes": self.n_nodes,
            "n_dof": self.n_dof,
            "mass_kg": m,
            "com_m": c.tolist(),
            "inertia_at_p_kg_m2": D[3:, 3:].tolist(),
            "frequencies_hz": (h.omega_rad_s / (2.0 * np.pi)).tolist(),
            "zeta": h.zeta.tolist(),
            "effective_mass_fraction": h.effective_mass_fraction().tolist(),
            "mesh": self.mesh,
            "source": h.source,
            "assumptions": list(h.assumptions),
        }


def _com_from_D(D: np.ndarray) -> np.ndarray:
    m = D[0, 0]
    S = D[3:, :3] / m  # skew(c)
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def _tube(od: float, wall: float, e: float, g: float, rho: float) -> BeamSection:
    return BeamSection.tube(od, wall, e, g, rho)


def wing_fe_model(p: WingStructure, use_cache: bool = True) -> tuple[FEModel, int]:
    """Finite-element model of a wing in Ra and the index of its interface node P (origin).

    Parameters
    ----------
    p : WingStructure
        wing parameters.
    use_cache : bool, optional
        read/write meshes in the disk cache.

    Returns
    -------
    model : FEModel
        FEModel (frame beams for the yoke; quadratic tetrahedra or beams for the panels).
    interface_node : int
        the 6-DOF node at P = (0, 0, 0).
    """
    b = FEModelBuilder()
    ny = p.yoke_elements
    yoke_nodes = b.add_nodes(np.c_[np.zeros(ny + 1), np.linspace(0.0, p.yoke_length_m, ny + 1), np.zeros(ny + 1)], 6)
    yoke = _tube(p.yoke_outer_diameter_m, p.yoke_wall_m, p.yoke_e_pa, p.yoke_g_pa, p.yoke_rho_kg_m3)
    b.add_frame(yoke_nodes, np.c_[np.arange(ny), np.arange(1, ny + 1)], yoke, [1.0, 0.0, 0.0])
    tip = int(yoke_nodes[-1])
    y0 = p.yoke_length_m
    ends = [y0 + k * p.panel_span_m for k in range(p.n_panels + 1)]
    if p.model == "beam":
        _wing_panels_beam(b, p, tip, ends)
        desc = _wing_description(p)
    else:
        solid = _wing_panels_solid(b, p, tip, ends, use_cache)
        desc = f"{_wing_description(p)} ({solid})"
    return b.build(desc), int(yoke_nodes[0])


def _wing_description(p: WingStructure) -> str:
    hinge = "rigid hinges" if p.hinge_stiffness_Nm_rad is None else f"hinge springs {p.hinge_stiffness_Nm_rad:g} N m/rad"
    yoke = f"yoke: {p.yoke_elements} Euler-Bernoulli frame beams (CFRP tube)"
    if p.model == "beam":
        return f"{yoke}; panels: {p.beam_elements_per_panel} frame beams a panel (equivalent plate strip, coarse variant); {hinge}"
    return f"{yoke}; panels: netgen quadratic tetrahedra, maxh {p.mesh_size_m:g} m; {hinge}"


#: stiffness of the hinge springs in the five latched directions, relative to the hinge stiffness
_HINGE_LATCH_TRANSLATION_N_M = 1e10
_HINGE_LATCH_ROTATION_NM_RAD = 1e9


def _panel_boxes(p: WingStructure, ends: list[float]):
    from structures.solid import BoxRegion, SolidMaterial

    mat = SolidMaterial(p.panel_e_pa, p.panel_nu, p.panel_rho_kg_m3)
    hc, ht = p.panel_chord_m / 2.0, p.panel_thickness_m / 2.0
    return [BoxRegion(f"panel{k + 1}", (-hc, ends[k], -ht), (hc, ends[k + 1], ht), mat) for k in range(p.n_panels)]


def _solid(boxes, maxh: float, use_cache: bool = True):
    """Solid mesh through the cache (meshing is the slow step)."""
    from structures.solid import SolidMesh, mesh_boxes
    import scipy.sparse as sp

    inputs = {
        "boxes": [[bx.name, bx.min_m, bx.max_m, bx.material.e_pa, bx.material.nu, bx.material.rho_kg_m3] for bx in boxes],
        "maxh": maxh,
    }
    key = cache.cache_key("solid", inputs)
    hit = cache.load(key) if use_cache else None
    if hit is not None:
        n3 = 3 * hit["nodes_m"].shape[0]
        K = sp.csr_matrix((hit["K_data"], hit["K_indices"], hit["K_indptr"]), shape=(n3, n3))
        M = sp.csr_matrix((hit["M_data"], hit["M_indices"], hit["M_indptr"]), shape=(n3, n3))
        meta = [int(v) for v in hit["meta"]]
        return SolidMesh(hit["nodes_m"], K, M, hit["triangles"], meta[0], meta[1], maxh,
                         tuple(str(r) for r in hit["regions"]), str(hit["description"]))
    sm = mesh_boxes(boxes, maxh)
    if not use_cache:
        return sm
    cache.store(key, {
        "nodes_m": sm.nodes_m, "triangles": sm.triangles,
        "K_data": sm.K.data, "K_indices": sm.K.indices, "K_indptr": sm.K.indptr,
        "M_data": sm.M.data, "M_indices": sm.M.indices, "M_indptr": sm.M.indptr,
        "meta": np.array([sm.n_elements, sm.n_vertices]), "regions": np.array(sm.regions),
        "description": np.array(sm.description),
    })
    return sm


def wing_solid_mesh(p: WingStructure, use_cache: bool = True):
    """The wing's panels as one glued solid (3 DOF a node, sparse K and M), for floating-frame bodies.

    Parameters
    ----------
    p : WingStructure
        wing parameters (``mesh_size_m``, panel geometry and material are used).
    use_cache : bool, optional
        read/write the mesh in the disk cache.

    Returns
    -------
    SolidMesh
        the mesh in Ra (the hinged variant uses :func:`wing_panel_meshes`).
    """
    ends = [p.yoke_length_m + k * p.panel_span_m for k in range(p.n_panels + 1)]
    return _solid(_panel_boxes(p, ends), p.mesh_size_m, use_cache)


def wing_panel_meshes(p: WingStructure, use_cache: bool = True) -> list:
    """One solid mesh a panel (for hinged wings and two-port super-elements).

    Parameters
    ----------
    p : WingStructure
        wing parameters.
    use_cache : bool, optional
        read/write the meshes in the disk cache.

    Returns
    -------
    list
        list of structures.solid.SolidMesh, root panel first, in Ra.
    """
    ends = [p.yoke_length_m + k * p.panel_span_m for k in range(p.n_panels + 1)]
    return [_solid([bx], p.mesh_size_m, use_cache) for bx in _panel_boxes(p, ends)]


def _add_solid(b: FEModelBuilder, sm) -> np.ndarray:
    nodes = b.add_nodes(sm.nodes_m, 3)
    b.add_block(nodes, sm.K, sm.M)
    b.add_triangles(nodes[sm.triangles])
    return nodes


def _wing_panels_solid(b: FEModelBuilder, p: WingStructure, tip: int, ends: list[float],
                       use_cache: bool) -> str:
    tol = 1e-9 * max(1.0, ends[-1])
    if p.hinge_stiffness_Nm_rad is None:
        sm = wing_solid_mesh(p, use_cache)
        nodes = _add_solid(b, sm)
        b.add_rigid_link(tip, nodes[sm.nodes_on_plane(1, ends[0], tol)])
        return f"{sm.n_elements} tetrahedra, {sm.n_nodes} nodes"
    meshes = wing_panel_meshes(p, use_cache)
    master = tip
    k6 = [_HINGE_LATCH_TRANSLATION_N_M] * 3 + [p.hinge_stiffness_Nm_rad] + [_HINGE_LATCH_ROTATION_NM_RAD] * 2
    for k, sm in enumerate(meshes):
        nodes = _add_solid(b, sm)
        root = nodes[sm.nodes_on_plane(1, ends[k], tol)]
        # the hinge on the inboard side of panel k: master (outboard end of the previous body) -- spring -- hinge node
        h = int(b.add_nodes([[0.0, ends[k], 0.0]], 6)[0])
        b.add_spring(master, h, k6)
        b.add_rigid_link(h, root)
        if k + 1 < len(meshes):
            master = int(b.add_nodes([[0.0, ends[k + 1], 0.0]], 6)[0])
            b.add_rigid_link(master, nodes[sm.nodes_on_plane(1, ends[k + 1], tol)])
    return (f"{sum(m.n_elements for m in meshes)} tetrahedra, {sum(m.n_nodes for m in meshes)} nodes "
            f"in {len(meshes)} panel meshes")


def _wing_panels_beam(b: FEModelBuilder, p: WingStructure, tip: int, ends: list[float]) -> None:
    g = p.panel_e_pa / (2.0 * (1.0 + p.panel_nu))
    # plate strip as a beam: bending stiffness D b = E h^3 b / (12 (1 - nu^2)) out of plane
    sec = BeamSection.rectangle(p.panel_chord_m, p.panel_thickness_m, p.panel_e_pa / (1.0 - p.panel_nu**2), g,
                                p.panel_rho_kg_m3)
    ne = p.beam_elements_per_panel
    prev = tip
    k6 = None if p.hinge_stiffness_Nm_rad is None else (
        [_HINGE_LATCH_TRANSLATION_N_M] * 3 + [p.hinge_stiffness_Nm_rad] + [_HINGE_LATCH_ROTATION_NM_RAD] * 2)
    for k in range(p.n_panels):
        ys = np.linspace(ends[k], ends[k + 1], ne + 1)
        nodes = b.add_nodes(np.c_[np.zeros(ne + 1), ys, np.zeros(ne + 1)], 6)
        b.add_frame(nodes, np.c_[np.arange(ne), np.arange(1, ne + 1)], sec, [1.0, 0.0, 0.0])
        if k6 is None:
            # latched hinge: a stiff spring (1e10 N/m, 1e9 N m/rad) between the coincident end nodes
            b.add_spring(prev, int(nodes[0]), [_HINGE_LATCH_TRANSLATION_N_M] * 3 + [_HINGE_LATCH_ROTATION_NM_RAD] * 3)
        else:
            b.add_spring(prev, int(nodes[0]), k6)
        prev = int(nodes[-1])


def antenna_fe_model(p: AntennaStructure) -> tuple[FEModel, int]:
    """Finite-element model of the antenna in Ra (boom along +x_a) and its interface node.

    Parameters
    ----------
    p : AntennaStructure
        antenna parameters.

    Returns
    -------
    model : FEModel
        FEModel (frame beams and the reflector's lumped mass).
    interface_node : int
        the 6-DOF node at P = (0, 0, 0).
    """
    b = FEModelBuilder()
    n = p.boom_elements
    nodes = b.add_nodes(np.c_[np.linspace(0.0, p.boom_length_m, n + 1), np.zeros(n + 1), np.zeros(n + 1)], 6)
    sec = _tube(p.boom_outer_diameter_m, p.boom_wall_m, p.boom_e_pa, p.boom_g_pa, p.boom_rho_kg_m3)
    b.add_frame(nodes, np.c_[np.arange(n), np.arange(1, n + 1)], sec, [0.0, 0.0, 1.0])
    J = np.diag([p.reflector_inertia_diameter_kg_m2, p.reflector_inertia_diameter_kg_m2, p.reflector_inertia_axis_kg_m2])
    b.add_point_mass(int(nodes[-1]), p.reflector_mass_kg, p.reflector_offset_m, J)
    desc = f"boom: {n} Euler-Bernoulli frame beams (aluminium tube); reflector: rigid lumped mass with inertia"
    return b.build(desc), int(nodes[0])


def _assumptions(name: str, p) -> tuple[str, ...]:
    common = (
        "linear elasticity, small displacements; cantilever modes clamped at the interface point P",
        f"modal damping zeta = {p.zeta:g} on every mode (reference-case assumption)",
        f"every cantilever mode up to {p.max_frequency_hz:g} Hz kept, at least {p.min_modes}"
        + ("" if p.min_effective_mass_fraction is None else
           f", plus the next modes until every direction has {p.min_effective_mass_fraction:.0%} of its effective mass"),
    )
    if isinstance(p, AntennaStructure):
        return common + (
            "boom: Euler-Bernoulli thin-walled tube (no shear deformation, no rotary inertia of bending)",
            "reflector rigid, lumped at the boom tip with its inertia (reference-case assumption)",
        )
    return common + (
        "yoke: Euler-Bernoulli thin-walled CFRP tube on the shaft axis",
        "panels: equivalent homogeneous isotropic plate (reference-case assumption)",
        "yoke tip rigidly linked to the whole root face of the first panel",
        "hinges latched rigid" if p.hinge_stiffness_Nm_rad is None
        else f"hinges: rotational springs {p.hinge_stiffness_Nm_rad:g} N m/rad about x_a, latched otherwise",
    )


def build_appendage(name: str, params: WingStructure | AntennaStructure | None = None,
                    use_cache: bool = True) -> AppendageStructure:
    """Build (or load from the cache) one reference-case appendage.

    Parameters
    ----------
    name : str
        appendage name (any; ``"north_wing"``, ``"south_wing"``, ``"antenna"`` have defaults).
    params : WingStructure or AntennaStructure or None, optional
        the parameter set (``None``: the reference case's values for ``name``).
    use_cache : bool, optional
        read and write the on-disk cache.

    Returns
    -------
    AppendageStructure
        AppendageStructure with the cantilever hybrid model at P, in Ra.
    """
    if params is None:
        params = default_structure(name)
    if not isinstance(params, (WingStructure, AntennaStructure)):
        raise StructuresInputError(f"appendage {name!r}: params must be a WingStructure or AntennaStructure, "
                                   f"got {type(params).__name__}")
    is_wing = isinstance(params, WingStructure)
    kind = "wing" if is_wing else "antenna"
    key = cache.cache_key(f"hybrid-{kind}", params.model_dump(mode="json"))
    hit = cache.load(key) if use_cache else None
    if hit is not None:
        result = _from_arrays(name, hit)
        _warn_effective_mass(result.hybrid)
        return result
    model, p_node = wing_fe_model(params, use_cache) if is_wing else antenna_fe_model(params)
    source = f"finite elements from geometry (structures.reference, {kind}): {model.description}"
    hyb = cantilever_hybrid(model, p_node, name, params.zeta, n_modes=params.min_modes,
                            max_frequency_hz=params.max_frequency_hz, source=source,
                            assumptions=_assumptions(name, params),
                            min_effective_mass_fraction=params.min_effective_mass_fraction)
    result = AppendageStructure(hyb, model.n_nodes, model.n_dof, model.description)
    if use_cache:
        cache.store(key, _to_arrays(result))
    return result


def _warn_effective_mass(h: CantileverHybridModel) -> None:
    frac = h.effective_mass_fraction()
    if np.any(frac < EFFECTIVE_MASS_THRESHOLD):
        warnings.warn(
            f"appendage {h.name!r}: the {h.n_modes} kept modes capture less than "
            f"{EFFECTIVE_MASS_THRESHOLD:.0%} of the rigid mass in some direction "
            f"(fractions {np.round(frac, 3).tolist()})",
            EffectiveMassWarning,
            stacklevel=3,
        )


def _to_arrays(r: AppendageStructure) -> dict[str, np.ndarray]:
    h = r.hybrid
    out = {
        "D_P": h.D_P, "L_P": h.L_P, "omega_rad_s": h.omega_rad_s, "zeta": h.zeta,
        "source": np.array(h.source), "assumptions": np.array(list(h.assumptions)),
        "meta": np.array([r.n_nodes, r.n_dof]), "mesh": np.array(r.mesh),
    }
    if h.shapes is not None:
        out.update(nodes_m=h.shapes.nodes_m, phi=h.shapes.phi, triangles=h.shapes.triangles, edges=h.shapes.edges)
    return out


def _from_arrays(name: str, a: dict[str, np.ndarray]) -> AppendageStructure:
    shapes = None
    if "phi" in a:
        shapes = ModeShapes(a["nodes_m"], a["phi"], a["triangles"], a["edges"])
    h = CantileverHybridModel(name, a["D_P"], a["L_P"], a["omega_rad_s"], a["zeta"], str(a["source"]),
                              tuple(str(s) for s in a["assumptions"]), shapes)
    n_nodes, n_dof = (int(v) for v in a["meta"])
    return AppendageStructure(h, n_nodes, n_dof, str(a["mesh"]))


def hybrid_from_table(name: str, table: dict, use_cache: bool = True) -> CantileverHybridModel:
    """Validate a scenario's structure table and build the appendage's cantilever hybrid model.

    Parameters
    ----------
    name : str
        appendage name (carried into the model).
    table : dict
        the ``[appendages.NAME.structure]`` mapping (``kind = "wing"`` or ``"antenna"``).
    use_cache : bool, optional
        read/write the disk cache.

    Returns
    -------
    CantileverHybridModel
        CantileverHybridModel at P in the appendage frame Ra. Invalid tables raise
        :class:`pydantic.ValidationError` (a ValueError) naming the key.
    """
    return build_appendage(name, parse_structure(table), use_cache).hybrid


def north_wing(params: WingStructure | None = None, use_cache: bool = True) -> CantileverHybridModel:
    """Cantilever hybrid model of the north wing at its root P_N, in its frame Ra (span +y_a).

    Parameters
    ----------
    params : WingStructure or None, optional
        wing parameters (``None``: the reference case).
    use_cache : bool, optional
        read/write the disk cache.

    Returns
    -------
    CantileverHybridModel
        CantileverHybridModel named ``"north_wing"``.
    """
    return build_appendage("north_wing", params, use_cache).hybrid


def south_wing(params: WingStructure | None = None, use_cache: bool = True) -> CantileverHybridModel:
    """Cantilever hybrid model of the south wing: the same model as the north wing, in its own Ra.

    Parameters
    ----------
    params : WingStructure or None, optional
        wing parameters (``None``: the reference case).
    use_cache : bool, optional
        read/write the disk cache.

    Returns
    -------
    CantileverHybridModel
        CantileverHybridModel named ``"south_wing"``.
    """
    return build_appendage("south_wing", params, use_cache).hybrid


def antenna(params: AntennaStructure | None = None, use_cache: bool = True) -> CantileverHybridModel:
    """Cantilever hybrid model of the antenna at P_ant, in its frame Ra (boom along +x_a).

    Parameters
    ----------
    params : AntennaStructure or None, optional
        antenna parameters (``None``: the reference case).
    use_cache : bool, optional
        read/write the disk cache.

    Returns
    -------
    CantileverHybridModel
        CantileverHybridModel named ``"antenna"``.
    """
    return build_appendage("antenna", params, use_cache).hybrid


def reference_appendages(wing: WingStructure | None = None, antenna_params: AntennaStructure | None = None,
                         use_cache: bool = True) -> dict[str, CantileverHybridModel]:
    """The three appendages of the reference case (the two wings share one reduction).

    Parameters
    ----------
    wing : WingStructure or None, optional
        wing parameters for both wings (``None``: the reference case).
    antenna_params : AntennaStructure or None, optional
        antenna parameters (``None``: the reference case).
    use_cache : bool, optional
        read/write the disk cache.

    Returns
    -------
    dict[str, CantileverHybridModel]
        dict ``{"north_wing", "south_wing", "antenna"} -> CantileverHybridModel``.
    """
    w = build_appendage("north_wing", wing, use_cache)
    south = CantileverHybridModel("south_wing", w.hybrid.D_P, w.hybrid.L_P, w.hybrid.omega_rad_s, w.hybrid.zeta,
                                  w.hybrid.source, w.hybrid.assumptions, w.hybrid.shapes)
    return {"north_wing": w.hybrid, "south_wing": south, "antenna": build_appendage("antenna", antenna_params, use_cache).hybrid}
