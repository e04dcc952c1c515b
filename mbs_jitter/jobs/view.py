"""The ``view`` job: the 3D scene a request asks for (spacecraft, a mode, a coupled mode, a saved result).

:func:`run_view` checks the combination of requests, builds the spacecraft of the validated
scenario at the asked tilt (or reads one appendage of a Nastran run) and returns the
engine-independent :class:`mbs_jitter.viewer.Scene` with its title, modes and notes. The
caller writes it to a page or serves it (:mod:`mbs_jitter.viewer.meshcat_adapter`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from mbs_jitter.config.limits import MAX_ANGLE_DEG, MAX_GRID_ID
from mbs_jitter.jobs._base import JobResult, OptionError, check_choice, check_number

__all__ = ["ViewOptions", "ViewReport", "run_view", "MAX_SCALE", "MAX_TIME_SCALE", "MAX_MAGNIFICATION",
           "MAX_TRIANGLES"]

#: largest mode displacement, as a fraction of the scene's size (10 scenes: nothing is recognisable beyond)
MAX_SCALE = 10.0
#: playback speed bound: display seconds per simulated second
MAX_TIME_SCALE = 1.0e3
#: deformation and attitude magnifications: nano-radian jitter magnified to degrees is about 1e7
MAX_MAGNIFICATION = 1.0e12
#: triangles per appendage a browser draws at an interactive rate
MAX_TRIANGLES = 10_000_000


@dataclass(frozen=True)
class ViewOptions:
    """What to show, and how (the options of ``mbs-jitter view``).

    Attributes
    ----------
    appendage : show this appendage alone (its cantilever modes).
    mode : cantilever mode K (from 1) of ``appendage`` or of ``nastran``.
    coupled : coupled mode K (from 1) of the spacecraft.
    result : a saved result (netCDF/HDF5) to play back.
    nastran, deck, interface_grid, units : one appendage's modes from a cantilever Nastran run
        (f06, its bulk-data deck, the clamped grid and the run's unit system); without ``deck``
        the geometry is the f06's sorted bulk data echo.
    tilt_deg : solar array tilt [deg] in [-360, 360] for every revolute joint (None: the scenario's).
    fe : the finite-element reference appendages in place of typed-in modal data.
    scale : largest displacement of a mode as a fraction of the scene's size, > 0.
    joints : coupled modes with the drives ``"locked"`` or ``"free"``.
    frames, drive_axes : draw the frames Rb and Ra, the drive axes.
    time_scale : playback: display seconds per simulated second, > 0.
    magnification : playback: factor on the deformations, > 0.
    attitude_magnification : playback: factor on the hub attitude, > 0.
    max_triangles : triangles per appendage (decimated above), >= 1.
    html : the self-contained page to write (``--html``; checked when the options are made), or None:
        the caller serves the scene.
    """

    appendage: str | None = None
    mode: int | None = None
    coupled: int | None = None
    result: Path | None = None
    nastran: Path | None = None
    deck: Path | None = None
    interface_grid: int | None = None
    units: str | None = None
    tilt_deg: float | None = None
    fe: bool = False
    scale: float = 0.08
    joints: str = "locked"
    frames: bool = False
    drive_axes: bool = False
    time_scale: float = 1.0
    magnification: float = 1.0
    attitude_magnification: float = 1.0
    max_triangles: int = 20000
    html: Path | None = None

    def __post_init__(self) -> None:
        chosen = [n for n, x in (("--mode", self.mode), ("--coupled", self.coupled), ("--result", self.result))
                  if x is not None]
        if len(chosen) > 1:
            raise OptionError(chosen[1], getattr(self, chosen[1].lstrip("-")),
                              f"given without {chosen[0]}: give at most one of --mode, --coupled, --result "
                              f"(got {', '.join(chosen)})")
        for name in ("mode", "coupled"):
            if getattr(self, name) is not None:
                check_number(f"--{name}", getattr(self, name), low=1, integer=True)
        if self.nastran is not None:
            if self.interface_grid is None or self.units is None:
                raise OptionError("--nastran", str(self.nastran), "given with --interface-grid G and --units U (the "
                                  "run's unit system), and --deck BDF unless the f06 prints its bulk data echo")
            if self.coupled is not None or self.result is not None:
                raise OptionError("--nastran", str(self.nastran), "alone: it shows one appendage's modes, not with "
                                  "--coupled or --result")
        else:
            for option, value in (("--deck", self.deck), ("--interface-grid", self.interface_grid),
                                  ("--units", self.units)):
                if value is not None:
                    raise OptionError(option, str(value), "given with --nastran F06 (it describes that run)")
        if self.nastran is None and self.mode is not None and self.appendage is None:
            raise OptionError("--mode", self.mode, "given with --appendage NAME (or --nastran): --mode K needs "
                              "--appendage; the spacecraft's modes are --coupled K")
        if self.appendage is not None and (self.coupled is not None or self.result is not None):
            raise OptionError("--appendage", self.appendage, "alone: --appendage shows one appendage's cantilever "
                              "modes, not with --coupled or --result")
        if self.tilt_deg is not None:
            check_number("--tilt-deg", self.tilt_deg, low=-MAX_ANGLE_DEG, high=MAX_ANGLE_DEG, unit="deg")
        if self.nastran is not None:
            from nastran_io.units import UNIT_PRESETS

            check_choice("--units", self.units, tuple(UNIT_PRESETS))
            check_number("--interface-grid", self.interface_grid, low=1, high=MAX_GRID_ID, integer=True)
            for option, path in (("--nastran", self.nastran), ("--deck", self.deck)):
                if path is not None and not Path(path).is_file():
                    raise OptionError(option, str(path), "an existing file")
        if self.result is not None and not Path(self.result).is_file():
            raise OptionError("--result", str(self.result), "an existing results file (netCDF/HDF5)")
        check_number("--scale", self.scale, low=0.0, low_open=True, high=MAX_SCALE)
        check_choice("--joints", self.joints, ("locked", "free"))
        check_number("--time-scale", self.time_scale, low=0.0, low_open=True, high=MAX_TIME_SCALE)
        check_number("--magnification", self.magnification, low=0.0, low_open=True, high=MAX_MAGNIFICATION)
        check_number("--attitude-magnification", self.attitude_magnification, low=0.0, low_open=True,
                     high=MAX_MAGNIFICATION)
        check_number("--max-triangles", self.max_triangles, low=1, high=MAX_TRIANGLES, integer=True)
        if self.html is not None:  # the page checked before the scene is built
            from mbs_io import check_output

            check_output(self.html, kind="file", option="--html")
            object.__setattr__(self, "html", Path(self.html))


@dataclass(frozen=True)
class ViewReport(JobResult):
    """A scene and what it shows.

    Attributes
    ----------
    title : the scene's title.
    modes : (label, frequency [Hz]) of each mode the scene lists.
    shown_mode : the animated mode (from 1), or None.
    notes : what was drawn and how (decimation, sticks for typed-in data, ...).
    objects : the scene's object paths.
    scene : the :class:`mbs_jitter.viewer.Scene` to write or serve (not in :meth:`to_dict`).
    html : the page written (``options.html``), or None (not in :meth:`to_dict`).
    """

    title: str
    modes: tuple[tuple[str, float], ...]
    shown_mode: int | None
    notes: tuple[str, ...]
    objects: tuple[str, ...]
    scene: Any = None
    html: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``mbs-jitter view --json``."""
        return {"title": self.title, "modes": [{"label": a, "frequency_hz": float(f)} for a, f in self.modes],
                "shown_mode": self.shown_mode, "notes": list(self.notes), "objects": list(self.objects)}


def _fe_spacecraft(sc):
    """The spacecraft with the reference-case finite-element appendages in place of typed-in data."""
    from structures.hybrid import CantileverHybridModel
    from structures.reference import APPENDAGE_NAMES, reference_appendages

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fe = reference_appendages()
    apps = []
    notes = [f"warning: {w.message}" for w in caught]
    for a in sc.appendages:
        if a.name in APPENDAGE_NAMES:
            m = fe[a.name]
            apps.append(replace(a, modal=CantileverHybridModel(a.name, m.D_P, m.L_P, m.omega_rad_s, m.zeta, m.source,
                                                               m.assumptions, m.shapes)))
            notes.append(f"{a.name}: finite-element model of structures.reference (--fe)")
        else:
            apps.append(a)
    return replace(sc, appendages=tuple(apps)), notes


def _scene(scenario, o: ViewOptions):
    from mbs_jitter import viewer as v
    from mbs_jitter.scenario import build_spacecraft

    if o.nastran is not None:
        if scenario is not None:
            raise OptionError("--nastran", str(o.nastran), "given without SCENARIO: it shows one appendage's modes")
        modes, _ = v.nastran_appendage_modes(o.nastran, o.deck, interface_grid=o.interface_grid, units=o.units,
                                             name=o.appendage)
        return v.appendage_mode_scene(modes, 1 if o.mode is None else o.mode, scale=o.scale,
                                      max_triangles=o.max_triangles, frames=o.frames)
    if scenario is None:
        raise OptionError("SCENARIO", None, "a validated scenario (or --nastran F06)")
    sc = build_spacecraft(scenario, tilt_deg=o.tilt_deg)
    extra: list[str] = []
    if o.fe:
        sc, extra = _fe_spacecraft(sc)
    if o.appendage is not None:
        a = sc.appendage(o.appendage)
        scene = v.appendage_mode_scene(v.appendage_modes(a.modal), 1 if o.mode is None else o.mode, scale=o.scale,
                                       max_triangles=o.max_triangles, frames=o.frames)
    elif o.coupled is not None:
        scene = v.coupled_mode_scene(v.coupled_modes(sc, o.joints), o.coupled, scale=o.scale, frames=o.frames,
                                     drive_axes=o.drive_axes, max_triangles=o.max_triangles)
    elif o.result is not None:
        scene = v.playback_scene(sc, v.read_result(o.result), time_scale=o.time_scale, magnification=o.magnification,
                                 attitude_magnification=o.attitude_magnification, frames=o.frames,
                                 drive_axes=o.drive_axes, max_triangles=o.max_triangles)
    else:
        scene = v.spacecraft_scene(sc, frames=o.frames, drive_axes=o.drive_axes, max_triangles=o.max_triangles)
    return replace(scene, notes=tuple(extra) + scene.notes)


def run_view(scenario, options: ViewOptions = ViewOptions()) -> ViewReport:
    """The scene ``options`` ask for.

    Parameters
    ----------
    scenario : validated :class:`mbs_jitter.scenario.Scenario`; None exactly with ``options.nastran``.
    options : :class:`ViewOptions`.

    Returns
    -------
    ViewReport

    Raises
    ------
    OptionError
        A combination of requests that does not go together.
    mbs_jitter.viewer.ViewerError, ValueError, OSError
        A mode or appendage that does not exist, a result file that cannot be read.
    mbs_io.OutputWriteError
        The ``html`` page cannot be written.
    """
    scene = _scene(scenario, options)
    html = None
    if options.html is not None:
        from mbs_jitter.viewer.meshcat_adapter import write_html

        html = str(write_html(scene, options.html))
    return ViewReport(title=scene.title, modes=tuple((str(a), float(f)) for a, f in scene.modes),
                      shown_mode=scene.shown_mode, notes=tuple(scene.notes), objects=tuple(scene.paths()),
                      scene=scene, html=html)
