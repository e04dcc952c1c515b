"""The ``model`` job: the linear spacecraft model of a scenario (paper section 1, Fig. 4).

:func:`run_model` builds the spacecraft at each asked tilt, summarises it (mass properties,
flexible frequencies with the drives locked and free, with the gyroscopic modes of any embedded
angular momentum, the momentum itself, the inverse model's signals) and, when
asked, computes the singular values of hub torque -> attitude at the tilts (Fig. 4); given a
``plot`` file (checked when the options are made, before any model is built) it draws them there
(:func:`mbs_jitter.plotting.write_singular_values`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mbs_io import to_jsonable
from mbs_jitter.config.limits import MAX_ANGLE_DEG
from mbs_jitter.jobs._base import JobResult, check_number

__all__ = ["ModelOptions", "ModelReport", "run_model", "model_spacecraft", "attitude_singular_values", "DEFAULT_PLOT_TILTS_DEG"]

#: the tilt angles of the Fig. 4 plot when none are given (three array positions, as the paper)
DEFAULT_PLOT_TILTS_DEG = (0.0, 45.0, 90.0)


@dataclass(frozen=True)
class ModelOptions:
    """Options of :func:`run_model`.

    Attributes
    ----------
    tilts_deg : solar array tilts [deg] for every drive (revolute joint without a rotor; control
        moment gyros keep their gimbal angles), each in [-360, 360]; the first is the reported
        model, the others are summarised too; empty: the scenario's tilts.
    singular_values : also compute hub torque -> attitude singular values at the tilts (Fig. 4;
        at 0, 45 and 90 deg when no tilt is given).
    plot : PNG file of those singular values (``--plot``; implies ``singular_values``), or None.
    """

    tilts_deg: tuple[float, ...] = ()
    singular_values: bool = False
    plot: Path | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "tilts_deg", tuple(self.tilts_deg))
        for t in self.tilts_deg:
            check_number("--tilt-deg", t, low=-MAX_ANGLE_DEG, high=MAX_ANGLE_DEG, unit="deg")
        if self.plot is not None:  # the file checked before any model is built
            from mbs_io import check_output

            check_output(self.plot, kind="file", option="--plot")
            object.__setattr__(self, "plot", Path(self.plot))
            object.__setattr__(self, "singular_values", True)


@dataclass(frozen=True)
class ModelReport(JobResult):
    """The linear model at the asked tilts.

    Attributes
    ----------
    summary : :class:`mbs_jitter.linear.ModelSummary` at the first tilt (or the scenario's).
    other_tilts : summaries at the further tilts.
    singular_values : :class:`mbs_jitter.linear.SingularValueResponse` of hub torque -> attitude
        [rad/(N m)] per tilt, or None (the plot data; not in :meth:`to_dict`).
    plot : the PNG file written (``options.plot``), or None.
    """

    summary: Any
    other_tilts: tuple[Any, ...] = ()
    singular_values: Any = None
    plot: str | None = None

    @property
    def name(self) -> str:
        """The spacecraft's name."""
        return self.summary.name

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``mbs-jitter model --json``: the summary, ``other_tilts`` when more tilts were given,
        ``plot`` when the figure was written."""
        out = self.summary.to_dict()
        if self.other_tilts:
            out["other_tilts"] = [o.to_dict() for o in self.other_tilts]
        if self.plot is not None:
            out["plot"] = self.plot
        return to_jsonable(out)


def attitude_singular_values(scenario, tilts_deg: Sequence[float], omega_rad_s=None):
    """Singular values of the hub torque -> attitude channel of the inverse model at each tilt.

    Parameters
    ----------
    scenario : validated :class:`mbs_jitter.scenario.Scenario`.
    tilts_deg : tilts [deg], one curve set each (labelled ``"tilt <t> deg"``).
    omega_rad_s : frequencies [rad/s] (default: 600 points, 0.01 to 100 Hz).

    Returns
    -------
    mbs_jitter.linear.SingularValueResponse, units rad/(N m).
    """
    import numpy as np

    from mbs_jitter import linear, signals as sg

    w = (np.logspace(np.log10(2 * np.pi * 1e-2), np.log10(2 * np.pi * 100.0), 600) if omega_rad_s is None
         else omega_rad_s)
    models = {f"tilt {t:g} deg": linear.inverse_model(model_spacecraft(scenario, t)) for t in tilts_deg}
    return linear.singular_value_response(models, list(sg.WRENCH[3:]), sg.ATTITUDE, w, units="rad/(N m)")


def model_spacecraft(scenario, tilt_deg=None):
    """The scenario's spacecraft at ``tilt_deg``, with its wheels' bias momentum on the hub.

    The reaction wheels of ``[sources]`` at their speeds at t = 0 hold an angular momentum
    (sum of I_p Omega a): when ``[hub] angular_momentum_N_m_s`` is absent it is the hub's, as in
    the budget (:func:`mbs_jitter.budget.sources.with_wheel_momentum`), so the model's free modes
    include the nutation the wheels cause; the assumptions say where the momentum comes from.

    Parameters
    ----------
    scenario : validated :class:`mbs_jitter.scenario.Scenario`.
    tilt_deg : the drives' tilt, deg (a number, a mapping per joint, or None: the scenario's).

    Returns
    -------
    mbs_jitter.spacecraft.Spacecraft
    """
    from mbs_jitter.scenario import build_spacecraft

    sc = build_spacecraft(scenario, tilt_deg=tilt_deg)
    cfg = getattr(scenario, "sources", None)
    if cfg is None or not cfg.wheels:
        return sc
    from mbs_jitter.budget.sources import with_wheel_momentum
    from mbs_jitter.sources import source_set

    return with_wheel_momentum(scenario, sc, source_set(cfg))[0]


def run_model(scenario, options: ModelOptions = ModelOptions()) -> ModelReport:
    """Build and summarise the scenario's linear model at the asked tilts.

    Parameters
    ----------
    scenario : validated :class:`mbs_jitter.scenario.Scenario`.
    options : :class:`ModelOptions`.

    Returns
    -------
    ModelReport

    Raises
    ------
    mbs_jitter.errors.ScenarioError
        The scenario's data are physically inconsistent (names the file and the appendage).
    mbs_io.OutputWriteError
        The ``plot`` file cannot be written.
    """
    from mbs_jitter import linear

    tilts = options.tilts_deg
    summary = linear.summarise(model_spacecraft(scenario, tilts[0] if tilts else None))
    others = tuple(linear.summarise(model_spacecraft(scenario, t)) for t in tilts[1:])
    svs = attitude_singular_values(scenario, tilts or DEFAULT_PLOT_TILTS_DEG) if options.singular_values else None
    report = ModelReport(summary=summary, other_tilts=others, singular_values=svs)
    if options.plot is None:
        return report
    from dataclasses import replace

    from mbs_jitter.plotting import write_singular_values

    written = write_singular_values(svs, options.plot, title=f"{report.name}: hub torque -> attitude (inverse model)")
    return replace(report, plot=str(written))
