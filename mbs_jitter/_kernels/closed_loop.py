"""Compiled multi-rate closed loop: structure (exact ZOH) x SADM kernel (fine step) x digital PD.

Plain floats and arrays only; imports numpy, numba and the SADM kernel. One call runs a
whole chunk of a case: no Python per structure step. The arguments are grouped in named
tuples (numba compiles them as tuples): the structure, the PD, the SADM stepper's arrays and
the histories written.

Per structure step k (one SADM macro step):

1. the structure outputs at the start of the step, ``y = C x`` (attitude, rate, joint angle
   and rate; no feedthrough on these rows), with the joint-acceleration rows ``C_dd x`` and
   ``C_dd A_d x`` in the same pass over the state (the rows stacked and transposed, one lane each);
   the rates' rows only at the control and storage instants, the only steps that read them;
2. every ``n_ctrl`` steps the PD updates the wheel torque from the sampled attitude and rate
   (``T = -K_v (K_p (att - ref) + rate)``, clipped per axis at ``+-T_max``), held in between;
3. the SADM kernel advances one structure step with the ``local`` scheme: the joint starts
   from the structure's angle and rate (in the SADM's sense ``s_i``), with the local inertia ``J_loc,i = 1 / D_ii``
   (the inverse of the torque-to-joint-acceleration feedthrough) and the rest torque
   ``s_i J_loc,i (a_rest + sum_{j != i} D_ij Cm_j + D_iT T)`` held over the step, where
   ``a_rest`` is the mean of ``C_dd,i x`` at the start and at the predicted end of the step
   (the structure advanced with the last step's inputs): second order in the step where the
   value at the start alone is first order; the other wings' torques are those of the previous step;
4. the structure advances with the step means: ``x <- A_d x + B_d u``, ``u = [T + T_rot, Cm]``
   where ``Cm_i = s_i Cbar_i`` is the mean SADM torque on the joint and ``T_rot`` the mean
   rotor reaction on the hub ``s_i (C_hub,i + Cbar_i) a_i``.

Histories are written every ``n_store`` steps (point values of the states, means of the
torques over the storage interval); the attitude is also written at every step for the metrics.

Modal form. The state is in the real block-diagonal coordinates of the discretisation: when every
block is 2 x 2 (each mode, and the rigid body's angle-rate pairs) step 4 is, per pair,
``x_2p, x_2p+1 <- A_p [x_2p, x_2p+1]`` in place, then the input columns ``+ B_d u`` (larger blocks: block by
block). The SADM kernel reads the joint inputs from, and writes its results to, the stepper's own
``joint`` and ``res`` arrays (no copy). Every sum keeps the order of the dense rows' terms from +0.0
(the state index, then the inputs); a term the layouts leave out or pad is an exact zero, whose product
leaves such a sum unchanged (a sum that starts at +0.0 is never -0.0), so the histories are those of the
dense matrices to the last bit; the sums are interleaved across rows (lanes), not reordered.

Reassociated form (the ``averaged-multirate`` drive only). With the fast drive level, whose histories are
not those of the switched drive in any case, the structure is stepped by the same matrices with the
sums reassociated and fused (``_fast_advance``, ``_fast_rows``: numba ``fastmath`` with reassociation,
contraction and signed zeros only, so NaN and infinities still propagate): the pair coordinates are held
split (``x_2p`` in one array, ``x_2p+1`` in another, padded with exact zeros to a multiple of 4 pairs) so that
both the 2 x 2 step and the rows are vector sums. The rows are those of the state at the end of each step;
every step forms only the attitude, the joints' angles and rates and ``c_dd A_d x`` (3 + 3 n_w rows), the
rates at the control and storage instants only, and the joint accelerations at the start of the next step
from the recursion ``c_dd x_{k+1} = (c_dd A_d) x_k + (c_dd B_d) u_k`` (the same quantity, not a prediction).
Its histories differ from the exact order's by rounding only (about 1e-15 of the values per step).
"""

from __future__ import annotations

from typing import Callable, NamedTuple, cast

