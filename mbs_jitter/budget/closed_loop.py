"""One closed-loop case of the jitter budget: the flexible spacecraft, two SADMs, the PD and the metrics.

The structure is the linear inverse model of :func:`mbs_jitter.linear.inverse_model` (inputs
``T_x, T_y, T_z`` and ``Cm_<joint>``; the forces are zero here), with the gearbox output inertia
``J_Gear`` added to every driven appendage on its joint axis (the SADM co-simulation expects the
structure to carry it), discretised exactly with a zero-order hold at the structure step. The
SADM kernel runs at its fine step inside each structure step (``local`` co-simulation scheme of
:mod:`mbs_jitter.sadm.cosim`); the PD of Eq. (14) runs at its own rate. The compiled loop is
:func:`mbs_jitter._kernels.closed_loop.run_closed_loop`.

Sense of the drives: one driver feeds every wing, and the wings turn the same way about the
first driven wing's axis in the hub frame (sun tracking, no differential tilt). A wing whose
joint axis points the other way in the hub frame (the south wing, mounted turned by 180 deg)
is driven negatively about its own axis: ``s_i = sign(a_i . a_1)``.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Mapping

import control as ct
import numpy as np
from scipy.linalg import expm

from mbs_io import freeze_fields
from mbs_jitter import linear
from mbs_jitter import signals as sg
from mbs_jitter.aocs import PDAttitudeControl
from mbs_jitter.config.budget import AocsConfig, BudgetConfig, control_every
from mbs_jitter.config.limits import MULTIRATE_FIDELITY
from mbs_jitter._kernels import sadm as K
from mbs_jitter._kernels.closed_loop import (ControlArrays, OutputArrays, StructureArrays, run_closed_loop,
                                            structure_arrays)
from mbs_jitter.errors import InputError
from mbs_jitter.results import PerAxis
from mbs_jitter.pointing import (CONVENTIONS, DEFAULT_CONVENTION, MetricHistories, MetricStatistics, PointingMetrics,
                                 metric_histories, record_metrics)
from mbs_jitter.sadm.cosim import SadmStepper
from mbs_jitter.sadm.multirate import MEASURED_AGREEMENT
from mbs_jitter.config.sadm import SadmConfig, SadmConfigError
from mbs_jitter.sadm.simulate import raise_divergence
from mbs_jitter.spacecraft import Spacecraft
from structures.hybrid import CantileverHybridModel

__all__ = [
    "BudgetInputError",
    "DiscreteStructure",
    "ByConvention",
    "CaseSummary",
    "CaseResult",
    "with_gear_inertia",
    "discretise_structure",
    "simulate_case",
    "case_steps",
    "case_metrics",
    "settle_time",
    "CHUNK_S",
]

#: length of one compiled call between progress reports, s
CHUNK_S = 10.0


class BudgetInputError(InputError):
    """Invalid input of the jitter budget (names the field and the value)."""


def with_gear_inertia(sc: Spacecraft, j_gear_kg_m2: float) -> Spacecraft:
    """A copy of ``sc`` with the inertia ``j_gear_kg_m2`` [kg m^2] about each revolute joint axis at P.

    The gearbox output turns with the appendage: a rigid rotor of inertia ``J_Gear`` about the
    joint axis, at the interface point, added to the appendage's rigid mass matrix ``D_P``
    (``D_P - L_P L_P^T`` stays positive semi-definite). The SADM drives the arrays only: a
    control moment gyro's gimbal is held at its angle (:meth:`Spacecraft.gimbals_locked`, its
    rotor's momentum kept), so the copy's revolute joints are the drives.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.
    j_gear_kg_m2 : float
        the gearbox output inertia, kg m^2 (>= 0).

    Returns
    -------
    Spacecraft
        The copy (``sc`` itself is unchanged).
    """
    if not (np.isfinite(j_gear_kg_m2) and j_gear_kg_m2 >= 0.0):
        raise BudgetInputError(f"j_gear_kg_m2 = {j_gear_kg_m2!r} must be finite and >= 0")
    sc = sc.gimbals_locked()
    apps = []
    for a in sc.appendages:
        if a.is_revolute and j_gear_kg_m2 > 0.0:
            m = a.modal
            ax = a.connection.axis
            D = np.array(m.D_P, dtype=float)
            D[3:, 3:] += j_gear_kg_m2 * np.outer(ax, ax)
            mod = CantileverHybridModel(m.name, D, m.L_P, m.omega_rad_s, m.zeta, m.source,
                                        m.assumptions + (f"gearbox output inertia {j_gear_kg_m2} kg m^2 on the joint axis",),
                                        m.shapes)
            a = replace(a, modal=mod)
        apps.append(a)
    return replace(sc, appendages=tuple(apps))


@dataclass(frozen=True)
class DiscreteStructure:
    """The structure's exact zero-order-hold discretisation and what the compiled loop needs.

    Attributes
    ----------
    dt_s : float
        structure step, s.
    ad : numpy.ndarray, shape (n, n)
        discrete state matrix (one structure step) in the block-diagonal coordinates ``z``
        (``x = transform z``; ``z`` carries the mixed units of the model's states).
    bd : numpy.ndarray, shape (n, 3 + n_w)
        discrete input matrix in the same coordinates; inputs ``T_x, T_y, T_z, Cm_<joint>...`` [N m].
    block_starts : numpy.ndarray, shape (n_b + 1,)
        first index of each diagonal block (int64; the last entry is ``n``).
    ad_blocks : numpy.ndarray, shape (n_b, b, b)
        the diagonal blocks of ``ad`` (zero-padded to the largest block size ``b``).
    transform : numpy.ndarray, shape (n, n)
        ``T`` with ``x = T z`` (x the inverse model's states).
    c_out : numpy.ndarray, shape (6 + 2 n_w, n)
        outputs ``att_x, att_y, att_z, rate_x, rate_y, rate_z, theta_j1, thetad_j1, ...``
        [rad, rad/s] from ``z``.
    c_dd : numpy.ndarray, shape (n_w, n)
        joint-acceleration rows ``thetadd_<joint>`` of the continuous model from ``z`` [rad/s^2].
    d_dd : numpy.ndarray, shape (n_w, 3 + n_w)
        their feedthrough from the inputs, rad/s^2 per N m.
    jloc_kg_m2 : numpy.ndarray, shape (n_w,)
        local joint inertia ``1 / d_dd[i, 3 + i]``, kg m^2.
    sense : numpy.ndarray, shape (n_w,)
        +1 / -1, the SADM's positive sense about each joint axis.
    axis_b : numpy.ndarray, shape (n_w, 3)
        joint axes in the hub frame (unit vectors).
    joints : tuple of str
        joint (appendage) names.
    continuous : control.StateSpace
        the continuous model (python-control), inputs and outputs named as above.
    """

    dt_s: float
    ad: np.ndarray
    bd: np.ndarray
    block_starts: np.ndarray
    ad_blocks: np.ndarray
    transform: np.ndarray
    c_out: np.ndarray
    c_dd: np.ndarray
    d_dd: np.ndarray
    jloc_kg_m2: np.ndarray
    sense: np.ndarray
    axis_b: np.ndarray
    joints: tuple[str, ...]
    continuous: object = field(repr=False)

    @property
    def c_dd_ad(self) -> np.ndarray:
        """``c_dd @ ad``: joint-acceleration rows at the end of a step (from the start state)."""
        return np.ascontiguousarray(self.c_dd @ self.ad)

    @property
    def c_dd_bd(self) -> np.ndarray:
        """``c_dd @ bd``: the same from the step's held inputs."""
        return np.ascontiguousarray(self.c_dd @ self.bd)

    def kernel_arrays(self) -> StructureArrays:
        """The matrices the compiled loop reads (:class:`mbs_jitter._kernels.closed_loop.StructureArrays`).

        Returns
        -------
        StructureArrays
            the blocks, input, output and joint-acceleration matrices, ``J_loc``, senses and axes.
        """
        return structure_arrays(self.block_starts, self.ad_blocks, self.bd, self.c_out, self.c_dd, self.d_dd,
                                self.c_dd_ad, self.c_dd_bd, self.jloc_kg_m2, self.sense, self.axis_b)

    @property
    def outputs(self) -> tuple[str, ...]:
        """Names of the rows of ``c_out``: attitude, rate, then each joint's angle and rate."""
        out = list(sg.ATTITUDE + sg.RATE)
        for j in self.joints:
            out += [sg.joint_angle(j), sg.joint_rate(j)]
        return tuple(out)


def discretise_structure(sc: Spacecraft, dt_s: float) -> DiscreteStructure:
    """Exact ZOH discretisation of the inverse model of ``sc`` at the step ``dt_s`` [s].

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft (with ``J_Gear`` already on its joints, :func:`with_gear_inertia`).
    dt_s : float
        the structure step, s.

    Returns
    -------
    DiscreteStructure
        the discrete matrices and what the compiled loop needs.

    Raises
    ------
    BudgetInputError
        If ``dt_s`` is not positive, the spacecraft has no revolute joint, or a row of the
        model that must have no feedthrough has one.
    """
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise BudgetInputError(f"structure_dt_s = {dt_s!r} must be > 0")
    joints = tuple(a.name for a in sc.joints)
    if not joints:
        raise BudgetInputError(f"spacecraft {sc.name!r} has no revolute joint: nothing for a SADM to drive")
    G = linear.inverse_model(sc)
    ins = list(sg.WRENCH[3:]) + [sg.joint_torque(j) for j in joints]
    outs = list(sg.ATTITUDE + sg.RATE)
    for j in joints:
        outs += [sg.joint_angle(j), sg.joint_rate(j)]
    iu = [G.input_labels.index(n) for n in ins]
    io = [G.output_labels.index(n) for n in outs]
    idd = [G.output_labels.index(sg.joint_accel(j)) for j in joints]
    A = np.asarray(G.A, float)
    B = np.asarray(G.B, float)[:, iu]
    C = np.asarray(G.C, float)
    D = np.asarray(G.D, float)
    if np.any(D[np.ix_(io, iu)] != 0.0):
        raise BudgetInputError("the attitude, rate and joint rows of the inverse model must have no feedthrough")
    n, m = A.shape[0], B.shape[1]
    # block-diagonal (real, 1x1 / 2x2 ...) coordinates x = T z: the step costs O(n), and the ZOH of
    # each block is exact (the matrix exponential of a block-diagonal matrix is block-diagonal)
    _, T, sizes = ct.bdschur(A)
    Tinv = np.linalg.inv(T)
    Ab = Tinv @ A @ T
    Bb = Tinv @ B
    starts = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    bmax = int(np.max(sizes))
    ad_blocks = np.zeros((len(sizes), bmax, bmax))
    ad = np.zeros((n, n))
    bd = np.zeros((n, m))
    for k, (i0, i1) in enumerate(zip(starts[:-1], starts[1:])):
        sz = i1 - i0
        M = np.zeros((sz + m, sz + m))
        M[:sz, :sz] = Ab[i0:i1, i0:i1] * dt_s
        M[:sz, sz:] = Bb[i0:i1] * dt_s
        E = expm(M)
        ad[i0:i1, i0:i1] = E[:sz, :sz]
        ad_blocks[k, :sz, :sz] = E[:sz, :sz]
        bd[i0:i1] = E[:sz, sz:]
    off = Ab.copy()
    for i0, i1 in zip(starts[:-1], starts[1:]):
        off[i0:i1, i0:i1] = 0.0
    if np.max(np.abs(off)) > 1e-9 * max(1.0, np.max(np.abs(Ab))):
        raise BudgetInputError(f"block diagonalisation of the structure failed (off-block residual "
                               f"{np.max(np.abs(off)):.3g}); the model's modes are too close to be separated")
    C = C @ T
    d_dd = D[np.ix_(idd, iu)]
    jloc = 1.0 / np.diag(d_dd[:, 3:])
    axes_b = np.array([a.frame_rotation() @ a.connection.axis for a in sc.joints])
    sense = np.where(axes_b @ axes_b[0] >= 0.0, 1.0, -1.0)
    return DiscreteStructure(
        dt_s=float(dt_s), ad=ad, bd=bd, block_starts=starts, ad_blocks=ad_blocks, transform=T,
        c_out=np.ascontiguousarray(C[io]), c_dd=np.ascontiguousarray(C[idd]), d_dd=np.ascontiguousarray(d_dd),
        jloc_kg_m2=jloc, sense=sense, axis_b=np.ascontiguousarray(axes_b), joints=joints,
        continuous=G[outs + [sg.joint_accel(j) for j in joints], ins],
    )


@dataclass(frozen=True)
class ByConvention:
    """One :class:`PerAxis` figure per window convention of :mod:`mbs_jitter.pointing` (``all``, ``centred``,
    ``trailing``, ``disjoint``); ``b["trailing"]`` reads one, :meth:`to_dict` gives them all.

    The unit is the figure's (rad for the RPE maxima and RMS of :class:`CaseSummary`).

    Attributes
    ----------
    all : PerAxis
        the figure under the ``all`` convention, per axis x, y, z.
    centred : PerAxis
        the same under ``centred``.
    trailing : PerAxis
        the same under ``trailing``.
    disjoint : PerAxis
        the same under ``disjoint``.
    """

    all: PerAxis
    centred: PerAxis
    trailing: PerAxis
    disjoint: PerAxis

    @classmethod
    def of(cls, values: Mapping[str, PerAxis]) -> "ByConvention":
        """From a mapping with a key per convention of :data:`mbs_jitter.pointing.CONVENTIONS`.

        Parameters
        ----------
        values : Mapping[str, PerAxis]
            convention -> figure; keys beyond the conventions are ignored.

        Returns
        -------
        ByConvention
            the figures.

        Raises
        ------
        BudgetInputError
            If a convention is missing from ``values``.
        """
        missing = [c for c in CONVENTIONS if c not in values]
        if missing:
            raise BudgetInputError(f"a figure per convention {CONVENTIONS} is needed; missing {missing}")
        return cls(**{c: values[c] for c in CONVENTIONS})

    def __getitem__(self, convention: str) -> PerAxis:
        if convention not in CONVENTIONS:
            raise KeyError(convention)
        return getattr(self, convention)

    def decides(self, axes: tuple[str, ...] = ("x", "y")) -> str:
        """The convention with the largest value over ``axes``.

        Parameters
        ----------
        axes : tuple of str, optional
            the axes compared (``x``, ``y``, ``z``).

        Returns
        -------
        str
            the convention's name (the first of :data:`mbs_jitter.pointing.CONVENTIONS` on a tie).
        """
        return max(CONVENTIONS, key=lambda c: self[c].max(axes))

    def to_dict(self) -> dict[str, dict[str, float]]:
        """The figures as JSON data.

        Returns
        -------
        dict[str, dict[str, float]]
            ``{convention: {"x": .., "y": .., "z": ..}}``.
        """
        return {c: self[c].to_dict() for c in CONVENTIONS}


@dataclass(frozen=True)
class CaseSummary:
    """One case's row of the budget (SI units).

    Attributes
    ----------
    mu : int
        micro-step ratio (micro-steps per full step, dimensionless).
    n_red : float
        gearbox reduction (dimensionless).
    ape_max_rad : PerAxis
        APE maximum per axis, rad.
    rpe_max_rad : PerAxis
        RPE maximum per axis, rad, under the budget's window convention ``convention`` (the one that
        decides ``rpe_ok``).
    ape_ok : bool
        the APE maximum meets its requirement on the line-of-sight axes.
    rpe_ok : bool
        the RPE maximum meets its requirement on the line-of-sight axes.
    rpe_rms_rad : PerAxis
        the RPE's RMS per axis, rad, under ``convention``.
    complete : bool
        the whole duration was simulated.
    simulated_s : float
        the simulated time, s.
    wall_s : float
        wall-clock time of the run, s.
    file : str or None, optional
        the case's results file, once written (None before, or without a report folder).
    convention : str, optional
        the window convention of ``rpe_max_rad`` and ``rpe_ok``.
    rpe_max_rad_by_convention : ByConvention or None, optional
        RPE maximum per axis [rad] under each of :data:`mbs_jitter.pointing.CONVENTIONS` (None when
        not computed).
    rpe_rms_rad_by_convention : ByConvention or None, optional
        RPE RMS per axis [rad] under each convention (None when not computed).
    """

    mu: int
    n_red: float
    ape_max_rad: PerAxis
    rpe_max_rad: PerAxis
    ape_ok: bool
    rpe_ok: bool
    rpe_rms_rad: PerAxis
    complete: bool
    simulated_s: float
    wall_s: float
    file: str | None = None
    convention: str = DEFAULT_CONVENTION
    rpe_max_rad_by_convention: "ByConvention | None" = None
    rpe_rms_rad_by_convention: "ByConvention | None" = None

    @property
    def label(self) -> str:
        """``"mu=<mu>, N_red=<n_red>"``."""
        return f"mu={self.mu}, N_red={self.n_red:g}"

    def to_dict(self) -> dict:
        """The row as JSON data (keys of ``mbs-jitter budget --json``'s ``cases``; ``file`` once written).

        Returns
        -------
        dict
            the fields by name, the per-axis figures as ``{"x": .., "y": .., "z": ..}``.
        """
        out = {"mu": self.mu, "n_red": self.n_red, "ape_max_rad": self.ape_max_rad.to_dict(),
               "rpe_max_rad": self.rpe_max_rad.to_dict(), "ape_ok": self.ape_ok, "rpe_ok": self.rpe_ok,
               "rpe_rms_rad": self.rpe_rms_rad.to_dict(), "convention": self.convention,
               "rpe_max_rad_by_convention": None if self.rpe_max_rad_by_convention is None
               else self.rpe_max_rad_by_convention.to_dict(),
               "rpe_rms_rad_by_convention": None if self.rpe_rms_rad_by_convention is None
               else self.rpe_rms_rad_by_convention.to_dict(),
               "complete": self.complete, "simulated_s": self.simulated_s, "wall_s": self.wall_s}
        if self.file is not None:
            out["file"] = self.file
        return out


@dataclass(frozen=True)
class CaseResult:
    """One closed-loop case: histories, metrics and the assumptions (SI units).

    Attributes
    ----------
    mu : int
        micro-step ratio (dimensionless).
    n_red : float
        gearbox reduction (dimensionless).
    t_s : numpy.ndarray, shape (n + 1,)
        structure-step instants, s.
    att_rad : numpy.ndarray, shape (n + 1, 3)
        hub attitude (small angles about x_b, y_b, z_b), rad.
    t_store_s : numpy.ndarray, shape (n_s + 1,)
        storage instants, s.
    outputs : numpy.ndarray, shape (n_s + 1, 6 + 2 n_w)
        stored outputs (names ``output_names``): attitude [rad], rate [rad/s], each joint's angle
        [rad] and rate [rad/s].
    input_means : numpy.ndarray, shape (n_s, 6 + n_w)
        means over each storage interval (names ``input_names``), N m.
    output_names : tuple of str
        column names of ``outputs``; units in ``units``.
    input_names : tuple of str
        column names of ``input_means``; units in ``units``.
    joints : tuple of str
        joint names.
    metrics : PointingMetrics
        APE/MPE/RPE statistics [rad] of the line of sight under the budget's convention, from the
        attitude at every structure step (not the stored record).
    requirements : Mapping[str, float]
        ``ape_rad`` and ``rpe_rad``, rad.
    wall_s : float
        wall-clock time of the run, s.
    complete : bool
        False when the run was interrupted (then the histories end at ``t_s[-1]``).
    assumptions : Mapping[str, str | float | list | dict]
        what the result rests on (read-only mapping).
    rpe_by_convention : Mapping[str, MetricStatistics], optional
        convention -> RPE statistics [rad] (max, RMS; no percentiles) under each of
        :data:`mbs_jitter.pointing.CONVENTIONS`, same record (read-only mapping).
    ape_max_rad : PerAxis
        largest APE per axis x, y, z after settling, rad (a property, from ``metrics``).
    rpe_max_rad : PerAxis
        largest RPE per axis x, y, z after settling, rad (a property, from ``metrics``).
    """

    mu: int
    n_red: float
    t_s: np.ndarray
    att_rad: np.ndarray
    t_store_s: np.ndarray
    outputs: np.ndarray
    input_means: np.ndarray
    output_names: tuple[str, ...]
    input_names: tuple[str, ...]
    joints: tuple[str, ...]
    metrics: PointingMetrics
    requirements: Mapping[str, float]
    wall_s: float
    complete: bool
    assumptions: Mapping[str, object]
    rpe_by_convention: Mapping[str, MetricStatistics] = field(default_factory=dict)

    def __post_init__(self) -> None:
        freeze_fields(self, ("t_s", "att_rad", "t_store_s", "outputs", "input_means"), copy=False,
                      mappings=("rpe_by_convention", "requirements", "assumptions"))

    @property
    def ape_max_rad(self) -> PerAxis[float]:
        """Largest APE per axis after settling, rad."""
        return PerAxis.of(self.metrics.ape.max_rad())

    @property
    def rpe_max_rad(self) -> PerAxis[float]:
        """Largest RPE per axis after settling, rad."""
        return PerAxis.of(self.metrics.rpe.max_rad())

    def ok(self, metric: str, los_axes: tuple[str, ...] = ("x", "y")) -> bool:
        """Whether the maximum of ``metric`` ("ape" or "rpe") meets its requirement on the line-of-sight axes.

        Parameters
        ----------
        metric : str
            ``"ape"`` or ``"rpe"``.
        los_axes : tuple of str, optional
            the line-of-sight axes (``x``, ``y``, ``z``).

        Returns
        -------
        bool
            the maximum [rad] is at most the requirement [rad] on every axis of ``los_axes``.
        """
        req = self.requirements[f"{metric}_rad"]
        mx = self.ape_max_rad if metric == "ape" else self.rpe_max_rad
        return all(mx[a] <= req for a in los_axes)

    def summary(self, los_axes: tuple[str, ...] = ("x", "y")) -> CaseSummary:
        """The case's row of the budget.

        Parameters
        ----------
        los_axes : tuple of str, optional
            the line-of-sight axes that decide ``ape_ok`` and ``rpe_ok``.

        Returns
        -------
        CaseSummary
            the row.
        """
        return CaseSummary(
            mu=self.mu, n_red=self.n_red, ape_max_rad=self.ape_max_rad,
            rpe_max_rad=self.rpe_max_rad, ape_ok=self.ok("ape", los_axes),
            rpe_ok=self.ok("rpe", los_axes), rpe_rms_rad=PerAxis.of(self.metrics.rpe.rms_rad()),
            complete=self.complete, simulated_s=float(self.t_s[-1]), wall_s=self.wall_s,
            convention=self.metrics.assumptions.convention,
            rpe_max_rad_by_convention=ByConvention.of({c: PerAxis.of(r.max_rad()) for c, r in self.rpe_by_convention.items()})
            if self.rpe_by_convention else None,
            rpe_rms_rad_by_convention=ByConvention.of({c: PerAxis.of(r.rms_rad()) for c, r in self.rpe_by_convention.items()})
            if self.rpe_by_convention else None)

    def convention_histories(self, axes: tuple[str, ...] = ("x", "y", "z")) -> dict[str, MetricHistories]:
        """APE/MPE/RPE histories of the attitude (every structure step) under each window convention.

        Parameters
        ----------
        axes : tuple of str, optional
            the hub axes (columns of ``att_rad``: ``x``, ``y``, ``z``).

        Returns
        -------
        dict[str, MetricHistories]
            convention -> :class:`~mbs_jitter.pointing.MetricHistories`, with the window and settling time
            of the case's metrics (for :func:`mbs_jitter.budget.plots.conventions_histories_figure`).
        """
        bad = [a for a in axes if a not in ("x", "y", "z")]
        if bad or not axes:
            raise BudgetInputError(f"axes must be hub axes among 'x', 'y', 'z', got {list(axes)}")
        cols = [("x", "y", "z").index(a) for a in axes]
        a = self.metrics.assumptions
        return {c: metric_histories(self.t_s, self.att_rad[:, cols], window_s=a.window_s, settle_s=a.settle_s,
                                    convention=c, axes=axes) for c in CONVENTIONS}

    @staticmethod
    def units() -> dict[str, str]:
        """Unit of each kind of stored signal, by the prefix of its name (``att``, ``rate``, ``theta``, ...).

        Returns
        -------
        dict[str, str]
            prefix -> unit.
        """
        return {"att": "rad", "rate": "rad/s", "theta": "rad", "thetad": "rad/s", "T": "N m", "Cm": "N m"}

    def to_dataset(self):
        """The case as an ``xarray.Dataset``: stored histories with units, metrics and assumptions as attributes.

        Variables on ``time`` (storage instants): ``att_*`` [rad], ``rate_*`` [rad/s], ``theta_<joint>``
        [rad], ``thetad_<joint>`` [rad/s] (point values); on ``interval`` (storage intervals, time at
        their end): the means of ``T_wheel_*``, ``T_rotor_*`` (hub axes) and ``Cm_<joint>`` [N m].

        Returns
        -------
        xarray.Dataset
            Every variable with its ``units``; ``assumptions_json`` among the attributes.
        """
        import xarray as xr

        units = self.units()
        data = {}
        for j, name in enumerate(self.output_names):
            data[name] = (("time",), np.array(self.outputs[:, j]), {"units": units[name.split("_")[0]],
                                                                     "long_name": f"{name} (value at the instant)"})
        for j, name in enumerate(self.input_names):
            data[name] = (("interval",), np.array(self.input_means[:, j]), {"units": "N m",
                                                                          "long_name": f"{name} (mean over the interval)"})
        coords = {
            "time": ("time", np.array(self.t_store_s), {"units": "s"}),
            "interval": ("interval", np.array(self.t_store_s[1:]), {"units": "s", "long_name": "end of the interval"}),
        }
        attrs = {
            "title": f"jitter budget case: mu = {self.mu}, N_red = {self.n_red:g}",
            "source": "mbs_jitter.budget (Sanfedino et al. 2017, sections 3-4.2)",
            "mu": self.mu,
            "n_red": self.n_red,
            "complete": int(self.complete),
            "wall_s": self.wall_s,
            "metrics_json": json.dumps(self.metrics.to_dict(), default=float),
            "summary_json": json.dumps(self.summary().to_dict(), default=float),
            "requirements_json": json.dumps(dict(self.requirements)),
            "assumptions_json": json.dumps(dict(self.assumptions), default=str),
        }
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def plot(self):
        """Histories of the case: attitude, joint angles, SADM and wheel torques (a matplotlib Figure).

        Delegates to :func:`mbs_jitter.budget.plots.case_histories_figure` on :meth:`to_dataset`;
        nothing is shown or saved, no backend is chosen.

        Returns
        -------
        matplotlib.figure.Figure
            the figure.
        """
        from mbs_jitter.budget.plots import case_histories_figure

        return case_histories_figure(self.to_dataset(), self.joints)


def case_steps(sadm: SadmConfig, aocs: AocsConfig, budget: BudgetConfig, step_s: float) -> tuple[int, int]:
    """Structure steps per control update and per stored sample; checks the tables' steps agree.

    Cheap: called before a sweep starts, so that inconsistent tables fail before any case runs.

    Parameters
    ----------
    sadm : SadmConfig
        the scenario's ``[sadm]`` table.
    aocs : AocsConfig
        the scenario's ``[aocs]`` table.
    budget : BudgetConfig
        the scenario's ``[budget]`` table.
    step_s : float
        the structure step, s.

    Returns
    -------
    n_ctrl : int
        structure steps per control update.
    n_store : int
        structure steps per stored sample.

    Raises
    ------
    BudgetInputError
        The control period or the storage step not a multiple of the structure step ``step_s``
        [s], or the structure step not a multiple of the SADM's fine step.
    """
    if not (np.isfinite(step_s) and step_s > 0):
        raise BudgetInputError(f"structure_dt_s = {step_s!r} must be > 0")
    try:
        n_ctrl = control_every(aocs, step_s)
    except ValueError as exc:
        raise BudgetInputError(str(exc)) from None
    n_store = int(round(budget.store_dt_s / step_s))
    if abs(n_store * step_s - budget.store_dt_s) > 1e-9 * budget.store_dt_s or n_store < 1:
        raise BudgetInputError(f"store_dt_s = {budget.store_dt_s} s must be a multiple of the structure step "
                               f"{step_s} s")
    n_sub = step_s / sadm.dt_s
    if n_sub < 1.0 - 1e-9 or abs(n_sub - round(n_sub)) > 1e-6:
        raise BudgetInputError(f"the structure step {step_s} s must be a whole multiple of the SADM step "
                               f"[sadm] dt_s = {sadm.dt_s} s")
    return n_ctrl, n_store


def simulate_case(
    sc: Spacecraft,
    sadm: SadmConfig,
    aocs: AocsConfig,
    budget: BudgetConfig,
    *,
    mu: int,
    n_red: float,
    duration_s: float | None = None,
    structure_dt_s: float | None = None,
    structure: DiscreteStructure | None = None,
    progress: Callable[[float], None] | None = None,
    stop: Callable[[], bool] | None = None,
) -> CaseResult:
    """Simulate one case of the budget and compute its pointing metrics.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft as built from the scenario (without ``J_Gear``: it is added here).
    sadm : SadmConfig
        the scenario's ``[sadm]`` table.
    aocs : AocsConfig
        the scenario's ``[aocs]`` table.
    budget : BudgetConfig
        the scenario's ``[budget]`` table.
    mu : int
        micro-step ratio of the case.
    n_red : float
        gearbox reduction of the case.
    duration_s : float, optional
        overrides the budget table's duration, s.
    structure_dt_s : float, optional
        overrides the budget table's structure step, s.
    structure : DiscreteStructure, optional
        a discretisation made before for the same spacecraft, ``J_Gear`` and step (reuse).
    progress : Callable[[float], None], optional
        called with the simulated time [s] after every chunk of ``CHUNK_S``.
    stop : Callable[[], bool], optional
        polled after every chunk; when it returns True the run ends early (``complete`` False).

    Returns
    -------
    CaseResult
        the histories, metrics and assumptions of the case.

    Raises
    ------
    BudgetInputError
        Inconsistent steps (e.g. the structure step not a multiple of the SADM fine step).
    mbs_jitter.sadm.simulate.SadmDivergenceError
        If the SADM kernel diverges.
    """
    duration_s = float(budget.duration_s if duration_s is None else duration_s)
    step_s = float(budget.structure_dt_s if structure_dt_s is None else structure_dt_s)
    if not (np.isfinite(duration_s) and duration_s > budget.settle_s + budget.window_s):
        raise BudgetInputError(f"duration_s = {duration_s!r} s must exceed settle_s + window_s = "
                               f"{budget.settle_s + budget.window_s} s")
    try:
        cfg = sadm.with_updates(mu=int(mu), n_red=float(n_red), duration_s=duration_s)
    except SadmConfigError as exc:   # the table's bounds, in its one-line words (SadmConfig.with_updates)
        raise BudgetInputError(f"case mu = {mu!r}, n_red = {n_red!r}: {exc}") from None
    n_ctrl, n_store = case_steps(cfg, aocs, budget, step_s)
    if structure is None:
        structure = discretise_structure(with_gear_inertia(sc, cfg.j_gear_kg_m2), step_s)
    elif abs(structure.dt_s - step_s) > 1e-12:
        raise BudgetInputError(f"structure discretised at {structure.dt_s} s, the case asks for {step_s} s")
    nw = len(structure.joints)
    if cfg.n_wings != nw:
        cfg = cfg.with_updates(n_wings=nw)
    try:
        stepper = SadmStepper(cfg, step_s, "local", structure.jloc_kg_m2)
    except ValueError as exc:
        raise BudgetInputError(f"SADM co-simulation at the structure step {step_s} s: {exc}") from None
    a = stepper.kernel_args()
    pd = PDAttitudeControl.from_config(aocs)
    kp, kv = pd.gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
    control = ControlArrays(np.asarray(kp, float), np.asarray(kv, float), float(aocs.torque_limit_N_m),
                            np.asarray(aocs.attitude_reference_rad, float), int(n_ctrl))
    structure_arrays = structure.kernel_arrays()
    n_total = int(math.floor(duration_s / step_s + 1e-9))
    lcm = n_ctrl * n_store // math.gcd(n_ctrl, n_store)
    chunk = max(lcm, int(round(CHUNK_S / step_s)) // lcm * lcm)
    att = np.zeros((n_total + 1, 3))
    n_s = n_total // n_store
    ny = structure.c_out.shape[0]
    store_y = np.zeros((n_s + 1, ny))
    store_u = np.zeros((n_s, 6 + nw))
    x = np.zeros(structure.ad.shape[0])
    carry = np.zeros(6 + nw)
    prog = np.zeros(1, dtype=np.int64)
    t0 = time.perf_counter()
    done = 0
    step0 = a.step0
    complete = True
    while done < n_total:
        n = min(chunk, n_total - done)
        if n % n_store:
            n -= n % n_store  # a trailing fraction of a storage interval is not simulated
            if n == 0:
                break
        r0 = done // n_store
        out = OutputArrays(att[done:done + n + 1], store_y[r0:r0 + n // n_store + 1], store_u[r0:r0 + n // n_store],
                           prog)
        status = run_closed_loop(structure_arrays, control, a, x, carry, step0, n, n_store, out)
        if status != K.ST_OK:
            raise_divergence(status, a.fail, cfg, a.state)
        done += n
        step0 += n * a.nsub
        if progress is not None:
            progress(done * step_s)
        if stop is not None and stop() and done < n_total:
            complete = False
            break
    wall = time.perf_counter() - t0
    att = att[: done + 1]
    t = np.arange(done + 1, dtype=float)  # the instants k step_s (k exact in a double: the same values as
    t *= step_s                           # step_s * arange, one array of the record's length)
    ns = done // n_store
    metrics, rpe_by_convention = case_metrics(t, att, budget)
    assumptions = {
        "structure": "linear inverse model (mbs_jitter.linear.inverse_model) at the scenario's tilts, "
                     "J_Gear added on each joint axis; joint angles small about the tilt",
        "structure_dt_s": step_s,
        "structure_discretisation": "exact zero-order hold (matrix exponential)",
        "sadm_dt_s": cfg.dt_s,
        "sadm_coupling": "SadmStepper 'local' scheme: joint integrated at the fine step with J_loc = 1/D_ii, "
                         "rest torque held over the structure step at the mean of its start value and "
                         "its predicted end value",
        "sadm_fidelity": cfg.fidelity,
        **({"sadm_fidelity_agreement": MEASURED_AGREEMENT} if cfg.fidelity == MULTIRATE_FIDELITY else {}),
        "drive_sense": "one driver; all wings turn the same way about the hub axis of the first wing",
        "control": f"PD of Eq. (14) on the total static inertia, w_des = {aocs.w_des_rad_s} rad/s, "
                   f"zeta = {aocs.zeta}, saturation {aocs.torque_limit_N_m} N m, sampled at "
                   f"{aocs.control_rate_hz} Hz (zero-order hold), perfect sensors",
        "kp_per_s": kp.tolist(),
        "kv_N_m_s": kv.tolist(),
        "disturbances": "SADM torques (joint torque and rotor reaction on the hub) only",
        "line_of_sight": "hub attitude about x_b and y_b (payload rigid on the hub); z_b reported",
        "metrics": metrics.assumptions.to_dict(),
        "metrics_record": f"attitude at every structure step ({step_s:g} s), before any decimation to store_dt_s",
        "sadm_assumptions": cfg.assumptions(),
        "spacecraft_assumptions": list(sc.all_assumptions()),
    }
    return CaseResult(
        mu=int(mu), n_red=float(n_red), t_s=t, att_rad=att, t_store_s=budget.store_dt_s * np.arange(ns + 1),
        outputs=store_y[: ns + 1], input_means=store_u[:ns], output_names=structure.outputs,
        input_names=sg.cosim_inputs(structure.joints), joints=structure.joints, metrics=metrics,
        requirements={"ape_rad": budget.ape_requirement_rad, "rpe_rad": budget.rpe_requirement_rad},
        wall_s=wall, complete=complete and done == n_total, assumptions=assumptions,
        rpe_by_convention=rpe_by_convention,
    )


def settle_time(budget: BudgetConfig, t_end_s: float) -> float:
    """The settling time the metrics of a record ending at ``t_end_s`` skip [s].

    The table's ``settle_s``, shortened so that one window ``window_s`` is left after it (a record
    stopped early, ``stop``), and never negative.

    Parameters
    ----------
    budget : BudgetConfig
        the ``[budget]`` table (``settle_s``, ``window_s``).
    t_end_s : float
        the record's last instant, s (the record starts at 0).

    Returns
    -------
    float
        the settling time, s.
    """
    return min(budget.settle_s, max(0.0, t_end_s - budget.window_s))


def case_metrics(t_s: np.ndarray, att_rad: np.ndarray, budget: BudgetConfig
                 ) -> tuple[PointingMetrics, dict[str, MetricStatistics]]:
    """The metrics of a case: all of them under the budget's convention, the RPE under each convention.

    Parameters
    ----------
    t_s : numpy.ndarray, shape (n,)
        the structure-step instants, s.
    att_rad : numpy.ndarray, shape (n, 3)
        the hub attitude at those instants, rad (the full-rate record: a 100 ms window
        holds 500 samples at 0.2 ms, 10 at the 10 ms storage step).
    budget : BudgetConfig
        the ``[budget]`` table (window, settling time, convention).

    Returns
    -------
    metrics : PointingMetrics
        the budget convention's :class:`~mbs_jitter.pointing.PointingMetrics` [rad].
    rpe_by_convention : dict[str, MetricStatistics]
        convention -> RPE statistics (max and RMS) [rad] for each of :data:`~mbs_jitter.pointing.CONVENTIONS`.
    """
    return record_metrics(t_s, att_rad, window_s=budget.window_s, settle_s=settle_time(budget, float(t_s[-1])),
                          convention=budget.convention, conventions=CONVENTIONS)
