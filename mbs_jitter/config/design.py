"""The co-design of the drive: the scenario's ``[design]`` table (design variables, search, verification).

:class:`DesignConfig` holds the search space (``variables``: each a set of values or a range,
in the unit its name carries), the requirements' margins, the robust screen's sample count,
the search's size and seed, and what the time-domain verification runs. Every variable is a
field of the ``[sadm]`` table (:data:`SADM_VARIABLES`) or of the mirror (:data:`MIRROR_VARIABLES`);
a name the model does not have, an empty set or range, or a bound the drive model refuses
(checked by :class:`~mbs_jitter.config.sadm.SadmConfig` itself) is refused here, before any
evaluation (:func:`check_space`).

Defaults: the paper's design variables around the reference case (Sanfedino et al. 2017,
section 2: pairs of poles, micro-steps, phase current, holding torque) and the gearbox
(reduction, stiffness); the mirror only when asked (``mirror = { values = [0, 1] }``).
"""

from __future__ import annotations

import math
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from mbs_jitter.config._table import ASSUMPTION, Table
from mbs_jitter.config._table import field as _f
from mbs_jitter.config.limits import FIDELITIES, MAX_CASE_DURATION_S, MAX_FSM_DELAY_MS, MAX_FSM_FRAME_RATE_HZ, \
    Fidelity
from mbs_jitter.errors import InputError

__all__ = ["DesignConfig", "VariableSpec", "DesignSpaceError", "SADM_VARIABLES", "MIRROR_VARIABLES",
           "DEFAULT_VARIABLES", "check_space", "MAX_EVALUATIONS", "FIDELITIES"]

#: the ``[sadm]`` fields a design may vary -> their unit (the name's suffix) and whether only a set is allowed
SADM_VARIABLES: dict[str, tuple[str, bool]] = {
    "mu": ("-", True),                       # the driver's micro-step ratios: a set of whole numbers
    "n_red": ("-", False),
    "alpha_full_deg": ("deg", True),         # full-step angle: p = 360 / (4 alpha_full) must be whole
    "i_peak_A": ("A", False),
    "k_detent_N_m": ("N m", False),
    "k_gear_N_m_per_rad": ("N m/rad", False),
    "b_dyn_gear_N_m_s_per_rad": ("N m s/rad", False),
}
#: the mirror's variables -> unit and set-only: ``mirror`` 0 (none) or 1 (the fast steering mirror)
MIRROR_VARIABLES: dict[str, tuple[str, bool]] = {
    "mirror": ("-", True),
    "fsm_delay_ms": ("ms", False),
    "fsm_frame_rate_hz": ("frames/s", False),
}
#: most evaluations of one search (each a robust screen; the store holds one file per evaluation)
MAX_EVALUATIONS = 100_000


class DesignSpaceError(InputError):
    """A design space the model cannot evaluate: an unknown variable, an empty set or range, a bound
    the drive model refuses (names the variable, the value and what is allowed)."""


