"""Robustness analysis of uncertain systems: structured singular value bounds, robust
stability margin, worst-case gain.

- **Upper bound** of mu at each frequency with SLICOT AB13MD (through slycot, the optional
  ``mu`` extra). AB13MD takes real uncertainties as 1x1 blocks only, so each repetition of
  a real parameter is treated as an independent real scalar: the bound stays an upper bound
  of the repeated-scalar mu (the independent set contains the repeated one), possibly
  conservative; reducing the LFT first (fewer repetitions) tightens it.
- **Lower bound**: mu >= the largest real eigenvalue of M Delta over Delta in the unit box
  (real mu's definition), searched on the box vertices, random points and a local
  refinement; and, for the peak over frequency, the smallest destabilising perturbation
  found by a search on the system itself (a pole on the imaginary axis at ||delta||_inf = k
  gives mu >= 1/k at that pole's frequency).
- **Robust stability margin**: 1 / sup_w mu (the largest scaling of the parameter box about
  its centre for which stability is guaranteed), bracketed by the two bounds.

The D-G descent here is the fast first guess; the D-G bound solved as the LMI it is lives in
:mod:`mbs_jitter.lft.mu_lmi`, and the verdict (sweep refined at the peaks, destabilising
perturbation checked on the axis, worst tilts) in :mod:`mbs_jitter.lft.analysis`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
import scipy.linalg
import scipy.linalg.lapack as _lapack
from scipy.optimize import minimize

from mbs_jitter.lft import mu_lmi
from mbs_jitter.lft.lfr import LFRError
from mbs_jitter.lft.uss import UncertainSystem

_zheevr = _lapack.zheevr

__all__ = [
    "MuResult",
    "mu_upper",
    "mu_upper_ab13md",
    "mu_upper_dscaling",
    "mu_upper_dg",
    "dg_bound_with",
    "mu_lower",
    "mu_analysis",
    "StabilityMargin",
    "robust_stability_margin",
    "WorstCaseGain",
    "worst_case_gain",
]


def mu_upper_ab13md(M: np.ndarray) -> float:
    """Upper bound of mu for independent real scalar (1x1) uncertainties on every channel (AB13MD).

    AB13MD's cost grows fast with the size (tens of seconds at 60 channels on the reference
    machine): :func:`mu_upper` uses it only for small problems.

    Parameters
    ----------
    M : ndarray, shape (n, n)
        complex matrix seen by Delta.

    Returns
    -------
    float
        the upper bound.
    """
    try:
        from slycot import ab13md
    except ImportError as exc:  # pragma: no cover - the mu extra is installed by make test
        raise LFRError("the structured singular value needs slycot: pip install 'mbs-jitter[mu]'") from exc
    M = np.asarray(M, dtype=complex)
    n = M.shape[0]
    if n == 0:
        return 0.0
    if n == 1:  # AB13MD returns 0 for a scalar real block; real mu of a scalar is |m| if m is real
        return float(abs(M[0, 0])) if abs(M[0, 0].imag) <= 1e-12 * max(abs(M[0, 0]), 1e-300) else 0.0
    bound, _, _, _ = ab13md(np.asfortranarray(M), np.ones(n, dtype=int), np.ones(n, dtype=int))
    return float(bound)


def _herm_exp(G: np.ndarray, t: float, eig: tuple | None = None) -> np.ndarray:
    """``exp(t G)`` of Hermitian ``G`` by its eigendecomposition (``eig``: ``np.linalg.eigh(G)`` if known)."""
    w, V = np.linalg.eigh(G) if eig is None else eig
    return (V * np.exp(t * w)[None, :]) @ V.conj().T


def mu_upper_dscaling(M: np.ndarray, labels: Sequence[str], *, D0: dict | None = None, iters: int = 40,
                      ) -> tuple[float, dict]:
    """Upper bound ``min_D sigma_max(D M D^-1)`` with a full Hermitian positive D_k per repeated
    scalar block (D commutes with delta_k I). Valid for real and complex repeated scalars
    (it ignores that the scalars are real, so it may be conservative). Any D gives a valid bound:
    the descent only tightens it. Returns the bound and the scalings (for a warm start).

    Parameters
    ----------
    M : ndarray, shape (n, n)
        complex matrix seen by Delta.
    labels : sequence[str]
        one label per channel; channels with the same label share one scalar.
    D0 : dict or None, optional
        D scalings to start from (a warm start).
    iters : int, optional
        iterations of the descent.

    Returns
    -------
    bound : float
        the upper bound.
    scalings : dict
        the D scalings.
    """
    M = np.asarray(M, dtype=complex)
    n = M.shape[0]
    if n == 0:
        return 0.0, {}
    labels = np.asarray(list(labels))
    names = list(dict.fromkeys(labels.tolist()))
    idx = {nm: np.flatnonzero(labels == nm) for nm in names}
    ix = {nm: np.ix_(idx[nm], idx[nm]) for nm in names}
    D = np.eye(n, dtype=complex)
    if D0:
        for nm in names:
            if nm in D0 and D0[nm].shape == (idx[nm].size, idx[nm].size):
                D[ix[nm]] = D0[nm]
    Dinv = np.linalg.inv(D)
    Mc = D @ M @ Dinv
    sig = np.linalg.norm(Mc, 2)
    step = 0.5
    for _ in range(iters):
        U, S, Vh = np.linalg.svd(Mc)
        u, v = U[:, 0], Vh[0].conj()
        W = np.outer(u, u.conj()) - np.outer(v, v.conj())
        G = np.zeros((n, n), dtype=complex)
        for nm in names:
            G[ix[nm]] = 0.5 * (W[ix[nm]] + W[ix[nm]].conj().T)
        gn = np.linalg.norm(G)
        if gn < 1e-12:
            break
        improved = False
        eig_m, eig_p = np.linalg.eigh(-G / gn), np.linalg.eigh(G / gn)  # the same at every step tried
        while step > 1e-6:
            E = _herm_exp(-G / gn, step, eig_m)
            Ei = _herm_exp(G / gn, step, eig_p)
            Mt = E @ Mc @ Ei
            st = np.linalg.norm(Mt, 2)
            if st < sig * (1 - 1e-9):
                Mc, sig, D = Mt, st, E @ D
                step *= 1.5
                improved = True
                break
            step *= 0.5
        if not improved:
            break
    return float(sig), {nm: D[ix[nm]] for nm in names}


def _block_project(W: np.ndarray, ix) -> np.ndarray:
    """The Hermitian part of ``W``'s diagonal blocks (``ix``: their ``np.ix_`` index pairs)."""
    G = np.zeros_like(W)
    for ij in ix:
        blk = W[ij]
        G[ij] = 0.5 * (blk + blk.conj().T)
    return G


