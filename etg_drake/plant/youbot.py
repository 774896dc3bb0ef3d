"""The simulated youBot: a discrete (SAP, 1 ms) MultibodyPlant with wheel–ground contact.

:func:`add_youbot_plant` adds the plant, the scene graph, a frictional
ground half-space, the smoothed Coulomb wheel friction and (optionally)
the tip accelerometer to a DiagramBuilder, and returns
:class:`YoubotPlant`: the handles plus the maps between the plant's state
and the paper's (q, q̇) (Eq. 23) and between τ and the actuation input.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from numpy.typing import NDArray
from pydrake.geometry import Box, Meshcat, ProximityProperties, SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import ForceElementIndex, ModelInstanceIndex, RevoluteSpring, RigidBody
from pydrake.systems.framework import Context, Diagram, DiagramBuilder
from pydrake.systems.primitives import MatrixGain

from etg_drake._jit import kernel
from etg_drake.coordinates import GRAVITY, N_CONTROLS, N_Q, PHI1, PHI2, Q1, THETA, X_C, Y_C
from etg_drake.params import RobotParams
from etg_drake.plant._typing import arr
from etg_drake.plant.accelerometer import AccelerometerHandles, add_tip_accelerometer
from etg_drake.plant.friction import CoulombFrictionSystem
from etg_drake.plant.params import PlantParams
from etg_drake.plant.sdf import (
    ACTUATED_JOINTS,
    ARM_JOINTS,
    PLATFORM_BODY,
    SPRING_JOINTS,
    TIP_BODY,
    TIP_FRAME,
    WHEEL_JOINTS,
    render_sdf,
)

FloatArray = NDArray[np.float64]
GROUND_SIZE = 200.0
GROUND_THICKNESS = 1.0


@kernel
def yaw(w: float, x: float, y: float, z: float) -> float:
    """Heading θ (rotation about world z) of the unit quaternion w + x i + y j + z k."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def yaw_from_quaternion(wxyz: FloatArray | list[float]) -> float:
    """:func:`yaw` of a quaternion given as [w, x, y, z]."""
    w, x, y, z = (float(v) for v in wxyz)
    return float(yaw(w, x, y, z))


@kernel
def paper_state_into(
    x: FloatArray, gather: NDArray[np.intp], quat_start: int, theta_ref: float, unwrap: bool, out: FloatArray
) -> None:
    """[q; q̇] (18) of Eq. (23) into ``out`` from the plant state ``x``: ``out[i] = x[gather[i]]``,
    except θ, the :func:`yaw` of the platform's quaternion ``x[quat_start:quat_start + 4]``,
    wrapped to (−π, π] or, if ``unwrap``, to the branch nearest ``theta_ref``."""
    for i in range(gather.shape[0]):
        out[i] = x[gather[i]]
    qs = quat_start
    th = yaw(x[qs], x[qs + 1], x[qs + 2], x[qs + 3])
    if unwrap:
        th += 2.0 * math.pi * round((theta_ref - th) / (2.0 * math.pi))
    out[THETA] = th


