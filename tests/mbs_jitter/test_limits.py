"""The shared literals and bounds (:mod:`mbs_jitter.config.limits`) are the single source of their values.

Three kinds of evidence:

- a probe run in a fresh interpreter, once as the code is and once with every limit of the module
  set to another value (and a literal given another member) before anything else is imported:
  the tables' pydantic bounds, the jobs' option checks, the library's own checks (the mirror's
  camera, the pointing metrics' conventions) and the command line's help texts all follow;
- the window conventions are exactly what the pointing metrics compute;
- an AST scan of the package: no numeric bound on a key or option of these quantities, no copy of
  a literal's members, no rpm factor and no message spelling such a bound is written elsewhere.

This module imports nothing of the project at its top but the limits themselves: the probe must
set them before any user of them is imported.
"""

from __future__ import annotations

import ast
import json
import math
import re
import subprocess
import sys
from pathlib import Path
from typing import get_args

import numpy as np
import pytest

import mbs_jitter.config.limits as L

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "mbs_jitter"
LIMITS_FILE = "mbs_jitter/config/limits.py"

#: every bound of the module set to another value, for the probe (each keeps the defaults valid)
PERTURBED = {
    "MIN_MU": 0, "MAX_MU": 200, "MIN_N_RED": 0.5, "MAX_N_RED": 9.0e4, "MAX_N_WINGS": 3, "MAX_SADM_DURATION_S": 9.0e5,
    "MAX_CASE_DURATION_S": 9.0e4, "MAX_FSM_DELAY_MS": 90.0, "MAX_FSM_FRAME_RATE_HZ": 900.0, "MAX_CHECK_SAMPLES": 900,
    "MAX_ANGLE_DEG": 350.0, "MAX_MODE_FREQUENCY_HZ": 9.0e4, "MAX_SOURCE_FREQUENCY_HZ": 9.0e3,
    "MAX_GRID_ID": 12_345_678, "RPM_TO_RAD_S": 0.2,
    "MAX_LIST_ENTRIES": 50, "MAX_HARMONICS": 150, "MAX_MODES": 1500, "MAX_TOML_DEPTH": 20, "MIN_WINDOW_STEPS": 3,
    "MAX_SCENARIO_BYTES": 32 * 1024 ** 2, "MAX_CSV_BYTES": 16 * 1024 ** 2,
    "MAX_PSD_POINTS": 5000, "MAX_SCHEDULE_ENTRIES": 500, "MAX_SAMPLES": 50_000, "MAX_RESULT_BYTES": 2 * 1024 ** 3,
    "MIN_BENCH_STEP_S": 2.0e-6, "MAX_BENCH_VALUE": 1.0e90, "MIN_CARRIER_OVER_LOOP": 12.0,
}

