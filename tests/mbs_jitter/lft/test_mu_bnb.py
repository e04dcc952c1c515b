"""The branch and bound over the parameter box against brute force and a closed form.

Reference values: the robust stability margin of the two-mode loop of ``test_mu_verdict`` by
brute-force gridding of its two parameters (the loop's poles), and the exact real mu of a
complex 2x2 matrix with two real scalars (closed form derived in ``test_mu_verdict``).
"""

from __future__ import annotations

import numpy as np
import pytest

from mbs_jitter.lft import analysis as an
from mbs_jitter.lft.mu_bnb import bnb_chains, mu_bnb
from tests.mbs_jitter.lft.test_mu_verdict import _brute_force_margin, _exact_real_mu_2x2, _flexible_loop


@pytest.fixture(scope="module")
def loop_at_crossing():
    sys = _flexible_loop()
    exact, h = _brute_force_margin(sys, n=161)
    d = an.smallest_destabilising(sys, max_scale=4.0)
    nd = sys.S.order
    M = sys.delta_channel_response(2 * np.pi * d.frequency_hz)[:nd, :nd]
    return M, list(sys.S.labels), exact, h, d


@pytest.mark.parametrize("bound", ["dg", pytest.param("d", marks=pytest.mark.slow)])
def test_bnb_bound_at_the_crossing_is_within_1_2_of_the_brute_force_and_never_below(loop_at_crossing, bound):
    """At the frequency where the smallest destabilising perturbation puts its pole on the axis,
    mu = 1 / margin: the B&B proves 1.15 / margin and cannot prove 0.95 / margin (it finds a
    singular point inside that box instead, a lower bound between the two)."""
    M, labels, exact, h, d = loop_at_crossing
    sup_mu_hi, sup_mu_lo = 1.0 / (exact - h), 1.0 / (exact + h)  # brute force: sup mu to the grid's step
    up = mu_bnb(M, labels, 1.15 * sup_mu_lo, max_boxes=4000, bound=bound)
    assert up.proven
    assert up.beta >= sup_mu_lo  # a bound: never below mu at the crossing (brute force)
    assert up.beta <= 1.2 * sup_mu_hi  # and within 1.2 of it
    low = mu_bnb(M, labels, 0.95 * sup_mu_lo, max_boxes=4000, bound=bound)
    assert not low.proven
    assert 0.95 * sup_mu_lo <= low.lower <= sup_mu_hi
    delta = np.array([low.lower_deltas[k] for k in dict.fromkeys(labels)])
    e = [list(dict.fromkeys(labels)).index(x) for x in labels]
    assert abs(np.linalg.det(np.eye(len(labels)) - M @ np.diag(delta[e]))) <= 1e-6 * np.linalg.norm(M, 2)


@pytest.mark.parametrize("seed", [1, pytest.param(2, marks=pytest.mark.slow), pytest.param(3, marks=pytest.mark.slow)])
def test_bnb_on_complex_two_by_two_against_the_exact_real_mu(seed):
    """The matrices of the closed-form test: proven at 1.1 x the exact mu, not at 0.9 x (with the complex
    per-box bound, so that the proof rests on the branching)."""
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(2, 2)) + 1j * rng.normal(size=(2, 2))
    d1, d2 = 0.5, -0.4
    M[0, 0] = (-1 + M[1, 1] * d2 + M[0, 1] * M[1, 0] * d1 * d2) / (-d1 + M[1, 1] * d1 * d2)
    exact = _exact_real_mu_2x2(M)
    up = mu_bnb(M, ["a", "b"], 1.1 * exact, max_boxes=20000, bound="d")
    assert up.proven
    assert up.boxes > 1  # the complex bound alone does not prove the whole box: the branching does
    r = mu_bnb(M, ["a", "b"], 0.9 * exact, max_boxes=20000, bound="d")
    assert not r.proven and 0.9 * exact <= r.lower <= exact * (1 + 1e-9)


@pytest.fixture(scope="module")
def reference_loop_1_mode():
    """The reference PD attitude loop with 1 mode per appendage (36 channels: tau and the array frequency)."""
    from mbs_jitter.aocs import REFERENCE_PD
    from mbs_jitter.lft.spacecraft_lft import spacecraft_lft
    from mbs_jitter.lft.study import closed_loop, truncated
    from mbs_jitter.scenario import build_spacecraft, load_scenario

    s = load_scenario()
    return closed_loop(spacecraft_lft(truncated(build_spacecraft(s), 1), s.uncertainty, positions="attitude"),
                       REFERENCE_PD)


