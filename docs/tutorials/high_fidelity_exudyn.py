# %% [markdown]
# # High fidelity in Exudyn against the linear model
#
# The verification model of the project is the same spacecraft as a nonlinear multibody system
# in Exudyn: a rigid hub, the appendages as floating-frame (FFRF) bodies on revolute joints, the
# drive mechanism in co-simulation ([the Exudyn model](../theory/exudyn.md)). Linearised at rest,
# it must give the linear (SDT/LFT) model's frequencies and responses: two independent
# derivations of the same physics. Here the FFRF bodies are fed the linear model's own modal
# data (`bodies="hybrid"`), so the comparison checks the assembly and the joints.
#
# **Short and full form.** The short form (`make test`) compares at two tilts, without a
# nonlinear run; the full form (`make docs`) compares at four tilts and adds the 200 s nonlinear
# run of `mbs-jitter hifi`, its line of sight through the pointing metrics.

# %%
from mbs_jitter.jobs.hifi import HifiOptions, run_hifi
from mbs_jitter.scenario import load_scenario

if QUICK:
    options = HifiOptions(duration_s=0.0, compare_tilts_deg=(0.0, 60.0))
else:
    options = HifiOptions(duration_s=200.0, compare_tilts_deg=(0.0, 30.0, 60.0, 90.0))
result = run_hifi(load_scenario(), options)
out = result.to_dict()
print(f"{'tilt [deg]':>10} {'first Exudyn [Hz]':>18} {'first linear [Hz]':>18} {'max rel. freq. diff.':>21} "
      f"{'max rel. FRF diff.':>19}")
for row in out["comparison"]:
    print(f"{row['tilt_deg']:>10g} {row['freq_hz_exudyn'][0]:>18.6f} {row['freq_hz_lft'][0]:>18.6f} "
          f"{row['max_rel_freq_err']:>21.2e} {row['max_rel_frf_err']:>19.2e}")
if out["ape_max_rad"] is not None:
    # the largest over the axes, the nonlinear run against the linear budget's case
    print(f"nonlinear run: APE max {out['ape_max_rad']:.4g} rad (budget {out['ape_max_rad_budget']:.4g} rad, "
          f"relative difference {out['ape_rel_diff_budget']:.3g})")
    print(f"               RPE max {out['rpe_max_rad']:.4g} rad (budget {out['rpe_max_rad_budget']:.4g} rad, "
          f"relative difference {out['rpe_rel_diff_budget']:.3g})")

# %% [markdown]
# The flexible frequencies of both models at each tilt: the points lie on each other.

# %%
import matplotlib.pyplot as plt

fig, ax = plt.subplots(figsize=(7, 4))
for row in out["comparison"]:
    n = range(1, len(row["freq_hz_lft"]) + 1)
    ax.plot(n, row["freq_hz_lft"], "o", mfc="none", ms=9, label=f"linear, tilt {row['tilt_deg']:g} deg")
    ax.plot(n, row["freq_hz_exudyn"], "x", label=f"Exudyn, tilt {row['tilt_deg']:g} deg")
ax.set_yscale("log")
ax.set_xlabel("mode")
ax.set_ylabel("frequency [Hz]")
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=7, ncol=2)
