"""Readers for Nastran runs: f06 results, bdf decks, punch DMIG matrices. Depends on numpy only.

Public API
----------
read_f06, parse_f06_text -> F06Result
read_bdf, parse_bdf_lines -> BdfModel
read_dmig_punch -> dict[str, DmigMatrix]
lumped_mass_matrix, rigid_body_modes, participation_factors (nastran_io.modal)
NastranUnits (nastran_io.units)
NastranParseError, NastranDataError (nastran_io.errors)
"""

from .bdf import BdfModel, parse_bdf_lines, read_bdf
from .errors import NastranDataError, NastranError, NastranParseError
from .f06 import parse_f06_text, read_f06
from .punch import DmigMatrix, read_dmig_punch
from .results import (ComplexEigenvalues, EigenvalueTable, Eigenvectors, F06Result,
                      GridPointWeight, MeffMass, ModalTable)

__all__ = [
    "BdfModel", "parse_bdf_lines", "read_bdf", "NastranDataError", "NastranError",
    "NastranParseError", "parse_f06_text", "read_f06", "DmigMatrix", "read_dmig_punch",
    "ComplexEigenvalues", "EigenvalueTable", "Eigenvectors", "F06Result", "GridPointWeight",
    "MeffMass", "ModalTable",
]
