# %% [markdown]
# # Co-design of the drive
#
# The paper's stated purpose for its models is co-design: choosing the motor's pole pairs, the
# micro-step ratio, the phase current and the holding torque for their effect on the line of
# sight. `mbs-jitter design` searches that space (with the gearbox's reduction and stiffness, and
# optionally the mirror) for the cheapest drive that meets the pointing requirement over the
# scenario's `[uncertainty]` box: each evaluation is the frequency-domain screen of the drive's
# lines, robust over samples of the box; the best candidates are then verified in the time
# domain on the scenario file written for them, and only a verified design is recommended.
#
# **Short and full form.** The short form (`make test`) runs a search of 8 evaluations on three
# micro-step ratios and the phase current, one uncertainty sample, and verifies nothing; the full form (`make docs`) runs 60
# evaluations on the default space and verifies the best design of the two smallest ratios in
# 120 s time-domain runs (after 60 s), with one campaign sample each: a few minutes here. The
# default command (`mbs-jitter design`: 200 evaluations, 1000 s verification runs) is measured in
# the package README.

# %% [markdown]
# ## What a design costs: power and torque margin
#
# The drive's electrical power is the copper loss of both phases of both motors: the micro-step
# references keep `i_A^2 + i_B^2 = I_peak^2` at every step, so it is `n_wings R I_peak^2` (plus
# the tiny mechanical power of the friction). The SADM kernel's own electrical input gives the
# same; here on a 2 s run of the switched driver:

# %%
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.design.drive import drive_power_W, torque_margin
from mbs_jitter.sadm.simulate import simulate_rigid

cfg = SadmConfig(duration_s=2.0)
run = simulate_rigid(cfg)
k0 = run.time_s.size // 2
span = run.time_s[-1] - run.time_s[k0]
kernel_W = sum((e[-1] - e[k0]) / span for e in (run.signal("electrical_in_J", wing=w) for w in range(cfg.n_wings)))
print(f"closed form {drive_power_W(cfg):.3f} W, kernel's electrical input {kernel_W:.3f} W")
tm = torque_margin(cfg)
print(f"torque: available {tm.available_N_m:.4f} N m, required {tm.required_N_m:.4f} N m "
      f"(ECSS factors), margin of safety {tm.margin:.2f}")

# %% [markdown]
# Lowering the current saves power with its square, but the torque margin falls with it and the
# detent line `K_D / (p K_t I_peak N_red)` grows: that is the trade the search weighs.

# %%
for i in (0.6, 1.0, 1.5, 2.5):
    c = cfg.with_updates(i_peak_A=i)
    print(f"I_peak {i:.1f} A: power {drive_power_W(c):6.1f} W, torque margin {torque_margin(c).margin:+.2f}")

# %% [markdown]
# ## The search
#
# The space is a `[design]` table (or `--space FILE`); here it is built in Python. The search is
# optuna's NSGA-II, seeded; every evaluation is stored in the results folder as it finishes, and
# a run stopped half-way resumes from there (`--resume`) without evaluating again.

# %%
import tempfile
from pathlib import Path

from mbs_jitter.config.design import DesignConfig
from mbs_jitter.jobs.design import DesignOptions, DesignTable, run_design_job
from mbs_jitter.scenario import load_scenario

scenario = load_scenario()
if QUICK:
    space = DesignConfig.model_validate({
        "evaluations": 8, "population": 4, "uncertainty_samples": 1, "verify": 0,
        "variables": {"mu": {"values": [2, 4, 8]}, "i_peak_A": {"low": 0.6, "high": 2.5}}})
else:
    space = DesignConfig(evaluations=60, population=12, uncertainty_samples=8, verify=2, verify_samples=1,
                         verify_duration_s=120.0, verify_settle_s=60.0)
out = Path(tempfile.mkdtemp(prefix="mbs-jitter-design-")) / "design"
result = run_design_job(scenario, DesignTable(space, "the tutorial's space"),
                        DesignOptions(out=out, workers=1 if QUICK else 2, threads=QUICK))
run = result.run
print(f"{run.n_evaluations} evaluations, {run.n_feasible} meeting every constraint on the screen, "
      f"{len(run.front)} on the front")
print(f"{'power W':>9} {'RPE margin':>11} {'mu':>4}  design")
for p in run.front[:10]:
    print(f"{p.power_W:9.2f} {p.rpe_margin:+11.3f} {p.mu:4d}  " + ", ".join(f"{k} {v:.4g}" for k, v in sorted(p.params.items())))

# %% [markdown]
# The trade space: every evaluation's power against its robust RPE margin, coloured by the
# micro-step ratio; the front is ringed.

# %%
from mbs_jitter.design.plots import plot_trade_space
from mbs_jitter.design.study import FrontPoint

points = [FrontPoint.of(r) for r in result.records if r["status"] == "ok"]
show(plot_trade_space(points, run.front, run.recommended, rpe_margin=space.rpe_margin))

# %% [markdown]
# ## The paper's question: the smallest micro-step ratio at N_red = 180
#
# The micro-step ladder evaluates every ratio of the space at N_red = 180 with the scenario's own
# drive, on the same robust screen:

# %%
for s in run.mu_ladder:
    print(f"1/{s.mu:<3} robust RPE {s.rpe_rad * 1e9:7.2f} nrad, nominal {s.nominal_rpe_rad * 1e9:7.2f} nrad, "
          f"{'met' if s.met else 'missed'}")
print("smallest ratio meeting the RPE over the uncertainty box: 1/%s" % run.smallest_mu_met)

# %% [markdown]
# ## Verification and recommendation
#
# In the full form the best design of each of the smallest ratios is written as a scenario file
# and run in the time domain (its budget and a campaign sample); the screen's and the time
# domain's RPE are printed side by side. A design the screen passes and the time domain fails is
# never recommended.

# %%
for c in run.candidates:
    t = "-" if c.time_rpe_rad is None else f"{c.time_rpe_rad * 1e9:.2f}"
    print(f"trial {c.trial}: mu {int(c.params.get('mu', 0))}, screen {c.screen_rpe_rad * 1e9:.2f} nrad, time domain "
          f"{t} nrad -> {'passed' if c.passed else 'failed: ' + c.why}")
print("recommended:", run.recommendation)
for s in run.sensitivity[:4]:
    print(f"sensitivity of the margin to {s.variable}: spread {s.spread:.3g} over {list(s.values)}")
