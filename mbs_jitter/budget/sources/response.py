"""The closed loop from the hub wrench at the centre of mass to the hub attitude, in modal form.

The path from a source to the line of sight is the closed loop of the budget, linear: the
structure (inverse model at the scenario's tilts, ``J_Gear`` on each joint), the PD of Eq. (14)
(continuous: its 0.06 rad/s bandwidth is far below the sources' lines) and each SADM as its
linear drive train (the gearbox spring ``K_Gear`` and the friction slope at the nominal speed
between the joint and the motor, which holds: :mod:`mbs_jitter.budget.frequency`). A source's
wrench enters as the hub wrench at the system's centre of mass (inputs ``F_x .. T_z``).
The loop is the budget's one builder, :func:`mbs_jitter.budget.loop.closed_loop` (drive
``"spring"``, inputs ``F_x .. T_z``, outputs the attitude); its eigen-decomposition gives the modal form.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mbs_io import read_only
from mbs_jitter import signals as sg
from mbs_jitter.aocs import PDAttitudeControl
from mbs_jitter.budget import loop
from mbs_jitter.budget.closed_loop import BudgetInputError
from mbs_jitter.budget.loop import drive_slope_N_m_s_per_rad
from mbs_jitter.config.budget import AocsConfig
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.sources import LineSpectrum
from mbs_jitter.spacecraft import Spacecraft

__all__ = ["WrenchResponse", "wrench_response", "AXES"]

#: the attitude axes of the responses, in the order of their columns
AXES = ("x", "y", "z")
_AXES = AXES


@dataclass(frozen=True)
class WrenchResponse:
    """The closed loop from the hub wrench at the centre of mass to the hub attitude, in modal form.

    ``H(j w) = C V diag(1 / (j w - lambda)) V^-1 B``, (3, 6) per frequency: rad per N (forces)
    and rad per N m (torques).

    Attributes
    ----------
    eigenvalues : (n,) closed-loop poles, rad/s.
    cv : (3, n) attitude rows in modal coordinates.
    vb : (n, 6) wrench columns in modal coordinates.
    com_m : (3,) the system's centre of mass in the hub frame, m.
    inertia_com_kg_m2 : (3, 3) the system's inertia about it.
    modes_hz, modes_zeta : the lightly damped closed-loop modes (zeta < 0.2, above 0.05 Hz): frequency and damping.
    assumptions : what the response rests on.
    """

    eigenvalues: np.ndarray
    cv: np.ndarray
    vb: np.ndarray
    com_m: np.ndarray
    inertia_com_kg_m2: np.ndarray
    modes_hz: np.ndarray
    modes_zeta: np.ndarray
    assumptions: tuple[str, ...] = field(default=())

    def at(self, freq_hz) -> np.ndarray:
        """``H`` at ``freq_hz``: (nf, 3, 6) complex."""
        s = 2j * np.pi * np.asarray(freq_hz, float).reshape(-1)
        r = 1.0 / (s[:, None] - self.eigenvalues[None, :])
        return np.einsum("an,fn,nm->fam", self.cv, r, self.vb)

    def los(self, lines: LineSpectrum) -> np.ndarray:
        """Attitude phasors of the lines: (n, 3) complex (rad), ``att = Im(a exp(i 2 pi f t))``."""
        if lines.n == 0:
            return np.zeros((0, 3), complex)
        return np.einsum("fam,fm->fa", self.at(lines.freq_hz), lines.phasor)


def wrench_response(sc: Spacecraft, sadm: SadmConfig, aocs: AocsConfig) -> WrenchResponse:
    """The closed-loop hub wrench -> attitude response of the budget's spacecraft.

    Parameters
    ----------
    sc : the spacecraft as built from the scenario (``J_Gear`` is added here, as the budget does).
    sadm, aocs : the scenario's tables (``K_Gear``, the friction slope, ``J_Gear``; the PD).

    Returns
    -------
    WrenchResponse

    Raises
    ------
    BudgetInputError
        When the closed loop is not asymptotically stable.
    """
    g = loop.closed_loop(sc, sadm, aocs, drive="spring", inputs=sg.WRENCH, outputs=sg.ATTITUDE)
    lam, V = np.linalg.eig(np.asarray(g.A, float))
    if np.max(lam.real) >= 0.0:
        raise BudgetInputError(f"the closed loop of the budget is not stable (pole {lam[np.argmax(lam.real)]:.4g} rad/s)")
    vb = np.linalg.solve(V, np.asarray(g.B, float).astype(complex))
    cv = np.asarray(g.C, float).astype(complex) @ V
    mp = sc.mass_properties()
    kp, kv = PDAttitudeControl.from_config(aocs).gains(np.diag(mp.inertia_com_kg_m2))
    c_drive = drive_slope_N_m_s_per_rad(sadm) if sc.joints else 0.0
    wn = np.abs(lam)
    zeta = -lam.real / np.where(wn > 0, wn, 1.0)
    keep = (lam.imag > 0) & (zeta < 0.2) & (wn / (2 * np.pi) > 0.05)
    order = np.argsort(wn[keep])
    assumptions = (
        "linear closed loop: inverse model at the scenario's tilts, J_Gear on each joint, continuous PD of Eq. (14) "
        f"(kp {kp[0]:.4g} 1/s, kv {np.round(kv, 4).tolist()} N m s), each SADM a linear drive train "
        f"(K_Gear {sadm.k_gear_N_m_per_rad:g} N m/rad, friction slope {c_drive:.4g} N m s/rad)",
        "sources on the hub: their wrench reduced to the system's centre of mass "
        f"{np.round(mp.com_m, 6).tolist()} m",
        "modes above the highest kept appendage mode are missing (the structure is rigid there)",
    )
    return WrenchResponse(read_only(lam, complex), read_only(cv, complex), read_only(vb, complex),
                          read_only(mp.com_m), read_only(mp.inertia_com_kg_m2), read_only(wn[keep][order] / (2 * np.pi)),
                          read_only(zeta[keep][order]), assumptions)
