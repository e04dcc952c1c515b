"""Domain errors of mbs-jitter. All subclass ValueError."""

from __future__ import annotations

from structures.hybrid import HybridModelError

__all__ = ["ModelError", "ScenarioError", "HybridModelError"]


class ModelError(ValueError):
    """An invalid spacecraft model: names the object, the field and the value."""


class ScenarioError(ValueError):
    """An invalid scenario file: names the file, the key and, where known, the line."""
