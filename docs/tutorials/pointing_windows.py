# %% [markdown]
# # What each window convention sees
#
# The relative pointing error RPE(t) = e(t) - MPE(t) compares the error with its mean over a
# window of length Delta t; the standard does not fix where that window sits around t, so
# `mbs_jitter.pointing` computes four conventions (the definitions and the frequency weights
# are on [pointing error metrics](../pointing-metrics.md)). This tutorial draws the windows each
# convention uses at one instant, runs the four on one error history, and checks the centred
# one against its closed form.

# %%
import numpy as np
from matplotlib.figure import Figure

from mbs_jitter.pointing import CONVENTIONS, metric_histories, pointing_metrics

window_s, dt = 0.1, 1e-3
t = np.arange(0.0, 4.0 + dt / 2, dt)
f_hz, amplitude = 3.0, 1e-6                     # a 3 Hz line of 1 urad: omega Delta t = 1.88
trend = 2e-6 * (t - t[0])                       # a slow drift of 2 urad/s
e = amplitude * np.sin(2 * np.pi * f_hz * t) + trend
settle_s = 0.5
print("conventions:", ", ".join(CONVENTIONS))

# %% [markdown]
# At the instant t0 = 1.23 s: `centred` averages over the window centred on t0, `trailing`
# over the window that ends at t0, `disjoint` over the one window of the grid laid from the
# end of the settling that holds t0, and `all` over every placement that holds t0 (a few of
# them drawn); its RPE at t0 is the worst of those.

# %%
t0 = 1.23
spans = {
    "centred": [(t0 - window_s / 2, t0 + window_s / 2)],
    "trailing": [(t0 - window_s, t0)],
    "disjoint": [(settle_s + np.floor((t0 - settle_s) / window_s) * window_s,
                  settle_s + np.floor((t0 - settle_s) / window_s) * window_s + window_s)],
    "all": [(t0 - window_s + s, t0 + s) for s in np.linspace(0.0, window_s, 5)],
}
fig = Figure(figsize=(8, 5))
axes = fig.subplots(len(spans), 1, sharex=True)
view = (t > t0 - 0.25) & (t < t0 + 0.25)
for ax, (name, windows) in zip(axes, spans.items()):
    ax.plot(t[view], 1e6 * e[view], color="0.3")
    for a, b in windows:
        ax.axvspan(a, b, alpha=0.15 if name == "all" else 0.3)
        inside = (t >= a - dt / 2) & (t <= b + dt / 2)
        ax.hlines(1e6 * e[inside].mean(), a, b, color="C3")
    ax.axvline(t0, color="k", lw=0.8)
    ax.set_ylabel(f"{name}\n[urad]")
axes[-1].set_xlabel("time [s]")
fig.suptitle("the windows at t0 = 1.23 s (shaded) and their means (red)")
show(fig)

# %% [markdown]
# The four RPE histories of that error after the settling, and their maxima. `all` bounds the
# others (the window and the settling time are whole numbers of steps). `centred` keeps the
# window's mean in phase with the line and cancels the drift; `trailing` lags the mean by half
# a window, and a `disjoint` window fixed on its grid lags it as much at its end, so both see a
# far larger RPE of the same 3 Hz line, plus half a window's drift.

# %%
fig = Figure(figsize=(8, 3.5))
ax = fig.subplots()
for name in CONVENTIONS:
    h = metric_histories(t, e, window_s=window_s, settle_s=settle_s, convention=name, axes=("y",))
    ax.plot(h.t_s, 1e6 * h.rpe_rad[:, 0], label=name, lw=0.9)
    m = pointing_metrics(t, e, window_s=window_s, settle_s=settle_s, convention=name, axes=("y",))
    print(f"{name:9s} RPE max {1e9 * m.rpe.max_rad()['y']:8.1f} nrad")
ax.set_xlim(1.0, 1.6)
ax.set_xlabel("time [s]")
ax.set_ylabel("RPE [urad]")
ax.legend(ncol=4, fontsize=8)
show(fig)

# %% [markdown]
# The closed form: a centred window's mean of A sin(omega t) is A sinc(x / 2) sin(omega t),
# with x = omega Delta t and sinc(u) = sin(u) / u, so the centred RPE of the line alone has the
# amplitude A |1 - sinc(x / 2)|. The tool's figure on the sampled record (a window of 101
# samples) against it:

# %%
line = amplitude * np.sin(2 * np.pi * f_hz * t)
m = pointing_metrics(t, line, window_s=window_s, settle_s=settle_s, convention="centred", axes=("y",))
x = 2 * np.pi * f_hz * window_s
closed = amplitude * abs(1 - np.sin(x / 2) / (x / 2))
print(f"centred RPE max: tool {1e9 * m.rpe.max_rad()['y']:.2f} nrad, closed form {1e9 * closed:.2f} nrad")
assert abs(m.rpe.max_rad()["y"] - closed) < 0.01 * closed

# %% [markdown]
# The trailing window's mean of the line lags by half a window: A sinc(x / 2) sin(omega t - x / 2),
# so its RPE has the amplitude A |1 - sinc(x / 2) exp(-i x / 2)|; the drift adds a constant
# offset of its slope times Delta t / 2, which the line's peaks reach.

# %%
trailing = pointing_metrics(t, e, window_s=window_s, settle_s=settle_s, convention="trailing", axes=("y",))
lag = amplitude * abs(1 - np.sin(x / 2) / (x / 2) * np.exp(-0.5j * x)) + 2e-6 * window_s / 2
print(f"trailing RPE max: tool {1e9 * trailing.rpe.max_rad()['y']:.1f} nrad, closed form {1e9 * lag:.1f} nrad")
assert abs(trailing.rpe.max_rad()["y"] - lag) < 0.01 * lag
