"""The controller's rigid model: M(q), c(q, q̇), B and Eq. (15), from the same SDFormat model.

A continuous MultibodyPlant parsed from :func:`~etg_drake.plant.sdf.render_sdf`
with the gears of the elastic arm joints welded (``rigid_arm``; the motor joints keep
their actuators' rotor inertia and gear ratio, so M has J_m n² on q₁…q₄), the platform attached to the
world by a PlanarJoint (x_c, y_c, θ) whose frame on the world is at height
z_c, so that its generalized coordinates are exactly the paper's q
(Eq. 23) after a reordering found by joint name, and v = q̇.

Drake's equations read M v̇ + C(q, v) v = τ_g(q) + τ_app, so the paper's
c of Eq. (13) is

    c(q, q̇) = C(q, q̇) q̇ − τ_g(q) + f(q̇),

with f the wheel friction of Eq. (26) read as a rim force
(:func:`~etg_drake.plant.friction.wheel_friction_torque`) on φ₁, φ₂ only.
The constraint forces Aᵀλ of Eq. (13) are not here: Eq. (15) removes them
with N(q) from :mod:`etg_drake.model.constraints`.

**Two evaluations of the same M and c.**  The MultibodyPlant is the
reference (``*_mbp`` methods).  For the default model (RobotParams() and
nominal PlantParams(), recognised by :func:`model_fingerprint`) M and
C q̇ − τ_g also exist as code generated from this very plant by
``tools/generate_rigid_dynamics.py`` (Drake's symbolic MultibodyPlant →
sympy CSE → ``_generated_rigid.py``, nothing but those expressions), compiled by numba
(its cost against pydrake's: docs/plant.md, ``benchmarks/bench_rigid.py``).
:meth:`mass_matrix_and_bias` and the methods built on it use the generated code when the
fingerprint matches, the plant otherwise; the tests check both agree at random states.
"""

from __future__ import annotations

import dataclasses
import hashlib
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, PlanarJoint

from etg_drake._jit import kernel, kernel_calling
from etg_drake.coordinates import GRAVITY, N_CONTROLS, N_Q, PHI1, PHI2, Q1, THETA, X_C, Y_C
from etg_drake.model import constraints, dynamic_model
from etg_drake.model.constraints import actuation_matrix, null_space_basis
from etg_drake.model.dynamic_model import control_projection, controls, projected_dynamics
from etg_drake.params import RobotParams
from etg_drake.plant import _generated_rigid, friction, state_map
from etg_drake.plant._typing import arr
from etg_drake.plant.friction import add_wheel_friction_into
from etg_drake.plant.params import DifferentialPlatform, PlantParams
from etg_drake.plant.sdf import ARM_JOINTS, PLATFORM_BODY, WHEEL_JOINTS, render_sdf

FloatArray = NDArray[np.float64]


def model_fingerprint(robot: RobotParams, rigid_params: PlantParams) -> str:
    """sha256[:16] of what fixes the rigid model: its SDFormat text, the planar joint height, gravity."""
    text = render_sdf(robot, rigid_params) + f"\nz_c={robot.z_c!r}\ng={GRAVITY!r}\n"
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _load_generated() -> tuple[str, Callable[..., None] | None]:
    """(fingerprint, kernel) of the generated module; no kernel while the generator itself runs."""
    fn = getattr(_generated_rigid, "rigid_dynamics_into", None)
    return _generated_rigid.MODEL_FINGERPRINT, None if fn is None else kernel(fn)


_GENERATED_FINGERPRINT, _GENERATED = _load_generated()
_RIGID_DYNAMICS_INTO: Any = _GENERATED
"""The generated kernel as the compiled caller below sees it (it runs only when the kernel exists)."""


def _generated_kernel(fingerprint: str) -> Callable[..., None] | None:
    """The generated M, C q̇ − τ_g writer if it was generated for this model, else None."""
    return _GENERATED if fingerprint == _GENERATED_FINGERPRINT else None


@kernel_calling(_generated_rigid, friction, constraints, dynamic_model)
def _controller_terms_into(
    q: FloatArray,
    qdot: FloatArray,
    friction_params: tuple[float, float, float, float],
    platform: tuple[float, float, float],
    m: FloatArray,
    c: FloatArray,
    n: FloatArray,
    pm: FloatArray,
    pc: FloatArray,
) -> None:
    """M, c, N, P M, P c of the default model into the arrays, in one compiled call: the generated
    M and C q̇ − τ_g, then the same plain functions as for any other model (the wheel friction, N(q),
    the projection).  ``friction_params`` = (r, μ_c, μ_v, v_s); ``platform`` = (r/2 cos θ, r/2 sin θ,
    r/2d) of :func:`~etg_drake.model.constraints.platform_factors`."""
    _RIGID_DYNAMICS_INTO(q, qdot, m, c)
    r, mu_c, mu_v, v_s = friction_params
    friction.add_wheel_friction_into(qdot, r, mu_c, mu_v, v_s, c)
    hc, hs, w = platform
    constraints.null_space_into(hc, hs, w, n)
    dynamic_model.projected_dynamics_into(n.T, m, c, pm, pc)


