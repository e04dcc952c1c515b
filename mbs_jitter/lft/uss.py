"""Uncertain state-space systems: a state-space realisation whose matrices are one LFR.

``S(delta) = [[A, B], [C, D]](delta)`` is an :class:`~mbs_jitter.lft.lfr.LFR` of shape
``(n + p, n + m)``; the system is ``x' = A x + B u, y = C x + D u`` at each parameter value.
Equivalently it is the upper LFT of a constant system closed by
``blockdiag(Delta, I/s)``, which :meth:`UncertainSystem.delta_channel_response` evaluates
for the structured singular value analysis.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import control as ct
import numpy as np

from mbs_jitter.lft.lfr import LFR, LFRError, Parameter

__all__ = ["UncertainSystem"]


@dataclass(frozen=True, eq=False)
class UncertainSystem:
    """A continuous-time state-space system with real parametric uncertainty and named signals.

    Attributes
    ----------
    S : LFR
        the LFR of ``[[A, B], [C, D]]``.
    n_states : int
        the number of states.
    inputs, outputs, states : tuple of str
        the signal and state names.
    name : str
        the system's name.
    """

    S: LFR
    n_states: int
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    states: tuple[str, ...]
    name: str = "uncertain"

    def __post_init__(self) -> None:
        n, p, m = self.n_states, len(self.outputs), len(self.inputs)
        if self.S.shape != (n + p, n + m):
            raise LFRError(f"uncertain system {self.name!r}: S has shape {self.S.shape}, expected {(n + p, n + m)}")
        if len(self.states) != n:
            raise LFRError(f"uncertain system {self.name!r}: {len(self.states)} state names for {n} states")
        object.__setattr__(self, "inputs", tuple(self.inputs))
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "states", tuple(self.states))

    # ------------------------------------------------------------- construction
    @staticmethod
    def from_matrices(A, B, C, D, inputs, outputs, states, name="uncertain") -> "UncertainSystem":
        """The system of state-space matrices, each an LFR or an array.

        Parameters
        ----------
        A, B, C, D : LFR or array_like
            the state-space matrices.
        inputs, outputs, states : sequence[str]
            the signal and state names.
        name : str, optional
            the system's name.

        Returns
        -------
        UncertainSystem
            the system.
        """
        S = LFR.block([[LFR.coerce(A), LFR.coerce(B)], [LFR.coerce(C), LFR.coerce(D)]])
        return UncertainSystem(S, len(states), tuple(inputs), tuple(outputs), tuple(states), name)

    @staticmethod
    def from_ss(sys, name: str | None = None) -> "UncertainSystem":
        """A certain python-control system as an uncertain one (no parameters).

        Parameters
        ----------
        sys : control.StateSpace
            the system, with named signals.
        name : str or None, optional
            the name (None: the system's).

        Returns
        -------
        UncertainSystem
            the system.
        """
        return UncertainSystem.from_matrices(np.asarray(sys.A, float), np.asarray(sys.B, float),
                                             np.asarray(sys.C, float), np.asarray(sys.D, float),
                                             sys.input_labels, sys.output_labels, sys.state_labels,
                                             name or sys.name)

    # ------------------------------------------------------------- parts
    @property
    def parameters(self) -> Mapping[str, Parameter]:
        return self.S.parameters

    def repetitions(self) -> dict[str, int]:
        """Parameter name -> number of repetitions in Delta.

        Returns
        -------
        dict[str, int]
            the repetitions.
        """
        return self.S.repetitions()

    def _part(self, which: str) -> LFR:
        n = self.n_states
        rows = slice(0, n) if which in "AB" else slice(n, None)
        cols = slice(0, n) if which in "AC" else slice(n, None)
        return self.S[rows, cols]

    @property
    def A(self) -> LFR:
        return self._part("A")

    @property
    def B(self) -> LFR:
        return self._part("B")

    @property
    def C(self) -> LFR:
        return self._part("C")

    @property
    def D(self) -> LFR:
        return self._part("D")

    def _new(self, S: LFR, n, inputs, outputs, states, name=None) -> "UncertainSystem":
        return UncertainSystem(S, n, tuple(inputs), tuple(outputs), tuple(states), name or self.name)

    # ------------------------------------------------------------- evaluation
    def evaluate(self, values: Mapping[str, float] | None = None, *, normalised: bool = False):
        """The python-control system at the given parameter values (nominal for the others).

        Parameters
        ----------
        values : mapping[str, float] or None, optional
            parameter -> value.
        normalised : bool, optional
            the values are normalised deltas (else physical values).

        Returns
        -------
        control.StateSpace
            the system at those values.
        """
        M = self.S.evaluate(values, normalised=normalised)
        n = self.n_states
        return ct.ss(M[:n, :n], M[:n, n:], M[n:, :n], M[n:, n:], inputs=list(self.inputs),
                     outputs=list(self.outputs), states=list(self.states), name=self.name)

    def nominal(self):
        """The python-control system at the nominal parameter values.

        Returns
        -------
        control.StateSpace
            the nominal system.
        """
        return self.evaluate({})

    def sample(self, n: int, seed: int | None = None, *, method: str = "random") -> list[dict[str, float]]:
        """Parameter sets (physical values): ``random`` (uniform in the ranges) or ``grid``.

        Parameters
        ----------
        n : int
            ``random``: the number of sets; ``grid``: the number of points per parameter.
        seed : int or None, optional
            random generator seed.
        method : {'random', 'grid'}, optional
            how the sets are drawn.

        Returns
        -------
        list[dict[str, float]]
            parameter -> physical value, one dict per set.

        Raises
        ------
        LFRError
            An unknown ``method``.
        """
        rng = np.random.default_rng(seed)
        names = sorted(self.parameters)
        if method == "random":
            return [{k: self.parameters[k].from_delta(rng.uniform(-1, 1)) for k in names} for _ in range(n)]
        if method == "grid":
            pts = np.linspace(-1.0, 1.0, n)
            grids = np.meshgrid(*([pts] * len(names)), indexing="ij")
            flat = [g.ravel() for g in grids]
            return [{k: self.parameters[k].from_delta(flat[j][i]) for j, k in enumerate(names)}
                    for i in range(flat[0].size if flat else 0)]
        raise LFRError(f"unknown sampling method {method!r} (random, grid)")

    def reduce(self, rtol: float = 1e-10) -> "UncertainSystem":
        """Remove redundant repetitions of every parameter (the states are kept).

        Parameters
        ----------
        rtol : float, optional
            relative tolerance of the rank decisions (:meth:`LFR.reduce`).

        Returns
        -------
        UncertainSystem
            the reduced system.
        """
        return self._new(self.S.reduce(rtol), self.n_states, self.inputs, self.outputs, self.states)

    def delta_channel_response(self, omega_rad_s: float) -> np.ndarray:
        """The constant matrix seen by Delta at frequency omega, for the nominal-centred LFT.

        With ``S = d + c Delta (I - a Delta)^-1 b`` and ``d = [[A0, B0], [C0, D0]]``, the
        interconnection from ``(w, u)`` to ``(z, y)`` at ``s = j omega`` is::

            M(j w) = [[a, b_u], [c_y, D0]] + [[b_x], [C0]] (j w I - A0)^-1 [c_x, B0]

        where ``b = [b_x, b_u]`` and ``c = [c_x ; c_y]`` split by state and signal channels.

        Parameters
        ----------
        omega_rad_s : float
            the pulsation, rad/s.

        Returns
        -------
        ndarray
            the complex matrix ``M(j omega)``.
        """
        n = self.n_states
        S = self.S
        a, b, c, d = S.a, S.b, S.c, S.d
        A0, B0, C0, D0 = d[:n, :n], d[:n, n:], d[n:, :n], d[n:, n:]
        bx, bu = b[:, :n], b[:, n:]
        cx, cy = c[:n], c[n:]
        R = np.linalg.solve(1j * omega_rad_s * np.eye(n) - A0, np.hstack([cx, B0])) if n else np.zeros((0, S.order + len(self.inputs)))
        top = np.hstack([a, bu]) + bx @ R
        bot = np.hstack([cy, D0]) + C0 @ R
        return np.vstack([top, bot])

    # ------------------------------------------------------------- algebra
    # Every interconnection is a constant wiring of the block-diagonal realisations
    # (LFR.star_constant), so no operation adds repetitions of a parameter.
    def __getitem__(self, idx) -> "UncertainSystem":
        outs, ins = idx
        outs = [outs] if isinstance(outs, str) else list(outs)
        ins = [ins] if isinstance(ins, str) else list(ins)
        oi = [self.outputs.index(o) for o in outs]
        ii = [self.inputs.index(i) for i in ins]
        n = self.n_states
        rows = list(range(n)) + [n + o for o in oi]
        cols = list(range(n)) + [n + i for i in ii]
        return self._new(self.S[rows, cols], n, ins, outs, self.states)

    def append(self, other: "UncertainSystem") -> "UncertainSystem":
        """Block-diagonal concatenation: states, inputs and outputs side by side.

        Parameters
        ----------
        other : UncertainSystem
            the system appended.

        Returns
        -------
        UncertainSystem
            the concatenation.
        """
        n1, n2 = self.n_states, other.n_states
        m1, m2 = len(self.inputs), len(other.inputs)
        p1, p2 = len(self.outputs), len(other.outputs)
        S = LFR.blockdiag([self.S, other.S])  # [x1 u1 x2 u2] -> [dx1 y1 dx2 y2]
        # reorder to [x1 x2 u1 u2] -> [dx1 dx2 y1 y2]
        col = np.r_[np.arange(n1), n1 + m1 + np.arange(n2), n1 + np.arange(m1), n1 + m1 + n2 + np.arange(m2)]
        row = np.r_[np.arange(n1), n1 + p1 + np.arange(n2), n1 + np.arange(p1), n1 + p1 + n2 + np.arange(p2)]
        Pc = np.eye(S.shape[1])[:, col]
        Pr = np.eye(S.shape[0])[row]
        S = S.star_constant(np.zeros((S.shape[0], S.shape[1])), Pr, Pc, np.zeros((S.shape[1], S.shape[0])))
        return UncertainSystem(S, n1 + n2, self.inputs + other.inputs, self.outputs + other.outputs,
                               self.states + other.states, f"{self.name}|{other.name}")

    def wire(self, inputs: Sequence[str], outputs: Sequence[str], feedback: np.ndarray | None = None,
             input_map: np.ndarray | None = None, output_map: np.ndarray | None = None,
             direct: np.ndarray | None = None, name: str | None = None) -> "UncertainSystem":
        """A constant interconnection of this system's signals.

        ``u_int = input_map r + feedback y_int``; ``y_ext = output_map y_int + direct r``, with
        ``r`` the new inputs (names ``inputs``) and ``y_ext`` the new outputs (names ``outputs``).
        The states are kept.

        Parameters
        ----------
        inputs, outputs : sequence[str]
            the names of the new inputs ``r`` and outputs ``y_ext``.
        feedback : ndarray or None, optional
            ``u_int`` from ``y_int`` (None: zero).
        input_map : ndarray or None, optional
            ``u_int`` from ``r`` (None: zero).
        output_map : ndarray or None, optional
            ``y_ext`` from ``y_int`` (None: zero).
        direct : ndarray or None, optional
            ``y_ext`` from ``r`` (None: zero).
        name : str or None, optional
            the name of the new system.

        Returns
        -------
        UncertainSystem
            the interconnection.
        """
        n, m, p = self.n_states, len(self.inputs), len(self.outputs)
        q, r = len(inputs), len(outputs)
        F = np.zeros((m, p)) if feedback is None else np.asarray(feedback, float)
        Gi = np.zeros((m, q)) if input_map is None else np.asarray(input_map, float)
        Go = np.zeros((r, p)) if output_map is None else np.asarray(output_map, float)
        Dd = np.zeros((r, q)) if direct is None else np.asarray(direct, float)
        # wiring of S: [x ; u_int] = P21 [x ; r] + P22 [dx ; y_int] ; [dx ; y_ext] = P11 [x ; r] + P12 [dx ; y_int]
        P11 = np.zeros((n + r, n + q))
        P11[n:, n:] = Dd
        P12 = np.zeros((n + r, n + p))
        P12[:n, :n] = np.eye(n)
        P12[n:, n:] = Go
        P21 = np.zeros((n + m, n + q))
        P21[:n, :n] = np.eye(n)
        P21[n:, n:] = Gi
        P22 = np.zeros((n + m, n + p))
        P22[n:, n:] = F
        S = self.S.star_constant(P11, P12, P21, P22)
        return UncertainSystem(S, n, tuple(inputs), tuple(outputs), self.states, name or self.name)

    @staticmethod
    def _sel(names_from: Sequence[str], names_to: Sequence[str]) -> np.ndarray:
        """0/1 matrix taking the signals ``names_from`` to the positions ``names_to`` (by name)."""
        E = np.zeros((len(names_to), len(names_from)))
        for i, nm in enumerate(names_to):
            E[i, list(names_from).index(nm)] = 1.0
        return E

    def series(self, other: "UncertainSystem") -> "UncertainSystem":
        """``other`` after ``self``: each input of ``other`` is the output of ``self`` of the same name.

        Parameters
        ----------
        other : UncertainSystem
            the system after ``self``.

        Returns
        -------
        UncertainSystem
            the series system.
        """
        big = self.append(other)
        m1, p1 = len(self.inputs), len(self.outputs)
        F = np.zeros((len(big.inputs), len(big.outputs)))
        F[m1:, :p1] = self._sel(self.outputs, other.inputs)
        Gi = np.zeros((len(big.inputs), m1))
        Gi[:m1] = np.eye(m1)
        Go = np.zeros((len(other.outputs), len(big.outputs)))
        Go[:, p1:] = np.eye(len(other.outputs))
        return big.wire(self.inputs, other.outputs, F, Gi, Go, name=f"{other.name}*{self.name}")

    def parallel(self, other: "UncertainSystem") -> "UncertainSystem":
        """``self + other`` (same inputs and outputs, by name).

        Parameters
        ----------
        other : UncertainSystem
            the system added.

        Returns
        -------
        UncertainSystem
            the sum.
        """
        big = self.append(other)
        m, p = len(self.inputs), len(self.outputs)
        Gi = np.vstack([np.eye(m), self._sel(self.inputs, other.inputs)])
        Go = np.hstack([np.eye(p), self._sel(other.outputs, self.outputs)])
        return big.wire(self.inputs, self.outputs, None, Gi, Go, name=f"{self.name}+{other.name}")

    def scaled(self, k: float) -> "UncertainSystem":
        """``k`` times the system (outputs scaled).

        Parameters
        ----------
        k : float
            the factor.

        Returns
        -------
        UncertainSystem
            the scaled system.
        """
        p = len(self.outputs)
        return self.wire(self.inputs, self.outputs, None, np.eye(len(self.inputs)), k * np.eye(p))

    def lower_star(self, K: "UncertainSystem", u_names: Sequence[str], y_names: Sequence[str],
                   keep_inputs: bool = False) -> "UncertainSystem":
        """Lower star product: close ``self``'s inputs ``u_names`` with ``K``'s outputs, and feed ``K``'s
        inputs from ``self``'s outputs ``y_names`` (K's inputs in the order of ``y_names``, its outputs in
        the order of ``u_names``).

        With ``keep_inputs`` the closed inputs stay as additive references ``u = r + K y`` and every
        output stays; otherwise the closed inputs and outputs are removed.

        Parameters
        ----------
        K : UncertainSystem
            the system closing the loop.
        u_names : sequence[str]
            inputs of ``self`` driven by ``K``.
        y_names : sequence[str]
            outputs of ``self`` feeding ``K``.
        keep_inputs : bool, optional
            keep the closed inputs as references, and every output.

        Returns
        -------
        UncertainSystem
            the closed system.
        """
        u_names, y_names = list(u_names), list(y_names)
        if len(K.outputs) != len(u_names) or len(K.inputs) != len(y_names):
            raise LFRError(f"lower_star: K has {len(K.inputs)} inputs and {len(K.outputs)} outputs for "
                           f"{len(y_names)} measured and {len(u_names)} closed signals")
        big = self.append(K)
        m1, p1 = len(self.inputs), len(self.outputs)
        F = np.zeros((len(big.inputs), len(big.outputs)))
        for j, u in enumerate(u_names):
            F[self.inputs.index(u), p1 + j] = 1.0
        for j, y in enumerate(y_names):
            F[m1 + j, self.outputs.index(y)] = 1.0
        ext_in = list(self.inputs) if keep_inputs else [u for u in self.inputs if u not in u_names]
        ext_out = list(self.outputs) if keep_inputs else [y for y in self.outputs if y not in y_names]
        Gi = np.zeros((len(big.inputs), len(ext_in)))
        for j, u in enumerate(ext_in):
            Gi[self.inputs.index(u), j] = 1.0
        Go = np.zeros((len(ext_out), len(big.outputs)))
        for j, y in enumerate(ext_out):
            Go[j, self.outputs.index(y)] = 1.0
        return big.wire(ext_in, ext_out, F, Gi, Go, name=f"{self.name}/{K.name}")

    def feedback(self, K: "UncertainSystem", sign: float = -1.0) -> "UncertainSystem":
        """Closed loop ``u = r + sign * K(y)``, wired by name: K's inputs are outputs of ``self``,
        K's outputs are inputs of ``self``. Every input stays (as the reference r) and every output.

        Parameters
        ----------
        K : UncertainSystem
            the feedback system.
        sign : float, optional
            the sign of the feedback.

        Returns
        -------
        UncertainSystem
            the closed loop.
        """
        return self.lower_star(K.scaled(sign), list(K.outputs), list(K.inputs), keep_inputs=True)

    def upper_star(self, K: "UncertainSystem", u_names: Sequence[str], y_names: Sequence[str]) -> "UncertainSystem":
        """Upper star product ``F_u(K, self)``: ``self`` closes the named channels of ``K``.

        ``u_names`` are inputs of ``K`` driven by ``self``, ``y_names`` outputs of ``K`` feeding
        ``self``; the remaining channels of ``K`` stay open.

        Parameters
        ----------
        K : UncertainSystem
            the system closed.
        u_names : sequence[str]
            inputs of ``K`` driven by ``self``.
        y_names : sequence[str]
            outputs of ``K`` feeding ``self``.

        Returns
        -------
        UncertainSystem
            ``F_u(K, self)``.
        """
        return K.lower_star(self, u_names, y_names)

    def inverse(self) -> "UncertainSystem":
        """The inverse system (square, D invertible at delta = 0): inputs and outputs swap.

        Returns
        -------
        UncertainSystem
            the inverse.
        """
        Di = self.D.inv()
        A = self.A - self.B @ Di @ self.C
        return UncertainSystem.from_matrices(A, self.B @ Di, -(Di @ self.C), Di, self.outputs, self.inputs,
                                             self.states, f"inv({self.name})")