def _top_eig(H: np.ndarray, lw: tuple) -> tuple[float, np.ndarray]:
    """The largest eigenvalue of Hermitian ``H`` (lower triangle read, ``H`` overwritten) and its
    eigenvector: LAPACK's ``zheevr`` called as ``scipy.linalg.eigh(H, subset_by_index=[n - 1, n - 1],
    driver="evr")`` calls it (same arguments and workspace sizes ``lw``, so the same result), without
    its checks."""
    n = H.shape[0]
    w, z, m, _, info = _zheevr(H, compute_v=1, range="I", lower=1, il=n, iu=n, lwork=lw[0], lrwork=lw[1],
                               liwork=lw[2], overwrite_a=1)
    if info != 0 or m != 1:
        raise np.linalg.LinAlgError(f"zheevr failed (info {info})")
    return float(w[0]), z[:, 0]


def _zheevr_lwork(n: int) -> tuple:
    lw = _lapack.zheevr_lwork(n, lower=1)
    if int(lw[-1]) != 0:
        raise np.linalg.LinAlgError(f"zheevr_lwork failed (info {lw[-1]})")
    return int(lw[0].real), int(lw[1]), int(lw[2])


def mu_upper_dg(M: np.ndarray, labels: Sequence[str], *, D0: dict | None = None, iters: int = 25,
                d_iters: int = 20, G0: np.ndarray | None = None, return_g: bool = False,
                stop_below: float = 0.0):
    """Mixed (D, G) upper bound of mu for repeated REAL scalars (Fan, Tits and Doyle, IEEE TAC 36, 1991).

    With ``Mt = D M D^-1`` (D from :func:`mu_upper_dscaling`) and any Hermitian G commuting with
    Delta (a full block per repeated scalar), ``mu <= sqrt(max(0, lambda_max(Mt^H Mt + j (G Mt - Mt^H G))))``.
    The G that minimises this convex function is sought by a descent on its top eigenvector;
    every iterate gives a valid bound, the smallest is returned (with the D-scaling bound, the
    smaller of the two). Returns the bound and the D scalings (for a warm start); with
    ``return_g`` also the G found (of ``Mt``'s coordinates; :func:`dg_bound_with` recomputes the
    bound these scalings give for another matrix). ``G0`` starts the G descent (e.g. a parent
    box's G in :mod:`mbs_jitter.lft.mu_bnb`).

    Parameters
    ----------
    M : ndarray, shape (n, n)
        complex matrix seen by Delta.
    labels : sequence[str]
        one label per channel; channels with the same label share one real scalar.
    D0 : dict or None, optional
        D scalings to start from (a warm start).
    iters : int, optional
        iterations of the G descent.
    d_iters : int, optional
        iterations of the D-scaling descent.
    G0 : ndarray or None, optional
        G to start the descent from.
    return_g : bool, optional
        return the G found too.
    stop_below : float, optional
        stop the G descent as soon as the bound is below this (0: never; a caller that only needs
        the bound below a threshold saves the remaining iterations).

    Returns
    -------
    tuple
        ``(bound, D scalings)``, with ``return_g`` ``(bound, D scalings, G)``.
    """
    M = np.asarray(M, dtype=complex)
    n = M.shape[0]
    if n == 0:
        return (0.0, {}, np.zeros((0, 0), complex)) if return_g else (0.0, {})
    lab = np.asarray(list(labels))
    names = list(dict.fromkeys(lab.tolist()))
    idx = {nm: np.flatnonzero(lab == nm) for nm in names}
    ix = [np.ix_(idx[nm], idx[nm]) for nm in names]
    if d_iters > 0:
        ub_d, Ds = mu_upper_dscaling(M, labels, D0=D0, iters=d_iters)
    else:  # D0 kept (as mu_upper_dscaling with no iteration gives it, without its matrices formed twice)
        Ds = {nm: D0[nm] if D0 and nm in D0 and D0[nm].shape == (idx[nm].size, idx[nm].size)
              else np.eye(idx[nm].size, dtype=complex) for nm in names}
        Ds = {nm: np.asarray(Dk, dtype=complex) for nm, Dk in Ds.items()}
    D = np.zeros((n, n), dtype=complex) if d_iters > 0 else np.eye(n, dtype=complex)
    for nm, ij in zip(names, ix):
        D[ij] = Ds[nm]
    Mt = D @ M @ np.linalg.inv(D)
    if d_iters <= 0:
        ub_d = float(np.linalg.norm(Mt, 2))
        Ds = {nm: D[ij] for nm, ij in zip(names, ix)}
    MtH = Mt.conj().T
    H0 = MtH @ Mt
    lw = _zheevr_lwork(n)

    def top(G):
        H = H0 + 1j * (G @ Mt - MtH @ G)
        if not np.all(np.isfinite(H)):
            raise ValueError("array must not contain infs or NaNs")  # as scipy.linalg.eigh's check
        return _top_eig(H, lw)

    G = np.zeros((n, n), dtype=complex)
    lam, x = top(G)
    if G0 is not None and G0.shape == (n, n):
        l0, x0 = top(G0)
        if l0 < lam:
            G, lam, x = G0, l0, x0
    best = lam
    stop2 = stop_below * stop_below
    if stop_below > 0 and best < stop2:
        iters = 0
    step = 1.0 / max(ub_d if d_iters <= 0 else np.linalg.norm(Mt, 2), 1e-300) if iters > 0 else 0.0
    for _ in range(iters):
        W = 1j * (np.outer(Mt @ x, x.conj()) - np.outer(x, x.conj() @ MtH))
        grad = _block_project(W, ix)
        gn = np.linalg.norm(grad)
        if gn < 1e-14 * max(abs(lam), 1e-300):
            break
        improved = False
        while step > 1e-12:
            Gt = G - step * grad / gn
            lt, xt = top(Gt)
            if lt < lam - 1e-12 * abs(lam):
                G, lam, x = Gt, lt, xt
                step *= 1.5
                improved = True
                break
            step *= 0.5
        best = min(best, lam)
        if not improved or best <= 0 or best < stop2:
            break
    ub = float(min(ub_d, np.sqrt(max(best, 0.0))))
    return (ub, Ds, G) if return_g else (ub, Ds)