PACKED_SHAPES: dict[str, tuple[int, ...]] = {
    "m": (N_Q, N_Q),
    "c": (N_Q,),
    "n": (N_Q, N_CONTROLS),
    "pm": (N_CONTROLS, N_Q),
    "pc": (N_CONTROLS,),
}
"""The controller's terms packed one after the other in one vector (the rigid-model block's output
after [q; q̇]): M, c, N, P M, P c, each row after row."""
_M1, _C1, _N1, _PM1, N_PACKED = np.cumsum([int(np.prod(shape)) for shape in PACKED_SHAPES.values()]).tolist()
"""The ends of M, c, N, P M and P c in the packed vector; N_PACKED its length."""


@kernel_calling(_generated_rigid, friction, constraints, dynamic_model, state_map)
def _measured_into(
    x: FloatArray,
    gather: NDArray[np.intp],
    quat_start: int,
    theta_ref: float,
    wheel_src: NDArray[np.intp],
    wheel_mix: FloatArray,
    friction_params: tuple[float, float, float, float],
    r: float,
    d: float,
    out: FloatArray,
) -> None:
    """[q; q̇] of the plant state ``x`` (θ unwrapped against ``theta_ref``,
    :func:`~etg_drake.plant.state_map.paper_state_into`) and the packed M, c, N, P M, P c at them
    (:func:`_controller_terms_into`) into ``out`` (18 + :data:`N_PACKED`), in one compiled call."""
    n_x = 2 * N_Q
    state_map.paper_state_into(x, gather, quat_start, theta_ref, True, wheel_src, wheel_mix, out[:n_x])
    t = out[n_x:]
    platform = constraints.platform_factors_of(out[THETA], r, d)
    _controller_terms_into(
        out[:N_Q],
        out[N_Q:n_x],
        friction_params,
        platform,
        t[:_M1].reshape((N_Q, N_Q)),
        t[_M1:_C1],
        t[_C1:_N1].reshape((N_Q, N_CONTROLS)),
        t[_N1:_PM1].reshape((N_CONTROLS, N_Q)),
        t[_PM1:],
    )


