"""Tests of the reference-case appendages (structures.reference) and the disk cache."""

import warnings

import numpy as np
import pytest
from pydantic import ValidationError

from structures import cache
from structures.modal import EffectiveMassWarning
from structures.reference import (
    AntennaStructure,
    WingStructure,
    build_appendage,
    hybrid_from_table,
    parse_structure,
    reference_appendages,
)

# reference-case geometry (reference-case.md): yoke tube 80 x 2 mm, 1600 kg/m^3, 1.0 m;
# three panels 2.2 x 1.64 x 0.025 m, 222 kg/m^3, from 1.0 to 7.6 m.
YOKE_A = np.pi / 4 * (0.08**2 - 0.076**2)
M_YOKE = 1600.0 * YOKE_A * 1.0
M_PANELS = 222.0 * 6.6 * 1.64 * 0.025
J_SA = 60.0 * 1.64**2 / 12  # 13.45 kg m^2 (reference-case.md, the paper's Table 1 value 13.5)


@pytest.fixture(scope="module")
def ref_case(tmp_path_factory):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(cache.CACHE_ENV, str(tmp_path_factory.mktemp("cache")))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", EffectiveMassWarning)
            apps = reference_appendages()
        yield apps, caught


def test_wing_mass_com_inertia_against_hand_calculation(ref_case):
    apps, _ = ref_case
    w = apps["north_wing"]
    m = M_YOKE + M_PANELS
    np.testing.assert_allclose(w.mass_kg, m, rtol=1e-10)
    com_y = (M_YOKE * 0.5 + M_PANELS * 4.3) / m
    S = w.D_P[3:, :3] / m
    np.testing.assert_allclose([S[2, 1], S[0, 2], S[1, 0]], [0.0, com_y, 0.0], atol=1e-9)
    # about the shaft axis y_a: panels m (b^2 + t^2) / 12 (J_SA plus the thickness term) plus the yoke tube
    # about its own axis rho Ip L with Ip = pi/32 (D^4 - d^4)
    j_yoke = 1600.0 * np.pi / 32 * (0.08**4 - 0.076**4) * 1.0
    j_panels = M_PANELS * (1.64**2 + 0.025**2) / 12
    np.testing.assert_allclose(w.D_P[4, 4], j_panels + j_yoke, rtol=1e-9)
    # against the paper's-style figure J_SA = m b^2 / 12 (60 kg) plus the yoke: the exact panel mass is
    # 60.07 kg and the thickness term t^2 / b^2 adds 0.023 %
    np.testing.assert_allclose(w.D_P[4, 4], J_SA * M_PANELS / 60.0 + j_yoke, rtol=3e-4)
    # about x_a at P: panels m (L^2 + t^2)/12 + m y_c^2, yoke m L^2 / 3 (slender tube, E-B beam: no section term)
    jx = M_PANELS * (6.6**2 + 0.025**2) / 12 + M_PANELS * 4.3**2 + M_YOKE * 1.0**2 / 3
    np.testing.assert_allclose(w.D_P[3, 3], jx, rtol=1e-9)


def test_antenna_mass_properties(ref_case):
    apps, _ = ref_case
    a = apps["antenna"]
    boom_m = 2700.0 * np.pi / 4 * (0.05**2 - 0.046**2) * 1.5
    m = boom_m + 15.0
    np.testing.assert_allclose(a.mass_kg, m, rtol=1e-10)
    cx = (boom_m * 0.75 + 15.0 * 1.5) / m
    np.testing.assert_allclose(a.D_P[5, 1] / m, cx, rtol=1e-10)
    # about z_a at P: boom m L^2/3 + reflector 2.7 + 15 * 1.5^2 (reference-case.md: 2.7 kg m^2 about its axis)
    np.testing.assert_allclose(a.D_P[5, 5], boom_m * 1.5**2 / 3 + 2.7 + 15.0 * 1.5**2, rtol=1e-10)