import numpy as np
from numba import njit
from numba.core import cgutils
from numba.extending import intrinsic

from mbs_jitter._kernels import sadm as K
from mbs_jitter._kernels.sadm import CosimKernelArgs

__all__ = ["StructureArrays", "ControlArrays", "OutputArrays", "structure_arrays", "run_closed_loop"]


class StructureArrays(NamedTuple):
    """The discretised structure as the compiled loop reads it (n states, m = 3 + n_w inputs, n_w wings).

    Built by :func:`structure_arrays` from the matrices; the layouts are those of the loop's products
    (one row per lane, the state index outer), so that each product runs over independent sums.

    Attributes
    ----------
    rows_t, rows_dest : (n, r), (r,) int64 the rows every step forms on the state at its start, transposed
        and zero-padded to whole vectors of lanes, and the lane of ``y`` each writes. ``y`` holds ``c_out``
        (6 + 2 n_w outputs [att_x, att_y, att_z, rate_x, rate_y, rate_z, theta_1, thetad_1, ...]), then
        ``c_dd`` (n_w joint-acceleration rows) and ``c_dd_ad`` (n_w, ``c_dd @ ad``: the same rows at the end
        of the step), and a last, padding lane; these rows are all but the rates.
    rate_rows_t, rate_dest : (n, 4), (4,) int64 the rates' rows (``y`` lanes 3 to 5), formed only at the
        control and storage instants, which alone read them.
    starts, ad_blocks : (n_b + 1,) int64, (n_b, b, b) the block-diagonal ZOH state matrix (block k covers
        the states ``starts[k]:starts[k+1]``, zero-padded to the largest block size b).
    pairs : (2, n) when every block is 2 x 2 (a mode, or the rigid body's angle and rate), else (2, 0):
        row ``i`` of the state matrix on its block's two states, ``pairs[0, i] x[2p] + pairs[1, i] x[2p + 1]``
        with ``p = i // 2`` (the modal form the loop steps without indexing).
    bd_t : (m, n) ZOH input matrix transposed, inputs [T_x, T_y, T_z, Cm_1..Cm_nw].
    c_dd_bd, d_dd : (n_w, m), (n_w, m) ``c_dd @ bd`` (the joint-acceleration rows at the end of the step
        from the step's inputs) and the joint-acceleration feedthrough.
    jloc_kg_m2 : (n_w,) local joint inertia 1 / d_dd[i, 3 + i].
    sense : (n_w,) +1 / -1, sense of the SADM's positive rotation about the joint axis.
    axis_b : (n_w, 3) joint axes in the hub frame.
    n_out : the number of outputs (rows of ``c_out``), 6 + 2 n_w.
    fast_pairs : (4, P) the 2 x 2 blocks' entries ``a00, a01, a10, a11`` per pair, zero-padded to P pairs (a
        multiple of 4), for the reassociated form of the module docstring; (4, 0) when a block is not 2 x 2.
    fast_ba, fast_bb : (m, P) the input matrix's rows of the pairs' first and second states.
    fast_ra, fast_rb : (L, P) rows on the pairs' first and second states, in three segments of whole groups
        of 3: the rows formed at every step (attitude, joint angles and rates, ``c_dd_ad``), the rates, and
        ``c_dd`` (zero rows pad a segment to whole groups).
    fast_dest : (L,) int64 the lane of ``y`` each row writes (a padding row: the last lane, never read).
    fast_seg : (4,) int64 the segments' bounds in ``fast_ra`` rows.
    """

    rows_t: np.ndarray
    rows_dest: np.ndarray
    rate_rows_t: np.ndarray
    rate_dest: np.ndarray
    starts: np.ndarray
    ad_blocks: np.ndarray
    pairs: np.ndarray
    bd_t: np.ndarray
    c_dd_bd: np.ndarray
    d_dd: np.ndarray
    jloc_kg_m2: np.ndarray
    sense: np.ndarray
    axis_b: np.ndarray
    n_out: int
    fast_pairs: np.ndarray
    fast_ba: np.ndarray
    fast_bb: np.ndarray
    fast_ra: np.ndarray
    fast_rb: np.ndarray
    fast_dest: np.ndarray
    fast_seg: np.ndarray


