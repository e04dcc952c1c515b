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
scalings, are tried first at the next one, in three steps that each cost one Cholesky
factorisation instead of a descent:

1. *coarsening*: two carried sub-boxes that are the halves of one box of the dyadic grid are tried
   as that box, with the scalings of either (a partition refined near a resonance is merged back
   once the frequency has moved on; repeated while merges succeed);
2. *reuse*: each remaining carried sub-box is tried with its own scalings;
3. *inheritance*: the two halves of a sub-box that fails and is split are tried with the scalings
   of the parent's descent before descending themselves.

A sub-box whose candidate fails is first *repaired*: a few steps of the ``G`` descent from the
candidate, its ``D`` kept (:data:`REPAIR_ITERS`, a few eigenvalue problems: a carried scaling
mostly fails by a little as the frequency moves). Only what the repair does not prove is bounded
by the full descent (warm-started from the repaired scalings) and split. The repair and the descent stop
as soon as their bound is below :data:`DESCENT_STOP` (0.95): the sub-box is proven by that bound, and
more steps would only tighten the scalings carried on.

**Why the bound stays a proof.** A carried, merged or inherited scaling is only a candidate: the
sub-box it is tried on is certified at the matrix of its own frequency, by its own ``M_c`` and
``R``, with the LMI of the D-G bound at ``beta = 1`` (:func:`certifies`):
``P - N^H P N - j (Q N - N^H Q) > 0`` for ``N = M_c R``, ``P = D^H D``, ``Q = D^H G D``, checked by a
Cholesky factorisation with a margin for its rounding. Any ``P > 0`` and Hermitian ``Q`` of the
block structure that pass give ``mu(N) < 1`` on that sub-box, whatever frequency, box or descent
produced them; a candidate that does not pass proves nothing and the sub-box is bounded afresh.
The set of sub-boxes proven at one frequency must tile the box to prove it: ``start`` is ignored
unless its leaves tile the box, the merged boxes are unions of two leaves, the halves of a split
are the box.

The result is a proof at one frequency (the matrix ``M``); the sweep applies it at its grid
points (:func:`mbs_jitter.lft.analysis.mu_sweep`).
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np
import scipy.linalg.lapack as lapack

from mbs_jitter.lft import mu_power
from mbs_jitter.lft import robustness as rb

__all__ = ["BnBResult", "Leaf", "bnb_chain", "bnb_chains", "certifies", "lmi_scalings", "mu_bnb", "root_half_widths"]

_EPS = float(np.finfo(float).eps)
#: G steps of the repair of a candidate that fails (no D steps) before the full descent
REPAIR_ITERS = 10
#: the repair and the descent stop as soon as the bound is below this: the sub-box is proven (by that bound,
#: below 1), and further steps would only tighten the scalings carried to the next point (measured on 5 of
#: the costliest points of the reference sweep, its 29th to 33rd of 110: 22 % fewer eigenvalue problems,
#: 1.6 % more sub-boxes)
DESCENT_STOP = 0.95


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
    P, Q : ndarray or None
        the same scalings as the LMI's ``(D^H D, D^H G D)`` (:func:`lmi_scalings`; filled by
        :func:`mu_bnb` when None).
    """

    c: np.ndarray
    r: np.ndarray
    D: tuple
    G: np.ndarray
    P: np.ndarray | None = field(default=None, repr=False, compare=False)
    Q: np.ndarray | None = field(default=None, repr=False, compare=False)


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
        sub-boxes examined (bounds computed; a union of carried sub-boxes counts when it is proven).
    open_boxes : int
        sub-boxes left undecided when the budget ran out.
    smallest_half_width : float
        the smallest half-width of a sub-box examined (normalised).
    seconds : float
        wall time.
    reused : int
        sub-boxes proven by scalings carried over from ``start`` (one Cholesky factorisation each),
        the merged ones included.
    leaves : tuple
        the proven sub-boxes with their scalings (``keep_leaves``; a start for another matrix).
    root : tuple
        the half-widths of the box proven (``1 / beta``, or 1 for a ``full_range`` parameter).
    merged : int
        of ``reused``, the boxes proven as the union of two carried sub-boxes (coarsening).
    inherited : int
        halves of a split sub-box proven by the scalings of their parent's descent.
    descents : int
        sub-boxes bounded by the full D-G descent.
    rejected : int
        candidate scalings (carried, merged or inherited) tried and found not to prove their box.
    repairs : int
        sub-boxes whose candidate failed, bounded by G steps from it (:data:`REPAIR_ITERS`).
    repaired : int
        of those, the sub-boxes the repair proved (no full descent).
    merge_tries : int
        unions of two carried sub-boxes tried (one solve and up to two Cholesky factorisations each; the
        ones that succeed are counted in ``boxes`` and ``merged``).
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
    merged: int = 0
    inherited: int = 0
    descents: int = 0
    rejected: int = 0
    repairs: int = 0
    repaired: int = 0
    merge_tries: int = 0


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


def lmi_scalings(blocks: Sequence[np.ndarray], Ds: Sequence[np.ndarray], G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The LMI's scalings ``P = D^H D`` and ``Q = D^H G D`` of the descent's ``D`` blocks and ``G``
    (:func:`mbs_jitter.lft.robustness.mu_upper_dg`, ``G`` of ``D M D^-1``'s coordinates), ``Q`` made
    exactly Hermitian (any Hermitian ``Q`` of the block structure is a valid scaling).

    Parameters
    ----------
    blocks : sequence[ndarray]
        channel indices of each repeated scalar.
    Ds : sequence[ndarray]
        the ``D`` block of each.
    G : ndarray, shape (n, n)
        the ``G`` scaling.

    Returns
    -------
    tuple[ndarray, ndarray]
        ``(P, Q)``, each ``(n, n)``, block diagonal.
    """
    n = G.shape[0]
    D = np.zeros((n, n), dtype=complex)
    for ii, Dk in zip(blocks, Ds):
        D[np.ix_(ii, ii)] = Dk
    Dh = D.conj().T
    Q = Dh @ G @ D
    return Dh @ D, 0.5 * (Q + Q.conj().T)