def dg_bound_with(M: np.ndarray, blocks: Sequence[np.ndarray], Ds: Sequence[np.ndarray], G: np.ndarray) -> float:
    """The bound that the scalings of :func:`mu_upper_dg` (``D`` blocks and ``G`` of ``Mt = D M D^-1``)
    give for a matrix ``M``: the certificate :func:`mbs_jitter.lft.mu_lmi.dg_certificate` of the LMI
    scalings ``(D^H D, D^H G D)``, which equals ``sqrt(max(0, lambda_max(Mt^H Mt + j (G Mt - Mt^H G))))``.
    Any scalings give a valid bound (one eigenvalue problem).

    Parameters
    ----------
    M : ndarray, shape (n, n)
        complex matrix seen by Delta.
    blocks : sequence[ndarray]
        channel indices of each repeated scalar.
    Ds : sequence[ndarray]
        the ``D`` block of each.
    G : ndarray
        the ``G`` scaling (of ``Mt``'s coordinates).

    Returns
    -------
    float
        the bound.
    """
    n = np.asarray(M).shape[0]
    if n == 0:
        return 0.0
    D = np.zeros((n, n), dtype=complex)
    for ii, Dk in zip(blocks, Ds):
        D[np.ix_(ii, ii)] = Dk
    Dh = D.conj().T
    return mu_lmi.dg_certificate(M, mu_lmi.DGScalings(Dh @ D, Dh @ G @ D))