def structure_arrays(starts: np.ndarray, ad_blocks: np.ndarray, bd: np.ndarray, c_out: np.ndarray, c_dd: np.ndarray,
                     d_dd: np.ndarray, c_dd_ad: np.ndarray, c_dd_bd: np.ndarray, jloc_kg_m2: np.ndarray,
                     sense: np.ndarray, axis_b: np.ndarray) -> StructureArrays:
    """Pack the discretised structure's matrices into the loop's layouts (:class:`StructureArrays`).

    Parameters
    ----------
    starts : (n_b + 1,) int
        first state of each diagonal block of the ZOH state matrix (the last entry is n).
    ad_blocks : (n_b, b, b)
        the blocks (block k covers the states ``starts[k]:starts[k+1]``, zero-padded to b).
    bd : (n, m)
        ZOH input matrix.
    c_out : (6 + 2 n_w, n)
        the outputs' rows.
    c_dd, d_dd, c_dd_ad, c_dd_bd : (n_w, n), (n_w, m), (n_w, n), (n_w, m)
        the joint-acceleration rows, their feedthrough, and ``c_dd @ ad``, ``c_dd @ bd``.
    jloc_kg_m2, sense : (n_w,)
        local joint inertias [kg m^2] and senses (+1 / -1).
    axis_b : (n_w, 3)
        joint axes in the hub frame.

    Returns
    -------
    StructureArrays
        the arrays, contiguous, in the loop's layouts.

    Notes
    -----
    Every sum the loop forms keeps the order of the matrix rows' terms (the state index, then the
    inputs), starting from +0.0; a zero-padded term adds a zero product to a sum that is never -0.0,
    which leaves it unchanged, so the padded layouts give the same numbers as the dense rows.
    """
    starts = np.asarray(starts, np.int64)
    ad_blocks = np.asarray(ad_blocks, float)
    c_out = np.asarray(c_out, float)
    n = int(starts[-1])
    nw = c_dd.shape[0]
    ny = c_out.shape[0]
    rows = np.concatenate([c_out, np.asarray(c_dd, float), np.asarray(c_dd_ad, float)], axis=0)
    pad = rows.shape[0]  # the lane of y after the rows: padding rows write there, and nothing reads it
    # the rows every step needs (attitude, joints, c_dd, c_dd_ad), and the rates (control and storage instants)
    rows_t, rows_dest = _lane_rows(rows, _every_step_rows(ny, nw), pad)
    rate_rows_t, rate_dest = _lane_rows(rows, _RATE_ROWS, pad)
    sizes = np.diff(starts)
    if sizes.size and np.all(sizes == 2):
        pairs = np.zeros((2, n))
        pairs[0, 0::2], pairs[1, 0::2] = ad_blocks[:, 0, 0], ad_blocks[:, 0, 1]
        pairs[0, 1::2], pairs[1, 1::2] = ad_blocks[:, 1, 0], ad_blocks[:, 1, 1]
    else:
        pairs = np.zeros((2, 0))
    bd_t = np.ascontiguousarray(np.asarray(bd, float).T)
    fast = _fast_layouts(pairs, bd_t, rows, ny, nw, pad)
    return StructureArrays(rows_t, rows_dest, rate_rows_t, rate_dest, starts, np.ascontiguousarray(ad_blocks),
                           pairs, bd_t, np.ascontiguousarray(c_dd_bd, dtype=float),
                           np.ascontiguousarray(d_dd, dtype=float), np.ascontiguousarray(jloc_kg_m2, dtype=float),
                           np.ascontiguousarray(sense, dtype=float), np.ascontiguousarray(axis_b, dtype=float),
                           int(ny), *fast)


#: lanes per vector of doubles (AVX2): each set of rows of the exact order is padded to whole vectors
_VEC = 4


#: the rates' lanes of ``y``: formed only where the PD or the storage reads them
_RATE_ROWS = [3, 4, 5]


