"""Tests of the fast drive level "averaged-multirate" (mbs_jitter._kernels.sadm.advance_multirate).

The block's algebra against the fine-step averaged model, the fall-back to that model where a
block does not hold, the refusal outside the level's conditions, and the level against the
switched model on short budget cases of the Fig. 13 sweep.
"""

import math

import numpy as np
import pytest

from mbs_jitter._kernels import sadm as K
from mbs_jitter.config.limits import FIDELITIES, MULTIRATE_FIDELITY
from mbs_jitter.config.sadm import SadmConfig, SadmConfigError, make_config
from mbs_jitter.sadm.multirate import (JOINT_SWING_OVER_FRICTION, MAX_JOINT_FRICTION_STEP_OVER_SPEED, block_steps,
                                       joint_substeps)
from mbs_jitter.sadm.simulate import KernelArrays, pack_parameters, simulate_rigid, speed_schedule_arrays


def _fine_averaged_steps(fp, x, r, e0, s, m):
    """m fine steps of the FID_AVERAGED current loop (the kernel's own update, PI unsaturated),
    the EMF e0 + k s at step k: end state, sum of the currents after each step, sum of the voltages."""
    h, res, ind, kp, ki, aaf = fp[K.P_H], fp[K.P_R], fp[K.P_L], fp[K.P_KP], fp[K.P_KI], fp[K.P_AAF]
    a = math.exp(-h * res / ind)
    b = (1.0 - a) / res
    i, f, z = x
    si = su = 0.0
    for k in range(m):
        f += aaf * (i - f)
        er = r - f
        u = kp * er + z
        assert abs(u) < fp[K.P_VBUS]
        z += ki * h * er
        su += u
        i = a * i + b * (u + e0 + k * s)
        si += i
    return np.array([i, f, z]), si, su


def test_name_and_constant():
    assert MULTIRATE_FIDELITY == "averaged-multirate" and MULTIRATE_FIDELITY in FIDELITIES


def test_block_is_the_fine_step_averaged_loop_to_rounding():
    # the tables give m fine steps of the averaged loop as one power about its fixed point
    # x*(e) = (r, r, R r - e) (kernel docstring); checked against the fine steps themselves
    cfg = SadmConfig(fidelity="averaged-multirate")
    fp, _ = pack_parameters(cfg, K.LOAD_RIGID)
    m_max = (fp.size - K.N_P) // K.TAB_W
    assert m_max == 10  # omega_max M h <= 0.12 with omega_max = 1127 rad/s, h = 1e-5 s, a divisor of 100
    rng = np.random.default_rng(7)
    for m in range(1, m_max + 1):
        r, e0, s = rng.uniform(-2.5, 2.5), rng.uniform(-5.0, 5.0), rng.uniform(-0.1, 0.1)
        x = np.array([r + rng.uniform(-0.1, 0.1), r + rng.uniform(-0.1, 0.1), cfg.r_ohm * r - e0 + rng.uniform(-5, 5)])
        xm, si, su = _fine_averaged_steps(fp, x, r, e0, s, m)
        o = K.N_P + (m - 1) * K.TAB_W
        y0 = x - np.array([r, r, cfg.r_ohm * r - e0])
        ym = fp[o:o + 9].reshape(3, 3) @ y0 - fp[o + K.T_D:o + K.T_D + 3] * s
        block = ym + np.array([r, r, cfg.r_ohm * r - (e0 + m * s)])
        si_b = m * r + fp[o + K.T_SI:o + K.T_SI + 3] @ y0 - fp[o + K.T_SID] * s
        su_b = m * (cfg.r_ohm * r - e0) - s * m * (m - 1) / 2 + fp[o + K.T_SU:o + K.T_SU + 3] @ y0 - fp[o + K.T_SUD] * s
        np.testing.assert_allclose(block, xm, rtol=0, atol=1e-12)
        assert abs(si_b - si) < 1e-12 and abs(su_b - su) < 1e-10


