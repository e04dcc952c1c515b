# %% [markdown]
# # The reference spacecraft and its linear model
#
# The built-in scenario (`mbs_jitter/data/reference.toml`, described on
# [the reference case](../reference-case.md)) is a rigid hub with two steerable solar array
# wings, each on its own drive mechanism, and an antenna on a rigid boom. This tutorial loads
# it, builds the spacecraft at a tilt of the arrays, and reads its linear (SDT-style) model:
# mass properties, frequencies with the drives locked and free, and the hub torque to attitude
# transfer of the paper's Fig. 4 at three tilts. The theory is on
# [hybrid models and two-port chains](../theory/hybrid-models.md).
#
# The first run meshes and reduces the appendages' finite-element models (8 to 15 s); later
# runs read them from the cache (`$MBS_JITTER_CACHE_DIR`).

# %%
import numpy as np

from mbs_jitter import linear
from mbs_jitter.scenario import build_spacecraft, load_scenario

scenario = load_scenario()                       # the built-in reference case
sc = build_spacecraft(scenario, tilt_deg=30.0)   # both arrays at 30 deg
summary = linear.summarise(sc)
print("total mass:", round(summary.total_mass_kg, 3), "kg")
print("inertia about the centre of mass (kg m^2):")
print(np.array2string(summary.inertia_com_kg_m2, precision=1, suppress_small=True))

# %% [markdown]
# The flexible frequencies of the whole spacecraft, with the drives locked (the arrays
# cantilevered on the hub) and with them free to turn about their drive axes.

# %%
print("first locked frequencies (Hz):", np.round(summary.frequencies_locked_hz[:6], 4))
print("first free frequencies   (Hz):", np.round(summary.frequencies_free_hz[:6], 4))

# %% [markdown]
# The inverse model is a python-control state-space system with named signals: hub force and
# torque and one motor torque `Cm_<joint>` per drive in; hub accelerations, joint
# accelerations and, for simulation, attitudes and rates out.

# %%
inv = linear.inverse_model(sc)
print("inputs: ", inv.input_labels)
print("outputs:", inv.output_labels[:8], "...")
print("states: ", inv.nstates)

# %% [markdown]
# Fig. 4 of the paper: the singular values of the hub torque to attitude transfer, at array
# tilts of 0, 45 and 90 deg: a rigid double integrator at low frequency, the flexible modes
# above it, whose participation in the hub's axes turns with the wings.

# %%
import matplotlib.pyplot as plt

from mbs_jitter import signals
from mbs_jitter.scenario import build_spacecraft as build

omega = np.logspace(-2, 2, 400) * 2 * np.pi
models = {f"tilt {t:g} deg": linear.inverse_model(build(scenario, tilt_deg=t)) for t in (0.0, 45.0, 90.0)}
sv = linear.singular_value_response(models, list(signals.WRENCH[3:]), signals.ATTITUDE, omega, units="rad/(N m)")
fig, ax = plt.subplots(figsize=(7, 4))
for label, values in sv.singular_values.items():
    ax.loglog(omega / (2 * np.pi), values[:, 0], label=label)
ax.set_xlabel("frequency [Hz]")
ax.set_ylabel("max singular value [rad/(N m)]")
ax.set_title("Hub torque to attitude (Fig. 4)")
ax.grid(True, which="both", alpha=0.3)
ax.legend()