class RigidModel:
    """M(q), c(q, q̇), B of Eq. (13) and τ of Eq. (15) for the paper's q (Eq. 23).

    Built from ``plant_params.nominal()``: the perturbation fields of PlantParams
    (payload, mass and friction scales) never reach the controller's model.

    One plant Context is kept and reused; consecutive calls at the same
    (q, q̇) share the set-state.  Arrays are in the paper's order.
    """

    def __init__(self, robot: RobotParams | None = None, plant_params: PlantParams | None = None) -> None:
        self.robot = robot if robot is not None else RobotParams()
        base = plant_params if plant_params is not None else PlantParams()
        # The controller's model is the (2,0) robot whatever platform the plant stands on.
        params = dataclasses.replace(base.nominal(), rigid_arm=True, platform=DifferentialPlatform())
        self.params = params
        self.v_s = params.coulomb_smoothing_velocity
        self.fingerprint = model_fingerprint(self.robot, params)
        self._generated = _generated_kernel(self.fingerprint)
        self._fric = (self.robot.r, self.robot.mu_c, self.robot.mu_v, self.v_s)
        plant = MultibodyPlant(0.0)
        Parser(plant).AddModelsFromString(render_sdf(self.robot, params), "sdf")
        platform = plant.GetBodyByName(PLATFORM_BODY)
        self.planar = plant.AddJoint(
            PlanarJoint(
                "platform_planar",
                plant.AddFrame(
                    FixedOffsetFrame(
                        "platform_plane", plant.world_frame(), RigidTransform(arr([0.0, 0.0, self.robot.z_c]))
                    )
                ),
                platform.body_frame(),
            )
        )
        plant.mutable_gravity_field().set_gravity_vector(arr([0.0, 0.0, -GRAVITY]))
        plant.Finalize()
        if plant.num_positions() != N_Q or plant.num_velocities() != N_Q:
            raise RuntimeError(f"rigid model has {plant.num_positions()} positions, expected {N_Q}")
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        # perm[i] = index in Drake's q (and v) of the paper's coordinate i.
        perm = np.empty(N_Q, dtype=int)
        ps = self.planar.position_start()
        perm[X_C], perm[Y_C], perm[THETA] = ps, ps + 1, ps + 2
        joints = (PHI1, PHI2, Q1, Q1 + 1, Q1 + 2, Q1 + 3)
        for i, name in zip(joints, (*WHEEL_JOINTS, *ARM_JOINTS), strict=True):
            perm[i] = plant.GetJointByName(name).position_start()
        vs = self.planar.velocity_start()
        vperm = perm.copy()
        vperm[[X_C, Y_C, THETA]] = [vs, vs + 1, vs + 2]
        if not np.array_equal(perm, vperm):
            raise RuntimeError("rigid model: position and velocity orders differ")
        if sorted(perm.tolist()) != list(range(N_Q)):
            raise RuntimeError(f"rigid model: bad coordinate map {perm}")
        self.perm = perm
        self._ix = np.ix_(perm, perm)
        self._b = actuation_matrix()
        self._xd = np.zeros(2 * N_Q)
        self._last_q: FloatArray | None = None
        self._last_qd: FloatArray | None = None

    # -------------------------------------------------------------- state

    def _set(self, q: FloatArray, qdot: FloatArray | None) -> None:
        q = np.asarray(q, dtype=float)
        same_q = self._last_q is not None and np.array_equal(q, self._last_q)
        if qdot is None:
            if not same_q:
                self._xd[self.perm] = q
                self.plant.SetPositions(self.context, arr(self._xd[:N_Q]))
                self._last_q = q.copy()
            return
        qdot = np.asarray(qdot, dtype=float)
        if same_q and self._last_qd is not None and np.array_equal(qdot, self._last_qd):
            return
        self._xd[self.perm] = q
        self._xd[N_Q + self.perm] = qdot
        self.plant.SetPositionsAndVelocities(self.context, arr(self._xd))
        self._last_q = q.copy()
        self._last_qd = qdot.copy()

    # -------------------------------------------------------------- model

    @property
    def uses_generated_code(self) -> bool:
        """True if M and c come from the generated code (the default model), False if from the plant."""
        return self._generated is not None

    def mass_matrix_mbp(self, q: FloatArray) -> FloatArray:
        """M(q) of Eq. (13) from the MultibodyPlant, (9, 9), paper order."""
        self._set(q, None)
        return np.asarray(self.plant.CalcMassMatrix(self.context))[self._ix]

    def mass_matrix_and_bias_mbp(self, q: FloatArray, qdot: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(M(q), c(q, q̇)) from the MultibodyPlant: the reference for the generated code."""
        self._set(q, qdot)
        m = np.asarray(self.plant.CalcMassMatrix(self.context))[self._ix]
        cv = np.asarray(self.plant.CalcBiasTerm(self.context))
        tau_g = np.asarray(self.plant.CalcGravityGeneralizedForces(self.context))
        c = np.ascontiguousarray((cv - tau_g)[self.perm])
        add_wheel_friction_into(np.asarray(qdot, dtype=np.float64), *self._fric, c)
        return m, c

    def friction(self, qdot: FloatArray) -> FloatArray:
        """The friction part of c: r F_f(r φ̇) (Eq. 26) on φ₁, φ₂, zero elsewhere."""
        f = np.zeros(N_Q)
        add_wheel_friction_into(np.asarray(qdot, dtype=np.float64), *self._fric, f)
        return f

    def coulomb_controls_into(self, qdot: FloatArray, out: FloatArray) -> None:
        """The wheels' Coulomb friction r μ_c tanh(r φ̇ / v_s) per driven coordinate (N_CONTROLS; 0 for the
        arm) at the float64 velocities ``qdot`` into ``out``: its part of P c (N's driven rows are the
        identity and friction acts on φ₁, φ₂ only), the part of the controller's torque that does not
        scale with the speed (:func:`~etg_drake.plant.friction.coulomb_driven_into`)."""
        r, mu_c, _, v_s = self._fric
        friction.coulomb_driven_into(qdot, r, mu_c, v_s, out)

    def coulomb_controls(self, qdot: FloatArray) -> FloatArray:
        """:meth:`coulomb_controls_into` as a new array."""
        out = np.empty(N_CONTROLS)
        self.coulomb_controls_into(np.asarray(qdot, dtype=np.float64), out)
        return out

    def controller_terms(
        self, q: FloatArray, qdot: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """(M, c, N, P M, P c) at (q, q̇), P = Nᵀ (Eq. 15): everything DP and DM need, in one call
        (:meth:`controller_terms_into`, into new arrays)."""
        m, c, n = np.empty((N_Q, N_Q)), np.empty(N_Q), np.empty((N_Q, N_CONTROLS))
        pm, pc = np.empty((N_CONTROLS, N_Q)), np.empty(N_CONTROLS)
        self.controller_terms_into(
            np.asarray(q, dtype=np.float64), np.asarray(qdot, dtype=np.float64), m, c, n, pm, pc
        )
        return m, c, n, pm, pc

    def controller_terms_into(
        self,
        q: FloatArray,
        qdot: FloatArray,
        m: FloatArray,
        c: FloatArray,
        n: FloatArray,
        pm: FloatArray,
        pc: FloatArray,
    ) -> None:
        """(M, c, N, P M, P c) at the float64 (q, q̇) into the given C-contiguous arrays (what the
        rigid-model block writes into its output's own storage).

        M and C q̇ − τ_g from the generated code for the default model, else from the plant; then the
        same plain functions for both: the wheel friction
        (:func:`~etg_drake.plant.friction.add_wheel_friction_into`),
        N (:func:`~etg_drake.model.constraints.null_space_basis`, whose driven rows are the identity,
        so (NᵀB)⁻¹Nᵀ = Nᵀ) and P M, P c (:func:`~etg_drake.model.dynamic_model.projected_dynamics`).
        """
        if self._generated is None:
            m[:], c[:] = self.mass_matrix_and_bias_mbp(q, qdot)
            n[:] = null_space_basis(q, self.robot)
            pm[:], pc[:] = projected_dynamics(m, c, n.T)
            return
        platform = constraints.platform_factors(float(q[THETA]), self.robot)
        _controller_terms_into(q, qdot, self._fric, platform, m, c, n, pm, pc)

    def measured_into(
        self, states: state_map.StateMap, x: FloatArray, theta_ref: float, out: FloatArray
    ) -> None:
        """[q; q̇] of the plant state ``x`` (θ unwrapped against ``theta_ref``) and the packed terms
        at them (:data:`PACKED_SHAPES`) into ``out``: the rigid-model block's step, one compiled call
        for the default model (:func:`_measured_into`)."""
        if self._generated is None:
            states.paper_state_into(x, theta_ref, out[: 2 * N_Q])
            t = out[2 * N_Q :]
            self.controller_terms_into(
                out[:N_Q],
                out[N_Q : 2 * N_Q],
                t[:_M1].reshape(N_Q, N_Q),
                t[_M1:_C1],
                t[_C1:_N1].reshape(N_Q, N_CONTROLS),
                t[_N1:_PM1].reshape(N_CONTROLS, N_Q),
                t[_PM1:],
            )
            return
        _measured_into(
            x,
            states.gather,
            states.quat_start,
            theta_ref,
            states.wheel_src,
            states.wheel_mix,
            self._fric,
            self.robot.r,
            self.robot.d,
            out,
        )

    def mass_matrix_and_bias(self, q: FloatArray, qdot: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(M(q), c(q, q̇)) of Eq. (13), paper order."""
        if self._generated is None:
            return self.mass_matrix_and_bias_mbp(q, qdot)
        qdot = np.asarray(qdot, dtype=np.float64)
        m, c = np.empty((N_Q, N_Q)), np.empty(N_Q)
        self._generated(np.asarray(q, dtype=np.float64), qdot, m, c)
        add_wheel_friction_into(qdot, *self._fric, c)
        return m, c

    def mass_matrix(self, q: FloatArray) -> FloatArray:
        """M(q) of Eq. (13), (9, 9), symmetric positive definite, paper order."""
        if self._generated is None:
            return self.mass_matrix_mbp(q)
        return self.mass_matrix_and_bias(q, np.zeros(N_Q))[0]

    def bias(self, q: FloatArray, qdot: FloatArray) -> FloatArray:
        """c(q, q̇) of Eq. (13): Coriolis/centrifugal − gravity + wheel friction, (9,)."""
        return self.mass_matrix_and_bias(q, qdot)[1]

    def actuation_matrix(self) -> FloatArray:
        """B of Eq. (13), (9, 6)."""
        return self._b.copy()

    def total_mass(self) -> float:
        return float(self.plant.CalcTotalMass(self.context))

    def controls(self, q: FloatArray, qdot: FloatArray, qddot: FloatArray) -> FloatArray:
        """τ of Eq. (15): (NᵀB)⁻¹ Nᵀ (M(q) q̈ + c(q, q̇)), shape (6,), order [τ_φ₁, τ_φ₂, τ_q₁…τ_q₄]."""
        m, c = self.mass_matrix_and_bias(q, qdot)
        n = null_space_basis(np.asarray(q, dtype=float), self.robot)
        return controls(m, c, control_projection(n, self._b), np.asarray(qddot, dtype=float))