def certifies(N: np.ndarray, P: np.ndarray, Q: np.ndarray) -> bool:
    """Whether the D-G scalings ``(P, Q)`` prove ``mu(N) < 1``: the LMI of the D-G bound at ``beta = 1``
    (Fan, Tits and Doyle, IEEE TAC 36, 1991), ``X = P - N^H P N - j (Q N - N^H Q)`` positive definite,
    checked by a Cholesky factorisation of ``X - m I``.

    ``m`` covers the rounding: forming ``X`` errs by at most about ``n eps (||P|| (1 + ||N||^2) + 2 ||Q|| ||N||)``
    and the factorisation's backward error is about ``(n + 1) eps`` times ``n ||X||`` (Higham, "Accuracy and
    Stability of Numerical Algorithms", 2nd ed., Thm. 10.3); ``m`` is ``4 n (n + 1) eps`` times the first
    bound's norms (Frobenius), so a factorisation of ``X - m I`` that completes leaves ``X`` positive definite. Where it fails (or ``P``
    is not positive definite, which makes ``X`` fail with it unless ``N`` is tiny) the answer is False:
    no proof. Equivalent to :func:`mbs_jitter.lft.mu_lmi.dg_certificate` below 1, at a fraction of
    an eigenvalue problem's cost.

    Parameters
    ----------
    N : ndarray, shape (n, n)
        the complex matrix seen by the unit box of repeated real scalars.
    P : ndarray, shape (n, n)
        Hermitian positive definite, block diagonal.
    Q : ndarray, shape (n, n)
        Hermitian, block diagonal.

    Returns
    -------
    bool
        True: ``mu(N) < 1`` is proven by these scalings.
    """
    n = N.shape[0]
    QN = Q @ N
    X = P - N.conj().T @ (P @ N) - 1j * (QN - QN.conj().T)
    nn = float(np.linalg.norm(N))
    m = 4.0 * (n + 1) * n * _EPS * (float(np.linalg.norm(P)) * (1.0 + nn * nn) + 2.0 * float(np.linalg.norm(Q)) * nn)
    if not np.isfinite(m):
        return False
    X[np.diag_indices(n)] -= m
    _, info = lapack.zpotrf(X, lower=1, clean=0, overwrite_a=1)
    return int(info) == 0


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
    count, boxes, reused, merged, inherited, descents, rejected, repairs, repaired = 0, 0, 0, 0, 0, 0, 0, 0, 0
    merge_tries = 0
    smallest = float(np.max(root))
    lower, lower_d = 0.0, None
    leaves: list[Leaf] = []

    def found(d: np.ndarray) -> None:
        nonlocal lower, lower_d
        s = float(np.max(np.abs(d)))
        if s > 0 and 1.0 / s > lower:
            lower, lower_d = 1.0 / s, {nm: float(d[i]) for i, nm in enumerate(names)}

    def box_matrix(c: np.ndarray, r: np.ndarray) -> np.ndarray | None:
        """``N = M_c R`` of the sub-box, None where ``I - M Delta_c`` is singular."""
        try:
            Mc = np.linalg.solve(eye - M * c[e][None, :], M)
        except np.linalg.LinAlgError:
            return None
        # (a merely ill-conditioned centre is not a singular point: a large M_c fails the bound and splits)
        return Mc * r[e][None, :] if np.all(np.isfinite(Mc)) else None

    def scalings(Dt: tuple, G: np.ndarray) -> tuple:
        return (Dt, G) + lmi_scalings(cols, Dt, G)

    # heap of (-largest half-width, counter, centre, half-widths, candidate scalings (D, G, P, Q), their origin)
    heap: list = []
    if start is not None and _covers(start, root):
        # 1. coarsening: halves of one box of the dyadic grid tried as that box with either's scalings
        cells: dict = {}
        for lf in start:
            sc = (lf.D, lf.G, lf.P, lf.Q) if lf.P is not None and lf.Q is not None else scalings(lf.D, lf.G)
            lev = np.rint(np.log2(root / lf.r)).astype(int)
            idx = np.rint((lf.c + root - lf.r) / (2 * lf.r)).astype(int)
            on_grid = np.allclose(lf.r, root * 2.0 ** -lev, rtol=1e-9, atol=0) and np.allclose(
                lf.c, -root + (2 * idx + 1) * lf.r, rtol=0, atol=1e-9 * float(np.min(lf.r)))
            key = (tuple(lev.tolist()), tuple(idx.tolist())) if on_grid else ("off", len(cells))
            cells[key] = [lf.c, lf.r, sc, False]
        tried: set = set()
        changed = True
        changed = True
        while changed:
            changed = False
            for key in list(cells):
                if key not in cells or key[0] == "off":
                    continue
                lev, idx = key
                for j in range(k):
                    if lev[j] == 0:
                        continue
                    sib = (lev, idx[:j] + (idx[j] ^ 1,) + idx[j + 1:])
                    up = (lev[:j] + (lev[j] - 1,) + lev[j + 1:], idx[:j] + (idx[j] >> 1,) + idx[j + 1:])
                    if sib not in cells or up in tried:
                        continue
                    tried.add(up)
                    r_up = root * 2.0 ** -np.array(up[0], dtype=float)
                    c_up = -root + (2 * np.array(up[1], dtype=float) + 1) * r_up
                    merge_tries += 1
                    N = box_matrix(c_up, r_up)
                    if N is None:
                        continue  # its halves are examined as they are
                    for cand in (cells[key][2], cells[sib][2]):
                        if certifies(N, cand[2], cand[3]):
                            del cells[key], cells[sib]
                            cells[up] = [c_up, r_up, cand, True]
                            merged += 1
                            changed = True
                            break
                        rejected += 1
                    if up in cells:
                        break
        for c, r, sc, proven_here in cells.values():
            if proven_here:
                reused += 1
                boxes += 1
                smallest = min(smallest, float(np.min(r)))
                if keep_leaves:
                    leaves.append(Leaf(c, r, sc[0], sc[1], sc[2], sc[3]))
            else:
                heap.append((-float(np.max(r)), count, c, r, sc, "carried"))
                count += 1
        heapq.heapify(heap)
    else:
        heap = [(-float(np.max(root)), 0, np.zeros(k), root.copy(), None, "")]
        count = 1

    while heap:
        if boxes >= max_boxes or (time_limit_s is not None and time.perf_counter() - t0 > time_limit_s):
            break
        _, _, c, r, sc, origin = heapq.heappop(heap)
        boxes += 1
        smallest = min(smallest, float(np.min(r)))
        N = box_matrix(c, r)
        if N is None:
            found(c)  # the centre itself makes I - M Delta exactly singular
            break
        if sc is not None and bound == "dg":
            # 2. reuse, 3. inheritance: the candidate is certified on this sub-box at this matrix, or rejected
            if certifies(N, sc[2], sc[3]):
                if origin == "carried":
                    reused += 1
                else:
                    inherited += 1
                if keep_leaves:
                    leaves.append(Leaf(c, r, sc[0], sc[1], sc[2], sc[3]))
                continue
            rejected += 1
        D0 = {nm: sc[0][i] for i, nm in enumerate(names)} if sc is not None else None
        ub = np.inf
        if bound == "dg" and sc is not None:
            # the repair: G steps alone from the candidate (its D kept), a few eigenvalue problems; most
            # candidates that fail do so by a little as the frequency moves
            repairs += 1
            ub, D, G = rb.mu_upper_dg(N, labels, D0=D0, iters=REPAIR_ITERS, d_iters=0, G0=sc[1], return_g=True,
                                      stop_below=DESCENT_STOP)
        if ub < 1.0:
            repaired += 1
        elif bound == "dg":
            # warm-started from the candidate's scalings, a few D steps suffice; the root gets the full descent
            descents += 1
            ub, D, G = rb.mu_upper_dg(N, labels, D0=D0, iters=descent_iters,
                                      d_iters=descent_iters if sc is None else max(2, descent_iters // 5),
                                      G0=G if sc is not None else None, return_g=True, stop_below=DESCENT_STOP)
        else:
            descents += 1
            (ub, D), G = rb.mu_upper_dscaling(N, labels, D0=D0, iters=descent_iters), np.zeros((n, n), complex)
        nsc = scalings(tuple(D[nm] for nm in names), G)
        if ub < 1.0:
            if keep_leaves:
                leaves.append(Leaf(c, r, nsc[0], nsc[1], nsc[2], nsc[3]))
            continue  # proven: no singular point in this sub-box
        if lower_search:
            # a real eigenvalue lambda >= 1 of N Delta_u puts a singular point at c + r delta_u / lambda
            cand = []
            for v in verts[:len(verts) // 2]:  # the other half are -v: N Delta_{-v} = -N Delta_v
                lam_v = np.linalg.eigvals(N * v[e][None, :])
                cand += [(mu_power.largest_real_of(lam_v), v), (mu_power.largest_real_of(-lam_v), -v)]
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
            heapq.heappush(heap, (-float(np.max(r2)), count, c2, r2, nsc, "inherited"))
            count += 1
    proven = not heap and lower_d is None
    return BnBResult(float(beta), bool(proven), float(lower), lower_d, boxes, len(heap), smallest,
                     time.perf_counter() - t0, reused, tuple(leaves) if proven else (), tuple(root),
                     merged, inherited, descents, rejected, repairs, repaired, merge_tries)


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


#: the shared state of the workers of :func:`bnb_chains`: the matrices, each segment's first and last
#: point not yet claimed (a shared array) and its lock; set in each process by :func:`_ends_init`
_ENDS: dict = {}


def _ends_init(mats, bounds, lock) -> None:  # module level: the initializer of a spawned process
    _ENDS.update(mats=mats, bounds=bounds, lock=lock)


def _ends_worker(args):
    """One chain of :func:`bnb_chains`: from one end of its segment towards the other, each point claimed
    under the lock, until it meets the chain coming from the other end."""
    seg, forward, labels, beta, kw = args
    mats, bounds, lock = _ENDS["mats"], _ENDS["bounds"], _ENDS["lock"]
    out, prev = [], None
    while True:
        with lock:
            lo, hi = bounds[2 * seg], bounds[2 * seg + 1]
            if lo > hi:
                break
            i = lo if forward else hi
            bounds[2 * seg + (0 if forward else 1)] = lo + 1 if forward else hi - 1
        r = mu_bnb(mats[i], labels, beta, start=prev, keep_leaves=True, **kw)
        if r.proven:
            prev = r.leaves
        out.append((i, replace(r, leaves=())))
    return out


def bnb_chains(mats: Sequence[np.ndarray], labels: Sequence[str], beta: float, *, workers: int = 1,
               **kw) -> list[BnBResult]:
    """:func:`bnb_chain` over ``mats`` run by ``workers`` parallel processes (spawned, one BLAS thread
    each); ``workers <= 1`` runs one chain here.

    The matrices are cut into ``ceil(workers / 2)`` contiguous segments; each segment is run by two chains
    (the last one by one when ``workers`` is odd), one from its first point forwards and one from its last
    point backwards, each point claimed when a chain reaches it, until the two chains meet. The cost of a
    point varies by two orders of magnitude along a sweep (near a resonance the partition is fine), so a cut
    into halves of equal points leaves one process idle most of the time; two chains meeting wherever they
    meet finish together, each still started from its neighbour's partition. Where they meet depends on
    the processes' speeds, so the counts of sub-boxes may change from run to run; the points proven do not
    (each is proven or not at its own matrix) unless a point's budget (``max_boxes``, ``time_limit_s``)
    decides it.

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

    segs = np.array_split(np.arange(len(mats)), (workers + 1) // 2)
    ctx = multiprocessing.get_context("spawn")
    bounds = ctx.Array("l", [int(x) for sg in segs for x in (sg[0], sg[-1])], lock=False)
    lock = ctx.Lock()
    jobs = [(j, fwd, list(labels), float(beta), kw) for j in range(len(segs)) for fwd in (True, False)][:workers]
    old = os.environ.get("OPENBLAS_NUM_THREADS")
    os.environ["OPENBLAS_NUM_THREADS"] = "1"  # read by the spawned processes when they import numpy
    try:
        with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_ends_init,
                                 initargs=([np.asarray(M) for M in mats], bounds, lock)) as ex:
            parts = list(ex.map(_ends_worker, jobs))
    finally:
        if old is None:
            os.environ.pop("OPENBLAS_NUM_THREADS", None)
        else:
            os.environ["OPENBLAS_NUM_THREADS"] = old
    res: list = [None] * len(mats)
    for part in parts:
        for i, r in part:
            res[i] = r
    return res
