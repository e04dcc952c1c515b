"""LFR algebra: every operation equals the same operation on the evaluated matrices."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from mbs_jitter.kinematics import cos_sin_from_tau
from mbs_jitter.lft.lfr import LFR, LFRError, Parameter
from mbs_jitter.lft.spacecraft_lft import rotation_lfr
from mbs_jitter.kinematics import axis_angle_matrix, angle_from_tau

P = Parameter("p", 1.0, 0.5, 1.5)
Q = Parameter("q", 2.0, 1.0, 4.0, "m")
rng = np.random.default_rng(7)
A = rng.normal(size=(3, 3))
B = rng.normal(size=(3, 3))
C = rng.normal(size=(3, 2))


def _expr(p, q, inv=np.linalg.inv):
    """One expression built with every operation; the same code runs on floats and on LFRs."""
    X = p * A + (q * p) * B + np.eye(3)
    return inv(X) @ (p * B) @ C - (q * A).T @ C * 2.0


_M = _expr(LFR.parameter(P), LFR.parameter(Q), inv=lambda X: X.inv())
_R = _M.reduce()
_AXIS = np.array([0.0, 0.6, 0.8])
_ROT = rotation_lfr(_AXIS, LFR.parameter(Parameter("tau", 0.0, -1.0, 1.0)))


@settings(max_examples=30, deadline=None)
@given(pv=st.floats(0.5, 1.5), qv=st.floats(1.0, 4.0))
def test_algebra_matches_numeric(pv, qv):
    ref = _expr(pv, qv)
    np.testing.assert_allclose(_M.evaluate({"p": pv, "q": qv}), ref, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(_R.evaluate({"p": pv, "q": qv}), ref, rtol=1e-9, atol=1e-9)
    assert all(_R.repetitions()[k] <= _M.repetitions()[k] for k in _R.repetitions())


def test_concatenation_transpose_kron_and_indexing():
    p, q = LFR.parameter(P), LFR.parameter(Q)
    X = LFR.block([[p * A, q * C], [np.ones((1, 3)), (p @ q) * np.ones((1, 2))]])
    pv, qv = 0.7, 3.1
    ref = np.block([[pv * A, qv * C], [np.ones((1, 3)), pv * qv * np.ones((1, 2))]])
    np.testing.assert_allclose(X.evaluate({"p": pv, "q": qv}), ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(X.T.evaluate({"p": pv, "q": qv}), ref.T, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(X[1:3, [0, 4]].evaluate({"p": pv, "q": qv}), ref[1:3][:, [0, 4]], rtol=1e-12)
    np.testing.assert_allclose(LFR.blockdiag([p, q]).evaluate({"p": pv, "q": qv}), np.diag([pv, qv]), atol=1e-15)
    np.testing.assert_allclose(p.kron_eye(3).evaluate({"p": pv}), pv * np.eye(3), atol=1e-15)


def test_reduction_removes_redundant_repetitions():
    """p I3 + p I3 needs 3 repetitions, not 6; a rational function of degree 4 in tau needs 4."""
    p = LFR.parameter(P)
    X = p.kron_eye(3) + p.kron_eye(3)
    assert X.repetitions() == {"p": 6}
    assert X.reduce().repetitions() == {"p": 3}
    t = LFR.parameter(Parameter("tau", 0.0, -1.0, 1.0))
    t2 = t @ t
    den = ((1.0 + t2) @ (1.0 + t2)).inv()
    cs = LFR.vstack([den @ ((1.0 + t2) @ (1.0 + t2) - 8.0 * t2), den @ (4.0 * (t @ (1.0 - t2)))])
    assert cs.reduce().repetitions() == {"tau": 4}


@settings(max_examples=60, deadline=None)
@given(tau=st.floats(-1.0, 1.0))
def test_rotation_lfr_is_exact_over_the_revolution(tau):
    """Eq. (6): R(axis, 4 atan(tau)) as an LFR in tau equals Rodrigues' formula, tau in [-1, 1]."""
    np.testing.assert_allclose(_ROT.evaluate({"tau": tau}), axis_angle_matrix(_AXIS, angle_from_tau(tau)),
                               rtol=0, atol=1e-12)
    c, s = cos_sin_from_tau(tau)
    np.testing.assert_allclose(c**2 + s**2, 1.0, rtol=1e-14)


def test_tau_one_is_theta_pi_and_wraps():
    R = rotation_lfr([0, 1, 0], LFR.parameter(Parameter("tau", 0.0, -1.0, 1.0)))
    np.testing.assert_allclose(R.evaluate({"tau": 1.0}), np.diag([-1.0, 1.0, -1.0]), atol=1e-14)
    # tau -> -1 from above is theta -> -pi: the same rotation as tau = 1 (the range ends meet)
    np.testing.assert_allclose(R.evaluate({"tau": -1.0}), R.evaluate({"tau": 1.0}), atol=1e-14)


def test_star_constant_keeps_the_repetitions():
    """A constant feedback around an LFR adds no repetition and equals the numeric closed loop."""
    p = LFR.parameter(P)
    M = p * A
    K = rng.normal(size=(3, 3)) * 0.1
    S = M.star_constant(np.zeros((3, 3)), np.eye(3), np.eye(3), K)
    pv = 1.3
    Mv = pv * A
    np.testing.assert_allclose(S.evaluate({"p": pv}), Mv @ np.linalg.inv(np.eye(3) - K @ Mv), rtol=1e-10)
    assert S.repetitions() == M.repetitions()


def test_errors():
    with pytest.raises(LFRError, match=r"parameter 'x': nominal = 3.0 outside \[0.0, 1.0\]"):
        Parameter("x", 3.0, 0.0, 1.0)
    with pytest.raises(LFRError, match=r"lower = 1.0 must be < upper = 1.0"):
        Parameter("x", 1.0, 1.0, 1.0)
    p = LFR.parameter(P)
    with pytest.raises(LFRError, match=r"cannot multiply LFRs of shapes"):
        LFR.constant(np.eye(2)) @ LFR.constant(np.eye(3))
    with pytest.raises(LFRError, match=r"unknown parameters \['zz'\]"):
        p.evaluate({"zz": 1.0})
    with pytest.raises(LFRError, match=r"declared twice with different ranges"):
        p + LFR.parameter(Parameter("p", 1.0, 0.0, 2.0))
    with pytest.raises(LFRError, match=r"singular"):
        (p - 1.0).inv()