class VariableSpec(BaseModel):
    """One design variable: a set of ``values``, or a range ``low`` .. ``high`` (``log``: searched on
    a logarithmic scale).

    Attributes
    ----------
    values : tuple of float or None
        the allowed values (a set: the driver's micro-step ratios, the motors on offer).
    low, high : float or None
        the range's bounds, ``low < high``.
    log : bool
        search the range on a logarithmic scale (``low > 0``).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    values: tuple[float, ...] | None = None
    low: float | None = None
    high: float | None = None
    log: bool = False

    @model_validator(mode="before")
    @classmethod
    def _floats(cls, data: Any) -> Any:
        # TOML integers are accepted where floats are meant (strict mode refuses strings and booleans)
        if isinstance(data, dict):
            out = dict(data)
            for k in ("low", "high"):
                if isinstance(out.get(k), int) and not isinstance(out.get(k), bool):
                    out[k] = float(out[k])
            if isinstance(out.get("values"), (list, tuple)):
                out["values"] = tuple(float(v) if isinstance(v, int) and not isinstance(v, bool) else v
                                      for v in out["values"])
            return out
        return data

    @model_validator(mode="after")
    def _complete(self) -> "VariableSpec":
        if self.values is not None:
            if self.low is not None or self.high is not None or self.log:
                raise ValueError("give either values (a set) or low and high (a range), not both")
            if not self.values:
                raise ValueError("values is empty: give at least one value")
            if not all(math.isfinite(v) for v in self.values):
                raise ValueError(f"values must be finite, got {list(self.values)}")
            if len(set(self.values)) != len(self.values):
                raise ValueError(f"values repeats an entry: {list(self.values)}")
            return self
        if self.low is None or self.high is None:
            raise ValueError("give values (a set) or both low and high (a range)")
        if not (math.isfinite(self.low) and math.isfinite(self.high)):
            raise ValueError(f"low and high must be finite, got {self.low}, {self.high}")
        if not self.low < self.high:
            raise ValueError(f"empty range: low = {self.low:g} must be below high = {self.high:g}")
        if self.log and not self.low > 0:
            raise ValueError(f"a logarithmic range needs low > 0, got {self.low:g}")
        return self

    @property
    def is_set(self) -> bool:
        """The variable takes one of ``values`` (else a value in the range)."""
        return self.values is not None

    def bounds(self) -> tuple[float, float]:
        """The smallest and largest value the variable can take.

        Returns
        -------
        tuple[float, float]
            ``(min, max)``.
        """
        if self.values is not None:
            return min(self.values), max(self.values)
        assert self.low is not None and self.high is not None
        return self.low, self.high


#: the default space: the paper's variables around the reference case
DEFAULT_VARIABLES: dict[str, dict[str, Any]] = {
    "mu": {"values": (1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0)},
    "n_red": {"values": (160.0, 180.0, 200.0)},
    "alpha_full_deg": {"values": (0.9, 1.0, 1.8)},
    "i_peak_A": {"low": 0.5, "high": 3.0},
    "k_detent_N_m": {"low": 0.005, "high": 0.04},
    "k_gear_N_m_per_rad": {"low": 1.0e3, "high": 5.0e4, "log": True},
}


def _default_variables() -> dict[str, VariableSpec]:
    return {k: VariableSpec.model_validate(v) for k, v in DEFAULT_VARIABLES.items()}


class DesignConfig(Table):
    """The co-design of the drive: the space, the requirements' margins, the search and its verification.

    A design meets the pointing requirement when its robust screen (the worst of the nominal case and
    ``uncertainty_samples`` samples of the scenario's ``[uncertainty]`` box) has
    ``requirement >= (1 + margin) x figure`` for the APE and the RPE, and its drive's torque margin
    (ECSS-E-ST-33-01C motorisation rule) is at least ``torque_margin``.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, strict=True)

    variables: dict[str, VariableSpec] = Field(
        default_factory=_default_variables,
        description="design variables by name: [sadm] fields (mu, n_red, alpha_full_deg, i_peak_A, k_detent_N_m, "
                    "k_gear_N_m_per_rad, b_dyn_gear_N_m_s_per_rad) and the mirror (mirror, fsm_delay_ms, "
                    "fsm_frame_rate_hz), each { values = [...] } or { low, high, log }",
        json_schema_extra={"source": ASSUMPTION, "unit": "each variable's"})
    evaluations: int = _f(200, ASSUMPTION, "-", "evaluations of the search (each a robust frequency-domain screen)",
                          ge=1, le=MAX_EVALUATIONS)
    population: int = _f(20, ASSUMPTION, "-", "population of the NSGA-II search (evaluations per generation)",
                         ge=2, le=10_000)
    seed: int = _f(1, ASSUMPTION, "-", "seed of the search and of the uncertainty samples", ge=0)
    uncertainty_samples: int = _f(16, ASSUMPTION, "-", "samples of the [uncertainty] box in each robust screen "
                                  "(Latin hypercube, beside the nominal case; 0: the nominal case alone)",
                                  ge=0, le=10_000)
    rpe_margin: float = _f(0.0, ASSUMPTION, "-", "relative margin on the RPE: requirement >= (1 + margin) RPE",
                           ge=0.0, le=100.0)
    ape_margin: float = _f(0.0, ASSUMPTION, "-", "relative margin on the APE: requirement >= (1 + margin) APE",
                           ge=0.0, le=100.0)
    torque_margin: float = _f(0.0, ASSUMPTION, "-", "least margin of safety of the drive's torque over the resistive "
                              "torques with the ECSS-E-ST-33-01C factors (0: the standard's rule)", ge=0.0, le=100.0)
    verify: int = _f(2, ASSUMPTION, "-", "candidates on and near the front verified in the time domain", ge=0,
                     le=100)
    verify_samples: int = _f(4, ASSUMPTION, "-", "samples of the [uncertainty] box of each candidate's time-domain "
                             "campaign (beside its nominal budget)", ge=0, le=1000)
    verify_duration_s: float | None = _f(None, ASSUMPTION, "s", "duration of each time-domain run (None: the "
                                         "campaign's default, the scenario's [budget] duration_s)", gt=0.0,
                                         le=MAX_CASE_DURATION_S)
    verify_settle_s: float | None = _f(None, ASSUMPTION, "s", "settling of each time-domain run (None: the "
                                       "campaign's default, the scenario's [budget] settle_s)", ge=0.0,
                                       le=MAX_CASE_DURATION_S)
    verify_fidelity: Fidelity | None = _f(None, ASSUMPTION, "-", "driver fidelity of the time-domain runs, the "
                                          "budget's [sadm] and the campaign's samples (None: the scenario's [sadm] "
                                          "fidelity for the budget, the campaign's default for its samples, whose "
                                          "worst and borderline ones it re-runs on the switched drive)")

    @model_validator(mode="before")
    @classmethod
    def _numbers(cls, data: Any) -> Any:
        if isinstance(data, dict):
            return {k: float(v) if k.endswith(("_s", "_margin")) and isinstance(v, int) and not isinstance(v, bool)
                    else v for k, v in data.items()}
        return data

    @model_validator(mode="after")
    def _window(self) -> "DesignConfig":
        if not self.variables:
            raise ValueError("variables: give at least one design variable")
        if (self.verify_settle_s is not None and self.verify_duration_s is not None
                and self.verify_settle_s >= self.verify_duration_s):
            raise ValueError(f"verify_settle_s = {self.verify_settle_s} s must be below verify_duration_s = "
                             f"{self.verify_duration_s} s")
        return self


