"""Bad input to the model objects raises errors naming the appendage, the field and the value."""

from __future__ import annotations

import numpy as np
import pytest

from mbs_jitter.errors import ModelError
from mbs_jitter.spacecraft import Appendage, RevoluteJoint, RigidHub, Spacecraft
from structures.hybrid import CantileverHybridModel, HybridModelError, rigid_mass_matrix

D_OK = rigid_mass_matrix(60.0, [0.0, 4.0, 0.0], np.diag([230.0, 13.5, 243.0]))
L_OK = np.zeros((6, 1))
L_OK[2, 0] = -6.0
L_OK[3, 0] = -30.0


def make(**kw):
    args = dict(name="wing", D_P=D_OK, L_P=L_OK, omega_rad_s=[3.0], zeta=[0.005])
    args.update(kw)
    return CantileverHybridModel(**args)


def test_valid_model_is_immutable():
    m = make()
    with pytest.raises(ValueError):
        m.D_P[0, 0] = 1.0


@pytest.mark.parametrize(
    "kw,pattern",
    [
        (dict(D_P=D_OK + np.triu(np.ones((6, 6)), 1)), r"'wing'.*'D_P' is not symmetric"),
        (dict(D_P=-D_OK), r"'wing'.*'D_P' is not positive definite \(smallest eigenvalue -"),
        (dict(D_P=np.eye(5)), r"'wing'.*'D_P' has shape \(5, 5\), expected \(6x6\)"),
        (dict(L_P=np.zeros((5, 1))), r"'wing'.*'L_P' has shape \(5, 1\)"),
        (dict(omega_rad_s=[-3.0]), r"'wing'.*'omega_rad_s'\[0\] = -3 must be > 0"),
        (dict(omega_rad_s=[3.0, 4.0]), r"'wing'.*'omega_rad_s' has shape \(2,\)"),
        (dict(zeta=[1.0]), r"'wing'.*'zeta'\[0\] = 1 is outside \[0, 1\)"),
        (dict(zeta=[-0.1]), r"'wing'.*'zeta'\[0\] = -0.1 is outside"),
        (dict(L_P=L_OK * 3.0), r"'wing'.*residual mass D_P - L_P L_P\^T is indefinite"),
        (dict(D_P=np.full((6, 6), np.nan)), r"'wing'.*'D_P' has non-finite"),
    ],
)
def test_bad_hybrid_model(kw, pattern):
    with pytest.raises(HybridModelError, match=pattern):
        make(**kw)


def test_errors_are_value_errors():
    assert issubclass(HybridModelError, ValueError) and issubclass(ModelError, ValueError)


@pytest.mark.parametrize(
    "kw,pattern",
    [
        (dict(mass_kg=-1.0), r"hub: field 'mass_kg' = -1.0 must be > 0"),
        (dict(inertia_kg_m2=np.diag([1.0, 1.0, 3.0])), r"triangle inequality"),
        (dict(inertia_kg_m2=np.eye(2)), r"'inertia_kg_m2' must be a finite 3x3"),
        (dict(com_m=[0.0, 1.0]), r"hub: field 'com_m'"),
    ],
)
def test_bad_hub(kw, pattern):
    args = dict(mass_kg=100.0, inertia_kg_m2=np.eye(3))
    args.update(kw)
    with pytest.raises(ModelError, match=pattern):
        RigidHub(**args)


def test_bad_appendage_placement():
    with pytest.raises(ModelError, match=r"appendage 'wing': field 'rotation_ba' is not a proper rotation"):
        Appendage(make(), [0, 1, 0], rotation_ba=np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ModelError, match=r"appendage 'wing': field 'attachment_m'"):
        Appendage(make(), [0, 1])
    with pytest.raises(ModelError, match=r"field 'axis' = .* must be a unit vector"):
        RevoluteJoint([0.0, 2.0, 0.0])


def test_duplicate_names_and_unknown_tilt():
    a = Appendage(make(), [0, 1, 0], connection=RevoluteJoint([0, 1, 0]))
    hub = RigidHub(100.0, np.eye(3) * 10)
    with pytest.raises(ModelError, match=r"names must be unique, repeated: \['wing'\]"):
        Spacecraft(hub, (a, a))
    sc = Spacecraft(hub, (a,))
    with pytest.raises(ModelError, match=r"tilt given for \['nope'\]"):
        sc.with_tilts({"nope": 0.1})
    with pytest.raises(ModelError, match=r"no appendage named 'x'"):
        sc.appendage("x")
