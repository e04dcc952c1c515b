"""The ``[campaign]`` table of a scenario: uncertain parameters, sample plan and metrics.

Example::

    [campaign]
    samples = 200
    plan = "lhs"            # random | lhs | grid
    seed = 1
    metric = "time"         # time (default) | fast | both
    [campaign.parameters]
    tilt_deg = { low = 0.0, high = 90.0 }                       # uniform over a range
    "sadm.k_gear_N_m_per_rad" = { low = 5e3, high = 2e4 }
    "sadm.mu" = { values = [4, 8, 16] }                          # discrete, equally likely
    "hub.inertia_scale" = { distribution = "normal", mean = 1.0, std = 0.05 }

Parameter names (units in the name where they have one):

- ``tilt_deg``: the tilt of every revolute joint (deg); ``tilt_deg.<appendage>``: one wing's
  (overrides ``tilt_deg`` for it);
- ``hub.mass_scale``, ``hub.inertia_scale``: factors on the hub's mass and inertia (-);
- ``appendages.<name>.frequency_scale``: factor on every cantilever frequency of the appendage;
  ``appendages.<name>.frequency_scale.<i>-<j>`` (or ``.<i>``): on its modes i to j only (numbered
  from 1 by increasing frequency, a mode group); ``.damping_scale`` (and ``.damping_scale.<i>-<j>``):
  factor on the modal damping ratios; ``.mass_scale``: factor k of its mass distribution (D_P -> k
  D_P, L_P -> sqrt(k) L_P, as the LFT's ``[uncertainty]`` mass); ``.attachment_x_m`` /
  ``_y_m`` / ``_z_m``: offset of its interface point in the hub frame (m). These are the kinds
  of the LFT's ``[uncertainty]`` table (frequency, damping, mass, attachment offsets);
- ``sadm.<field>`` or ``aocs.<field>``: any field of those tables (SADM and gearbox constants,
  the PD's ``w_des_rad_s`` and ``zeta``, its ``control_rate_hz``), in its unit;
- ``fsm_delay_ms``, ``fsm_frame_rate_hz``: the CCD delay (ms) and frame rate (frames/s) of the
  mirror loop (:data:`FSM_PARAMETERS`); varying either switches the mirror stage on.

The mirror stage (``mirror = true``, or an ``fsm_*`` parameter) applies the fast steering mirror to
each time-domain sample's line of sight (:mod:`mbs_jitter.campaign.mirror`); the table's
``fsm_delay_ms`` and ``fsm_frame_rate_hz`` keys give the values that are not varied, ``fsm_camera``
and ``fsm_exposure_fraction`` the camera (:mod:`mbs_jitter.fsm.loop`'s models); unset, the camera
is the ``[budget]`` table's.

Distributions: ``uniform`` (low, high), ``normal`` (mean, std), ``truncated_normal`` (mean, std,
low, high), ``discrete`` (values, equally likely). Parameters that give the same ``shared``
name take the same quantile of the plan (one column: fully rank-correlated, e.g. both wings'
frequencies moving together, as the LFT's shared ``parameter`` names).

The samples' drive (``fidelity``, :data:`DEFAULT_SAMPLE_FIDELITY` by default) is the campaign's,
not the scenario's ``[sadm] fidelity`` (which stays the budget's, switched by default). When it is
not the switched model, the worst samples (``switched_worst``) and the borderline ones (the worst-axis
APE or RPE within ``switched_band`` of its requirement, relative) are run again with the switched model
(:data:`SWITCHED_FIDELITY`), at most ``switched_max`` of them
(:mod:`mbs_jitter.campaign.rerun`).

The loader (:func:`mbs_jitter.scenario.load_scenario`) names the file, key and line of a bad
value; appendage names are checked against the scenario before any sample
(:func:`check_names`).
"""

from __future__ import annotations

import math
import re
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from mbs_jitter.config.limits import (MAX_CASE_DURATION_S, MAX_CHECK_SAMPLES, MAX_FSM_DELAY_MS, MAX_FSM_FRAME_RATE_HZ,
                                      MULTIRATE_FIDELITY, CameraModel, CampaignMetric, CampaignPlan, Fidelity)
from mbs_jitter.errors import InputError