def _quat_multiply(a: FloatArray, b: FloatArray) -> FloatArray:
    """Hamilton product a ⊗ b of quaternions [w, x, y, z]."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


class StateMap:
    """Maps between the simulated plant's state x = [q_plant; v_plant] and the paper's (q, q̇).

    The platform is a free body whose body frame is the paper's platform
    frame O_p, so x_c, y_c are its world x, y and θ its yaw; θ̇ is its world
    angular velocity about z, ẋ_c, ẏ_c its world translational velocity.
    Wheel and arm coordinates are looked up by joint name; the arm's are the
    motor-side joints ``q1``…``q4``, i.e. the encoders' angles.  The platform's
    height, roll, pitch and the spring deflections δ of the elastic joints
    (``spring_q``: link angle − motor angle) are not part of q.
    """

    def __init__(self, plant: MultibodyPlant, z_c: float) -> None:
        self.num_positions = plant.num_positions()
        self.num_velocities = plant.num_velocities()
        self.z_c = z_c
        platform = plant.GetBodyByName(PLATFORM_BODY)
        self.quat_start = platform.floating_positions_start()
        self.pos_start = self.quat_start + 4
        self.w_start = platform.floating_velocities_start_in_v()
        self.v_start = self.w_start + 3
        names = (*WHEEL_JOINTS, *ARM_JOINTS)
        self.joint_q = np.array([plant.GetJointByName(n).position_start() for n in names], dtype=int)
        self.joint_v = np.array([plant.GetJointByName(n).velocity_start() for n in names], dtype=int)
        self.paper_joint_idx = np.array([PHI1, PHI2, Q1, Q1 + 1, Q1 + 2, Q1 + 3], dtype=int)
        # [q; q̇] = x[_gather] except θ (from the quaternion): paper index -> plant state index
        gather = np.empty(2 * N_Q, dtype=np.intp)
        gather[[X_C, Y_C, THETA]] = [self.pos_start, self.pos_start + 1, self.quat_start]
        gather[self.paper_joint_idx] = self.joint_q
        nq = self.num_positions
        gather[N_Q + np.array([X_C, Y_C, THETA])] = nq + np.array(
            [self.v_start, self.v_start + 1, self.w_start + 2]
        )
        gather[N_Q + self.paper_joint_idx] = nq + self.joint_v
        self._gather = gather
        self.spring_q: dict[str, int] = {}
        self.spring_v: dict[str, int] = {}
        for n in SPRING_JOINTS:
            if plant.HasJointNamed(n) and plant.GetJointByName(n).num_positions() == 1:
                self.spring_q[n] = plant.GetJointByName(n).position_start()
                self.spring_v[n] = plant.GetJointByName(n).velocity_start()

    def deflections(self, x: FloatArray) -> FloatArray:
        """δ (…, 4) of the arm joints from plant states (…, n_x): link angle − motor angle, 0 where welded."""
        x = np.asarray(x, dtype=np.float64)
        out = np.zeros((*x.shape[:-1], len(SPRING_JOINTS)))
        for i, n in enumerate(SPRING_JOINTS):
            if n in self.spring_q:
                out[..., i] = x[..., self.spring_q[n]]
        return out

    @property
    def wheel_v_indices(self) -> tuple[int, int]:
        return int(self.joint_v[0]), int(self.joint_v[1])

    def to_paper_state(self, x: FloatArray, theta_ref: float | None = None) -> FloatArray:
        """[q; q̇] (18) of Eq. (23) from the plant state, with one gather.  θ is wrapped to (−π, π],
        or to the branch nearest ``theta_ref`` if given."""
        out = np.empty(2 * N_Q)
        self.paper_state_into(np.asarray(x, dtype=np.float64), theta_ref, out)
        return out

    def paper_state_into(self, x: FloatArray, theta_ref: float | None, out: FloatArray) -> None:
        """:meth:`to_paper_state` into ``out`` (what StateProjection runs every step)."""
        unwrap = theta_ref is not None
        paper_state_into(
            x, self._gather, self.quat_start, 0.0 if theta_ref is None else theta_ref, unwrap, out
        )

    def to_paper(self, x: FloatArray, theta_ref: float | None = None) -> tuple[FloatArray, FloatArray]:
        """(q, q̇) of Eq. (23) from the plant state.  θ is wrapped to (−π, π], or
        to the branch nearest ``theta_ref`` if given."""
        both = self.to_paper_state(x, theta_ref)
        return both[:N_Q].copy(), both[N_Q:].copy()

    def from_paper(
        self, q: FloatArray, qdot: FloatArray, z: float | None = None, x_base: FloatArray | None = None
    ) -> FloatArray:
        """Plant state with the platform level at height ``z`` (default z_c) and the
        springs undeflected, unless ``x_base`` supplies those entries."""
        q = np.asarray(q, dtype=float)
        qdot = np.asarray(qdot, dtype=float)
        nq = self.num_positions
        if x_base is None:
            x = np.zeros(nq + self.num_velocities)
            x[self.pos_start + 2] = self.z_c if z is None else z
        else:
            x = np.array(x_base, dtype=float)
            if z is not None:
                x[self.pos_start + 2] = z
        qs = slice(self.quat_start, self.quat_start + 4)
        if x_base is None:
            half = 0.5 * q[THETA]
            x[qs] = [math.cos(half), 0.0, 0.0, math.sin(half)]
        else:  # keep the base's roll and pitch, turn its heading to θ
            half = 0.5 * (q[THETA] - yaw_from_quaternion(x[qs]))
            x[qs] = _quat_multiply(np.array([math.cos(half), 0.0, 0.0, math.sin(half)]), x[qs])
        x[self.pos_start] = q[X_C]
        x[self.pos_start + 1] = q[Y_C]
        x[self.joint_q] = q[self.paper_joint_idx]
        v = x[nq:]
        v[self.w_start + 2] = qdot[THETA]
        v[self.v_start] = qdot[X_C]
        v[self.v_start + 1] = qdot[Y_C]
        v[self.joint_v] = qdot[self.paper_joint_idx]
        return x


def actuation_permutation(plant: MultibodyPlant) -> NDArray[np.int64]:
    """Index in the plant's actuation vector of each control of τ = [τ_φ₁, τ_φ₂, τ_q₁…τ_q₄]."""
    out = []
    for name in ACTUATED_JOINTS:
        joint = plant.GetJointByName(name)
        acts = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()]
        match = [a for a in acts if a.joint().index() == joint.index()]
        if len(match) != 1:
            raise RuntimeError(f"joint {name!r} has {len(match)} actuators, expected 1")
        out.append(match[0].input_start())
    if sorted(out) != list(range(plant.num_actuated_dofs())):
        raise RuntimeError(f"actuators {out} do not cover the plant's {plant.num_actuated_dofs()} inputs")
    return np.array(out, dtype=np.int64)


