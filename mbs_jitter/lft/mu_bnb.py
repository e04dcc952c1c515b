"""Branch and bound over the parameter box: an upper bound of real mu proven box by box.

For ``Delta = blockdiag(delta_k I_{n_k})`` with real ``delta_k``, ``mu(M) <= beta`` holds when
``det(I - M Delta) != 0`` on the box ``||delta||_inf <= 1 / beta``. The box is split into
sub-boxes (Newlin and Young, "Mixed mu problems and branch and bound techniques", Int. J.
Robust and Nonlinear Control 7, 1997; Ferreres, "A Practical Approach to Robustness Analysis
with Aeronautical Applications", 1999). On a sub-box of centre ``c`` and half-widths ``r``::

    det(I - M Delta) = det(I - M Delta_c) det(I - M_c R Delta_u),   M_c = (I - M Delta_c)^-1 M,

with ``R = blockdiag(r_k I_{n_k})`` and ``Delta_u`` in the unit box: the sub-box is an LFT of
its own, normalised by ``r``. If ``I - M Delta_c`` is regular and any upper bound of
``mu(M_c R)`` is below 1, no point of the sub-box makes ``I - M Delta`` singular: the sub-box
is proven. The bound used is the D-G scaling bound (Fan, Tits and Doyle, IEEE TAC 36, 1991) by
the descent of :func:`mbs_jitter.lft.robustness.mu_upper_dg`, warm-started from the parent
box's ``D``; any scalings give a valid bound, so each proven sub-box is a proof whatever the
descent's accuracy. The sub-boxes not proven are split in two across the parameter whose
block column of ``M_c R`` has the largest norm, largest boxes first.

A sub-box can also disprove the bound: a real eigenvalue ``lambda >= 1`` of ``M_c R Delta_u``
(vertices of ``Delta_u`` and the power iteration of :mod:`mbs_jitter.lft.mu_power`) makes
``I - M Delta`` singular at ``delta = c + r delta_u / lambda``, inside the box: then
``mu(M) >= 1 / ||delta||_inf >= beta`` (a lower bound, with its perturbation).

**Parameters that repeat themselves** (``full_range``): a tilt ``tau = tan(theta / 4)`` outside
[-1, 1] is a rotation already inside (``4 atan(-1 / tau) = 4 atan(tau) - 2 pi``), so the system at
``tau`` and at ``-1 / tau`` is the same. When moreover the LFR is well posed on the whole box
(``det(I - a Delta) != 0``, ``a`` its constant feedthrough: then ``det(I - M(jw) Delta)`` vanishes
exactly where ``A(delta)`` has the eigenvalue ``jw``), a singular point with ``|tau| > 1`` has a
twin at ``-1 / tau``, inside [-1, 1], with the other parameters unchanged. For ``beta <= 1`` the
branch and bound then needs only ``tau`` in [-1, 1], not [-1 / beta, 1 / beta]: the caller states
which parameters have this property (:func:`mbs_jitter.lft.analysis.mu_sweep` checks both
conditions on the system before it does).

**Partitions carried over** (``start``): the sub-boxes proven at one frequency, with their
scalings, are tried first at the next one: a sub-box whose stored scalings still prove it costs
one eigenvalue problem instead of a descent; the others are bounded and split as usual.

The result is a proof at one frequency (the matrix ``M``); the sweep applies it at its grid
points (:func:`mbs_jitter.lft.analysis.mu_sweep`).
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from mbs_jitter.lft import mu_power
from mbs_jitter.lft import robustness as rb

__all__ = ["BnBResult", "Leaf", "bnb_chain", "bnb_chains", "mu_bnb", "root_half_widths"]


@dataclass(frozen=True)
class Leaf:
    """A proven sub-box: centre ``c`` and half-widths ``r`` (normalised, one per parameter in the
    order of first appearance of the labels), and the D-G scalings that proved it (``D`` blocks and
    ``G`` of :func:`mbs_jitter.lft.robustness.mu_upper_dg`).

    Attributes
    ----------
    c : ndarray
        the centre of the sub-box (normalised parameters).
    r : ndarray
        its half-widths.
    D : tuple
        the ``D`` blocks that proved it.
    G : ndarray
        the ``G`` scaling that proved it.
    """

    c: np.ndarray
    r: np.ndarray
    D: tuple
    G: np.ndarray


@dataclass(frozen=True)
class BnBResult:
    """What the branch and bound settled at one matrix ``M``.

    Attributes
    ----------
    beta : float
        the bound tried.
    proven : bool
        every sub-box of ``||delta||_inf <= 1 / beta`` was proven: ``mu(M) <= beta``.
    lower : float
        a lower bound of ``mu(M)`` found on the way (0: none): ``1 / ||delta||_inf`` of a
        point where ``I - M Delta`` is singular.
    lower_deltas : dict[str, float] or None
        that point, normalised parameters (None when ``lower`` is 0).
    boxes : int
        sub-boxes examined (bounds computed).
    open_boxes : int
        sub-boxes left undecided when the budget ran out.
    smallest_half_width : float
        the smallest half-width of a sub-box examined (normalised).
    seconds : float
        wall time.
    reused : int
        sub-boxes proven by scalings carried over from ``start`` (one eigenvalue problem each).
    leaves : tuple
        the proven sub-boxes with their scalings (``keep_leaves``; a start for another matrix).
    root : tuple
        the half-widths of the box proven (``1 / beta``, or 1 for a ``full_range`` parameter).
    """

    beta: float
    proven: bool
    lower: float
    lower_deltas: dict[str, float] | None
    boxes: int
    open_boxes: int
    smallest_half_width: float
    seconds: float
    reused: int = 0
    leaves: tuple = ()
    root: tuple = ()


def _vertices(k: int) -> np.ndarray:
    return np.array(np.meshgrid(*([[-1.0, 1.0]] * k), indexing="ij")).reshape(k, -1).T


def root_half_widths(names: Sequence[str], beta: float, full_range: Sequence[str] = ()) -> np.ndarray:
    """Half-widths of the box to prove for ``mu <= beta``: ``1 / beta``, capped at 1 for the
    ``full_range`` parameters (whose values outside [-1, 1] repeat those inside).

    Parameters
    ----------
    names : sequence[str]
        the parameters, in order.
    beta : float
        the bound to prove.
    full_range : sequence[str], optional
        the parameters capped at 1.

    Returns
    -------
    ndarray
        one half-width per parameter.
    """
    return np.array([min(1.0 / beta, 1.0) if nm in full_range else 1.0 / beta for nm in names])


def _covers(leaves: Sequence[Leaf], root: np.ndarray) -> bool:
    """The leaves tile the root box: each inside it and their volumes adding up to its volume."""
    if not leaves:
        return False
    vol = float(np.prod(2 * root))
    tot = 0.0
    for lf in leaves:
        if lf.r.shape != root.shape or np.any(np.abs(lf.c) + lf.r > root * (1 + 1e-12)):
            return False
        tot += float(np.prod(2 * lf.r))
    return abs(tot - vol) <= 1e-9 * vol


def mu_bnb(M: np.ndarray, labels: Sequence[str], beta: float, *, max_boxes: int = 400,
           time_limit_s: float | None = None, descent_iters: int = 15, lower_search: bool = True,
           bound: str = "dg", full_range: Sequence[str] = (), start: Sequence[Leaf] | None = None,
           keep_leaves: bool = False) -> BnBResult:
    """Prove ``mu(M) <= beta`` for the repeated real scalars given by ``labels``, by branch and bound.

    Parameters
    ----------
    M : ndarray, shape (n, n)
        complex matrix seen by Delta.
    labels : sequence[str]
        one label per channel; channels with the same label share one real scalar.
    beta : float
        the bound to prove (> 0).
    max_boxes : int, optional
        at most this many sub-box bounds.
    time_limit_s : float or None, optional
        stop (undecided) after this wall time, s (None: no limit).
    descent_iters : int, optional
        iterations of the D-G descent on each sub-box.
    lower_search : bool, optional
        look for a singular point in each sub-box not proven (real eigenvalues at the
        vertices; the power iteration on the root and on every 16th sub-box).
    bound : str, optional
        the bound of each sub-box: ``"dg"`` the D-G descent (real scalars), ``"d"`` the
        D-scaling bound alone (it treats the scalars as complex: valid, weaker, cheaper).
    full_range : sequence[str], optional
        parameters whose values outside [-1, 1] give the same systems as inside (tilts
        ``tau``; module notes): their box is [-1, 1]. The caller vouches for the property.
    start : sequence[Leaf] or None, optional
        proven sub-boxes of another matrix (``leaves`` of an earlier result with the same
        ``beta``, labels and ``full_range``): tried first with their scalings. Ignored unless
        they tile the box.
    keep_leaves : bool, optional
        return the proven sub-boxes with their scalings.

    Returns
    -------
    BnBResult
        ``proven`` true is a proof of ``mu(M) <= beta``; a ``lower`` of at least ``beta`` is a proof of the contrary.
    """
    if bound not in ("dg", "d"):
        raise ValueError(f"mu_bnb: bound must be 'dg' or 'd', got {bound!r}")
    if not beta > 0:
        raise ValueError(f"mu_bnb: beta must be > 0, got {beta}")
    t0 = time.perf_counter()
    M = np.asarray(M, dtype=complex)
    n = M.shape[0]
    labels = list(labels)
    if len(labels) != n:
        raise ValueError(f"mu_bnb: {len(labels)} labels for a {n} x {n} matrix")
    names = list(dict.fromkeys(labels))
    unknown = sorted(set(full_range) - set(names))
    if unknown:
        raise ValueError(f"mu_bnb: full_range names {unknown} are not parameters of M (labels {names})")
    k = len(names)
    root = root_half_widths(names, beta, full_range)
    if n == 0:
        return BnBResult(beta, True, 0.0, None, 0, 0, 0.0, 0.0, root=tuple(root))
    e = np.array([names.index(lab) for lab in labels])
    cols = [np.flatnonzero(e == j) for j in range(k)]  # each parameter's channels
    eye = np.eye(n)
    verts = _vertices(k) if k <= 6 else np.zeros((0, k))
    # heap of (-largest half-width, counter, centre, half-widths, scalings to start from, stored leaf?)
    if start is not None and _covers(start, root):
        heap = [(-float(np.max(lf.r)), i, lf.c, lf.r, (lf.D, lf.G), True) for i, lf in enumerate(start)]
        heapq.heapify(heap)
    else:
        heap = [(-float(np.max(root)), 0, np.zeros(k), root.copy(), None, False)]
    count, boxes, reused = len(heap), 0, 0
    smallest = float(np.max(root))
    lower, lower_d = 0.0, None
    leaves: list[Leaf] = []

    def found(d: np.ndarray) -> None:
        nonlocal lower, lower_d
        s = float(np.max(np.abs(d)))
        if s > 0 and 1.0 / s > lower:
            lower, lower_d = 1.0 / s, {nm: float(d[i]) for i, nm in enumerate(names)}

    while heap:
        if boxes >= max_boxes or (time_limit_s is not None and time.perf_counter() - t0 > time_limit_s):
            break
        _, _, c, r, sc, stored = heapq.heappop(heap)
        boxes += 1
        smallest = min(smallest, float(np.min(r)))
        A = eye - M * c[e][None, :]
        try:
            Mc = np.linalg.solve(A, M)
        except np.linalg.LinAlgError:
            Mc = None
        if Mc is None or not np.all(np.isfinite(Mc)):
            found(c)  # the centre itself makes I - M Delta exactly singular
            break
        # (a merely ill-conditioned centre is not a singular point: a large M_c fails the bound and splits)
        N = Mc * r[e][None, :]
        if stored and bound == "dg" and rb.dg_bound_with(N, cols, sc[0], sc[1]) < 1.0:
            reused += 1
            if keep_leaves:
                leaves.append(Leaf(c, r, sc[0], sc[1]))
            continue  # proven by the scalings carried over
        D0 = {nm: sc[0][i] for i, nm in enumerate(names)} if sc is not None else None
        if bound == "dg":
            # warm-started from the parent's scalings, a few D steps suffice; the root gets the full descent
            ub, D, G = rb.mu_upper_dg(N, labels, D0=D0, iters=descent_iters,
                                      d_iters=descent_iters if sc is None else max(2, descent_iters // 5),
                                      G0=sc[1] if sc is not None else None, return_g=True)
        else:
            (ub, D), G = rb.mu_upper_dscaling(N, labels, D0=D0, iters=descent_iters), np.zeros((n, n), complex)
        Dt = tuple(D[nm] for nm in names)
        if ub < 1.0:
            if keep_leaves:
                leaves.append(Leaf(c, r, Dt, G))
            continue  # proven: no singular point in this sub-box
        if lower_search:
            # a real eigenvalue lambda >= 1 of N Delta_u puts a singular point at c + r delta_u / lambda
            cand = []
            for v in verts:
                cand.append((mu_power.largest_real_eigenvalue(N, v[e]), v))
            # the power iteration (about twice a descent's cost) at the root and on every 16th box: a singular
            # point inside a box is inside one of its children too, so it is met again as the boxes shrink
            if (boxes == 1 or boxes % 16 == 0) and np.iscomplexobj(N) and np.max(np.abs(N.imag)) > 0:
                pl = mu_power.mu_lower_power(N, labels, n_random=0, max_vertex_starts=0, maxfev=20, picks=(0,))
                cand.append((pl.beta, np.array([pl.deltas[nm] for nm in names])))
            cand = [(lam, v) for lam, v in cand if lam >= 1.0 and mu_power.singular_at(N, v[e], lam)]
            lam, v = max(cand, key=lambda t: t[0]) if cand else (0.0, None)
            if lam >= 1.0:
                found(c + r * v / lam)
                break  # mu(M) >= beta: the bound cannot be proven
        j = int(np.argmax([np.linalg.norm(N[:, cc]) for cc in cols]))
        for sgn in (-1.0, 1.0):
            c2, r2 = c.copy(), r.copy()
            r2[j] *= 0.5
            c2[j] += sgn * r2[j]
            heapq.heappush(heap, (-float(np.max(r2)), count, c2, r2, (Dt, G), False))
            count += 1
    proven = not heap and lower_d is None
    return BnBResult(float(beta), bool(proven), float(lower), lower_d, boxes, len(heap), smallest,
                     time.perf_counter() - t0, reused, tuple(leaves) if proven else (), tuple(root))


def bnb_chain(mats: Sequence[np.ndarray], labels: Sequence[str], beta: float, *, max_boxes: int,
              time_limit_s: float | None = None, full_range: Sequence[str] = ()) -> list[BnBResult]:
    """:func:`mu_bnb` at a sequence of matrices (grid points in frequency order), each started from
    the proven sub-boxes of the last point proven before it. The results keep no leaves.

    Parameters
    ----------
    mats : sequence[ndarray]
        the matrices seen by Delta, in frequency order.
    labels : sequence[str]
        one label per channel; channels with the same label share one real scalar.
    beta : float
        the bound to prove.
    max_boxes : int
        at most this many sub-box bounds at one matrix (as :func:`mu_bnb`).
    time_limit_s : float or None, optional
        stop (undecided) after this wall time at one matrix, s (None: no limit).
    full_range : sequence[str], optional
        parameters whose box is capped at [-1, 1] (:func:`root_half_widths`).

    Returns
    -------
    list[BnBResult]
        one result per matrix.
    """
    out, prev = [], None
    for M in mats:
        r = mu_bnb(M, labels, beta, max_boxes=max_boxes, time_limit_s=time_limit_s, full_range=full_range,
                   start=prev, keep_leaves=True)
        if r.proven:
            prev = r.leaves
        out.append(replace(r, leaves=()))
    return out


def _chain_worker(args):  # module level: picklable for a process pool
    mats, labels, beta, kw = args
    return bnb_chain(mats, labels, beta, **kw)


def bnb_chains(mats: Sequence[np.ndarray], labels: Sequence[str], beta: float, *, workers: int = 1,
               **kw) -> list[BnBResult]:
    """:func:`bnb_chain` over ``mats`` cut into ``workers`` contiguous chains run in parallel
    processes (spawned, one BLAS thread each); ``workers <= 1`` runs one chain here.

    Parameters
    ----------
    mats : sequence[ndarray]
        the matrices seen by Delta, in frequency order.
    labels : sequence[str]
        one label per channel.
    beta : float
        the bound to prove.
    workers : int, optional
        the number of chains run in parallel.
    **kw : object
        the keyword arguments of :func:`bnb_chain`.

    Returns
    -------
    list[BnBResult]
        one result per matrix, in the order of ``mats``.
    """
    mats = list(mats)
    workers = max(1, min(int(workers), len(mats)))
    if workers == 1:
        return bnb_chain(mats, labels, beta, **kw)
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor

    cuts = np.array_split(np.arange(len(mats)), workers)
    jobs = [([mats[i] for i in c], list(labels), float(beta), kw) for c in cuts]
    old = os.environ.get("OPENBLAS_NUM_THREADS")
    os.environ["OPENBLAS_NUM_THREADS"] = "1"  # read by the spawned processes when they import numpy
    try:
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as ex:
            parts = list(ex.map(_chain_worker, jobs))
    finally:
        if old is None:
            os.environ.pop("OPENBLAS_NUM_THREADS", None)
        else:
            os.environ["OPENBLAS_NUM_THREADS"] = old
    return [r for p in parts for r in p]
