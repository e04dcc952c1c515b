"""Compiled fixed-step kernels of the mirror package (plain floats and arrays, no other imports)."""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["dlsim_kernel", "fsm_loop_kernel", "sampled_loop_kernel"]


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


@njit(cache=True)
def sampled_loop_kernel(ad, b_volt, c_theta, jitter, kp, ki, dt, frame_steps, exposure_steps, delay_steps, i_on,
                        optical_gain, command_gain):
    """Mirror loop on one axis with the sampled camera, at the fine step ``dt``.

    Mirror state ``x`` discretised with a zero-order hold of the voltage at ``dt``. At fine
    step ``i``::

        theta = c_theta . x ;  los[i] = jitter[i] + optical_gain * theta
        Q[i] = Q[i-1] + dt (los[i-1] + los[i]) / 2          (trapezoidal integral of the LOS)
        i % frame_steps == 0: frame y = (Q[i] - Q[i - exposure_steps]) / (exposure_steps dt)
            (before ``exposure_steps`` samples exist: the mean over the samples so far)
        a frame taken at i - delay_steps arrives: if i >= i_on, err = -y,
            v = command_gain (kp err + ki integ), integ += frame_steps dt err
        x <- ad x + b_volt v          (v held until the next arrival)

    Returns
    -------
    los (n,), theta (n,), volt (n,), measured (n,): the frame value arriving at step ``i``
    (NaN at steps where none arrives).
    """
    n = jitter.shape[0]
    ns = ad.shape[0]
    x = np.zeros(ns)
    xn = np.zeros(ns)
    los = np.empty(n)
    theta = np.empty(n)
    volt = np.empty(n)
    measured = np.full(n, np.nan)
    nq = exposure_steps + 1
    qbuf = np.zeros(nq)
    nb = delay_steps + 1
    ybuf = np.zeros(nb)
    yflag = np.zeros(nb, dtype=np.bool_)
    t_frame = frame_steps * dt
    t_exp = exposure_steps * dt
    integ = 0.0
    q = 0.0
    prev = 0.0
    v = 0.0
    for i in range(n):
        th = 0.0
        for j in range(ns):
            th += c_theta[j] * x[j]
        e = jitter[i] + optical_gain * th
        los[i] = e
        theta[i] = th
        if i > 0:
            q += 0.5 * dt * (prev + e)
        prev = e
        qbuf[i % nq] = q
        slot = i % nb
        if i % frame_steps == 0:
            if i >= exposure_steps:
                y = (q - qbuf[(i - exposure_steps) % nq]) / t_exp
            elif i > 0:
                y = q / (i * dt)
            else:
                y = e
            ybuf[slot] = y
            yflag[slot] = True
        else:
            yflag[slot] = False
        src = (i - delay_steps) % nb
        if i >= delay_steps and yflag[src]:
            y = ybuf[src]
            measured[i] = y
            if i >= i_on:
                err = -y
                v = command_gain * (kp * err + ki * integ)
                integ += t_frame * err
        volt[i] = v
        for r in range(ns):
            acc = b_volt[r] * v
            for j in range(ns):
                acc += ad[r, j] * x[j]
            xn[r] = acc
        for r in range(ns):
            x[r] = xn[r]
    return los, theta, volt, measured