def test_voltage_bound_covers_every_fine_step():
    # the bound |R r - e0| + (m-1)|s| + G |y0| + G_d |s| of the kernel is >= every |u_k| of the block
    cfg = SadmConfig(fidelity="averaged-multirate")
    fp, _ = pack_parameters(cfg, K.LOAD_RIGID)
    m = (fp.size - K.N_P) // K.TAB_W
    o = K.N_P + (m - 1) * K.TAB_W
    rng = np.random.default_rng(3)
    kp, aaf, ki, h = cfg.kp_V_per_A, fp[K.P_AAF], cfg.ki_V_per_A_s, cfg.dt_s
    a = math.exp(-h * cfg.r_ohm / cfg.l_H)
    b = (1.0 - a) / cfg.r_ohm
    for _ in range(200):
        r, e0, s = rng.uniform(-2.5, 2.5), rng.uniform(-5.0, 5.0), rng.uniform(-0.5, 0.5)
        y0 = rng.uniform(-0.05, 0.05, 3) * np.array([1.0, 1.0, 100.0])
        i, f, z = y0 + np.array([r, r, cfg.r_ohm * r - e0])
        umax = 0.0
        for k in range(m):
            f += aaf * (i - f)
            u = kp * (r - f) + z
            z += ki * h * (r - f)
            i = a * i + b * (u + e0 + k * s)
            umax = max(umax, abs(u))
        bound = (abs(cfg.r_ohm * r - e0) + (m - 1) * abs(s) + fp[o + K.T_G:o + K.T_G + 3] @ np.abs(y0)
                 + fp[o + K.T_GD] * abs(s))
        assert umax <= bound * (1 + 1e-12)


def test_implicit_friction_rate_solves_backward_euler():
    # backward Euler j (w1 - w0) = hb (F - B w1 / sqrt(w1^2 + eps^2) - b w1); a stuck body (|F| < B)
    # over a long step tends to the static balance F = B w / sqrt(w^2 + eps^2) (b = 0):
    # w = eps (F/B) / sqrt(1 - (F/B)^2)
    j, bst, eps = 0.05, 0.2, 1e-6
    for w0, force, hb, bdyn in ((3e-5, 0.1, 1e-4, 2.0), (-4e-4, 0.35, 1e-4, 0.5), (0.0, -0.15, 1e-5, 0.0)):
        w1 = K.implicit_friction_rate(w0, force, j, hb, bst, bdyn, eps)
        res = j * (w1 - w0) - hb * (force - bst * w1 / math.sqrt(w1 * w1 + eps * eps) - bdyn * w1)
        assert abs(res) < 1e-9 * j * max(abs(w0), eps)
    q = 0.1 / bst
    w1 = K.implicit_friction_rate(1e-5, 0.1, j, 1e3, bst, 0.0, eps)
    assert w1 == pytest.approx(eps * q / math.sqrt(1 - q * q), rel=1e-6)


def _backward_euler_root(w0, force, j, hb, bst, bdyn, eps):
    """The root of the backward-Euler equation by bisection on its bracket (w0, explicit step):
    200 halvings, past the resolution of a double (the bracket holds the root: g(w0) and g(we)
    have opposite signs since the friction decreases with the rate)."""
    def g(w):
        return j * (w - w0) - hb * (force - bst * w / math.sqrt(w * w + eps * eps) - bdyn * w)
    we = w0 + hb * (force - bst * w0 / math.sqrt(w0 * w0 + eps * eps) - bdyn * w0) / j
    lo, hi = min(w0, we), max(w0, we)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if g(mid) > 0.0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def _linear_step(w0, force, j, hb, bst, bdyn, eps):
    """The linearly implicit step (the friction linearised at w0), written out from its formula."""
    r2 = w0 * w0 + eps * eps
    rs = math.sqrt(r2)
    dfr = -bst * eps * eps / (r2 * rs) - bdyn
    return w0 + hb * (force - bst * w0 / rs - bdyn * w0) / (j - hb * dfr)


