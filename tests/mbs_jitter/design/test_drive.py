"""The drive's closed forms: electrical power against the kernel's electrical input, and the ECSS torque margin."""

import math

import pytest

from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.design.drive import copper_loss_W, drive_power_W, torque_margin


def _kernel_power_W(cfg: SadmConfig) -> float:
    """The kernel's mean electrical input (channel electrical_in_J, both phases) over the run's second half, every wing."""
    from mbs_jitter.sadm.simulate import simulate_rigid

    run = simulate_rigid(cfg)
    k0 = run.time_s.size // 2
    span = run.time_s[-1] - run.time_s[k0]
    return sum((e[-1] - e[k0]) / span for e in (run.signal("electrical_in_J", wing=w) for w in range(cfg.n_wings)))


@pytest.mark.parametrize("fidelity", ["ideal", "averaged", "switched"])
@pytest.mark.parametrize("mu,i_peak", [(1, 2.5), (4, 2.5), (16, 1.0)])
def test_closed_form_power_is_the_kernels_electrical_input(fidelity, mu, i_peak):
    # n_wings R I_peak^2: i_A^2 + i_B^2 = I_peak^2 at every micro-step (Eq. 11); the kernel integrates
    # v i of both phases of both motors: measured within 0.15 %, the switched bridges' ripple included
    cfg = SadmConfig(fidelity=fidelity, duration_s=4.0, mu=mu, i_peak_A=i_peak)
    assert copper_loss_W(cfg) == pytest.approx(2 * 20.0 * i_peak ** 2, rel=1e-15)
    assert drive_power_W(cfg) == pytest.approx(_kernel_power_W(cfg), rel=5e-3)


def test_power_falls_with_the_square_of_the_current():
    a, b = SadmConfig(i_peak_A=2.0), SadmConfig(i_peak_A=1.0)
    assert copper_loss_W(a) / copper_loss_W(b) == pytest.approx(4.0, rel=1e-15)


def test_torque_margin_of_the_reference_drive_by_hand():
    # the reference drive (SadmConfig defaults), ECSS-E-ST-33-01C motorisation rule as stated in the module:
    # w_out = 0.0042 deg/s = 7.3304e-5 rad/s, w_m = 180 w_out = 1.31947e-2 rad/s
    # friction = 2e-3 + 1e-4 w_m + (0.2 + 2 w_out) / 180 = 3.113243e-3 N m; detent 0.02 N m
    # inertia: (5e-5 + 13.55 / 180^2) kg m^2 x w_m x f_mu (4 x 0.0042 x 180 / 1 = 3.024 Hz) = 1.86819e-5 N m
    # required = 2 (3 x 3.113243e-3 + 3 x 0.02) + 1.1 x 1.86819e-5 = 0.1387000 N m
    # available = p Psi_m I_peak = 90 x 2.78e-3 x 2.5 = 0.6255 N m -> margin 0.6255 / 0.1387000 - 1 = 3.509733
    tm = torque_margin(SadmConfig())
    assert tm.available_N_m == pytest.approx(0.6255, rel=1e-12)
    assert tm.friction_N_m == pytest.approx(3.113243e-3, rel=1e-6)
    assert tm.inertia_N_m == pytest.approx(1.86819e-5, rel=1e-5)
    assert tm.required_N_m == pytest.approx(0.1387000, rel=1e-6)
    assert tm.margin == pytest.approx(3.509733, rel=1e-6)
    assert "ECSS-E-ST-33-01C" in tm.rule


def test_torque_margin_crosses_zero_at_the_current_that_just_holds_the_resistive_torques():
    # margin 0 where p Psi_m I = required: I = 0.1387000 / (90 x 2.78e-3) = 0.55436 A
    i0 = 0.1387000 / (90 * 2.78e-3)
    assert torque_margin(SadmConfig(i_peak_A=i0 * 0.99)).margin < 0 < torque_margin(SadmConfig(i_peak_A=i0 * 1.01)).margin
    assert torque_margin(SadmConfig(i_peak_A=i0)).margin == pytest.approx(0.0, abs=1e-5)
    assert math.isfinite(torque_margin(SadmConfig(k_detent_N_m=0.0)).margin)