@dataclasses.dataclass
class YoubotPlant:
    """Handles of the simulated robot in a diagram under construction."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    model_instance: ModelInstanceIndex
    tip_body: RigidBody
    robot: RobotParams
    params: PlantParams
    state_map: StateMap
    actuation_index: NDArray[np.int64]
    friction: CoulombFrictionSystem
    accelerometer: AccelerometerHandles | None

    def to_paper(self, x: FloatArray, theta_ref: float | None = None) -> tuple[FloatArray, FloatArray]:
        """(q, q̇) of Eq. (23) from a plant state vector (see :class:`StateMap`)."""
        return self.state_map.to_paper(x, theta_ref)

    def from_paper(self, q: FloatArray, qdot: FloatArray, z: float | None = None) -> FloatArray:
        """Plant state for a paper (q, q̇), platform level at height z (default z_c)."""
        return self.state_map.from_paper(q, qdot, z)

    def actuation_from_controls(self, tau: FloatArray) -> FloatArray:
        """The plant's actuation input u for the paper's τ = [τ_φ₁, τ_φ₂, τ_q₁…τ_q₄]."""
        tau = np.asarray(tau, dtype=float)
        if tau.shape != (N_CONTROLS,):
            raise ValueError(f"tau must have shape ({N_CONTROLS},), got {tau.shape}")
        u = np.empty(N_CONTROLS)
        u[self.actuation_index] = tau
        return u

    def controls_from_actuation(self, u: FloatArray) -> FloatArray:
        return np.asarray(u, dtype=float)[self.actuation_index]

    def rest_springs(self, plant_context: Context, iterations: int = 8) -> FloatArray:
        """Set the elastic joints' deflections δ to their static equilibrium under gravity, k δ = τ_g(q),
        for the current motor angles (fixed-point iteration: the gravity stiffness is ≪ k).  Returns δ (4,).

        Starting a run undeflected would drop the arm onto its gears and ring the modes."""
        plant = self.plant
        springs = [plant.get_force_element(ForceElementIndex(i)) for i in range(plant.num_force_elements())]
        stiff = {
            s.joint().name(): s.GetStiffness(plant_context) for s in springs if isinstance(s, RevoluteSpring)
        }
        for _ in range(iterations):
            tau_g = np.asarray(plant.CalcGravityGeneralizedForces(plant_context))
            x = np.array(plant.GetPositions(plant_context))
            for name, iq in self.state_map.spring_q.items():
                x[iq] = tau_g[self.state_map.spring_v[name]] / stiff[name]
            plant.SetPositions(plant_context, arr(x))
        return self.state_map.deflections(np.asarray(plant.GetPositionsAndVelocities(plant_context)))

    def tip_position(self, plant_context: Context) -> FloatArray:
        """World position of the frame ``tip`` (the end-effector point of Eq. 24)."""
        tip = self.plant.GetFrameByName(TIP_FRAME)
        return np.asarray(tip.CalcPoseInWorld(plant_context).translation())


def add_ground(plant: MultibodyPlant, params: PlantParams) -> None:
    """A frictional ground: a 200 m × 200 m × 1 m box whose top face is z = 0.

    (A box rather than a HalfSpace only to avoid Drake's warning about
    half spaces and deformable contact; the contact is the same.)"""
    props = ProximityProperties()
    props.AddProperty("material", "coulomb_friction", CoulombFriction(params.wheel_mu, params.wheel_mu))
    props.AddProperty("material", "point_contact_stiffness", params.contact_stiffness)
    props.AddProperty("material", "relaxation_time", params.contact_relaxation_time)
    X_WG = RigidTransform(arr([0.0, 0.0, -GROUND_THICKNESS / 2]))
    ground = Box(GROUND_SIZE, GROUND_SIZE, GROUND_THICKNESS)
    plant.RegisterCollisionGeometry(plant.world_body(), X_WG, ground, "ground", props)
    plant.RegisterVisualGeometry(plant.world_body(), X_WG, ground, "ground", arr([0.8, 0.8, 0.75, 1.0]))


def add_youbot_plant(
    builder: DiagramBuilder,
    robot: RobotParams | None = None,
    params: PlantParams | None = None,
    *,
    accelerometer: bool = True,
) -> YoubotPlant:
    """Add the finalized simulated robot to ``builder`` and wire its friction (and sensor).

    The plant's ``actuation`` input stays free: feed it
    :meth:`YoubotPlant.actuation_from_controls` of τ.  Gravity −9.81 m/s² along z.
    """
    robot = robot if robot is not None else RobotParams()
    params = params if params is not None else PlantParams()
    config = MultibodyPlantConfig(
        time_step=params.time_step,
        discrete_contact_approximation="sap",
        contact_model="point",
    )
    plant, scene_graph = AddMultibodyPlant(config, builder)
    instance = Parser(plant).AddModelsFromString(render_sdf(robot, params), "sdf")[0]
    add_ground(plant, params)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -GRAVITY])
    plant.Finalize()
    state_map = StateMap(plant, robot.z_c)
    friction = CoulombFrictionSystem(
        plant.num_positions(),
        plant.num_velocities(),
        state_map.wheel_v_indices,
        robot,
        params.coulomb_smoothing_velocity,
        params.friction_scale,
    )
    builder.AddSystem(friction)
    friction.set_name("wheel_coulomb_friction")
    builder.Connect(plant.get_state_output_port(), friction.get_input_port(0))
    builder.Connect(friction.get_output_port(0), plant.get_applied_generalized_force_input_port())
    acc = add_tip_accelerometer(builder, plant, params) if accelerometer else None
    return YoubotPlant(
        plant=plant,
        scene_graph=scene_graph,
        model_instance=instance,
        tip_body=plant.GetBodyByName(TIP_BODY),
        robot=robot,
        params=params,
        state_map=state_map,
        actuation_index=actuation_permutation(plant),
        friction=friction,
        accelerometer=acc,
    )


def actuation_gain_matrix(yb: YoubotPlant) -> FloatArray:
    """The (6, 6) permutation P with u = P τ."""
    p = np.zeros((N_CONTROLS, N_CONTROLS))
    p[yb.actuation_index, np.arange(N_CONTROLS)] = 1.0
    return p


def build_plant_diagram(
    robot: RobotParams | None = None,
    params: PlantParams | None = None,
    *,
    accelerometer: bool = True,
    meshcat: Meshcat | None = None,
) -> tuple[Diagram, YoubotPlant]:
    """A finished Diagram of the simulated robot with input ``tau`` (paper order) and output ``state``.

    ``tau`` = [τ_φ₁, τ_φ₂, τ_q₁…τ_q₄] feeds the plant's actuation through the
    permutation :func:`actuation_gain_matrix`; ``state`` is the plant state
    (map it with :meth:`YoubotPlant.to_paper`).  Pass a ``pydrake.geometry.Meshcat``
    to visualize.
    """
    builder = DiagramBuilder()
    yb = add_youbot_plant(builder, robot, params, accelerometer=accelerometer)
    gain = builder.AddSystem(MatrixGain(arr(actuation_gain_matrix(yb))))
    gain.set_name("tau_to_actuation")
    builder.Connect(gain.get_output_port(), yb.plant.get_actuation_input_port())
    builder.ExportInput(gain.get_input_port(), "tau")
    builder.ExportOutput(yb.plant.get_state_output_port(), "state")
    if meshcat is not None:
        from etg_drake.plant.meshcat import add_meshcat_visualizer

        add_meshcat_visualizer(builder, yb.scene_graph, meshcat)
    return builder.Build(), yb