def test_implicit_friction_rate_is_within_its_tolerance_of_the_root_on_both_paths():
    # the linearly implicit step w_L is returned when 1.5 hb bst eps^2 (w_L - w0)^2 / (j w_m^4) <=
    # IMPLICIT_RATE_TOL_EPS eps (a bound of its distance to the root: the Taylor remainder of the
    # regularised Coulomb friction, |f''| <= 3 bst eps^2 / w^4, over a slope of g at least j); else
    # Newton to 1e-6 eps. Over random steps of the reference drive's scales, away from zero speed
    # and through it, the result is within the tolerance of the root found by bisection
    rng = np.random.default_rng(7)
    tol = K.IMPLICIT_RATE_TOL_EPS
    taken = iterated = 0
    for _ in range(4000):
        eps = 10.0 ** rng.uniform(-7, -3)
        bst = 10.0 ** rng.uniform(-4, 0)
        j = 10.0 ** rng.uniform(-6, 1)
        hb = 10.0 ** rng.uniform(-6, -3)
        bdyn = rng.choice([0.0, 10.0 ** rng.uniform(-5, 1)])
        w0 = rng.choice([-1.0, 1.0]) * eps * 10.0 ** rng.uniform(-1, 4)
        force = rng.choice([-1.0, 1.0]) * bst * 10.0 ** rng.uniform(-2, 1)
        w1 = K.implicit_friction_rate(w0, force, j, hb, bst, bdyn, eps)
        root = _backward_euler_root(w0, force, j, hb, bst, bdyn, eps)
        w_lin = _linear_step(w0, force, j, hb, bst, bdyn, eps)
        if w1 == w_lin and w0 * w_lin > 0.0:
            taken += 1
            assert abs(w1 - root) <= tol * eps * (1 + 1e-9) + 4e-16 * abs(root), (w0, force, j, hb, bst, bdyn, eps)
        else:
            iterated += 1
            assert abs(w1 - root) <= 1e-6 * eps + 4e-16 * abs(root) + 1e-12 * abs(w1 - w0), (w0, force, j, hb, bst, bdyn, eps)
    assert taken > 400 and iterated > 400  # both paths exercised


def test_implicit_friction_rate_keeps_the_linear_step_only_where_its_bound_holds():
    # the reference rotor (J 5e-5 kg m^2, B_st 2e-3 N m, eps 1e-4 rad/s) on a block of 1e-4 s at its
    # nominal speed (about 0.19 rad/s): the linearly implicit rate itself; the same step started
    # at 2 eps, where the bound exceeds the tolerance, is iterated to the root
    j, bst, eps, hb, bdyn = 5e-5, 2e-3, 1e-4, 1e-4, 1e-4
    for w0, force, kept in ((0.19, 1e-3, True), (2e-4, 2.5e-3, False)):
        w1 = K.implicit_friction_rate(w0, force, j, hb, bst, bdyn, eps)
        w_lin = _linear_step(w0, force, j, hb, bst, bdyn, eps)
        dlt = w_lin - w0
        wm = min(abs(w0), abs(w_lin))
        bound = 1.5 * hb * bst * eps * eps * dlt * dlt / (j * wm ** 4)
        assert (bound <= K.IMPLICIT_RATE_TOL_EPS * eps) == kept
        assert (w1 == w_lin) == kept
        assert abs(w1 - _backward_euler_root(w0, force, j, hb, bst, bdyn, eps)) <= (bound if kept else 1e-6 * eps)


def _run(fid, **fields):
    return simulate_rigid(SadmConfig(**{"n_wings": 1, "fidelity": fid, **fields}))


