"""Tests of the continuous-time identification (SRIVC, frequency response) on the simulated bench."""

from __future__ import annotations

import numpy as np
import pytest

from mbs_jitter.fsm.bench import simulate_bench
from mbs_jitter.fsm.ident import (
    IdentificationError,
    fsm_parameters_from_estimate,
    srivc,
    tf_from_frequency_response,
)
from mbs_jitter.fsm.model import FsmParameters, fsm_transfer_function, identified_parameters

NAMES = ("g_pz_rad_per_V", "tau_amp_s", "zeta_pz", "omega_pz_rad_s")
EQ17 = identified_parameters()  # Eq. (17), the values to recover


def _rel_errors(est_params: FsmParameters) -> dict[str, float]:
    return {k: getattr(est_params, k) / getattr(EQ17, k) - 1.0 for k in NAMES}


@pytest.mark.parametrize("excitation", ["prbs", "chirp"])
def test_bench_recovers_eq17_within_2_percent_at_40_db(excitation):
    # Issue 8: recover Eq. 17's parameters within 2 % at 40 dB signal-to-noise; the reported standard
    # deviations must be consistent with the actual errors (|error| < 5 sigma) and small (< 1 %).
    data = simulate_bench(EQ17, excitation=excitation, snr_db=40.0, duration_s=0.5, seed=11)
    est = srivc(data.t_s, data.u, data.y, 3, 0, intersample=data.intersample)
    fsm = fsm_parameters_from_estimate(est)
    assert est.converged
    for name, err in _rel_errors(fsm.parameters).items():
        sd = fsm.std_of(name)
        assert abs(err) < 0.02, name
        assert 0.0 < sd < 0.01 * getattr(EQ17, name), name
        assert abs(err) * getattr(EQ17, name) < 5.0 * sd, name
    # 40 dB: the residual is the noise, the fit 100 (1 - 10^-2) = 99 %
    assert est.fit_percent == pytest.approx(99.0, abs=0.1)
    assert est.noise_variance == pytest.approx(data.noise_std**2, rel=0.05)


def test_noise_free_data_are_fitted_exactly():
    # exact zero-order-hold simulation of a zoh input: SRIVC's filters are exact on the samples
    data = simulate_bench(EQ17, snr_db=300.0, duration_s=0.2, seed=2)
    est = srivc(data.t_s, data.u, data.y, 3, 0)
    for name, err in _rel_errors(fsm_parameters_from_estimate(est).parameters).items():
        assert abs(err) < 1e-6, name


def test_std_scales_with_noise_and_estimate_stays_unbiased():
    # Lower SNR by 20 dB: noise x10, standard deviations ~x10 (linear in sigma), errors still within 5 sigma.
    hi = srivc(*_arrays(simulate_bench(EQ17, snr_db=40.0, duration_s=0.5, seed=5)), 3, 0)
    lo = srivc(*_arrays(simulate_bench(EQ17, snr_db=20.0, duration_s=0.5, seed=5)), 3, 0)
    f_hi, f_lo = fsm_parameters_from_estimate(hi), fsm_parameters_from_estimate(lo)
    for name in NAMES:
        ratio = f_lo.std_of(name) / f_hi.std_of(name)
        assert 7.0 < ratio < 14.0, name
        err = abs(getattr(f_lo.parameters, name) - getattr(EQ17, name))
        assert err < 5.0 * f_lo.std_of(name), name
        assert err < 0.05 * getattr(EQ17, name), name


def _arrays(d):
    return d.t_s, d.u, d.y


def test_second_order_with_a_zero():
    # G(s) = (2 s + 30) / (s^2 + 4 s + 100), PRBS at 200 Hz, exact zoh data, 60 dB noise: coefficients
    # within 1e-3 relative.
    import control

    from mbs_jitter._kernels.fsm import dlsim_kernel
    from scipy.signal import cont2discrete

    g = control.ss(control.tf([2.0, 30.0], [1.0, 4.0, 100.0]))
    fs = 200.0
    rng = np.random.default_rng(3)
    u = np.repeat(rng.integers(0, 2, 1000) * 2.0 - 1.0, 2)
    ad, bd, cd, dd, _ = cont2discrete((g.A, g.B, g.C, g.D), 1 / fs, method="zoh")
    y = dlsim_kernel(ad, bd, cd, dd, u[:, None])[:, 0]
    y = y + 1e-3 * np.std(y) * rng.standard_normal(y.size)
    t = np.arange(u.size) / fs
    est = srivc(t, u, y, 2, 1, svf_cutoff_rad_s=50.0)
    np.testing.assert_allclose(est.den, [1.0, 4.0, 100.0], rtol=1e-3)
    np.testing.assert_allclose(est.num, [2.0, 30.0], rtol=1e-3)


def test_delay_is_estimated():
    # a 3-sample (150 us) input delay is found to 1 % of a sample
    d = simulate_bench(EQ17, snr_db=40.0, duration_s=0.15, seed=4)
    y = np.concatenate([np.zeros(3), d.y[:-3]])
    est = srivc(d.t_s, d.u, y, 3, 0, estimate_delay=True, max_delay_s=3e-4)
    assert est.delay_s == pytest.approx(3 / 20e3, abs=0.01 / 20e3)
    assert abs(_rel_errors(fsm_parameters_from_estimate(est).parameters)["omega_pz_rad_s"]) < 0.02


def test_frequency_response_estimation():
    # exact data: recovery to 1e-8; 1 % complex noise: within 2 % with consistent std
    w = np.logspace(2, 4.5, 80)
    h = np.asarray(fsm_transfer_function(EQ17)(1j * w)).ravel() * np.exp(-1j * w * 2e-4)
    est = tf_from_frequency_response(w, h, 3, 0, delay_s=2e-4)
    for name, err in _rel_errors(fsm_parameters_from_estimate(est).parameters).items():
        assert abs(err) < 1e-8, name
    rng = np.random.default_rng(0)
    hn = h * (1 + 0.01 * (rng.standard_normal(w.size) + 1j * rng.standard_normal(w.size)))
    est = tf_from_frequency_response(w, hn, 3, 0, delay_s=2e-4)
    fsm = fsm_parameters_from_estimate(est)
    for name, err in _rel_errors(fsm.parameters).items():
        assert abs(err) < 0.02, name
        assert abs(err) * getattr(EQ17, name) < 5 * fsm.std_of(name), name
    assert est.frequency_response(w) == pytest.approx(h, rel=0.02)


def test_bad_identification_input():
    t = np.arange(100) * 1e-3
    u = np.sin(t * 50)
    with pytest.raises(IdentificationError, match="n_zeros"):
        srivc(t, u, u, 2, 3)
    with pytest.raises(IdentificationError, match="n_poles"):
        srivc(t, u, u, 0, 0)
    with pytest.raises(IdentificationError, match="uniformly"):
        srivc(t**1.01, u, u, 1, 0)
    with pytest.raises(IdentificationError, match="constant"):
        srivc(t, np.ones_like(t), u, 1, 0)
    with pytest.raises(IdentificationError, match="intersample"):
        srivc(t, u, u, 1, 0, intersample="cubic")
    with pytest.raises(IdentificationError, match="3 poles and 0 zeros"):
        fsm_parameters_from_estimate(srivc(t, u, u, 1, 0))
    with pytest.raises(IdentificationError, match="distinct"):
        tf_from_frequency_response([1.0, 1.0, 2.0, 3.0, 4.0], np.ones(5), 1, 0)