def test_a_partition_carried_to_a_nearby_frequency_proves_it_and_a_foreign_one_is_ignored(reference_loop_1_mode):
    """The sub-boxes proven at 0.5 Hz (mu <= 1.2 x 0.2, the brute-force sup mu of the LFT README), with their
    scalings, start 0.505 Hz: it is proven again, mostly by the carried scalings, in fewer bound computations
    than from the root. Leaves of another box (another beta) do not tile this box: they are ignored and the
    run starts from the root."""
    CL = reference_loop_1_mode
    nd, labels = CL.S.order, list(CL.S.labels)
    M1, M2 = (CL.delta_channel_response(2 * np.pi * f)[:nd, :nd] for f in (0.5, 0.505))
    beta = 0.24
    first = mu_bnb(M1, labels, beta, max_boxes=4000, full_range=("tau",), keep_leaves=True)
    assert first.proven and len(first.leaves) > 1
    vol = sum(np.prod(2 * lf.r) for lf in first.leaves)
    assert vol == pytest.approx(np.prod(2 * np.array(first.root)), rel=1e-12)  # the leaves tile the box
    fresh = mu_bnb(M2, labels, beta, max_boxes=4000, full_range=("tau",))
    carried = mu_bnb(M2, labels, beta, max_boxes=4000, full_range=("tau",), start=first.leaves)
    assert fresh.proven and carried.proven
    assert carried.reused > len(first.leaves) // 2 and carried.boxes < fresh.boxes
    other = mu_bnb(M2, labels, 0.3, max_boxes=4000, full_range=("tau",), start=first.leaves)
    assert other.proven and other.reused == 0
    chained = bnb_chains([M1, M2], labels, beta, max_boxes=4000, full_range=("tau",))  # the same in one chain
    assert [r.proven for r in chained] == [True, True] and chained[1].reused == carried.reused


def test_a_tilt_is_kept_in_unit_range_only_where_tau_and_its_twin_give_one_system(reference_loop_1_mode):
    """The spacecraft LFT (rotations rational in tau) passes both conditions; a parameter merely named
    tau that is not a rotation is refused, with the reason; above beta = 1 nothing is capped."""
    CL = reference_loop_1_mode
    names, note = an.full_range_tilts(CL, 0.24)
    assert names == ["tau"] and "well posed" in note
    names, note = an.full_range_tilts(_flexible_loop("tau"), 0.24)  # a stiffness named tau
    assert names == [] and "differs" in note
    assert an.full_range_tilts(CL, 1.5)[0] == []
    with pytest.raises(ValueError, match="full_range names"):
        mu_bnb(np.eye(2), ["a", "b"], 0.5, full_range=("tau",))


def test_the_tilt_kept_in_unit_range_gives_the_same_verdicts_as_the_whole_box(reference_loop_1_mode):
    """The reference loop at 0 Hz (1 mode per appendage): the smallest destabilising perturbation is the
    array frequency scale at -5 (brute force in the LFT README), any tilt. With tau in [-1, 1] the branch
    and bound proves 1.2 / 5 and finds a singular point for 0.95 / 5, as it does on the whole box."""
    CL = reference_loop_1_mode
    nd = CL.S.order
    M, labels = CL.delta_channel_response(0.0)[:nd, :nd], list(CL.S.labels)
    for full in ((), ("tau",)):
        up = mu_bnb(M, labels, 1.2 / 5.0, max_boxes=20000, full_range=full)
        assert up.proven, full
        low = mu_bnb(M, labels, 0.95 / 5.0, max_boxes=20000, full_range=full)
        assert not low.proven and 0.95 / 5.0 <= low.lower <= 1.0 / 5.0 * (1 + 1e-6), full
    assert up.root[list(dict.fromkeys(labels)).index("tau")] == 1.0


def test_bnb_rejects_a_bad_bound():
    with pytest.raises(ValueError, match="beta must be > 0"):
        mu_bnb(np.eye(2), ["a", "b"], 0.0)


