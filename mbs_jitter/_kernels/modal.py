"""The modal recursion of a linear system driven by a sampled input (numba).

:func:`modal_response` steps ``z_{k+1} = a z_k + vb w_k`` one mode at a time (diagonal modal
form, complex) and writes ``y_k = Re(cv z_k)``: the time-domain path of the disturbance
sources' budget (:func:`mbs_jitter.budget.sources.time_domain.disturbance_responses`).
"""

from __future__ import annotations

from numba import njit

__all__ = ["modal_response"]


@njit(cache=True)
def modal_response(a, vb, cv, w, z, y):  # pragma: no cover - compiled
    """``y[k] = Re(cv z_k)``, ``z_{k+1} = a z_k + vb w_k`` per mode (one of each conjugate pair); returns ``z``."""
    n_t = w.shape[0]
    n = a.shape[0]
    n_in = w.shape[1]
    n_out = cv.shape[0]
    for k in range(n_t):
        for i in range(n_out):
            acc = 0.0
            for j in range(n):
                acc += (cv[i, j] * z[j]).real
            y[k, i] = acc
        for j in range(n):
            q = 0.0 + 0.0j
            for m in range(n_in):
                q += vb[j, m] * w[k, m]
            z[j] = a[j] * z[j] + q
    return z
