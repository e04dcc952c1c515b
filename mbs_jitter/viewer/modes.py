"""Modes to show: an appendage's cantilever modes, and the coupled modes of the spacecraft.

Coupled modes are the undamped modes of the linear spacecraft model in hybrid coordinates
(:func:`mbs_jitter.hybrid_assembly.hybrid_matrices`): ``K v = omega^2 M v`` with
``q = [x_O (hub translation and small rotation at the system centre of mass O, Rb) ; theta
(free joints) ; eta (modal coordinates of every appendage)]``. The rigid-body (and free-joint)
motions have zero frequency and are not listed. Eigenvectors are mass-normalised
(``v^T M v = 1``). With ``joints="locked"`` every revolute joint is clamped at its tilt (the
drive holds the array); with ``"free"`` the joints turn freely (zero motor torque).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import scipy.linalg as sla

from mbs_io import read_only
from mbs_jitter.hybrid_assembly import hybrid_matrices
from mbs_jitter.spacecraft import Spacecraft
from mbs_jitter.viewer.geometry import MeshReport, ViewerError, nastran_mesh_report
from structures.hybrid import CantileverHybridModel, ModeShapes

__all__ = ["AppendageModes", "CoupledModes", "appendage_modes", "coupled_modes", "nastran_appendage_modes"]


@dataclass(frozen=True)
class AppendageModes:
    """Cantilever modes of one appendage, with their shapes on geometry.

    Attributes
    ----------
    name : str
        appendage name.
    frequencies_hz : ndarray, shape (N,)
        cantilever frequencies, Hz.
    shapes : ModeShapes or None
        mode shapes on the nodes (frame Ra, origin P, SI; mass-normalised), or None.
    source : str
        where the modes came from.
    notes : tuple of str
        statements about the data (units, what is not drawn).
    """

    name: str
    frequencies_hz: np.ndarray
    shapes: ModeShapes | None
    source: str
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        f = read_only(np.atleast_1d(self.frequencies_hz).reshape(-1))
        if self.shapes is not None and self.shapes.phi.shape[0] != f.size:
            raise ViewerError(f"appendage {self.name!r}: {self.shapes.phi.shape[0]} mode shapes for "
                              f"{f.size} frequencies")
        object.__setattr__(self, "frequencies_hz", f)
        object.__setattr__(self, "notes", tuple(self.notes))

    @property
    def n_modes(self) -> int:
        return int(self.frequencies_hz.size)

    def table(self) -> list[tuple[int, float]]:
        """``[(mode number from 1, frequency Hz), ...]``.

        Returns
        -------
        list[tuple[int, float]]
            (mode number from 1, frequency in Hz) of every mode.
        """
        return [(i + 1, float(f)) for i, f in enumerate(self.frequencies_hz)]


def appendage_modes(model: CantileverHybridModel) -> AppendageModes:
    """The cantilever modes of a hybrid model.

    Parameters
    ----------
    model : CantileverHybridModel
        the appendage's cantilever hybrid model (its ``shapes`` may be None).

    Returns
    -------
    AppendageModes
        AppendageModes with the frequencies ``omega_rad_s / 2 pi`` (Hz) and the model's shapes.
    """
    if not isinstance(model, CantileverHybridModel):
        raise ViewerError(f"expected a CantileverHybridModel, got {type(model).__name__}")
    notes = () if model.shapes is not None else (f"{model.name}: no mode shapes on geometry (modal data only)",)
    return AppendageModes(model.name, model.omega_rad_s / (2.0 * np.pi), model.shapes, model.source, notes)


def nastran_appendage_modes(f06, deck=None, *, interface_grid: int, units, n_modes: int | None = None,
                            subcase: int | None = None, name: str | None = None) -> tuple[AppendageModes, MeshReport]:
    """Cantilever modes of a Nastran normal-modes run, on the deck's grids.

    Parameters
    ----------
    f06 : str or path-like
        the run's f06 file (with printed eigenvectors).
    deck : str or path-like or None, optional
        the bulk-data deck (geometry and connectivity); None: the f06's sorted bulk data
        echo, when it prints the grids and elements.
    interface_grid : int
        grid id of the clamped interface P (origin of the frame Ra).
    units : str or NastranUnits
        the run's unit system, a preset name (``"SI"``, ``"mm-t-s"``, ``"in-lbf-s"``...) or
        :class:`nastran_io.units.NastranUnits`.
    n_modes, subcase : int or None, optional
        which modes (default: the leading ones with printed eigenvectors).
    name : str or None, optional
        appendage name (default: the f06 file stem).

    Returns
    -------
    tuple[AppendageModes, MeshReport]
        (AppendageModes in SI units, MeshReport of what of the deck is drawn). The notes say
        where the geometry came from and whether the run's constraints clamp the interface grid
        (a ``WARNING:`` note when they do not: the shapes are drawn all the same, relative to P).
    """
    from nastran_io import NastranDataError
    from nastran_io.units import NastranUnits
    from structures.nastran import check_interface, load_run, mode_shapes_from_nastran

    u = NastranUnits.preset(units) if isinstance(units, str) else units
    run = load_run(f06, deck)
    if run.deck is None or run.params_only or not run.deck.grids:
        why = ("its sorted bulk data echo holds PARAM cards only" if run.params_only else
               "it prints no sorted bulk data echo" if run.deck is None else "its bulk data echo has no GRID")
        raise NastranDataError(f"{f06}: the mode shapes need the run's geometry and {why}: give the deck "
                               "(--deck BDF)")
    shapes = mode_shapes_from_nastran(run, interface_grid=interface_grid, units=u, n_modes=n_modes,
                                      subcase=subcase)
    table = run.f06.modes(subcase)
    n = shapes.phi.shape[0]
    freq = u.omega_to_si(table.radians[:n]) / (2.0 * np.pi)
    grids = set()
    for v in run.f06.eigenvectors:
        grids.update(int(g) for g in v.grid_ids)
    report = nastran_mesh_report(run.deck, sorted(grids))
    constraints: list[str] = []
    try:
        check_interface(run, int(interface_grid), None, False, constraints)
    except NastranDataError as exc:  # e.g. several SPC sets and no case control to choose one
        constraints.append(f"WARNING: the run's constraints could not be checked: {exc}")
    notes = ((u.describe(), f"frame Ra: Nastran basic axes, origin at grid {interface_grid}",
              f"geometry: {run.deck_source}") + tuple(constraints) + report.lines())
    label = name or Path(f06).stem
    source = f"Nastran run {f06} with " + (f"deck {deck}" if deck is not None else "its sorted bulk data echo")
    return AppendageModes(label, freq, shapes, source, notes), report


@dataclass(frozen=True)
class CoupledModes:
    """Undamped flexible modes of the free-floating spacecraft, in hybrid coordinates.

    Attributes
    ----------
    spacecraft : Spacecraft
        the model the modes belong to (joints locked when ``joints == "locked"``).
    frequencies_hz : ndarray, shape (n,)
        ascending, Hz.
    vectors : ndarray, shape (n_coord, n)
        mass-normalised eigenvectors (columns), units of each coordinate per
        kg^1/2 m (translations m, rotations rad, modal coordinates kg^1/2 m).
    coordinates : tuple of str
        names of the hybrid coordinates (``x_tx`` ... ``x_rz``, ``theta_<joint>``,
        ``<appendage>_eta<i>``).
    point_m : ndarray, shape (3,)
        the point O of the hub coordinates (system centre of mass), Rb, m.
    joints : str
        "locked" or "free".
    """

    spacecraft: Spacecraft
    frequencies_hz: np.ndarray
    vectors: np.ndarray
    coordinates: tuple[str, ...]
    point_m: np.ndarray
    joints: str

    @property
    def n_modes(self) -> int:
        return int(self.frequencies_hz.size)

    def table(self) -> list[tuple[int, float]]:
        """``[(mode number from 1, frequency Hz), ...]``.

        Returns
        -------
        list[tuple[int, float]]
            (mode number from 1, frequency in Hz) of every mode.
        """
        return [(i + 1, float(f)) for i, f in enumerate(self.frequencies_hz)]

    def mode(self, k: int) -> dict[str, np.ndarray]:
        """Coordinates of mode ``k`` (from 1): ``hub`` (6,), ``theta`` {joint: angle}, ``eta`` {appendage: (N,)}.

        Parameters
        ----------
        k : int
            the mode number, from 1.

        Returns
        -------
        dict[str, ndarray]
            its ``hub``, ``theta`` and ``eta`` coordinates.
        """
        if not 1 <= k <= self.n_modes:
            raise ViewerError(f"coupled mode {k} outside 1..{self.n_modes}")
        v = self.vectors[:, k - 1]
        idx = {c: i for i, c in enumerate(self.coordinates)}
        theta = {a.name: float(v[idx[f"theta_{a.name}"]]) for a in self.spacecraft.joints}
        eta = {}
        for a in self.spacecraft.appendages:
            eta[a.name] = np.array([v[idx[f"{a.name}_eta{i + 1}"]] for i in range(a.modal.n_modes)])
        return {"hub": np.array(v[:6]), "theta": theta, "eta": eta}


def coupled_modes(sc: Spacecraft, joints: Literal["locked", "free"] = "locked") -> CoupledModes:
    """The flexible modes of the spacecraft's linear model (see the module docstring).

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft at its joint tilts.
    joints : {'locked', 'free'}, optional
        ``"locked"`` (revolute joints clamped at their tilt) or ``"free"``.

    Returns
    -------
    CoupledModes
        CoupledModes, ascending in frequency, each eigenvector signed so that its largest modal
        coordinate is positive.
    """
    if joints not in ("locked", "free"):
        raise ViewerError(f"joints = {joints!r} must be 'locked' or 'free'")
    s = sc.locked() if joints == "locked" else sc
    H = hybrid_matrices(s)
    n = H.M.shape[0]
    if n == H.n_rigid:
        raise ViewerError(f"spacecraft {sc.name!r} has no flexible mode (no appendage modes)")
    lam, vec = sla.eigh(H.K, H.M)
    order = np.argsort(lam)
    lam, vec = lam[order], vec[:, order]
    # the n_rigid smallest are the rigid and free-joint motions (zero stiffness on those coordinates)
    lam, vec = lam[H.n_rigid:], vec[:, H.n_rigid:]
    # sign convention: the largest modal coordinate of each mode is positive
    big = np.argmax(np.abs(vec[H.n_rigid:]), axis=0) + H.n_rigid
    vec = vec * np.sign(vec[big, np.arange(vec.shape[1])])
    f = np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * np.pi)
    return CoupledModes(s, read_only(f), read_only(vec), tuple(H.coordinates), read_only(H.point_m), joints)
