"""The unit system of a Nastran run and its conversion to SI.

A Nastran run has no unit system of its own: it uses whatever consistent set the deck
was written in. The caller states it: the length unit and the consistent mass unit (the
mass unit in which ``deck mass x WTMASS`` is expressed), both in SI, and the time unit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["NastranUnits", "UNIT_PRESETS"]

#: lbf s^2 / in in kg: 4.4482216152605 N / 0.0254 m s^-2
_SLINCH_KG = 4.4482216152605 / 0.0254


@dataclass(frozen=True)
class NastranUnits:
    """Consistent unit set of a run.

    Attributes
    ----------
    name : str
        label, e.g. ``"mm-t-s"``.
    length_m : float
        one length unit in metres.
    mass_kg : float
        one consistent mass unit (deck mass x WTMASS) in kilograms.
    time_s : float
        one time unit in seconds.
    """

    name: str
    length_m: float
    mass_kg: float
    time_s: float = 1.0

    def __post_init__(self) -> None:
        for fname in ("length_m", "mass_kg", "time_s"):
            v = getattr(self, fname)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ValueError(f"NastranUnits.{fname} = {v!r} must be a finite number > 0")

    @classmethod
    def preset(cls, name: str) -> "NastranUnits":
        """One of :data:`UNIT_PRESETS` by name (``ValueError`` listing them otherwise).

        Parameters
        ----------
        name : str
            a key of :data:`UNIT_PRESETS`.

        Returns
        -------
        NastranUnits
            the preset's unit system.

        Raises
        ------
        ValueError
            ``name`` is not a preset (the presets are listed).
        """
        try:
            return UNIT_PRESETS[name]
        except KeyError:
            raise ValueError(f"unit system {name!r} is not one of {sorted(UNIT_PRESETS)}") from None

    def rigid_scale(self) -> np.ndarray:
        """(6,) s with D_SI = diag(s) D diag(s) and L_SI = diag(s) L (6x6 masses, 6xN factors).

        Returns
        -------
        ndarray, shape (6,)
            the scale ``s``.
        """
        r = np.sqrt(self.mass_kg)
        return np.array([r, r, r, r * self.length_m, r * self.length_m, r * self.length_m])

    def mass_matrix_to_si(self, D) -> np.ndarray:
        """6x6 rigid mass matrix (mass, mass length, mass length^2 blocks) to SI.

        Parameters
        ----------
        D : array_like, shape (6, 6)
            the matrix in the run's units.

        Returns
        -------
        ndarray, shape (6, 6)
            the matrix in SI.
        """
        s = self.rigid_scale()
        return s[:, None] * np.asarray(D, float) * s[None, :]

    def factors_to_si(self, L) -> np.ndarray:
        """(6, N) mass-normalised participation factors to SI (kg^1/2, kg^1/2 m).

        Parameters
        ----------
        L : array_like, shape (6, N)
            the factors in the run's units.

        Returns
        -------
        ndarray, shape (6, N)
            the factors in SI.
        """
        return self.rigid_scale()[:, None] * np.asarray(L, float)

    def omega_to_si(self, omega) -> np.ndarray:
        """Pulsations (rad per time unit) to rad/s.

        Parameters
        ----------
        omega : array_like
            pulsations, rad per time unit of the run.

        Returns
        -------
        ndarray
            the pulsations, rad/s.
        """
        return np.asarray(omega, float) / self.time_s

    def shapes_to_si(self, phi_translational) -> np.ndarray:
        """Mass-normalised translational mode shapes to SI (kg^-1/2).

        Parameters
        ----------
        phi_translational : array_like
            the shapes in the run's units.

        Returns
        -------
        ndarray
            the shapes in SI, kg^-1/2.
        """
        return np.asarray(phi_translational, float) / np.sqrt(self.mass_kg)

    def describe(self) -> str:
        """One line stating the unit set (recorded in the models' assumptions).

        Returns
        -------
        str
            the line.
        """
        return (f"source units {self.name}: length unit = {self.length_m:g} m, consistent mass unit "
                f"= {self.mass_kg:g} kg, time unit = {self.time_s:g} s")


UNIT_PRESETS: dict[str, NastranUnits] = {
    "SI": NastranUnits("SI", 1.0, 1.0),
    "m-kg-s": NastranUnits("m-kg-s", 1.0, 1.0),
    "mm-t-s": NastranUnits("mm-t-s", 1e-3, 1e3),
    "mm-kg-s": NastranUnits("mm-kg-s", 1e-3, 1.0),
    "mm-kg-ms": NastranUnits("mm-kg-ms", 1e-3, 1.0, 1e-3),
    "in-lbf-s": NastranUnits("in-lbf-s", 0.0254, _SLINCH_KG),
}
