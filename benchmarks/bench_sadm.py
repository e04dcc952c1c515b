"""SADM kernel speed: steps per second per fidelity level, JIT compile time, ratio to plain Python.

Goal of the issue: 1000 s of one SADM at 100 kHz (1e8 steps, switched fidelity)
in at most 5 s on one core, i.e. at least 2e7 steps/s. The plain-Python figure
runs the very same step (the kernel's ``py_func``, interpreted) on 0.1 s. The
co-simulation figure is the wall time per 1 ms macro step of the stepper driven
from Python (kernel and Python overhead together).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time

_COMPILE_PROBE = (
    "import time, json; t0 = time.perf_counter();"
    "from mbs_jitter.sadm.simulate import warm_up; t1 = time.perf_counter(); w = warm_up();"
    "print(json.dumps({'import_s': t1 - t0, 'compile_or_load_s': w}))"
)


def _probe(cache_dir: str) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run([sys.executable, "-c", _COMPILE_PROBE], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _plain_python_steps_per_s(duration_s: float) -> float:
    import numpy as np

    from mbs_jitter._kernels import sadm as K
    from mbs_jitter.config.sadm import SadmConfig
    from mbs_jitter.sadm.simulate import KernelArrays, pack_parameters, speed_schedule_arrays

    cfg = SadmConfig(mu=4, fidelity="switched", n_wings=1, duration_s=duration_s, output_rate_hz=1e3)
    fp, ip = pack_parameters(cfg, K.LOAD_RIGID)
    st, sw, sth = speed_schedule_arrays(cfg)
    a = KernelArrays.initial(1)
    n = cfg.n_steps
    no = n // cfg.steps_per_output
    outs = (np.zeros((no, 1, K.N_M)), np.zeros((no, 1, K.N_S)), np.zeros((no, 1, K.N_E)), np.zeros(no, dtype=np.int64))
    t0 = time.perf_counter()
    K.advance.py_func(fp, ip, st, sw, sth, np.zeros((1, 4)), a.state, a.bridge, a.energy, 0, n, *outs, np.zeros(2, dtype=np.int64))
    return n / (time.perf_counter() - t0)


def run() -> dict:
    from mbs_jitter.config.sadm import SadmConfig
    from mbs_jitter.sadm.simulate import simulate_rigid

    figures: dict = {}
    with tempfile.TemporaryDirectory() as cache:
        cold = _probe(cache)
        warm = _probe(cache)
    figures["jit_compile_cold_s"] = round(cold["compile_or_load_s"], 3)
    figures["jit_load_from_cache_s"] = round(warm["compile_or_load_s"], 3)

    def sps(fidelity: str, duration_s: float, n_wings: int = 1, repeats: int = 1) -> tuple[float, float]:
        """Best steps/s of ``repeats`` runs (the machine is shared: the best is the least disturbed)."""
        cfg = SadmConfig(mu=4, fidelity=fidelity, n_wings=n_wings, duration_s=duration_s, output_rate_hz=100.0)
        best = (0.0, 0.0)
        for _ in range(repeats):
            r = simulate_rigid(cfg, chunk_steps=10_000_000)
            best = max(best, (r.steps_per_s, r.wall_s))
        return best

    s1000, wall = sps("switched", 1000.0)
    figures["switched_1000s_one_wing_wall_s"] = round(wall, 3)
    figures["switched_1000s_one_wing_steps_per_s"] = float(f"{s1000:.4g}")
    s = sps("switched", 100.0, repeats=3)[0]
    figures["switched_steps_per_s_best_of_3"] = float(f"{s:.4g}")
    figures["switched_goal_2e7_steps_per_s_met"] = bool(max(s, s1000) >= 2e7)
    figures["averaged_steps_per_s_best_of_3"] = float(f"{sps('averaged', 100.0, repeats=3)[0]:.4g}")
    figures["ideal_steps_per_s_best_of_3"] = float(f"{sps('ideal', 100.0, repeats=3)[0]:.4g}")
    figures["switched_two_wings_steps_per_s_best_of_3"] = float(f"{sps('switched', 100.0, 2, repeats=3)[0]:.4g}")
    figures["load_average_1min"] = round(os.getloadavg()[0], 2)
    from mbs_jitter.sadm.cosim import couple_rigid_inertia

    for scheme in ("prescribed", "local"):
        co = couple_rigid_inertia(SadmConfig(mu=4, n_wings=2, duration_s=20.0), 1e-3, scheme=scheme)
        figures[f"cosim_{scheme}_1ms_two_wings_us_per_macro_step"] = round(co.wall_s / co.time_s.size * 1e6, 2)
    py = max(_plain_python_steps_per_s(0.1) for _ in range(2))
    figures["plain_python_switched_steps_per_s_best_of_2"] = float(f"{py:.4g}")
    figures["speedup_kernel_over_plain_python"] = float(f"{s / py:.4g}")
    return figures


if __name__ == "__main__":
    for key, value in run().items():
        print(f"{key}: {value}")
