"""Benchmark: meshing and reducing the reference case's appendages (two wings, antenna).

Target (issue 3): meshing + reducing the whole reference case, at least 10 modes a
wing, in under 30 s on the project machine. Measured cold (empty cache: mesh,
assemble, eigen-solve) and warm (second run from the disk cache), in one process.
"""

from __future__ import annotations

import os
import tempfile
import time
import warnings


def run() -> dict:
    from structures import cache
    from structures.modal import EffectiveMassWarning
    from structures.reference import build_appendage

    old = os.environ.get(cache.CACHE_ENV)
    out: dict = {}
    try:
        with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
            warnings.simplefilter("ignore", EffectiveMassWarning)
            os.environ[cache.CACHE_ENV] = tmp
            t0 = time.perf_counter()
            # the lead builds each appendage by name: the south wing finds the north wing's reduction
            apps = {n: build_appendage(n) for n in ("north_wing", "south_wing", "antenna")}
            cold = time.perf_counter() - t0
            t0 = time.perf_counter()
            for n in apps:
                build_appendage(n)
            warm = time.perf_counter() - t0
            t0 = time.perf_counter()
            build_appendage("north_wing", use_cache=False)
            wing_nocache = time.perf_counter() - t0
        out["reference_case_cold_s"] = round(cold, 3)
        out["reference_case_cached_s"] = round(warm, 4)
        out["wing_mesh_and_reduce_no_cache_s"] = round(wing_nocache, 3)
        out["cold_over_target_30s"] = round(cold / 30.0, 3)
        w = apps["north_wing"]
        out["wing_n_dof"] = w.n_dof
        out["wing_n_modes"] = w.hybrid.n_modes
        out["antenna_n_modes"] = apps["antenna"].hybrid.n_modes
        out["wing_mesh"] = w.mesh
    finally:
        if old is None:
            os.environ.pop(cache.CACHE_ENV, None)
        else:
            os.environ[cache.CACHE_ENV] = old
    return out


if __name__ == "__main__":
    for k, v in run().items():
        print(f"{k}: {v}")