def test_without_blocks_the_level_is_the_averaged_model_bit_for_bit():
    # a rotor mode too fast for a block of two steps (omega h > 0.06) leaves M = 1: every step is the
    # FID_AVERAGED fine step but for the rotor's friction, which is the PWM ripple's mean (none
    # without Coulomb friction): without it, the histories identical to the averaged level's
    fields = dict(j_rotor_kg_m2=1.5e-6, mu=4, omega_sa_deg_s=0.05, duration_s=0.3, output_rate_hz=1e4)
    cfg = SadmConfig(fidelity="averaged-multirate", **fields)
    assert cfg.stiffest_mode_rad_s * cfg.dt_s > K.MULTIRATE_OMEGA_H / 2
    assert block_steps(cfg, K.LOAD_RIGID, cfg.steps_per_output) == 1
    a, b = _run("averaged", b_st_N_m=0.0, **fields), _run("averaged-multirate", b_st_N_m=0.0, **fields)
    np.testing.assert_array_equal(a.means, b.means)
    np.testing.assert_array_equal(a.states, b.states)
    # with it, the ripple-averaged friction makes the difference
    a, b = _run("averaged", **fields), _run("averaged-multirate", **fields)
    assert not np.array_equal(a.states, b.states)


def test_saturated_start_runs_at_the_fine_step_then_blocks_take_over():
    # the start-up saturates the PI (Kp Ipeak > V_bus): those steps are the averaged fine steps,
    # bit for bit (without the motor's Coulomb friction, which the level takes ripple-averaged),
    # until the PI leaves saturation; the run then goes on in blocks (not identical)
    fields = dict(mu=4, duration_s=0.05, output_rate_hz=1e4, b_st_N_m=0.0)
    a, b = _run("averaged", **fields), _run("averaged-multirate", **fields)
    np.testing.assert_array_equal(a.means[:5], b.means[:5])
    assert not np.array_equal(a.means, b.means)
    # and the block run stays close to the fine one: rotor angle within 1e-3 of its range
    th_a, th_b = a.signal("rotor_angle_rad"), b.signal("rotor_angle_rad")
    assert np.max(np.abs(th_a - th_b)) < 1e-3 * np.ptp(th_a) + 1e-9


def _one_output(fid, th0):
    # one output interval (10 fine steps, one block) from a rotor at angle th0, currents at the
    # reference; no motor Coulomb friction (the fast level's fine steps take it ripple-averaged)
    cfg = SadmConfig(fidelity=fid, n_wings=1, output_rate_hz=1e4, duration_s=1e-3, b_st_N_m=0.0)
    fp, ip = pack_parameters(cfg, K.LOAD_RIGID)
    st, sw, sth = speed_schedule_arrays(cfg)
    arr = KernelArrays.initial(1)
    arr.state[0, K.S_IA] = arr.state[0, K.S_IFA] = cfg.i_peak_A
    arr.state[0, K.S_ZA] = cfg.r_ohm * cfg.i_peak_A
    arr.state[0, K.S_TH] = th0
    arr.state[0, K.S_THG] = th0 / cfg.n_red
    outs = (np.zeros((1, 1, K.N_M)), np.zeros((1, 1, K.N_S)), np.zeros((1, 1, K.N_E)), np.zeros(1, dtype=np.int64))
    status = K.advance(fp, ip, st, sw, sth, np.zeros((1, 4)), arr.state, arr.bridge, arr.energy, 0, 10, *outs,
                       np.zeros(2, dtype=np.int64))
    assert status == K.ST_OK
    return arr.state.copy()


def test_a_rotor_beyond_its_pull_out_angle_runs_at_the_fine_step():
    # reference phi = 0: at p theta = 0.6 pi the load angle exceeds pi/2 (a lost step under way):
    # the block is refused and the steps are the averaged ones exactly; at p theta = 0.1 the block is taken
    p = SadmConfig().pole_pairs
    np.testing.assert_array_equal(_one_output("averaged", 0.6 * math.pi / p), _one_output(MULTIRATE_FIDELITY, 0.6 * math.pi / p))
    assert not np.array_equal(_one_output("averaged", 0.1 / p), _one_output(MULTIRATE_FIDELITY, 0.1 / p))