@pytest.mark.slow
def test_bnb_proves_the_target_on_the_reference_loop_at_zero_frequency():
    """The reference PD loop (4 modes per appendage, 48 channels): at 0 Hz, where the lower bound 0.2 is
    attained (the array frequency scale reaching 0 at normalised -5, brute force in the LFT README), the
    branch and bound proves mu <= 1.15 x 0.2, a ratio of 1.15 at that grid point (3 s on one core, idle machine)."""
    from mbs_jitter.aocs import REFERENCE_PD
    from mbs_jitter.lft.spacecraft_lft import spacecraft_lft
    from mbs_jitter.lft.study import closed_loop, truncated
    from mbs_jitter.scenario import build_spacecraft, load_scenario

    s = load_scenario()
    CL = closed_loop(spacecraft_lft(truncated(build_spacecraft(s), 4), s.uncertainty, positions="attitude"),
                     REFERENCE_PD)
    d = an.smallest_destabilising(CL)
    assert d is not None and d.scale == pytest.approx(5.0, rel=1e-6)  # 1 + 0.2 delta = 0
    nd = CL.S.order
    r = mu_bnb(CL.delta_channel_response(0.0)[:nd, :nd], list(CL.S.labels), 1.15 / d.scale, max_boxes=20000)
    assert r.proven
    assert r.beta * d.scale <= 1.2


@pytest.mark.slow
def test_the_sweep_proves_a_ratio_of_1_2_on_the_reference_loop():
    """The sweep of ``lft --json`` on the reference PD loop (4 modes per appendage, 48 channels, the
    default grid of 60 points, the poles' frequencies and the refinement): with the branch and bound at
    every point above 1.19 x the lower bound, every grid point is proven, so mu_peak_upper / mu_peak_lower
    <= 1.2 against the brute-force sup mu of 0.2 (LFT README). About 1.6 min on 2 processes (96 s, load about 2)."""
    from mbs_jitter.aocs import REFERENCE_PD
    from mbs_jitter.lft.spacecraft_lft import spacecraft_lft
    from mbs_jitter.lft.study import closed_loop, truncated
    from mbs_jitter.scenario import build_spacecraft, load_scenario

    s = load_scenario()
    CL = closed_loop(spacecraft_lft(truncated(build_spacecraft(s), 4), s.uncertainty, positions="attitude"),
                     REFERENCE_PD)
    d = an.smallest_destabilising(CL)
    assert d is not None and d.scale == pytest.approx(5.0, rel=1e-6)
    w = np.concatenate([[0.0], np.logspace(-2, np.log10(2 * np.pi * 100.0), 59)])
    mu = an.mu_sweep(CL, w, extra_omega_rad_s=[2 * np.pi * d.frequency_hz], target=1.19 / d.scale, lmi=False,
                     bnb_max_boxes=20000, bnb_time_s=600.0, bnb_workers=2)
    assert mu.bnb["points_not_proven"] == 0 and mu.bnb["tilts_kept_in_unit_range"] == 1
    lower = max(mu.peak_lower, 1.0 / d.scale)
    assert lower == pytest.approx(0.2, rel=1e-6)
    assert mu.peak_upper / lower <= 1.2
    assert set(mu.methods) <= {"bnb", "descent"} and mu.peak_upper <= 1.19 / d.scale * (1 + 1e-12)


def _blocks(labels):
    names = list(dict.fromkeys(labels))
    return names, [np.flatnonzero(np.array(labels) == nm) for nm in names]


