"""3D views of the spacecraft, its appendages' modes, its coupled modes and saved results.

Pipeline: mode shapes (:mod:`structures.hybrid`) -> drawable surfaces
(:mod:`~mbs_jitter.viewer.geometry`) -> modes to show (:mod:`~mbs_jitter.viewer.modes`) ->
engine-independent scenes (:mod:`~mbs_jitter.viewer.scene`, :mod:`~mbs_jitter.viewer.playback`)
-> meshcat (:mod:`~mbs_jitter.viewer.meshcat_adapter`, the only module that imports it): a
self-contained HTML page, or a server on 127.0.0.1.
"""

from mbs_jitter.viewer.geometry import (MeshReport, SurfaceMesh, ViewerError, displacement_colours,
                                        nastran_mesh_report, surface_from_shapes)
from mbs_jitter.viewer.modes import (AppendageModes, CoupledModes, appendage_modes, coupled_modes,
                                     nastran_appendage_modes)
from mbs_jitter.viewer.playback import playback_scene, read_result
from mbs_jitter.viewer.scene import Scene, appendage_mode_scene, coupled_mode_scene, spacecraft_scene

__all__ = [
    "ViewerError", "SurfaceMesh", "MeshReport", "surface_from_shapes", "displacement_colours",
    "nastran_mesh_report", "AppendageModes", "CoupledModes", "appendage_modes", "coupled_modes",
    "nastran_appendage_modes", "Scene", "spacecraft_scene", "appendage_mode_scene", "coupled_mode_scene",
    "playback_scene", "read_result",
]
