"""Tests of the PI synthesis per CCD delay and of the exact-delay margins."""

from __future__ import annotations

import control
import numpy as np
import pytest

from mbs_jitter.fsm.design import (
    DesignRequirements,
    check_margins_time_domain,
    closed_loop_poles,
    loop_margins,
    open_loop_frequency_response,
    synthesize_pi,
    synthesize_pi_per_delay,
)
from mbs_jitter.fsm.loop import CcdParameters, FsmLoop, PiGains, open_loop_response
from mbs_jitter.fsm.model import FsmParameterError, fsm_transfer_function, identified_parameters

DELAYS_S = (1e-3, 10e-3, 20e-3)  # paper section 4.3


@pytest.fixture(scope="module")
def designs():
    # the paper's literal camera (continuous low-pass at 10 Hz and pure delay): the designs as before
    return synthesize_pi_per_delay(identified_parameters(), DELAYS_S, camera_model="paper-lowpass")


def test_paper_lowpass_gives_the_former_designs(designs):
    # the designs of the paper-lowpass camera are those the README quoted before the sampled camera:
    # 1 ms: crossover 53.9 Hz, PM 47.2 deg, GM 10.2 dB; 10 ms: 7.8 Hz; 20 ms: 3.9 Hz
    d1, d10, d20 = (d.to_dict() for d in designs)
    assert d1["camera_model"] == "paper-lowpass" and d1["ccd_bandwidth_hz"] == 10.0
    assert d1["crossover_hz"] == pytest.approx(53.9, abs=0.05)
    assert d1["pm_deg"] == pytest.approx(47.2, abs=0.05) and d1["gm_db"] == pytest.approx(10.2, abs=0.05)
    assert d10["crossover_hz"] == pytest.approx(7.8, abs=0.05)
    assert d20["crossover_hz"] == pytest.approx(3.9, abs=0.05)


def test_designs_meet_the_requirements(designs):
    # paper section 4.3: PM > 45 deg, GM > 6 dB, damping about 0.7
    for d in designs:
        assert d.margins.pm_deg >= 45.0 - 1e-6
        assert d.margins.gm_db >= 6.0 - 1e-6
        assert d.damping == pytest.approx(0.7, abs=5e-3)
        assert d.meets_requirements()
    # a longer delay leaves less bandwidth
    bw = [d.bandwidth_rad_s for d in designs]
    wc = [d.margins.crossover_rad_s for d in designs]
    assert bw[0] > bw[1] > bw[2] and wc[0] > wc[1] > wc[2]


def test_design_is_the_highest_gain_meeting_them(designs):
    # 5 % more gain (same zero) must violate a requirement: the design sits on the boundary.
    d = designs[1]
    loop = d.loop.with_gains(PiGains(1.05 * d.gains.kp_V_per_rad, 1.05 * d.gains.ki_V_per_rad_s))
    m = loop_margins(loop)
    poles = closed_loop_poles(loop, 5 * m.crossover_rad_s)
    damping = float(np.min(-poles.real / np.abs(poles)))
    assert damping < 0.7 or m.pm_deg < 45.0 or m.gm_db < 6.0


def _pade_loop(loop: FsmLoop, order: int) -> control.TransferFunction:
    num, den = control.pade(loop.ccd.delay_s, order)
    pi = control.tf([loop.gains.kp_V_per_rad, loop.gains.ki_V_per_rad_s], [1.0, 0.0])
    ccd = control.tf([1.0], [loop.ccd.time_constant_s, 1.0])
    return pi * 0.5 * fsm_transfer_function(loop.mirror) * 2.0 * ccd * control.tf(num, den)


@pytest.mark.parametrize("i", [0, 1, 2])
def test_exact_margins_agree_with_a_high_order_pade_model(designs, i):
    # Independent check: python-control's margins of the loop with a Pade(10) delay (accurate well
    # beyond the phase crossover, where w tau < 10) agree with the exact-delay margins.
    d = designs[i]
    gm, pm, wpc, wc = control.margin(_pade_loop(d.loop, 10))
    assert pm == pytest.approx(d.margins.pm_deg, abs=0.05)
    assert 20 * np.log10(gm) == pytest.approx(d.margins.gm_db, abs=0.02)
    assert wc == pytest.approx(d.margins.crossover_rad_s, rel=1e-4)
    assert wpc == pytest.approx(d.margins.phase_crossover_rad_s, rel=1e-3)


def test_margin_definitions_on_the_response(designs):
    # |L(j wc)| = 1 and arg L(j wc) = -180 + PM; |L(j wpc)| = 10^(-GM/20) with arg = -180 (mod 360)
    d = designs[2]
    m = d.margins
    lc = complex(open_loop_response(d.loop, 1j * m.crossover_rad_s))
    assert abs(lc) == pytest.approx(1.0, rel=1e-9)
    assert np.degrees(np.angle(lc)) == pytest.approx(-180.0 + m.pm_deg, abs=1e-6)
    lp = complex(open_loop_response(d.loop, 1j * m.phase_crossover_rad_s))
    assert abs(lp) == pytest.approx(10 ** (-m.gm_db / 20), rel=1e-8)
    assert abs(np.angle(-lp)) < 1e-8
    assert m.delay_margin_s == pytest.approx(np.radians(m.pm_deg) / m.crossover_rad_s, rel=1e-12)


def test_closed_loop_poles_are_roots_with_the_exact_delay(designs):
    d = designs[1]
    poles = closed_loop_poles(d.loop, 5 * d.margins.crossover_rad_s)
    assert poles.size >= 2
    np.testing.assert_allclose(np.abs(1 + open_loop_response(d.loop, poles)), 0.0, atol=1e-6)
    assert np.all(poles.real < 0)


@pytest.mark.parametrize("i", [0, 1, 2])
def test_margins_checked_by_fine_time_domain_simulation(designs, i):
    # Gain (or extra delay) 5 % below its margin: the loop decays; 5 % above: it grows.
    chk = check_margins_time_domain(designs[i], dt_s=1e-4, factor=0.05)
    assert chk.growth_gain_below < 1.0 < chk.growth_gain_above
    assert chk.growth_delay_below < 1.0 < chk.growth_delay_above
    assert chk.consistent()


def test_frequency_response_for_plots(designs):
    r = open_loop_frequency_response(designs[0])
    assert r.omega_rad_s.shape == r.magnitude_db.shape == r.phase_deg.shape
    i = int(np.argmin(np.abs(r.omega_rad_s - designs[0].margins.crossover_rad_s)))
    assert r.magnitude_db[i] == pytest.approx(0.0, abs=0.1)
    assert r.phase_deg[i] == pytest.approx(-180 + designs[0].margins.pm_deg, abs=0.5)
    row = designs[0].to_dict()
    assert {"delay_ms", "kp", "ki", "pm_deg", "gm_db", "crossover_hz"} <= set(row)
    assert row["delay_ms"] == pytest.approx(1.0, rel=1e-12)


def test_requirements_validated():
    with pytest.raises(FsmParameterError, match="pm_min_deg"):
        DesignRequirements(pm_min_deg=120.0)
    with pytest.raises(FsmParameterError, match="damping_min"):
        DesignRequirements(damping_min=1.5)
    with pytest.raises(FsmParameterError, match="omega_z"):
        synthesize_pi(identified_parameters(), CcdParameters(1e-3, model="paper-lowpass"), omega_z_rad_s=[-1.0])
