"""The error root of :mod:`structures`.

Every error :mod:`structures` raises for bad input (a geometry, a section, a material, a mesh
request, a modal model, a super-element chain, a Nastran unit table) is a
:class:`StructuresInputError`; each module's own type (``BeamError``, ``SolidError``,
``FEModelError``, ``ModalError``, ``HybridModelError``, ``SuperElementError``) subclasses it.
It is a ``ValueError``, so callers that catch ``ValueError`` keep working.
:mod:`mbs_jitter.errors` counts it among the input errors the command line reports in one line
(this package does not import :mod:`mbs_jitter`).
"""

from __future__ import annotations

__all__ = ["StructuresInputError"]


class StructuresInputError(ValueError):
    """Bad input to :mod:`structures`: names the object, the field and the value."""
