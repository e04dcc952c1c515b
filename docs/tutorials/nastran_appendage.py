# %% [markdown]
# # Your own appendage from a Nastran run
#
# An appendage's modal data can come from a Nastran normal-modes run (SOL 103) instead of
# this project's finite elements. This tutorial reads one of the real runs the project ships,
# `tests/data/nastran/real_runs/cofe__svanberg_beam_modes.f06` (the Svanberg beam of
# NASTRAN_CoFE, MIT licence, with its deck `cofe__svanberg_beam_modes.dat`): the eigenvalue
# table and the modal effective masses as printed, then the hybrid (cantilever) model at the
# clamped grid 1, the form in which a scenario's `[appendages.<name>.nastran]` enters the
# spacecraft. The reader is `nastran_io`; its tables are described in its
# [API reference](../reference/api/nastran_io.md).

# %%
from pathlib import Path

import numpy as np

from mbs_jitter.jobs.nastran import NastranOptions, run_nastran

root = Path(__file__).resolve().parents[2]
runs = root / "tests" / "data" / "nastran" / "real_runs"
f06 = runs / "cofe__svanberg_beam_modes.f06"
report = run_nastran(f06, NastranOptions(deck=runs / "cofe__svanberg_beam_modes.dat", interface_grid=1,
                                         units="SI"))
summary = report.summary
print("flavour:", summary.get("flavour"), "| version:", summary.get("version"))
print("keys of the summary:", sorted(summary))

# %% [markdown]
# The hybrid model at the interface grid: the 6x6 rigid mass `D_P`, the participation factors
# `L_P` (6 x N) and the modes' pulsations, in SI units. The residual mass `D_P - L_P L_P^T` is
# what the retained modes leave rigid; its translation terms shrink as modes are added.

# %%
hybrid = report.hybrid
D_P, L_P = np.asarray(hybrid["D_P"], float), np.asarray(hybrid["L_P"], float)
f_hz = np.asarray(hybrid["omega_rad_s"], float) / (2 * np.pi)
print("units:", hybrid["units"], "| modes kept:", hybrid["n_modes"])
print("mass (D_P[0, 0]):", round(D_P[0, 0], 6), "kg")
print("modal frequencies (Hz):", np.round(f_hz, 4))
residual = D_P - L_P @ L_P.T
print("residual mass diagonal:", np.round(np.diag(residual), 6))
print("blocks the reader skipped:", len(report.warnings), "warning line(s)")