def test_modes_kept_and_consistency(ref_case):
    apps, caught = ref_case
    for name, h in apps.items():
        f = h.omega_rad_s / (2 * np.pi)
        assert np.all(np.diff(f) >= 0)
        # every direction reaches 90 % (modes are added above 100 Hz until it does): no warning
        assert np.all(h.effective_mass_fraction() >= 0.9), name
        assert np.linalg.eigvalsh(h.residual_mass).min() > -1e-8 * np.abs(h.D_P).max()
    w = apps["north_wing"]
    assert np.count_nonzero(w.omega_rad_s / (2 * np.pi) < 100.0) >= 10
    assert not [c for c in caught if issubclass(c.category, EffectiveMassWarning)]
    # both wings share one reduction
    np.testing.assert_array_equal(apps["north_wing"].L_P, apps["south_wing"].L_P)
    assert w.shapes is not None and w.shapes.triangles.shape[0] > 0


def test_wing_first_frequencies_against_beam_variant(ref_case):
    # Cross-model check: the coarse beam variant (plate strip as a beam) and the solid agree on the
    # first out-of-plane bending and the first torsion/in-plane modes within 5 %.
    apps, _ = ref_case
    solid = apps["north_wing"].omega_rad_s[:2]
    beam = build_appendage("north_wing", WingStructure(model="beam"), use_cache=False).hybrid.omega_rad_s[:2]
    np.testing.assert_allclose(beam, solid, rtol=0.05)


def test_second_run_uses_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path))
    p = WingStructure(mesh_size_m=0.4, min_modes=4, max_frequency_hz=5.0, min_effective_mass_fraction=None)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", EffectiveMassWarning)
        first = build_appendage("north_wing", p)
        files = sorted(f.name for f in (tmp_path / "structures").iterdir())
        assert any(f.startswith("solid-") for f in files) and any(f.startswith("hybrid-wing-") for f in files)

        import structures.solid

        def no_mesh(*args, **kwargs):
            raise AssertionError("re-meshed although cached")

        monkeypatch.setattr(structures.solid, "mesh_boxes", no_mesh)
        second = build_appendage("north_wing", p)
    np.testing.assert_array_equal(first.hybrid.L_P, second.hybrid.L_P)
    assert not any(f.endswith(".tmp") for f in files)


def test_corrupt_cache_entry_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path))
    p = AntennaStructure()
    a = build_appendage("antenna", p)
    for f in (tmp_path / "structures").iterdir():
        f.write_bytes(b"not a zip")
    b = build_appendage("antenna", p)
    np.testing.assert_allclose(a.hybrid.omega_rad_s, b.hybrid.omega_rad_s, rtol=1e-12)


def test_parameters_are_strict():
    with pytest.raises(ValidationError, match="extra"):
        parse_structure({"kind": "wing", "panel_thickness": 0.02})
    with pytest.raises(ValidationError, match="panel_nu"):
        WingStructure(panel_nu=0.6)
    with pytest.raises(ValidationError, match="boom_wall_m"):
        AntennaStructure(boom_wall_m=0.03)
    assert isinstance(parse_structure({"kind": "antenna", "boom_length_m": 2.0}), AntennaStructure)


def test_hybrid_from_table(tmp_path, monkeypatch):
    # a scenario table builds the same model as the parameter set, under the given name
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path))
    h = hybrid_from_table("dish", {"kind": "antenna", "boom_length_m": 1.0})
    ref = build_appendage("antenna", AntennaStructure(boom_length_m=1.0)).hybrid
    assert h.name == "dish"
    np.testing.assert_allclose(h.omega_rad_s, ref.omega_rad_s, rtol=1e-12)
    # the reflector at 1.0 m: m_total x_c = boom m L / 2 + 15 kg * 1.0 m
    boom_m = 2700.0 * np.pi / 4 * (0.05**2 - 0.046**2) * 1.0
    np.testing.assert_allclose(h.D_P[5, 1], boom_m * 0.5 + 15.0, rtol=1e-10)