def test_the_cholesky_certificate_agrees_with_the_generalized_eigenvalue_and_refuses_a_singular_box():
    """``certifies`` against the certificate by the pencil's largest generalized eigenvalue
    (``mu_lmi.dg_certificate``, an independent computation): on random matrices and random block scalings
    they agree wherever the eigenvalue is not within 1e-6 of 1. On ``N = diag(1.1, 0.5)`` (two scalars; real mu
    1.1: ``delta_1 = 1 / 1.1`` makes ``I - N Delta`` singular) no scaling can prove ``mu < 1``:
    ``e_1^H X e_1 = -0.21 P_11 < 0`` for every ``P`` and ``Q``, so none is accepted."""
    from mbs_jitter.lft import mu_lmi
    from mbs_jitter.lft.mu_bnb import certifies, lmi_scalings

    rng = np.random.default_rng(7)
    labels = ["a"] * 3 + ["b"] * 2
    _, blocks = _blocks(labels)
    agree = {True: 0, False: 0}
    for _ in range(200):
        N = (rng.normal(size=(5, 5)) + 1j * rng.normal(size=(5, 5))) * rng.uniform(0.05, 0.4)
        Ds = [np.eye(b.size) + 0.3 * (rng.normal(size=(b.size, b.size)) + 1j * rng.normal(size=(b.size, b.size)))
              for b in blocks]
        G = np.zeros((5, 5), complex)
        for b in blocks:
            W = rng.normal(size=(b.size, b.size)) + 1j * rng.normal(size=(b.size, b.size))
            G[np.ix_(b, b)] = 0.3 * (W + W.conj().T)
        P, Q = lmi_scalings(blocks, Ds, G)
        ref = mu_lmi.dg_certificate(N, mu_lmi.DGScalings(P, Q))
        if abs(ref - 1.0) > 1e-6:
            assert certifies(N, P, Q) == (ref < 1.0), ref
            agree[ref < 1.0] += 1
    assert agree[True] > 20 and agree[False] > 20  # both verdicts exercised
    N = np.diag([1.1, 0.5]).astype(complex)
    for _ in range(200):
        p = rng.uniform(0.01, 10.0, size=2)
        q = rng.normal(size=2) * 10.0
        assert not certifies(N, np.diag(p).astype(complex), np.diag(q).astype(complex))


def test_a_carried_scaling_that_does_not_certify_its_box_is_rejected(loop_at_crossing):
    """A start whose one leaf is the whole box with ``D = I`` and ``G = 0`` (the bound ``sigma_max``): at
    the crossing ``sigma_max(M) / beta`` is above 1 (SVD), so that scaling proves nothing there. It is tried,
    rejected, and the box is proven by its own bounds, as from the root; the proof is not the candidate's."""
    from mbs_jitter.lft.mu_bnb import Leaf, root_half_widths

    M, labels, exact, h, d = loop_at_crossing
    beta = 1.15 / (exact - h)
    names, blocks = _blocks(labels)
    root = root_half_widths(names, beta)
    assert np.linalg.norm(M, 2) / beta > 1.0  # the identity scalings cannot prove the box
    bad = Leaf(np.zeros(len(names)), root, tuple(np.eye(b.size, dtype=complex) for b in blocks),
               np.zeros((len(labels), len(labels)), complex))
    cold = mu_bnb(M, labels, beta, max_boxes=4000)
    warm = mu_bnb(M, labels, beta, max_boxes=4000, start=[bad], keep_leaves=True)
    assert cold.proven and warm.proven
    assert warm.reused == 0 and warm.rejected >= 1
    def is_bad(lf):
        return all(np.array_equal(Dk, np.eye(b.size)) for Dk, b in zip(lf.D, blocks)) and not np.any(lf.G)

    assert not any(is_bad(lf) for lf in warm.leaves)  # every leaf proven by scalings of its own


def test_an_over_refined_partition_is_merged_back(loop_at_crossing):
    """The box split into 4 x 4 equal sub-boxes, each carrying the scalings that proved the whole box at
    3 x the brute-force mu (one descent there): the carried partition is coarsened, each merge one box fewer,
    the leaves still tiling the box and each proven by its certificate (``mu_lmi.dg_certificate`` below 1,
    recomputed independently)."""
    from mbs_jitter.lft import mu_lmi
    from mbs_jitter.lft.mu_bnb import Leaf

    M, labels, exact, h, d = loop_at_crossing
    beta = 3.0 / (exact - h)
    names, blocks = _blocks(labels)
    e = np.array([names.index(x) for x in labels])
    whole = mu_bnb(M, labels, beta, max_boxes=100, keep_leaves=True)
    assert whole.proven and whole.boxes == 1
    top = whole.leaves[0]
    R = np.array(whole.root)
    fine = [Leaf(np.array([-R[0] + (2 * i + 1) * R[0] / 4, -R[1] + (2 * j + 1) * R[1] / 4]), R / 4, top.D, top.G)
            for i in range(4) for j in range(4)]
    r = mu_bnb(M, labels, beta, max_boxes=100, start=fine, keep_leaves=True)
    assert r.proven and r.merged >= 1 and len(r.leaves) == 16 - r.merged
    assert sum(np.prod(2 * lf.r) for lf in r.leaves) == pytest.approx(np.prod(2 * R), rel=1e-12)
    for lf in r.leaves:
        N = np.linalg.solve(np.eye(len(labels)) - M * lf.c[e][None, :], M) * lf.r[e][None, :]
        assert mu_lmi.dg_certificate(N, mu_lmi.DGScalings(lf.P, lf.Q)) < 1.0


