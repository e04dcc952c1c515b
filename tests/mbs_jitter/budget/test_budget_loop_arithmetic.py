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
    np.testing.assert_array_equal(k.rows_t[:, :ny].T, st.c_out)
    np.testing.assert_array_equal(k.rows_t[:, ny:ny + nw].T, st.c_dd)
    np.testing.assert_array_equal(k.rows_t[:, ny + nw:ny + 2 * nw].T, st.c_dd_ad)
    assert not np.any(k.rows_t[:, ny + 2 * nw:])  # padding lanes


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