def test_a_carrier_slow_against_the_current_loop_is_refused():
    # kp / (2 pi L) = 157 / (2 pi 0.05) = 499.7 Hz: a 4 kHz carrier is below 10 times it
    with pytest.raises(SadmConfigError) as err:
        make_config({"fidelity": "averaged-multirate", "f_pwm_hz": 4000.0, "dt_s": 1.25e-5, "f_aa_hz": 4000.0})
    msg = str(err.value)
    for word in ("f_pwm_hz", "kp_V_per_A", "l_H", "4997", "switched"):
        assert word in msg
    # the same carrier is fine for the switched level, and 5 kHz passes the bound
    make_config({"fidelity": "switched", "f_pwm_hz": 4000.0, "dt_s": 1.25e-5, "f_aa_hz": 4000.0})
    make_config({"fidelity": "averaged-multirate", "f_pwm_hz": 5000.0})


# --- the fast level against the switched one (the reference) on the Fig. 13 sweep

FIG13 = [(1, 180.0), (2, 180.0), (4, 180.0), (8, 180.0), (16, 180.0), (32, 180.0), (64, 180.0), (64, 160.0)]
#: cases whose largest torque line the averaged bridge alone misses by more than 1 % (the PWM
#: ripple's dither of the rotor friction, which the fast level models: _kernels.sadm.dither_friction)
AVERAGING_MISSES_LINES = {(16, 180.0), (64, 180.0), (64, 160.0)}


def _rigid_lines(fid, mu, n_red):
    from mbs_jitter.sadm.study import harmonic_table, summarize

    r = simulate_rigid(SadmConfig(mu=mu, n_red=n_red, fidelity=fid, duration_s=40.0, n_wings=1))
    return harmonic_table(r, 6, 8.0), summarize(r, 8.0).torque_peaks[0]


@pytest.mark.parametrize("mu, n_red", FIG13)
def test_torque_lines_of_the_fast_level(mu, n_red):
    # output torque on the rigid load, 40 s, the first 8 s skipped: the amplitudes at the first six
    # harmonics of the micro-step frequency (exact DFT on whole periods); the largest within 1 % of the
    # switched run's, the largest peak at the same frequency; where the averaged bridge alone misses
    # that line by more than 1 %, the fast level does not, through its ripple-averaged friction
    sw, pk_sw = _rigid_lines("switched", mu, n_red)
    fast, pk_fast = _rigid_lines(MULTIRATE_FIDELITY, mu, n_red)
    main = int(np.argmax(sw))
    assert fast[main] == pytest.approx(sw[main], rel=0.01)
    assert pk_fast.f_hz == pytest.approx(pk_sw.f_hz, rel=0.01)
    if (mu, n_red) in AVERAGING_MISSES_LINES:
        assert _rigid_lines("averaged", mu, n_red)[0][main] != pytest.approx(sw[main], rel=0.01)


@pytest.fixture(scope="module")
def budget_setup():
    from mbs_jitter.scenario import build_spacecraft, load_scenario

    scen = load_scenario(None)
    sadm, aocs, budget = scen.tables()
    return build_spacecraft(scen), sadm, aocs, budget.with_updates(settle_s=10.0 / 3.0)


@pytest.mark.parametrize("mu, n_red", FIG13)
def test_fast_level_budget_within_2_percent_of_the_switched_one(budget_setup, mu, n_red):
    # 10 s cases of the time-domain budget (the last two thirds in the statistics): APE and RPE
    # maxima about the line-of-sight axes x and y within 2 % of the switched 100 kHz run
    from mbs_jitter.budget.closed_loop import simulate_case

    sc, sadm, aocs, budget = budget_setup
    runs = {f: simulate_case(sc, sadm.with_updates(fidelity=f), aocs, budget, mu=mu, n_red=n_red, duration_s=10.0)
            for f in ("switched", MULTIRATE_FIDELITY)}
    s, f = runs["switched"], runs[MULTIRATE_FIDELITY]
    assert f.assumptions["sadm_fidelity"] == MULTIRATE_FIDELITY
    # the fast level's case says how far it has been measured from the switched drive; the switched one has no such line
    assert "up to 4.5 % off" in f.assumptions["sadm_fidelity_agreement"]
    assert "sadm_fidelity_agreement" not in s.assumptions
    for axis in ("x", "y"):
        assert f.ape_max_rad[axis] == pytest.approx(s.ape_max_rad[axis], rel=0.02)
        assert f.rpe_max_rad[axis] == pytest.approx(s.rpe_max_rad[axis], rel=0.02)


