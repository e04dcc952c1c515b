"""mu bounds, robust stability margin and worst-case gain on cases with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from mbs_jitter.lft import robustness as rb
from mbs_jitter.lft.lfr import LFR, Parameter
from mbs_jitter.lft.uss import UncertainSystem


def test_rank_one_real_matrix_mu_is_exact():
    """Real rank-one M = a b^T with independent real scalars: mu = sum |a_i b_i| (det(I - M Delta) =
    1 - b^T Delta a is linear in delta; Packard and Doyle, Automatica 29, 1993)."""
    rng = np.random.default_rng(2)
    a, b = rng.normal(size=6), rng.normal(size=6)
    M = np.outer(a, b)
    labels = [f"d{i}" for i in range(6)]
    exact = np.sum(np.abs(a * b))
    up = rb.mu_upper(M, labels)
    lo, _ = rb.mu_lower(M, labels)
    assert lo == pytest.approx(exact, rel=1e-9)
    assert up == pytest.approx(exact, rel=1e-6)
    assert up >= lo * (1 - 1e-12)


def test_diagonal_matrix_with_real_scalars():
    """M diagonal, independent real scalars: det(I - M Delta) = prod(1 - m_i delta_i) vanishes for a
    real delta_i only when m_i is real, so mu = max |m_i| over the real entries."""
    M = np.diag([2.0 + 0j, 5j, 0.5 + 3j])
    labels = ["a", "b", "c"]
    assert rb.mu_lower(M, labels)[0] == pytest.approx(2.0, rel=1e-12)
    assert rb.mu_upper(M, labels) == pytest.approx(2.0, rel=1e-6)
    # a repeated scalar delta I_2 on a real 2x2 matrix: mu = spectral radius of its real eigenvalues
    R = np.array([[1.0, 2.0], [0.0, -3.0]])
    assert rb.mu_lower(R, ["p", "p"])[0] == pytest.approx(3.0, rel=1e-12)
    assert rb.mu_upper(R, ["p", "p"]) >= 3.0 * (1 - 1e-9)


def test_upper_bound_is_above_lower_bound():
    rng = np.random.default_rng(5)
    for k in range(6):
        M = rng.normal(size=(8, 8)) + (1j * rng.normal(size=(8, 8)) if k % 2 else 0)
        labels = ["x", "x", "y", "y", "y", "z", "z", "w"]
        up = rb.mu_upper(M, labels)
        lo, _ = rb.mu_lower(M, labels)
        assert up >= lo * (1 - 1e-9)
        assert up <= np.linalg.norm(M, 2) * (1 + 1e-9)  # D = I, G = 0 is admissible


def _first_order(a0=1.0, h=2.0):
    """x' = -a x + u, a = a0 + h delta: unstable for delta < -a0/h (robust margin a0/h)."""
    a = LFR.parameter(Parameter("a", a0, a0 - h, a0 + h))
    return UncertainSystem.from_matrices(-a, np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)), ["u"], ["y"], ["x"])


def _oscillator():
    """x'' + c x' + k x = u: stable iff c > 0 and k > 0 (Routh-Hurwitz), c in [-0.2, 1.8], k in [2, 6]:
    the margin is min(c_centre / c_half, k_centre / k_half) = min(0.8, 2) = 0.8."""
    c = LFR.parameter(Parameter("c", 0.8, -0.2, 1.8))
    k = LFR.parameter(Parameter("k", 4.0, 2.0, 6.0))
    A = LFR.block([[np.zeros((1, 1)), np.ones((1, 1))], [-k, -c]])
    return UncertainSystem.from_matrices(A, [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]], ["u"], ["y"], ["x", "v"])


@pytest.mark.parametrize("factory,exact", [(_first_order, 0.5), (_oscillator, 0.8)])
def test_robust_stability_margin_brackets_the_exact_margin(factory, exact):
    sys = factory()
    w = np.concatenate([[0.0], np.logspace(-2, 2, 200)])
    m = rb.robust_stability_margin(sys, w, n_directions=32)
    assert m.centre_stable
    assert m.lower <= exact * (1 + 1e-6)  # guaranteed from the mu upper bound
    assert m.upper >= exact * (1 - 1e-6)  # a destabilising perturbation of that size exists
    assert m.upper == pytest.approx(exact, rel=1e-6)  # the sampled worst case finds the exact one
    assert m.lower > 0.5 * exact  # and the guaranteed margin is not vacuous here


def test_worst_case_gain_of_a_first_order_system():
    """Peak gain of 1/(s + a) is 1/a at w = 0: the worst case is the smallest a in the box."""
    sys = _first_order(a0=2.0, h=1.0)
    wc = rb.worst_case_gain(sys, ["u"], ["y"], np.concatenate([[0.0], np.logspace(-2, 2, 50)]))
    assert wc.gain == pytest.approx(1.0 / 1.0, rel=1e-6)
    assert wc.values["a"] == pytest.approx(1.0, rel=1e-6)
    assert wc.nominal_gain == pytest.approx(0.5, rel=1e-9)


def test_the_dg_descent_stopped_below_a_threshold_stays_a_bound_below_it():
    """``mu_upper_dg(stop_below=s)`` stops once its bound is below ``s``: the bound it returns is below ``s``
    whenever the full descent's is, never below the full descent's by more than rounding (the full descent
    goes further down the same path), and the default (``stop_below=0``) is the full descent itself."""
    rng = np.random.default_rng(3)
    labels = ["a"] * 3 + ["b"] * 2
    stopped = 0
    for _ in range(20):
        M = (rng.normal(size=(5, 5)) + 1j * rng.normal(size=(5, 5))) * 0.25
        full, _ = rb.mu_upper_dg(M, labels, iters=25, d_iters=0)
        same, _ = rb.mu_upper_dg(M, labels, iters=25, d_iters=0, stop_below=0.0)
        early, _ = rb.mu_upper_dg(M, labels, iters=25, d_iters=0, stop_below=0.95)
        assert same == full
        assert early >= full * (1 - 1e-12)
        if full < 0.95:
            assert early < 0.95
            stopped += early > full
    assert stopped > 0  # some descents did stop before the end