def mu_upper(M: np.ndarray, labels: Sequence[str] | None = None, *, ab13md_max: int = 12) -> float:
    """Upper bound of mu for the repeated real scalar structure given by ``labels``
    (one label per channel; None: every channel its own scalar). The smaller of the
    D-scaling bound and, for at most ``ab13md_max`` channels, AB13MD's mixed real bound.

    Parameters
    ----------
    M : ndarray, shape (n, n)
        complex matrix seen by Delta.
    labels : sequence[str] or None, optional
        one label per channel.
    ab13md_max : int, optional
        the most channels for which AB13MD is run.

    Returns
    -------
    float
        the upper bound.
    """
    M = np.asarray(M, dtype=complex)
    n = M.shape[0]
    labels = [str(i) for i in range(n)] if labels is None else list(labels)
    ub, _ = mu_upper_dg(M, labels)
    if n <= ab13md_max:
        ub = min(ub, mu_upper_ab13md(M))
    return ub


def _largest_real_eig(M: np.ndarray, dvec: np.ndarray, tol: float = 1e-9) -> float:
    lam = np.linalg.eigvals(M * dvec[None, :])
    real = lam[np.abs(lam.imag) <= tol * np.maximum(np.abs(lam), 1e-300)]
    real = real.real[real.real > 0]
    return float(real.max()) if real.size else 0.0


