"""The Exudyn adapter: the only module of the project that imports exudyn.

Everything the project asks of the engine is here and returns the project's own types (numpy
arrays, floats): building the multibody system of a spacecraft (:func:`build_model`), the
linearised matrices (:meth:`HifiModel.linearized_matrices`), the coordinates and node outputs,
the torque loads, and a time integration with a pre-step function (:meth:`HifiModel.integrate`).
:mod:`mbs_jitter.hifi.linearize` and :mod:`mbs_jitter.hifi.simulate` call it.

Hub: a rigid body on an Euler-parameter node at the hub frame origin (Rb). Each appendage:
an Exudyn ``ObjectFFRFreducedOrder`` (floating frame at its interface point P, axes Ra at
the joint's initial tilt) built from :mod:`mbs_jitter.hifi.ffrf`; revolute appendages on an
``ObjectJointRevoluteZ`` about the drive axis, rigid ones clamped by an ``ObjectJointGeneric``.
The drive torque of the current step (the SADM's) is a body-fixed torque load on the array's
frame about the joint axis, its reaction part of the hub's body-fixed torque load (with the
attitude control torque and the drive's rotor reaction); setting a load costs a third of
setting a connector parameter. The joint's relative angle and rate are the revolute joint's
outputs (z components of ``Rotation`` and ``AngularVelocityLocal``).
No renderer is started. The markers on the flexible bodies are rigid-node markers on the
floating frame: with fixed-interface modes the interface point does not move in the frame.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Mapping

import numpy as np

import exudyn as exu
import exudyn.itemInterface as eii
from exudyn.rigidBodyUtilities import EulerParameters2G, RigidBodyInertia, RotationMatrix2EulerParameters

from mbs_io import read_only
from mbs_jitter.errors import ModelError, SimulationError
from mbs_jitter.hifi.ffrf import FfrfInvariants, invariants_from_hybrid
from mbs_jitter.spacecraft import Spacecraft

__all__ = ["HifiModel", "BodyItems", "build_model", "joint_frame", "exudyn_version", "ffrf_body_from_mesh",
           "SOLVER_TIMERS"]

_OVT = exu.OutputVariableType

#: Exudyn's solver timers reported by :meth:`HifiModel.integrate` (``python`` is the pre-step function)
SOLVER_TIMERS = ("total", "massMatrix", "ODE2RHS", "reactionForces", "AERHS", "newtonIncrement", "factorization",
                 "totalJacobian", "integrationFormula", "python", "overhead")


def exudyn_version() -> str:
    """The version of the Exudyn engine in use.

    Returns
    -------
    str
        the version.
    """
    return str(exu.__version__)


def ffrf_body_from_mesh(name: str, nodes_m, M, K, interface_nodes, n_modes: int, zeta: float, *,
                        triangles=None, assumptions: Sequence[str] = ()) -> FfrfInvariants:
    """A reduced-order FFRF body from a 3-DOF-a-node mesh, through Exudyn's own FEM module.

    ``exudyn.FEM.FEMinterface`` takes the nodes, M and K; ``ComputeHurtyCraigBamptonModes`` with the
    one interface ``interface_nodes`` (RBE2: the interface moves rigidly; its six rigid-body
    motions are the floating frame's and are excluded) gives the fixed-interface (cantilever)
    modes; ``ObjectFFRFreducedOrderInterface`` computes every inertia invariant from them. The
    modes are mass-normalised, rotated by a Rayleigh-Ritz step on the kept basis (reduced stiffness
    diagonal up to the round-off of the products with the mesh's matrices) and signed here (largest-magnitude component positive: sparse eigen
    solutions flip signs between runs), before the invariants are computed.

    Parameters
    ----------
    name : str
        body (appendage) name.
    nodes_m : array_like, shape (n, 3)
        node positions in the body frame, origin at the interface point, m.
    M, K : array_like, shape (3n, 3n)
        scipy.sparse mass and stiffness, node-major, kg and N/m.
    interface_nodes : sequence of int
        node indices of the interface (the joint at P).
    n_modes : int
        number of fixed-interface modes kept.
    zeta : float
        modal damping ratio of every mode.
    triangles : array_like, shape (t, 3), or None, optional
        surface triangles (output only).
    assumptions : sequence[str], optional
        statements the mesh rests on (carried into the body's).

    Returns
    -------
    FfrfInvariants
        FfrfInvariants with ``second_order_exact = True`` (every invariant Exudyn's).
    """
    import scipy.sparse as sp
    from exudyn.FEM import FEMinterface, HCBstaticModeSelection, ObjectFFRFreducedOrderInterface

    x = np.ascontiguousarray(np.asarray(nodes_m, float))
    M = sp.csr_matrix(M)
    K = sp.csr_matrix(K)
    root = [int(i) for i in np.asarray(interface_nodes, int)]
    if not root:
        raise ModelError(f"FFRF body {name!r}: no interface node")
    fem = FEMinterface()
    fem.nodes = {"Position": x}
    fem.massMatrix = M
    fem.stiffnessMatrix = K
    w_root = np.full(len(root), 1.0 / len(root))
    fem.nodeSets = [{"Name": "interface", "NodeNumbers": np.array(root), "NodeWeights": w_root, "type": "boundary"}]
    fem.ComputeHurtyCraigBamptonModes(boundaryNodesList=[root], nEigenModes=int(n_modes), useSparseSolver=True,
                                      computationMode=HCBstaticModeSelection.RBE2, boundaryNodesWeights=[w_root],
                                      timerTreshold=10**12)
    psi = np.asarray(fem.modeBasis["matrix"], float)
    lam = np.asarray(fem.eigenValues, float)[:psi.shape[1]]
    order = np.argsort(lam)
    psi = psi[:, order]
    psi = psi / np.sqrt(np.einsum("ij,ij->j", psi, M @ psi))
    # Rayleigh-Ritz on the basis: the reduced mass and stiffness diagonal up to the round-off of the
    # products with the mesh's matrices (about 1e-16 of the link's penalty stiffness: 1e-5 relative)
    from scipy.linalg import eigh

    kr, mr = psi.T @ (K @ psi), psi.T @ (M @ psi)
    _, v = eigh(0.5 * (kr + kr.T), 0.5 * (mr + mr.T))
    psi = psi @ v
    idx = np.argmax(np.abs(psi), axis=0)
    sign = np.sign(psi[idx, np.arange(psi.shape[1])])
    sign[sign == 0] = 1.0
    psi = psi * sign
    fem.modeBasis = {"matrix": psi, "type": "HCBmodes"}
    ci = ObjectFFRFreducedOrderInterface(fem, roundMassMatrix=0.0, roundStiffnessMatrix=0.0)
    kk = np.asarray(ci.stiffnessMatrixReduced, float)
    w = np.sqrt(np.clip(np.diag(kk), 0.0, None))
    N = psi.shape[1]
    ro = read_only
    return FfrfInvariants(
        name=name, mass_kg=float(ci.totalMass), com_m=ro(np.asarray(ci.chiU, float)),
        inertia_P_kg_m2=ro(np.asarray(ci.inertiaLocal, float)),
        mode_mass=ro(np.asarray(ci.massMatrixReduced, float)), mode_stiffness=ro(kk),
        mode_damping=ro(np.diag(2.0 * float(zeta) * w)),
        m_phit_psi=ro(np.asarray(ci.mPhitTPsi, float)), m_xref_tilde_psi=ro(np.asarray(ci.mXRefTildePsi, float)),
        m_psi_tilde_psi=ro(np.asarray(ci.mPsiTildePsi, float)),
        m_psi_tilde_psi_tilde=ro(np.asarray(ci.mPsiTildePsiTilde, float)),
        m_phit_psi_tilde=ro(np.asarray(ci.mPhitTPsiTilde, float)),
        m_xref_tilde_psi_tilde=ro(np.asarray(ci.mXRefTildePsiTilde, float)),
        nodes_m=ro(x), mode_basis=ro(psi),
        triangles=np.zeros((0, 3), int) if triangles is None else np.asarray(triangles, int),
        second_order_exact=True,
        assumptions=tuple(assumptions) + (
            f"FFRF body through Exudyn's FEM module: FEMinterface, Hurty-Craig-Bampton (RBE2 interface at P, its "
            f"rigid-body motions the floating frame's), {N} fixed-interface modes, every inertia invariant from "
            "ObjectFFRFreducedOrderInterface",),
    )


def joint_frame(axis) -> np.ndarray:
    """(3, 3) a rotation whose third column is the unit ``axis`` (the joint's z axis).

    Parameters
    ----------
    axis : array_like, shape (3,)
        the joint axis.

    Returns
    -------
    ndarray, shape (3, 3)
        the rotation.
    """
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    t = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = t - a * (t @ a)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(a, x), a])


def _matrix_container(A: np.ndarray):
    mc = exu.MatrixContainer()
    mc.SetWithDenseMatrix(np.asarray(A, float), useDenseMatrix=False)
    return mc


@dataclass(frozen=True)
class BodyItems:
    """The engine items of one appendage (indices into the Exudyn system) and its joint frames.

    Attributes
    ----------
    name : str
        appendage name.
    node_rigid, node_modal : int
        the floating frame's Euler-parameter node and the modal node.
    obj : int
        the FFRF body.
    marker : int
        the rigid-node marker on the frame (loads).
    joint : int
        the revolute (or clamping) joint object.
    torque_load : int or None
        the drive torque load on the array (revolute joints) or None.
    axis_b : ndarray, shape (3,)
        joint axis in the hub frame Rb (zeros for a clamped appendage).
    frame_hub : ndarray, shape (3, 3)
        joint frame in Rb (revolute) or the mounting rotation.
    frame_body : ndarray, shape (3, 3)
        joint frame in the appendage frame Ra (revolute) or the identity.
    invariants : FfrfInvariants
        the FFRF invariants the body was built from.
    """

    name: str
    node_rigid: int
    node_modal: int
    obj: int
    marker: int
    joint: int
    torque_load: int | None
    axis_b: np.ndarray  # joint axis in Rb (revolute) or zeros
    frame_hub: np.ndarray  # (3, 3) joint frame in the hub frame (revolute) or T_ba
    frame_body: np.ndarray  # (3, 3) joint frame in the appendage frame Ra (revolute) or I
    invariants: FfrfInvariants


class HifiModel:
    """One Exudyn system of a spacecraft, at the tilts of ``sc`` (engine state held inside).

    Use :func:`build_model`. The attributes are read-only views of what was built; the
    engine objects are private (``_mbs``, ``_sc``) and only the methods of this class touch
    them.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft (kept as ``spacecraft``).
    bodies : mapping[str, FfrfInvariants]
        name -> FFRF invariants of each appendage (kept as ``bodies``).

    Attributes
    ----------
    spacecraft : Spacecraft
        the spacecraft it was built from.
    bodies : dict[str, FfrfInvariants]
        name -> FFRF invariants used for each appendage.
    items : tuple of BodyItems
        the appendages' engine items, in the order of ``spacecraft.appendages``.
    joint_names : tuple of str
        the revolute appendages, in the order of ``spacecraft.joints``.
    hub_node : int
        the hub's Euler-parameter node.
    hub_torque_load : int
        the body-fixed torque load on the hub (attitude control and drive reactions).
    assumptions : tuple of str
        statements the model rests on.
    """

    def __init__(self, sc: Spacecraft, bodies: Mapping[str, FfrfInvariants]):
        self.spacecraft = sc
        self.bodies = dict(bodies)
        self._sc = exu.SystemContainer()
        mbs = self._sc.AddSystem()
        self._mbs = mbs
        hub = sc.hub
        inertia = RigidBodyInertia(mass=hub.mass_kg, inertiaTensor=np.asarray(hub.inertia_kg_m2, float),
                                   com=np.asarray(hub.com_m, float), inertiaTensorAtCOM=True)
        self.hub_node = mbs.AddNode(eii.NodeRigidBodyEP(referenceCoordinates=[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]))
        self._hub = mbs.AddObject(eii.ObjectRigidBody(
            mass=float(inertia.mass), inertia=[float(v) for v in inertia.GetInertia6D()],
            centerOfMass=[float(v) for v in inertia.com], nodeNumber=self.hub_node))
        self._hub_marker = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=self.hub_node))
        self.hub_torque_load = mbs.AddLoad(eii.LoadTorqueVector(markerNumber=self._hub_marker,
                                                            loadVector=[0.0, 0.0, 0.0], bodyFixed=True))
        items = []
        for app in sc.appendages:
            inv = self.bodies[app.name]
            T = app.frame_rotation()
            ep = RotationMatrix2EulerParameters(T)
            nr = mbs.AddNode(eii.NodeRigidBodyEP(referenceCoordinates=list(app.attachment_m) + list(ep)))
            N = inv.n_modes
            ng = mbs.AddNode(eii.NodeGenericODE2(numberOfODE2Coordinates=N, referenceCoordinates=[0.0] * N,
                                                 initialCoordinates=[0.0] * N, initialCoordinates_t=[0.0] * N))
            obj = mbs.AddObject(eii.ObjectFFRFreducedOrder(
                nodeNumbers=[nr, ng],
                massMatrixReduced=_matrix_container(inv.mode_mass),
                stiffnessMatrixReduced=_matrix_container(inv.mode_stiffness),
                dampingMatrixReduced=_matrix_container(inv.mode_damping),
                modeBasis=np.asarray(inv.mode_basis), referencePositions=np.asarray(inv.nodes_m).reshape(-1),
                mass=inv.mass_kg, inertia=np.asarray(inv.inertia_P_kg_m2),
                centerOfMass=np.asarray(inv.com_m),
                mPsiTildePsi=np.asarray(inv.m_psi_tilde_psi), mPsiTildePsiTilde=np.asarray(inv.m_psi_tilde_psi_tilde),
                mPhitTPsi=np.asarray(inv.m_phit_psi), mPhitTPsiTilde=np.asarray(inv.m_phit_psi_tilde),
                mXRefTildePsi=np.asarray(inv.m_xref_tilde_psi),
                mXRefTildePsiTilde=np.asarray(inv.m_xref_tilde_psi_tilde),
                computeFFRFterms=True,
                visualization=eii.VObjectFFRFreducedOrder(show=False)))
            mk = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=nr))  # the frame Ra at P (loads)
            if app.is_revolute:
                Rj = joint_frame(app.connection.axis)  # joint frame in Ra (z = the axis)
                R0 = T @ Rj  # joint frame in Rb (hub at identity)
                mh = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=self._hub, localHT=exu.HT(
                    rotation=R0, translation=list(app.attachment_m))))
                mj = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=nr, localHT=exu.HT(rotation=Rj, translation=[0.0] * 3)))
                jt = mbs.AddObject(eii.ObjectJointRevoluteZ(markerNumbers=[mh, mj],
                                                            visualization=eii.VObjectJointRevoluteZ(show=False)))
                axis_b = T @ np.asarray(app.connection.axis, float)
                # the drive torque on the array, about the axis in Ra (body-fixed; the hub's reaction is
                # part of the hub torque load): a load is set at a third of a connector parameter's cost
                tl = mbs.AddLoad(eii.LoadTorqueVector(markerNumber=mk, loadVector=[0.0, 0.0, 0.0], bodyFixed=True))
            else:
                mh = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=self._hub, localHT=exu.HT(
                    rotation=T, translation=list(app.attachment_m))))
                jt = mbs.AddObject(eii.ObjectJointGeneric(markerNumbers=[mh, mk], constrainedAxes=[1] * 6,
                                                          visualization=eii.VObjectJointGeneric(show=False)))
                tl = None
                axis_b = np.zeros(3)
                R0, Rj = T, np.eye(3)
            items.append(BodyItems(app.name, nr, ng, obj, mk, jt, tl, axis_b, np.array(R0), np.array(Rj), inv))
        self.items = tuple(items)
        self.joint_names = tuple(a.name for a in sc.joints)
        mbs.Assemble()
        asm = [f"hub rigid; appendages as Exudyn FFRF reduced-order bodies ({', '.join(f'{i.name}: {i.invariants.n_modes} modes' for i in items)})",
               "Euler-parameter nodes; revolute joints ObjectJointRevoluteZ; rigid appendages clamped"]
        extra = [s for i in items for s in (f"{i.name}: {a}" for a in i.invariants.assumptions)]
        self.assumptions = tuple(dict.fromkeys(asm + list(sc.assumptions) + extra))

    # --- read-only views used by the linearisation and the simulation
    def item(self, name: str) -> BodyItems:
        """The engine items of appendage ``name``.

        Parameters
        ----------
        name : str
            the appendage's name.

        Returns
        -------
        BodyItems
            its engine items.
        """
        for it in self.items:
            if it.name == name:
                return it
        raise ModelError(f"high-fidelity model: no appendage named {name!r} (have {[i.name for i in self.items]})")

    @property
    def joint_items(self) -> tuple[BodyItems, ...]:
        """The revolute appendages' items, in the order of ``joint_names``."""
        return tuple(self.item(n) for n in self.joint_names)

    def ode2_index(self, node: int) -> int:
        """Index of a node's first second-order coordinate in the system vector.

        Parameters
        ----------
        node : int
            the node.

        Returns
        -------
        int
            the index.
        """
        return int(self._mbs.GetNodeODE2Index(node))

    def n_ode2(self) -> int:
        """Number of second-order coordinates of the system.

        Returns
        -------
        int
            nq.
        """
        return int(self._mbs.systemData.GetODE2Coordinates().size)

    def rotation_jacobian(self, node: int) -> tuple[int, np.ndarray]:
        """(first EP coordinate index, (3, 4) G) so that a small global rotation is ``G dp``.

        Parameters
        ----------
        node : int
            the Euler-parameter node.

        Returns
        -------
        index : int
            its first Euler-parameter coordinate in the system vector.
        G : ndarray, shape (3, 4)
            the map of Euler-parameter increments to a small global rotation.
        """
        mbs = self._mbs
        i0 = int(mbs.GetNodeODE2Index(node)) + 3
        ep = np.asarray(mbs.GetNodeOutput(node, _OVT.Coordinates, exu.ConfigurationType.Reference))[3:7]
        return i0, np.asarray(EulerParameters2G(ep))

    # --- the engine calls of the linearisation and of the time integration
    def linearized_matrices(self, *, singular_values_tolerance: float = 1e-12
                            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Mass, stiffness, damping matrices in all second-order coordinates and the constraint nullspace.

        Exudyn's ``ComputeLinearizedSystem`` at the current (initial) state, not projected.

        Parameters
        ----------
        singular_values_tolerance : float, optional
            the tolerance of the nullspace's singular values.

        Returns
        -------
        tuple[ndarray, ndarray, ndarray, ndarray]
            (M, K, D, N): (nq, nq) matrices and (nz, nq) nullspace rows (``q = N^T z``), SI units.
        """
        ss = exu.SimulationSettings()
        M, K, D, _C, N = self._mbs.ComputeLinearizedSystem(
            ss, projectIntoConstraintNullspace=False, singularValuesTolerance=singular_values_tolerance,
            returnConstraintJacobian=True, returnConstraintNullspace=True)
        return tuple(np.asarray(x, float) for x in (M, K, D, N))  # type: ignore[return-value]

    def reference_coordinates(self) -> np.ndarray:
        """(nq,) the second-order coordinates of the reference configuration.

        Returns
        -------
        ndarray, shape (nq,)
            the coordinates.
        """
        return np.asarray(self._mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Reference), float)

    def coordinate_readers(self) -> tuple[Callable[[], np.ndarray], Callable[[], np.ndarray], Callable[[], np.ndarray]]:
        """Functions returning the current second-order coordinates and their first and second time derivatives.

        Bound engine calls (one call each, for the pre-step function of a run).

        Returns
        -------
        tuple of callable
            the readers of q, q_dot and q_ddot, each returning an (nq,) array.
        """
        sd = self._mbs.systemData
        return sd.GetODE2Coordinates, sd.GetODE2Coordinates_t, sd.GetODE2Coordinates_tt

    def load_setter(self) -> Callable[[int, str, Sequence[float]], None]:
        """The engine's ``SetLoadParameter(load, "loadVector", vector)``, bound (for the pre-step function).

        Returns
        -------
        callable
            ``setter(load, "loadVector", vector)``.
        """
        return self._mbs.SetLoadParameter

    def set_torque(self, load: int, torque_N_m: Sequence[float]) -> None:
        """Set the (3,) body-fixed vector of a torque load, N m.

        Parameters
        ----------
        load : int
            the torque load.
        torque_N_m : sequence[float]
            the (3,) torque, N m.
        """
        self._mbs.SetLoadParameter(load, "loadVector", [float(v) for v in torque_N_m])

    def hub_attitude(self) -> np.ndarray:
        """(3,) the hub's current Tait-Bryan xyz angles, rad (Exudyn's ``Rotation`` output).

        Returns
        -------
        ndarray, shape (3,)
            the angles, rad.
        """
        return np.asarray(self._mbs.GetNodeOutput(self.hub_node, _OVT.Rotation), float)

    def joint_angle(self, item: BodyItems) -> float:
        """The current relative angle of a revolute joint about its axis, rad.

        Parameters
        ----------
        item : BodyItems
            the appendage's engine items.

        Returns
        -------
        float
            the angle, rad.
        """
        return float(self._mbs.GetObjectOutput(item.joint, _OVT.Rotation)[2])

    def integrate(self, n_steps: int, dt_s: float, pre_step: Callable[[float], bool], *,
                  spectral_radius: float | None = None, newton_rtol: float | None = None,
                  timings: dict | None = None, trapezoidal: bool = False,
                  max_modified_newton_iterations: int = 0, counts: dict | None = None) -> float:
        """Integrate ``n_steps`` steps of ``dt_s`` by generalised-alpha, calling ``pre_step(t)`` before each.

        ``pre_step`` returns False to end the integration at that step (what was computed is kept).

        The step is fixed (``adaptiveStep = False``): a step Exudyn rejected would be redone from its start and
        call ``pre_step`` a second time (a co-simulated partner would advance twice); a step whose Newton
        iterations do not converge ends the integration with a SimulationError instead.

        Parameters
        ----------
        n_steps : int
            number of steps.
        dt_s : float
            the step, s.
        pre_step : callable
            called with the time, s, at the start of every step.
        spectral_radius : float or None, optional
            spectral radius at infinity (None: Exudyn's default).
        newton_rtol : float or None, optional
            relative tolerance of the Newton iterations (None: Exudyn's default); the
            modified Newton method (Jacobian kept over steps) is used either way.
        max_modified_newton_iterations : int, optional
            iterations of a step with the kept Jacobian before it is updated
            (``newton.maxModifiedNewtonIterations``; 0: as soon as one iteration does not converge, so the
            Jacobian follows the configuration; Exudyn's default is 8).
        counts : dict or None, optional
            optional dict filled with ``newton_iterations`` and ``jacobians`` (Jacobians computed) of the run.
        trapezoidal : bool, optional
            the implicit trapezoidal rule (Newmark, beta = 1/4, gamma = 1/2: the equations of motion
            hold at the end of every step, so the accelerations read are those of the model) instead of
            generalised-alpha (``spectral_radius`` is then unused).
        timings : dict or None, optional
            optional dict filled with Exudyn's own solver timers, s (keys of :data:`SOLVER_TIMERS`:
            the mass matrix, the ODE2 right-hand side, the constraint reaction forces, the Newton
            increments, the Jacobians, the Python pre-step function, ``total``).

        Returns
        -------
        float
            The number of Newton iterations of the whole integration.

        Raises
        ------
        mbs_jitter.errors.SimulationError
            If a step's Newton iterations did not converge.
        """
        mbs = self._mbs
        mbs.SetPreStepUserFunction(lambda mbs_, t: pre_step(t))
        mbs.Assemble()
        ss = exu.SimulationSettings()
        ss.timeIntegration.numberOfSteps = int(n_steps)
        ss.timeIntegration.endTime = n_steps * dt_s
        ss.timeIntegration.verboseMode = 0
        if spectral_radius is not None:
            ss.timeIntegration.generalizedAlpha.spectralRadius = spectral_radius
        if trapezoidal:
            ga = ss.timeIntegration.generalizedAlpha
            ga.useNewmark, ga.newmarkBeta, ga.newmarkGamma = True, 0.25, 0.5
        ti = ss.timeIntegration
        ti.adaptiveStep = False  # fixed step: a rejected step would call pre_step twice
        ti.newton.useModifiedNewton = True  # the default, stated: Jacobian kept over steps
        ti.newton.maxModifiedNewtonIterations = int(max_modified_newton_iterations)
        if newton_rtol is not None:
            ti.newton.relativeTolerance = newton_rtol
        ss.parallel.numberOfThreads = 1  # the default, stated: 52 coordinates, threads cost more than they give
        ss.solution.file.write = False
        ss.solution.sensors.writePeriod = 1e9
        ss.show.statistics = False
        # the solver's timers are filled when the computation time is asked for; verboseMode 0 prints nothing
        ss.show.computationTime = timings is not None
        solver = exu.MainSolverImplicitSecondOrder()
        ok = solver.SolveSystem(mbs, ss)
        if timings is not None:
            timings.update({k: float(getattr(solver.timer, k)) for k in SOLVER_TIMERS})
        if counts is not None:
            counts.update(newton_iterations=int(solver.it.newtonStepsCount), jacobians=int(solver.it.newtonJacobiCount))
        if ok is False:
            raise SimulationError(f"high-fidelity run: the Newton iterations of the step at t = {solver.it.currentTime:.6g} s "
                             f"did not converge within {ti.newton.maxIterations} iterations (relative tolerance "
                             f"{ti.newton.relativeTolerance:g}, step {dt_s:g} s)")
        return float(solver.it.newtonStepsCount)


def build_model(sc: Spacecraft, *, bodies: Mapping[str, FfrfInvariants] | None = None) -> HifiModel:
    """Build the Exudyn system of a spacecraft at its current joint tilts.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft (appendage modal models, joints and tilts).
    bodies : mapping[str, FfrfInvariants] or None, optional
        optional FFRF invariants per appendage name (e.g. :func:`~mbs_jitter.hifi.ffrf.invariants_from_mesh`
        of a solid mesh); the others are built from the appendage's hybrid model.

    Returns
    -------
    HifiModel
        the Exudyn system of the spacecraft at its tilts.

    Raises
    ------
    ModelError
        If the spacecraft carries embedded angular momentum (hub wheels or control moment gyros):
        the Exudyn model has no rotors, so its gyroscopic terms would be missing.
    """
    if sc.has_momentum:
        h = sc.angular_momentum_N_m_s()
        raise ModelError(
            f"high-fidelity model: spacecraft {sc.name!r} carries embedded angular momentum "
            f"(total {np.round(h, 6).tolist()} N m s, hub or control moment gyros); the Exudyn model has no rotors "
            "and would miss the gyroscopic terms: use the linear model (model, lft, budget) for it")
    given = dict(bodies or {})
    unknown = set(given) - {a.name for a in sc.appendages}
    if unknown:
        raise ModelError(f"high-fidelity model: bodies given for unknown appendages {sorted(unknown)}")
    out = {}
    for app in sc.appendages:
        if app.name in given:
            inv = given[app.name]
            if not isinstance(inv, FfrfInvariants):
                raise ModelError(f"high-fidelity model: bodies[{app.name!r}] must be FfrfInvariants")
        else:
            inv = invariants_from_hybrid(app.modal)
        out[app.name] = inv
    return HifiModel(sc, out)
