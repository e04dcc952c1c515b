"""High-fidelity model speed: the reference case (10 modes a wing, 4 for the antenna) at a 1 ms step.

Goal of the issue: at least 10 times faster than real time with both SADMs co-simulated, in the
median of repeated runs, for both paths to the flexible bodies: ``hybrid`` (the linear model's
modal data, second-order invariants zero) and ``mesh`` (the wings reduced by Exudyn's FEM module
from their mesh, every invariant). Figures per path, from one process: the median, minimum and
maximum real-time factor of :data:`REPEATS` runs of :data:`DURATION_S` s on the wall clock and on
the process's CPU time over the integration (the machine is shared: the wall clock also counts the
other jobs, so both are recorded with their spread), where the time goes by Exudyn's own solver
timers (mass matrix, ODE2 right-hand side, reaction forces, Newton increments, the Python pre-step
function) and the SADM kernel's share of the pre-step (timed alone on the same stepper arrays), the
Newton iterations a step, the Jacobians computed, the build and linearisation times and the load average
(1 and 5 min, at the start and the end). The runs use :class:`~mbs_jitter.hifi.simulate.HifiRunConfig`'s
defaults (generalised-alpha 0.9, modified Newton at 1e-4 with the Jacobian updated when one iteration does
not converge, fixed step), the settings of ``mbs-jitter hifi``.
"""

from __future__ import annotations

import os
import statistics
import time

DURATION_S = 20.0
REPEATS = 5
DT_S = 1e-3


def _sadm_kernel_us(sc, sadm, model) -> float:
    """CPU time of one SADM macro step (both wings, 1 ms at the 10 us fine step) alone, us."""
    import numpy as np

    from mbs_jitter.hifi.linearize import linearize
    from mbs_jitter._kernels import sadm as K
    from mbs_jitter.sadm.cosim import SadmStepper

    st = SadmStepper(sadm, DT_S, scheme="local", joint_inertia_kg_m2=np.array(linearize(model).joint_inertia_kg_m2))
    a = st.kernel_args()
    head = (a.fp, a.ip, a.sched_t, a.sched_w, a.sched_th, a.traj, a.state, a.bridge, a.energy)
    tail = (a.nsub, a.out_mean, a.out_state, a.out_energy, a.out_nmicro, a.fail, a.joint, False, a.res)
    n = 2000
    K.cosim_macro(*head, 0, *tail)
    c0 = time.process_time()
    for k in range(1, n + 1):
        K.cosim_macro(*head, k * a.nsub, *tail)
    return (time.process_time() - c0) / n * 1e6


def _path(sc, sadm, bodies) -> dict:
    from mbs_jitter.hifi.linearize import linearize
    from mbs_jitter.hifi.mesh_path import run_model
    from mbs_jitter.hifi.simulate import HifiRunConfig, simulate

    t0 = time.perf_counter()
    model = run_model(sc, sadm.j_gear_kg_m2, bodies)
    t1 = time.perf_counter()
    linearize(model)
    t2 = time.perf_counter()
    simulate(sc, HifiRunConfig(duration_s=1.0), sadm, model=run_model(sc, sadm.j_gear_kg_m2, bodies))  # warm-up
    runs = [simulate(sc, HifiRunConfig(duration_s=DURATION_S, dt_s=DT_S, record_modes=False), sadm,
                     model=run_model(sc, sadm.j_gear_kg_m2, bodies)) for _ in range(REPEATS)]
    n = int(round(DURATION_S / DT_S))
    rtf = [r.real_time_factor for r in runs]
    rtf_cpu = [r.real_time_factor_cpu for r in runs]
    med = sorted(runs, key=lambda r: r.real_time_factor_cpu)[len(runs) // 2]
    tm = med.solver_times_s
    sadm_us = _sadm_kernel_us(sc, sadm, model)
    us = {k: v / n * 1e6 for k, v in tm.items()}
    # where a step's time goes (Exudyn's timers of the median run; the pre-step split by the SADM kernel timed alone)
    split = {"mass_matrix": us["massMatrix"], "ode2_rhs": us["ODE2RHS"], "reaction_forces": us["reactionForces"],
             "algebraic_equations": us["AERHS"], "newton_increments": us["newtonIncrement"],
             "jacobians_and_factorisation": us["totalJacobian"] + us["factorization"],
             "prestep_sadm_kernel": min(sadm_us, us["python"]), "prestep_rest": max(us["python"] - sadm_us, 0.0)}
    split["other"] = max(us["total"] - sum(split.values()), 0.0)
    out = {
        "real_time_factor_median": statistics.median(rtf),
        "real_time_factor_min": min(rtf),
        "real_time_factor_max": max(rtf),
        "real_time_factor_cpu_median": statistics.median(rtf_cpu),
        "real_time_factor_cpu_min": min(rtf_cpu),
        "real_time_factor_cpu_max": max(rtf_cpu),
        "cpu_us_per_step": med.cpu_s / n * 1e6,
        "wall_us_per_step": med.wall_s / n * 1e6,
        "prestep_wall_us_per_step": med.wall_prestep_s / n * 1e6,
        "sadm_kernel_cpu_us_per_step": sadm_us,
        "split_us_per_step": split,
        "newton_iterations_per_step": med.newton_per_step,
        "jacobians": med.jacobians,
        "n_ode2": model.n_ode2(),
        "n_modes": sum(b.n_modes for b in model.bodies.values()),
        "build_s": t1 - t0,
        "linearize_s": t2 - t1,
    }
    # Exudyn's own timers of the median run (wall clock inside the solver), us a step
    out.update({f"exudyn_{k}_us_per_step": v / n * 1e6 for k, v in tm.items()})
    return out


def run() -> dict:
    from mbs_jitter.hifi.compare import truncate_modes
    from mbs_jitter.hifi.mesh_path import mesh_bodies
    from mbs_jitter.scenario import build_spacecraft, load_scenario

    scn = load_scenario(None)
    sc = truncate_modes(build_spacecraft(scn), 10, 4)
    sadm = scn.tables()[0]
    t0 = time.perf_counter()
    mesh = mesh_bodies(scn, 10)
    mesh_s = time.perf_counter() - t0
    load0 = os.getloadavg()
    out = {"hybrid": _path(sc, sadm, None), "mesh": _path(sc, sadm, mesh.bodies)}
    out["mesh"]["bodies_s"] = mesh_s  # from the disk cache after the first time
    load1 = os.getloadavg()
    out.update({"duration_s": DURATION_S, "dt_s": DT_S, "repeats": REPEATS, "load_average_1min": load0[0],
                "load_average_5min": load0[1], "load_average_1min_end": load1[0], "load_average_5min_end": load1[1],
                "goal_real_time_factor": 10.0})
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))
