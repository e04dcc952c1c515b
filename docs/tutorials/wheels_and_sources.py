# %% [markdown]
# # Wheels, cryocoolers and other sources
#
# Besides the drive mechanism, reaction wheels, harmonic sources (a cryocooler) and broadband
# sources disturb the line of sight ([wheel models](../theory/wheels.md)). The example scenario
# `examples/wheels.toml` adds four wheels of one model (harmonics of the speed with amplitudes
# in `Omega^2`, a rocking mode), a cryocooler and a broadband source to the reference
# spacecraft. `run_sources` budgets each source in the frequency domain over the closed loop of
# the jitter budget and sweeps the wheels' speed.
#
# **Short and full form.** The short form (`make test`) sweeps three speeds, without the
# crossing speeds, the time-domain check or the drive mechanism's part; the full form
# (`make docs`) runs the `sources` command's defaults.

# %%
from pathlib import Path

from mbs_jitter.jobs.sources import SourcesOptions, run_sources
from mbs_jitter.scenario import load_scenario

root = Path(__file__).resolve().parents[2]
scenario = load_scenario(root / "examples" / "wheels.toml")
if QUICK:
    options = SourcesOptions(speeds_rpm=(1000.0, 2000.0, 3000.0), crossings=False, time_check=False, sadm=False)
else:
    options = SourcesOptions()
result = run_sources(scenario, options)
out = result.to_dict()
print("sources:", out["sources"])
print("embedded momentum [N m s]:", [round(h, 4) for h in out["angular_momentum_N_m_s"]["value"]])
print(f"{'source':>12} {'kind':>10} {'RPE RMS y [rad]':>16} {'RPE peak bound y [rad]':>23}")
for c in out["budget"]["contributions"]:
    print(f"{c['name']:>12} {c['kind']:>10} {c['rpe_rms_rad']['y']:>16.3e} {c['rpe_peak_bound_rad']['y']:>23.3e}")
total = out["budget"]["total"]
print(f"{'total':>12} {'':>10} {total['rpe_rms_rad']['y']:>16.3e} {total['rpe_peak_bound_rad']['y']:>23.3e}")
print("RPE requirement", out["requirements"]["rpe_rad"], "rad met by the bound:", out["rpe_requirement_met_by_bound"])

# %% [markdown]
# The speed sweep: the RMS RPE of the line of sight and the bound of its maximum against the
# wheel speed, with the requirement.

# %%
from mbs_jitter.budget.source_plots import plot_speed_sweep

show(plot_speed_sweep(result.sweep, title="examples/wheels.toml"))