__all__ = ["ParameterSpec", "CampaignConfig", "parameter_kind", "appendage_parameter", "check_names",
           "APPENDAGE_QUANTITIES", "ParameterNameError", "FSM_PARAMETERS", "DEFAULT_SAMPLE_FIDELITY",
           "SWITCHED_FIDELITY", "DEFAULT_SWITCHED_WORST", "DEFAULT_SWITCHED_BAND", "DEFAULT_SWITCHED_MAX",
           "FAST_FIDELITY_ERROR", "SWITCHED_BAND_SAFETY", "RERUN_FIELDS"]

#: the drive fidelity of a campaign's samples (``[campaign] fidelity``, ``--fidelity``): the one constant
#: that sets it, the fast drive level (the averaged driver in exact blocks of fine steps, verified
#: against the switched run by ``benchmarks/bench_drive.py``). The scenario's ``[sadm] fidelity``
#: stays the budget's (switched by default).
DEFAULT_SAMPLE_FIDELITY: Fidelity = MULTIRATE_FIDELITY
#: the reference drive fidelity: the switched H-bridges at the fine step, what the worst and borderline
#: samples are run again with
SWITCHED_FIDELITY: Fidelity = "switched"
#: the fast level's error on APE and RPE about the array-driven axes x and y against the switched drive
#: [-, relative]: measured against the switched drive at 500 kHz (its own step within 0.9 % of 1 MHz;
#: ``benchmarks/bench_drive.py``, ``largest_metric_difference_los_axes_refined``) at most 4.5 % (RPE x and
#: y at K_Gear = 1e4 N m/rad, mu = 64, N_red = 160; APE x -4.2 % at mu = 8, the PWM averaging's share),
#: within 2 % on the Fig. 13 sweep at the reference K_Gear and within 2.3 % over K_Gear = 1e3 to 5e4 at
#: mu = 4; rounded up. The campaign's own switched re-runs (random samples between those cases) differ
#: by -2.6 to +2.6 %. (About z, where the figures are 1e-13 rad, far from any requirement, it misses by
#: more.) ``tests/mbs_jitter/campaign/test_campaign_switched.py`` holds it above the recorded figure.
FAST_FIDELITY_ERROR = 0.05
#: the safety factor on that error which sets the default borderline band [-]: the verification spans the
#: default campaign's ranges (K_Gear over the calibration's range at mu = 4, mu = 8 to 64 at its prior
#: K_Gear, the Fig. 13 sweep, the range ends) and a campaign's samples lie between and beyond its cases
SWITCHED_BAND_SAFETY = 3.0
#: default borderline band [-]: a sample whose worst-axis APE or RPE lies within this relative margin of
#: its requirement (|figure / requirement - 1| <= band) is run again with the switched model, since the
#: fast level's error could flip its verdict there: FAST_FIDELITY_ERROR x SWITCHED_BAND_SAFETY = 15 %
DEFAULT_SWITCHED_BAND = FAST_FIDELITY_ERROR * SWITCHED_BAND_SAFETY
#: default number of worst samples (largest worst-axis RPE) run again with the switched model [-]: the five
#: the campaign's statistics list as ``worst``, so that each listed worst case is a switched figure
DEFAULT_SWITCHED_WORST = 5
#: default cap on the samples run again with the switched model [-]: each is a whole switched budget case
#: (44 s of the reference case on this machine's two workers, against its fast sample's fraction of it),
#: so the cap bounds the re-run's cost at 20 cases; borderline samples beyond it are listed, nearest the
#: requirement first re-run
DEFAULT_SWITCHED_MAX = 20
#: the table's keys that choose the switched re-run only: they do not reach the samples, so they stay out
#: of the samples' store key (:func:`mbs_jitter.campaign.study.content_digest`)
RERUN_FIELDS = ("switched_worst", "switched_band", "switched_max")


class CampaignWindowError(InputError):
    """A campaign's time-domain window that does not fit (settling and RPE window not below the duration)."""


class ParameterNameError(InputError):
    """A campaign parameter the scenario cannot take (``parameter``: its name).

    Parameters
    ----------
    parameter : str
        the parameter's name.
    message : str
        the error's text.
    """

    def __init__(self, parameter: str, message: str):
        self.parameter = parameter
        super().__init__(message)

