# %% [markdown]
# # The jitter budget and micro-stepping (Fig. 13)
#
# The solar array drive mechanism (SADM) turns each wing by a stepper motor through a gearbox;
# its micro-stepping ratio `mu` sets the torque ripple that excites the flexible modes and, from
# them, the pointing error of the line of sight. The budget simulates the closed loop (the
# discretised structure, the drives' compiled co-simulation, the attitude control) per case
# (`mu`, `N_red`) and compares the APE and RPE of the line-of-sight axes with the requirements
# (paper Sections 3 and 4.2; the metrics are on [pointing metrics](../pointing-metrics.md), the
# drive's equations on [the drive mechanism](../theory/sadm.md)).
#
# **Durations.** The paper's cases simulate 1000 s (100 s of settling). That is the full form
# of this page (`make docs`); the short form (`MBS_JITTER_DOCS_QUICK=1`, `make test`) runs two
# micro-step ratios for 20 s after 5 s of settling, so its figures show the trend, not the
# paper's values.

# %%
from mbs_jitter.jobs.budget import BudgetOptions, run_budget
from mbs_jitter.scenario import load_scenario

if QUICK:
    options = BudgetOptions(mu=(4, 64), n_red=(180.0,), duration_s=20.0, settle_s=5.0, workers=1)
else:
    options = BudgetOptions(n_red=(180.0,), workers=2)   # the reference case's [budget] sweep, 1000 s each
result = run_budget(load_scenario(), options)
req = result.requirements
print(f"requirements: APE {req.ape_rad:.3g} rad, RPE {req.rpe_rad:.3g} rad on the axes {req.axes}")
print(f"duration {result.duration_s:g} s, settling {result.settle_s:g} s, RPE window {result.window_s:g} s, "
      f"convention {result.convention!r}")
print(f"{'mu':>4} {'N_red':>6} {'APE y [rad]':>12} {'RPE y [rad]':>12} {'APE ok':>7} {'RPE ok':>7}")
for c in result.cases:
    print(f"{c.mu:>4} {c.n_red:>6g} {c.ape_max_rad['y']:>12.3e} {c.rpe_max_rad['y']:>12.3e} {c.ape_ok!s:>7} "
          f"{c.rpe_ok!s:>7}")

# %% [markdown]
# Fig. 13: the APE and RPE maxima against the micro-step ratio, with the requirements. A finer
# micro-step makes a smoother torque; the numbers above are this build's run.

# %%
from mbs_jitter.budget.plots import figure13

show(figure13(result.cases, req.ape_rad, req.rpe_rad, n_red=180.0))