#: the probe: checks every user of a limit against the module's current values; prints the failures
PROBE = r'''
import json, math, sys
from typing import Annotated, Literal, get_args, get_origin

import mbs_jitter.config.limits as L

if sys.argv[1] != "as-is":
    for name, value in json.loads(sys.argv[1]).items():
        setattr(L, name, value)
    L.Convention = Literal["all", "centred", "trailing", "disjoint", "probe"]
    L.CONVENTIONS = get_args(L.Convention)
    L.CameraModel = Literal["sampled", "paper-lowpass", "probe"]
    L.CAMERA_MODELS = get_args(L.CameraModel)
    L.Fidelity = Literal["switched", "averaged", "ideal", "averaged-multirate", "probe"]
    L.FIDELITIES = get_args(L.Fidelity)
    L.CampaignPlan = Literal["random", "lhs", "grid", "probe"]
    L.CAMPAIGN_PLANS = get_args(L.CampaignPlan)
    L.CampaignMetric = Literal["time", "fast", "both", "probe"]
    L.CAMPAIGN_METRICS = get_args(L.CampaignMetric)

failures = []


def check(label, observed, expected):
    if observed != expected:
        failures.append([label, repr(observed), repr(expected)])


def refusal(make):
    """The message of the error ``make()`` raises, None when it is accepted."""
    try:
        make()
    except Exception as exc:  # the options, the tables and the loop each raise their own ValueError
        return str(exc)
    return None


def bounded(label, make, at, beyond, words):
    """``make(at)`` is accepted and ``make(beyond)`` refused with ``words`` in the message."""
    check(f"{label} accepts {at!r}", refusal(lambda: make(at)), None)
    message = refusal(lambda: make(beyond)) or ""
    check(f"{label} refuses {beyond!r} naming {words!r}", words in message, True)


def bounds(model, name):
    """The ge/le/gt/lt bounds of a field, its own or its items' (tuple[Annotated[..., Field(...)], ...])."""
    from pydantic.fields import FieldInfo

    found = {}

    def visit(meta):
        for m in meta:
            if isinstance(m, FieldInfo):
                visit(m.metadata)
                continue
            for k in ("ge", "le", "gt", "lt"):
                if getattr(m, k, None) is not None:
                    found[k] = getattr(m, k)

    def walk(tp):
        if get_origin(tp) is Annotated:
            walk(get_args(tp)[0])
            visit(get_args(tp)[1:])
        else:
            for a in get_args(tp):
                walk(a)

    field = model.model_fields[name]
    visit(field.metadata)
    walk(field.annotation)
    return found


def literal(model, name):
    out = []

    def walk(tp):
        if get_origin(tp) is Literal:
            out.extend(get_args(tp))
        else:
            for a in get_args(tp):
                walk(a)

    walk(model.model_fields[name].annotation)
    return tuple(out)


# ---------------------------------------------------------------- the tables
from mbs_jitter.config.budget import BudgetConfig
from mbs_jitter.config.campaign import CampaignConfig
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.config import sources as S
from mbs_jitter import scenario as scn

A = L.MAX_ANGLE_DEG
FIELDS = [
    (SadmConfig, "mu", {"ge": L.MIN_MU, "le": L.MAX_MU}),
    (SadmConfig, "n_red", {"ge": L.MIN_N_RED, "le": L.MAX_N_RED}),
    (SadmConfig, "n_wings", {"le": L.MAX_N_WINGS}),
    (SadmConfig, "duration_s", {"le": L.MAX_SADM_DURATION_S}),
    (BudgetConfig, "mu", {"ge": L.MIN_MU, "le": L.MAX_MU}),
    (BudgetConfig, "n_red", {"ge": L.MIN_N_RED, "le": L.MAX_N_RED}),
    (BudgetConfig, "fsm_mu", {"ge": L.MIN_MU}),
    (BudgetConfig, "fsm_n_red", {"ge": L.MIN_N_RED}),
    (BudgetConfig, "duration_s", {"le": L.MAX_CASE_DURATION_S}),
    (BudgetConfig, "fsm_frame_rate_hz", {"le": L.MAX_FSM_FRAME_RATE_HZ}),
    (CampaignConfig, "record_s", {"le": L.MAX_CASE_DURATION_S}),
    (CampaignConfig, "settle_s", {"le": L.MAX_CASE_DURATION_S}),
    (CampaignConfig, "time_duration_s", {"le": L.MAX_CASE_DURATION_S}),
    (CampaignConfig, "time_settle_s", {"le": L.MAX_CASE_DURATION_S}),
    (CampaignConfig, "fsm_switch_on_s", {"le": L.MAX_CASE_DURATION_S}),
    (CampaignConfig, "check_samples", {"le": L.MAX_CHECK_SAMPLES}),
    (CampaignConfig, "fsm_delay_ms", {"le": L.MAX_FSM_DELAY_MS}),
    (CampaignConfig, "fsm_frame_rate_hz", {"le": L.MAX_FSM_FRAME_RATE_HZ}),
    (scn.ModalConfig, "frequencies_hz", {"le": L.MAX_MODE_FREQUENCY_HZ}),
    (scn.RotationConfig, "angle_deg", {"ge": -A, "le": A}),
    (scn.RevoluteJointConfig, "tilt_deg", {"ge": -A, "le": A}),
    (scn.CmgJointConfig, "gimbal_deg", {"ge": -A, "le": A}),
    (S.HarmonicSeries, "phases_deg", {"ge": -A, "le": A}),
    (S.HarmonicSourceConfig, "phases_deg", {"ge": -A, "le": A}),
    (S.RockingMode, "frequency_hz", {"le": L.MAX_SOURCE_FREQUENCY_HZ}),
    (S.TranslationMode, "frequency_hz", {"le": L.MAX_SOURCE_FREQUENCY_HZ}),
    (S.HarmonicSourceConfig, "fundamental_hz", {"le": L.MAX_SOURCE_FREQUENCY_HZ}),
    (S.BroadbandSourceConfig, "freq_hz", {"le": L.MAX_SOURCE_FREQUENCY_HZ}),
]
for model, name, expected in FIELDS:
    found = bounds(model, name)
    check(f"{model.__name__}.{name} bounds", {k: found.get(k) for k in expected}, expected)

for model, name, members in ((BudgetConfig, "convention", L.CONVENTIONS), (BudgetConfig, "fsm_camera", L.CAMERA_MODELS),
                             (CampaignConfig, "fsm_camera", L.CAMERA_MODELS), (CampaignConfig, "plan", L.CAMPAIGN_PLANS),
                             (CampaignConfig, "metric", L.CAMPAIGN_METRICS), (SadmConfig, "fidelity", L.FIDELITIES)):
    check(f"{model.__name__}.{name} members", literal(model, name), members)
check("BudgetConfig.convention default", BudgetConfig.model_fields["convention"].default, L.DEFAULT_CONVENTION)
check("BudgetConfig.fsm_camera default", BudgetConfig.model_fields["fsm_camera"].default, L.DEFAULT_CAMERA_MODEL)
bounded("[budget] fsm_delays_ms", lambda d: BudgetConfig(fsm_delays_ms=(d,)), L.MAX_FSM_DELAY_MS,
        L.MAX_FSM_DELAY_MS + 1.0, f"{L.MAX_FSM_DELAY_MS:g}] ms")
bounded("[campaign] a varied fsm_delay_ms",
        lambda d: CampaignConfig(parameters={"fsm_delay_ms": {"low": 0.0, "high": d}}), L.MAX_FSM_DELAY_MS,
        L.MAX_FSM_DELAY_MS + 1.0, f"{L.MAX_FSM_DELAY_MS:g}]")
bounded("[campaign] a varied fsm_frame_rate_hz",
        lambda f: CampaignConfig(parameters={"fsm_frame_rate_hz": {"low": 1.0, "high": f}}, fsm_delay_ms=1.0),
        L.MAX_FSM_FRAME_RATE_HZ, L.MAX_FSM_FRAME_RATE_HZ + 1.0, f"{L.MAX_FSM_FRAME_RATE_HZ:g}]")
series = S.HarmonicSeries(harmonics=(1.0,), coefficients=(1.0,), unit="N/rpm^2")
check("N/rpm^2 coefficients in SI", math.isclose(float(series.coefficients_si()[0]), 1.0 / L.RPM_TO_RAD_S ** 2), True)

# ---------------------------------------------------------------- the library's own checks
from mbs_jitter import pointing
from mbs_jitter.fsm.loop import CcdParameters
from mbs_jitter.sources.wheel import SpeedProfile

check("pointing.CONVENTIONS", pointing.CONVENTIONS, L.CONVENTIONS)
check("pointing.DEFAULT_CONVENTION", pointing.DEFAULT_CONVENTION, L.DEFAULT_CONVENTION)
for c in L.CONVENTIONS:
    check(f"pointing accepts {c!r}", refusal(lambda: pointing._check_convention(c)), None)
check("pointing refuses 'sliding'", refusal(lambda: pointing._check_convention("sliding")) is not None, True)
for m in L.CAMERA_MODELS:
    check(f"CcdParameters accepts {m!r}", refusal(lambda: CcdParameters(delay_s=0.0, model=m)), None)
bounded("CcdParameters frame_rate_hz", lambda f: CcdParameters(delay_s=0.0, frame_rate_hz=f), L.MAX_FSM_FRAME_RATE_HZ,
        L.MAX_FSM_FRAME_RATE_HZ + 1.0, f"{L.MAX_FSM_FRAME_RATE_HZ:g}] frames/s")
check("SpeedProfile.constant(60 rpm)", math.isclose(SpeedProfile.constant(60.0).w0_rad_s, 60.0 * L.RPM_TO_RAD_S), True)

# ---------------------------------------------------------------- the jobs' options
from mbs_jitter.jobs.calibrate import CalibrateOptions
from mbs_jitter.jobs.campaign import CampaignOptions
from mbs_jitter.jobs.fsm import FsmOptions
from mbs_jitter.jobs.hifi import HifiOptions
from mbs_jitter.jobs.lft import LftOptions
from mbs_jitter.jobs.model import ModelOptions
from mbs_jitter.jobs.nastran import NastranOptions
from mbs_jitter.jobs.sadm import SadmOptions
from mbs_jitter.jobs.view import ViewOptions
from mbs_jitter.jobs.sources import SourcesOptions
from nastran_io.units import UNIT_PRESETS

bounded("--mu", lambda m: SadmOptions(mu=m), L.MAX_MU, L.MAX_MU + 1, f"{L.MAX_MU:g}]")
bounded("--mu (low)", lambda m: SadmOptions(mu=m), L.MIN_MU, L.MIN_MU - 1, f"[{L.MIN_MU:g}, ")
bounded("--n-red", lambda n: SadmOptions(n_red=n), L.MAX_N_RED, 2.0 * L.MAX_N_RED, f"{L.MAX_N_RED:g}]")
bounded("--n-red (low)", lambda n: SadmOptions(n_red=n), L.MIN_N_RED, 0.5 * L.MIN_N_RED, f"[{L.MIN_N_RED:g}, ")
bounded("--n-wings", lambda n: SadmOptions(n_wings=n), L.MAX_N_WINGS, L.MAX_N_WINGS + 1, f"{L.MAX_N_WINGS:g}]")
bounded("sadm --duration-s", lambda d: SadmOptions(duration_s=d), L.MAX_SADM_DURATION_S, 2.0 * L.MAX_SADM_DURATION_S,
        f"{L.MAX_SADM_DURATION_S:g}] s")
bounded("--skip-s", lambda d: SadmOptions(skip_s=d), L.MAX_SADM_DURATION_S, 2.0 * L.MAX_SADM_DURATION_S,
        f"{L.MAX_SADM_DURATION_S:g}] s")
for f in L.FIDELITIES:
    check(f"--fidelity {f}", refusal(lambda: SadmOptions(fidelity=f)), None)
bounded("--sadm-mu", lambda m: SourcesOptions(sadm_mu=m), L.MAX_MU, L.MAX_MU + 1, f"{L.MAX_MU:g}]")
bounded("--delays-ms", lambda d: FsmOptions(delays_ms=(d,)), L.MAX_FSM_DELAY_MS, L.MAX_FSM_DELAY_MS + 1.0,
        f"{L.MAX_FSM_DELAY_MS:g}] ms")
bounded("--frame-rate-hz", lambda f: FsmOptions(frame_rate_hz=f), L.MAX_FSM_FRAME_RATE_HZ,
        L.MAX_FSM_FRAME_RATE_HZ + 1.0, f"{L.MAX_FSM_FRAME_RATE_HZ:g}] frames/s")
bounded("fsm --duration-s", lambda d: FsmOptions(duration_s=d), L.MAX_CASE_DURATION_S, 2.0 * L.MAX_CASE_DURATION_S,
        f"{L.MAX_CASE_DURATION_S:g}] s")
bounded("--switch-on-s", lambda d: FsmOptions(switch_on_s=d), L.MAX_CASE_DURATION_S, 2.0 * L.MAX_CASE_DURATION_S,
        f"{L.MAX_CASE_DURATION_S:g}] s")
for m in L.CAMERA_MODELS:
    check(f"--camera {m}", refusal(lambda: FsmOptions(camera=m)), None)
bounded("--check-samples", lambda n: CampaignOptions(check_samples=n), L.MAX_CHECK_SAMPLES, L.MAX_CHECK_SAMPLES + 1,
        f"{L.MAX_CHECK_SAMPLES:g}]")
for p in L.CAMPAIGN_PLANS:
    check(f"--plan {p}", refusal(lambda: CampaignOptions(plan=p)), None)
for m in L.CAMPAIGN_METRICS:
    check(f"--metric {m}", refusal(lambda: CampaignOptions(metric=m)), None)
bounded("lft --duration-s", lambda d: LftOptions(duration_s=d), L.MAX_CASE_DURATION_S, 2.0 * L.MAX_CASE_DURATION_S,
        f"{L.MAX_CASE_DURATION_S:g}] s")
bounded("lft --settle-s", lambda d: LftOptions(settle_s=d, time_domain=False), L.MAX_CASE_DURATION_S,
        2.0 * L.MAX_CASE_DURATION_S, f"{L.MAX_CASE_DURATION_S:g}] s")
bounded("calibrate --duration-s", lambda d: CalibrateOptions(duration_s=d), L.MAX_CASE_DURATION_S,
        2.0 * L.MAX_CASE_DURATION_S, f"{L.MAX_CASE_DURATION_S:g}] s")
bounded("model --tilt-deg", lambda t: ModelOptions(tilts_deg=(t,)), -A, -A - 1.0, f"[{-A:g}, {A:g}] deg")
bounded("view --tilt-deg", lambda t: ViewOptions(tilt_deg=t), A, A + 1.0, f"[{-A:g}, {A:g}] deg")
bounded("hifi --compare-tilts", lambda t: HifiOptions(compare_tilts_deg=(t,)), A, A + 1.0, f"[{-A:g}, {A:g}] deg")
bounded("hifi --slew-deg", lambda t: HifiOptions(slew_deg=t), A, A + 1.0, f"{A:g}] deg")
units = next(iter(UNIT_PRESETS))
bounded("nastran --interface", lambda g: NastranOptions(interface_grid=g, units=units), L.MAX_GRID_ID,
        L.MAX_GRID_ID + 1, f"{L.MAX_GRID_ID:g}]")
bounded("nastran --n-modes", lambda n: NastranOptions(interface_grid=1, units=units, n_modes=n), L.MAX_GRID_ID,
        L.MAX_GRID_ID + 1, f"{L.MAX_GRID_ID:g}]")
import mbs_jitter.jobs.view as jobs_view
check("view --interface-grid's bound", jobs_view.MAX_GRID_ID, L.MAX_GRID_ID)

# ---------------------------------------------------------------- sizes checked before any work
import contextlib, io, os, tempfile
from pathlib import Path

bounded("[budget] mu entries", lambda n: BudgetConfig(mu=tuple(range(1, n + 1))), L.MAX_LIST_ENTRIES,
        L.MAX_LIST_ENTRIES + 1, f"at most {L.MAX_LIST_ENTRIES} item")
bounded("[budget] window_s steps", lambda k: BudgetConfig(window_s=k * 2e-4, structure_dt_s=2e-4), L.MIN_WINDOW_STEPS,
        L.MIN_WINDOW_STEPS - 1, f"at least {L.MIN_WINDOW_STEPS} steps")
bounded("harmonic series", lambda n: S.HarmonicSeries(harmonics=tuple(1.0 + 0.01 * i for i in range(n)),
                                                       coefficients=(1e-6,) * n, unit="kg m"),
        L.MAX_HARMONICS, L.MAX_HARMONICS + 1, f"at most {L.MAX_HARMONICS} item")
bounded("typed-in modes", lambda n: scn.ModalConfig(mass_kg=1.0, com_m=[0.0, 0.0, 0.0],
                                                    inertia_com_kg_m2=[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                                                    frequencies_hz=[10.0] * n, zeta=0.01,
                                                    participation=[[0.0] * 6] * n),
        L.MAX_MODES, L.MAX_MODES + 1, f"at most {L.MAX_MODES} item")


def _list_refusal(n):
    from mbs_jitter.cli._common import parse_list

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        try:
            parse_list(",".join(str(i) for i in range(1, n + 1)), int, "--mu")
        except BaseException:
            return err.getvalue()
    return None


check("--mu accepts MAX_LIST_ENTRIES", _list_refusal(L.MAX_LIST_ENTRIES), None)
check("--mu refuses beyond", f"at most {L.MAX_LIST_ENTRIES}" in (_list_refusal(L.MAX_LIST_ENTRIES + 1) or ""), True)

with tempfile.TemporaryDirectory() as tmp:
    deep = Path(tmp) / "deep.toml"
    for depth, refused in ((L.MAX_TOML_DEPTH, False), (L.MAX_TOML_DEPTH + 1, True)):
        deep.write_text("a = " + "[" * (depth - 1) + "]" * (depth - 1) + "\n")
        message = refusal(lambda: scn.load_scenario(deep)) or ""
        check(f"scenario depth {depth}", f"more than {L.MAX_TOML_DEPTH} levels" in message, refused)
    big = Path(tmp) / "big.toml"
    with open(big, "wb") as f:
        f.truncate(L.MAX_SCENARIO_BYTES + 1)   # sparse: refused by its size, unread
    check("scenario bytes", f"the {L.MAX_SCENARIO_BYTES} bytes" in (refusal(lambda: scn.load_scenario(big)) or ""),
          True)
    csv = Path(tmp) / "rf.csv"
    with open(csv, "wb") as f:
        f.truncate(L.MAX_CSV_BYTES + 1)
    table = Path(tmp) / "s.toml"
    table.write_text('name = "w"\n[hub]\nmass_kg = 1.0\ninertia_kg_m2 = [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]\n'
                     '[sources.wheel_models.m]\npolar_inertia_kg_m2 = 0.05\n'
                     'radial_force = { file = "rf.csv", unit = "kg m" }\n')
    check("CSV bytes", f"the {L.MAX_CSV_BYTES} bytes" in (refusal(lambda: scn.load_scenario(table)) or ""), True)

bounded("PSD table points", lambda n: S.BroadbandSourceConfig(
            kind="torque", direction=(0.0, 1.0, 0.0), freq_hz=tuple(1.0 + 0.1 * i for i in range(n)), psd=(1e-9,) * n),
        L.MAX_PSD_POINTS, L.MAX_PSD_POINTS + 1, f"at most {L.MAX_PSD_POINTS} item")
bounded("[sadm] speed_schedule entries", lambda n: SadmConfig(speed_schedule=tuple((1.0 + i, 0.004) for i in range(n))),
        L.MAX_SCHEDULE_ENTRIES, L.MAX_SCHEDULE_ENTRIES + 1, f"at most {L.MAX_SCHEDULE_ENTRIES} item")
bounded("--samples", lambda n: CampaignOptions(samples=n), L.MAX_SAMPLES, L.MAX_SAMPLES + 1, f"at most {L.MAX_SAMPLES}")
# the fast fidelity's carrier bound f_pwm >= MIN_CARRIER_OVER_LOOP kp / (2 pi L), on kp at the reference
# f_pwm = 10 kHz and L = 0.05 H: kp at most 2 pi 0.05 1e4 / MIN_CARRIER_OVER_LOOP
_kp_max = 2.0 * math.pi * 0.05 * 1.0e4 / L.MIN_CARRIER_OVER_LOOP
bounded("[sadm] averaged-multirate carrier", lambda kp: SadmConfig(fidelity="averaged-multirate", kp_V_per_A=kp),
        0.999 * _kp_max, 1.001 * _kp_max, f"needs f_pwm_hz >= {L.MIN_CARRIER_OVER_LOOP:g} kp_V_per_A")

with tempfile.TemporaryDirectory() as tmp:
    psd = Path(tmp) / "psd.csv"
    table = Path(tmp) / "s.toml"
    table.write_text('name = "w"\n[hub]\nmass_kg = 1.0\ninertia_kg_m2 = [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]\n'
                     '[sources.broadband.b]\nkind = "torque"\ndirection = [0.0, 1.0, 0.0]\nfile = "psd.csv"\n')
    for n, refused in ((L.MAX_PSD_POINTS, False), (L.MAX_PSD_POINTS + 1, True)):
        psd.write_text("freq_hz,psd\n" + "".join(f"{1.0 + 0.1 * i!r},1e-9\n" for i in range(n)))
        message = refusal(lambda: scn.load_scenario(table)) or ""
        check(f"PSD CSV rows {n}", f"at most {L.MAX_PSD_POINTS} in a PSD table" in message, refused)

    from mbs_jitter.fsm.bench import read_io_csv

    def bench(step_s, value):
        data = Path(tmp) / "bench.csv"
        data.write_text("".join(f"{k * step_s!r},{value if k == 3 else float(k % 2)!r},{float(k % 3)!r}\n"
                                for k in range(20)))
        return lambda: read_io_csv(data)

    bounded("bench time step", lambda dt: bench(dt, 1.0)(), L.MIN_BENCH_STEP_S, 0.5 * L.MIN_BENCH_STEP_S,
            f"at least {L.MIN_BENCH_STEP_S:g} s")
    bounded("bench value", lambda v: bench(1e-3, v)(), L.MAX_BENCH_VALUE, 2.0 * L.MAX_BENCH_VALUE,
            f"beyond {L.MAX_BENCH_VALUE:g} in magnitude")

    import numpy as np
    import xarray as xr
    from mbs_jitter.viewer.playback import _check_size, _series

    def _probe_size(path):
        # the check read_result makes before reading anything (a variable at the limit is not loaded here)
        with xr.open_dataset(path, decode_times=False, create_default_indexes=False) as lazy:
            _check_size(path, lazy)

    def result_of(n_bytes):
        """A result whose one variable holds ``n_bytes`` decoded (its time axis declared, not written)."""
        import h5netcdf

        path = Path(tmp) / f"r{n_bytes}.nc"
        with h5netcdf.File(path, "w") as f:
            f.dimensions = {"time": n_bytes // 8}
            v = f.create_variable("att_x", ("time",), "f8", chunks=(1024,))
            v.attrs["units"] = "rad"
            f.attrs["assumptions_json"] = "{}"
        return path

    bounded("result bytes", lambda n: _probe_size(result_of(n)), L.MAX_RESULT_BYTES, L.MAX_RESULT_BYTES + 8,
            f"at most {L.MAX_RESULT_BYTES} bytes")
    ds = xr.Dataset({"att_x": ("time", np.zeros(2), {"units": "rad"})})
    bounded("result value", lambda v: _series(ds.assign(att_x=("time", np.array([0.0, v]))), "att_x"),
            L.MAX_BENCH_VALUE, 2.0 * L.MAX_BENCH_VALUE, f"beyond {L.MAX_BENCH_VALUE:g} in magnitude")

# ---------------------------------------------------------------- the command line's help texts
import inspect
import mbs_jitter.cli.campaign
import mbs_jitter.cli.fsm
import mbs_jitter.cli.hifi
import mbs_jitter.cli.model
import mbs_jitter.cli.sadm


def help_of(module, parameter):
    return inspect.signature(module.command).parameters[parameter].default.help


for module, parameter, words in (
        (mbs_jitter.cli.sadm, "mu", f"{L.MIN_MU} (full step) to {L.MAX_MU}"),
        (mbs_jitter.cli.fsm, "delays_ms", f"each in [0, {L.MAX_FSM_DELAY_MS:g}]"),
        (mbs_jitter.cli.fsm, "frame_rate_hz", f"in (0, {L.MAX_FSM_FRAME_RATE_HZ:g}]"),
        (mbs_jitter.cli.model, "tilt_deg", f"in [{-A:g}, {A:g}]"),
        (mbs_jitter.cli.hifi, "slew_deg", f"in (0, {A:g}]"),
        (mbs_jitter.cli.campaign, "check_samples", f"(1 .. {L.MAX_CHECK_SAMPLES})"),
        (mbs_jitter.cli.campaign, "samples", f"(1 .. {L.MAX_SAMPLES})")):
    check(f"help of {module.__name__} {parameter}", words in help_of(module, parameter), True)

print(json.dumps(failures))
'''