_HUB = ("hub.mass_scale", "hub.inertia_scale")
#: parameters of the mirror loop (the mirror stage of a sample): CCD delay [ms], camera frame rate [frames/s]
FSM_PARAMETERS = ("fsm_delay_ms", "fsm_frame_rate_hz")
#: quantities of an appendage a campaign varies (``appendages.<name>.<quantity>``)
APPENDAGE_QUANTITIES = ("frequency_scale", "damping_scale", "mass_scale", "attachment_x_m", "attachment_y_m",
                        "attachment_z_m")
_APPENDAGE = re.compile(r"appendages\.([A-Za-z0-9_\-]+)\.(" + "|".join(APPENDAGE_QUANTITIES)
                        + r")(?:\.(\d+)(?:-(\d+))?)?")
_ALLOWED = ("tilt_deg, tilt_deg.<appendage>, hub.mass_scale, hub.inertia_scale, appendages.<name>.<quantity> "
            f"(quantity: {', '.join(APPENDAGE_QUANTITIES)}; frequency_scale and damping_scale also on modes "
            "'.<i>-<j>'), sadm.<field> or aocs.<field> (fields of those tables), "
            + ", ".join(FSM_PARAMETERS) + " (the mirror loop)")


def appendage_parameter(name: str) -> tuple[str, str, tuple[int, int] | None] | None:
    """``(appendage, quantity, modes)`` of an ``appendages.<name>.<quantity>[.<i>-<j>]`` parameter
    (``modes`` 1-based inclusive, None for all), None for other names; ValueError on a bad mode group.

    Parameters
    ----------
    name : str
        a campaign parameter's name.

    Returns
    -------
    tuple[str, str, tuple[int, int] or None] or None
        ``(appendage, quantity, modes)``, None when ``name`` is not an appendage's parameter.
    """
    m = _APPENDAGE.fullmatch(name)
    if m is None:
        return None
    app, qty, i, j = m.groups()
    if i is None:
        return app, qty, None
    if qty not in ("frequency_scale", "damping_scale"):
        raise ValueError(f"parameter {name!r}: a mode group applies to frequency_scale and damping_scale only")
    lo, hi = int(i), int(j if j is not None else i)
    if not 1 <= lo <= hi:
        raise ValueError(f"parameter {name!r}: modes '{lo}-{hi}' must satisfy 1 <= first <= last")
    return app, qty, (lo, hi)


def parameter_kind(name: str) -> str:
    """``"tilt"``, ``"hub"``, ``"appendage"``, ``"sadm"``, ``"aocs"`` or ``"fsm"``; ValueError naming the allowed names.

    Parameters
    ----------
    name : str
        a campaign parameter's name.

    Returns
    -------
    str
        the kind of the parameter.
    """
    from mbs_jitter.config.budget import AocsConfig
    from mbs_jitter.config.sadm import SadmConfig

    if name == "tilt_deg" or (name.startswith("tilt_deg.") and len(name) > len("tilt_deg.")):
        return "tilt"
    if name in _HUB:
        return "hub"
    if name in FSM_PARAMETERS:
        return "fsm"
    if appendage_parameter(name) is not None:
        return "appendage"
    table, _, field = name.partition(".")
    fields = {"sadm": SadmConfig.model_fields, "aocs": AocsConfig.model_fields}.get(table)
    if fields is not None and field in fields:
        return table
    raise ValueError(f"unknown parameter {name!r}: allowed are {_ALLOWED}")


def check_names(cfg: "CampaignConfig", scenario) -> None:
    """:class:`ParameterNameError` naming a parameter whose appendage the scenario lacks (or a tilt of a rigid one).

    Parameters
    ----------
    cfg : CampaignConfig
        the ``[campaign]`` table.
    scenario : Scenario
        the scenario the campaign varies.

    Raises
    ------
    ParameterNameError
        A parameter the scenario cannot take.
    """
    revolute = [n for n, a in scenario.appendages.items() if getattr(a.joint, "tilt_deg", None) is not None]
    for name in sorted(cfg.parameters):
        if name.startswith("tilt_deg."):
            app = name.split(".", 1)[1]
            if app not in revolute:
                raise ParameterNameError(name, f"parameter {name!r}: no appendage {app!r} on a revolute joint in the scenario "
                                 f"(revolute: {', '.join(revolute) or 'none'})")
            continue
        parsed = appendage_parameter(name)
        if parsed is not None and parsed[0] not in scenario.appendages:
            raise ParameterNameError(name, f"parameter {name!r}: no appendage {parsed[0]!r} in the scenario (appendages: "
                             f"{', '.join(scenario.appendages) or 'none'})")


