"""Lower bound of mu for repeated real scalars that returns the perturbation: a power iteration
with a small complex regularisation, then a local search on the real parameters.

The structure is ``Delta = blockdiag(delta_k I_{n_k})`` with real ``delta_k``. A lower bound of
real mu is any ``beta = lambda`` real eigenvalue of ``M Delta`` with ``||delta||_inf <= 1``: then
``det(I - M Delta / lambda) = 0`` and the perturbation ``Delta / lambda`` (size ``1 / beta``)
puts a pole of the loop at the frequency of ``M``. Whatever finds ``Delta``, the number returned
is recomputed as that eigenvalue, so it is a bound.

1. **Power iteration** (the fixed point of Packard, Fan and Doyle, CDC 1988, for complex repeated
   scalars, with the real scalars of Young and Doyle, CDC 1990): the right vector ``x <- Q M x``
   and the left vector ``y <- M^H Q^H y`` are iterated while each block's scalar is aligned with
   ``s_k = y_k^H (M x)_k`` (the direction that increases ``Re y^H Q M x`` most):
   ``q_k = (sign(Re s_k) + eps conj(s_k) / |s_k|) / (1 + eps)``. Real mu is discontinuous
   (Packard and Pandey, IEEE TAC 38, 1993) and the iteration on real scalars alone cycles
   between vertices; the complex part ``eps`` regularises it and is decreased to 0
   (continuation: 0.3, 0.1, 0.03, 0). The vectors can be passed from one frequency to the next
   (continuation over frequency).
2. **Local search** on the real ``delta`` in the box: the largest real eigenvalue of
   ``M Delta(delta)`` from the iteration's vertex and from its real part, by a bounded
   Nelder-Mead search.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.linalg
from scipy.optimize import minimize

__all__ = ["PowerLower", "largest_real_eigenvalue", "mu_lower_power"]


@dataclass(frozen=True)
class PowerLower:
    """A lower bound of real mu with the perturbation that attains it.

    Attributes
    ----------
    beta : float
        the bound: a real eigenvalue of ``M Delta(deltas)`` (0 when none was found).
    deltas : dict[str, float]
        the normalised parameters in the unit box, one per distinct label.
    iterations : int
        power iterations run (all continuation steps).
    x, y : ndarray
        the final right and left vectors (for a warm start at the next frequency).
    """

    beta: float
    deltas: dict[str, float]
    iterations: int
    x: np.ndarray
    y: np.ndarray

    @property
    def destabilising(self) -> dict[str, float]:
        """The perturbation ``deltas / beta`` (size ``1 / beta``) that makes ``I - M Delta`` singular."""
        return {k: v / self.beta for k, v in self.deltas.items()} if self.beta > 0 else {}


def largest_real_eigenvalue(M: np.ndarray, dvec: np.ndarray, tol: float = 1e-8) -> float:
    """The largest positive real eigenvalue of ``M diag(dvec)`` (0 if none); ``tol``: |Im| <= tol |lambda|.

    Parameters
    ----------
    M : ndarray, shape (n, n)
        matrix seen by Delta.
    dvec : ndarray, shape (n,)
        the diagonal of Delta.
    tol : float, optional
        an eigenvalue is real when ``|Im| <= tol |lambda|``.

    Returns
    -------
    float
        the eigenvalue, 0 when none.
    """
    return largest_real_of(np.linalg.eigvals(np.asarray(M) * np.asarray(dvec)[None, :]), tol)


def largest_real_of(lam: np.ndarray, tol: float = 1e-8) -> float:
    """The largest positive real value among the eigenvalues ``lam`` (0 if none); ``tol``: |Im| <= tol |lambda|
    (:func:`largest_real_eigenvalue` of the matrix whose eigenvalues they are).

    Parameters
    ----------
    lam : ndarray
        eigenvalues.
    tol : float, optional
        an eigenvalue is real when ``|Im| <= tol |lambda|``.

    Returns
    -------
    float
        the largest positive real one, 0 when none.
    """
    lam = np.asarray(lam)
    real = lam[np.abs(lam.imag) <= tol * np.maximum(np.abs(lam), 1e-300)]
    real = real.real[real.real > 0]
    return float(real.max()) if real.size else 0.0


def singular_at(M: np.ndarray, dvec: np.ndarray, lam: float, *, rtol: float = 1e-6, error_rtol: float = 1e-2) -> bool:
    """Whether ``lam`` is an eigenvalue of ``M diag(dvec)`` known to ``rtol`` of itself, so that
    ``I - M diag(dvec) / lam`` is singular: the computed eigenvalue nearest ``lam`` must be within
    ``rtol lam`` of it, and its first-order error bound ``eps ||M diag(dvec)|| kappa`` (``kappa =
    ||x|| ||y|| / |y^H x|``, right and left eigenvectors) below ``error_rtol lam``. On a badly scaled ``M`` (entries of
    1e8 and more) a nearly defective block gives computed eigenvalues that are rounding noise, with a
    huge ``kappa``: such a value is no lower bound of mu.

    Parameters
    ----------
    M : ndarray, shape (n, n)
        matrix seen by Delta.
    dvec : ndarray, shape (n,)
        the diagonal of Delta.
    lam : float
        the candidate eigenvalue.
    rtol : float, optional
        the nearest computed eigenvalue must be within ``rtol lam`` of ``lam``.
    error_rtol : float, optional
        its first-order error bound must be below ``error_rtol lam``.

    Returns
    -------
    bool
        whether ``I - M diag(dvec) / lam`` is singular.
    """
    if not lam > 0:
        return False
    A = np.asarray(M) * np.asarray(dvec, float)[None, :]
    w, vl, vr = scipy.linalg.eig(A, left=True, right=True)
    if not np.all(np.isfinite(w)):
        return False
    i = int(np.argmin(np.abs(w - lam)))
    if abs(w[i] - lam) > rtol * lam:
        return False
    x, y = vr[:, i], vl[:, i]
    kappa = np.linalg.norm(x) * np.linalg.norm(y) / max(abs(np.vdot(y, x)), 1e-300)
    return bool(np.finfo(float).eps * np.linalg.norm(A, 2) * kappa <= error_rtol * lam)


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


def mu_lower_power(M: np.ndarray, labels: Sequence[str], *, start: tuple[np.ndarray, np.ndarray] | None = None,
                   eps_steps: Sequence[float] = (0.3, 0.1, 0.03, 0.0), iters: int = 60, seed: int = 0,
                   local: bool = True, maxfev: int = 60, n_random: int = 2,
                   max_vertex_starts: int = 3, extra_starts: Sequence[np.ndarray] = (),
                   picks: Sequence[int] = (0, 1)) -> PowerLower:
    """Lower bound of mu of ``M`` for the repeated real scalars given by ``labels``, with its perturbation.

    Parameters
    ----------
    M : ndarray, shape (n, n)
        matrix seen by Delta.
    labels : sequence[str]
        one label per channel; channels with the same label share one real scalar.
    start : tuple[ndarray, ndarray] or None, optional
        right and left vectors to start from (e.g. the previous frequency's ``x, y``).
    eps_steps : sequence[float], optional
        the complex regularisation's continuation, ending at 0.
    iters : int, optional
        power iterations per continuation step (stops earlier when Q no longer changes).
    seed : int, optional
        seed of the random start vectors.
    local : bool, optional
        run the local search on the real parameters.
    maxfev : int, optional
        eigenvalue problems allowed to the local search per start (5 x for the simplex search of a real ``M``).
    n_random : int, optional
        random starts of the local search besides the iteration's (complex ``M``).
    max_vertex_starts : int, optional
        with at most this many parameters, every vertex of the box is a start too.
    extra_starts : sequence[ndarray], optional
        more starts of the local search (normalised parameters, in the order of first
        appearance of the labels), e.g. the previous frequency's.
    picks : sequence[int], optional
        which eigenvalues of ``M Delta`` (by decreasing modulus) each start of a complex ``M`` follows.

    Returns
    -------
    PowerLower
        the bound, the perturbation that attains it and the final vectors.
    """
    M = np.asarray(M, dtype=complex)
    n = M.shape[0]
    labels = list(labels)
    if len(labels) != n:
        raise ValueError(f"mu_lower_power: {len(labels)} labels for a {n} x {n} matrix")
    names = list(dict.fromkeys(labels))
    if n == 0:
        return PowerLower(0.0, {}, 0, np.zeros(0, complex), np.zeros(0, complex))
    expand = np.array([names.index(lab) for lab in labels])
    k = len(names)
    rng = np.random.default_rng(seed)
    if start is not None and start[0].shape == (n,) and np.linalg.norm(start[0]) > 0:
        x, y = _unit(np.asarray(start[0], complex)), _unit(np.asarray(start[1], complex))
    else:
        x = _unit(rng.normal(size=n) + 1j * rng.normal(size=n))
        y = _unit(rng.normal(size=n) + 1j * rng.normal(size=n))
    q = np.ones(k, dtype=complex)
    vertex = np.ones(k)
    its = 0
    cands: list[np.ndarray] = []
    for eps in eps_steps:
        prev = None
        for _ in range(int(iters)):
            its += 1
            a = M @ x
            s = np.bincount(expand, weights=(np.conj(y) * a).real, minlength=k) \
                + 1j * np.bincount(expand, weights=(np.conj(y) * a).imag, minlength=k)
            mag = np.abs(s)
            sign = np.where(s.real >= 0, 1.0, -1.0)
            phase = np.where(mag > 0, np.conj(s) / np.where(mag > 0, mag, 1.0), 1.0)
            q = (sign + eps * phase) / (1.0 + eps)
            vertex = sign
            qe = q[expand]
            x = _unit(qe * a)
            y = _unit(M.conj().T @ (np.conj(qe) * y))
            if prev is not None and np.max(np.abs(q - prev)) < 1e-10:
                break
            prev = q
        cands.append(vertex.copy())
        cands.append(np.clip(q.real / max(np.max(np.abs(q.real)), 1e-300), -1, 1))
    best, best_d = 0.0, np.zeros(k)
    for d in cands + [-c for c in cands]:
        v = largest_real_eigenvalue(M, d[expand])
        if v > best and singular_at(M, d[expand], v):
            best, best_d = v, d
    if local:
        if np.max(np.abs(M.imag)) <= 1e-13 * max(np.max(np.abs(M)), 1e-300):
            # real M: eigenvalues real on open sets; a bounded simplex search from the best vertex
            starts = [best_d] if best > 0 else cands[-2:]
            for d0 in starts:
                res = minimize(lambda d: -largest_real_eigenvalue(M, np.clip(d, -1, 1)[expand]), d0,
                               method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-12, "maxfev": 5 * int(maxfev),
                                                              "initial_simplex": _simplex(d0)})
                d = np.clip(res.x, -1, 1)
                v = largest_real_eigenvalue(M, d[expand])
                if v > best and singular_at(M, d[expand], v):
                    best, best_d = v, d
        else:
            # complex M: real eigenvalues lie on a hypersurface Im(lambda(delta)) = 0; reach it by Newton
            # steps and climb along it (eigenvalue sensitivities)
            extra = list(rng.uniform(-1, 1, size=(n_random, k)))
            if k <= max_vertex_starts:
                extra += list(np.array(np.meshgrid(*([[-1.0, 1.0]] * k), indexing="ij")).reshape(k, -1).T)
            for d0 in cands[-2:] + [best_d] + extra + [np.asarray(e, float) for e in extra_starts]:
                for pick in picks:
                    v, d = _climb(M, expand, k, np.asarray(d0, float), pick, maxfev)
                    if v > best and singular_at(M, np.asarray(d)[expand], v):
                        best, best_d = v, d
    return PowerLower(float(best), {nm: float(best_d[i]) for i, nm in enumerate(names)}, its, x, y)


def _eig_sens(M, expand, k, d, target, count=None):
    """The eigenvalue of ``M Delta(d)`` nearest ``target`` and its derivatives with respect to each ``d_j``
    (``count[0]``, if given, counts the eigenvalue problems)."""
    if count is not None:
        count[0] += 1
    A = M * d[expand][None, :]
    lam, xr = np.linalg.eig(A)
    i = int(np.argmin(np.abs(lam - target)))
    x = xr[:, i]
    e = np.zeros(lam.size)
    e[i] = 1.0
    try:  # the left eigenvector: row i of X^-1 (y^H = e_i^T X^-1, so y^H x = 1)
        y = np.conj(np.linalg.solve(xr.T, e))
    except np.linalg.LinAlgError:
        return lam[i], np.zeros(k, complex)
    den = np.conj(y) @ x
    if abs(den) < 1e-300:
        return lam[i], np.zeros(k, complex)
    t = np.conj(y) @ M * x  # y^H M e_i x_i for each channel i
    g = (np.bincount(expand, weights=t.real, minlength=k) + 1j * np.bincount(expand, weights=t.imag, minlength=k)) / den
    return lam[i], g


def _realify(M, expand, k, d, lam0, steps=15, count=None):
    """Newton steps on ``Im lambda(d) = 0`` (minimum-norm corrections of the free components, d in the box)."""
    lam = lam0
    hist = []
    for _ in range(steps):
        lam, g = _eig_sens(M, expand, k, d, lam, count)
        if abs(lam.imag) <= 1e-12 * max(abs(lam), 1e-300):
            return lam.real, d
        rel = abs(lam.imag) / max(abs(lam), 1e-300)
        hist.append(rel)
        if len(hist) > 4 and rel > 0.5 * hist[-5]:  # not converging (no real eigenvalue near): give up
            return None, d
        gi = g.imag.copy()
        inner = np.abs(d) < 1.0 - 1e-12  # correct the components inside the box first (faces kept)
        restricted = bool(np.any(inner) and gi[inner] @ gi[inner] > 1e-6 * (gi @ gi))
        if restricted:
            gi[~inner] = 0.0
        nn = gi @ gi
        if nn <= 1e-300:
            return None, d
        d = d - lam.imag * gi / nn
        scale = np.max(np.abs(d))
        if scale <= 0:
            return None, d
        if restricted:
            d = np.clip(d, -1.0, 1.0)
        else:
            # lambda is homogeneous of degree 1 in d: the condition is on the direction only, so the
            # corrected d is brought back to ||d||_inf = 1 (and lambda with it)
            d = d / scale
            lam = lam / scale
    lam, _ = _eig_sens(M, expand, k, d, lam, count)
    return (lam.real if abs(lam.imag) <= 1e-9 * max(abs(lam), 1e-300) else None), d


def _climb(M, expand, k, d, pick, budget):
    """Largest real eigenvalue reachable from ``d``: onto Im lambda = 0, then ascent along it
    (at most about ``budget`` eigenvalue problems)."""
    lam = np.linalg.eigvals(M * d[expand][None, :])
    order = np.argsort(-np.abs(lam))
    if pick >= lam.size:
        return 0.0, d
    count = [0]
    v, d = _realify(M, expand, k, d, lam[order[pick]], count=count)
    if v is None:
        return 0.0, d
    if v < 0:
        v, d = -v, -d
    step = 0.25
    while count[0] < budget and step > 1e-8:
        lam_c, g = _eig_sens(M, expand, k, d, v, count)
        r, i = g.real.copy(), g.imag.copy()
        # ascent of Re lambda keeping Im lambda = 0 to first order; components on the box's faces
        # that the ascent would push out are held (active set), then the projection is redone
        for _ in range(2):
            ii = i @ i
            p = r - (r @ i / ii) * i if ii > 0 else r.copy()
            held = ((d >= 1.0 - 1e-12) & (p > 0)) | ((d <= -1.0 + 1e-12) & (p < 0))
            r[held], i[held] = 0.0, 0.0
        p[held] = 0.0
        if np.linalg.norm(p) < 1e-14:
            break
        p = p / np.max(np.abs(p))
        vn, dn = _realify(M, expand, k, np.clip(d + step * p, -1.0, 1.0), lam_c, count=count)
        if vn is not None and vn < 0:
            vn, dn = -vn, -dn
        if vn is not None and vn > v * (1 + 1e-12):
            v, d = vn, dn
            step = min(1.0, 2 * step)
        else:
            step *= 0.5
    return float(v), d


def _simplex(d0: np.ndarray, step: float = 0.25) -> np.ndarray:
    """A Nelder-Mead simplex about ``d0`` pointing into the box (vertices sit on its faces)."""
    k = d0.size
    S = np.tile(d0, (k + 1, 1)).astype(float)
    for i in range(k):
        S[i + 1, i] += -step if d0[i] > 0 else step
    return S
