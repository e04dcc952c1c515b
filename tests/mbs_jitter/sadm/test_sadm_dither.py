"""Tests of the rotor friction under the PWM ripple of the fast drive level (mbs_jitter._kernels.sadm).

The ripple's shape against the bridge's voltage pattern integrated numerically and against the
switched kernel's own rotor speed; the ripple-averaged friction against the exact period mean;
the block's implicit step against the exact solution of a linear friction and its own equation.
"""

import math

import numpy as np
import pytest

from mbs_jitter._kernels import sadm as K
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.sadm.simulate import simulate_rigid

# reference drive: B_st, eps, aw = k_t V_bus T^2 / (J L) = 0.25 * 100 * 1e-8 / (5e-5 * 0.05)
BST, EPS, AW = 2e-3, 1e-4, 0.1
#: (sin, cos of the electrical angle, duties of phases a and b)
OPERATING_POINTS = [(0.3, 0.954, 0.2, 0.45), (1.0, 0.0, -0.6, 0.0), (0.7071, -0.7071, 0.9, -0.3),
                    (-0.5, 0.866, 0.0, 0.0), (0.6, 0.8, 0.5, 0.5)]
S_GRID = (np.arange(100_000) + 0.5) / 100_000 - 0.5  # midpoints over one carrier period


def _ripple(sx, cx, da, db, s=S_GRID):
    return AW * (-sx * np.array([K.ripple_shape(v, da) for v in s]) + cx * np.array([K.ripple_shape(v, db) for v in s]))


def _exact_mean(w, dw):
    x = w + dw
    return -BST * float(np.mean(x / np.sqrt(x * x + EPS * EPS)))


@pytest.mark.parametrize("d", [0.0, 0.5, -0.7, 0.95])
def test_ripple_shape_is_the_integral_of_the_bridge_ripple(d):
    # the bridge at +1 for |s| < (1 + d)/4 from the carrier's minimum, -1 elsewhere (the comparator
    # against a triangle); the voltage minus its mean d, integrated twice with the means removed
    v = np.where(np.abs(S_GRID) <= 0.25 * (1.0 + d), 1.0, -1.0) - d
    i = np.cumsum(v) / S_GRID.size
    i -= i.mean()
    g = np.cumsum(i) / S_GRID.size
    g -= g.mean()
    shape = np.array([K.ripple_shape(s, d) for s in S_GRID])
    assert np.max(np.abs(shape - g)) < 0.5 / S_GRID.size  # the rectangle rule's own error, 1/(4N)
    assert np.ptp(shape) == pytest.approx((1.0 - d * d) / 16.0, rel=1e-6)


def test_ripple_model_matches_the_switched_rotor_speed_ripple():
    # the switched kernel's rotor speed at every fine step (mu 64, after 1 s): within each carrier
    # period (10 fine steps) its deviation from the period's mean and trend against the model's
    # ripple of that period's mean duties and angle. The rate after fine step j (of a period that
    # starts at the carrier's minimum) takes that step's end currents, so it stands for half a step
    # after the step's end: the model is sampled at s = (j + 1.5) / 10.
    cfg = SadmConfig(mu=64, fidelity="switched", n_wings=1, duration_s=2.0, output_rate_hz=1e5)
    r = simulate_rigid(cfg)
    aw = cfg.torque_constant_N_m_per_A * cfg.v_bus_V * (1.0 / cfg.f_pwm_hz) ** 2 / (cfg.j_rotor_kg_m2 * cfg.l_H)
    w = r.states[100_000:, 0, K.S_W].reshape(-1, 10)
    th = r.states[100_000:, 0, K.S_TH].reshape(-1, 10)
    da = r.means[100_000:, 0, K.M_VA].reshape(-1, 10).mean(axis=1) / cfg.v_bus_V
    db = r.means[100_000:, 0, K.M_VB].reshape(-1, 10).mean(axis=1) / cfg.v_bus_V
    jj = np.arange(10) - 4.5

    def detrend(a):
        a = a - a.mean(axis=1, keepdims=True)
        return a - (a * jj).sum(axis=1, keepdims=True) / (jj ** 2).sum() * jj

    rows = range(0, w.shape[0], 7)
    s = ((np.arange(10) + 1.5) / 10 + 0.5) % 1.0 - 0.5
    model = np.array([[aw * (-math.sin(cfg.pole_pairs * th[i, 0]) * K.ripple_shape(v, da[i])
                             + math.cos(cfg.pole_pairs * th[i, 0]) * K.ripple_shape(v, db[i])) for v in s] for i in rows])
    sim = detrend(w[list(rows)])
    model = detrend(model)
    scale = float(np.sum(sim * model) / np.sum(model * model))
    assert scale == pytest.approx(1.0, abs=0.03)
    assert np.sqrt(np.mean((sim - model) ** 2)) < 0.15 * np.sqrt(np.mean(sim ** 2))
    # and the ripple is large against the friction's regularisation speed (why it matters)
    assert np.sqrt(np.mean(sim ** 2)) > 10.0 * cfg.friction_eps_rad_s


