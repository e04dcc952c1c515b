"""Compiled fixed-step kernels of the mirror package (plain floats and arrays, no other imports)."""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["dlsim_kernel", "fsm_loop_kernel"]


@njit(cache=True)
def dlsim_kernel(ad, bd, cd, dd, u):
    """Discrete state-space response from rest.

    ``x[k+1] = ad x[k] + bd u[k]``, ``y[k] = cd x[k] + dd u[k]``, ``x[0] = 0``.

    Parameters
    ----------
    ad : (ns, ns), bd : (ns, m), cd : (p, ns), dd : (p, m) float arrays.
    u : (n, m) input samples.

    Returns
    -------
    (n, p) output samples.
    """
    n = u.shape[0]
    ns = ad.shape[0]
    p = cd.shape[0]
    m = u.shape[1]
    x = np.zeros(ns)
    xn = np.zeros(ns)
    y = np.empty((n, p))
    for k in range(n):
        for i in range(p):
            acc = 0.0
            for j in range(ns):
                acc += cd[i, j] * x[j]
            for j in range(m):
                acc += dd[i, j] * u[k, j]
            y[k, i] = acc
        for i in range(ns):
            acc = 0.0
            for j in range(ns):
                acc += ad[i, j] * x[j]
            for j in range(m):
                acc += bd[i, j] * u[k, j]
            xn[i] = acc
        for i in range(ns):
            x[i] = xn[i]
    return y


@njit(cache=True)
def fsm_loop_kernel(ad, b_jit, b_volt, c_theta, c_ccd, jitter, kp, ki, dt, delay_steps, i_on, optical_gain, command_gain):
    """Mirror loop on one axis at a fixed step ``dt`` (the loop rate).

    Plant state ``x`` (mirror and camera filter), discretised with a zero-order hold
    on both inputs (jitter, rad, and mirror voltage, V). At step ``k``::

        theta = c_theta . x ;  los[k] = jitter[k] + optical_gain * theta
        camera output c_ccd . x enters a delay line of ``delay_steps`` samples
        for k >= i_on: err = -(delayed camera output); u = kp err + ki integral; v = command_gain u
        x <- ad x + b_jit jitter[k] + b_volt v

    Returns
    -------
    los (n,), theta (n,), volt (n,)
    """
    n = jitter.shape[0]
    ns = ad.shape[0]
    x = np.zeros(ns)
    xn = np.zeros(ns)
    los = np.empty(n)
    theta = np.empty(n)
    volt = np.empty(n)
    nb = delay_steps + 1
    buf = np.zeros(nb)
    integ = 0.0
    for k in range(n):
        th = 0.0
        yc = 0.0
        for j in range(ns):
            th += c_theta[j] * x[j]
            yc += c_ccd[j] * x[j]
        los[k] = jitter[k] + optical_gain * th
        theta[k] = th
        buf[k % nb] = yc
        meas = buf[(k - delay_steps) % nb] if k >= delay_steps else 0.0
        v = 0.0
        if k >= i_on:
            err = -meas
            v = command_gain * (kp * err + ki * integ)
            integ += dt * err
        volt[k] = v
        for i in range(ns):
            acc = b_jit[i] * jitter[k] + b_volt[i] * v
            for j in range(ns):
                acc += ad[i, j] * x[j]
            xn[i] = acc
        for i in range(ns):
            x[i] = xn[i]
    return los, theta, volt