class ParameterSpec(BaseModel):
    """One uncertain parameter: ``uniform`` (low, high), ``normal`` (mean, std), ``truncated_normal``
    (mean, std, low, high) or ``values`` (discrete); ``shared``: a name other parameters may give to
    take the same quantile of the plan (fully rank-correlated).

    Attributes
    ----------
    distribution : {'uniform', 'normal', 'truncated_normal', 'discrete'} or None
        the distribution.
    low, high : float or None
        the bounds (``uniform``, ``truncated_normal``).
    mean : float or None
        the mean (``normal``, ``truncated_normal``).
    std : float or None
        the standard deviation, > 0 (``normal``, ``truncated_normal``).
    values : tuple of float or None
        the discrete values (``discrete``).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    distribution: Literal["uniform", "normal", "truncated_normal", "discrete"] | None = None
    low: float | None = None
    high: float | None = None
    mean: float | None = None
    std: float | None = Field(default=None, gt=0.0)
    values: tuple[float, ...] | None = Field(default=None, min_length=1)
    shared: str | None = Field(default=None, min_length=1, description="correlation group: same quantile")

    @model_validator(mode="before")
    @classmethod
    def _ints(cls, data):
        # TOML integers are accepted where floats are meant (strict mode refuses strings and bools)
        if isinstance(data, dict):
            out = {}
            for k, v in data.items():
                if k in ("distribution", "shared"):
                    pass
                elif k == "values" and isinstance(v, list):
                    v = tuple(float(x) if isinstance(x, int) and not isinstance(x, bool) else x for x in v)
                elif isinstance(v, int) and not isinstance(v, bool):
                    v = float(v)
                out[k] = v
            return out
        return data

    @model_validator(mode="after")
    def _complete(self):
        kind = self.kind
        need = {"uniform": ("low", "high"), "normal": ("mean", "std"), "truncated_normal": ("mean", "std", "low", "high"),
                "discrete": ("values",)}[kind]
        other = {"low", "high", "mean", "std", "values"} - set(need)
        missing = [k for k in need if getattr(self, k) is None]
        extra = [k for k in sorted(other) if getattr(self, k) is not None]
        if missing:
            raise ValueError(f"a {kind} parameter needs {', '.join(need)}; missing {', '.join(missing)}")
        if extra:
            raise ValueError(f"a {kind} parameter takes only {', '.join(need)}; remove {', '.join(extra)}")
        vals = [getattr(self, k) for k in need if k != "values"] + list(self.values or ())
        if not all(math.isfinite(v) for v in vals):
            raise ValueError(f"values must be finite, got {vals}")
        if kind in ("uniform", "truncated_normal") and not self.low < self.high:
            raise ValueError(f"low = {self.low} must be below high = {self.high}")
        return self

    @property
    def kind(self) -> str:
        """The distribution, inferred from the keys when not given."""
        if self.distribution is not None:
            return self.distribution
        if self.values is not None:
            return "discrete"
        if self.low is not None or self.high is not None:
            return "uniform"
        if self.mean is not None or self.std is not None:
            return "normal"
        return "uniform"


class CampaignConfig(BaseModel):
    """A campaign: parameters, plan, sample count, seed and the metric of each sample."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    parameters: dict[str, ParameterSpec] = Field(default_factory=dict, description="uncertain parameters by name")
    from_uncertainty: bool = Field(
        default=False, description="add the scenario's [uncertainty] ranges as uniform parameters (the LFT's box)")
    samples: int = Field(default=100, ge=1, le=10_000_000, description="number of samples [-]")
    plan: CampaignPlan = Field(default="lhs", description="sample plan")
    seed: int = Field(default=0, ge=0, description="seed of the random and lhs plans [-]")
    metric: CampaignMetric = Field(
        default="time", description="budget of each sample: time (the time-domain budget), fast (the "
                                    "frequency-domain screen, checked in the time domain), both")
    record_s: float = Field(default=60.0, gt=0.0, le=MAX_CASE_DURATION_S,
                            description="record of the frequency-domain budget [s]")
    settle_s: float = Field(default=60.0, ge=0.0, le=MAX_CASE_DURATION_S,
                            description="settling discarded before the record [s]")
    time_duration_s: float | None = Field(
        default=None, gt=0.0, le=MAX_CASE_DURATION_S,
        description="duration of a time-domain sample [s] (None: the scenario's [budget] duration_s)")
    time_settle_s: float | None = Field(
        default=None, ge=0.0, le=MAX_CASE_DURATION_S,
        description="settling of a time-domain sample [s] (None: the scenario's [budget] settle_s)")
    check_samples: int = Field(
        default=10, ge=1, le=MAX_CHECK_SAMPLES,
        description="fast metric: worst and borderline samples run again in the time domain to measure the "
                    "screen's error [-]")
    fidelity: Fidelity = Field(
        default=DEFAULT_SAMPLE_FIDELITY,
        description="drive fidelity of the samples' SADM (time-domain closed loop, and the fast metric's rigid-load "
                    "run); not the scenario's [sadm] fidelity, which stays the budget's")
    switched_worst: int = Field(
        default=DEFAULT_SWITCHED_WORST, ge=0, le=MAX_CHECK_SAMPLES,
        description="worst samples (largest worst-axis RPE) run again with the switched drive when the samples' "
                    "fidelity is another [-]")
    switched_band: float = Field(
        default=DEFAULT_SWITCHED_BAND, ge=0.0, lt=1.0,
        description="borderline band: samples whose worst-axis APE or RPE lies within this relative margin of its "
                    "requirement are run again with the switched drive [-] (default: the fast level's verified "
                    f"bound {FAST_FIDELITY_ERROR * 100:g} % times a safety factor {SWITCHED_BAND_SAFETY:g})")
    switched_max: int = Field(
        default=DEFAULT_SWITCHED_MAX, ge=0, le=MAX_CHECK_SAMPLES,
        description="most samples run again with the switched drive (the worst first, then the borderline "
                    "ones nearest their requirement) [-]")
    mirror: bool | None = Field(
        default=None, description="apply the mirror loop to each time-domain sample's line of sight (None: when "
                                  "an fsm_* parameter is varied)")
    fsm_delay_ms: float | None = Field(
        default=None, ge=0.0, le=MAX_FSM_DELAY_MS,
        description="CCD delay of the mirror loop when not a parameter [ms] (at most one frame of the paper's "
                    "10 frames/s camera)")
    fsm_frame_rate_hz: float | None = Field(
        default=None, gt=0.0, le=MAX_FSM_FRAME_RATE_HZ,
        description="camera frame rate of the mirror loop when not a parameter [frames/s] (None: the "
                    "[budget] table's fsm_frame_rate_hz)")
    fsm_camera: CameraModel | None = Field(
        default=None, description="camera model of the mirror loop (None: the [budget] table's fsm_camera)")
    fsm_exposure_fraction: float | None = Field(
        default=None, gt=0.0, le=1.0, description="exposure over frame period of the sampled camera [-] (None: the [budget] "
                                                 "table's fsm_exposure_fraction)")
    fsm_switch_on_s: float | None = Field(
        default=None, ge=0.0, le=MAX_CASE_DURATION_S,
        description="mirror switched on [s] (None: the time-domain sample's settling time)")

    @model_validator(mode="before")
    @classmethod
    def _floats(cls, data):
        if isinstance(data, dict):
            return {k: float(v) if (k.endswith(("_s", "_ms", "_hz")) or k == "switched_band") and isinstance(v, int)
                    and not isinstance(v, bool) else v for k, v in data.items()}
        return data

    @model_validator(mode="after")
    def _names(self):
        if not self.parameters and not self.from_uncertainty:
            raise ValueError("parameters: give at least 1 parameter (or from_uncertainty = true)")
        for name in self.parameters:
            parameter_kind(name)
        if (self.time_settle_s is not None and self.time_duration_s is not None
                and self.time_settle_s >= self.time_duration_s):
            raise ValueError(f"time_settle_s = {self.time_settle_s} s must be below time_duration_s = "
                             f"{self.time_duration_s} s")
        varied = [n for n in FSM_PARAMETERS if n in self.parameters]
        if self.mirror is False and varied:
            raise ValueError(f"mirror = false but {', '.join(varied)} varied: a mirror parameter needs the mirror "
                             "stage (mirror = true, or leave mirror out)")
        for n in varied:
            if getattr(self, n) is not None:
                raise ValueError(f"{n} is both a fixed value of the table and a parameter: give one")
        if self.mirror_on:
            if self.metric == "fast":
                raise ValueError("the mirror stage acts on the time-domain line of sight: metric = \"time\" or "
                                 "\"both\" (not \"fast\")")
            if "fsm_delay_ms" not in self.parameters and self.fsm_delay_ms is None:
                raise ValueError("the mirror stage needs the CCD delay: fsm_delay_ms = <ms> in the table, or "
                                 "an fsm_delay_ms parameter")
            bounds = {"fsm_delay_ms": (0.0, MAX_FSM_DELAY_MS), "fsm_frame_rate_hz": (0.0, MAX_FSM_FRAME_RATE_HZ)}
            for n in varied:
                p = self.parameters[n]
                lo, hi = bounds[n]
                if p.kind == "normal":
                    raise ValueError(f"parameters.{n}: a normal distribution leaves [{lo:g}, {hi:g}]: use "
                                     "truncated_normal or uniform")
                support = list(p.values) if p.kind == "discrete" else [p.low, p.high]
                if min(support) < lo or max(support) > hi or (n == "fsm_frame_rate_hz" and min(support) <= 0):
                    what = "(0" if n == "fsm_frame_rate_hz" else f"[{lo:g}"
                    raise ValueError(f"parameters.{n}: values {min(support):g} .. {max(support):g} must lie in "
                                     f"{what}, {hi:g}]")
        elif any(getattr(self, k) is not None for k in ("fsm_delay_ms", "fsm_frame_rate_hz", "fsm_switch_on_s",
                                                         "fsm_camera", "fsm_exposure_fraction")):
            raise ValueError("fsm_delay_ms, fsm_frame_rate_hz, fsm_camera, fsm_exposure_fraction and fsm_switch_on_s "
                             "apply to the mirror stage: set mirror = true (or vary an fsm_* parameter)")
        return self

    @property
    def switched_rerun(self) -> bool:
        """The worst and borderline samples are run again with the switched drive: the samples run another
        fidelity, and their metric is the time domain (``time`` or ``both``; a ``fast`` campaign's time-domain
        check runs the switched drive itself)."""
        return self.fidelity != SWITCHED_FIDELITY and self.metric in ("time", "both")

    @property
    def mirror_on(self) -> bool:
        """The samples run the mirror stage: ``mirror = true``, or an ``fsm_*`` parameter varied."""
        if self.mirror is not None:
            return bool(self.mirror)
        return any(n in self.parameters for n in FSM_PARAMETERS)

    def time_window(self, budget) -> tuple[float, float]:
        """``(duration_s, settle_s)`` of a time-domain sample: the table's, else the ``[budget]`` table's.

        Parameters
        ----------
        budget : BudgetConfig
            the scenario's ``[budget]`` table.

        Returns
        -------
        duration_s : float
            the sample's simulated duration, s.
        settle_s : float
            the settling time discarded before its statistics, s.

        Raises
        ------
        ParameterNameError
            The settling not below the duration (one of them taken from ``budget``); an input error.
        """
        duration = float(budget.duration_s if self.time_duration_s is None else self.time_duration_s)
        settle = float(budget.settle_s if self.time_settle_s is None else self.time_settle_s)
        if not settle + float(budget.window_s) < duration:
            raise CampaignWindowError(f"campaign time_settle_s + [budget] window_s = {settle + float(budget.window_s):g} s "
                             f"must be below time_duration_s = {duration:g} s (unset values are the [budget] "
                             f"table's duration_s and settle_s)")
        return duration, settle

    def with_updates(self, **changes) -> "CampaignConfig":
        """A new validated table with ``changes`` applied.

        Parameters
        ----------
        **changes : object
            field name -> new value.

        Returns
        -------
        CampaignConfig
            the validated table.
        """
        data = {**self.model_dump(), **changes}
        data["parameters"] = {k: (v.model_dump(exclude_none=True) if isinstance(v, ParameterSpec) else v)
                              for k, v in data["parameters"].items()}
        return type(self).model_validate(data)