def mu_lower(M: np.ndarray, labels: Sequence[str], *, n_random: int = 64, seed: int = 0,
             refine: bool = True) -> tuple[float, dict[str, float]]:
    """Lower bound of mu for repeated real scalars (one delta per distinct label).

    Returns the bound and the normalised deltas that attain it.

    Parameters
    ----------
    M : ndarray, shape (n, n)
        complex matrix seen by Delta.
    labels : sequence[str]
        one label per channel; channels with the same label share one real scalar.
    n_random : int, optional
        random points of the box searched besides the vertices (all vertices up to 8 scalars).
    seed : int, optional
        random generator seed.
    refine : bool, optional
        refine the best point by a local search.

    Returns
    -------
    beta : float
        the lower bound.
    deltas : dict[str, float]
        label -> normalised delta attaining it.
    """
    labels = list(labels)
    names = list(dict.fromkeys(labels))
    k = len(names)
    if k == 0:
        return 0.0, {}
    expand = np.array([names.index(lab) for lab in labels])
    M = np.asarray(M, dtype=complex)
    rng = np.random.default_rng(seed)
    cands = []
    if k <= 8:
        grid = np.array(np.meshgrid(*([[-1.0, 1.0]] * k), indexing="ij")).reshape(k, -1).T
        cands.extend(grid)
    cands.extend(rng.uniform(-1, 1, size=(n_random, k)))
    best, best_d = 0.0, np.zeros(k)
    for d in cands:
        v = _largest_real_eig(M, d[expand])
        if v > best:
            best, best_d = v, d
    if refine and best > 0:
        res = minimize(lambda d: -_largest_real_eig(M, np.clip(d, -1, 1)[expand]), best_d, method="Nelder-Mead",
                       options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 400})
        d = np.clip(res.x, -1, 1)
        v = _largest_real_eig(M, d[expand])
        if v > best:
            best, best_d = v, d
    return best, {nm: float(best_d[i]) for i, nm in enumerate(names)}


@dataclass(frozen=True)
class MuResult:
    """mu bounds over frequency for the Delta channel of an uncertain system.

    Attributes
    ----------
    omega_rad_s : ndarray
        the grid, rad/s.
    upper, lower : ndarray
        the upper and lower bounds at each point.
    blocks : dict[str, int]
        parameter -> its repetitions in Delta.
    notes : tuple of str
        what the sweep did.
    methods : tuple of str
        how each point's upper bound was proven.
    initial_points : int
        points of the grid before its refinement around the peaks.
    solver : str
        SDP solver of the LMI, if used.
    lower_deltas : tuple of dict[str, float]
        per point: the Delta attaining the lower bound.
    timing : dict[str, float]
        seconds per stage of the sweep.
    bnb : dict[str, float]
        the branch and bound's figures (points, boxes), if run.
    """

    omega_rad_s: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    blocks: dict[str, int]
    notes: tuple[str, ...] = field(default_factory=tuple)
    methods: tuple[str, ...] = field(default_factory=tuple)  # how each point's upper bound was proven
    initial_points: int = 0  # points of the grid before its refinement around the peaks
    solver: str = ""  # SDP solver of the LMI, if used
    lower_deltas: tuple[dict[str, float], ...] = field(default_factory=tuple)  # per point: Delta attaining the lower bound
    timing: dict[str, float] = field(default_factory=dict)  # seconds per stage of the sweep
    bnb: dict[str, float] = field(default_factory=dict)  # the branch and bound's figures (points, boxes), if run

    @property
    def frequency_hz(self) -> np.ndarray:
        """The grid, Hz."""
        return self.omega_rad_s / (2 * np.pi)

    @property
    def peak_upper(self) -> float:
        return float(np.max(self.upper)) if self.upper.size else 0.0

    @property
    def peak_lower(self) -> float:
        return float(np.max(self.lower)) if self.lower.size else 0.0

    @property
    def peak_method(self) -> str:
        """How the upper bound at the peak was proven (descent, lmi, lmi-neighbour, bnb)."""
        return self.methods[int(np.argmax(self.upper))] if self.upper.size and self.methods else ""

    @property
    def peak_frequency_hz(self) -> float:
        return float(self.frequency_hz[int(np.argmax(self.upper))]) if self.upper.size else 0.0

    @property
    def gap(self) -> np.ndarray:
        """upper - lower at each frequency."""
        return self.upper - self.lower


