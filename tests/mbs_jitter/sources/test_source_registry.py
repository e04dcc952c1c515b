"""A source kind defined here, outside the package: its table, its model and one registration.

The kind (a pump: one torque line along a fixed axis) is registered, a scenario file declares
it under ``[sources.pump.<name>]``, and the ``sources`` job budgets it. The rigid hub under the
PD of Eq. (14) gives the closed form of its line of sight: ``J theta'' = T - K_v theta' - K_v K_p
theta`` with ``K_p = w / (2 zeta)``, ``K_v = 2 zeta w J`` (:meth:`mbs_jitter.aocs.PDAttitudeControl.gains`),
so a torque line ``A sin(2 pi f t)`` about x gives ``|theta| = A / (J_x |w^2 - W^2 + 2 i zeta w W|)``,
``W = 2 pi f``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from pydantic import Field

from mbs_jitter.config._table import Table
from mbs_jitter.config.sources import SourcesConfig
from mbs_jitter.errors import ScenarioError
from mbs_jitter.jobs.sources import SourcesOptions, run_sources
from mbs_jitter.scenario import load_scenario
from mbs_jitter.sources import KINDS, LineSpectrum, SourceKind, register, source_set, unregister
from mbs_jitter.sources.model import Spectrum


class PumpConfig(Table):
    """``[sources.pump.<name>]``: one torque line."""

    frequency_hz: float = Field(..., gt=0.0)
    amplitude_N_m: float = Field(..., ge=0.0)
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)


@dataclass(frozen=True)
class Pump:
    """A torque ``A sin(2 pi f t)`` along a unit axis."""

    name: str
    frequency_hz: float
    amplitude_N_m: float
    axis: np.ndarray

    kind = "pump"
    stationary = True

    @property
    def spectrum(self) -> Spectrum:
        return "lines"

    def lines(self, com_m) -> LineSpectrum:
        p = np.concatenate([np.zeros(3), self.amplitude_N_m * self.axis]).astype(complex)
        return LineSpectrum(np.array([self.frequency_hz]), p[None, :], (f"{self.name} pump",))

    def wrench_history(self, t_s, com_m) -> np.ndarray:
        s = self.amplitude_N_m * np.sin(2.0 * math.pi * self.frequency_hz * np.asarray(t_s, float))
        return np.hstack([np.zeros((s.size, 3)), s[:, None] * self.axis[None, :]])

    def assumptions(self) -> tuple[str, ...]:
        return (f"{self.name}: pump torque {self.amplitude_N_m:g} N m at {self.frequency_hz:g} Hz",)


def _build(name: str, cfg: PumpConfig, sources: SourcesConfig, index: int) -> Pump:
    a = np.asarray(cfg.axis, float)
    return Pump(name, cfg.frequency_hz, cfg.amplitude_N_m, a / np.linalg.norm(a))


HUB = """
name = "hub with a pump"
[hub]
mass_kg = 2500.0
inertia_kg_m2 = [[4500.0, 0.0, 0.0], [0.0, 4000.0, 0.0], [0.0, 0.0, 3000.0]]
com_m = [0.0, 0.0, 0.0]
"""


@pytest.fixture
def pump_kind():
    kind = register(SourceKind("pump", "pump", PumpConfig, _build))
    yield kind
    unregister("pump")


def _scenario(tmp_path: Path, body: str):
    p = tmp_path / "pump.toml"
    p.write_text(HUB + body)
    return load_scenario(p)


def test_a_registered_kind_is_budgeted_as_its_closed_form(pump_kind, tmp_path):
    f, amp = 5.0, 0.02
    sc = _scenario(tmp_path, f"[sources.pump.p1]\nfrequency_hz = {f}\namplitude_N_m = {amp}\n")
    assert sc.sources.names == ("p1",) and isinstance(sc.sources.table("pump")["p1"], PumpConfig)
    assert source_set(sc.sources).kind("p1") == "pump"
    r = run_sources(sc, SourcesOptions(check_settle_s=0.0, check_record_s=2.0))
    assert r.sweep is None  # no wheel
    c = r.budget["p1"]
    assert c.kind == "pump"
    aocs = sc.tables()[1]
    w, zeta, big_w = aocs.w_des_rad_s, aocs.zeta, 2.0 * math.pi * f
    theta = amp / (4500.0 * abs(w * w - big_w ** 2 + 2j * zeta * w * big_w))
    np.testing.assert_allclose(c.line_los_rad[0], [theta, 0.0, 0.0], rtol=1e-9, atol=1e-9 * theta)
    assert c.metrics.ape.rms_exact()["x"] == pytest.approx(theta / math.sqrt(2.0), rel=1e-9)
    d = r.to_dict()
    line = d["budget"]["contributions"][0]["lines"]
    assert line["torque_amplitude_N_m"] == [[pytest.approx(amp, rel=1e-15), 0.0, 0.0]]
    assert line["force_amplitude_N"] == [[0.0, 0.0, 0.0]]
    # its time history through the same loop (2 s, ten periods) gives the frequency domain's RMS
    assert r.time_check.ratio_ape["x"] == pytest.approx(1.0, rel=1e-3)


def test_a_registered_kind_joins_the_tables_checks(pump_kind, tmp_path):
    with pytest.raises(ScenarioError, match=r"sources\.pump\.p1\.amplitude_N_m"):
        _scenario(tmp_path, "[sources.pump.p1]\nfrequency_hz = 5.0\namplitude_N_m = -1.0\n")
    cryo = ('[sources.harmonic.p1]\nkind = "torque"\ndirection = [1.0, 0.0, 0.0]\nfundamental_hz = 2.0\n'
            'harmonics = [1.0]\namplitudes = [0.01]\n')
    with pytest.raises(ScenarioError, match="unique across wheels, harmonic, broadband and pump: p1"):
        _scenario(tmp_path, cryo + "[sources.pump.p1]\nfrequency_hz = 5.0\namplitude_N_m = 1.0\n")
    with pytest.raises(ValueError, match="'pump' is already registered"):
        register(SourceKind("pump", "pump2", PumpConfig, _build))


def test_an_unregistered_table_is_refused(tmp_path):
    assert "pump" not in KINDS
    with pytest.raises(ScenarioError, match="pump"):
        _scenario(tmp_path, "[sources.pump.p1]\nfrequency_hz = 5.0\namplitude_N_m = 1.0\n")


def test_a_source_of_unknown_spectrum_is_refused(tmp_path):
    from mbs_jitter.budget.sources import frequency_source_budget, wrench_response
    from mbs_jitter.budget.closed_loop import BudgetInputError
    from mbs_jitter.scenario import build_spacecraft
    from mbs_jitter.sources import SourceSet

    @dataclass(frozen=True)
    class Odd(Pump):
        @property
        def spectrum(self):
            return "octave bands"

    sc = _scenario(tmp_path, "")
    sadm, aocs, _ = sc.tables()
    resp = wrench_response(build_spacecraft(sc), sadm, aocs)
    odd = SourceSet((Odd("o", 5.0, 1.0, np.array([1.0, 0.0, 0.0])),))
    with pytest.raises(BudgetInputError, match=r"o \('octave bands'\): a source's spectrum is one of lines, psd"):
        frequency_source_budget(resp, odd, window_s=0.1)


def test_every_built_in_model_implements_the_protocol():
    from mbs_jitter.sources.model import LineSource, PsdSource, Source

    sc = load_scenario(Path(__file__).resolve().parents[3] / "examples" / "wheels.toml")
    ss = source_set(sc.sources)
    assert [s.kind for s in ss.sources] == ["wheel"] * 4 + ["harmonic", "broadband"]
    assert [s.spectrum for s in ss.sources] == ["lines"] * 5 + ["psd"]

    def members(proto):
        return {n for c in proto.__mro__ if c not in (object,) and c.__module__ == "mbs_jitter.sources.model"
                for n in vars(c) if not n.startswith("_")}

    assert members(Source) == {"name", "kind", "spectrum", "stationary", "assumptions"}
    for s in ss.sources:
        need = members(LineSource if s.spectrum == "lines" else PsdSource)
        assert all(hasattr(s, n) for n in need), (s.name, sorted(n for n in need if not hasattr(s, n)))
        assert s.kind in KINDS and KINDS[s.kind].build is not None


class HissConfig(Table):
    """``[sources.hiss.<name>]``: a flat one-sided PSD of a torque about an axis, on a band."""

    psd_N2m2_per_hz: float = Field(..., gt=0.0)
    band_hz: tuple[float, float]
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)


@dataclass(frozen=True)
class Hiss:
    """A random torque of flat PSD ``S0`` on ``[f1, f2]`` (a cryocooler's broadband residual)."""

    name: str
    s0: float
    band_hz: tuple[float, float]
    axis: np.ndarray

    kind = "hiss"
    stationary = True

    @property
    def spectrum(self) -> Spectrum:
        return "psd"

    def psd(self, freq_hz) -> np.ndarray:
        f = np.asarray(freq_hz, float)
        return np.where((f >= self.band_hz[0]) & (f <= self.band_hz[1]), self.s0, 0.0)

    def direction_wrench(self, com_m) -> np.ndarray:
        return np.concatenate([np.zeros(3), self.axis])

    def realisation_lines(self, dt_s: float, n: int):
        f = np.fft.rfftfreq(n, dt_s)[1:-1]
        amp = np.sqrt(2.0 * self.psd(f) / (n * dt_s))
        ph = np.random.default_rng(5).uniform(0.0, 2.0 * math.pi, f.size)
        keep = amp > 0.0
        return f[keep], 1j * amp[keep] * np.exp(1j * ph[keep])

    def realisation(self, dt_s: float, n: int, t0_s: float = 0.0) -> np.ndarray:
        f, c = self.realisation_lines(dt_s, n)
        t = t0_s + dt_s * np.arange(n)
        return np.imag(np.exp(2j * math.pi * t[:, None] * f[None, :]) @ c)

    def assumptions(self) -> tuple[str, ...]:
        return (f"{self.name}: flat torque PSD {self.s0:g} (N m)^2/Hz on {self.band_hz} Hz",)


def test_a_registered_psd_kind_takes_the_psd_path(tmp_path):
    from scipy.integrate import quad

    register(SourceKind("hiss", "hiss", HissConfig,
                        lambda n, c, s, i: Hiss(n, c.psd_N2m2_per_hz, tuple(c.band_hz), np.asarray(c.axis, float))))
    try:
        s0, f1, f2 = 1e-6, 2.0, 20.0
        sc = _scenario(tmp_path, f"[sources.hiss.h1]\npsd_N2m2_per_hz = {s0}\nband_hz = [{f1}, {f2}]\n")
        r = run_sources(sc, SourcesOptions(check_settle_s=0.0, check_record_s=10.0))
    finally:
        unregister("hiss")
    c = r.budget["h1"]
    assert c.random and c.line_freq_hz.size == 0  # a PSD, not lines: its bound is 3 sigma
    aocs = sc.tables()[1]
    w, zeta = aocs.w_des_rad_s, aocs.zeta

    def h2(f):  # |theta / T|^2 of the rigid hub under the PD, about x
        big_w = 2 * math.pi * f
        return 1.0 / (4500.0 * abs(w * w - big_w ** 2 + 2j * zeta * w * big_w)) ** 2

    var = quad(lambda f: s0 * h2(f), f1, f2, epsabs=0.0, epsrel=1e-12)[0]
    assert c.variance_rad2("APE")["x"] == pytest.approx(var, rel=1e-4)
    assert c.rpe_peak_bound_rad["x"] == pytest.approx(3.0 * c.metrics.rpe.rms_exact()["x"], rel=1e-12)
    # its seeded record through the loop: the RMS of 10 s within 5 % of the frequency domain's
    assert r.time_check.ratio_ape["x"] == pytest.approx(1.0, abs=0.05)