def _every_step_rows(ny: int, nw: int, c_dd: bool = True) -> list[int]:
    """The rows (their lanes of ``y``) formed at every step: attitude, joint angles and rates, ``c_dd``
    (unless ``c_dd`` is False: the reassociated form has it by recursion) and ``c_dd_ad``."""
    return [0, 1, 2] + list(range(6, ny)) + list(range(ny if c_dd else ny + nw, ny + 2 * nw))


def _lane_rows(rows: np.ndarray, which: list[int], pad: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``which`` of ``rows`` transposed, (n, L) zero-padded to whole vectors, with the lane of ``y`` each
    writes (a padding lane: ``pad``, the last lane of ``y``, never read)."""
    n = rows.shape[1]
    width = -(-len(which) // _VEC) * _VEC
    t = np.zeros((n, width))
    t[:, :len(which)] = rows[which].T
    dest = np.full(width, pad, dtype=np.int64)
    dest[:len(which)] = which
    return t, dest


#: rows per group of the reassociated rows (each group's sums share the loads of the state)
_GROUP = 3
#: pairs per vector pass of the reassociated form (the pair arrays are padded to a multiple)
_PAIR_PAD = 4


def _fast_layouts(pairs: np.ndarray, bd_t: np.ndarray, rows: np.ndarray, ny: int, nw: int, pad: int) -> tuple:
    """The arrays of the reassociated form (``StructureArrays.fast_*``), or empty ones without the pair form."""
    m, n = bd_t.shape
    if pairs.shape[1] != n:
        e = np.zeros((0, 0))
        return (np.zeros((4, 0)), e, e, e, e, np.zeros(0, np.int64), np.zeros(4, np.int64))
    assert pad == ny + 2 * nw  # the lane after the rows: the padding rows' destination
    npr = n // 2
    pp = -(-npr // _PAIR_PAD) * _PAIR_PAD
    fp = np.zeros((4, pp))
    fp[0, :npr], fp[1, :npr] = pairs[0, 0::2], pairs[1, 0::2]
    fp[2, :npr], fp[3, :npr] = pairs[0, 1::2], pairs[1, 1::2]
    ba = np.zeros((m, pp))
    bb = np.zeros((m, pp))
    ba[:, :npr], bb[:, :npr] = bd_t[:, 0::2], bd_t[:, 1::2]
    # the segments: every step (attitude, joints, c_dd_ad), the rates, c_dd; each padded to whole groups
    segments = [_every_step_rows(ny, nw, c_dd=False), _RATE_ROWS, list(range(ny, ny + nw))]
    dest, seg = [], [0]
    for rows_of in segments:
        dest += rows_of + [pad] * (-len(rows_of) % _GROUP)
        seg.append(len(dest))
    src = np.zeros((len(dest), n))
    for i, d in enumerate(dest):
        if d != pad:
            src[i] = rows[d]
    ra = np.zeros((len(dest), pp))
    rb = np.zeros((len(dest), pp))
    ra[:, :npr], rb[:, :npr] = src[:, 0::2], src[:, 1::2]
    return fp, ba, bb, ra, rb, np.asarray(dest, np.int64), np.asarray(seg, np.int64)


class ControlArrays(NamedTuple):
    """The digital PD: gains, saturation, reference and rate.

    Attributes
    ----------
    kp_per_s, kv_N_m_s : (3,) PD gains per hub axis (``T = -kv (kp (att - ref) + rate)``).
    torque_limit_N_m : wheel torque saturation per axis.
    att_ref_rad : (3,) attitude reference.
    n_ctrl : structure steps per control update.
    """

    kp_per_s: np.ndarray
    kv_N_m_s: np.ndarray
    torque_limit_N_m: float
    att_ref_rad: np.ndarray
    n_ctrl: int


class OutputArrays(NamedTuple):
    """Where one call writes (slices of the case's histories).

    Attributes
    ----------
    att_full : (n_steps + 1, 3) attitude at every step boundary.
    store_y : (n_steps // n_store + 1, 6 + 2 n_w) stored outputs at the storage instants.
    store_u : (n_steps // n_store, 6 + n_w) means over each storage interval of the wheel torque (3),
        the rotor reaction (3, hub axes) and the joint torques Cm (n_w).
    progress : (1,) int64, the number of steps done (read after the call).
    """

    att_full: np.ndarray
    store_y: np.ndarray
    store_u: np.ndarray
    progress: np.ndarray


@njit(cache=True)
def _rows(rows_t: np.ndarray, dest: np.ndarray, x: np.ndarray, yl: np.ndarray, y: np.ndarray) -> None:
    """``y[dest] = rows_t.T @ x``, each lane's sum over the state index in order from +0.0 (eight states per
    pass: the lanes' partial sums stay in registers between passes, the order of every sum unchanged), formed
    in ``yl`` (at least as many lanes as ``rows_t``) and then written to its lanes of ``y``."""
    n = x.shape[0]
    lanes = rows_t.shape[1]
    n8 = n - n % 8
    for i in range(lanes):
        yl[i] = 0.0
    for j in range(0, n8, 8):
        x0 = x[j]
        x1 = x[j + 1]
        x2 = x[j + 2]
        x3 = x[j + 3]
        x4 = x[j + 4]
        x5 = x[j + 5]
        x6 = x[j + 6]
        x7 = x[j + 7]
        for i in range(lanes):
            yl[i] = (((((((yl[i] + rows_t[j, i] * x0) + rows_t[j + 1, i] * x1) + rows_t[j + 2, i] * x2)
                      + rows_t[j + 3, i] * x3) + rows_t[j + 4, i] * x4) + rows_t[j + 5, i] * x5)
                     + rows_t[j + 6, i] * x6) + rows_t[j + 7, i] * x7
    for j in range(n8, n):
        xj = x[j]
        for i in range(lanes):
            yl[i] += rows_t[j, i] * xj
    for i in range(lanes):
        y[dest[i]] = yl[i]


@njit(cache=True)
def _advance(starts: np.ndarray, ad_blocks: np.ndarray, pairs: np.ndarray, bd_t: np.ndarray, u: np.ndarray,
             x: np.ndarray, tmp: np.ndarray) -> None:
    """``x <- A_d x + B_d u`` in place: each state's sum over its block's states in order from +0.0, then over
    the inputs in order (the order of the dense rows, whose other terms are zero)."""
    n = x.shape[0]
    m = bd_t.shape[0]
    if pairs.shape[1] == n:  # 2 x 2 blocks: the pair's old values held while both rows are written
        for p in range(n // 2):
            xa = x[2 * p]
            xb = x[2 * p + 1]
            x[2 * p] = (0.0 + pairs[0, 2 * p] * xa) + pairs[1, 2 * p] * xb
            x[2 * p + 1] = (0.0 + pairs[0, 2 * p + 1] * xa) + pairs[1, 2 * p + 1] * xb
    else:
        for b in range(starts.shape[0] - 1):
            i0 = starts[b]
            sz = starts[b + 1] - i0
            for j in range(sz):
                tmp[j] = x[i0 + j]
            for i in range(sz):
                v = 0.0
                for j in range(sz):
                    v += ad_blocks[b, i, j] * tmp[j]
                x[i0 + i] = v
    m4 = m - m % 4
    for j in range(0, m4, 4):
        u0 = u[j]
        u1 = u[j + 1]
        u2 = u[j + 2]
        u3 = u[j + 3]
        for i in range(n):
            x[i] = (((x[i] + bd_t[j, i] * u0) + bd_t[j + 1, i] * u1) + bd_t[j + 2, i] * u2) + bd_t[j + 3, i] * u3
    for j in range(m4, m):
        uj = u[j]
        for i in range(n):
            x[i] += bd_t[j, i] * uj


#: numba fastmath flags of the reassociated form: reassociation, contraction (fused multiply-add) and
#: signed zeros; not "nnan" nor "ninf" (a diverging state still gives NaN or infinities, which the SADM's
#: checks of its joint inputs report)
_REASSOC = {"reassoc", "contract", "nsz"}


@njit(cache=True, fastmath=_REASSOC)
def _fast_advance(fp: np.ndarray, ba: np.ndarray, bb: np.ndarray, u: np.ndarray, xa: np.ndarray,
                  xb: np.ndarray) -> None:
    """``x <- A_d x + B_d u`` on the split pair coordinates (reassociated: vector sums over the pairs)."""
    pp = xa.shape[0]
    m = u.shape[0]
    u0 = u[0]
    u1 = u[1]
    u2 = u[2]
    for p in range(pp):
        a = xa[p]
        b = xb[p]
        xa[p] = fp[0, p] * a + fp[1, p] * b + ba[0, p] * u0 + ba[1, p] * u1 + ba[2, p] * u2
        xb[p] = fp[2, p] * a + fp[3, p] * b + bb[0, p] * u0 + bb[1, p] * u1 + bb[2, p] * u2
    for j in range(3, m):
        uj = u[j]
        for p in range(pp):
            xa[p] += ba[j, p] * uj
            xb[p] += bb[j, p] * uj


@njit(cache=True, fastmath=_REASSOC)
def _fast_rows(ra: np.ndarray, rb: np.ndarray, dest: np.ndarray, l0: int, l1: int, xa: np.ndarray,
               xb: np.ndarray, y: np.ndarray) -> None:
    """``y[dest[l]] = ra[l] . xa + rb[l] . xb`` for the rows ``l0:l1`` (whole groups of three, ``_GROUP``, as
    :func:`_fast_layouts` pads them: each group's three sums share the loads of the state; reassociated:
    vector sums over the pairs)."""
    pp = xa.shape[0]
    for l in range(l0, l1, 3):
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for p in range(pp):
            a = xa[p]
            b = xb[p]
            s0 += ra[l, p] * a + rb[l, p] * b
            s1 += ra[l + 1, p] * a + rb[l + 1, p] * b
            s2 += ra[l + 2, p] * a + rb[l + 2, p] * b
        y[dest[l]] = s0
        y[dest[l + 1]] = s1
        y[dest[l + 2]] = s2


@njit(cache=True)
def _join_pairs(xa: np.ndarray, xb: np.ndarray, x: np.ndarray) -> None:
    """The split pair coordinates of the reassociated form back into the state ``x`` (in place)."""
    for p in range(x.shape[0] // 2):
        x[2 * p] = xa[p]
        x[2 * p + 1] = xb[p]


@intrinsic
def _borrowed_view(typingctx, arr):
    """A view of the array ``arr`` that holds no reference: its meminfo and parent are NULL.

    numba counts the references of every array it passes, and the drive's stepper, inlined into the loop
    (``INLINE_STEPPERS_INTO``), takes its 16 arrays at every structure step: each an atomic increment
    and a decrement (a call), which also keep the compiler from holding the parameters in registers
    across them. On a view without a meminfo both are a null test. Measured on the reference case
    (200 s, the fastest of four alternated runs of each version): the closed loop 7 % faster on the
    multi-rate drive level (1.35 s to 1.26 s) and on the switched one (3.57 s to 3.32 s), with the same
    histories to the bit. Only for arrays that outlive the view, such as the arguments of the function that makes it
    (the caller holds them for the call): the view neither keeps its array alive nor frees it.
    """
    sig = arr(arr)

    def codegen(context, builder, signature, args):
        src = context.make_array(signature.args[0])(context, builder, value=args[0])
        dst = context.make_array(signature.return_type)(context, builder)
        for name in ("nitems", "itemsize", "data", "shape", "strides"):
            setattr(dst, name, getattr(src, name))
        dst.meminfo = cgutils.get_null_value(dst.meminfo.type)
        dst.parent = cgutils.get_null_value(dst.parent.type)
        return dst._getvalue()

    return sig, codegen


#: :func:`_borrowed_view` as the compiled code calls it (numba passes the typing context itself)
_borrowed = cast(Callable[[np.ndarray], np.ndarray], _borrowed_view)


@njit(cache=True)
def run_closed_loop(
    structure: StructureArrays, control: ControlArrays, sadm: CosimKernelArgs, x: np.ndarray, carry: np.ndarray,
    step0: int, n_steps: int, n_store: int, out: OutputArrays,
) -> int:
    """Run ``n_steps`` structure steps; returns the SADM status (``K.ST_OK`` when all went well).

    Parameters (SI units; n states, m = 3 + n_w inputs, n_w wings)
    ----------
    structure : the discretised structure (:class:`StructureArrays`).
    control : the digital PD (:class:`ControlArrays`).
    sadm : the SADM stepper's kernel arrays (:class:`mbs_jitter._kernels.sadm.CosimKernelArgs`), advanced in
        place; its ``step0`` is not read (the fine step of the call is the argument ``step0``).
    x : (n,) structure state, advanced in place.
    carry : (6 + n_w,) held values between calls, in place: wheel torque (3), rotor reaction (3) and
        joint torques (n_w) of the last step. A run may be split into calls of whole storage
        intervals and whole control periods (``step0`` advanced by ``n_steps nsub``).
    step0 : the SADM fine step at the start of the call.
    n_steps : structure steps of this call.
    n_store : structure steps per stored sample.
    out : the histories written (:class:`OutputArrays`).
    """
    (rows_t, rows_dest, rate_rows_t, rate_dest, starts, ad_blocks, pairs, bd_t, c_dd_bd, d_dd, jloc, sgn, axis_b,
     ny, fpairs, fba, fbb, fra, frb, fdest, fseg) = structure
    kp, kv, t_max, att_ref, n_ctrl = control
    (fp, ip, sched_t, sched_w, sched_th, traj, state, bridge, energy, nsub, _,
     out_mean, out_state, out_energy, out_nmicro, fail, joint, res) = sadm
    # the stepper's arrays as views without references (the caller holds them): the inlined stepper's
    # reference counting of its 16 arrays at every step, atomic operations, becomes null tests
    fp, ip, sched_t, sched_w, sched_th = _borrowed(fp), _borrowed(ip), _borrowed(sched_t), _borrowed(sched_w), \
        _borrowed(sched_th)
    traj, state, bridge, energy = _borrowed(traj), _borrowed(state), _borrowed(bridge), _borrowed(energy)
    out_mean, out_state, out_energy, out_nmicro = _borrowed(out_mean), _borrowed(out_state), _borrowed(out_energy), \
        _borrowed(out_nmicro)
    fail, joint, res = _borrowed(fail), _borrowed(joint), _borrowed(res)
    att_full, store_y, store_u, progress = out
    n = x.shape[0]
    m = bd_t.shape[0]
    nw = jloc.shape[0]
    y = np.zeros(ny + 2 * nw + 1)  # outputs, then c_dd x, then c_dd_ad x, then a padding lane
    yl = np.zeros(max(rows_t.shape[1], rate_rows_t.shape[1]))
    u = np.zeros(m)
    tw = carry[0:3]
    trot = carry[3:6]
    cm = carry[6:6 + nw]
    acc_u = np.zeros(6 + nw)
    tmp = np.zeros(ad_blocks.shape[1])
    # the reassociated form (module docstring) with the multi-rate drive, when every block is 2 x 2
    fast = fpairs.shape[1] > 0 and ip[K.Q_FID] == K.FID_MULTIRATE
    xa = np.zeros(fpairs.shape[1])
    xb = np.zeros(fpairs.shape[1])
    if fast:
        for p in range(n // 2):
            xa[p] = x[2 * p]
            xb[p] = x[2 * p + 1]
        _fast_rows(fra, frb, fdest, fseg[0], fseg[3], xa, xb, y)  # every row on the start state
    step = step0
    for k in range(n_steps):
        # 1. the rows on the state at the start of the step: outputs, joint accelerations now and predicted
        #    (one sum per lane, over the state index in order: lanes independent); the reassociated form
        #    formed them at the end of the last step
        if not fast:
            _rows(rows_t, rows_dest, x, yl, y)
            if k % n_ctrl == 0 or k % n_store == 0:
                _rows(rate_rows_t, rate_dest, x, yl, y)
        for i in range(3):
            att_full[k, i] = y[i]
        if k % n_store == 0:
            r = k // n_store
            for i in range(ny):
                store_y[r, i] = y[i]
        # 2. digital PD, zero-order hold
        if k % n_ctrl == 0:
            for i in range(3):
                t = -kv[i] * (kp[i] * (y[i] - att_ref[i]) + y[3 + i])
                if t > t_max:
                    t = t_max
                elif t < -t_max:
                    t = -t_max
                tw[i] = t
        # 3. SADM: local scheme
        for i in range(3):
            u[i] = tw[i] + trot[i]
        for w in range(nw):
            u[3 + w] = cm[w]
        for w in range(nw):
            # rest acceleration at the start and predicted at the end (inputs of the last step held)
            a0 = y[ny + w]
            a1 = y[ny + nw + w]
            for j in range(m):
                a1 += c_dd_bd[w, j] * u[j]
            rest = 0.0
            for i in range(3):
                rest += d_dd[w, i] * u[i]
            for v in range(nw):
                if v != w:
                    rest += d_dd[w, 3 + v] * u[3 + v]
            acc = 0.5 * (a0 + a1) + rest
            joint[w, 0] = sgn[w] * y[6 + 2 * w]
            joint[w, 1] = sgn[w] * y[7 + 2 * w]
            joint[w, 2] = sgn[w] * jloc[w] * acc
            joint[w, 3] = jloc[w]
        status = K.cosim_macro(fp, ip, sched_t, sched_w, sched_th, traj, state, bridge, energy, step, nsub,
                               out_mean, out_state, out_energy, out_nmicro, fail, joint, False, res, False)
        if status != K.ST_OK:
            progress[0] = k
            if fast:
                _join_pairs(xa, xb, x)
            return status
        step += nsub
        for i in range(3):
            trot[i] = 0.0
        for w in range(nw):
            cm[w] = sgn[w] * res[w, K.C_MEAN]
            extra = sgn[w] * (res[w, K.C_HUB] + res[w, K.C_MEAN])
            for i in range(3):
                trot[i] += extra * axis_b[w, i]
        # 4. structure step with the step means: each state's sum over its block's columns, then the inputs
        for i in range(3):
            u[i] = tw[i] + trot[i]
        for w in range(nw):
            u[3 + w] = cm[w]
        if fast:
            # the joint accelerations at the next step's start: c_dd x_{k+1} = c_dd_ad x_k + c_dd_bd u_k
            for w in range(nw):
                v = y[ny + nw + w]
                for j in range(m):
                    v += c_dd_bd[w, j] * u[j]
                y[ny + w] = v
            _fast_advance(fpairs, fba, fbb, u, xa, xb)
            _fast_rows(fra, frb, fdest, fseg[0], fseg[1], xa, xb, y)
            if (k + 1) % n_ctrl == 0 or (k + 1) % n_store == 0 or k + 1 == n_steps:
                _fast_rows(fra, frb, fdest, fseg[1], fseg[2], xa, xb, y)  # the rates
        else:
            _advance(starts, ad_blocks, pairs, bd_t, u, x, tmp)
        for i in range(3):
            acc_u[i] += tw[i]
            acc_u[3 + i] += trot[i]
        for w in range(nw):
            acc_u[6 + w] += cm[w]
        if (k + 1) % n_store == 0:
            r = k // n_store
            for i in range(6 + nw):
                store_u[r, i] = acc_u[i] / n_store
                acc_u[i] = 0.0
        progress[0] = k + 1
    # attitude and stored outputs at the end (the reassociated form: its rows are those of the end state)
    if fast:
        _join_pairs(xa, xb, x)
    else:
        _rows(rows_t, rows_dest, x, yl, y)
        _rows(rate_rows_t, rate_dest, x, yl, y)
    for i in range(3):
        att_full[n_steps, i] = y[i]
    if n_steps % n_store == 0:
        r = n_steps // n_store
        for i in range(ny):
            store_y[r, i] = y[i]
    return K.ST_OK