def mu_analysis(sys: UncertainSystem, omega_rad_s, *, lower: bool = True, seed: int = 0) -> MuResult:
    """mu bounds of the Delta channel of ``sys`` (robust stability of the centre-nominal system).

    Parameters
    ----------
    sys : UncertainSystem
        the uncertain closed loop.
    omega_rad_s : array_like
        the frequency grid, rad/s.
    lower : bool, optional
        compute the lower bound too.
    seed : int, optional
        random generator seed of the lower bound.

    Returns
    -------
    MuResult
        the bounds over the grid.
    """
    w = np.atleast_1d(np.asarray(omega_rad_s, float))
    nd = sys.S.order
    up = np.zeros(w.size)
    lo = np.zeros(w.size)
    Dw = None
    labels = list(sys.S.labels)
    for i, wi in enumerate(w):
        M11 = sys.delta_channel_response(wi)[:nd, :nd]
        ub, Dw = mu_upper_dg(M11, labels, D0=Dw)
        if nd <= 12:
            ub = min(ub, mu_upper_ab13md(M11))
        up[i] = ub
        if lower:
            lo[i] = min(mu_lower(M11, sys.S.labels, seed=seed + i)[0], up[i] * (1 + 1e-9) if up[i] > 0 else np.inf)
    notes = ("upper bound: full-block D and G scalings of each repeated real scalar (Fan-Tits-Doyle), and "
             "for at most 12 channels AB13MD with each repetition as an independent real scalar; the smaller",
             "lower bound: largest real eigenvalue of M Delta over sampled/refined Delta in the unit box")
    return MuResult(w, up, lo, sys.repetitions(), notes)


@dataclass(frozen=True)
class StabilityMargin:
    """Robust stability margin k: stable for every delta with ||delta||_inf < k (box about its centre).

    ``lower`` (guaranteed, from the mu upper bound on the grid) <= k <= ``upper`` (a destabilising
    perturbation was found at that size; inf when none was found).

    Attributes
    ----------
    lower : float
        the guaranteed margin.
    upper : float
        the size of the destabilising perturbation found (inf: none).
    destabilising : dict[str, float] or None
        that perturbation, normalised.
    crossing_frequency_hz : float or None
        the frequency of its pole on the axis, Hz.
    centre_stable : bool
        the loop at the centre of the box is stable.
    mu : MuResult
        the mu sweep of the guaranteed margin.
    """

    lower: float
    upper: float
    destabilising: dict[str, float] | None
    crossing_frequency_hz: float | None
    centre_stable: bool
    mu: MuResult


def _max_real_pole(sys: UncertainSystem, deltas: Mapping[str, float]) -> tuple[float, float]:
    p = sys.evaluate(deltas, normalised=True).poles()
    i = int(np.argmax(p.real))
    return float(p.real[i]), float(abs(p.imag[i]))


def robust_stability_margin(sys: UncertainSystem, omega_rad_s, *, n_directions: int = 64,
                            seed: int = 0) -> StabilityMargin:
    """Bracket the robust stability margin of ``sys`` (a closed loop) over its parameter box.

    Rigid-body poles exactly at zero are not expected here: close the loops first.

    Parameters
    ----------
    sys : UncertainSystem
        the uncertain closed loop.
    omega_rad_s : array_like
        the frequency grid of the mu sweep, rad/s.
    n_directions : int, optional
        random directions of the box searched for a destabilising perturbation.
    seed : int, optional
        random generator seed.

    Returns
    -------
    StabilityMargin
        the bracket of the margin.
    """
    names = sorted(sys.parameters)
    centre = {k: 0.0 for k in names}
    re0, _ = _max_real_pole(sys, centre)
    mu = mu_analysis(sys, omega_rad_s, lower=False, seed=seed)
    lower_margin = 1.0 / mu.peak_upper if mu.peak_upper > 0 else np.inf
    rng = np.random.default_rng(seed)
    dirs = []
    k = len(names)
    if k <= 6:
        dirs.extend(np.array(np.meshgrid(*([[-1.0, 1.0]] * k), indexing="ij")).reshape(k, -1).T)
    dirs.extend(rng.uniform(-1, 1, size=(n_directions, k)))
    best_k, best_d, best_f = np.inf, None, None
    # scan each direction outwards; the smallest scaling with a pole in the right half plane
    scales = np.linspace(0.05, 4.0, 80)
    for d in dirs:
        d = d / max(np.max(np.abs(d)), 1e-300)
        prev = 0.0
        for s in scales:
            if s >= best_k:
                break
            re, _ = _max_real_pole(sys, {nm: s * d[i] for i, nm in enumerate(names)})
            if re > 0:
                lo_s, hi_s = prev, s
                for _ in range(40):  # bisection on the crossing
                    mid = 0.5 * (lo_s + hi_s)
                    if _max_real_pole(sys, {nm: mid * d[i] for i, nm in enumerate(names)})[0] > 0:
                        hi_s = mid
                    else:
                        lo_s = mid
                _, f = _max_real_pole(sys, {nm: hi_s * d[i] for i, nm in enumerate(names)})
                best_k, best_d, best_f = hi_s, {nm: hi_s * d[i] for i, nm in enumerate(names)}, f / (2 * np.pi)
                break
            prev = s
    return StabilityMargin(lower_margin, best_k, best_d, best_f, re0 < 0, mu)


