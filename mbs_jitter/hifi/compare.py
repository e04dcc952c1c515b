"""Comparison of the linearised Exudyn model with the linear (SDT/LFT) model, with the same modes.

The linear side is :func:`mbs_jitter.linear.inverse_model` of the same spacecraft (the same
truncated cantilever hybrid models, the same tilt): the model the LFT of
:mod:`mbs_jitter.lft` evaluates to at that tilt. Checked: the flexible eigenfrequencies and
the frequency responses from the drive torques ``Cm_<joint>`` (and the hub torques) to the
hub attitude and the joint angles.

FRF error: at each frequency of a log grid, ``|G_hifi - G_lin| / |G_lin|``; points where
``|G_lin|`` is below ``ZERO_BAND`` times its largest value within +-``BAND_DECADES`` decades
(the narrow neighbourhood of a transmission zero, where a relative error has no meaning)
are excluded and counted. With bodies of another reduction (the mesh path) the frequencies differ a
little, and within a resonance's half-power band (relative width ``2 zeta``) a frequency shift of
the same order changes the response by O(1), and near a transmission zero (the appendages'
cantilever frequencies, in the responses to the hub attitude) a shift of the zero does the same:
``max_rel_frf_err_attitude_off_resonance`` is the error of the responses to the hub attitude
relative to the channel's local level (its largest value within +-``BAND_DECADES``), outside
``RESONANCE_BAND`` (relative) of every flexible frequency of either model. Near a lightly damped
resonance a relative frequency error ``e`` changes the response by about ``e / d`` at a relative
detuning ``d``: 5 % keeps that under 10 % for ``e`` = 0.5 %. Channels
whose largest value is below ``NEGLIGIBLE`` times the largest of the same input (couplings
that vanish by symmetry, e.g. the drive torque to the roll attitude at zero tilt) are skipped.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from mbs_jitter import linear
from mbs_jitter import signals as sg
from mbs_jitter.spacecraft import Spacecraft

__all__ = ["ComparisonRow", "compare_at_tilt", "truncate_modes", "ZERO_BAND", "BAND_DECADES", "NEGLIGIBLE", "N_FREQ",
           "RESONANCE_BAND"]

#: relative level below which a point of a channel counts as near a zero
ZERO_BAND = 1e-2
#: half width of the window of the local reference level, decades
BAND_DECADES = 0.2
#: relative level below which a whole channel is a vanishing coupling
NEGLIGIBLE = 1e-6
#: number of flexible frequencies compared
N_FREQ = 10
#: relative half width about each flexible frequency excluded from ``max_rel_frf_err_off_resonance``
RESONANCE_BAND = 0.05


@dataclass(frozen=True)
class ComparisonRow:
    """One tilt of the comparison (SI units; frequencies in Hz).

    Attributes
    ----------
    tilt_deg : float
        joint tilt of every revolute joint, deg.
    freq_hz_exudyn, freq_hz_lft : ndarray, shape (n,)
        first flexible frequencies of both models, Hz.
    max_rel_freq_err : float
        max relative difference of those frequencies.
    max_rel_frf_err : float
        max pointwise relative FRF difference over the compared channels.
    frf_channels : tuple of tuple[str, str]
        the (input, output) pairs compared.
    frequency_hz : ndarray, shape (m,)
        FRF grid, Hz.
    frf_exudyn, frf_lft : ndarray, shape (m, n_channels)
        complex responses.
    excluded_points : int
        number of (frequency, channel) points excluded near zeros.
    bodies : str
        which path built the Exudyn model's flexible bodies (``hybrid`` or ``mesh``) and how.
    max_rel_frf_err_attitude : float
        max relative FRF difference over the channels to the hub attitude.
    max_rel_frf_err_attitude_off_resonance : float
        the attitude channels' difference relative to their local
        level (largest value within +-``BAND_DECADES``), outside ``RESONANCE_BAND`` of every flexible
        frequency of either model.
    """

    tilt_deg: float
    freq_hz_exudyn: np.ndarray
    freq_hz_lft: np.ndarray
    max_rel_freq_err: float
    max_rel_frf_err: float
    frf_channels: tuple[tuple[str, str], ...]
    frequency_hz: np.ndarray
    frf_exudyn: np.ndarray
    frf_lft: np.ndarray
    excluded_points: int
    bodies: str = "hybrid"
    max_rel_frf_err_attitude: float = float("nan")
    max_rel_frf_err_attitude_off_resonance: float = float("nan")

    def to_dict(self) -> dict:
        """The CLI figures (JSON-ready).

        Returns
        -------
        dict
            the row's figures, JSON-ready.
        """
        return {
            "tilt_deg": self.tilt_deg,
            "freq_hz_exudyn": self.freq_hz_exudyn.tolist(),
            "freq_hz_lft": self.freq_hz_lft.tolist(),
            "max_rel_freq_err": self.max_rel_freq_err,
            "max_rel_frf_err": self.max_rel_frf_err,
            "max_rel_frf_err_attitude": self.max_rel_frf_err_attitude,
            "max_rel_frf_err_attitude_off_resonance": self.max_rel_frf_err_attitude_off_resonance,
            "frf_inputs": sorted({u for u, _ in self.frf_channels}),
            "excluded_points": self.excluded_points,
            "f_max_hz": float(self.frequency_hz[-1]),
            "bodies": self.bodies,
        }


def truncate_modes(sc: Spacecraft, n_wing: int | None = 10, n_fixed: int | None = 4) -> Spacecraft:
    """The spacecraft with the first ``n_wing`` modes of each revolute appendage and ``n_fixed`` of the others.

    ``None`` keeps all modes; a count larger than the model's keeps all of them.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.
    n_wing : int or None, optional
        modes kept on each appendage on a revolute joint.
    n_fixed : int or None, optional
        modes kept on each other appendage.

    Returns
    -------
    Spacecraft
        a new spacecraft with the truncated appendage models.
    """
    apps = []
    for a in sc.appendages:
        n = n_wing if a.is_revolute else n_fixed
        apps.append(a if n is None or n >= a.modal.n_modes else replace(a, modal=a.modal.truncated(n)))
    return replace(sc, appendages=tuple(apps))


def _local_max(mag: np.ndarray, f: np.ndarray) -> np.ndarray:
    lf = np.log10(f)
    lo = np.searchsorted(lf, lf - BAND_DECADES)
    hi = np.searchsorted(lf, lf + BAND_DECADES, side="right")
    return np.array([mag[a:b].max() for a, b in zip(lo, hi)])


def _frf(sys, w, inputs, outputs):
    return linear.frequency_response(sys, w, inputs=inputs, outputs=outputs)


def compare_at_tilt(sc: Spacecraft, tilt_deg: float, *, f_min_hz: float = 0.01, f_max_hz: float = 50.0,
                    n_points: int = 400, n_freq: int = N_FREQ, bodies=None, bodies_label: str = "hybrid",
                    hub_torques: bool = False) -> ComparisonRow:
    """Linearise the Exudyn model of ``sc`` at ``tilt_deg`` (every revolute joint) and compare.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft (already truncated to the modes to compare).
    tilt_deg : float
        tilt of every revolute joint, deg.
    f_min_hz, f_max_hz : float, optional
        the bounds of the log frequency grid of the FRF comparison, Hz.
    n_points : int, optional
        the number of points of that grid.
    n_freq : int, optional
        number of flexible frequencies compared.
    bodies : mapping[str, FfrfInvariants] or None, optional
        appendage name -> FFRF invariants for the Exudyn side (the mesh path); the
        linear side is always ``sc``'s linear model.
    bodies_label : str, optional
        what built the Exudyn side's bodies (copied into the row).
    hub_torques : bool, optional
        compare the responses to the hub torques ``T_x..T_z`` as well as to the drive torques.

    Returns
    -------
    ComparisonRow
        the frequencies and FRFs of both sides, and their differences.
    """
    from mbs_jitter.hifi.linearize import linearize
    from mbs_jitter.hifi.exudyn_adapter import build_model

    s = sc.with_tilts(np.radians(tilt_deg))
    lin = linearize(build_model(s, bodies=bodies))
    ref = linear.inverse_model(s)
    f_lin_all = np.sort(linear.summarise(s).frequencies_free_hz)
    f_lin_all = f_lin_all[f_lin_all > 1e-4]
    f_lin = f_lin_all[:n_freq]
    f_hi = lin.frequencies_hz[:n_freq]
    m = min(len(f_lin), len(f_hi))
    ferr = float(np.max(np.abs(f_hi[:m] - f_lin[:m]) / f_lin[:m])) if m else 0.0
    joints = [a.name for a in s.joints]
    # the drive torques; a spacecraft without revolute joints is compared on its hub torques
    inputs = [sg.joint_torque(j) for j in joints] or list(sg.WRENCH[3:])
    if hub_torques and joints:
        inputs = list(sg.WRENCH[3:]) + inputs
    outputs = list(sg.ATTITUDE) + [sg.joint_angle(j) for j in joints]
    fz = np.logspace(np.log10(f_min_hz), np.log10(f_max_hz), n_points)
    w = 2 * np.pi * fz
    Gh = _frf(lin.system, w, inputs, outputs)
    Gl = _frf(ref, w, inputs, outputs)
    chans, hs, ls = [], [], []
    excluded = 0
    err = 0.0
    err_off = 0.0
    err_att = 0.0
    f_all = np.concatenate([lin.frequencies_hz, f_lin_all])
    off = np.all(np.abs(fz[:, None] / f_all[None, :] - 1.0) > RESONANCE_BAND, axis=1)
    for j, u in enumerate(inputs):
        top = np.abs(Gl[:, :, j]).max()
        for i, y in enumerate(outputs):
            gl, gh = Gl[:, i, j], Gh[:, i, j]
            peak = np.abs(gl).max()
            if peak <= NEGLIGIBLE * top:
                continue
            local = _local_max(np.abs(gl), fz)
            ok = np.abs(gl) >= ZERO_BAND * local
            excluded += int(np.sum(~ok))
            rel = np.abs(gh - gl) / np.abs(gl)
            err = max(err, float(np.max(rel[ok])))
            if y in sg.ATTITUDE:
                err_att = max(err_att, float(np.max(rel[ok])))
                if np.any(off):
                    err_off = max(err_off, float(np.max((np.abs(gh - gl) / local)[off])))
            chans.append((u, y))
            hs.append(gh)
            ls.append(gl)
    return ComparisonRow(float(tilt_deg), f_hi[:m], f_lin[:m], ferr, err, tuple(chans), fz,
                         np.column_stack(hs), np.column_stack(ls), excluded, bodies_label, err_att, err_off)
