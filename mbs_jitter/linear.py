"""The user tier of the linear spacecraft model: build, summarise, frequency responses.

The inverse model is built by the SDT block-diagram method (:mod:`mbs_jitter.sdt`); the
hybrid-coordinate method (:mod:`mbs_jitter.hybrid_assembly`) gives the frequencies and is
the independent check of the tests.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from mbs_jitter import hybrid_assembly, sdt
from mbs_jitter.spacecraft import Spacecraft

__all__ = [
    "inverse_model",
    "ModelSummary",
    "summarise",
    "SingularValueResponse",
    "singular_value_response",
    "frequency_response",
]


def inverse_model(sc: Spacecraft, *, positions: bool = True):
    """The inverse model at the system centre of mass (see :func:`mbs_jitter.sdt.inverse_model`).

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.
    positions : bool, optional
        add the attitude and joint-angle outputs.

    Returns
    -------
    control.StateSpace
        the inverse model.
    """
    return sdt.inverse_model(sc, at_com=True, positions=positions)


@dataclass(frozen=True)
class ModelSummary:
    """What ``mbs-jitter model`` reports about a spacecraft at one set of tilts (SI units).

    Attributes
    ----------
    name : str
        the spacecraft's name.
    tilts_deg : dict[str, float]
        appendage name -> joint tilt, deg.
    total_mass_kg : float
        the total mass, kg.
    com_m : ndarray, shape (3,)
        the centre of mass in Rb, m.
    inertia_com_kg_m2 : ndarray, shape (3, 3)
        the inertia about it, kg m^2.
    frequencies_locked_hz : ndarray
        the flexible frequencies with the joints locked, Hz.
    frequencies_free_hz : ndarray
        the flexible frequencies with the joints free, Hz.
    n_states : int
        the number of states of the inverse model.
    inputs, outputs : tuple of str
        the inverse model's signals.
    appendages : tuple of dict
        per appendage: name, connection, modes, mass, cantilever frequencies, effective mass
        fractions, source (and the rotor's momentum).
    assumptions : tuple of str
        the statements the model rests on.
    angular_momentum_N_m_s : ndarray, shape (3,)
        the total embedded angular momentum in Rb, N m s.
    hub_angular_momentum_N_m_s : ndarray, shape (3,)
        the hub's own, N m s.
    """

    name: str
    tilts_deg: dict[str, float]
    total_mass_kg: float
    com_m: np.ndarray
    inertia_com_kg_m2: np.ndarray
    frequencies_locked_hz: np.ndarray
    frequencies_free_hz: np.ndarray
    n_states: int
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    appendages: tuple[dict, ...]
    assumptions: tuple[str, ...] = field(default_factory=tuple)
    angular_momentum_N_m_s: np.ndarray = field(default_factory=lambda: np.zeros(3))
    hub_angular_momentum_N_m_s: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def to_dict(self) -> dict:
        """The summary as JSON-ready values (the ``--json`` of ``mbs-jitter model``).

        Returns
        -------
        dict
            the fields (arrays as lists), their units and notes.
        """
        return {
            "name": self.name,
            "tilts_deg": dict(self.tilts_deg),
            "total_mass_kg": self.total_mass_kg,
            "com_m": self.com_m.tolist(),
            "inertia_com_kg_m2": self.inertia_com_kg_m2.tolist(),
            "frequencies_locked_hz": self.frequencies_locked_hz.tolist(),
            "frequencies_free_hz": self.frequencies_free_hz.tolist(),
            "n_states": self.n_states,
            "inputs": list(self.inputs),
            "outputs": list(self.outputs),
            "appendages": list(self.appendages),
            "angular_momentum_N_m_s": self.angular_momentum_N_m_s.tolist(),
            "hub_angular_momentum_N_m_s": self.hub_angular_momentum_N_m_s.tolist(),
            "units": {"mass": "kg", "length": "m", "inertia": "kg m^2", "frequency": "Hz", "angle": "deg",
                      "angular_momentum": "N m s"},
            "notes": [
                "frequencies are undamped natural frequencies of the flexible modes of the free-floating "
                "spacecraft (rigid-body and free-joint motions omitted)",
                "with embedded angular momentum the gyroscopic modes (nutation; gimbal modes of free control "
                "moment gyros) are listed with the flexible ones",
                "inertia is about the system centre of mass, in the hub axes, with the joints at the given tilts",
                "angular_momentum_N_m_s is the total embedded momentum (hub and rotors at their gimbal angles) in "
                "the hub axes",
            ],
            "assumptions": list(self.assumptions),
        }


def summarise(sc: Spacecraft) -> ModelSummary:
    """Mass properties, locked and free frequencies and the inverse model's signals.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.

    Returns
    -------
    ModelSummary
        what ``mbs-jitter model`` reports.
    """
    mp = sc.mass_properties()
    inv = inverse_model(sc)
    apps = tuple(
        {
            "name": a.name,
            "connection": "cmg" if a.is_cmg else a.connection.kind,
            "n_modes": a.modal.n_modes,
            "mass_kg": a.modal.mass_kg,
            "cantilever_frequencies_hz": (a.modal.omega_rad_s / (2 * np.pi)).tolist(),
            "effective_mass_fraction": a.modal.effective_mass_fraction().tolist(),
            "source": a.modal.source,
            **({"rotor_momentum_N_m_s": a.momentum_in_hub().tolist()} if a.has_momentum else {}),
        }
        for a in sc.appendages
    )
    return ModelSummary(
        name=sc.name,
        tilts_deg={k: float(np.rad2deg(v)) for k, v in sc.tilts_rad().items()},
        total_mass_kg=mp.mass_kg,
        com_m=mp.com_m,
        inertia_com_kg_m2=mp.inertia_com_kg_m2,
        frequencies_locked_hz=hybrid_assembly.flexible_frequencies_hz(sc, locked=True),
        frequencies_free_hz=hybrid_assembly.flexible_frequencies_hz(sc, locked=False),
        n_states=inv.nstates,
        inputs=tuple(inv.input_labels),
        outputs=tuple(inv.output_labels),
        appendages=apps,
        assumptions=sc.all_assumptions(),
        angular_momentum_N_m_s=sc.angular_momentum_N_m_s(),
        hub_angular_momentum_N_m_s=np.array(sc.hub.angular_momentum_N_m_s),
    )


def frequency_response(sys, omega_rad_s, inputs: Sequence[str] | None = None,
                       outputs: Sequence[str] | None = None) -> np.ndarray:
    """Frequency response ``G(j omega)`` of the named channels, shape (n_omega, n_out, n_in).

    Evaluated by a dense solve per frequency on the system's own matrices (exact to rounding,
    independent of any balancing). Pure-integrator states (e.g. attitude angles) make the
    response ill-conditioned at very low frequency; compare acceleration-level models there.

    Parameters
    ----------
    sys : control.StateSpace
        the system, with named signals.
    omega_rad_s : array_like
        the pulsations, rad/s.
    inputs, outputs : sequence[str] or None, optional
        the channel's signals (None: all).

    Returns
    -------
    ndarray, shape (n_omega, n_out, n_in)
        the complex response.
    """
    ins = list(sys.input_labels) if inputs is None else list(inputs)
    outs = list(sys.output_labels) if outputs is None else list(outputs)
    ii = [list(sys.input_labels).index(s) for s in ins]
    oo = [list(sys.output_labels).index(s) for s in outs]
    A = np.asarray(sys.A, float)
    B = np.asarray(sys.B, float)[:, ii]
    C = np.asarray(sys.C, float)[oo]
    D = np.asarray(sys.D, float)[np.ix_(oo, ii)]
    n = A.shape[0]
    w = np.atleast_1d(np.asarray(omega_rad_s, float))
    out = np.empty((w.size, len(oo), len(ii)), dtype=complex)
    eye = np.eye(n)
    for k, wk in enumerate(w):
        out[k] = C @ np.linalg.solve(1j * wk * eye - A, B) + D if n else D
    return out


@dataclass(frozen=True)
class SingularValueResponse:
    """Singular values of a MIMO channel over frequency, one curve set per label.

    Attributes
    ----------
    omega_rad_s : ndarray, shape (n_omega,)
        the pulsations, rad/s.
    singular_values : dict[str, ndarray]
        label -> (n_omega, n_sv) singular values.
    inputs, outputs : tuple of str
        the channel's signals.
    units : str
        the unit of the singular values.
    """

    omega_rad_s: np.ndarray
    singular_values: dict[str, np.ndarray]  # label -> (n_omega, n_sv)
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    units: str

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.omega_rad_s / (2.0 * np.pi)


def singular_value_response(models: dict[str, object], inputs: Sequence[str], outputs: Sequence[str],
                            omega_rad_s, units: str) -> SingularValueResponse:
    """Singular values of the ``inputs -> outputs`` channel of each labelled model.

    Parameters
    ----------
    models : dict[str, object]
        label -> system with named signals.
    inputs, outputs : sequence[str]
        the channel's signals.
    omega_rad_s : array_like
        the pulsations, rad/s.
    units : str
        the unit of the singular values, kept in the result.

    Returns
    -------
    SingularValueResponse
        the singular values of each model.
    """
    w = np.asarray(omega_rad_s, float)
    svs = {label: np.linalg.svd(frequency_response(m, w, inputs, outputs), compute_uv=False)
           for label, m in models.items()}
    return SingularValueResponse(w, svs, tuple(inputs), tuple(outputs), units)
