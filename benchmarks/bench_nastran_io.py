"""Benchmark: streaming f06 reader on a synthetic 100 MB run; rebuild of the ha145e plate.

Target (issue 4): a synthetic 100 MB f06 (many modes and grids, written by
``nastran_io.synthetic.write_large_f06`` in the real layout) parses in under 10 s on the
project machine, with memory bounded by the result (peak RSS growth about the size of
the result arrays, not of the file). The ha145e thin-solid rebuild (meshing, assembly
and the first three modes, as in ``tests/structures/test_nastran_rebuild.py``) is timed
beside it for the fast suite's budget. The load average is recorded: the machine's two
cores are shared.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

#: issue 4: parse time limit of the 100 MB synthetic f06, s
TARGET_PARSE_S = 10.0


def run() -> dict:
    from nastran_io import read_bdf
    from nastran_io.synthetic import benchmark_large_f06
    from structures.nastran import plate_solid_from_deck

    load_before = os.getloadavg()[0]
    f06 = benchmark_large_f06(100.0)
    out = {k: (round(v, 3) if isinstance(v, float) else v) for k, v in f06.items()}
    out["parse_time_over_target"] = round(f06["parse_time_s"] / TARGET_PARSE_S, 3)
    out["peak_rss_growth_over_result_arrays"] = round(f06["peak_rss_growth_MB"] / f06["result_array_MB"], 2)

    deck = Path(__file__).resolve().parents[1] / "tests/data/nastran/pynastran_ha145e/ha145e_deck_from_f06_echo.bdf"
    t0 = time.perf_counter()
    rebuild = plate_solid_from_deck(read_bdf(deck), "in-lbf-s", maxh_m=8 * 0.041 * 0.0254)
    t_mesh = time.perf_counter() - t0
    t0 = time.perf_counter()
    rebuild.frequencies_hz(3)
    t_eig = time.perf_counter() - t0
    out["ha145e_solid_mesh_and_assemble_s"] = round(t_mesh, 3)
    out["ha145e_solid_three_modes_s"] = round(t_eig, 3)
    out["ha145e_solid_dofs"] = rebuild.n_dof
    out["load_average_1min_before"] = round(load_before, 2)
    out["load_average_1min_after"] = round(os.getloadavg()[0], 2)
    return out