def test_the_warm_started_chain_proves_what_the_cold_one_proves_with_fewer_boxes(reference_loop_1_mode):
    """Five frequencies across 0.45 .. 0.53 Hz of the reference loop (1 mode, near the array mode), mu <= 0.24
    (1.2 x the brute-force sup mu 0.2 of the LFT README): each point proven cold (from the root) and warm (the
    chain, started from the previous point's partition), so the per-point bound (0.24) and the proven peak are
    the same; the warm chain examines fewer sub-boxes and runs fewer descents, most of its boxes proven by
    carried scalings; the last point's leaves tile the box and each is proven by its certificate recomputed
    by the generalized eigenvalue (``mu_lmi.dg_certificate``)."""
    from mbs_jitter.lft import mu_lmi

    CL = reference_loop_1_mode
    nd, labels = CL.S.order, list(CL.S.labels)
    names = list(dict.fromkeys(labels))
    e = np.array([names.index(x) for x in labels])
    mats = [CL.delta_channel_response(2 * np.pi * f)[:nd, :nd] for f in (0.45, 0.47, 0.49, 0.51, 0.53)]
    beta = 0.24
    cold = [mu_bnb(M, labels, beta, max_boxes=4000, full_range=("tau",)) for M in mats]
    warm = bnb_chains(mats, labels, beta, max_boxes=4000, full_range=("tau",))
    assert all(r.proven for r in cold) and all(r.proven for r in warm)
    assert [r.beta for r in warm] == [r.beta for r in cold] == [beta] * 5
    assert sum(r.boxes for r in warm) < sum(r.boxes for r in cold)
    assert sum(r.descents for r in warm) < sum(r.descents for r in cold)
    assert sum(r.reused + r.inherited + r.repaired for r in warm[1:]) > 0.5 * sum(r.boxes for r in warm[1:])
    last = mu_bnb(mats[-1], labels, beta, max_boxes=4000, full_range=("tau",),
                  start=mu_bnb(mats[-2], labels, beta, max_boxes=4000, full_range=("tau",), keep_leaves=True).leaves,
                  keep_leaves=True)
    assert last.proven
    assert sum(np.prod(2 * lf.r) for lf in last.leaves) == pytest.approx(np.prod(2 * np.array(last.root)), rel=1e-9)
    for lf in last.leaves:
        N = np.linalg.solve(np.eye(nd) - CL.delta_channel_response(2 * np.pi * 0.53)[:nd, :nd] * lf.c[e][None, :],
                            CL.delta_channel_response(2 * np.pi * 0.53)[:nd, :nd]) * lf.r[e][None, :]
        assert mu_lmi.dg_certificate(N, mu_lmi.DGScalings(lf.P, lf.Q)) < 1.0


def test_chains_from_both_ends_prove_every_point_and_return_them_in_order(reference_loop_1_mode):
    """``bnb_chains`` on 2 and 3 processes (chains from both ends of each segment, meeting where they meet; the
    third process runs the second segment alone) proves the same points as one chain, each result at its own
    place: the bound, the box and the proof of each point do not depend on which chain reached it."""
    CL = reference_loop_1_mode
    nd, labels = CL.S.order, list(CL.S.labels)
    mats = [CL.delta_channel_response(2 * np.pi * f)[:nd, :nd] for f in (0.45, 0.47, 0.49, 0.51, 0.53)]
    beta = 0.24
    one = bnb_chains(mats, labels, beta, max_boxes=4000, full_range=("tau",))
    for workers in (2, 3):
        par = bnb_chains(mats, labels, beta, workers=workers, max_boxes=4000, full_range=("tau",))
        assert len(par) == len(mats) and all(r.proven for r in par) and all(r.proven for r in one)
        assert [r.root for r in par] == [r.root for r in one] and [r.beta for r in par] == [beta] * 5
        assert all(r.boxes > 0 and not r.leaves for r in par)
