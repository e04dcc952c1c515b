"""Continuous-time transfer-function estimation: SRIVC from sampled data, and from frequency responses.

Model (``p`` the derivative operator, ``n`` poles, ``m <= n`` zeros)::

    y(t) = B(p) / A(p) u(t - tau) + e(t),   A = p^n + a_1 p^(n-1) + ... + a_n,
                                            B = b_0 p^m + ... + b_m

Time domain: the simplified refined instrumental-variable method (SRIVC; Young & Jakeman
1980; Garnier, Wang & Young, "Direct identification of continuous-time models from sampled
data", 2008). A least-squares fit on state-variable-filtered data (prefilter
``1 / (p + lambda)^n``) initialises it; each iteration filters the data by ``1 / A_hat(p)``,
builds the instrument from the noise-free model output ``x_hat = B_hat / A_hat u`` and
solves the IV normal equations. Parameter covariance ``sigma^2 [sum phi_hat phi_hat^T]^-1``
(Young 2011, "Recursive estimation and time-series analysis", ch. 8), with phi_hat the
filtered instrument vector and sigma^2 the variance of ``y - x_hat``.

The continuous filters run on the samples by exact discretisation: zero-order hold of
the input (a DAC-held excitation) or first-order hold, and first-order hold of the
measured output. Time is normalised by the prefilter cut-off internally (the
coefficients of a kHz system span many decades). Data are assumed to start from rest.

Frequency domain: Sanathanan-Koerner iterations (linearised, weighted by ``1/|A_prev|``)
followed by a nonlinear least-squares refinement on the relative error, with the
covariance from the Jacobian.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import least_squares, minimize_scalar
from scipy.signal import cont2discrete

from mbs_io import freeze_fields
from mbs_jitter.errors import InputError
from mbs_jitter._kernels.fsm import dlsim_kernel
from mbs_jitter.fsm.model import FsmParameters

__all__ = [
    "IdentificationError",
    "TfEstimate",
    "srivc",
    "tf_from_frequency_response",
    "fsm_parameters_from_estimate",
    "FsmParameterEstimate",
]


class IdentificationError(InputError):
    """Bad identification input (names the argument and its allowed values) or a failed estimate."""


@dataclass(frozen=True)
class TfEstimate:
    """An estimated continuous-time transfer function with its uncertainty.

    Attributes
    ----------
    num : ndarray, shape (m + 1,)
        numerator b_0 .. b_m, highest power first (units of output/input s^(m-n)).
    den : ndarray, shape (n + 1,)
        monic denominator 1, a_1 .. a_n, highest power first.
    num_std, den_std : ndarray
        standard deviations of the coefficients (den_std[0] = 0).
    covariance : ndarray, shape (n + m + 1, n + m + 1)
        covariance of (a_1..a_n, b_0..b_m).
    delay_s : float
        input delay, s (estimated or given).
    fit_percent : float
        100 (1 - ||y - y_hat|| / ||y - mean y||), time or frequency data.
    noise_variance : float
        variance of the residual (output units squared).
    method : str
        ``"SRIVC"`` or ``"SK + nonlinear LS (frequency response)"``.
    iterations : int
        iterations of the method.
    converged : bool
        whether the iterations met their tolerance.
    intersample : str
        input intersample behaviour assumed (``"zoh"``, ``"foh"``, or ``"n/a"``).
    """

    num: np.ndarray
    den: np.ndarray
    num_std: np.ndarray
    den_std: np.ndarray
    covariance: np.ndarray
    delay_s: float
    fit_percent: float
    noise_variance: float
    method: str
    iterations: int
    converged: bool
    intersample: str

    def __post_init__(self) -> None:
        freeze_fields(self, ("num", "den", "num_std", "den_std", "covariance"))

    @property
    def n_poles(self) -> int:
        """Number of poles."""
        return self.den.size - 1

    @property
    def n_zeros(self) -> int:
        """Number of zeros."""
        return self.num.size - 1

    def transfer_function(self) -> control.TransferFunction:
        """The estimate (without its delay) as a python-control transfer function (input ``u``, output ``y``).

        Returns
        -------
        control.TransferFunction
            ``num / den``.
        """
        return control.tf(self.num, self.den, inputs="u", outputs="y", name="estimate")

    def poles(self) -> np.ndarray:
        """Poles, rad/s.

        Returns
        -------
        ndarray, shape (n,)
            the roots of ``den``, complex.
        """
        return np.roots(self.den)

    def frequency_response(self, omega_rad_s) -> np.ndarray:
        """Complex response with the delay at ``omega_rad_s``.

        Parameters
        ----------
        omega_rad_s : array_like
            the frequencies, rad/s.

        Returns
        -------
        ndarray
            ``num(j w) / den(j w) e^{-j w delay_s}``, the shape of ``omega_rad_s``.
        """
        s = 1j * np.asarray(omega_rad_s, dtype=float)
        return np.polyval(self.num, s) / np.polyval(self.den, s) * np.exp(-s * self.delay_s)

    def to_dict(self) -> dict:
        """Plain-dict view (JSON-ready).

        Returns
        -------
        dict
            the fields by name (arrays as lists) and ``poles_rad_s`` as (real, imaginary) pairs.
        """
        return {
            "num": self.num.tolist(),
            "den": self.den.tolist(),
            "num_std": self.num_std.tolist(),
            "den_std": self.den_std.tolist(),
            "delay_s": self.delay_s,
            "fit_percent": self.fit_percent,
            "noise_variance": self.noise_variance,
            "method": self.method,
            "iterations": self.iterations,
            "converged": self.converged,
            "intersample": self.intersample,
            "poles_rad_s": [[float(p.real), float(p.imag)] for p in self.poles()],
        }


# ----------------------------------------------------------------------------- helpers


def _check_orders(n_poles: int, n_zeros: int) -> None:
    if not isinstance(n_poles, (int, np.integer)) or n_poles < 1 or n_poles > 10:
        raise IdentificationError(f"n_poles must be an integer in [1, 10], got {n_poles!r}")
    if not isinstance(n_zeros, (int, np.integer)) or n_zeros < 0 or n_zeros > n_poles:
        raise IdentificationError(f"n_zeros must be an integer in [0, n_poles = {n_poles}], got {n_zeros!r}")


def _stabilise(a: np.ndarray) -> np.ndarray:
    """Monic polynomial with the unstable roots reflected into the left half-plane."""
    r = np.roots(np.concatenate([[1.0], a]))
    r = np.where(r.real > 0, -r.real + 1j * r.imag, r)
    r = np.where(np.abs(r.real) < 1e-9, r - 1e-6, r)
    return np.real(np.poly(r))[1:]


def _filter_bank(a: np.ndarray, x: np.ndarray, dt: float, method: str) -> np.ndarray:
    """p^k / A(p) x for k = 0..n on the samples; ``a`` = (a_1..a_n) of a monic stable A; (N, n+1)."""
    n = a.size
    amat = np.zeros((n, n))
    amat[:-1, 1:] = np.eye(n - 1)
    amat[-1, :] = -a[::-1]
    bmat = np.zeros((n, 1))
    bmat[-1, 0] = 1.0
    ad, bd, cd, dd, _ = cont2discrete((amat, bmat, np.eye(n), np.zeros((n, 1))), dt, method=method)
    states = dlsim_kernel(
        np.ascontiguousarray(ad), np.ascontiguousarray(bd), np.ascontiguousarray(cd), np.ascontiguousarray(dd), x[:, None]
    )
    top = x - states @ a[::-1]
    return np.column_stack([states, top])


def _shift(u: np.ndarray, delay_steps: float) -> np.ndarray:
    """u(t - delay) on the samples (linear interpolation, zero before the start)."""
    if delay_steps == 0:
        return u
    idx = np.arange(u.size) - delay_steps
    return np.interp(idx, np.arange(u.size), u, left=0.0, right=u[-1])


def _regressors(fy: np.ndarray, fu: np.ndarray, n: int, m: int) -> np.ndarray:
    cols = [-fy[:, n - i] for i in range(1, n + 1)] + [fu[:, m - j] for j in range(m + 1)]
    return np.column_stack(cols)


def _fit_percent(y: np.ndarray, yhat: np.ndarray) -> float:
    den = np.linalg.norm(y - np.mean(y))
    return float(100.0 * (1.0 - np.linalg.norm(y - yhat) / den)) if den > 0 else float("nan")


def _srivc_core(u, y, dt_n, n, m, u_method, max_iter, tol):
    """SRIVC in normalised time; returns theta, covariance, x_hat, iterations, converged."""
    # least-squares initialisation with the state-variable filter 1 / (p + 1)^n (lambda = 1 normalised)
    a_svf = np.real(np.poly(-np.ones(n)))[1:]
    fy = _filter_bank(a_svf, y, dt_n, "foh")
    fu = _filter_bank(a_svf, u, dt_n, u_method)
    phi = _regressors(fy, fu, n, m)
    theta, *_ = np.linalg.lstsq(phi, fy[:, n], rcond=None)
    converged = False
    it = 0
    for it in range(1, max_iter + 1):
        a = _stabilise(theta[:n])
        b = theta[n:]
        fu = _filter_bank(a, u, dt_n, u_method)
        xhat = fu[:, m::-1] @ b if m > 0 else fu[:, 0] * b[0]
        fy = _filter_bank(a, y, dt_n, "foh")
        fx = _filter_bank(a, xhat, dt_n, "foh")
        phi = _regressors(fy, fu, n, m)
        zeta = _regressors(fx, fu, n, m)
        new, *_ = np.linalg.lstsq(zeta.T @ phi, zeta.T @ fy[:, n], rcond=None)
        change = np.linalg.norm(new - theta) / max(np.linalg.norm(new), 1e-300)
        theta = new
        if change < tol:
            converged = True
            break
    a = _stabilise(theta[:n])
    b = theta[n:]
    fu = _filter_bank(a, u, dt_n, u_method)
    xhat = fu[:, m::-1] @ b if m > 0 else fu[:, 0] * b[0]
    fx = _filter_bank(a, xhat, dt_n, "foh")
    zeta = _regressors(fx, fu, n, m)
    sigma2 = float(np.var(y - xhat))
    cov = sigma2 * np.linalg.pinv(zeta.T @ zeta)
    return np.concatenate([a, b]), cov, xhat, it, converged


def _denormalise(theta, cov, n, m, w_s):
    scale = np.concatenate([w_s ** np.arange(1, n + 1), w_s ** (n + np.arange(m + 1) - m)])
    return theta * scale, cov * np.outer(scale, scale)


def srivc(
    t_s,
    u,
    y,
    n_poles: int,
    n_zeros: int,
    *,
    delay_s: float = 0.0,
    estimate_delay: bool = False,
    max_delay_s: float | None = None,
    intersample: str = "zoh",
    svf_cutoff_rad_s: float | None = None,
    max_iter: int = 40,
    tol: float = 1e-9,
) -> TfEstimate:
    """Estimate ``B(s)/A(s) e^{-s tau}`` from uniformly sampled input/output data by SRIVC.

    Parameters
    ----------
    t_s : array_like, shape (N,)
        uniformly increasing sample times, s.
    u : array_like, shape (N,)
        input samples (e.g. volts).
    y : array_like, shape (N,)
        output samples (e.g. rad).
    n_poles, n_zeros : int
        model orders (0 <= n_zeros <= n_poles <= 10).
    delay_s : float, optional
        known input delay, s (used as the start value when ``estimate_delay``).
    estimate_delay : bool, optional
        estimate the delay in [0, max_delay_s] by minimising the output-error variance.
    max_delay_s : float or None, optional
        upper bound of the delay search, s (default 20 samples).
    intersample : str, optional
        input behaviour between samples: ``"zoh"`` (held, default) or ``"foh"`` (linear).
    svf_cutoff_rad_s : float or None, optional
        cut-off lambda of the initialisation filter and time scale, rad/s
        (default 2 pi f_s / 10; choose it above the system's bandwidth).
    max_iter, tol : int and float, optional
        iteration limit and relative parameter-change tolerance.

    Returns
    -------
    TfEstimate
        the estimate, its coefficients' standard deviations and fit.

    Raises
    ------
    IdentificationError
        For bad shapes or orders, non-uniform time, too few samples or non-finite data.
    """
    _check_orders(n_poles, n_zeros)
    t = np.asarray(t_s, dtype=float)
    uu = np.asarray(u, dtype=float)
    yy = np.asarray(y, dtype=float)
    if t.ndim != 1 or uu.shape != t.shape or yy.shape != t.shape:
        raise IdentificationError(f"t_s, u and y must be 1-D of one length; got {t.shape}, {uu.shape}, {yy.shape}")
    if t.size < 10 * (n_poles + n_zeros + 1):
        raise IdentificationError(f"too few samples ({t.size}) for {n_poles} poles and {n_zeros} zeros")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(uu)) and np.all(np.isfinite(yy))):
        raise IdentificationError("t_s, u and y must be finite")
    steps = np.diff(t)
    dt = float(steps.mean())
    if dt <= 0 or np.max(np.abs(steps - dt)) > 1e-6 * dt:
        raise IdentificationError("t_s must be uniformly increasing (SRIVC filters at a fixed step)")
    if intersample not in ("zoh", "foh"):
        raise IdentificationError(f"intersample must be 'zoh' or 'foh', got {intersample!r}")
    if not np.isfinite(delay_s) or delay_s < 0:
        raise IdentificationError(f"delay_s must be finite and >= 0, got {delay_s!r}")
    w_s = 2.0 * np.pi / dt / 10.0 if svf_cutoff_rad_s is None else float(svf_cutoff_rad_s)
    if not np.isfinite(w_s) or w_s <= 0:
        raise IdentificationError(f"svf_cutoff_rad_s must be finite and > 0, got {svf_cutoff_rad_s!r}")
    if np.std(uu) == 0:
        raise IdentificationError("the input u is constant: nothing to identify")
    if np.std(yy) == 0:
        raise IdentificationError("the output y is constant: nothing to identify (a sensor not connected?)")
    dt_n = dt * w_s

    def run(delay: float):
        return _srivc_core(_shift(uu, delay / dt), yy, dt_n, n_poles, n_zeros, intersample, max_iter, tol)

    delay = float(delay_s)
    if estimate_delay:
        dmax = 20 * dt if max_delay_s is None else float(max_delay_s)
        if not np.isfinite(dmax) or dmax <= 0:
            raise IdentificationError(f"max_delay_s must be finite and > 0, got {max_delay_s!r}")
        grid = np.linspace(0.0, dmax, 11)
        costs = [float(np.var(yy - run(d)[2])) for d in grid]
        i = int(np.argmin(costs))
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        res = minimize_scalar(lambda d: float(np.var(yy - run(d)[2])), bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-3 * dt})
        delay = float(res.x) if res.fun <= costs[i] else float(grid[i])
    theta_n, cov_n, xhat, iters, converged = run(delay)
    theta, cov = _denormalise(theta_n, cov_n, n_poles, n_zeros, w_s)
    std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    return TfEstimate(
        num=theta[n_poles:],
        den=np.concatenate([[1.0], theta[:n_poles]]),
        num_std=std[n_poles:],
        den_std=np.concatenate([[0.0], std[:n_poles]]),
        covariance=cov,
        delay_s=delay,
        fit_percent=_fit_percent(yy, xhat),
        noise_variance=float(np.var(yy - xhat)),
        method="SRIVC",
        iterations=iters,
        converged=converged,
        intersample=intersample,
    )


def tf_from_frequency_response(
    omega_rad_s,
    response,
    n_poles: int,
    n_zeros: int,
    *,
    delay_s: float = 0.0,
    weights=None,
    sk_iterations: int = 20,
) -> TfEstimate:
    """Estimate ``B(s)/A(s)`` from frequency-response data ``H(j omega)`` (known delay removed first).

    Parameters
    ----------
    omega_rad_s : array_like, shape (nf,)
        distinct positive frequencies, rad/s.
    response : array_like, shape (nf,)
        complex response H(j omega).
    n_poles, n_zeros : int
        model orders.
    delay_s : float, optional
        known delay, s: the fit is made on ``H e^{+j omega tau}``.
    weights : array_like, shape (nf,), optional
        positive weights of the relative error (default 1).
    sk_iterations : int, optional
        Sanathanan-Koerner iterations before the nonlinear refinement.

    Returns
    -------
    TfEstimate
        ``fit_percent`` on the complex response; covariance from the Jacobian of the weighted
        relative error, scaled by its residual variance.
    """
    _check_orders(n_poles, n_zeros)
    w = np.asarray(omega_rad_s, dtype=float)
    h = np.asarray(response, dtype=complex)
    if w.ndim != 1 or h.shape != w.shape or w.size < n_poles + n_zeros + 2:
        raise IdentificationError(
            f"omega_rad_s and response must be 1-D of one length >= {n_poles + n_zeros + 2}; got {w.shape}, {h.shape}"
        )
    if np.any(w <= 0) or not np.all(np.isfinite(w)) or not np.all(np.isfinite(h)) or np.unique(w).size != w.size:
        raise IdentificationError("omega_rad_s must be distinct, finite and > 0; response finite")
    if np.any(h == 0):
        raise IdentificationError("response must be non-zero (the fit is on the relative error)")
    wt = np.ones_like(w) if weights is None else np.asarray(weights, dtype=float)
    if wt.shape != w.shape or np.any(wt <= 0) or not np.all(np.isfinite(wt)):
        raise IdentificationError("weights must be finite, > 0 and of the shape of omega_rad_s")
    n, m = n_poles, n_zeros
    h0 = h * np.exp(1j * w * delay_s)
    w_s = float(np.sqrt(w.min() * w.max()))
    s = 1j * w / w_s
    # SK: minimise |(A H - B) / A_prev| / |H| (relative), linear in (a, b) for monic A
    a = np.zeros(n)
    a_prev = np.ones_like(s)
    for _ in range(sk_iterations):
        wk = wt / (np.abs(a_prev) * np.abs(h0))
        cols = [h0 * s ** (n - i) for i in range(1, n + 1)] + [-(s ** (m - j)) for j in range(m + 1)]
        mat = np.column_stack(cols) * wk[:, None]
        rhs = -h0 * s**n * wk
        sol, *_ = np.linalg.lstsq(np.vstack([mat.real, mat.imag]), np.concatenate([rhs.real, rhs.imag]), rcond=None)
        a = sol[:n]
        a_prev = np.polyval(np.concatenate([[1.0], a]), s)
    theta0 = sol

    def resid(th):
        g = np.polyval(th[n:], s) / np.polyval(np.concatenate([[1.0], th[:n]]), s)
        r = (h0 - g) / h0 * wt
        return np.concatenate([r.real, r.imag])

    res = least_squares(resid, theta0, method="lm", xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=2000)
    jac = res.jac
    dof = max(2 * w.size - theta0.size, 1)
    s2 = float(res.fun @ res.fun) / dof
    cov_n = s2 * np.linalg.pinv(jac.T @ jac)
    theta, cov = _denormalise(res.x, cov_n, n, m, w_s)
    std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    g = np.polyval(theta[n:], 1j * w) / np.polyval(np.concatenate([[1.0], theta[:n]]), 1j * w)
    fit = float(100.0 * (1.0 - np.linalg.norm(h0 - g) / np.linalg.norm(h0 - h0.mean())))
    return TfEstimate(
        num=theta[n:],
        den=np.concatenate([[1.0], theta[:n]]),
        num_std=std[n:],
        den_std=np.concatenate([[0.0], std[:n]]),
        covariance=cov,
        delay_s=float(delay_s),
        fit_percent=fit,
        noise_variance=s2,
        method="SK + nonlinear LS (frequency response)",
        iterations=int(sk_iterations + res.nfev),
        converged=bool(res.success),
        intersample="n/a",
    )


@dataclass(frozen=True)
class FsmParameterEstimate:
    """Mirror parameters of Eq. (15) from a 3-pole, 0-zero estimate, with standard deviations.

    Attributes
    ----------
    parameters : FsmParameters
        the estimated :class:`FsmParameters`.
    std : tuple[tuple[str, float], ...]
        standard deviations, keyed as the fields (``g_pz_rad_per_V``, ``tau_amp_s``,
        ``zeta_pz``, ``omega_pz_rad_s``), by the delta method from the coefficient covariance.
    estimate : TfEstimate
        the underlying transfer-function estimate.
    """

    parameters: FsmParameters
    std: tuple[tuple[str, float], ...]
    estimate: TfEstimate

    def std_of(self, name: str) -> float:
        """Standard deviation of parameter ``name``.

        Parameters
        ----------
        name : str
            a field of :class:`FsmParameters` (``g_pz_rad_per_V``, ``tau_amp_s``, ``zeta_pz``,
            ``omega_pz_rad_s``).

        Returns
        -------
        float
            its standard deviation.
        """
        return dict(self.std)[name]

    def to_dict(self) -> dict:
        """Plain-dict view (JSON-ready).

        Returns
        -------
        dict
            ``parameters`` and ``std`` (name -> standard deviation).
        """
        return {"parameters": self.parameters.to_dict(), "std": dict(self.std)}


_FSM_NAMES = ("g_pz_rad_per_V", "tau_amp_s", "zeta_pz", "omega_pz_rad_s")


def _physical(theta: np.ndarray) -> np.ndarray:
    a1, a2, a3, b0 = theta
    r = np.roots([1.0, a1, a2, a3])
    cplx = r[np.abs(r.imag) > 1e-12 * np.abs(r)]
    real = r[np.abs(r.imag) <= 1e-12 * np.abs(r)]
    if cplx.size != 2 or real.size != 1:
        raise IdentificationError(
            f"the estimate has no real pole and complex pair (poles {r}); it is not of the form of Eq. (15)"
        )
    w = float(np.abs(cplx[0]))
    return np.array([b0 / a3, -1.0 / float(real[0].real), float(-cplx[0].real) / w, w])


def fsm_parameters_from_estimate(estimate: TfEstimate, source: str = "identified (SRIVC)") -> FsmParameterEstimate:
    """Map a 3-pole, 0-zero estimate to (G_pz, tau_Amp, zeta_pz, w_pz) of Eq. (15), with std.

    Parameters
    ----------
    estimate : TfEstimate
        a 3-pole, 0-zero estimate.
    source : str, optional
        the ``source`` of the parameters.

    Returns
    -------
    FsmParameterEstimate
        the parameters and their standard deviations (linearised about the estimate).

    Raises
    ------
    IdentificationError
        An estimate of other orders, or poles that are not one real and a complex pair.
    """
    if estimate.n_poles != 3 or estimate.n_zeros != 0:
        raise IdentificationError(
            f"Eq. (15) needs 3 poles and 0 zeros, the estimate has {estimate.n_poles} and {estimate.n_zeros}"
        )
    theta = np.concatenate([estimate.den[1:], estimate.num])
    p = _physical(theta)
    jac = np.zeros((4, 4))
    for k in range(4):
        h = 1e-6 * abs(theta[k])
        tp, tm = theta.copy(), theta.copy()
        tp[k] += h
        tm[k] -= h
        jac[:, k] = (_physical(tp) - _physical(tm)) / (2 * h)
    cov = jac @ estimate.covariance @ jac.T
    std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    params = FsmParameters(
        g_pz_rad_per_V=p[0], tau_amp_s=p[1], zeta_pz=p[2], omega_pz_rad_s=p[3], source=source
    )
    return FsmParameterEstimate(parameters=params, std=tuple(zip(_FSM_NAMES, (float(x) for x in std))), estimate=estimate)
