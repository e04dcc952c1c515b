"""Geometry -> finite elements -> modal models of spacecraft appendages."""

from structures.hybrid import CantileverHybridModel, HybridModelError, ModeShapes, rigid_mass_matrix, skew

__all__ = ["CantileverHybridModel", "HybridModelError", "ModeShapes", "rigid_mass_matrix", "skew"]