def _allowed() -> str:
    return ", ".join([*SADM_VARIABLES, *MIRROR_VARIABLES])


def check_space(cfg: DesignConfig, sadm: Any) -> None:
    """Check that the model can evaluate every point of ``cfg``'s space (no evaluation is run).

    Each variable is one the model has (:data:`SADM_VARIABLES`, :data:`MIRROR_VARIABLES`); a
    set-only variable is given as a set; every value and both bounds are accepted by the drive
    model: ``sadm`` with that one value is validated again by
    :class:`~mbs_jitter.config.sadm.SadmConfig` (its ranges and its consistency checks: whole pole
    pairs, the step's stability); ``mu`` whole numbers; ``mirror`` 0 or 1; the mirror's delay and
    frame rate within the campaign's limits.

    Parameters
    ----------
    cfg : DesignConfig
        the design table.
    sadm : SadmConfig
        the scenario's drive (the other values of each check).

    Raises
    ------
    DesignSpaceError
        naming the variable, the value and what is allowed.
    """
    for name, spec in cfg.variables.items():
        where = f"design.variables.{name}"
        if name not in SADM_VARIABLES and name not in MIRROR_VARIABLES:
            raise DesignSpaceError(f"{where}: the drive model has no variable {name!r}; allowed: {_allowed()}")
        unit, set_only = {**SADM_VARIABLES, **MIRROR_VARIABLES}[name]
        if set_only and not spec.is_set:
            raise DesignSpaceError(f"{where}: must be a set of values (values = [...]), not a range")
        points = list(spec.values) if spec.values is not None else [spec.low, spec.high]
        for v in points:
            assert v is not None
            if name in ("mu", "mirror") and v != int(v):
                raise DesignSpaceError(f"{where}: {v:g} must be a whole number")
            if name == "mirror":
                if v not in (0.0, 1.0):
                    raise DesignSpaceError(f"{where}: {v:g} must be 0 (no mirror) or 1 (the mirror)")
                continue
            if name == "fsm_delay_ms":
                if not 0.0 <= v <= MAX_FSM_DELAY_MS:
                    raise DesignSpaceError(f"{where}: {v:g} ms outside [0, {MAX_FSM_DELAY_MS:g}] ms")
                continue
            if name == "fsm_frame_rate_hz":
                if not 0.0 < v <= MAX_FSM_FRAME_RATE_HZ:
                    raise DesignSpaceError(f"{where}: {v:g} frames/s outside (0, {MAX_FSM_FRAME_RATE_HZ:g}]")
                continue
            value: float | int = int(v) if name == "mu" else float(v)
            try:
                sadm.with_updates(**{name: value})
            except ValidationError as exc:
                why = "; ".join(str(e["msg"]).removeprefix("Value error, ") for e in exc.errors())
                raise DesignSpaceError(f"{where}: {v:g} {unit} is not accepted by the drive model: {why}") from None
            except InputError as exc:  # the table's own message (SadmConfigError), naming its key and bound
                why = str(exc).removeprefix("parameters: ")
                raise DesignSpaceError(f"{where}: {v:g} {unit} is not accepted by the drive model: {why}") from None
    if "mirror" not in cfg.variables and any(n in cfg.variables for n in ("fsm_delay_ms", "fsm_frame_rate_hz")):
        raise DesignSpaceError("design.variables: fsm_delay_ms and fsm_frame_rate_hz vary the mirror: add "
                               "mirror = { values = [0, 1] } (or [1]) to the space")