def test_sadm_command_takes_the_fast_level():
    import json

    from typer.testing import CliRunner

    from mbs_jitter.cli import app

    res = CliRunner().invoke(app, ["sadm", "--mu", "4", "--duration-s", "8", "--fidelity", MULTIRATE_FIDELITY, "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["fidelity"] == MULTIRATE_FIDELITY


def test_a_joint_sticking_at_the_fine_step_is_refused():
    # the fine step's friction impulse dt B_stG / J_loc against the commanded output speed 0.0042 deg/s
    # (7.33e-5 rad/s): 1e-5 0.2 / 0.0106 = 1.9e-4 rad/s is 2.6 times it (refused; measured 5 % off on the
    # RPE by the benchmark), 1e-5 0.2 / 0.051 = 0.53 times it at the reference J_Gear (accepted)
    from mbs_jitter.sadm.cosim import SadmStepper

    cfg = SadmConfig(fidelity=MULTIRATE_FIDELITY)
    with pytest.raises(SadmConfigError) as err:
        SadmStepper(cfg, 2e-4, "local", 0.0106)
    for word in ("b_st_gear_N_m", "j_gear_kg_m2", "dt_s", "switched"):
        assert word in str(err.value)
    SadmStepper(cfg, 2e-4, "local", 0.051)
    SadmStepper(cfg.with_updates(fidelity="switched"), 2e-4, "local", 0.0106)
    # a zero commanded speed sticks whatever the inertia
    with pytest.raises(SadmConfigError):
        SadmStepper(cfg.with_updates(omega_sa_deg_s=0.0), 2e-4, "local", 10.0)


def test_the_local_joint_gets_sub_steps_where_the_micro_steps_swing_makes_it_slip_both_ways():
    # the swing K_Gear (alpha_full / mu) / N_red against 2 B_stG = 0.4 N m (reference B_stG = 0.2 N m, alpha_full =
    # 1 deg, N_red = 180): 1e3 N m/rad at mu = 4 gives 0.024 N m (none), 3e4 gives 0.727 N m; the sub-step is then the
    # longest divisor of the 10-step block whose friction impulse h_j B_stG / J_loc is within 2 x the commanded
    # output speed (2 x 7.33e-5 = 1.47e-4 rad/s) on the reference J_loc = 0.051 kg m^2: 2e-5 s gives 7.8e-5 rad/s,
    # 5e-5 s 1.96e-4 rad/s (too long)
    jl = 0.051
    base = SadmConfig(fidelity=MULTIRATE_FIDELITY, mu=4)
    w_min = math.radians(base.omega_sa_deg_s)
    assert joint_substeps(base.with_updates(k_gear_N_m_per_rad=1e3), K.LOAD_LOCAL, 10, jl) == 1
    stiff = base.with_updates(k_gear_N_m_per_rad=3e4)
    n = joint_substeps(stiff, K.LOAD_LOCAL, 10, jl)
    assert n == 5
    kick = lambda n: (10 * stiff.dt_s / n) * stiff.b_st_gear_N_m / jl
    assert kick(n) <= MAX_JOINT_FRICTION_STEP_OVER_SPEED * w_min < kick(2)
    # no sub-steps on the rigid load, the prescribed joint, without the joint's friction or a block
    assert joint_substeps(stiff, K.LOAD_RIGID, 10, None) == 1
    assert joint_substeps(stiff, K.LOAD_PRESCRIBED, 10, None) == 1
    assert joint_substeps(stiff.with_updates(b_st_gear_N_m=0.0), K.LOAD_LOCAL, 10, jl) == 1
    assert joint_substeps(stiff, K.LOAD_LOCAL, 1, jl) == 1
    # a heavy local joint (the rigid array's 13.55 kg m^2) whose block already meets the bound: none
    assert (10 * stiff.dt_s) * stiff.b_st_gear_N_m / stiff.j_load_kg_m2 <= MAX_JOINT_FRICTION_STEP_OVER_SPEED * w_min
    assert joint_substeps(stiff, K.LOAD_LOCAL, 10, stiff.j_load_kg_m2) == 1
    # the threshold is the swing itself: just below and just above 2 B_stG
    k_edge = JOINT_SWING_OVER_FRICTION * base.b_st_gear_N_m * base.mu * base.n_red / base.alpha_full_rad
    assert joint_substeps(base.with_updates(k_gear_N_m_per_rad=0.999 * k_edge), K.LOAD_LOCAL, 10, jl) == 1
    assert joint_substeps(base.with_updates(k_gear_N_m_per_rad=1.001 * k_edge), K.LOAD_LOCAL, 10, jl) == 5
    # the stepper carries the count to the kernel
    from mbs_jitter.sadm.cosim import SadmStepper

    assert SadmStepper(stiff, 2e-4, "local", jl)._ip[K.Q_JSUB] == 5
    assert SadmStepper(base, 2e-4, "local", jl)._ip[K.Q_JSUB] == 1


def test_local_joint_sub_steps_are_the_fine_step_joint_on_the_rotors_block_path():
    # one macro step of one 10-step block (K_Gear = 3e4 N m/rad, so 5 sub-steps of 2e-5 s) with the joint slipping at
    # 1e-2 rad/s under a rest torque of 0.05 N m: its end angle, rate and the mean torque on it are the fine step's
    # joint scheme (linearly implicit friction, symplectic Euler) at 2e-5 s with the rotor's angle on its block path
    # theta_0 + t omega_1 (kernel docstring), reproduced here in plain Python
    from mbs_jitter.sadm.cosim import SadmStepper

    jl = 0.051
    cfg = SadmConfig(fidelity=MULTIRATE_FIDELITY, mu=4, k_gear_N_m_per_rad=3e4, n_wings=1)
    st = SadmStepper(cfg, 1e-4, "local", jl)
    assert (st._fp.size - K.N_P) // K.TAB_W == 10 and st._ip[K.Q_JSUB] == 5
    thj, wj = 0.0, 0.0
    for _ in range(2000):  # 0.2 s: past the start-up, before the first micro-step transition at 1/3 s
        out = st.advance(thj, wj)
        thj, wj = out.joint_angle_end_rad[0], out.joint_rate_end_rad_s[0]
    # the sub-steps' energies: the spring's work on the joint less its friction's is its kinetic energy
    # (the joint carried from step to step, no rest torque), to 1e-3 of the friction's work
    e = st.energies_J()
    assert e["gear_friction_J"][0] > 0.0
    assert abs(e["output_work_J"][0] - e["gear_friction_J"][0] - 0.5 * jl * wj**2) < 1e-3 * e["gear_friction_J"][0]
    th0 = st._arrays.state[0, K.S_TH]
    thj0, wj0, text = thj, 1e-2, 0.05
    out = st.advance(thj0, wj0, rest_torque_N_m=text)
    om = out.rotor_rate_rad_s[0]
    assert out.rotor_angle_rad[0] == pytest.approx(th0 + 1e-4 * om, rel=0, abs=1e-15)  # one whole block
    kg, nred, b, bd, e = cfg.k_gear_N_m_per_rad, cfg.n_red, cfg.b_st_gear_N_m, cfg.b_dyn_gear_N_m_s_per_rad, cfg.gear_friction_eps_rad_s
    hs = 1e-4 / 5
    t, w = thj0, wj0
    for q in range(5):
        dq = (th0 + (q * hs) * om) / nred - t
        r2 = w * w + e * e
        rs = math.sqrt(r2)
        w = w + hs * (kg * dq - b * w / rs - bd * w + text) / (jl - hs * (-b * e * e / (r2 * rs) - bd))
        t += hs * w
    assert out.joint_angle_end_rad[0] == pytest.approx(t, rel=1e-13)
    assert out.joint_rate_end_rad_s[0] == pytest.approx(w, rel=1e-12)
    assert out.torque_mean_N_m[0] == pytest.approx(jl * (w - wj0) / 1e-4 - text, rel=1e-10)


def test_implicit_friction_rate_does_not_end_a_newton_cycle_at_its_cap():
    # a step near zero speed where Newton's iterates alternate between about -1.8e-4 and 5.8e-4 rad/s
    # inside the shrinking bracket (found by the random test above): the bisection safeguard ends at
    # the root, the residual of the backward-Euler equation at rounding level
    args = (6.342697684913357e-4, -4.747556610659784e-4, 6.71246022715403e-4, 3.13730787244317e-5,
            1.8034335561874813e-2, 0.0, 1.0540227895143658e-4)
    w0, force, j, hb, bst, bdyn, eps = args
    w1 = K.implicit_friction_rate(*args)
    res = j * (w1 - w0) - hb * (force - bst * w1 / math.sqrt(w1 * w1 + eps * eps) - bdyn * w1)
    assert abs(res) < 1e-9 * j * eps
    assert w1 == pytest.approx(_backward_euler_root(*args), abs=1e-6 * eps)


def test_the_callers_the_level_steppers_are_inlined_into_exist_and_step_the_drive():
    # numba's cost model inlines advance_fine and advance_multirate by the caller's (module, name): a renamed
    # or moved caller would silently lose the inlining, and another caller (the Exudyn co-simulation's
    # exchange, which also inlines cosim_macro; advance, which dispatches to them) must keep the normal call
    import importlib
    import inspect
    from types import SimpleNamespace

    def caller(module, name):
        return SimpleNamespace(func_id=SimpleNamespace(modname=module, func_qualname=name))

    assert K.INLINE_STEPPERS_INTO
    for module, name in K.INLINE_STEPPERS_INTO:
        fn = getattr(importlib.import_module(module), name)
        assert "cosim_macro(" in inspect.getsource(fn.py_func)
        assert K._inline_into_loop(None, caller(module, name), None)
    assert not K._inline_into_loop(None, caller("mbs_jitter._kernels.exchange", "exchange"), None)
    assert not K._inline_into_loop(None, caller("mbs_jitter._kernels.sadm", "advance"), None)
    for stepper in (K.advance_fine, K.advance_multirate):
        assert stepper.targetoptions["inline"] is K._inline_into_loop


@pytest.mark.slow
def test_fast_level_holds_on_the_stiff_half_of_the_gearbox_range_against_the_converged_switched_drive():
    # K_Gear = 3e4 N m/rad, mu = 4, 200 s after the budget's 100 s settling: without the joint's sub-steps the level
    # was +5.1 % (APE x) and +5.6 % (RPE y) off the switched drive at 500 kHz, whose own step moves these figures by
    # at most 0.2 % against 1 MHz (docs/theory/sadm.md, "Where it is off, measured"); with them within 2 %, as
    # MEASURED_AGREEMENT (carried into every fast case's assumptions) states
    from mbs_jitter.budget.calibrate.parameters import apply_values
    from mbs_jitter.budget.closed_loop import simulate_case
    from mbs_jitter.sadm.multirate import MEASURED_AGREEMENT
    from mbs_jitter.scenario import build_spacecraft, load_scenario

    assert "sub-steps" in MEASURED_AGREEMENT
    s2 = apply_values(load_scenario(None), {"sadm.k_gear_N_m_per_rad": 3e4})
    sadm, aocs, budget = s2.tables()
    sc = build_spacecraft(s2)
    ref = simulate_case(sc, sadm.with_updates(fidelity="switched", dt_s=2e-6), aocs, budget, mu=4, n_red=180.0,
                        duration_s=200.0)
    f = simulate_case(sc, sadm.with_updates(fidelity=MULTIRATE_FIDELITY), aocs, budget, mu=4, n_red=180.0, duration_s=200.0)
    for m in ("ape_max_rad", "rpe_max_rad"):
        for a in ("x", "y"):
            assert getattr(f, m)[a] == pytest.approx(getattr(ref, m)[a], rel=0.02), (m, a)
