"""Robustness verdict of an uncertain closed loop: mu sweep with refined peaks, the smallest
destabilising perturbation, and the worst tilt for stability and for a weighted gain.

- :func:`mu_sweep`: mu bounds over a frequency grid. Upper bound at each point: the fast D-G
  descent (:func:`mbs_jitter.lft.robustness.mu_upper_dg`), then the scalings of the points
  already solved (a certificate costs one eigenvalue problem), then, only where these do not
  reach the target, the D-G LMI (:mod:`mbs_jitter.lft.mu_lmi`). The grid is refined by
  bisection around each local maximum of the upper bound (peaks of lightly damped modes are
  narrow). Where the bound is still above the target, the branch and bound over the parameter box
  (:mod:`mbs_jitter.lft.mu_bnb`) proves it, in frequency order with the partitions carried over,
  the tilts kept in [-1, 1] where :func:`full_range_tilts` allows it. The upper bound is
  guaranteed at the grid points.
- :func:`smallest_destabilising`: a perturbation that puts a pole on the imaginary axis, found
  by scanning directions of the normalised box outwards and bisecting on the crossing; it is
  checked on the system built at those values (the pole's real part at the crossing), and
  gives the lower bound ``mu(j w*) >= 1 / ||delta||_inf`` at the pole's frequency ``w*``.
- :func:`worst_tilt_stability`, :func:`worst_tilt_gain`: over a grid of tilts (every tau
  parameter at ``tan(theta/4)``) and the other parameters, the tilt with the smallest stability
  margin and the one with the largest weighted peak gain, with the parameter values attaining them.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np
import scipy.linalg
from scipy.optimize import minimize

from mbs_jitter.lft import mu_bnb, mu_lmi, mu_power
from mbs_jitter.lft import robustness as rb
from mbs_jitter.lft.lfr import LFRError
from mbs_jitter.lft.uss import UncertainSystem

__all__ = ["AxisCheck", "axis_check", "Destabilising", "smallest_destabilising", "mu_sweep", "WorstTilt", "worst_tilt_stability",
           "worst_tilt_gain", "worst_pointing_case", "pointing_band", "rpe_weight", "tilt_parameters", "tilt_deg_from_tau",
           "full_range_tilts", "pole_on_axis"]


def tilt_parameters(sys: UncertainSystem) -> list[str]:
    """Names of the tilt parameters (``tau`` or ``tau_<joint>``) of ``sys``.

    Parameters
    ----------
    sys : UncertainSystem
        the uncertain system.

    Returns
    -------
    list[str]
        the names.
    """
    return sorted(k for k in sys.parameters if k == "tau" or k.startswith("tau_"))


def tilt_deg_from_tau(tau: float) -> float:
    """The tilt angle theta = 4 atan(tau), deg.

    Parameters
    ----------
    tau : float
        ``tan(theta / 4)``.

    Returns
    -------
    float
        theta, deg.
    """
    return float(np.rad2deg(4.0 * np.arctan(tau)))


def _poles(sys: UncertainSystem, deltas: Mapping[str, float]) -> np.ndarray:
    M = sys.S.evaluate(dict(deltas), normalised=True)
    n = sys.n_states
    return np.linalg.eigvals(M[:n, :n])


def pole_on_axis(sys: UncertainSystem, deltas: Mapping[str, float], omega_rad_s: float, *, rtol: float = 1e-5) -> bool:
    """Whether the system built at ``deltas`` (normalised) has a pole at ``j omega``, to ``rtol`` of
    ``max(1, omega, |pole|)``: the check that a singular point of ``I - M Delta`` found from ``M``'s
    eigenvalues is one of the loop (on a badly scaled ``M`` rounding noise can look like one). A
    perturbation where the LFR cannot be evaluated (``I - a Delta`` singular) counts: it makes
    ``I - M Delta`` singular at every frequency.

    Parameters
    ----------
    sys : UncertainSystem
        the uncertain closed loop.
    deltas : mapping[str, float]
        the normalised perturbation.
    omega_rad_s : float
        the pulsation, rad/s.
    rtol : float, optional
        the relative tolerance.

    Returns
    -------
    bool
        whether the loop has a pole at ``j omega``.
    """
    if not deltas:
        return False
    try:
        p = _poles(sys, deltas)
    except (np.linalg.LinAlgError, LFRError):
        return True  # the LFR itself is singular there (det(I - a Delta) = 0): singular at every frequency
    if p.size == 0 or not np.all(np.isfinite(p)):
        return False
    i = int(np.argmin(np.abs(p - 1j * omega_rad_s)))
    return bool(abs(p[i] - 1j * omega_rad_s) <= rtol * max(1.0, abs(omega_rad_s), abs(p[i])))


def _abscissa(sys: UncertainSystem, deltas: Mapping[str, float]) -> tuple[float, complex]:
    p = _poles(sys, deltas)
    i = int(np.argmax(p.real))
    return float(p.real[i]), complex(p[i])


@dataclass(frozen=True)
class Destabilising:
    """A perturbation on the boundary of stability: a pole on the imaginary axis.

    Attributes
    ----------
    scale : float
        ``||delta||_inf`` of the perturbation (normalised parameters).
    deltas : dict[str, float]
        the normalised parameters.
    values : dict[str, float]
        the physical parameter values.
    pole : complex
        the pole on (within ``pole_real_part`` of) the imaginary axis, rad/s.
    frequency_hz : float
        ``|Im(pole)| / 2 pi``.
    pole_real_part : float
        its real part (the check: ~0).
    stable_inside : bool
        the system at ``(1 - 1e-6) scale`` in the same direction is stable.
    """

    scale: float
    deltas: dict[str, float]
    values: dict[str, float]
    pole: complex
    frequency_hz: float
    pole_real_part: float
    stable_inside: bool


def smallest_destabilising(sys: UncertainSystem, *, fixed: Mapping[str, float] | None = None,
                           max_scale: float = 8.0, n_random: int = 16, seed: int = 0) -> Destabilising | None:
    """The smallest destabilising perturbation found along directions of the box (None: none up to ``max_scale``).

    Parameters
    ----------
    sys : UncertainSystem
        the uncertain closed loop (stable at the centre).
    fixed : mapping[str, float] or None, optional
        normalised values of parameters held fixed (e.g. the tilt); the others are searched.
    max_scale : float, optional
        largest ``||delta||_inf`` searched.
    n_random : int, optional
        random directions besides the vertices (all vertices when at most 6 parameters).
    seed : int, optional
        random generator seed.

    Returns
    -------
    Destabilising or None
        the perturbation and its scale, None when none up to ``max_scale``.
    """
    fixed = dict(fixed or {})
    names = [k for k in sorted(sys.parameters) if k not in fixed]
    k = len(names)
    if k == 0:
        return None
    rng = np.random.default_rng(seed)
    dirs = []
    if k <= 6:
        dirs.extend(np.array(np.meshgrid(*([[-1.0, 1.0]] * k), indexing="ij")).reshape(k, -1).T)
    dirs.extend(rng.uniform(-1, 1, size=(n_random, k)))
    scales = np.geomspace(0.02, max_scale, 48)
    best = None

    def at(d, s):
        vals = dict(fixed)
        vals.update({nm: float(s * d[i]) for i, nm in enumerate(names)})
        return vals

    for d in dirs:
        d = np.asarray(d, float) / max(np.max(np.abs(d)), 1e-300)
        prev = 0.0
        limit = best.scale if best is not None else np.inf
        for s in scales:
            if s >= limit:
                break
            if _abscissa(sys, at(d, s))[0] >= 0:
                lo, hi = prev, s
                for _ in range(50):
                    mid = 0.5 * (lo + hi)
                    if _abscissa(sys, at(d, mid))[0] >= 0:
                        hi = mid
                    else:
                        lo = mid
                re, p = _abscissa(sys, at(d, hi))
                inside = _abscissa(sys, at(d, hi * (1 - 1e-6)))[0] < 0
                dl = at(d, hi)
                best = Destabilising(float(hi), dl, {nm: sys.parameters[nm].from_delta(v) for nm, v in dl.items()},
                                     p, abs(p.imag) / (2 * np.pi), re, inside)
                break
            prev = s
    return best


@dataclass(frozen=True)
class AxisCheck:
    """A lower bound's perturbation built into the system: the pole it puts on the imaginary axis.

    Attributes
    ----------
    mu_lower : float
        the lower bound (``1 / ||delta||_inf``).
    frequency_hz : float
        the frequency of the grid point, Hz.
    deltas : dict[str, float]
        the perturbation, normalised (``||delta||_inf = 1 / mu_lower``; may leave the box).
    values : dict[str, float]
        its physical parameter values.
    pole : complex
        the system's pole nearest ``j w`` at those values, rad/s.
    pole_real_part : float
        its real part, rad/s (the check: ~0).
    pole_frequency_error_hz : float
        ``|Im(pole)| / 2 pi - frequency_hz``.
    """

    mu_lower: float
    frequency_hz: float
    deltas: dict[str, float]
    values: dict[str, float]
    pole: complex
    pole_real_part: float
    pole_frequency_error_hz: float


def axis_check(sys: UncertainSystem, mu: rb.MuResult) -> AxisCheck | None:
    """Build the system at the perturbation of the sweep's largest lower bound and find its pole on the axis.

    None when the sweep carries no perturbation or its lower bound is 0.

    Parameters
    ----------
    sys : UncertainSystem
        the uncertain closed loop of the sweep.
    mu : MuResult
        the sweep.

    Returns
    -------
    AxisCheck or None
        the perturbation, its scale and the pole found on the axis.
    """
    if not mu.lower_deltas or mu.peak_lower <= 0:
        return None
    i = int(np.argmax(mu.lower))
    beta, w = float(mu.lower[i]), float(mu.omega_rad_s[i])
    deltas = {k: v / beta for k, v in mu.lower_deltas[i].items()}
    deltas.update({k: 0.0 for k in sys.parameters if k not in deltas})
    p = _poles(sys, deltas)
    j = int(np.argmin(np.abs(p - 1j * w)))
    values = {k: float(sys.parameters[k].from_delta(v)) for k, v in deltas.items()}
    return AxisCheck(beta, w / (2 * np.pi), deltas, values, complex(p[j]), float(p[j].real),
                     float(abs(p[j].imag) / (2 * np.pi) - w / (2 * np.pi)))


#: the full LMI has 2 sum n_k^2 real unknowns; above this sum a generic SDP solver takes minutes per
#: frequency (the reference loop, sum n_k^2 = 1280: 2 to 12 min per solve on the 2-core reference
#: machine under load), so the sweep keeps the descent's bound and the neighbours' certificates there
LMI_MAX_UNKNOWNS = 400


def _upper_at(M, labels, blocks, cheap_D, certs, target, lmi, solver, budget, max_unknowns):
    """Upper bound at one frequency: descent, certificates of stored scalings, LMI if needed."""
    ub, D = rb.mu_upper_dg(M, labels, D0=cheap_D)
    method = "descent"
    for s in certs:
        c = mu_lmi.dg_certificate(M, s)
        if c < ub:
            ub, method = c, "lmi-neighbour"
    new = None
    if lmi and budget[0] > 0 and (target is None or ub > target) and sum(b.size**2 for b in blocks) <= max_unknowns:
        budget[0] -= 1
        beta = target if target is not None else 0.5 * ub
        s = mu_lmi.dg_lmi_feasible(M, blocks, beta, solver=solver)
        c = mu_lmi.dg_certificate(M, s) if s is not None else np.inf
        if c < ub:
            ub, method, new = c, "lmi", s
        if c > beta * (1 + 1e-3) and budget[0] > 0:  # the target is not proven here: bisect for the bound
            n_more = min(budget[0], 5)
            budget[0] -= n_more
            c2, s2 = mu_lmi.mu_upper_lmi(M, labels, low=beta, high=ub, solver=solver, max_solves=n_more, rtol=0.02)
            if c2 < ub and s2 is not None:
                ub, method, new = c2, "lmi", s2
    return ub, D, method, new


def _lmi_at(M, labels, blocks, ub, target, solver, budget):
    """The LMI at one point: feasibility at the target (or half the bound), then a bisection if not proven.

    Returns (certified bound, scalings) when it improves on ``ub``, else None."""
    budget[0] -= 1
    beta = target if target is not None else 0.5 * ub
    s = mu_lmi.dg_lmi_feasible(M, blocks, beta, solver=solver)
    c = mu_lmi.dg_certificate(M, s) if s is not None else np.inf
    best = (c, s) if c < ub else None
    if c > beta * (1 + 1e-3) and budget[0] > 0:  # the target is not proven here: bisect for the bound
        n_more = min(budget[0], 5)
        budget[0] -= n_more
        c2, s2 = mu_lmi.mu_upper_lmi(M, labels, low=beta, high=min(ub, c), solver=solver, max_solves=n_more,
                                     rtol=0.02)
        if s2 is not None and c2 < (best[0] if best else ub):
            best = (c2, s2)
    return best


def full_range_tilts(sys: UncertainSystem, beta: float, *, n_checks: int = 8, seed: int = 0,
                     rtol: float = 1e-9) -> tuple[list[str], str]:
    """The tilt parameters the branch and bound may keep in [-1, 1] when it proves ``mu <= beta``.

    ``tau = tan(theta / 4)`` and ``-1 / tau`` are the same rotation, so a singular point with
    ``|tau| > 1`` has a twin inside [-1, 1] (:mod:`mbs_jitter.lft.mu_bnb`) when (1) the system's
    matrices are the same at ``tau`` and ``-1 / tau`` (checked here at ``n_checks`` random points of
    the box, to ``rtol`` of the largest entry) and (2) the LFR is well posed on the whole box
    ``||delta||_inf <= 1 / beta``: ``det(I - a Delta) != 0``, proven by the branch and bound on its
    constant feedthrough ``a``. Returns the names and a sentence saying what was checked (empty
    names, and why, when a condition fails or ``beta > 1``).

    Parameters
    ----------
    sys : UncertainSystem
        the uncertain closed loop.
    beta : float
        the bound to prove.
    n_checks : int, optional
        random points of the symmetry check.
    seed : int, optional
        random generator seed.
    rtol : float, optional
        tolerance of the symmetry check, relative to the largest entry.

    Returns
    -------
    names : list[str]
        the tilt parameters kept in [-1, 1].
    note : str
        what was checked.
    """
    taus = tilt_parameters(sys)
    if not taus:
        return [], "no tilt parameter"
    if not beta < 1.0:
        return [], f"the box 1/beta = {1.0 / beta:.3g} is inside [-1, 1]: nothing to cap"
    S = sys.S
    names = list(dict.fromkeys(S.labels))
    rng = np.random.default_rng(seed)
    worst = 0.0
    for k in taus:
        p = sys.parameters[k]
        for _ in range(n_checks):
            d = {nm: float(rng.uniform(-1.0, 1.0) / beta) for nm in names}
            tau = float(rng.uniform(0.05, 1.0) * rng.choice([-1.0, 1.0]))
            d1, d2 = dict(d), dict(d)
            d1[k], d2[k] = p.to_delta(tau), p.to_delta(-1.0 / tau)
            A1, A2 = S.evaluate(d1, normalised=True), S.evaluate(d2, normalised=True)
            worst = max(worst, float(np.max(np.abs(A1 - A2)) / max(np.max(np.abs(A1)), 1e-300)))
    if worst > rtol:
        return [], f"the system at tau and -1/tau differs by {worst:.2g} of its largest entry (above {rtol:g})"
    wp = mu_bnb.mu_bnb(np.asarray(S.a, float), list(S.labels), beta, max_boxes=2000, time_limit_s=120.0)
    if not wp.proven:
        return [], (f"well-posedness of the LFR on the box 1/beta = {1.0 / beta:.3g} not proven "
                    f"({wp.boxes} sub-boxes)")
    return taus, (f"{', '.join(taus)} kept in [-1, 1]: the system at tau and -1/tau agrees to {worst:.1g} "
                  f"({n_checks} random points per tilt), and the LFR is well posed on the box 1/beta = "
                  f"{1.0 / beta:.3g} (det(I - a Delta) != 0 proven by branch and bound, {wp.boxes} sub-boxes)")


def mu_sweep(sys: UncertainSystem, omega_rad_s, *, extra_omega_rad_s=(), target: float | None = None,
             refine_levels: int = 3,
             lmi: bool = True, max_lmi_solves: int = 10, solver: str = "SCS", seed: int = 0,
             lmi_max_unknowns: int = LMI_MAX_UNKNOWNS, bnb_max_boxes: int = 0, bnb_time_s: float | None = None,
             bnb_workers: int = 1, bnb_full_range: bool = True,
             progress: Callable[[str], None] | None = None) -> rb.MuResult:
    """mu bounds of the Delta channel of ``sys`` over ``omega_rad_s``, refined around the peaks.

    Parameters
    ----------
    sys : UncertainSystem
        the uncertain closed loop.
    omega_rad_s : array_like
        initial grid, rad/s (sorted here; 0 allowed). The frequencies of the nominal
        loop's poles with damping below 0.3 inside the grid's range are added (a real-mu peak
        sits where a pole can reach the axis), and ``extra_omega_rad_s``.
    extra_omega_rad_s : sequence[float], optional
        frequencies added to the grid, rad/s (e.g. the frequency of a destabilising
        perturbation's pole on the axis).
    target : float or None, optional
        the bound to prove (e.g. 1.15 x the lower bound's peak): the LMI is solved only where
        the cheaper bounds are above it, at the largest such bound first (the candidate peak), and each
        new certificate is tried at every other point. None: the LMI at the largest bounds while the
        budget allows.
    refine_levels : int, optional
        bisections of the grid around each local maximum of the upper bound.
    lmi : bool, optional
        use the LMI (False: the descent only).
    max_lmi_solves : int, optional
        SDP solves allowed in the whole sweep.
    solver : str, optional
        conic solver for the LMI.
    seed : int, optional
        seed of the lower bound's random search.
    lmi_max_unknowns : int, optional
        the LMI is solved only when ``sum n_k^2`` (half its real unknowns) is at most this.
    bnb_max_boxes : int, optional
        at each point whose bound is still above the target after the descent, the
        certificates and the LMI, the branch and bound over the parameter box
        (:func:`mbs_jitter.lft.mu_bnb.mu_bnb`) tries to prove the target with at most this many
        sub-boxes (0: not run).
    bnb_time_s : float or None, optional
        wall-time limit of the branch and bound at one point, s (None: the box budget only).
        The points are taken in frequency order, each started from the sub-boxes proven at the
        previous one (their scalings tried first).
    bnb_workers : int, optional
        processes for the branch and bound (two chains per segment of the points, from both ends).
    bnb_full_range : bool, optional
        keep the tilts in [-1, 1] in the branch and bound where :func:`full_range_tilts`
        shows it is allowed.
    progress : callable or None, optional
        called with a short message after each stage.

    Returns
    -------
    MuResult
        the bounds over the refined grid.
    """
    say = progress or (lambda m: None)
    nd = sys.S.order
    lmi_size = sum(b.size**2 for b in mu_lmi.block_indices(sys.S.labels))
    labels = list(sys.S.labels)
    blocks = mu_lmi.block_indices(labels)
    solver = mu_lmi.available_solver(solver) if lmi else solver
    budget = [int(max_lmi_solves)]
    pts: dict[float, tuple[float, float, str]] = {}
    certs: list[mu_lmi.DGScalings] = []
    state = {"D": None}

    timing = {"response_s": 0.0, "upper_s": 0.0, "lower_s": 0.0}
    lower_at: dict[float, dict[str, float]] = {}

    def evaluate(w: float) -> None:
        t0 = time.perf_counter()
        M = sys.delta_channel_response(w)[:nd, :nd]
        t1 = time.perf_counter()
        ub, D, method, _ = _upper_at(M, labels, blocks, state["D"], certs, target, False, solver, budget,
                                       lmi_max_unknowns)
        t2 = time.perf_counter()
        state["D"] = D
        mats[float(w)] = M
        # lower bound: power iteration started from the nearest frequency's vectors (continuation)
        near = min(vecs, key=lambda v: abs(v - w)) if vecs else None
        pl = mu_power.mu_lower_power(M, labels, start=vecs[near][:2] if near is not None else None,
                                     seed=seed + len(pts), n_random=0, max_vertex_starts=0, maxfev=30, picks=(0,),
                                     extra_starts=[vecs[near][2]] if near is not None else ())
        vecs[float(w)] = (pl.x, pl.y, np.array(list(pl.deltas.values())))
        t3 = time.perf_counter()
        timing["response_s"] += t1 - t0
        timing["upper_s"] += t2 - t1
        timing["lower_s"] += t3 - t2
        beta_lo = pl.beta
        if beta_lo > 0 and not pole_on_axis(sys, {k: v / beta_lo for k, v in pl.deltas.items()}, w):
            beta_lo = 0.0  # rounding noise of a badly scaled M, not a pole at jw: no lower bound here
            rejected[0] += 1
        lower_at[float(w)] = pl.deltas if beta_lo > 0 else {}
        pts[float(w)] = (ub, min(beta_lo, ub), method)

    vecs: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    mats: dict[float, np.ndarray] = {}
    rejected = [0]
    solved: set[float] = set()
    use_lmi = lmi and lmi_size <= lmi_max_unknowns

    def lmi_phase() -> None:
        """The LMI at the candidate peaks: the point of largest bound above the target first; each new
        certificate is then tried at every point still above the target."""
        t0 = time.perf_counter()
        while use_lmi and budget[0] > 0:
            open_ = [w for w in pts if w not in solved and (target is None or pts[w][0] > target)]
            if not open_:
                break
            w = max(open_, key=lambda v: pts[v][0])
            solved.add(w)
            ub, lo, method = pts[w]
            new = _lmi_at(mats[w], labels, blocks, ub, target, solver, budget)
            if new is None:
                continue
            c, sc = new
            pts[w] = (c, min(lo, c), "lmi")
            certs.append(sc)
            for v in pts:
                if v != w and (target is None or pts[v][0] > target):
                    cv = mu_lmi.dg_certificate(mats[v], sc)
                    if cv < pts[v][0]:
                        pts[v] = (cv, min(pts[v][1], cv), "lmi-neighbour" if pts[v][2] != "lmi" else "lmi")
        timing["lmi_s"] = timing.get("lmi_s", 0.0) + time.perf_counter() - t0

    grid = np.atleast_1d(np.asarray(omega_rad_s, float))
    p = _poles(sys, {})
    wn = np.abs(p)
    light = (np.abs(p.imag) > 0) & (-p.real < 0.3 * np.maximum(wn, 1e-300))
    cand = np.concatenate([np.abs(p.imag[light]), np.atleast_1d(np.asarray(extra_omega_rad_s, float))])
    pos = grid[grid > 0]
    if pos.size:
        cand = cand[(cand >= pos.min()) & (cand <= grid.max())]
    for w in np.sort(np.unique(np.concatenate([grid, cand]))):
        evaluate(w)
    say(f"mu on {len(pts)} frequencies")
    n0 = len(pts)
    for _ in range(int(refine_levels)):
        ws = np.array(sorted(pts))
        up = np.array([pts[w][0] for w in ws])
        peak = up.max()
        new_w = []
        for i in range(ws.size):
            left = up[i - 1] if i > 0 else -np.inf
            right = up[i + 1] if i + 1 < ws.size else -np.inf
            if up[i] >= left and up[i] >= right and up[i] >= 0.3 * peak:
                for j in (i - 1, i + 1):
                    if 0 <= j < ws.size:
                        a, b = sorted((ws[i], ws[j]))
                        new_w.append(np.sqrt(a * b) if a > 0 else 0.5 * b)
        new_w = [w for w in new_w if w not in pts]
        if not new_w:
            break
        for w in sorted(new_w):
            evaluate(w)
    say(f"mu grid refined around the peaks: {len(pts) - n0} points added")
    if use_lmi:
        lmi_phase()
        # the LMI moved the bound: bisect once more around its local maxima (stored scalings tried there)
        ws = np.array(sorted(pts))
        up = np.array([pts[w][0] for w in ws])
        new_w = []
        for i in range(ws.size):
            if (i == 0 or up[i] >= up[i - 1]) and (i + 1 == ws.size or up[i] >= up[i + 1]):
                for j in (i - 1, i + 1):
                    if 0 <= j < ws.size:
                        a, b = sorted((ws[i], ws[j]))
                        new_w.append(np.sqrt(a * b) if a > 0 else 0.5 * b)
        for w in sorted(set(new_w) - set(pts)):
            evaluate(w)
        lmi_phase()
        say(f"LMI at the candidate peaks: {len(solved)} points, {sum(pts[w][2] == 'lmi-neighbour' for w in pts)} "
            "proven by another point's scalings")
    bnb_stats: dict[str, float] = {}
    bnb_note = ""
    if bnb_max_boxes > 0:
        t0 = time.perf_counter()
        goal = target if target is not None else (1.15 * max(v[1] for v in pts.values()) or None)
        todo = sorted(w for w in pts if goal is not None and pts[w][0] > goal)
        full, full_note = (full_range_tilts(sys, goal) if bnb_full_range and goal is not None and todo
                           else ([], "not tried"))
        say(f"branch and bound at {len(todo)} points; tilts: {full_note}")
        res = mu_bnb.bnb_chains([mats[w] for w in todo], labels, goal, workers=bnb_workers, max_boxes=bnb_max_boxes,
                                time_limit_s=bnb_time_s, full_range=tuple(full)) if todo else []
        n_proven, n_boxes, n_open, n_reused, per = 0, 0, 0, 0, []
        more = dict.fromkeys(("merged", "inherited", "repaired", "descents"), 0)
        for w, r in zip(todo, res):
            n_boxes += r.boxes
            n_reused += r.reused
            for key in more:
                more[key] += getattr(r, key)
            per.append(r.seconds)
            ub, lo, method = pts[w]
            if r.proven:
                n_proven += 1
                pts[w] = (goal, min(lo, goal), "bnb")
            else:
                n_open += 1
                if r.lower > lo and r.lower_deltas is not None and pole_on_axis(sys, r.lower_deltas, w):
                    # a singular point, checked on the system (a pole at jw): a lower bound at w
                    pts[w] = (ub, min(r.lower, ub), method)
                    lower_at[w] = {k: v * r.lower for k, v in r.lower_deltas.items()}
        bnb_stats = {"target": float(goal) if goal is not None else float("nan"), "points_tried": float(len(todo)),
                     "points_proven": float(n_proven), "points_not_proven": float(n_open), "boxes": float(n_boxes),
                     "max_boxes_per_point": float(bnb_max_boxes), "boxes_reused": float(n_reused),
                     "boxes_merged": float(more["merged"]), "boxes_inherited": float(more["inherited"]),
                     "boxes_repaired": float(more["repaired"]), "descents": float(more["descents"]),
                     "mean_s_per_point": float(np.mean(per)) if per else 0.0,
                     "max_s_per_point": float(np.max(per)) if per else 0.0, "workers": float(bnb_workers),
                     "tilts_kept_in_unit_range": float(len(full))}
        bnb_note = full_note
        timing["bnb_s"] = time.perf_counter() - t0
        say(f"branch and bound: {n_proven} of {len(todo)} points proven at {goal:.4g}, {n_boxes} boxes"
            if goal is not None else "branch and bound: no target (no lower bound)")
    ws = np.array(sorted(pts))
    methods = [pts[w][2] for w in ws]
    lmi_used = use_lmi
    notes = (
        "upper bound: D-G scalings of each repeated real scalar (full Hermitian blocks; Fan, Tits and Doyle 1991), "
        + (f"by a descent, then the LMI solved with cvxpy/{solver} at the candidate peaks (the largest bound above "
           "the target first, each new scalings tried at every other point), each value recomputed from its "
           "scalings (a certificate)" if lmi_used else
           f"by the descent only: the LMI has {2 * lmi_size} real unknowns here (above {2 * lmi_max_unknowns}, "
           "minutes per frequency with a generic SDP solver)")
        + ("; then, where still above the target, branch and bound over the parameter box (Newlin and Young 1997), "
           f"each sub-box proven by its own D-G bound below 1: {int(bnb_stats.get('points_proven', 0))} of "
           f"{int(bnb_stats.get('points_tried', 0))} points proven at {bnb_stats.get('target', float('nan')):.4g} with "
           f"at most {bnb_max_boxes} sub-boxes each ({int(bnb_stats.get('boxes', 0))} in all, "
           f"{int(bnb_stats.get('boxes_reused', 0))} proven by the previous point's scalings); tilts: {bnb_note}"
           if bnb_max_boxes > 0 else "")
        + "; guaranteed at the grid points",
        f"grid: {n0} points refined by bisection around each local maximum ({len(ws)} in all); "
        f"{sum(m == 'lmi' for m in methods)} LMI solves, {sum(m == 'lmi-neighbour' for m in methods)} points "
        "proven by a neighbour's scalings",
        "lower bound per point: power iteration with a complex regularisation decreased to 0, continued from the "
        "nearest frequency, then a local search on the real parameters; each value is a real eigenvalue of M Delta "
        "with Delta in the unit box (a perturbation 1/value that puts a pole at that frequency), kept only when the "
        f"system built there has that pole ({rejected[0]} rejected as rounding noise)",
    )
    return rb.MuResult(ws, np.array([pts[w][0] for w in ws]), np.array([pts[w][1] for w in ws]),
                       sys.repetitions(), notes, methods=tuple(methods), initial_points=n0,
                       solver=solver if lmi_used else "none (descent)",
                       lower_deltas=tuple(lower_at[w] for w in ws), timing=dict(timing), bnb=dict(bnb_stats))


@dataclass(frozen=True)
class WorstTilt:
    """The worst tilt of a criterion over the parameter box.

    Attributes
    ----------
    criterion : str
        ``"stability margin"`` (smallest) or the weighted gain's name (largest).
    worst_tilt_deg : float
        the tilt theta = 4 atan(tau), deg.
    value : float
        the criterion there (margin: ``||delta||_inf`` of the smallest destabilising
        perturbation, inf if none up to the search's limit; gain: its unit).
    frequency_hz : float or None
        frequency of the pole on the axis / of the gain's peak, Hz.
    values : dict[str, float]
        physical parameter values attaining it.
    tilts_deg : tuple of float
        the tilts searched, deg.
    per_tilt : tuple of float
        the criterion at each of them.
    unit : str
        the criterion's unit.
    """

    criterion: str
    worst_tilt_deg: float
    value: float
    frequency_hz: float | None
    values: dict[str, float]
    tilts_deg: tuple[float, ...]
    per_tilt: tuple[float, ...]
    unit: str


def _tilt_deltas(sys, taus: Sequence[str], tilt_deg: float) -> dict[str, float]:
    tau = float(np.tan(np.deg2rad(tilt_deg) / 4.0))
    return {k: sys.parameters[k].to_delta(tau) for k in taus}


def worst_tilt_stability(sys: UncertainSystem, tilts_deg: Sequence[float], *, max_scale: float = 8.0,
                         seed: int = 0) -> WorstTilt:
    """Smallest stability margin over the tilts (every tilt parameter at each tilt, the others searched).

    Ties of the margin (e.g. when no tilt destabilises) are broken by the largest real part of
    the poles over the vertices of the other parameters (the least damped loop).

    Parameters
    ----------
    sys : UncertainSystem
        the uncertain closed loop.
    tilts_deg : sequence[float]
        the tilts, deg.
    max_scale : float, optional
        search limit of the destabilising perturbation, ``||delta||_inf``.
    seed : int, optional
        random generator seed.

    Returns
    -------
    WorstTilt
        the tilt of the smallest margin.
    """
    taus = tilt_parameters(sys)
    others = [k for k in sorted(sys.parameters) if k not in taus]
    per, best, key_best = [], None, None
    verts = (np.array(np.meshgrid(*([[-1.0, 1.0]] * len(others)), indexing="ij")).reshape(len(others), -1).T
             if 0 < len(others) <= 6 else np.zeros((1, len(others))))
    for t in tilts_deg:
        fixed = _tilt_deltas(sys, taus, t)
        d = smallest_destabilising(sys, fixed=fixed, max_scale=max_scale, n_random=4, seed=seed)
        k = d.scale if d is not None else np.inf
        absc, arg = -np.inf, fixed
        for v in verts:
            vals = dict(fixed)
            vals.update({nm: float(v[i]) for i, nm in enumerate(others)})
            a = _abscissa(sys, vals)[0]
            if a > absc:
                absc, arg = a, vals
        per.append(k)
        key = (k, -absc)
        if key_best is None or key < key_best:
            key_best = key
            deltas = d.deltas if d is not None else arg
            best = (float(t), k, d.frequency_hz if d is not None else None,
                    {nm: sys.parameters[nm].from_delta(v) for nm, v in deltas.items()})
    t, k, f, vals = best
    return WorstTilt("stability margin", t, float(k), f, vals, tuple(float(x) for x in tilts_deg),
                     tuple(float(x) for x in per), "normalised ||delta||_inf")


def _weighted_peak(sys: UncertainSystem, deltas, ins, outs, w, weight, resonant: bool = False) -> tuple[float, float]:
    """``max_w weight(w) sigma_max(G(jw))`` and its w; ``resonant``: the largest interior local maximum
    (a resonance), the global maximum when there is none. ``weight``: a function of w, or its values on ``w``."""
    w0 = np.asarray(w, float)
    w = w0
    S = sys.S.evaluate(dict(deltas), normalised=True)
    n = sys.n_states
    ii = [n + sys.inputs.index(u) for u in ins]
    oo = [n + sys.outputs.index(y) for y in outs]
    A, B, C, D = S[:n, :n], S[:n, ii], S[oo, :n], S[np.ix_(oo, ii)]
    # modal form (the closed loop's poles are simple): G(jw) = sum_i r_i / (jw - lambda_i) + D
    lam, V = np.linalg.eig(A)
    CV, VB = C @ V, np.linalg.solve(V, B)
    # a lightly damped resonance is narrower than the grid's step: its pole's frequency is added
    wd = np.abs(lam.imag)
    w = np.unique(np.concatenate([w, wd[(wd >= w.min()) & (wd <= w.max())]]))
    weight = weight(w) if callable(weight) else np.interp(w, w0, weight)
    G = np.einsum("pn,wn,nm->wpm", CV, 1.0 / (1j * w[:, None] - lam[None, :]), VB) + D[None]
    sv = np.linalg.svd(G, compute_uv=False)[:, 0] if G.shape[1] * G.shape[2] > 1 else np.abs(G[:, 0, 0])
    sv = sv * weight
    i = int(np.argmax(sv))
    if resonant and sv.size > 2:
        peaks = np.flatnonzero((sv[1:-1] > sv[:-2]) & (sv[1:-1] >= sv[2:])) + 1
        if peaks.size:
            i = int(peaks[np.argmax(sv[peaks])])
    return float(sv[i]), float(w[i])


def worst_tilt_gain(sys: UncertainSystem, inputs: Sequence[str], outputs: Sequence[str], omega_rad_s,
                    tilts_deg: Sequence[float], *, weight: Callable[[np.ndarray], np.ndarray] | None = None,
                    name: str = "gain", unit: str = "", refine: bool = True, resonant: bool = False) -> WorstTilt:
    """Largest weighted peak gain ``max_w |W(jw)| sigma_max(G(jw))`` over the tilts and the other parameters.

    At each tilt the other parameters take the vertices of their box and its centre; from the
    worst point a bounded local search over every parameter (tilt included) refines it, and the
    peak's frequency is refined on a local grid.

    Parameters
    ----------
    sys : UncertainSystem
        the uncertain system.
    inputs, outputs : sequence[str]
        the channel.
    omega_rad_s : array_like
        frequency grid of the peak search, rad/s.
    tilts_deg : sequence[float]
        the tilts of the grid, deg.
    weight : callable or None, optional
        ``|W(j w)|`` as a function of w (default 1).
    name, unit : str, optional
        the criterion's name and unit, for the result.
    refine : bool, optional
        run the local search.
    resonant : bool, optional
        take the largest resonance (interior local maximum) instead of the global maximum.

    Returns
    -------
    WorstTilt
        the worst tilt, its parameters and its gain.
    """
    w = np.asarray(omega_rad_s, float)
    wt = np.ones_like if weight is None else weight
    taus = tilt_parameters(sys)
    others = [k for k in sorted(sys.parameters) if k not in taus]
    pts = [np.zeros(len(others))]
    if 0 < len(others) <= 4:
        pts.extend(np.array(np.meshgrid(*([[-1.0, 1.0]] * len(others)), indexing="ij")).reshape(len(others), -1).T)
    per, best = [], (-np.inf, None, None)
    for t in tilts_deg:
        fixed = _tilt_deltas(sys, taus, t)
        gt = -np.inf
        for v in pts:
            vals = dict(fixed)
            vals.update({nm: float(v[i]) for i, nm in enumerate(others)})
            g, wk = _weighted_peak(sys, vals, inputs, outputs, w, wt, resonant)
            gt = max(gt, g)
            if g > best[0]:
                best = (g, vals, wk)
        per.append(gt)
    g, vals, wk = best
    names = sorted(sys.parameters)
    if refine and names:
        x0 = np.array([vals[nm] for nm in names])

        def f(x):
            return -_weighted_peak(sys, dict(zip(names, np.clip(x, -1, 1))), inputs, outputs, w, wt, resonant)[0]

        res = minimize(f, x0, method="Nelder-Mead", options={"maxfev": 40, "xatol": 1e-4, "fatol": 1e-6 * abs(g)})
        if -res.fun > g:
            vals = dict(zip(names, np.clip(res.x, -1, 1).astype(float)))
            g, wk = _weighted_peak(sys, vals, inputs, outputs, w, wt, resonant)
    # the peak between grid points: a local grid about the best frequency
    i = int(np.argmin(np.abs(w - wk)))
    lo, hi = w[max(i - 1, 0)], w[min(i + 1, w.size - 1)]
    wl = np.linspace(lo, hi, 41)
    gl, wkl = _weighted_peak(sys, vals, inputs, outputs, wl, wt)  # within one step of the peak
    if gl > g:
        g, wk = gl, wkl
    tau_val = sys.parameters[taus[0]].from_delta(vals[taus[0]]) if taus else 0.0
    return WorstTilt(name, tilt_deg_from_tau(tau_val), float(g), wk / (2 * np.pi),
                     {nm: float(sys.parameters[nm].from_delta(v)) for nm, v in vals.items()},
                     tuple(float(x) for x in tilts_deg), tuple(float(x) for x in per), unit)


def rpe_weight(window_s: float) -> Callable[[np.ndarray], np.ndarray]:
    """``|W_RPE(j w)|`` of the rational RPE filter of window ``window_s``, s (:func:`mbs_jitter.pointing.rational_weight`).

    Parameters
    ----------
    window_s : float
        the RPE window, s.

    Returns
    -------
    callable
        w (rad/s, array) -> ``|W_RPE(j w)|``.
    """
    from mbs_jitter.pointing import rational_weight

    return lambda w: np.sqrt(rational_weight("RPE", w, window_s))


def pointing_band(sys: UncertainSystem, *, f_max_hz: float = 100.0, n: int = 300) -> np.ndarray:
    """Frequency grid of the pointing gain, rad/s: from half the nominal loop's lowest flexible frequency to ``f_max_hz``.

    Below the flexible modes the drive torque -> attitude gain is the rigid body's ``1/(J w^2)``
    and ``|W_RPE(jw)| ~ w dt / sqrt(12)``: their product grows as ``1/w`` towards low frequency
    whatever the tilt and the parameters, so a peak taken there would say nothing of them. The
    flexible frequency is the smallest ``|Im p|`` of the nominal poles with damping below 0.3
    (0.1 Hz when there is none).

    Parameters
    ----------
    sys : UncertainSystem
        the uncertain closed loop.
    f_max_hz : float, optional
        the top of the grid, Hz.
    n : int, optional
        the number of points.

    Returns
    -------
    ndarray, shape (n,)
        the grid, rad/s.
    """
    p = _poles(sys, {})
    light = (np.abs(p.imag) > 0) & (-p.real < 0.3 * np.abs(p))
    f1 = float(np.min(np.abs(p.imag[light])) / (2 * np.pi)) if np.any(light) else 0.2
    f_lo = min(0.5 * f1, 0.5 * f_max_hz)
    return np.logspace(np.log10(2 * np.pi * f_lo), np.log10(2 * np.pi * f_max_hz), n)


def worst_pointing_case(sys: UncertainSystem, torque_input: str, window_s: float, *, output: str = "att_y",
                        omega_rad_s=None, n_tilts: int = 13) -> rb.WorstCaseGain:
    """The worst case of the pointing-relevant gain: drive torque -> line of sight weighted by the RPE filter.

    :func:`worst_tilt_gain` over ``n_tilts`` tilts in [-180, 180] deg and the other parameters, on
    :func:`pointing_band` by default, its largest resonance; returned as a :class:`~mbs_jitter.lft.robustness.WorstCaseGain`
    (gain in rad/(N m) weighted by ``|W_RPE|``, the nominal's weighted gain beside it).

    Parameters
    ----------
    sys : UncertainSystem
        the uncertain closed loop.
    torque_input : str
        the drive torque input.
    window_s : float
        the RPE window, s.
    output : str, optional
        the line-of-sight output.
    omega_rad_s : array_like or None, optional
        the frequency grid, rad/s (None: :func:`pointing_band`).
    n_tilts : int, optional
        the number of tilts.

    Returns
    -------
    WorstCaseGain
        the worst weighted gain and the nominal's.
    """
    w = pointing_band(sys) if omega_rad_s is None else np.asarray(omega_rad_s, float)
    wt = rpe_weight(window_s)
    worst = worst_tilt_gain(sys, [torque_input], [output], w, np.linspace(-180.0, 180.0, n_tilts), weight=wt,
                            name=f"RPE-weighted gain {torque_input} -> {output}", unit="rad/(N m)", resonant=True)
    nominal = _weighted_peak(sys, {}, [torque_input], [output], w, wt, True)[0]
    return rb.WorstCaseGain(worst.value, worst.frequency_hz, dict(worst.values), nominal, (torque_input,), (output,))
