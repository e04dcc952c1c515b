"""Linear fractional representations of matrices in real uncertain parameters.

An :class:`LFR` is a matrix-valued function of named real parameters::

    M(delta) = d + c Delta (I - a Delta)^-1 b,    Delta = blockdiag(delta_k I_{n_k})

with one normalised scalar ``delta_k`` in [-1, 1] per parameter, repeated ``n_k`` times.
Each parameter maps to its physical value as ``value = center + half_range * delta``
(:class:`Parameter`). The blocks are kept sorted by parameter name, so that every operation
(sum, product, inverse, transpose, concatenation, Kronecker product with an identity)
returns an LFR with the same structure convention, and LFRs of different origins combine.
:meth:`LFR.reduce` removes redundant repetitions by an n-D Kalman decomposition.

The operations are those of the LFR toolbox tradition (Magni, "Linear Fractional
Representation Toolbox", ONERA, 2006) restated here on numpy arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Iterable, Mapping, Sequence

import numpy as np

from mbs_jitter.errors import InputError

__all__ = ["Parameter", "LFR", "LFRError"]


class LFRError(InputError):
    """Invalid LFR operation or parameter (names the parameter and the value)."""


@dataclass(frozen=True)
class Parameter:
    """A real uncertain parameter.

    ``lower <= nominal <= upper``; the normalised ``delta`` in [-1, 1] maps to
    ``center + half_range * delta``. ``unit`` and ``description`` are reported with results.

    Attributes
    ----------
    name : str
        the parameter's name.
    nominal : float
        its nominal value.
    lower, upper : float
        its range.
    unit : str
        its unit.
    description : str
        what it is.
    """

    name: str
    nominal: float
    lower: float
    upper: float
    unit: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        if not self.name:
            raise LFRError("parameter name must be non-empty")
        for f in ("nominal", "lower", "upper"):
            v = getattr(self, f)
            if not np.isfinite(v):
                raise LFRError(f"parameter {self.name!r}: {f} = {v!r} must be finite")
        if not self.lower < self.upper:
            raise LFRError(f"parameter {self.name!r}: lower = {self.lower} must be < upper = {self.upper}")
        if not self.lower <= self.nominal <= self.upper:
            raise LFRError(
                f"parameter {self.name!r}: nominal = {self.nominal} outside [{self.lower}, {self.upper}]"
            )

    @property
    def center(self) -> float:
        return 0.5 * (self.lower + self.upper)

    @property
    def half_range(self) -> float:
        return 0.5 * (self.upper - self.lower)

    def to_delta(self, value: float) -> float:
        """The normalised delta of a physical value (inverse of :meth:`from_delta`).

        Parameters
        ----------
        value : float
            the physical value.

        Returns
        -------
        float
            ``(value - center) / half_range``.
        """
        return (float(value) - self.center) / self.half_range

    def from_delta(self, delta: float) -> float:
        """The physical value of a normalised ``delta``.

        Parameters
        ----------
        delta : float
            the normalised value, -1 at ``lower``, 1 at ``upper``.

        Returns
        -------
        float
            ``center + half_range * delta``.
        """
        return self.center + self.half_range * float(delta)

    @property
    def delta_nominal(self) -> float:
        return self.to_delta(self.nominal)


def _asmat(x) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        a = a.reshape(1, 1)
    if a.ndim != 2:
        raise LFRError(f"an LFR constant must be a matrix, got shape {a.shape}")
    return a


@dataclass(frozen=True, eq=False)
class LFR:
    """``M(delta) = d + c Delta (I - a Delta)^-1 b`` (see the module docstring).

    Attributes
    ----------
    a, b, c, d : ndarray
        the realisation, shapes (n, n), (n, m), (p, n), (p, m).
    labels : tuple of str
        (n,) parameter name of each internal channel, sorted (blocks contiguous).
    parameters : mapping[str, Parameter]
        name -> :class:`Parameter` of every parameter that may appear.
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    labels: tuple[str, ...] = ()
    parameters: Mapping[str, Parameter] = field(default_factory=dict)

    __array_ufunc__ = None  # let numpy arrays defer to our reflected operators

    def __post_init__(self) -> None:
        n = len(self.labels)
        shapes = (self.a.shape, self.b.shape[0], self.c.shape[1])
        if shapes[0] != (n, n) or shapes[1] != n or shapes[2] != n or self.c.shape[0] != self.d.shape[0] \
                or self.b.shape[1] != self.d.shape[1]:
            raise LFRError(f"inconsistent LFR realisation shapes a{self.a.shape} b{self.b.shape} "
                           f"c{self.c.shape} d{self.d.shape} for {n} internal channels")
        missing = set(self.labels) - set(self.parameters)
        if missing:
            raise LFRError(f"LFR uses undeclared parameters {sorted(missing)}")
        object.__setattr__(self, "parameters", MappingProxyType(dict(self.parameters)))

    # ---------------------------------------------------------------- construction
    @staticmethod
    def constant(m) -> "LFR":
        """The LFR of a constant matrix (no Delta).

        Parameters
        ----------
        m : array_like
            the matrix (a scalar or a vector is made a matrix).

        Returns
        -------
        LFR
            the constant LFR.
        """
        d = _asmat(m)
        p, q = d.shape
        return LFR(np.zeros((0, 0)), np.zeros((0, q)), np.zeros((p, 0)), d.copy(), (), {})

    @staticmethod
    def parameter(param: Parameter) -> "LFR":
        """The scalar LFR of a parameter's physical value, ``center + half_range * delta``.

        Parameters
        ----------
        param : Parameter
            the parameter.

        Returns
        -------
        LFR
            the 1x1 LFR with one repetition of the parameter.
        """
        return LFR(np.zeros((1, 1)), np.ones((1, 1)), np.full((1, 1), param.half_range),
                   np.full((1, 1), param.center), (param.name,), {param.name: param})

    @staticmethod
    def coerce(x) -> "LFR":
        """``x`` as an LFR: itself, or a constant one.

        Parameters
        ----------
        x : LFR or array_like
            an LFR or a constant matrix.

        Returns
        -------
        LFR
            the LFR.
        """
        return x if isinstance(x, LFR) else LFR.constant(x)

    # ---------------------------------------------------------------- properties
    @property
    def shape(self) -> tuple[int, int]:
        return self.d.shape

    @property
    def order(self) -> int:
        """Size of Delta (sum of the repetitions)."""
        return len(self.labels)

    def repetitions(self) -> dict[str, int]:
        """Parameter name -> number of repetitions in Delta (only parameters that appear).

        Returns
        -------
        dict[str, int]
            the repetitions.
        """
        out: dict[str, int] = {}
        for lab in self.labels:
            out[lab] = out.get(lab, 0) + 1
        return out

    @property
    def nominal_value(self) -> np.ndarray:
        return self.evaluate({})

    # ---------------------------------------------------------------- evaluation
    def delta_vector(self, values: Mapping[str, float] | None = None, *, normalised: bool = False) -> np.ndarray:
        """The diagonal of Delta for the given parameter values (nominal for those not given).

        Parameters
        ----------
        values : mapping[str, float] or None, optional
            parameter -> value.
        normalised : bool, optional
            the values are normalised deltas (else physical values).

        Returns
        -------
        ndarray
            the diagonal of Delta, one entry per repetition.
        """
        values = {} if values is None else dict(values)
        unknown = set(values) - set(self.parameters)
        if unknown:
            raise LFRError(f"unknown parameters {sorted(unknown)} (known: {sorted(self.parameters)})")
        deltas = {}
        for name, p in self.parameters.items():
            if name in values:
                dv = float(values[name]) if normalised else p.to_delta(values[name])
            else:
                dv = p.delta_nominal
            deltas[name] = dv
        return np.array([deltas[lab] for lab in self.labels], dtype=float)

    def evaluate(self, values: Mapping[str, float] | None = None, *, normalised: bool = False) -> np.ndarray:
        """The numeric matrix at the given values (physical units, or normalised deltas).

        Parameters
        ----------
        values : mapping[str, float] or None, optional
            parameter -> value (nominal for those not given).
        normalised : bool, optional
            the values are normalised deltas (else physical values).

        Returns
        -------
        ndarray
            the matrix M(delta).
        """
        if self.order == 0:
            return self.d.copy()
        dv = self.delta_vector(values, normalised=normalised)
        aD = self.a * dv[None, :]
        X = np.linalg.solve(np.eye(self.order) - aD, self.b)
        return self.d + (self.c * dv[None, :]) @ X

    # ---------------------------------------------------------------- structure helpers
    def _sorted(self) -> "LFR":
        if not self.labels:
            return self
        perm = sorted(range(len(self.labels)), key=lambda i: self.labels[i])
        if perm == list(range(len(perm))):
            return self
        P = np.asarray(perm)
        return LFR(self.a[np.ix_(P, P)], self.b[P], self.c[:, P], self.d, tuple(self.labels[i] for i in P),
                   self.parameters)

    @staticmethod
    def _merge_params(*items: "LFR") -> dict[str, Parameter]:
        out: dict[str, Parameter] = {}
        for it in items:
            for k, p in it.parameters.items():
                q = out.get(k)
                if q is not None and (q.nominal, q.lower, q.upper, q.unit) != (p.nominal, p.lower, p.upper, p.unit):
                    raise LFRError(f"parameter {k!r} is declared twice with different ranges: {q} and {p}")
                out[k] = p
        return out

    # ---------------------------------------------------------------- algebra
    def __add__(self, other) -> "LFR":
        other = LFR.coerce(other)
        if self.shape != other.shape:
            raise LFRError(f"cannot add LFRs of shapes {self.shape} and {other.shape}")
        n1, n2 = self.order, other.order
        a = np.zeros((n1 + n2, n1 + n2))
        a[:n1, :n1] = self.a
        a[n1:, n1:] = other.a
        return LFR(a, np.vstack([self.b, other.b]), np.hstack([self.c, other.c]), self.d + other.d,
                   self.labels + other.labels, LFR._merge_params(self, other))._sorted()

    __radd__ = __add__

    def __neg__(self) -> "LFR":
        return LFR(self.a, self.b, -self.c, -self.d, self.labels, self.parameters)

    def __sub__(self, other) -> "LFR":
        return self + (-LFR.coerce(other))

    def __rsub__(self, other) -> "LFR":
        return LFR.coerce(other) + (-self)

    def __mul__(self, k) -> "LFR":
        """Scaling: by a float, or by a scalar (1x1) LFR on either side (``s * M = (s I) @ M``)."""
        if isinstance(k, (int, float, np.floating, np.integer)):
            k = float(k)
            return LFR(self.a, self.b, k * self.c, k * self.d, self.labels, self.parameters)
        K = LFR.coerce(k)
        if K.shape == (1, 1):
            return self @ K.kron_eye(self.shape[1])
        if self.shape == (1, 1):
            return self.kron_eye(K.shape[0]) @ K
        raise LFRError(f"element-wise product of LFRs of shapes {self.shape} and {K.shape} is not supported")

    def __rmul__(self, k) -> "LFR":
        if isinstance(k, (int, float, np.floating, np.integer)):
            return self * k
        K = LFR.coerce(k)
        if self.shape == (1, 1):
            return K @ self.kron_eye(K.shape[1])
        if K.shape == (1, 1):
            return K.kron_eye(self.shape[0]) @ self
        raise LFRError(f"element-wise product of LFRs of shapes {K.shape} and {self.shape} is not supported")

    def __matmul__(self, other) -> "LFR":
        Y = LFR.coerce(other)
        X = self
        if X.shape[1] != Y.shape[0]:
            raise LFRError(f"cannot multiply LFRs of shapes {X.shape} and {Y.shape}")
        ny, nx = Y.order, X.order
        a = np.zeros((ny + nx, ny + nx))
        a[:ny, :ny] = Y.a
        a[ny:, :ny] = X.b @ Y.c
        a[ny:, ny:] = X.a
        b = np.vstack([Y.b, X.b @ Y.d])
        c = np.hstack([X.d @ Y.c, X.c])
        return LFR(a, b, c, X.d @ Y.d, Y.labels + X.labels, LFR._merge_params(X, Y))._sorted()

    def __rmatmul__(self, other) -> "LFR":
        return LFR.coerce(other) @ self

    @property
    def T(self) -> "LFR":
        return LFR(self.a.T.copy(), self.c.T.copy(), self.b.T.copy(), self.d.T.copy(), self.labels, self.parameters)

    def inv(self) -> "LFR":
        """The inverse matrix function (needs ``d``, the value at delta = 0, invertible).

        Returns
        -------
        LFR
            the LFR of ``M(delta)^-1``.
        """
        if self.shape[0] != self.shape[1]:
            raise LFRError(f"cannot invert a non-square LFR of shape {self.shape}")
        cond = np.linalg.cond(self.d)
        if not np.isfinite(cond) or cond > 1e13:
            raise LFRError(f"cannot invert: the LFR at delta = 0 is singular (condition number {cond:.3g})")
        di = np.linalg.inv(self.d)
        return LFR(self.a - self.b @ di @ self.c, self.b @ di, -di @ self.c, di, self.labels, self.parameters)

    def kron_eye(self, n: int) -> "LFR":
        """``M (x) I_n`` (each entry times an n x n identity); blocks stay contiguous.

        Parameters
        ----------
        n : int
            the identity's size.

        Returns
        -------
        LFR
            ``M (x) I_n``.
        """
        E = np.eye(n)
        return LFR(np.kron(self.a, E), np.kron(self.b, E), np.kron(self.c, E), np.kron(self.d, E),
                   tuple(lab for lab in self.labels for _ in range(n)), self.parameters)

    def __getitem__(self, idx) -> "LFR":
        rows, cols = idx
        r = np.arange(self.shape[0])[rows]
        c = np.arange(self.shape[1])[cols]
        r = np.atleast_1d(r)
        c = np.atleast_1d(c)
        return LFR(self.a, self.b[:, c], self.c[r], self.d[np.ix_(r, c)], self.labels, self.parameters)

    @staticmethod
    def blockdiag(items: Sequence) -> "LFR":
        """The block-diagonal LFR of ``items`` (LFRs or arrays), their Deltas side by side.

        Parameters
        ----------
        items : sequence
            LFRs or arrays.

        Returns
        -------
        LFR
            the block-diagonal LFR.
        """
        items = [LFR.coerce(x) for x in items]
        n = sum(x.order for x in items)
        p = sum(x.shape[0] for x in items)
        m = sum(x.shape[1] for x in items)
        a = np.zeros((n, n))
        b = np.zeros((n, m))
        c = np.zeros((p, n))
        d = np.zeros((p, m))
        i = r = k = 0
        labels: tuple[str, ...] = ()
        for x in items:
            ni, pi, mi = x.order, x.shape[0], x.shape[1]
            a[i:i + ni, i:i + ni] = x.a
            b[i:i + ni, k:k + mi] = x.b
            c[r:r + pi, i:i + ni] = x.c
            d[r:r + pi, k:k + mi] = x.d
            labels += x.labels
            i, r, k = i + ni, r + pi, k + mi
        return LFR(a, b, c, d, labels, LFR._merge_params(*items))._sorted()

    @staticmethod
    def hstack(items: Sequence) -> "LFR":
        """``[M_1, M_2, ...]`` of LFRs or arrays with equal row counts.

        Parameters
        ----------
        items : sequence
            LFRs or arrays.

        Returns
        -------
        LFR
            the stacked LFR.

        Raises
        ------
        LFRError
            Row counts that differ.
        """
        items = [LFR.coerce(x) for x in items]
        p = items[0].shape[0]
        if any(x.shape[0] != p for x in items):
            raise LFRError(f"hstack needs equal row counts, got {[x.shape for x in items]}")
        D = LFR.blockdiag(items)
        # sum the row blocks: [I I ... I] @ blockdiag
        S = np.hstack([np.eye(p)] * len(items))
        return S @ D

    @staticmethod
    def vstack(items: Sequence) -> "LFR":
        """``[M_1 ; M_2 ; ...]`` of LFRs or arrays with equal column counts.

        Parameters
        ----------
        items : sequence
            LFRs or arrays.

        Returns
        -------
        LFR
            the stacked LFR.
        """
        return LFR.hstack([LFR.coerce(x).T for x in items]).T

    @staticmethod
    def block(rows: Sequence[Sequence]) -> "LFR":
        """Assemble from a nested list of LFRs / arrays (like ``np.block``).

        Parameters
        ----------
        rows : sequence of sequence
            the block rows, each a sequence of LFRs or arrays.

        Returns
        -------
        LFR
            the assembled LFR.
        """
        return LFR.vstack([LFR.hstack(r) for r in rows])

    def star_constant(self, P11, P12, P21, P22) -> "LFR":
        """Close this LFR in a constant interconnection, keeping its Delta (no new repetitions).

        With ``y = M(delta) v`` and the wiring ``[z ; v] = [[P11, P12], [P21, P22]] [w ; y]``,
        returns the map ``w -> z = P11 + P12 M (I - P22 M)^-1 P21``. Needs the loop well posed at
        delta = 0 (``I - d P22`` invertible).

        Parameters
        ----------
        P11, P12, P21, P22 : array_like
            the constant interconnection's blocks.

        Returns
        -------
        LFR
            the closed map ``w -> z``.
        """
        P11, P12, P21, P22 = (np.asarray(x, float) for x in (P11, P12, P21, P22))
        p, m = self.shape
        if P12.shape[1] != p or P21.shape[0] != m or P22.shape != (m, p):
            raise LFRError(f"star_constant: wiring shapes {P11.shape}, {P12.shape}, {P21.shape}, {P22.shape} "
                           f"do not fit an LFR of shape {self.shape}")
        W = np.eye(p) - self.d @ P22
        cond = np.linalg.cond(W) if W.size else 1.0
        if not np.isfinite(cond) or cond > 1e13:
            raise LFRError(f"star_constant: the interconnection is not well posed (condition number {cond:.3g})")
        Q = np.linalg.inv(W)
        a = self.a + self.b @ P22 @ Q @ self.c
        b = self.b @ (P21 + P22 @ Q @ self.d @ P21)
        c = P12 @ Q @ self.c
        d = P11 + P12 @ Q @ self.d @ P21
        return LFR(a, b, c, d, self.labels, self.parameters)

    # ---------------------------------------------------------------- reduction
    def reduce(self, rtol: float = 1e-10) -> "LFR":
        """Remove redundant repetitions (structured reachability, then observability).

        Finds the smallest block-structured subspaces that contain the reachable (then
        observable) internal signals; restricting to them with a block-diagonal orthonormal
        basis leaves M(delta) unchanged, because Delta commutes with block-diagonal maps.

        Parameters
        ----------
        rtol : float, optional
            relative tolerance of the rank decisions.

        Returns
        -------
        LFR
            the reduced LFR.
        """
        bal = self.balanced()
        red = bal._restrict(bal.a, bal.b, bal.c, rtol)
        red = red.balanced()
        return red._restrict(red.a.T, red.c.T, red.b.T, rtol, dual=True)

    def balanced(self, sweeps: int = 4) -> "LFR":
        """The same LFR with each internal channel scaled so that its input and output gains match.

        A diagonal scaling commutes with the diagonal Delta, so M(delta) is unchanged; it makes
        the rank decisions of :meth:`reduce` independent of the units of each parameter's channels.

        Parameters
        ----------
        sweeps : int, optional
            the number of scaling sweeps.

        Returns
        -------
        LFR
            the scaled LFR.
        """
        if self.order == 0:
            return self
        a, b, c = self.a.copy(), self.b.copy(), self.c.copy()
        for _ in range(sweeps):
            rows = np.sqrt(np.sum(a**2, axis=1) + np.sum(b**2, axis=1))
            cols = np.sqrt(np.sum(a**2, axis=0) + np.sum(c**2, axis=0))
            ok = (rows > 0) & (cols > 0)
            s = np.ones(self.order)
            s[ok] = np.sqrt(rows[ok] / cols[ok])
            a = a * (1.0 / s)[:, None] * s[None, :]
            b = b / s[:, None]
            c = c * s[None, :]
        return LFR(a, b, c, self.d, self.labels, self.parameters)

    def _restrict(self, a, b, c, rtol, dual: bool = False) -> "LFR":
        """Restrict to the smallest block-structured subspace containing Im b and invariant under a.

        Krylov-like: each pass maps only the basis vectors added by the previous pass, and
        orthogonalises them against each block's current basis before the rank decision.
        """
        n = self.order
        if n == 0:
            return self
        labels = np.array(self.labels)
        names = list(dict.fromkeys(self.labels))
        idx = {nm: np.flatnonzero(labels == nm) for nm in names}
        # rank decisions per block, relative to that block's own rows of a and b (blocks of very
        # different scales, e.g. a mass and an angle, must not cut each other's directions)
        tols = {nm: rtol * max(np.linalg.norm(a[idx[nm]]) if a.size else 0.0,
                               np.linalg.norm(b[idx[nm]]) if b.size else 0.0, 1e-300) for nm in names}
        bases = {nm: np.zeros((len(idx[nm]), 0)) for nm in names}

        def grow(nm, V):
            tol = tols[nm]
            Bk = bases[nm]
            if V.shape[1] == 0:
                return np.zeros((Bk.shape[0], 0))
            for _ in range(2):  # re-orthogonalise once for accuracy
                if Bk.shape[1]:
                    V = V - Bk @ (Bk.T @ V)
            if not np.any(np.abs(V) > tol):
                return np.zeros((Bk.shape[0], 0))
            u, sv, _ = np.linalg.svd(V, full_matrices=False)
            return u[:, sv > tol]

        new = b
        while True:
            added = {}
            for nm in names:
                add = grow(nm, new[idx[nm]])
                if add.shape[1]:
                    bases[nm] = np.hstack([bases[nm], add])
                    added[nm] = add
            if not added:
                break
            F = np.zeros((n, sum(v.shape[1] for v in added.values())))
            j = 0
            for nm, add in added.items():
                F[idx[nm], j:j + add.shape[1]] = add
                j += add.shape[1]
            new = a @ F
        T = np.zeros((n, sum(v.shape[1] for v in bases.values())))
        j = 0
        for nm in names:
            k = bases[nm].shape[1]
            T[idx[nm], j:j + k] = bases[nm]
            j += k
        lab = tuple(nm for nm in names for _ in range(bases[nm].shape[1]))
        return LFR(T.T @ self.a @ T, T.T @ self.b, self.c @ T, self.d, lab, self.parameters)._sorted()

    def with_parameters(self, params: Iterable[Parameter]) -> "LFR":
        """Declare more parameters (e.g. to keep a parameter that reduced away).

        Parameters
        ----------
        params : iterable of Parameter
            the parameters.

        Returns
        -------
        LFR
            the same LFR with them declared.
        """
        p = dict(self.parameters)
        for q in params:
            p[q.name] = q
        return LFR(self.a, self.b, self.c, self.d, self.labels, p)
