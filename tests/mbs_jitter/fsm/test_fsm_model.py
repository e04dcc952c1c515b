"""Tests of the mirror model, Eq. (15)-(17) of Sanfedino et al. (2017)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mbs_jitter.fsm.model import (
    FsmParameterError,
    FsmParameters,
    fsm_state_space,
    fsm_transfer_function,
    identified_parameters,
    theoretical_parameters,
)


def test_identified_parameters_are_eq17():
    # Eq. (17): G_pz = 1.99e-1 mrad/V, tau_Amp = 5.42e-1 ms, zeta_pz = 0.3044, w_pz = 8.26e3 rad/s
    p = identified_parameters()
    assert p.g_pz_rad_per_V == pytest.approx(1.99e-4, rel=1e-12)
    assert p.tau_amp_s == pytest.approx(5.42e-4, rel=1e-12)
    assert p.zeta_pz == pytest.approx(0.3044, rel=1e-12)
    assert p.omega_pz_rad_s == pytest.approx(8.26e3, rel=1e-12)


def test_theoretical_parameters_follow_eq16():
    # paper section 4: theta_max = atan(15 um / R_pz) = 2.7 mrad at 10 V -> G_pz = 0.27 mrad/V;
    # amplifier cut-off 300 Hz -> tau = 1/(2 pi 300); w_pz = w_pz0 / sqrt(1 + I_m / I_pz0) (Eq. 16)
    p = theoretical_parameters(omega_pz0_rad_s=2e4, inertia_platform_kg_m2=2e-6, inertia_mirror_kg_m2=6e-6)
    assert p.g_pz_rad_per_V == pytest.approx(2.7e-4, rel=1e-9)
    assert p.tau_amp_s == pytest.approx(1 / (2 * np.pi * 300.0), rel=1e-12)
    assert p.omega_pz_rad_s == pytest.approx(2e4 / np.sqrt(1 + 3.0), rel=1e-12)
    assert any("mirror inertia" in a for a in p.assumptions)


@pytest.mark.parametrize("params", [identified_parameters(), theoretical_parameters()])
def test_static_gain_resonance_and_phase(params):
    # Eq. (15): F(0) = G_pz; at w = w_pz the second-order factor is 1/(2 j zeta), so
    # |F| = G / (2 zeta sqrt(1 + (tau w)^2)) and arg F = -90 deg - atan(tau w).
    tf = fsm_transfer_function(params)
    g, w, z, tau = params.g_pz_rad_per_V, params.omega_pz_rad_s, params.zeta_pz, params.tau_amp_s
    assert complex(tf(0.0)).real == pytest.approx(g, rel=1e-12)
    h = complex(tf(1j * w))
    assert abs(h) == pytest.approx(g / (2 * z * np.sqrt(1 + (tau * w) ** 2)), rel=1e-10)
    assert np.degrees(np.angle(h)) == pytest.approx(-90.0 - np.degrees(np.arctan(tau * w)), abs=1e-8)
    # at the amplifier corner w = 1/tau the first-order factor is 1/(1 + j)
    wa = 1.0 / tau
    second = w * w / (w * w - wa * wa + 2j * z * w * wa)
    assert complex(tf(1j * wa)) == pytest.approx(g * second / (1 + 1j), rel=1e-10)
    assert tf.input_labels == ["v_in"] and tf.output_labels == ["theta_pz"]


def test_state_space_matches_transfer_function():
    p = identified_parameters()
    ss, tf = fsm_state_space(p), fsm_transfer_function(p)
    w = np.logspace(1, 5, 30)
    np.testing.assert_allclose(np.asarray(ss(1j * w)).ravel(), np.asarray(tf(1j * w)).ravel(), rtol=1e-9)
    assert ss.state_labels == ["v_amp", "theta_pz", "theta_pz_dot"]


def test_parameters_are_frozen_and_validated():
    p = identified_parameters()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.zeta_pz = 0.5  # type: ignore[misc]
    with pytest.raises(FsmParameterError, match="zeta_pz"):
        FsmParameters(1e-4, 1e-3, 2.0, 1e3, source="test")
    with pytest.raises(FsmParameterError, match="omega_pz_rad_s"):
        FsmParameters(1e-4, 1e-3, 0.3, -1.0, source="test")
    with pytest.raises(FsmParameterError, match="inertia_mirror_kg_m2"):
        theoretical_parameters(inertia_mirror_kg_m2=0.0)
