"""The verification cases of ``mbs-jitter validate``: each computes the tool's figure and an independent one.

One function per area of the report; each returns a :class:`Case` (its rows and the data of its
figure, if any). The tool's side calls the library as the commands do; the reference side is a
closed form, a printed value (the paper's, Nastran's), or another method, computed here without
the code under check. Every row names the test of the project that holds the same comparison
(``path::name``, checked to exist by ``tests/mbs_jitter/test_validate.py``).

``quick`` keeps every area and shortens the expensive ones (fewer tilts in the LFT sweep, the
coarse grid of the mu brute force); the full report runs them as the slow tests do.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mbs_jitter.config.limits import RPM_TO_RAD_S
from mbs_jitter.validation.rows import Row, relative_difference, within

__all__ = ["Case", "AREAS", "REAL_RUNS_DIR", "beam_blevins", "plate_leissa", "assembly_agreement",
           "lft_against_direct", "mu_against_brute_force", "nastran_real_runs", "exudyn_mesh_path", "sadm_lines",
           "fast_drive_lines", "wheel_lines_and_nutation", "mirror_margins", "paper_findings"]

#: the real Nastran runs the project ships (their README gives their sources and licences)
REAL_RUNS_DIR = Path(__file__).resolve().parents[2] / "tests" / "data" / "nastran" / "real_runs"


@dataclass(frozen=True)
class Case:
    """The rows of one area and what its figure draws.

    Attributes
    ----------
    area : str
        the report's section.
    rows : tuple of Row
        the comparisons.
    figure : dict
        the data of the area's figure (empty: no figure); :mod:`mbs_jitter.validation.report` draws it.
    notes : tuple of str
        what the section says beyond its rows (assumptions, what the quick form leaves out).
    """

    area: str
    rows: tuple[Row, ...]
    figure: Mapping[str, Any] = field(default_factory=dict)
    notes: tuple[str, ...] = ()


def _row(area: str, compared: str, tool: float, reference: float, unit: str, *, rtol: float | None = None,
         atol: float | None = None, held_by: tuple[str, ...], source: str) -> Row:
    """A numeric row: pass when ``|tool - reference| <= atol`` or ``<= rtol |reference|``."""
    d = abs(float(tool) - float(reference))
    if rtol is not None:
        bound, tol = rtol * abs(float(reference)), f"relative {rtol:g}"
    else:
        assert atol is not None
        bound, tol = atol, f"absolute {atol:g}" + ("" if unit == "-" else f" {unit}")
    return Row(area, compared, float(tool), float(reference), unit, tol, within(d, bound), held_by, source)


# ---------------------------------------------------------------------------------------------
# finite elements against closed forms
# ---------------------------------------------------------------------------------------------
_BEAM_TEST = "tests/structures/test_beam.py::test_cantilever_euler_bernoulli"
_BLEVINS_BETA_L = (1.8751, 4.6941, 7.8548)  # Blevins, Formulas for Natural Frequency and Mode Shape, table 8-1


def beam_blevins(quick: bool = True) -> Case:
    """A 2 m cantilever of ten frame elements against Euler-Bernoulli (Blevins table 8-1), torsion and axial.

    omega_n = (beta_n L)^2 sqrt(E I / (rho A L^4)) for bending in each plane, omega_1 =
    pi/2 sqrt(G J / (rho I_p L^2)) in torsion and pi/2 sqrt(E / rho) / L axially (fixed-free
    uniform beam and shaft, Blevins). Relative tolerance 5e-3, as the test.

    Parameters
    ----------
    quick : bool
        unused (the case takes milliseconds).

    Returns
    -------
    Case
        the area's rows (and the data of its figure).
    """
    import scipy.linalg as la

    from structures.beam import BeamSection, assemble_frame

    area = "finite elements against closed forms"
    sec = BeamSection(area_m2=1e-3, iy_m4=2e-7, iz_m4=5e-7, j_m4=3e-7, e_pa=70e9, g_pa=26e9, rho_kg_m3=2700.0)
    n_el, length = 10, 2.0
    nodes = np.outer(np.linspace(0.0, length, n_el + 1), [1.0, 0.0, 0.0])
    fm = assemble_frame(nodes, np.c_[np.arange(n_el), np.arange(1, n_el + 1)], sec, np.array([0.3, 0.2, 1.0]))
    free = np.arange(6, 6 * (n_el + 1))
    K = fm.K.toarray()[np.ix_(free, free)]
    M = fm.M.toarray()[np.ix_(free, free)]
    lam = la.eigh(M, K, eigvals_only=True)
    w = np.sort(1.0 / np.sqrt(lam[lam > 1e-14 * lam.max()]))
    mA = sec.rho_kg_m3 * sec.area_m2
    rows, fe, cf, labels = [], [], [], []
    for plane, inertia in (("y", sec.iy_m4), ("z", sec.iz_m4)):
        for n, bl in enumerate(_BLEVINS_BETA_L, start=1):
            ref = bl**2 * math.sqrt(sec.e_pa * inertia / (mA * length**4)) / (2 * math.pi)
            got = float(w[np.argmin(np.abs(w - 2 * math.pi * ref))]) / (2 * math.pi)
            rows.append(_row(area, f"cantilever beam, bending about {plane}, mode {n}", got, ref, "Hz", rtol=5e-3,
                             held_by=(_BEAM_TEST,), source=f"Blevins table 8-1, beta_{n} L = {bl}"))
            fe.append(got)
            cf.append(ref)
            labels.append(f"bend {plane}{n}")
    ref_t = math.pi / 2 * math.sqrt(sec.g_pa * sec.j_m4 / (sec.rho_kg_m3 * sec.polar_m4 * length**2)) / (2 * math.pi)
    ref_a = math.pi / 2 * math.sqrt(sec.e_pa / sec.rho_kg_m3) / length / (2 * math.pi)
    for what, ref, src in (("torsion", ref_t, "pi/2 sqrt(G J / (rho I_p L^2)), fixed-free shaft (Blevins)"),
                           ("axial", ref_a, "pi/2 sqrt(E / rho) / L, fixed-free bar")):
        got = float(w[np.argmin(np.abs(w - 2 * math.pi * ref))]) / (2 * math.pi)
        rows.append(_row(area, f"cantilever beam, first {what} mode", got, ref, "Hz", rtol=5e-3,
                         held_by=(_BEAM_TEST,), source=src))
        fe.append(got)
        cf.append(ref)
        labels.append(what)
    return Case(area, tuple(rows), {"kind": "fe", "labels": labels, "fe": fe, "closed_form": cf})


_LEISSA = (3.492, 8.525, 21.43)  # Leissa, Vibration of Plates (NASA SP-160, 1969), ch. 4, C-F-F-F square plate, nu = 0.3


def plate_leissa(quick: bool = True) -> Case:
    """A clamped-free square plate of quadratic tetrahedra against Leissa's lambda = omega a^2 sqrt(rho h / D).

    The panel of the reference wings (25 mm, E 10.4 GPa, nu 0.3, rho 222 kg/m^3), 1 m side,
    mesh size 0.1 m; relative tolerance 3 %, as the test.

    Parameters
    ----------
    quick : bool
        unused (the same mesh either way: about two seconds).

    Returns
    -------
    Case
        the area's rows (and the data of its figure).
    """
    from structures.fem import FEModelBuilder
    from structures.modal import solve_modes
    from structures.solid import BoxRegion, SolidMaterial, mesh_boxes

    area = "finite elements against closed forms"
    panel = SolidMaterial(e_pa=10.4e9, nu=0.3, rho_kg_m3=222.0)
    a, h = 1.0, 0.025
    sm = mesh_boxes([BoxRegion("plate", (0.0, 0.0, -h / 2), (a, a, h / 2), panel)], 0.1)
    b = FEModelBuilder()
    b.add_block(b.add_nodes(sm.nodes_m, 3), sm.K, sm.M)
    modes = solve_modes(b.build(sm.description), 3, clamped_nodes=sm.nodes_on_plane(1, 0.0))
    D = panel.e_pa * h**3 / (12 * (1 - panel.nu**2))
    lam = modes.omega_rad_s * a**2 * np.sqrt(panel.rho_kg_m3 * h / D)
    rows = tuple(_row(area, f"cantilever square plate (solid), lambda_{n}", float(lam[n - 1]), ref, "-", rtol=0.03,
                      held_by=("tests/structures/test_solid.py::test_cantilever_square_plate_leissa",),
                      source="Leissa (1969), NASA SP-160, ch. 4, C-F-F-F square plate, nu = 0.3")
                 for n, ref in enumerate(_LEISSA, start=1))
    return Case(area, rows, {"kind": "fe", "labels": [f"plate {n}" for n in (1, 2, 3)], "fe": [float(x) for x in lam],
                             "closed_form": list(_LEISSA)})


# ---------------------------------------------------------------------------------------------
# the two assemblies; the LFT against the direct model
# ---------------------------------------------------------------------------------------------
_OMEGA = np.logspace(-3, 3, 241)  # rad/s


def assembly_agreement(quick: bool = True) -> Case:
    """The SDT-style block-diagram model against the independent hybrid-coordinate assembly.

    The reference spacecraft at 37 deg, without and with an embedded momentum (2, -1, 60) N m s:
    poles (relative 1e-8 of each, floor 1e-12 of the largest) and hub-wrench -> acceleration
    responses on 1e-3 .. 1e3 rad/s (relative to each channel's largest magnitude, 1e-8).

    Parameters
    ----------
    quick : bool
        unused.

    Returns
    -------
    Case
        the area's rows (and the data of its figure).
    """
    from dataclasses import replace

    from mbs_jitter import hybrid_assembly, linear, sdt
    from mbs_jitter.scenario import build_spacecraft, load_scenario

    area = "hybrid model against the independent assembly"
    ref = build_spacecraft(load_scenario(), tilt_deg=37.0)
    cases = (("reference case at 37 deg", ref),
             ("reference case at 37 deg with wheel momentum",
              replace(ref, hub=replace(ref.hub, angular_momentum_N_m_s=np.array([2.0, -1.0, 60.0])))))
    rows = []
    for label, sc in cases:
        a = sdt.inverse_model(sc, positions=False)
        b = hybrid_assembly.inverse_model(sc, positions=False)
        pa, pb = np.sort_complex(a.poles()), np.sort_complex(b.poles())
        floor = 1e-12 * float(np.max(np.abs(pb)))
        err = float(np.max(np.abs(pa - pb) / np.maximum(np.abs(pb), floor / 1e-8)))
        rows.append(Row(area, f"{label}: poles ({pa.size}), largest relative difference", err, 0.0, "-",
                        "1e-8 (floor 1e-12 of the largest pole)", within(err, 1e-8),
                        ("tests/mbs_jitter/test_assembly_agreement.py::test_poles_agree",), "hybrid-coordinate assembly (M, C, K), its eigenvalues"))
        ga, gb = linear.frequency_response(a, _OMEGA), linear.frequency_response(b, _OMEGA)
        scale = np.max(np.abs(ga), axis=0, keepdims=True)
        scale[scale == 0] = 1.0
        err = float(np.max(np.abs(ga - gb) / scale))
        rows.append(Row(area, f"{label}: frequency responses, largest difference / channel peak", err, 0.0, "-",
                        "1e-8", within(err, 1e-8), ("tests/mbs_jitter/test_assembly_agreement.py::test_frequency_responses_agree",),
                        "hybrid-coordinate assembly, 241 frequencies 1e-3 .. 1e3 rad/s"))
    return Case(area, tuple(rows))


def _scaled_error(g_lft: np.ndarray, g_dir: np.ndarray) -> float:
    """Largest difference relative to sqrt(row scale * column scale) of the direct response."""
    row = np.max(np.abs(g_dir), axis=(0, 2))
    col = np.max(np.abs(g_dir), axis=(0, 1))
    scale = np.sqrt(np.outer(row, col))
    scale[scale == 0] = 1.0
    return float(np.max(np.abs(g_lft - g_dir) / scale[None]))


def lft_against_direct(quick: bool = True) -> Case:
    """The reference case's LFT at tau = tan(theta / 4) against the model built directly at theta.

    The LFT (``[uncertainty]`` of the reference case: the tilt and the array frequency at nominal)
    evaluated at each tilt against :func:`mbs_jitter.linear.inverse_model` of the spacecraft built
    at that tilt; frequency responses on 1e-3 .. 1e3 rad/s, difference relative to the channel's
    scale, tolerance 1e-8. Tilts 0 .. 360 deg every 45 deg (quick) or every 10 deg (full).

    Parameters
    ----------
    quick : bool
        the coarse tilt grid.

    Returns
    -------
    Case
        the area's rows (and the data of its figure).
    """
    from mbs_jitter import linear
    from mbs_jitter.lft.spacecraft_lft import spacecraft_lft
    from mbs_jitter.scenario import build_spacecraft, load_scenario

    area = "LFT against the direct model"
    scen = load_scenario()
    if scen.uncertainty is None:
        raise AssertionError("the reference case has no [uncertainty] table")
    L = spacecraft_lft(build_spacecraft(scen), scen.uncertainty, positions="none")
    w = np.logspace(-3, 3, 121)
    tilts = np.arange(0.0, 360.0 + 1e-9, 45.0 if quick else 10.0)
    errs = []
    for t in tilts:
        tau = math.tan(math.radians(float(t)) / 4.0)
        e = L.system.evaluate({"tau": tau})
        d = linear.inverse_model(build_spacecraft(scen, tilt_deg=float(t)), positions=False)
        if list(e.output_labels) != list(d.output_labels) or list(e.input_labels) != list(d.input_labels):
            raise AssertionError(f"LFT and direct model signals differ at {t:g} deg")
        errs.append(_scaled_error(linear.frequency_response(e, w), linear.frequency_response(d, w)))
    worst = float(max(errs))
    k = int(np.argmax(errs))
    rows = (Row(area, f"inverse model responses at {tilts.size} tilts 0 .. 360 deg, worst (at {tilts[k]:g} deg)",
                worst, 0.0, "-", "1e-8 of the channel scale", within(worst, 1e-8),
                ("tests/mbs_jitter/lft/test_spacecraft_lft.py::test_fifty_random_parameter_sets",
                 "tests/mbs_jitter/lft/test_spacecraft_lft.py::test_reference_case_lft_with_positions"),
                "the spacecraft rebuilt at each tilt (mbs_jitter.linear.inverse_model)"),)
    return Case(area, rows, {"kind": "lft", "tilts_deg": tilts.tolist(), "errors": errs})


# ---------------------------------------------------------------------------------------------
# mu against brute force
# ---------------------------------------------------------------------------------------------
def flexible_loop():
    """A rigid inertia with two flexible modes under PD control, with two real uncertain parameters.

    theta'' = u / J, q_i'' + 2 z w_i q_i' + k_i q_i = phi_i u, y = theta + phi_1 q_1 + phi_2 q_2,
    u = -(kp y + kd y'); uncertain: k_1 = w1^2 (1 + 0.5 d1) and the measurement's participation
    of mode 2, c_2 = phi_2 (1 + 1.5 d2) (the loop of ``tests/mbs_jitter/lft/test_mu_verdict.py``).

    Returns
    -------
    mbs_jitter.lft.uss.UncertainSystem
        the closed loop, parameters ``k1`` and ``c2``.
    """
    from mbs_jitter.lft.lfr import LFR, Parameter
    from mbs_jitter.lft.uss import UncertainSystem

    J, w1, w2, z, p1, p2 = 1.0, 2.0, 5.0, 0.01, 0.5, -0.7
    kp, kd = 1.0, 1.4
    k1 = LFR.parameter(Parameter("k1", w1**2, w1**2 * 0.5, w1**2 * 1.5))
    c2 = LFR.parameter(Parameter("c2", p2, p2 * (1 + 1.5), p2 * (1 - 1.5)))
    zero, one = LFR.constant(np.zeros((1, 1))), LFR.constant(np.ones((1, 1)))
    A = LFR.block([[zero, one, zero, zero, zero, zero],
                   [zero, zero, zero, zero, zero, zero],
                   [zero, zero, zero, one, zero, zero],
                   [zero, zero, -k1, LFR.constant([[-2 * z * w1]]), zero, zero],
                   [zero, zero, zero, zero, zero, one],
                   [zero, zero, zero, zero, LFR.constant([[-w2**2]]), LFR.constant([[-2 * z * w2]])]])
    B = np.array([[0.0], [1.0 / J], [0.0], [p1], [0.0], [p2]])
    C = LFR.block([[one, zero, LFR.constant([[p1]]), zero, c2, zero],
                   [zero, one, zero, LFR.constant([[p1]]), zero, c2]])
    plant = UncertainSystem.from_matrices(A, B, C, np.zeros((2, 1)), ["u"], ["y", "yd"],
                                          ["th", "thd", "q1", "q1d", "q2", "q2d"])
    K = UncertainSystem.from_matrices(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), [[-kp, -kd]],
                                      ["y", "yd"], ["u"], [])
    return plant.feedback(K, sign=1.0)


def brute_force_margin(n: int, half: float = 4.0) -> tuple[float, float]:
    """Smallest ``||delta||_inf`` of :func:`flexible_loop` with a pole in the closed right half plane.

    The closed loop's poles from its A matrix written out by hand at each point of an n x n grid
    of [-half, half]^2 (k_1 = 4 (1 + 0.5 d1), c_2 = -0.7 (1 + 1.5 d2)), independent of the LFT.

    Parameters
    ----------
    n : int
        grid points per parameter.
    half : float
        half-width of the normalised box.

    Returns
    -------
    margin : float
        the smallest destabilising ``||delta||_inf`` on the grid (inf: none).
    step : float
        the grid's step.
    """
    J, w1, w2, z, p1, p2, kp, kd = 1.0, 2.0, 5.0, 0.01, 0.5, -0.7, 1.0, 1.4
    g = np.linspace(-half, half, n)
    best = np.inf
    for a in g:
        k1 = w1**2 * (1 + 0.5 * a)
        for b in g:
            if max(abs(a), abs(b)) >= best:
                continue
            c2 = p2 * (1 + 1.5 * b)
            Cy = np.array([1.0, 0.0, p1, 0.0, c2, 0.0])
            Cyd = np.array([0.0, 1.0, 0.0, p1, 0.0, c2])
            A = np.array([[0, 1, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0], [0, 0, 0, 1, 0, 0], [0, 0, -k1, -2 * z * w1, 0, 0],
                          [0, 0, 0, 0, 0, 1], [0, 0, 0, 0, -w2**2, -2 * z * w2]], float)
            Bu = np.array([0.0, 1.0 / J, 0.0, p1, 0.0, p2])
            Acl = A - np.outer(Bu, kp * Cy + kd * Cyd)
            if np.max(np.linalg.eigvals(Acl).real) >= 0.0:
                best = max(abs(a), abs(b))
    return float(best), float(g[1] - g[0])


def mu_against_brute_force(quick: bool = True) -> Case:
    """The robust stability margin of a two-mode loop: the search and the mu upper bound against brute force.

    The smallest destabilising perturbation the search finds equals the grid's margin to the
    grid's step; the guaranteed margin 1 / sup mu (the LMI upper bound over frequency) never
    exceeds it (plus a step) and is within 1.2 of it. Grid 161 x 161 (quick) or 1601 x 1601 (full).

    Parameters
    ----------
    quick : bool
        the coarse grid.

    Returns
    -------
    Case
        the area's rows (and the data of its figure).
    """
    from mbs_jitter.lft import analysis as an

    area = "mu bounds against brute force"
    n = 161 if quick else 1601
    test = "tests/mbs_jitter/lft/test_mu_verdict.py::test_robust_stability_margin_of_a_two_mode_loop_against_brute_force"
    sys = flexible_loop()
    exact, h = brute_force_margin(n)
    d = an.smallest_destabilising(sys, max_scale=4.0)
    if d is None:
        raise AssertionError("no destabilising perturbation found up to 4")
    w = np.concatenate([[0.0], np.logspace(-1, 1.5, 40)])
    mu = an.mu_sweep(sys, w, extra_omega_rad_s=[2 * np.pi * d.frequency_hz], target=1.1 / d.scale, refine_levels=4,
                     max_lmi_solves=60, solver="CLARABEL")
    guaranteed = 1.0 / mu.peak_upper
    src = f"closed-loop poles on a {n} x {n} grid of the box (step {h:.3g})"
    rows = (
        _row(area, "smallest destabilising perturbation (search) against the grid's margin", d.scale, exact, "-",
             atol=h, held_by=(test,), source=src),
        Row(area, "guaranteed margin 1 / sup mu (LMI upper bound): at most the true margin", guaranteed, exact, "-",
            f"<= reference + {h:.3g} (a bound)", within(guaranteed - exact, h), (test,), src),
        Row(area, "tightness of the bound: sup mu x destabilising scale", mu.peak_upper * d.scale, 1.0, "-",
            "<= 1.2", within(mu.peak_upper * d.scale, 1.2), (test,), "1 for an exact mu"),
    )
    return Case(area, rows, notes=() if not quick else
                ("quick form: the 161 x 161 grid; the full report uses 1601 x 1601 (the slow test's)",))


# ---------------------------------------------------------------------------------------------
# Nastran reads against the printed values
# ---------------------------------------------------------------------------------------------
_NUM = r"[-+]?(?:\d+\.\d*|\.\d+)(?:[EeDd][-+]?\d+)?"
_EIG_ROW = re.compile(rf"^\s+(\d+)\s+(\d+)\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s*$")


def printed_eigenvalue_rows(path: Path) -> np.ndarray:
    """Every row of the R E A L   E I G E N V A L U E S tables as printed, in file order.

    Rows shaped like the table's (mode, extraction order, eigenvalue, radians, cycles,
    generalised mass, generalised stiffness), read with a regular expression over the lines.

    Parameters
    ----------
    path : Path
        the f06 file.

    Returns
    -------
    numpy.ndarray
        (n, 7) array of the printed numbers.
    """
    raw = path.read_bytes().decode("latin-1")
    rows = [[float(x.replace("D", "E").replace("d", "e")) for x in m.groups()]
            for line in raw.split("\n") if (m := _EIG_ROW.match(line.rstrip("\r")))]
    return np.array(rows, float).reshape(-1, 7)


def nastran_real_runs(quick: bool = True, runs_dir: Path = REAL_RUNS_DIR) -> Case:
    """Each shipped real Nastran run: the reader's tables against the values printed in the file.

    For every ``.f06``/``.out`` of ``tests/data/nastran/real_runs``: the number of eigenvalue rows
    and the largest relative difference over the five printed columns; and, for each run printing
    them, the same largest difference over every printed value of its eigenvectors (EIGENVALUE,
    CYCLES, T1 .. R3 of each grid, scalar points), of its weight outputs (GPWG / WEIGHT CHECK:
    M O, S, I(S), I(Q), Q, the direction table's masses and centres of gravity, the percent change)
    and of its MEFFMASS tables (participation factors, effective masses and weights, the fractions
    and their sums, the totals and matrices). Print precision: relative 1e-6. The printed values
    are read by :mod:`mbs_jitter.validation.printed_f06`, without the reader.

    Parameters
    ----------
    quick : bool
        unused (every run: under a second).
    runs_dir : Path
        the folder of the runs.

    Returns
    -------
    Case
        the area's rows (and the data of its figure).
    """
    from nastran_io import read_f06

    area = "Nastran reads against the printed values"
    test = "tests/nastran_io/test_real_runs.py::test_eigenvalue_tables"
    files = sorted(p for p in runs_dir.glob("*") if p.suffix in (".f06", ".out")) if runs_dir.is_dir() else []
    if not files:
        return Case(area, (Row(area, "the shipped real runs", "absent", "-", "-", "-", "not run", (test,),
                               "printed tables", reason=f"{runs_dir} holds no run here (a source checkout has them)"),))
    rows = []
    for p in files:
        printed = printed_eigenvalue_rows(p)
        result = read_f06(p)
        tables = result.eigenvalues
        got = (np.vstack([np.column_stack([t.mode, t.extraction_order, t.eigenvalue, t.radians, t.cycles,
                                           t.generalized_mass, t.generalized_stiffness]) for t in tables])
               if tables else np.zeros((0, 7)))
        if got.shape != printed.shape:
            rows.append(Row(area, f"{p.name}: eigenvalue rows", float(got.shape[0]), float(printed.shape[0]), "rows",
                            "equal", "fail", (test,), "rows printed in the file"))
            rows.extend(_printed_blocks_rows(area, p, result))
            continue
        same_ids = bool(np.array_equal(got[:, :2], printed[:, :2]))
        err = relative_difference(got[:, 2:], printed[:, 2:]) if same_ids else math.inf
        rows.append(Row(area, f"{p.name}: {printed.shape[0]} eigenvalue rows in {len(tables)} tables, "
                              "largest relative difference", err, 0.0, "-", "1e-6 (print precision)",
                        within(err, 1e-6), (test,), "the rows printed in the file (regular expression)"))
        rows.extend(_printed_blocks_rows(area, p, result))
    notes: tuple[str, ...] = ()
    if not any("MEFFMASS" in r.compared for r in rows):
        notes = ("no run here prints MEFFMASS (the GPL-3.0 misams runs that do are not shipped; "
                 "tests/nastran_io/test_real_runs.py reads them where ../shared holds them); "
                 "a runs folder holding them gets their rows",)
    return Case(area, tuple(rows), notes=notes)


_TOL_PRINT = "1e-6 (print precision)"
_SRC_PRINT = "the values printed in the file (regular expression)"


def _differences(pairs: list[tuple[Any, Any]]) -> tuple[float, int]:
    """Largest relative difference over (reader, printed) pairs and the number of printed values.

    A value printed N/A (NaN) must be NaN on the reader's side too (else the difference is
    infinite); shapes that differ give an infinite difference.
    """
    worst, count = 0.0, 0
    for have, want in pairs:
        a, b = np.asarray(have, float), np.asarray(want, float)
        if a.shape != b.shape:
            return math.inf, count + b.size
        nan_a, nan_b = np.isnan(a), np.isnan(b)
        if not np.array_equal(nan_a, nan_b):
            return math.inf, count + b.size
        keep = ~nan_b
        worst = max(worst, relative_difference(a[keep], b[keep]))
        count += b.size
    return worst, count


def _printed_blocks_rows(area: str, path: Path, result: Any) -> list[Row]:
    """The eigenvector, weight-output and MEFFMASS rows of one run (none for a family it does not print)."""
    from mbs_jitter.validation import printed_f06 as pf

    text = pf.read_lines(path)
    rows: list[Row] = []

    def add(family: str, test: str, what: str, n_printed: int, n_read: int, pairs: list) -> None:
        if n_printed != n_read:
            rows.append(Row(area, f"{path.name}: {family} outputs", float(n_read), float(n_printed), "outputs",
                            "equal", "fail", (test,), _SRC_PRINT))
            return
        err, count = _differences(pairs)
        rows.append(Row(area, f"{path.name}: {what}, largest relative difference over {count} printed values",
                        err, 0.0, "-", _TOL_PRINT, within(err, 1e-6), (test,), _SRC_PRINT))

    sets = pf.eigenvector_sets(text)
    if sets:
        pairs: list = []
        got = result.eigenvectors
        for s, v in zip(sets, got):
            modes = list(s.modes)
            if list(v.mode) != modes:
                pairs.append((np.zeros(0), np.zeros(1)))  # other modes: a shape mismatch, infinite
                continue
            pairs.append((v.eigenvalue, [s.modes[m]["eigenvalue"] for m in modes]))
            pairs.append((v.cycles, [s.modes[m]["cycles"] for m in modes]))
            col = {int(g): i for i, g in enumerate(v.grid_ids)}
            scol = {int(g): i for i, g in enumerate(v.scalar_ids)}
            for i, m in enumerate(modes):
                grids = s.modes[m]["grids"]
                if not set(grids) <= set(col) or not set(s.modes[m]["scalars"]) <= set(scol):
                    pairs.append((np.zeros(0), np.zeros(1)))
                    continue
                pairs.append((v.values[i, [col[g] for g in grids]], list(grids.values())))
                scalars = s.modes[m]["scalars"]
                if scalars:
                    pairs.append((v.scalar_values[i, [scol[q] for q in scalars]], list(scalars.values())))
        n_modes = sum(len(s.modes) for s in sets)
        add("eigenvector", "tests/nastran_io/test_real_runs.py::test_eigenvectors",
            f"{n_modes} eigenvectors in {len(sets)} sets", len(sets), len(got), pairs)

    blocks = pf.weight_blocks(text)
    if blocks:
        got_w = result.weight_checks()
        pairs = []
        for w, g in zip(blocks, got_w):
            for attr, want in w.arrays().items():
                have = getattr(g, attr)
                if want is None or have is None:
                    if (want is None) != (have is None):
                        pairs.append((np.zeros(0), np.zeros(1)))
                    continue
                pairs.append((have, want))
        add("weight", "tests/nastran_io/test_real_runs.py::test_weight_checks",
            f"{len(blocks)} weight outputs (GPWG / WEIGHT CHECK: mass, centre of gravity, inertia)",
            len(blocks), len(got_w), pairs)

    meff = pf.meff_blocks(text)
    if meff:
        got_m = result.meffmass
        pairs = []
        for b, g in zip(meff, got_m):
            for key, attr in (("PF", "participation_factors"), ("EM", "effective_mass"),
                              ("EW", "effective_weight")):
                t, have = b.tables.get(key), getattr(g, attr)
                if t is None or have is None:
                    if (t is None) != (have is None):
                        pairs.append((np.zeros(0), np.zeros(1)))
                    continue
                pairs += [(have.frequency_hz, t.freq), (have.values, t.values)]
                if t.total is not None or have.total is not None:
                    pairs.append((np.zeros(0), np.zeros(1)) if have.total is None or t.total is None
                                 else (have.total, t.total))
            ft, fr, frac = b.tables.get("FT"), b.tables.get("FR"), g.effective_mass_fraction
            if ft is not None and fr is not None and frac is not None and frac.sums is not None:
                v = np.hstack([np.array(ft.values), np.array(fr.values)])  # FRACTION, SUM pairs, T1 .. R3
                pairs += [(frac.frequency_hz, ft.freq), (frac.values, v[:, 0::2]), (frac.sums, v[:, 1::2])]
            elif (ft is None) != (frac is None):
                pairs.append((np.zeros(0), np.zeros(1)))
            for attr, printed in (("total_effective_mass_fraction", b.total_fraction),
                               ("effective_mass_matrix", b.matrices.get("EFFECTIVE MASS MATRIX")),
                               ("a_set_rigid_body_mass_matrix", b.matrices.get("A-SET RIGID BODY MASS MATRIX"))):
                have = getattr(g, attr)
                if printed is None or have is None:
                    if (printed is None) != (have is None):
                        pairs.append((np.zeros(0), np.zeros(1)))
                    continue
                pairs.append((have, printed))
        add("MEFFMASS", "tests/nastran_io/test_real_runs.py::test_meffmass",
            f"MEFFMASS of {len(meff)} subcases (modal effective masses and fractions)", len(meff), len(got_m), pairs)
    return rows


# ---------------------------------------------------------------------------------------------
# Exudyn mesh path against the linear model
# ---------------------------------------------------------------------------------------------
def exudyn_mesh_path(quick: bool = True) -> Case:
    """A wing's FFRF body from its rod mesh in Exudyn, linearised, against the linear model.

    A coarse one-panel wing (mesh size 0.5 m, six modes) on a 2500 kg hub at 30 deg: the first
    four flexible frequencies within 0.5 %, the fifth (the yoke's in-plane bending, 3 % low on
    this coarse rod mesh) within 3.5 %, attitude responses within 2 % off resonance below 30 Hz.

    Parameters
    ----------
    quick : bool
        unused (the coarse wing either way: about 15 s).

    Returns
    -------
    Case
        the area's rows (and the data of its figure).
    """
    from mbs_jitter.hifi.compare import compare_at_tilt
    from mbs_jitter.hifi.exudyn_adapter import ffrf_body_from_mesh
    from mbs_jitter.spacecraft import Appendage, RevoluteJoint, RigidHub, Spacecraft
    from structures.reference import WingStructure, build_appendage
    from structures.solid_rod import wing_rod_mesh

    area = "Exudyn mesh path against the linear model"
    test = "tests/mbs_jitter/hifi/test_hifi_mesh_path.py::test_spacecraft_with_mesh_body_linearised_against_the_linear_model"
    p = WingStructure.model_validate({"mesh_size_m": 0.5, "n_panels": 1})
    mesh = wing_rod_mesh(p)
    body = ffrf_body_from_mesh("north_wing", mesh.nodes_m, mesh.M, mesh.K, mesh.root_nodes, 6, p.zeta,
                               triangles=mesh.triangles, assumptions=mesh.assumptions)
    h = build_appendage("north_wing", p).hybrid.truncated(6)
    sc = Spacecraft(RigidHub(2500.0, np.diag([4500.0, 4000.0, 3000.0]), np.zeros(3)),
                    (Appendage(h, np.array([0.0, 1.25, 0.0]), np.eye(3), RevoluteJoint(np.array([0.0, 1.0, 0.0]), 0.0)),))
    row = compare_at_tilt(sc, 30.0, f_max_hz=30.0, bodies={"north_wing": body}, bodies_label="mesh",
                          hub_torques=True)
    rows = [_row(area, f"flexible mode {k + 1} at 30 deg (Exudyn linearised vs linear model)",
                 float(row.freq_hz_exudyn[k]), float(row.freq_hz_lft[k]), "Hz", rtol=5e-3 if k < 4 else 0.035,
                 held_by=(test,), source="the linear model of the structures' hybrid wing")
            for k in range(5)]
    err = float(row.max_rel_frf_err_attitude_off_resonance)
    rows.append(Row(area, "attitude responses (hub torques, drive) off resonance below 30 Hz, largest relative "
                          "difference", err, 0.0, "-", "0.02", within(err, 0.02), (test,),
                    "the linear model's responses"))
    return Case(area, tuple(rows), notes=(
        "mode 5 (56 Hz, the yoke's in-plane bending with the panel) is 3 % low on this coarse rod mesh and "
        "converges with the rod's mesh size; hence its wider tolerance",))


# ---------------------------------------------------------------------------------------------
# SADM lines, wheel lines and nutation, mirror margins
# ---------------------------------------------------------------------------------------------
def sadm_lines(quick: bool = True) -> Case:
    """The drive on its rigid load (60 s, 20 s of start-up skipped) at mu = 1 and 4 against its closed forms.

    Micro-steps issued per second (counted in the simulation) against f_mu = mu w_SA N_red /
    alpha_full (within one step over the window), and the mean output speed over whole
    electrical periods against the commanded w_SA (relative 1e-3).

    Parameters
    ----------
    quick : bool
        unused (two runs of about ten seconds).

    Returns
    -------
    Case
        the area's rows (and the data of its figure).
    """
    from mbs_jitter.config.sadm import SadmConfig
    from mbs_jitter.sadm.simulate import simulate_rigid
    from mbs_jitter.sadm.study import summarize

    area = "SADM lines against their closed forms"
    rows = []
    for mu in (1, 4):
        cfg = SadmConfig(n_wings=1, mu=mu, duration_s=60.0)
        s = summarize(simulate_rigid(cfg), 20.0)
        f_mu = mu * cfg.omega_sa_deg_s * cfg.n_red / cfg.alpha_full_deg
        t_win = s.window_s[1] - s.window_s[0]
        rows.append(_row(area, f"mu = {mu}: micro-steps per second over {t_win:.0f} s", s.micro_steps_per_s, f_mu,
                         "1/s", atol=1.0 / t_win, held_by=("tests/mbs_jitter/sadm/test_sadm_physics.py::test_fundamental_is_exact_in_the_output",),
                         source=f"f_mu = mu w_SA N_red / alpha_full (w_SA {cfg.omega_sa_deg_s} deg/s, "
                                f"N_red {cfg.n_red:g}, alpha_full {cfg.alpha_full_deg:g} deg)"))
        rows.append(_row(area, f"mu = {mu}: mean output speed over whole periods", s.mean_output_speed_deg_s,
                         cfg.omega_sa_deg_s, "deg/s", rtol=1e-3,
                         held_by=("tests/mbs_jitter/sadm/test_sadm_physics.py::test_mean_output_speed_over_whole_steps",),
                         source="the commanded w_SA (paper Table 1)"))
    return Case(area, tuple(rows))


def fast_drive_lines(quick: bool = True) -> Case:
    """The fast drive level (``averaged-multirate``) against the switched 100 kHz drive on the rigid load.

    At mu = 4, 16 and 64 (40 s, the first 8 s skipped): the largest of the output torque's first six
    micro-step harmonics (exact DFT on whole periods) on the fast level against the switched run's,
    within 1 %; the notes give the averaged bridge's own figure, which the fast level's
    ripple-averaged rotor friction (``_kernels.sadm.dither_friction``) corrects.

    Parameters
    ----------
    quick : bool
        unused (nine runs of under a second).

    Returns
    -------
    Case
        the area's rows and notes.
    """
    from mbs_jitter.config.limits import MULTIRATE_FIDELITY
    from mbs_jitter.config.sadm import SadmConfig
    from mbs_jitter.sadm.simulate import simulate_rigid
    from mbs_jitter.sadm.study import harmonic_table

    area = "Fast drive level against the switched drive"
    rows = []
    notes = []
    for mu in (4, 16, 64):
        lines = {fid: harmonic_table(simulate_rigid(SadmConfig(n_wings=1, mu=mu, duration_s=40.0, fidelity=fid)), 6, 8.0)
                 for fid in ("switched", MULTIRATE_FIDELITY, "averaged")}
        main = int(np.argmax(lines["switched"]))
        rows.append(_row(area, f"mu = {mu}: largest micro-step torque line (harmonic {main + 1}), N m",
                         lines[MULTIRATE_FIDELITY][main], lines["switched"][main], "N m", rtol=0.01,
                         held_by=("tests/mbs_jitter/sadm/test_sadm_multirate.py::test_torque_lines_of_the_fast_level",),
                         source="the switched 100 kHz drive (PWM carrier and comparator at the fine step)"))
        notes.append(f"mu = {mu}: the averaged bridge alone (no ripple-averaged friction) gives that line "
                     f"{relative_difference(lines['averaged'][main], lines['switched'][main]):+.2%} off the switched one.")
    notes.append("The closed-loop figures (APE, RPE per axis over 1000 s on the Fig. 13 sweep, and the switched "
                 "drive at 500 kHz as the check of its own step) are benchmarks/bench_drive.py's.")
    return Case(area, tuple(rows), notes=tuple(notes))


def wheel_lines_and_nutation(quick: bool = True) -> Case:
    """A wheel's lines against C_i Omega^2 at h_i Omega, and the nutation of a rigid spacecraft.

    Lines of a wheel at 1800 rpm (Masterson, Miller and Grogan 2002, Eq. 1): the radial force's
    amplitude on each radial direction; the nutation of a rigid free body with momentum h:
    sqrt(h^T J h / det J) (h / sqrt(Jx Jy) for h along a principal axis, Wie).

    Parameters
    ----------
    quick : bool
        unused.

    Returns
    -------
    Case
        the area's rows (and the data of its figure).
    """
    from mbs_jitter import hybrid_assembly
    from mbs_jitter.config.sources import SourcesConfig
    from mbs_jitter.sources import radial_basis, source_set
    from mbs_jitter.spacecraft import RigidHub, Spacecraft

    area = "wheel lines and nutation against hand formulas"
    harmonics, coefficients = (1.0, 2.0, 5.3), (1.0e-5, 1.0e-6, 4.0e-7)  # coefficients C_i in kg m
    rf = {"harmonics": list(harmonics), "coefficients": list(coefficients), "unit": "kg m"}
    rpm = 1800.0
    wheel = source_set(SourcesConfig.model_validate({
        "wheel_models": {"m": {"polar_inertia_kg_m2": 0.06, "radial_force": rf}},
        "wheels": {"rw": {"model": "m", "position_m": [0.4, 0.2, -0.6], "axis": [0.3, -0.5, 0.8],
                          "speed": {"profile": "constant", "rpm": rpm}}}})).wheels[0]
    lines = wheel.lines(np.zeros(3))
    r1, _ = radial_basis(wheel.axis)
    om = rpm * RPM_TO_RAD_S
    rows = []
    idx = [i for i, lab in enumerate(lines.labels) if " radial_force " in lab]
    wheel_test = "tests/mbs_jitter/sources/test_wheel.py::test_lines_are_c_omega_squared_at_h_omega"
    for i, hh, c in zip(idx, harmonics, coefficients):
        rows.append(_row(area, f"wheel at {rpm:g} rpm, radial force line h = {hh:g}: frequency",
                         float(lines.freq_hz[i]), hh * om / (2 * math.pi), "Hz", rtol=1e-12, held_by=(wheel_test,),
                         source="h_i Omega / (2 pi) (Masterson et al. 2002, Eq. 1)"))
        rows.append(_row(area, f"wheel at {rpm:g} rpm, radial force line h = {hh:g}: amplitude on r1",
                         float(abs(lines.phasor[i][:3] @ r1)), c * om * om, "N", rtol=1e-12, held_by=(wheel_test,),
                         source="C_i Omega^2 (Masterson et al. 2002, Eq. 1)"))
    J = np.array([[4500.0, 30.0, -12.0], [30.0, 4000.0, 8.0], [-12.0, 8.0, 3000.0]])
    nut_test = "tests/mbs_jitter/test_momentum.py::test_rigid_nutation_closed_form"
    for h, Jh in (([0.0, 0.0, 50.0], np.diag([4500.0, 4000.0, 3000.0])), ([10.0, -20.0, 35.0], J)):
        hv = np.array(h)
        sc = Spacecraft(RigidHub(1000.0, Jh, np.zeros(3), hv), (), name="rigid")
        got = float(hybrid_assembly.flexible_frequencies_hz(sc, locked=True)[0])
        if np.count_nonzero(hv) == 1:
            ref, src = h[2] / math.sqrt(Jh[0, 0] * Jh[1, 1]) / (2 * math.pi), "h / sqrt(Jx Jy) (Wie)"
        else:
            ref, src = math.sqrt(hv @ Jh @ hv / np.linalg.det(Jh)) / (2 * math.pi), "sqrt(h^T J h / det J)"
        rows.append(_row(area, f"rigid spacecraft with h = {h} N m s: nutation", got, ref, "Hz", rtol=1e-10,
                         held_by=(nut_test,), source=src))
    return Case(area, tuple(rows))


def mirror_margins(quick: bool = True) -> Case:
    """The mirror's PI designs per CCD delay: their margins against the definitions and a Pade model.

    For each delay (1, 10, 20 ms, paper section 4.3; the paper's low-pass camera): |L(j w_c)|
    against 1, arg L(j w_c) + 180 deg against the phase margin, and python-control's margins of the
    loop with a Pade(10) delay against the exact-delay margins (0.05 deg, 0.02 dB).

    Parameters
    ----------
    quick : bool
        unused.

    Returns
    -------
    Case
        the area's rows (and the data of its figure).
    """
    import control

    from mbs_jitter.fsm.design import synthesize_pi_per_delay
    from mbs_jitter.fsm.loop import open_loop_response
    from mbs_jitter.fsm.model import fsm_transfer_function, identified_parameters

    area = "mirror margins against their definitions"
    rows = []
    for d in synthesize_pi_per_delay(identified_parameters(), (1e-3, 10e-3, 20e-3), camera_model="paper-lowpass"):
        m, loop = d.margins, d.loop
        tag = f"delay {1e3 * loop.ccd.delay_s:g} ms"
        lc = complex(open_loop_response(loop, 1j * m.crossover_rad_s))
        rows.append(_row(area, f"{tag}: |L(j w_c)| at the crossover", abs(lc), 1.0, "-", rtol=1e-9,
                         held_by=("tests/mbs_jitter/fsm/test_fsm_design.py::test_margin_definitions_on_the_response",), source="definition of w_c"))
        rows.append(_row(area, f"{tag}: phase margin", m.pm_deg, 180.0 + math.degrees(np.angle(lc)), "deg", atol=1e-6,
                         held_by=("tests/mbs_jitter/fsm/test_fsm_design.py::test_margin_definitions_on_the_response",),
                         source="PM = 180 deg + arg L(j w_c)"))
        num, den = control.pade(loop.ccd.delay_s, 10)
        pi = control.tf([loop.gains.kp_V_per_rad, loop.gains.ki_V_per_rad_s], [1.0, 0.0])
        ccd = control.tf([1.0], [loop.ccd.time_constant_s, 1.0])
        gm, pm, _, _ = control.margin(pi * 0.5 * fsm_transfer_function(loop.mirror) * 2.0 * ccd * control.tf(num, den))
        src = "python-control margins of the loop with a Pade(10) delay"
        rows.append(_row(area, f"{tag}: phase margin (exact delay vs Pade)", m.pm_deg, pm, "deg", atol=0.05,
                         held_by=("tests/mbs_jitter/fsm/test_fsm_design.py::test_exact_margins_agree_with_a_high_order_pade_model",), source=src))
        rows.append(_row(area, f"{tag}: gain margin (exact delay vs Pade)", m.gm_db, 20 * math.log10(gm), "dB",
                         atol=0.02, held_by=("tests/mbs_jitter/fsm/test_fsm_design.py::test_exact_margins_agree_with_a_high_order_pade_model",),
                         source=src))
    return Case(area, tuple(rows))


# ---------------------------------------------------------------------------------------------
# the paper's findings
# ---------------------------------------------------------------------------------------------
def paper_findings(quick: bool = True, record: Path | None = None) -> Case:
    """The paper's findings (section 3, Fig. 13; section 4.3) side by side with the calibration record's.

    The record (``mbs_jitter/data/calibration/paper.json``, written by ``mbs-jitter calibrate
    --paper``) holds the full 1000 s budget runs of the paper's cases at the chosen values; each
    finding is evaluated again here on those cases against the budget's requirements. A finding
    met is reproduced (pass); one not met is "not reproduced" with the record's reason.

    Parameters
    ----------
    quick : bool
        unused (the record's figures; its budget runs take minutes, see ``mbs-jitter calibrate``).
    record : Path or None
        the record (default: the one the package ships).

    Returns
    -------
    Case
        the area's rows (and the data of its figure).
    """
    from mbs_jitter.budget.calibrate import FINDINGS, PAPER_CASES, CaseFigures, evaluate_findings
    from mbs_jitter.scenario import load_scenario

    area = "the paper's findings"
    path = record or Path(__file__).resolve().parents[1] / "data" / "calibration" / "paper.json"
    rec = json.loads(path.read_text(encoding="utf-8"))
    full = rec["verification"]
    figs = {(c["mu"], c["n_red"]): CaseFigures(c["mu"], c["n_red"], c["rpe_rad"], c["ape_rad"], c["source"])
            for c in full["cases"]}
    if set(figs) != set(PAPER_CASES):
        raise AssertionError(f"{path}: the record's cases {sorted(figs)} are not the paper's {sorted(PAPER_CASES)}")
    table: Any = load_scenario().tables()[2]
    results = evaluate_findings(figs, rpe_req_rad=table.rpe_requirement_rad, ape_req_rad=table.ape_requirement_rad)
    held = ("tests/mbs_jitter/budget/test_calibrate_paper.py::test_the_record_findings_follow_from_its_cases",)
    rpe_nrad, ape_urad = 1e9 * table.rpe_requirement_rad, 1e6 * table.ape_requirement_rad
    thresholds = {"rpe_fails": f"largest RPE of x, y >= {rpe_nrad:g} nrad", "rpe_met": f"largest RPE of x, y <= {rpe_nrad:g} nrad",
                  "ape_met": f"largest APE of x, y <= {ape_urad:g} urad", "y_worst": "RPE y > RPE x, z",
                  "rpe_y_value": "RPE y within 10 % of 37.42 nrad"}
    rows = []
    for fd, r in zip(FINDINGS, results):
        tol = thresholds.get(fd.kind, fd.kind)
        if r.met:
            rows.append(Row(area, fd.name, r.detail, fd.text, "-", tol, "pass", held, "the paper, section 3 / Fig. 13"))
        else:
            rows.append(Row(area, fd.name, r.detail, fd.text, "-", tol, "not reproduced", held,
                            "the paper, section 3 / Fig. 13", reason=rec["why_not"][fd.name]))
    rpe = figs[(64, 160.0)].rpe_rad["y"]
    verdict = "meets" if rpe <= table.rpe_requirement_rad else "fails"
    rows.append(Row(area, "mirror_corrects_n160_mu64",
                    f"the case {verdict} the requirement uncorrected ({1e9 * rpe:.3g} nrad against "
                    f"{1e9 * table.rpe_requirement_rad:g})",
                    "the mirror corrects N_red = 160, mu = 64, failing uncorrected (37.42 nrad)", "-",
                    f"uncorrected RPE y >= {rpe_nrad:g} nrad", "not reproduced",
                    ("tests/mbs_jitter/budget/test_budget_mirror_findings.py::test_the_reasons_cited_exist_in_the_record",),
                    "the paper, section 4.3", reason=rec["mirror_why_not"]))
    return Case(area, tuple(rows), notes=(
        f"figures of the record's full stage ({rec['full_s']:g} s per case, {rec['settle_s']:g} s settling, "
        f"convention {rec['convention']!r}); a finding not met is not a failure of the tool: the record says why",))


#: the areas in the report's order: (name, case function)
AREAS: tuple[tuple[str, Callable[[bool], Case]], ...] = (
    ("paper", paper_findings),
    ("beam", beam_blevins),
    ("plate", plate_leissa),
    ("assembly", assembly_agreement),
    ("lft", lft_against_direct),
    ("mu", mu_against_brute_force),
    ("nastran", nastran_real_runs),
    ("exudyn", exudyn_mesh_path),
    ("sadm", sadm_lines),
    ("drive", fast_drive_lines),
    ("wheels", wheel_lines_and_nutation),
    ("mirror", mirror_margins),
)
