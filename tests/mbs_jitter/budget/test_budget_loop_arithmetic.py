"""The compiled closed loop's structure arithmetic against the dense matrices (issue 29, a lean closed loop).

The loop steps the structure in its modal form (2 x 2 blocks, the rows stacked and transposed) but keeps
the order of every sum of the dense rows, so its histories are those of the dense matrices to the last
bit: the reference below replays a stored run with the dense ``A_d``, ``B_d`` and ``C`` in numpy.
"""

from __future__ import annotations

import numpy as np
import pytest

from mbs_jitter.budget.closed_loop import discretise_structure, simulate_case, with_gear_inertia


def _dense_in_order(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``a @ x`` with each row's sum taken over the columns in order from +0.0 (elementwise IEEE operations)."""
    s = np.zeros(a.shape[0])
    for j in range(a.shape[1]):
        s = s + a[:, j] * x[j]
    return s


@pytest.fixture(scope="module")
def every_step(reference):
    """A 0.3 s run stored at every structure step: the outputs and the inputs of each step."""
    _, sc, sadm, aocs, budget = reference
    h = budget.structure_dt_s
    b = budget.with_updates(settle_s=0.05, store_dt_s=h)
    st = discretise_structure(with_gear_inertia(sc, sadm.j_gear_kg_m2), h)
    return st, simulate_case(sc, sadm, aocs, b, mu=4, n_red=180.0, duration_s=0.3, structure=st)


def test_modal_layouts_hold_the_dense_matrices(every_step):
    st, _ = every_step
    k = st.kernel_arrays()
    n, nw = st.ad.shape[0], len(st.joints)
    ny = st.c_out.shape[0]
    # the reference model's blocks are all 2 x 2 (its modes and the rigid body's angle-rate pairs)
    assert np.all(np.diff(st.block_starts) == 2) and k.pairs.shape == (2, n)
    dense = np.zeros((n, n))
    for p in range(n // 2):
        dense[2 * p:2 * p + 2, 2 * p:2 * p + 2] = [[k.pairs[0, 2 * p], k.pairs[1, 2 * p]],
                                                   [k.pairs[0, 2 * p + 1], k.pairs[1, 2 * p + 1]]]
    np.testing.assert_array_equal(dense, st.ad)
    np.testing.assert_array_equal(k.bd_t.T, st.bd)
    # the two row sets (every step; the rates at the control and storage instants) hold every row once, each
    # written to its lane of y (the outputs, then c_dd, then c_dd_ad), their padding lanes zero and sent to
    # the lane after them
    rows = np.vstack([st.c_out, st.c_dd, st.c_dd_ad])
    pad = rows.shape[0]
    seen = []
    for t, dest in ((k.rows_t, k.rows_dest), (k.rate_rows_t, k.rate_dest)):
        assert t.shape == (n, dest.shape[0]) and t.shape[1] % 4 == 0
        for lane, d in enumerate(dest):
            if d == pad:
                assert not np.any(t[:, lane])
            else:
                np.testing.assert_array_equal(t[:, lane], rows[d])
                seen.append(int(d))
    assert sorted(seen) == list(range(pad))
    assert sorted(k.rate_dest[k.rate_dest != pad]) == [3, 4, 5]  # the rates alone wait for the PD and storage


def test_histories_are_the_dense_recursion_to_the_last_bit(every_step):
    # Reference: x_{k+1} = A_d x_k + B_d u_k and y_k = C x_k with the dense matrices of the ZOH
    # discretisation (DiscreteStructure.ad, .bd, .c_out), u_k = [T_wheel + T_rotor, Cm] of the run's own
    # step inputs (stored at every step: the mean over one step is the step's value), each sum over the
    # row's columns in order. Exact zeros of the dense rows add nothing to a sum that starts at +0.0, so
    # the modal loop must give the same bits.
    st, case = every_step
    n_steps = case.input_means.shape[0]
    assert n_steps == round(0.3 / st.dt_s)
    ab = np.hstack([st.ad, st.bd])
    x = np.zeros(st.ad.shape[0])
    y = np.zeros_like(case.outputs)
    for k in range(n_steps):
        y[k] = _dense_in_order(st.c_out, x)
        u = case.input_means[k]
        x = _dense_in_order(ab, np.concatenate([x, u[:3] + u[3:6], u[6:]]))
    y[n_steps] = _dense_in_order(st.c_out, x)
    np.testing.assert_array_equal(case.outputs, y)
    np.testing.assert_array_equal(case.att_rad, y[:, :3])
    # a change of the loop's arithmetic would show: the same recursion with numpy's matrix products
    # (another order of the sums) differs in the last digits only
    xm = np.zeros_like(x)
    ym = np.zeros_like(y)
    for k in range(n_steps):
        ym[k] = st.c_out @ xm
        u = case.input_means[k]
        xm = st.ad @ xm + st.bd @ np.concatenate([u[:3] + u[3:6], u[6:]])
    ym[n_steps] = st.c_out @ xm
    scale = np.max(np.abs(y), axis=0)
    assert np.max(np.abs(ym - y) / np.where(scale > 0, scale, 1.0)) < 1e-10


def test_the_general_block_path_gives_the_same_bits(every_step):
    # A model whose blocks are not all 2 x 2 is stepped block by block (no pair layout); on the same
    # matrices presented as 4 x 4 blocks (pairs merged, zeros between them) the run is the same to the bit.
    from mbs_jitter._kernels.closed_loop import structure_arrays

    st, _ = every_step
    n = st.ad.shape[0]
    starts4 = np.concatenate([np.arange(0, n, 4), [n]]).astype(np.int64)
    blocks4 = np.zeros((starts4.size - 1, 4, 4))
    for b, (i0, i1) in enumerate(zip(starts4[:-1], starts4[1:])):
        blocks4[b, :i1 - i0, :i1 - i0] = st.ad[i0:i1, i0:i1]
    k2 = st.kernel_arrays()
    k4 = structure_arrays(starts4, blocks4, st.bd, st.c_out, st.c_dd, st.d_dd, st.c_dd_ad, st.c_dd_bd,
                          st.jloc_kg_m2, st.sense, st.axis_b)
    assert k4.pairs.shape[1] == 0
    from mbs_jitter._kernels.closed_loop import _advance

    rng = np.random.default_rng(7)
    x2 = rng.normal(size=n)
    x4 = x2.copy()
    u = rng.normal(size=st.bd.shape[1])
    for _ in range(50):
        _advance(k2.starts, k2.ad_blocks, k2.pairs, k2.bd_t, u, x2, np.zeros(2))
        _advance(k4.starts, k4.ad_blocks, k4.pairs, k4.bd_t, u, x4, np.zeros(4))
    np.testing.assert_array_equal(x2, x4)
    # and both are the dense recursion
    xr = rng.normal(size=n)
    x2 = xr.copy()
    _advance(k2.starts, k2.ad_blocks, k2.pairs, k2.bd_t, u, x2, np.zeros(2))
    np.testing.assert_array_equal(x2, _dense_in_order(np.hstack([st.ad, st.bd]), np.concatenate([xr, u])))


# --- the reassociated form (the averaged-multirate drive): the same matrices, sums reassociated

def test_reassociated_layouts_hold_the_same_matrices(every_step):
    st, _ = every_step
    k = st.kernel_arrays()
    n, nw, ny = st.ad.shape[0], len(st.joints), st.c_out.shape[0]
    npr = n // 2
    pp = k.fast_pairs.shape[1]
    assert pp % 4 == 0 and npr <= pp < npr + 4
    np.testing.assert_array_equal(k.fast_pairs[:2, :npr], k.pairs[:, 0::2])
    np.testing.assert_array_equal(k.fast_pairs[2:, :npr], k.pairs[:, 1::2])
    np.testing.assert_array_equal(k.fast_ba[:, :npr], st.bd[0::2].T)
    np.testing.assert_array_equal(k.fast_bb[:, :npr], st.bd[1::2].T)
    for a in (k.fast_pairs, k.fast_ba, k.fast_bb, k.fast_ra, k.fast_rb):
        assert not np.any(a[:, npr:])  # the padding pairs are exact zeros
    rows = np.concatenate([st.c_out, st.c_dd, st.c_dd_ad])
    free = rows.shape[0]  # the padding rows' lane, after the rows: read by no one
    for r, d in enumerate(k.fast_dest):
        if d == free:
            assert not np.any(k.fast_ra[r]) and not np.any(k.fast_rb[r])
        else:
            np.testing.assert_array_equal(k.fast_ra[r, :npr], rows[d, 0::2])
            np.testing.assert_array_equal(k.fast_rb[r, :npr], rows[d, 1::2])
    seg = k.fast_seg
    every = [0, 1, 2] + list(range(6, ny)) + list(range(ny + nw, ny + 2 * nw))
    assert list(k.fast_dest[seg[0]:seg[1]]) == every  # 3 + 3 n_w rows: whole groups of 3
    assert list(k.fast_dest[seg[1]:seg[2]]) == [3, 4, 5]
    assert sorted(set(k.fast_dest[seg[2]:seg[3]]) - {free}) == list(range(ny, ny + nw))
    assert all((b - a) % 3 == 0 for a, b in zip(seg[:-1], seg[1:]))


@pytest.fixture(scope="module")
def multirate_pair(reference):
    """A 0.3 s run stored at every step on the averaged-multirate drive at mu = 64 (a micro-step every 37 ms,
    where at mu = 4 the first comes at 0.6 s and the averaged drive is still at rest), by the reassociated
    form and by the exact order (the same kernel arrays without the reassociated ones)."""
    import mbs_jitter.budget.closed_loop as cl

    _, sc, sadm, aocs, budget = reference
    h = budget.structure_dt_s
    b = budget.with_updates(settle_s=0.05, store_dt_s=h)
    s = sadm.with_updates(fidelity="averaged-multirate")
    st = discretise_structure(with_gear_inertia(sc, s.j_gear_kg_m2), h)
    fast = simulate_case(sc, s, aocs, b, mu=64, n_red=180.0, duration_s=0.3, structure=st)
    exact_arrays = st.kernel_arrays()._replace(fast_pairs=np.zeros((4, 0)))
    original = cl.DiscreteStructure.kernel_arrays
    cl.DiscreteStructure.kernel_arrays = lambda self: exact_arrays
    try:
        exact = simulate_case(sc, s, aocs, b, mu=64, n_red=180.0, duration_s=0.3, structure=st)
    finally:
        cl.DiscreteStructure.kernel_arrays = original
    return st, fast, exact


def test_reassociated_loop_is_the_exact_order_to_rounding(multirate_pair):
    # The same recursion, only the order of the sums changed: the histories agree to rounding (a few
    # units of 1e-16 per step, over 1500 steps, on outputs that start from zero), and they are not the
    # same bits, so the reassociated form did run.
    st, fast, exact = multirate_pair
    assert fast.outputs.shape == exact.outputs.shape == (1501, st.c_out.shape[0])
    scale = np.max(np.abs(exact.outputs), axis=0)
    assert np.all(scale > 0)
    rel = np.max(np.abs(fast.outputs - exact.outputs) / scale)
    assert 0 < rel < 1e-11
    su = np.max(np.abs(exact.input_means), axis=0)
    assert np.all(fast.input_means[:, su == 0] == 0)  # the rotor reaction about z_b (joint axes along y_b)
    assert np.max(np.abs(fast.input_means - exact.input_means)[:, su > 0] / su[su > 0]) < 1e-11
    np.testing.assert_array_equal(fast.att_rad, fast.outputs[:, :3])


def test_reassociated_loop_is_the_dense_recursion(multirate_pair):
    # Reference: the dense ZOH recursion (numpy's products) on the run's own stored step inputs; the joint
    # accelerations it uses come from the recursion c_dd x_{k+1} = c_dd_ad x_k + c_dd_bd u_k, which this
    # checks through the outputs it drives.
    st, fast, _ = multirate_pair
    x = np.zeros(st.ad.shape[0])
    y = np.zeros_like(fast.outputs)
    for k in range(fast.input_means.shape[0]):
        y[k] = st.c_out @ x
        u = fast.input_means[k]
        x = st.ad @ x + st.bd @ np.concatenate([u[:3] + u[3:6], u[6:]])
    y[-1] = st.c_out @ x
    scale = np.max(np.abs(y), axis=0)
    assert np.max(np.abs(fast.outputs - y) / scale) < 1e-10


def test_reassociated_sums_carry_nan(every_step):
    # fastmath without "nnan" / "ninf": a non-finite input still reaches the state and the rows (which the
    # SADM's check of its joint inputs then reports as a divergence)
    from mbs_jitter._kernels.closed_loop import _fast_advance, _fast_rows

    st, _ = every_step
    k = st.kernel_arrays()
    pp = k.fast_pairs.shape[1]
    xa, xb = np.ones(pp), np.ones(pp)
    u = np.zeros(k.fast_ba.shape[0])
    u[3] = np.nan
    _fast_advance(k.fast_pairs, k.fast_ba, k.fast_bb, u, xa, xb)
    assert np.isnan(xa[:st.ad.shape[0] // 2]).any()
    y = np.zeros(k.n_out + 2 * len(st.joints) + 1)  # the loop's y: outputs, c_dd, c_dd_ad, the padding lane
    _fast_rows(k.fast_ra, k.fast_rb, k.fast_dest, 0, k.fast_seg[1], xa, xb, y)
    assert np.isnan(y[[6, 7]]).all()


def test_a_borrowed_view_is_the_array_itself():
    """The closed loop passes the drive's arrays to its inlined stepper as views without references
    (``_borrowed``): the same memory, shape and strides, written through, on 1-, 2- and 3-D arrays."""
    from numba import njit

    from mbs_jitter._kernels.closed_loop import _borrowed

    @njit
    def through(a, b, c):
        va, vb, vc = _borrowed(a), _borrowed(b), _borrowed(c)
        va[1] = 7.0
        vb[1, 2] = 8.0
        vc[0, 1, 1] = 9
        return va.shape[0], vb.shape, vc.strides, va.sum() + vb.sum() + vc.sum()

    a, b, c = np.arange(3.0), np.zeros((2, 3)), np.zeros((1, 2, 2), dtype=np.int64)
    n, shape, strides, total = through(a, b, c)
    assert (a[1], b[1, 2], c[0, 1, 1]) == (7.0, 8.0, 9)
    assert (n, shape, strides) == (3, (2, 3), c.strides)
    assert total == a.sum() + b.sum() + c.sum() == 26.0