def _probe(argument: str) -> list:
    out = subprocess.run([sys.executable, "-c", PROBE, argument], capture_output=True, text=True, cwd=ROOT,
                         timeout=600)
    assert out.returncode == 0, out.stderr[-4000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_every_user_reads_the_limits_as_they_are():
    assert _probe("as-is") == []


def test_every_user_follows_the_limits_when_they_change():
    # each limit set to another value (and each literal given a member more) before any user is
    # imported: a user with a copy of its own would keep the old value and be listed here
    assert _probe(json.dumps(PERTURBED)) == []


def test_the_perturbation_covers_every_bound_of_the_module():
    numeric = {n for n in L.__all__ if isinstance(getattr(L, n), (int, float))}
    assert numeric == set(PERTURBED)
    assert all(PERTURBED[n] != getattr(L, n) for n in PERTURBED)


# ----------------------------------------------------------------------------- the module itself


def test_limits_import_only_the_standard_library_and_load_no_numerical_library():
    tree = ast.parse((ROOT / LIMITS_FILE).read_text(encoding="utf-8"))
    imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert imported <= {"__future__", "math", "typing"}, imported
    code = ("import sys, mbs_jitter.config.limits; "
            "print(','.join(m for m in ('numpy', 'pydantic', 'scipy', 'control') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == ""


def test_each_literal_tuple_is_its_literal_and_each_default_a_member():
    for literal, members in ((L.Convention, L.CONVENTIONS), (L.CameraModel, L.CAMERA_MODELS),
                             (L.Fidelity, L.FIDELITIES), (L.CampaignPlan, L.CAMPAIGN_PLANS),
                             (L.CampaignMetric, L.CAMPAIGN_METRICS)):
        assert get_args(literal) == members and len(set(members)) == len(members)
    assert L.DEFAULT_CONVENTION in L.CONVENTIONS and L.DEFAULT_CAMERA_MODEL in L.CAMERA_MODELS
    assert L.RPM_TO_RAD_S == pytest.approx(2.0 * math.pi / 60.0, rel=1e-15)


def test_every_limit_says_what_it_bounds():
    # a comment line (#:) right above each definition, as the module's docstring promises
    lines = (ROOT / LIMITS_FILE).read_text(encoding="utf-8").splitlines()
    for name in L.__all__:
        (i,) = [k for k, line in enumerate(lines) if re.match(rf"{name}\b(: [^=]+)? = ", line)]
        assert lines[i - 1].startswith("#: "), name


# ----------------------------------------------------------------------------- what uses them


def test_the_conventions_are_what_the_pointing_metrics_compute():
    from mbs_jitter import pointing
    from mbs_jitter.config.budget import BudgetConfig

    t = np.arange(0.0, 2.0, 1e-3)
    att = 1e-6 * np.column_stack([np.sin(2 * np.pi * 7.0 * t), np.cos(2 * np.pi * 3.0 * t), 0.0 * t])
    for c in L.CONVENTIONS:
        m = pointing.pointing_metrics(t, att, window_s=0.1, settle_s=0.0, convention=c)
        assert m.rpe.max_rad()["x"] > 0.0
        assert np.all(np.isfinite(pointing.exact_weight("RPE", np.array([1.0, 10.0]), 0.1, c)))
        assert BudgetConfig(convention=c).convention == c
    assert set(pointing.rpe_by_convention(t, att, window_s=0.1, settle_s=0.0)) == set(L.CONVENTIONS)
    with pytest.raises(pointing.PointingInputError, match=re.escape(str(L.CONVENTIONS))):
        pointing.pointing_metrics(t, att, window_s=0.1, settle_s=0.0, convention="sliding")


def test_the_fidelities_are_the_kernel_flags():
    from mbs_jitter.sadm.simulate import FIDELITY_FLAGS

    assert tuple(FIDELITY_FLAGS) == L.FIDELITIES


# ----------------------------------------------------------------------------- no copies left


#: a numeric bound (keyword ``le``/``ge``/``lt``/``gt`` of a pydantic field, ``low``/``high`` of an
#: option check) on a key or option whose name matches is a copy of these limits
COPIED_BOUNDS = (
    (r"(^|[-_])mu$", {L.MIN_MU, L.MAX_MU}),
    (r"n[-_]red$", {L.MIN_N_RED, L.MAX_N_RED}),
    (r"n[-_]wings$", {L.MAX_N_WINGS}),
    (r"(duration|settle|record|switch[-_]on|skip)[-_]s$", {L.MAX_CASE_DURATION_S, L.MAX_SADM_DURATION_S}),
    (r"delay", {L.MAX_FSM_DELAY_MS}),
    (r"frame[-_]rate", {L.MAX_FSM_FRAME_RATE_HZ}),
    (r"check[-_]samples$", {L.MAX_CHECK_SAMPLES}),
    (r"(_|-)deg$|tilts?$", {L.MAX_ANGLE_DEG, -L.MAX_ANGLE_DEG}),
    (r"(_|-)hz$|freq", {L.MAX_MODE_FREQUENCY_HZ, L.MAX_SOURCE_FREQUENCY_HZ}),
    (r"", {L.MAX_GRID_ID}),
)
#: the same number on another quantity (file, key or option): not a copy
OTHER_QUANTITIES = {
    ("mbs_jitter/config/budget.py", "control_rate_hz"),  # the rate of the digital PD, not a frequency of the model
}
#: a comparison with one of these numbers in the code is a copy of a limit
COMPARED = {L.MAX_MU, L.MAX_ANGLE_DEG, -L.MAX_ANGLE_DEG, L.MAX_FSM_FRAME_RATE_HZ, L.MAX_MODE_FREQUENCY_HZ,
            L.MAX_SOURCE_FREQUENCY_HZ, L.MAX_CASE_DURATION_S, L.MAX_SADM_DURATION_S, L.MAX_GRID_ID}
#: messages and help texts that spell a bound instead of formatting the limit
SPELLED = re.compile(r"\b256\b|\[-360, 360\]|\(0, 360\]|\(0, 1000\]|\[0, 100\] ms|each in \[0, 100\]|1 \.\. 1000\b"
                     r"|99_?999_?999")
#: the literals' members: a tuple, list, set or Literal[...] of exactly these strings is a copy
MEMBERS = {frozenset(m) for m in (L.CONVENTIONS, L.CAMERA_MODELS, L.FIDELITIES, L.CAMPAIGN_PLANS, L.CAMPAIGN_METRICS)}
#: copies left in the budget package, to be replaced by the limits: file -> what the scan finds there
LEFT_IN_BUDGET_PACKAGE = {
    "mbs_jitter/budget/sources/sweep.py": {"rpm factor"},  # the wheel speeds' rpm -> rad/s (RPM_TO_RAD_S)
}


def _number(node: ast.AST) -> float | int | None:
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        return node.value
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        v = _number(node.operand)
        return None if v is None else -v
    return None


def _docstrings(tree: ast.AST) -> set[int]:
    out = set()
    for n in ast.walk(tree):
        if isinstance(n, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and n.body:
            first = n.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                out.add(id(first.value))
    return out


def _copies(path: Path) -> list[tuple[int, str, str]]:
    """(line, what, where) of every copy of a limit or literal in ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    parent = {id(c): n for n in ast.walk(tree) for c in ast.iter_child_nodes(n)}
    docs = _docstrings(tree)

    def target(node: ast.AST) -> str:
        while id(node) in parent:
            node = parent[id(node)]
            if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
                return node.target.id
            if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name):
                return node.targets[0].id
        return ""

    found = []
    for n in ast.walk(tree):
        if isinstance(n, ast.Call):
            first = n.args[0] if n.args else None
            name = first.value if isinstance(first, ast.Constant) and isinstance(first.value, str) else target(n)
            for kw in n.keywords:
                v = _number(kw.value) if kw.arg in ("le", "ge", "lt", "gt", "low", "high") else None
                if v is not None and any(re.search(p, name) and v in values for p, values in COPIED_BOUNDS):
                    found.append((n.lineno, f"{kw.arg}={v!r}", name))
        elif isinstance(n, ast.Compare):
            hits = [v for v in map(_number, [n.left, *n.comparators]) if v is not None and v in COMPARED]
            if hits:
                found.append((n.lineno, f"compared with {hits}", ast.unparse(n)))
        elif isinstance(n, ast.Constant) and n.value == L.MAX_GRID_ID and isinstance(n.value, int):
            found.append((n.lineno, repr(n.value), target(n)))
        elif isinstance(n, ast.Constant) and isinstance(n.value, str) and id(n) not in docs and SPELLED.search(n.value):
            found.append((n.lineno, "spelled", n.value))
        elif isinstance(n, (ast.Tuple, ast.List, ast.Set)):
            items = [e.value for e in n.elts if isinstance(e, ast.Constant)]
            if len(items) == len(n.elts) > 1 and all(isinstance(i, str) for i in items) and frozenset(items) in MEMBERS:
                found.append((n.lineno, "members", ast.unparse(n)))
        elif isinstance(n, ast.BinOp) and not isinstance(parent.get(id(n)), ast.BinOp):
            text = ast.unparse(n)
            if "pi" in text and any(_number(c) == 60 for c in ast.walk(n)):
                found.append((n.lineno, "rpm factor", text))
    # Literal["a", "b"] holds a Tuple of its members: found above
    return sorted(set(found))


def test_no_copy_of_a_limit_or_literal_in_the_package():
    bad = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if rel == LIMITS_FILE:
            continue
        left = LEFT_IN_BUDGET_PACKAGE.get(rel, set())
        copies = [c for c in _copies(path) if (rel, c[2]) not in OTHER_QUANTITIES and c[2] not in left
                  and c[1] not in left]
        if copies:
            bad[rel] = copies
    assert not bad, "import these from mbs_jitter.config.limits: " + json.dumps(bad, indent=1)


def test_the_scan_finds_a_copy(tmp_path):
    # the scan itself: each kind of copy it looks for, in a module of its own
    sample = '''
from typing import Literal
mu: int = Field(ge=1, le=256)
b: Literal["sampled", "paper-lowpass"] = "sampled"
c = 2.0 * math.pi / 60.0
def f(tilt_deg):
    check_number("--tilt-deg", tilt_deg, low=-360.0, high=360.0)
    if tilt_deg > 360.0:
        raise ValueError("tilt_deg must be in [-360, 360]")
    return check_number("--frame-rate-hz", 1.0, high=1000.0)
'''
    path = tmp_path / "sample.py"
    path.write_text(sample, encoding="utf-8")
    kinds = {what.split("=")[0].split(" ")[0] for _, what, _ in _copies(path)}
    assert kinds == {"ge", "le", "members", "rpm", "low", "high", "compared", "spelled"}
