"""An offline q(t) tracked by the experiment's joint-level loop, on the same plant (no generator blocks).

The tracking loop of the experiment (:class:`~etg_drake.systems.JointTracking`, docs/controller.md)
follows a reference x_r = [q_r; q̇_r]; here x_r is a precomputed trajectory instead of the TG's
reference model.  Its acceleration enters where TG's directions would, as [−q̈_r; 0], so that TS with
u ≡ 1 gives q̈ = q̈_r + N ν̈_fb and DM turns it into τ = Nᵀ(M q̈ + c) (Eq. 15): the offline
trajectory's own model torque plus the tracking feedback.

    OfflineReference ─► x_r(t), [−q̈_r(t); 0] ─► JointTracking (+ N ν̈_fb from x_r − x) ─► TS (u ≡ 1)
        ─► DM (Eq. 15) ─► ZOH ─► τ ─► plant

This is the fallback for the reference-as-a-pluggable-source seam of issue 12, built from the
existing blocks without editing :mod:`etg_drake.diagram` (docs/compare.md).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray
from pydrake.geometry import Meshcat
from pydrake.systems.framework import BasicVector, Context, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, MatrixGain, ZeroOrderHold

from etg_drake.coordinates import N_CONTROLS, N_Q
from etg_drake.diagram import BuiltDiagram, _add_plant_box
from etg_drake.plant.elastic_log import ElasticSignals
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.plant.youbot import actuation_gain_matrix
from etg_drake.scenario import Scenario
from etg_drake.systems import DynamicModel, JointTracking, RigidDynamics, StateProjection, TrajectoryScaling
from etg_drake.systems._ports import as_drake

FloatArray = NDArray[np.float64]


@dataclasses.dataclass
class SampledTrajectory:
    """q(t), q̇(t), q̈(t) sampled at times ``t`` (uniform), held at the last sample after the end."""

    t: FloatArray
    q: FloatArray
    qdot: FloatArray
    qddot: FloatArray

    def at(self, time: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(q, q̇, q̈) at ``time``: linear interpolation of the samples; at rest after the end."""
        t = self.t
        if time >= t[-1]:
            return self.q[-1], np.zeros(N_Q), np.zeros(N_Q)
        if time <= t[0]:
            return self.q[0], self.qdot[0], self.qddot[0]
        i = int(np.searchsorted(t, time, side="right")) - 1
        w = (time - t[i]) / (t[i + 1] - t[i])
        return (
            (1 - w) * self.q[i] + w * self.q[i + 1],
            (1 - w) * self.qdot[i] + w * self.qdot[i + 1],
            (1 - w) * self.qddot[i] + w * self.qddot[i + 1],
        )


class OfflineReference(LeafSystem):
    """Outputs ``state`` = x_r(t) (18) and ``directions`` = [−q̈_r(t); 0] (18) of a sampled trajectory."""

    def __init__(self, trajectory: SampledTrajectory) -> None:
        super().__init__()
        self._traj = trajectory
        self.DeclareVectorOutputPort("state", 2 * N_Q, self._calc_state)
        self.DeclareVectorOutputPort("directions", 2 * N_Q, self._calc_directions)

    def _calc_state(self, context: Context, output: BasicVector) -> None:
        q, qd, _ = self._traj.at(context.get_time())
        output.SetFromVector(as_drake(np.concatenate([q, qd])))

    def _calc_directions(self, context: Context, output: BasicVector) -> None:
        _, _, qdd = self._traj.at(context.get_time())
        output.SetFromVector(as_drake(np.concatenate([-qdd, np.zeros(N_Q)])))


def build_offline_diagram(
    scenario: Scenario, trajectory: SampledTrajectory, meshcat: Meshcat | None = None
) -> BuiltDiagram:
    """The plant of :func:`etg_drake.diagram.build_diagram`, driven by the tracking loop on ``trajectory``."""
    period = scenario.controller.period
    builder = DiagramBuilder()
    yb, plant_box = _add_plant_box(builder, scenario)
    rigid = RigidModel(scenario.robot, scenario.plant)

    def add(name: str, system: LeafSystem) -> LeafSystem:
        builder.AddSystem(system)
        system.set_name(name)
        return system

    proj = add("state_projection", StateProjection(yb.state_map, period))
    dyn = add("rigid_dynamics", RigidDynamics(rigid))
    ref = add("offline_reference", OfflineReference(trajectory))
    track = add("joint_tracking", JointTracking(scenario.controller.tracking, period))
    ts = add("TS", TrajectoryScaling())
    dm = add("DM", DynamicModel())
    one = add("u_identically_one", ConstantVectorSource(as_drake([1.0])))
    wiring = (
        (plant_box, "state", proj, "plant_state"),
        (proj, "state", dyn, "state"),
        (ref, "state", track, "reference"),
        (proj, "state", track, "state"),
        (dyn, "dynamics", track, "dynamics"),
        (ref, "directions", track, "directions"),
        (track, "directions", ts, "directions"),
        (dyn, "dynamics", dm, "dynamics"),
        (ts, "qddot", dm, "qddot"),
    )
    for src, out, dst, inp in wiring:
        builder.Connect(src.GetOutputPort(out), dst.GetInputPort(inp))
    builder.Connect(one.get_output_port(), ts.GetInputPort("u"))
    tau_hold = add("tau_hold", ZeroOrderHold(period, N_CONTROLS))
    u_hold = add("u_hold", ZeroOrderHold(period, 1))
    builder.Connect(dm.GetOutputPort("tau"), tau_hold.get_input_port())
    builder.Connect(one.get_output_port(), u_hold.get_input_port())
    to_actuation = add("tau_to_actuation", MatrixGain(as_drake(actuation_gain_matrix(yb))))
    builder.Connect(tau_hold.get_output_port(), to_actuation.get_input_port())
    builder.Connect(to_actuation.get_output_port(), plant_box.GetInputPort("actuation"))
    elastic = add("elastic_signals", ElasticSignals(yb.plant, yb.state_map))
    builder.Connect(plant_box.GetOutputPort("state"), elastic.GetInputPort("plant_state"))
    builder.Connect(plant_box.GetOutputPort("body_poses"), elastic.GetInputPort("body_poses"))
    sources = {
        "q": proj.GetOutputPort("q"),
        "qdot": proj.GetOutputPort("qdot"),
        "tau": tau_hold.get_output_port(),
        "u": u_hold.get_output_port(),
        "reference": ref.GetOutputPort("state"),
        "nu_ddot": track.GetOutputPort("nu_ddot"),
        "deflection": elastic.GetOutputPort("deflection"),
        "tip_true": elastic.GetOutputPort("tip"),
    }
    loggers = {name: LogVectorOutput(port, builder, period) for name, port in sources.items()}
    for name, log in loggers.items():
        log.set_name(f"log_{name}")
    assert yb.accelerometer is not None
    loggers["accel"] = yb.accelerometer.logger
    if meshcat is not None:
        from etg_drake.plant.meshcat import add_meshcat_visualizer

        add_meshcat_visualizer(builder, plant_box.GetOutputPort("query"), meshcat)
    diagram = builder.Build()
    diagram.set_name("etg_drake_offline")
    blocks: dict[str, LeafSystem] = {
        "projection": proj, "dynamics": dyn, "offline_reference": ref, "tracking": track, "ts": ts, "dm": dm,
    }  # fmt: skip
    return BuiltDiagram(diagram, scenario, yb, blocks, loggers, rigid)