@dataclass(frozen=True)
class WorstCaseGain:
    """Largest peak gain (max singular value over the frequency grid) of a channel over the box.

    Attributes
    ----------
    gain : float
        the largest peak gain found.
    frequency_hz : float
        the frequency of that peak, Hz.
    values : dict[str, float]
        the physical parameter values that attain it.
    nominal_gain : float
        the nominal system's peak gain.
    inputs, outputs : tuple of str
        the channel.
    """

    gain: float
    frequency_hz: float
    values: dict[str, float]  # physical parameter values that attain it
    nominal_gain: float
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]


def _peak_gain(sys, w, ins, outs) -> tuple[float, float]:
    from mbs_jitter.linear import frequency_response

    g = frequency_response(sys, w, ins, outs)
    sv = np.linalg.svd(g, compute_uv=False)[:, 0]
    i = int(np.argmax(sv))
    return float(sv[i]), float(w[i])


def worst_case_gain(sys: UncertainSystem, inputs: Sequence[str], outputs: Sequence[str], omega_rad_s, *,
                    n_samples: int = 64, seed: int = 0, refine: bool = True) -> WorstCaseGain:
    """Search the parameter box for the largest peak gain of ``inputs -> outputs``.

    Vertices (when few parameters), random samples, then a bounded local refinement from the
    best sample. The result is a lower bound of the true worst case, attained at ``values``.

    Parameters
    ----------
    sys : UncertainSystem
        the uncertain system.
    inputs, outputs : sequence[str]
        the channel.
    omega_rad_s : array_like
        the frequency grid, rad/s.
    n_samples : int, optional
        random samples of the box.
    seed : int, optional
        random generator seed.
    refine : bool, optional
        run the local refinement.

    Returns
    -------
    WorstCaseGain
        the largest peak gain found and where.
    """
    names = sorted(sys.parameters)
    k = len(names)
    w = np.atleast_1d(np.asarray(omega_rad_s, float))
    nominal = _peak_gain(sys.nominal(), w, inputs, outputs)[0]
    rng = np.random.default_rng(seed)
    cands = []
    if k <= 6:
        cands.extend(np.array(np.meshgrid(*([[-1.0, 1.0]] * k), indexing="ij")).reshape(k, -1).T)
    cands.extend(rng.uniform(-1, 1, size=(n_samples, k)))

    def gain(d):
        sysd = sys.evaluate({nm: float(np.clip(d[i], -1, 1)) for i, nm in enumerate(names)}, normalised=True)
        return _peak_gain(sysd, w, inputs, outputs)

    best, best_d, best_w = -np.inf, None, None
    for d in cands:
        g, wk = gain(d)
        if g > best:
            best, best_d, best_w = g, d, wk
    if refine and k:
        res = minimize(lambda d: -gain(d)[0], best_d, method="L-BFGS-B", bounds=[(-1, 1)] * k,
                       options={"maxiter": 30})
        g, wk = gain(res.x)
        if g > best:
            best, best_d, best_w = g, np.clip(res.x, -1, 1), wk
    values = {nm: sys.parameters[nm].from_delta(best_d[i]) for i, nm in enumerate(names)}
    return WorstCaseGain(best, best_w / (2 * np.pi), values, nominal, tuple(inputs), tuple(outputs))
