# %% [markdown]
# # The fast steering mirror and the camera
#
# The mirror corrects the line of sight from the camera's measurement (paper Section 4.3,
# Fig. 16): the mirror's dynamics per axis (Eq. 15, identified parameters of Eq. 17), the camera
# (the default `"sampled"` model: exposure, frames, delay and the PI at the frame rate; or the
# paper's `"paper-lowpass"`: a first-order low-pass and a pure delay) and a PI controller
# designed per camera delay for a phase margin of at least 45 deg and a gain margin of at least
# 6 dB. The loop's equations are on [the mirror loop and the camera](../theory/mirror.md).
#
# This page runs the designs only (`designs_only=True`, a few seconds in both forms); the
# mirror applied to a budget case is `mbs-jitter fsm` without `--designs-only`.

# %%
import numpy as np

from mbs_jitter.jobs.fsm import FsmOptions, run_fsm
from mbs_jitter.scenario import load_scenario

result = run_fsm(load_scenario(), FsmOptions(designs_only=True))
print(f"{'delay [ms]':>10} {'kp [V/rad]':>11} {'ki [V/(rad s)]':>15} {'PM [deg]':>9} {'GM [dB]':>8} "
      f"{'bandwidth [Hz]':>15}")
for d in result.designs:
    g, m = d.gains, d.margins
    print(f"{d.delay_s * 1e3:>10g} {g.kp_V_per_rad:>11.4g} {g.ki_V_per_rad_s:>15.4g} {m.pm_deg:>9.2f} "
          f"{m.gm_db:>8.2f} {d.bandwidth_rad_s / (2 * np.pi):>15.3g}")

# %% [markdown]
# The open loops of the designs in Bode and Nichols form: every design's crossing keeps the
# margins above.

# %%
from mbs_jitter.fsm.design import open_loop_frequency_response
from mbs_jitter.fsm.plots import bode_nichols_figure

show(bode_nichols_figure([open_loop_frequency_response(d) for d in result.designs]))
