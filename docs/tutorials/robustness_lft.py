# %% [markdown]
# # Robustness with the LFT and mu
#
# The linear model holds at one tilt; the LFT holds at all of them and over the scenario's
# uncertain parameters (`[uncertainty]`: here a +-20 % scale of the south wing's frequencies),
# with the tilt entering as `tau = tan(theta/4)` ([the LFT](../theory/lft.md)). This page
# builds the LFT of the reference case and checks it against the direct model at several tilts
# and frequency scales: each evaluation of the LFT must give the same frequency response as the
# spacecraft built directly at those values.
#
# **Short and full form.** Building and checking the LFT takes seconds, in both forms. The mu
# analysis of the PD attitude loop takes minutes on this machine even in its lightest form (the
# D-G descent only, no LMI, no branch and bound: about 10 min on 2 shared cores), so it runs in
# the full form only (`make docs`); the short form (`make test`) stops after the check.

# %%
import numpy as np

from mbs_jitter import linear, signals
from mbs_jitter.lft.spacecraft_lft import spacecraft_lft
from mbs_jitter.scenario import build_spacecraft, load_scenario

scenario = load_scenario()
L = spacecraft_lft(build_spacecraft(scenario), scenario.uncertainty)
print("parameters:", {name: (p.lower, p.upper) for name, p in L.parameters.items()})
print("repetitions before/after reduction:", L.repetitions_before, "->", L.repetitions_after)
print("states:", L.system.evaluate().nstates)

# %% [markdown]
# The check: the acceleration-level responses of the LFT evaluated at `(tau, scale)` and of the
# direct model built at the same values, on 1e-3 .. 1e3 rad/s, their largest difference relative
# to each channel's scale (as `mbs_jitter.lft.study.max_eval_error` measures it).

# %%
w = np.logspace(-3, 3, 61)
acc = list(signals.MOTION) + [signals.joint_accel(j.name) for j in L.spacecraft.joints]
print(f"{'tilt [deg]':>10} {'tau':>9} {'freq. scale':>11} {'rel. difference':>16}")
for tilt_deg, scale in [(-150.0, 0.8), (-90.0, 1.0), (0.0, 1.2), (45.0, 0.9), (120.0, 1.1)]:
    tau = np.tan(np.radians(tilt_deg) / 4)
    values = {"tau": tau, "array_frequency": scale}
    g_lft = linear.frequency_response(L.system.evaluate(values), w, outputs=acc)
    g_dir = linear.frequency_response(L.direct_inverse_model(values, positions=False), w, outputs=acc)
    row = np.max(np.abs(g_dir), axis=(0, 2))
    col = np.max(np.abs(g_dir), axis=(0, 1))
    sc = np.sqrt(np.outer(row, col))
    sc[sc == 0] = 1.0
    print(f"{tilt_deg:>10g} {tau:>9.4f} {scale:>11g} {np.max(np.abs(g_lft - g_dir) / sc[None]):>16.2e}")

# %% [markdown]
# The robust stability of the PD attitude loop over the box (full form only): the peak of the
# upper and lower bounds of mu over frequency, the guaranteed margin and the smallest
# destabilising perturbation found. The upper bound here is the D-G descent's alone, valid but
# loose; `mbs-jitter lft` with its defaults adds the LMI and the branch and bound over the box
# that tighten it (minutes per frequency point, `mbs_jitter/lft/README.md`).

# %%
if QUICK:
    print("short form: the mu analysis is run by `make docs` (about 10 min), not here")
else:
    from mbs_jitter.jobs.lft import LftOptions, run_lft

    report = run_lft(scenario, LftOptions(n_freq=20, refine_levels=1, max_lmi_solves=0, bnb_boxes=0, n_tilts=5,
                                          time_domain=False))
    d = report.study.to_dict()
    m = d["robust_stability_margin"]
    print(f"mu upper bound peak {d['mu_peak_upper']:.4g} at {d['mu_peak_freq_hz']:.4g} Hz "
          f"({d['mu_upper_method']}); lower bound peak {d['mu_peak_lower']:.4g}")
    print(f"guaranteed margin {m['guaranteed']:.4g}, destabilising perturbation found at "
          f"||delta||_inf = {m['destabilising_found']:.4g} (searched to {m['searched_to']:g}); "
          f"robustly stable on the box: {m['robustly_stable_on_box']}")