def test_dither_mean_against_the_exact_period_mean():
    # 4 linear segments over the half period against a 1e5-point rule on the exact ripple, over
    # 1.5 times the ripple's reach: within the figures the kernel's docstring gives
    errors = []
    for sx, cx, da, db in OPERATING_POINTS:
        dw = _ripple(sx, cx, da, db)
        nd = K.ripple_nodes(AW, sx, cx, da, db)
        reach = float(np.max(np.abs(dw)))
        for w in np.linspace(-1.5 * reach, 1.5 * reach, 61):
            f, _ = K.dither_mean(float(w), nd, BST, EPS)
            errors.append(abs(f - _exact_mean(w, dw)) / BST)
    assert np.mean(errors) < 0.03
    assert np.max(errors) < 0.13


def test_dither_mean_slope_is_its_derivative_and_it_decreases():
    for sx, cx, da, db in OPERATING_POINTS:
        nd = K.ripple_nodes(AW, sx, cx, da, db)
        ws = np.linspace(-0.01, 0.01, 401)
        f = np.array([K.dither_mean(float(w), nd, BST, EPS)[0] for w in ws])
        assert np.all(np.diff(f) < 0.0)  # a mean of decreasing functions
        for w in (-3e-3, -1e-4, 0.0, 7e-4, 2.5e-3):
            h = 1e-8
            fd = (K.dither_mean(w + h, nd, BST, EPS)[0] - K.dither_mean(w - h, nd, BST, EPS)[0]) / (2 * h)
            assert K.dither_mean(w, nd, BST, EPS)[1] == pytest.approx(fd, rel=1e-5)


def test_far_from_the_ripple_the_friction_is_the_plain_one():
    sx, cx, da, db = OPERATING_POINTS[0]
    nd = K.ripple_nodes(AW, sx, cx, da, db)
    for w in (-min(nd) + 101 * EPS, -max(nd) - 101 * EPS, 0.05, -0.05):
        f, df = K.dither_mean(w, nd, BST, EPS)
        r = math.sqrt(w * w + EPS * EPS)
        assert f == pytest.approx(-BST * w / r, rel=1e-14) and df == pytest.approx(-BST * EPS * EPS / r ** 3, rel=1e-14)
    # while nearer the ripple's reach the mean is not the plain friction
    w = -min(nd) + 50 * EPS
    assert abs(K.dither_mean(w, nd, BST, EPS)[0] / (-BST * w / math.sqrt(w * w + EPS * EPS)) - 1.0) > 1e-6
    # just beyond the switch, the exact mean is within the docstring's bound of the plain friction
    dw = _ripple(sx, cx, da, db)
    reach = float(np.max(np.abs(dw)))
    w = reach + K.DITHER_REACH_EPS * EPS
    bound = 1.5 * BST * (reach / EPS) ** 2 / K.DITHER_REACH_EPS ** 4
    assert abs(_exact_mean(w, dw) + BST * w / math.sqrt(w * w + EPS * EPS)) < bound
    # and with no Coulomb friction there is none to dither
    assert K.dither_mean(0.0, nd, 0.0, EPS) == (-0.0, -0.0)


@pytest.mark.parametrize("w0, force", [(0.0, 0.0), (1e-3, -2e-4), (-2e-3, 5e-4), (4e-3, -3e-3)])
def test_implicit_dither_rate_is_exact_for_a_linear_friction(w0, force):
    # no Coulomb friction: J w' = force - b w, whose exact solution over hb is
    # w_inf + (w0 - w_inf) exp(-b hb / J), w_inf = force / b; the fitted weight makes the step exact
    # (its series is cut after z^7: the next term, z^9 / 47900160, is 5e-12 at z = 0.4)
    j, hb, bdyn = 5e-5, 1e-4, 0.2
    sx, cx, da, db = OPERATING_POINTS[0]
    w1 = K.implicit_dither_rate(w0, force, j, hb, 0.0, bdyn, EPS, AW, sx, cx, da, db)
    winf = force / bdyn
    assert w1 == pytest.approx(winf + (w0 - winf) * math.exp(-bdyn * hb / j), rel=1e-10, abs=1e-18)


def test_implicit_dither_rate_solves_its_equation():
    rng = np.random.default_rng(7)
    j, hb, bdyn = 5e-5, 1e-4, 1e-4
    tol = K.IMPLICIT_RATE_TOL_EPS * EPS
    for _ in range(300):
        sx, cx, da, db = OPERATING_POINTS[rng.integers(len(OPERATING_POINTS))]
        w0 = float(rng.normal(0.0, 3e-3))
        force = float(rng.normal(0.0, 2e-3))
        w1 = K.implicit_dither_rate(w0, force, j, hb, BST, bdyn, EPS, AW, sx, cx, da, db)
        nd = K.ripple_nodes(AW, sx, cx, da, db)
        reach = AW * (abs(sx) * (1 - da * da) + abs(cx) * (1 - db * db)) / 16 + K.DITHER_REACH_EPS * EPS
        f0, df0 = K.dither_mean(w0, nd, BST, EPS)
        z = -hb * (df0 - bdyn) / j
        th = 1.0 + 1.0 / math.expm1(z) - 1.0 / z if z > 1e-6 else 0.5

        def g(w):
            return j * (w - w0) - hb * (force + (1 - th) * (f0 - bdyn * w0) + th * (K.dither_mean(w, nd, BST, EPS)[0] - bdyn * w))

        if abs(w0) > reach:
            continue  # the plain friction's backward Euler (implicit_friction_rate's own tests)
        # the root lies within tol of w1: g changes sign across [w1 - tol, w1 + tol] (g increasing)
        assert g(w1 - 1.01 * tol) < 0.0 < g(w1 + 1.01 * tol)
