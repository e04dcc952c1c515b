"""The reference case's assumed values (never the paper's), each with its plausible range and basis.

The hub, the antenna, the wings, the drive train and the camera each have a stated, physically
plausible range (:data:`PARAMETERS`, with the basis of each range, and for a value kept fixed
why); the varied ones are searched by :func:`mbs_jitter.budget.calibrate.paper.calibrate_paper`.
:func:`apply_values` sets values of :data:`PARAMETERS` in a scenario, checked against their range,
and validates it again.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from mbs_jitter.config.limits import MAX_FSM_FRAME_RATE_HZ
from mbs_jitter.scenario import Scenario

__all__ = ["Parameter", "PARAMETERS", "parameter", "apply_values"]

@dataclass(frozen=True)
class Parameter:
    """One assumed value of the reference case, its plausible range and why.

    Attributes
    ----------
    name : ``"<where>.<key>"``: ``hub.``, ``sadm.``, ``antenna.``, ``wing.`` (the structure tables
        of the appendages), ``fsm.`` (the mirror's camera).
    unit : SI unit.
    prior : the value before this calibration (``reference-case.md``); None for an option absent
        from the reference case (rigid hinges).
    low, high : the plausible range.
    varied : searched by :func:`~mbs_jitter.budget.calibrate.paper.calibrate_paper` (its values:
        :data:`~mbs_jitter.budget.calibrate.paper.PAPER_GRID`).
    basis : the range's basis (catalogue or literature class).
    why_fixed : for a parameter not varied, why.
    """

    name: str
    unit: str
    prior: float | None
    low: float
    high: float
    varied: bool
    basis: str
    why_fixed: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The parameter as JSON data."""
        return {"name": self.name, "unit": self.unit, "prior": self.prior, "low": self.low, "high": self.high,
                "varied": self.varied, "basis": self.basis, "why_fixed": self.why_fixed}


_FE = "each value is another finite-element model of the wing (about a minute of meshing on two busy cores)"

#: the assumed values of the reference case, each with its plausible range and basis
PARAMETERS: tuple[Parameter, ...] = (
    Parameter("hub.mass_kg", "kg", 2500.0, 1500.0, 4000.0, False,
              "dry hub of a GEO observation platform of the 2 to 4 t launch class (propellant, arrays and antenna "
              "apart)",
              "the hub's translation reaches the attitude only through the appendages' offsets: no finding "
              "depends on it to first order"),
    Parameter("hub.j_yy_kg_m2", "kg m^2", 4000.0, 2000.0, 10000.0, True,
              "hub inertia about the array axis y_b, J_xx and J_zz scaled with it (the hub's shape kept): a box "
              "of 1.5 to 4 t, 2 to 3 m across and 2.5 to 5 m along the boresight z_b, m (a^2 + c^2) / 12 = "
              "2e3 to 1e4 kg m^2 (more with a telescope on the hub)"),
    Parameter("antenna.boom_length_m", "m", 1.5, 0.8, 2.0, True,
              "arm of a 1.2 m reflector on the hub's +x face (deployable arms of GEO antennas, 1 to 2 m)"),
    Parameter("antenna.boom_outer_diameter_m", "m", 0.05, 0.04, 0.10, True,
              "aluminium tube arm, wall 2 mm (40 to 100 mm tubes, first mode a few Hz deployed)"),
    Parameter("antenna.reflector_mass_kg", "kg", 15.0, 8.0, 25.0, False,
              "1.2 m CFRP reflector with its feed support (areal mass 5 to 15 kg/m^2 with the support)",
              "the arm's length and tube set its modes; the reflector's mass moves them the same way"),
    Parameter("wing.panel_e_pa", "Pa", 10.4e9, 3.0e9, 12.0e9, False,
              "equivalent homogeneous modulus of a 25 mm honeycomb sandwich with 0.15 to 0.5 mm CFRP face "
              "sheets (bending stiffness 4e3 to 1.5e4 N m)",
              _FE + "; it moves the wing's bending modes with its torsion, whose drive mode the gearbox "
                    "stiffness in series sets"),
    Parameter("wing.yoke_outer_diameter_m", "m", 0.08, 0.04, 0.10, False,
              "CFRP yoke tube, wall 1.5 to 3 mm",
              _FE + "; a 50 mm x 1.5 mm yoke (probed) lowers the wing's first bending mode to 0.37 Hz and its "
                    "torsion drive mode only to 1.6 Hz with a 2e3 N m/rad gearbox"),
    Parameter("wing.hinge_stiffness_Nm_rad", "N m/rad", None, 1.0e3, 1.0e5, False,
              "latched panel hinges about their hinge lines, 1e3 to 1e5 N m/rad",
              "deployed and latched (rigid) in the reference case; the hinge lines are about x_a, not the "
              "drive's axis"),
    Parameter("wing.zeta", "-", 0.005, 0.002, 0.02, False,
              "structural damping of deployed arrays, 0.2 to 2 % of critical",
              "no finding is made true by a damping value: kept at 0.5 %"),
    Parameter("sadm.k_gear_N_m_per_rad", "N m/rad", 1.0e4, 1.0e3, 5.0e4, True,
              "output torsional stiffness of the drive train: strain-wave gears of sizes 8 to 32 in their "
              "low-torque range (order 1e3 to 5e4 N m/rad), in series with the output shaft and the root "
              "interface"),
    Parameter("sadm.b_dyn_gear_N_m_s_per_rad", "N m s/rad", 2.0, 0.5, 8.0, False,
              "viscous friction of a greased gear and its bearings on the output (damping ratio of the drive "
              "mode 0.2 to 3 %)",
              "the earlier gearbox grid (this module's calibrate) found it changes the RPE by 1 to 3 %"),
    Parameter("sadm.j_gear_kg_m2", "kg m^2", 0.05, 0.01, 0.5, False,
              "output shaft, flange and slip-ring rotor turning with the array",
              "0.4 % of the array's 13.5 kg m^2 on the drive axis: moves the drive mode by 0.2 %"),
    Parameter("sadm.b_st_gear_N_m", "N m", 0.2, 0.05, 0.5, False,
              "Coulomb friction of the gear, bearings and slip rings on the output",
              "the output turns one way at the commanded 0.0042 deg/s: a constant torque the attitude "
              "control holds"),
    Parameter("sadm.k_detent_N_m", "N m", 0.02, 0.005, 0.05, False,
              "detent torque of a permanent-magnet stepper, 1 to 8 % of its holding torque (0.625 N m here)",
              "sets the line at the full-step frequency, the same at every micro-step ratio"),
    Parameter("fsm.frame_rate_hz", "Hz", 10.0, 10.0, MAX_FSM_FRAME_RATE_HZ, False,
              "the paper's 10 frames/s camera; 100 to 1000 frames/s for a fine-guidance sensor",
              "the mirror's camera is a parameter of the realisable camera model (mbs_jitter.fsm), not of "
              "this search: its findings (1, 10 ms met, 20 ms not) are evaluated by the fsm command"),
    Parameter("fsm.exposure_fraction", "-", 1.0, 0.5, 1.0, False,
              "exposure as a fraction of the frame period (a CCD integrating the whole frame or half of it)",
              "as fsm.frame_rate_hz"),
)


def parameter(name: str) -> Parameter:
    """The entry of :data:`PARAMETERS` called ``name``.

    Parameters
    ----------
    name : ``"<where>.<key>"``.

    Returns
    -------
    Parameter

    Raises
    ------
    ValueError
        Naming the known parameters.
    """
    for p in PARAMETERS:
        if p.name == name:
            return p
    raise ValueError(f"calibration parameter {name!r} unknown (known: {[p.name for p in PARAMETERS]})")



def apply_values(scenario: Scenario, values: Mapping[str, float]) -> Scenario:
    """``scenario`` with ``values`` (names of :data:`PARAMETERS`) applied, validated again.

    ``hub.j_yy_kg_m2`` scales the whole hub inertia matrix (shape kept); ``antenna.*`` and
    ``wing.*`` set the structure table of the appendages ``antenna`` and ``north_wing`` (the south
    wing is its model); ``sadm.*`` the drive's table.

    Parameters
    ----------
    scenario : the validated scenario.
    values : parameter name -> value (SI units, :data:`PARAMETERS`).

    Returns
    -------
    Scenario
        A new scenario (``scenario`` is unchanged), with the same ``source``.

    Raises
    ------
    ValueError
        A name unknown, a value outside its range, or the scenario without the appendage.
    """
    data = scenario.model_dump(exclude_unset=True)
    for name, v in values.items():
        p = parameter(name)
        if not p.low <= float(v) <= p.high:
            raise ValueError(f"calibration parameter {name} = {v!r} {p.unit} outside its range [{p.low}, {p.high}]")
        where, key = name.split(".", 1)
        if where == "hub" and key == "j_yy_kg_m2":
            jm = [[float(x) for x in row] for row in data["hub"]["inertia_kg_m2"]]
            s = float(v) / jm[1][1]
            data["hub"]["inertia_kg_m2"] = [[x * s for x in row] for row in jm]
        elif where == "hub":
            data["hub"][key] = float(v)
        elif where == "sadm":
            data["sadm"] = {**(data.get("sadm") or {}), key: float(v)}
        elif where in ("antenna", "wing"):
            app = "antenna" if where == "antenna" else "north_wing"
            table = (data.get("appendages") or {}).get(app, {}).get("structure")
            if table is None:
                raise ValueError(f"calibration parameter {name}: the scenario has no appendage {app!r} with a "
                                 "structure table")
            table[key] = float(v)
        else:
            raise ValueError(f"calibration parameter {name}: not a scenario value (set by its own command)")
    return Scenario.model_validate(data).model_copy(update={"source": scenario.source})
