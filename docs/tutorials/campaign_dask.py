# %% [markdown]
# # A campaign on a Dask cluster
#
# A campaign draws the uncertain parameters of a scenario (the `[campaign]` table, or the
# built-in one: the hub's inertia scale, the gearbox's stiffness and damping, the micro-step
# ratio, the array tilt) by a sampling plan, runs the jitter budget of each sample on a Dask
# cluster of local worker processes (or on an existing scheduler, `--scheduler`), stores each
# sample as it finishes (a campaign resumes where it stopped) and summarises the probabilities
# of meeting the requirements with their intervals. Each sample is a pure function of
# (scenario, table, index).
#
# **Short and full form.** The short form (`make test`) shows the plan only: the table's
# parameters and the first samples' values, no simulation. The full form (`make docs`) runs 8
# samples with the frequency-domain metric (`metric="fast"`), its worst sample checked in the
# time domain (1000 s), on a local cluster of 2 worker processes: about a minute and a half here.

# %%
from pathlib import Path

from mbs_jitter.campaign.plan import parameter_names, plan_values
from mbs_jitter.campaign.tables import select_table
from mbs_jitter.scenario import load_scenario

scenario = load_scenario()
table = select_table(scenario)
cfg = table.config
root = Path(__file__).resolve().parents[2]
print("table:", table.source.replace(f"{root}/", ""), "| plan:", cfg.plan, "| samples:", cfg.samples, "| seed:", cfg.seed)
names = parameter_names(cfg)
values = plan_values(cfg)
print(f"{'sample':>6} " + " ".join(f"{n:>30}" for n in names))
for i in range(5):
    print(f"{i:>6} " + " ".join(f"{v:>30.6g}" for v in values[i]))

# %%
if QUICK:
    print("short form: the campaign itself runs in the full form (make docs)")
else:
    import tempfile

    import matplotlib.pyplot as plt

    from mbs_jitter.jobs.campaign import CampaignOptions, run_campaign_job

    out = Path(tempfile.mkdtemp(prefix="mbs-jitter-campaign-")) / "campaign"
    summary = run_campaign_job(scenario, options=CampaignOptions(samples=8, metric="fast", check_samples=1,
                                                                 workers=2, out=out, plot=True))
    d = summary.to_dict()
    print(f"samples done {d['n_done']} of {d['n_samples']}, failed {d['n_failed']}, wall {d['wall_s']:.0f} s")
    for key in ("prob_ape_ok", "prob_rpe_ok"):
        p = d[key]
        print(f"{key}: {p['met']} of {p['of']} ({p['method']}: [{p['interval'][0]:.3f}, {p['interval'][1]:.3f}])")
    for name in ("rpe_scatter.png", "histograms.png"):
        fig, ax = plt.subplots(figsize=(8, 5))
        ax.imshow(plt.imread(out / name))
        ax.set_axis_off()
