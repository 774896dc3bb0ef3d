"""The one place that builds the controller-and-plant diagram of Figs. 1–2 from a scenario.

    plant state ─► StateProjection ─► [q; q̇] ─► ErrorBlock (Eq. 10) ─► TG (Eq. 12)
                                        └──► RigidDynamics (M, c, N, B)
    tg:   TG.q̈' ───────────────────────────────────────────► DM (Eq. 15) ─► ZOH ─► τ ─► plant
    etg:  TG ─► DP (Eq. 18) ─► VCC (Eqs. 19–22) ─► TS (Eq. 17) ─► DM ─► ZOH ─► τ ─► plant
    etg_timewarp (not in the paper): e's terms ─► WarpDirections ─► DP ─► VCC (σ, β) ─► TS ─► DM …,
          with a LookAhead (prediction from the state, σ cap and β_des) into VCC

With ``controller.tracking.enabled`` (not in the paper) the generator reads a
reference model instead of the plant, and a tracking PID makes the robot follow it:

    ReferenceModel x_r ─► ErrorBlock ─► TG ─► JointTracking (+ N ν̈_fb from x_r − x) ─► DP / TS ─► DM
          ▲───────────────── q̈ of Eq. (17) at x_r (TG's directions, u) ◄──┘

The controller blocks are direct-feedthrough functions of the sampled plant
state; the zero-order holds sample the chain every ``controller.period`` and
hold τ (and u) in between, like the youBot's EtherCAT loop.  The plant
therefore applies at step k the τ computed from the state of step k − 1.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem, OutputPort
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LogVectorOutput,
    MatrixGain,
    VectorLogSink,
    ZeroOrderHold,
)

from etg_drake.coordinates import N_CONTROLS
from etg_drake.plant.elastic_log import ElasticSignals
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.plant.youbot import YoubotPlant, actuation_gain_matrix, add_youbot_plant
from etg_drake.scenario import Scenario
from etg_drake.systems import (
    DynamicModel,
    DynamicParameters,
    ErrorBlock,
    JointTracking,
    ReferenceModel,
    RigidDynamics,
    StateProjection,
    TrajectoryGenerator,
    TrajectoryScaling,
    VirtualControlCalculator,
)
from etg_drake.systems._ports import as_drake
from etg_drake.systems.time_warp import LookAhead, WarpControl, WarpDirections, WarpParameters, WarpScaling

LOGGED = ("q", "qdot", "tau", "u", "error", "accel", "deflection", "tip_true")
"""Signals logged by :func:`build_diagram` (see ``BuiltDiagram.loggers``); with tracking also
``reference`` (x_r, 18) and ``nu_ddot`` (the feedback acceleration, 6).  ``deflection`` is the
gears' δ (4), ``tip_true`` the link-side tip (3), next to the encoder-side k(q) of ``q``."""


@dataclasses.dataclass
class BuiltDiagram:
    """The diagram and the handles a caller needs to run and read it."""

    diagram: Diagram
    scenario: Scenario
    youbot: YoubotPlant
    blocks: dict[str, LeafSystem]
    """The controller's blocks by their Fig. 1–2 names: projection, error, tg, dynamics, dp, vcc, ts, dm
    (and reference, tracking when tracking is enabled)."""
    loggers: dict[str, VectorLogSink]
    """One logger per entry of :data:`LOGGED`."""
    rigid_model: RigidModel


PLANT_BOX = "youBot"
"""Name of the sub-diagram that holds the simulated robot (plant, scene graph, wheel friction,
tip accelerometer and its logger): the "mobile manipulator" of Fig. 1, one box when drawn."""


def _add_plant_box(builder: DiagramBuilder, scenario: Scenario) -> tuple[YoubotPlant, Diagram]:
    """The simulated youBot as one sub-diagram: actuation → state, tip_acceleration, query, body_poses."""
    inner = DiagramBuilder()
    yb = add_youbot_plant(inner, scenario.robot, scenario.plant, accelerometer=True)
    assert yb.accelerometer is not None
    inner.ExportInput(yb.plant.get_actuation_input_port(), "actuation")
    inner.ExportOutput(yb.plant.get_state_output_port(), "state")
    inner.ExportOutput(yb.accelerometer.output, "tip_acceleration")
    inner.ExportOutput(yb.scene_graph.get_query_output_port(), "query")
    inner.ExportOutput(yb.plant.get_body_poses_output_port(), "body_poses")
    box = inner.Build()
    box.set_name(PLANT_BOX)
    builder.AddSystem(box)
    return yb, box


def _add_time_warp(
    builder: DiagramBuilder,
    add: Callable[[str, LeafSystem], LeafSystem],
    blocks: dict[str, LeafSystem],
    scenario: Scenario,
    rigid: RigidModel,
) -> OutputPort:
    """The blocks of ``etg_timewarp`` (docs/controller.md, "The time-warped generator"); returns u."""
    robot, ctrl, target = scenario.robot, scenario.controller, scenario.target_array
    paper_damping = ctrl.time_warp.paper_damping
    dirs = add("TW_directions", WarpDirections(target, robot, ctrl))
    dp = add("DP", WarpParameters(paper_damping))
    vcc = add("VCC", WarpControl(ctrl))
    look = add("look_ahead", LookAhead(target, robot, ctrl, rigid))
    ts = add("TS", WarpScaling(paper_damping))
    proj, err, dyn = blocks["projection"], blocks["error"], blocks["dynamics"]
    blocks.update(warp_directions=dirs, dp=dp, vcc=vcc, lookahead=look, ts=ts)
    wiring = (  # (from block, its output port, to block, its input port)
        (err, "terms", dirs, "terms"),
        (dirs, "directions", dp, "directions"),
        (dyn, "dynamics", dp, "dynamics"),
        (proj, "state", dp, "state"),
        (dp, "coef", vcc, "coef"),
        (err, "e", vcc, "e"),
        (look, "bound", vcc, "bound"),
        (proj, "state", look, "state"),
        (vcc, "warp", look, "warp"),
        (dirs, "directions", ts, "directions"),
        (proj, "state", ts, "state"),
        (vcc, "warp", ts, "warp"),
    )
    for src, out, dst, inp in wiring:
        builder.Connect(src.GetOutputPort(out), dst.GetInputPort(inp))
    return vcc.GetOutputPort("u")


def build_diagram(scenario: Scenario, meshcat: Meshcat | None = None) -> BuiltDiagram:
    """The closed loop of the scenario's generator on the simulated youBot, with loggers (and Meshcat)."""
    period = scenario.controller.period
    target = scenario.target_array
    robot, ctrl = scenario.robot, scenario.controller
    builder = DiagramBuilder()
    yb, plant_box = _add_plant_box(builder, scenario)
    rigid = RigidModel(robot, scenario.plant)

    def add(name: str, system: LeafSystem) -> LeafSystem:
        builder.AddSystem(system)
        system.set_name(name)
        return system

    proj = add("state_projection", StateProjection(yb.state_map, period))
    err = add("error_e", ErrorBlock(target, robot, ctrl))
    tg = add("TG", TrajectoryGenerator(target, robot, ctrl))
    dyn = add("rigid_dynamics", RigidDynamics(rigid))
    dm = add("DM", DynamicModel())
    blocks: dict[str, LeafSystem] = {"projection": proj, "error": err, "tg": tg, "dynamics": dyn, "dm": dm}
    builder.Connect(plant_box.GetOutputPort("state"), proj.GetInputPort("plant_state"))
    builder.Connect(proj.GetOutputPort("state"), dyn.GetInputPort("state"))
    builder.Connect(err.GetOutputPort("terms"), tg.GetInputPort("terms"))
    builder.Connect(dyn.GetOutputPort("dynamics"), dm.GetInputPort("dynamics"))
    tracking = ctrl.tracking.enabled
    directions = tg.GetOutputPort("directions")  # what DP and TS scale
    if tracking:
        x_init = np.concatenate([scenario.q0_array, np.zeros(len(scenario.q0))])
        ref = add("reference_model", ReferenceModel(x_init, period))
        track = add("joint_tracking", JointTracking(ctrl.tracking, period))
        blocks.update(reference=ref, tracking=track)
        builder.Connect(ref.GetOutputPort("state"), err.GetInputPort("state"))
        builder.Connect(tg.GetOutputPort("directions"), ref.GetInputPort("directions"))
        builder.Connect(ref.GetOutputPort("state"), track.GetInputPort("reference"))
        builder.Connect(proj.GetOutputPort("state"), track.GetInputPort("state"))
        builder.Connect(dyn.GetOutputPort("dynamics"), track.GetInputPort("dynamics"))
        builder.Connect(tg.GetOutputPort("directions"), track.GetInputPort("directions"))
        directions = track.GetOutputPort("directions")
    else:
        builder.Connect(proj.GetOutputPort("state"), err.GetInputPort("state"))

    if scenario.generator == "etg_timewarp":
        u_port = _add_time_warp(builder, add, blocks, scenario, rigid)
    elif scenario.generator == "etg":
        dp = add("DP", DynamicParameters())
        vcc = add("VCC", VirtualControlCalculator(ctrl))
        blocks.update(dp=dp, vcc=vcc)
        builder.Connect(directions, dp.GetInputPort("directions"))
        builder.Connect(dyn.GetOutputPort("dynamics"), dp.GetInputPort("dynamics"))
        builder.Connect(dp.GetOutputPort("ab"), vcc.GetInputPort("ab"))
        builder.Connect(err.GetOutputPort("e"), vcc.GetInputPort("e"))
        u_port = vcc.GetOutputPort("u")
    else:
        u_port = add("u_identically_one", ConstantVectorSource(as_drake([1.0]))).get_output_port()
    if scenario.generator == "etg_timewarp":
        builder.Connect(blocks["ts"].GetOutputPort("qddot"), dm.GetInputPort("qddot"))
    elif scenario.generator == "etg" or tracking:
        ts = add("TS", TrajectoryScaling())
        blocks["ts"] = ts
        builder.Connect(directions, ts.GetInputPort("directions"))
        builder.Connect(u_port, ts.GetInputPort("u"))
        builder.Connect(ts.GetOutputPort("qddot"), dm.GetInputPort("qddot"))
    else:
        builder.Connect(tg.GetOutputPort("qddot"), dm.GetInputPort("qddot"))
    if tracking:
        builder.Connect(u_port, ref.GetInputPort("u"))

    tau_hold = add("tau_hold", ZeroOrderHold(period, N_CONTROLS))
    u_hold = add("u_hold", ZeroOrderHold(period, 1))
    builder.Connect(dm.GetOutputPort("tau"), tau_hold.get_input_port())
    builder.Connect(u_port, u_hold.get_input_port())
    to_actuation = add("tau_to_actuation", MatrixGain(as_drake(actuation_gain_matrix(yb))))
    builder.Connect(tau_hold.get_output_port(), to_actuation.get_input_port())
    builder.Connect(to_actuation.get_output_port(), plant_box.GetInputPort("actuation"))

    loggers = {
        "q": LogVectorOutput(proj.GetOutputPort("q"), builder, period),
        "qdot": LogVectorOutput(proj.GetOutputPort("qdot"), builder, period),
        "tau": LogVectorOutput(tau_hold.get_output_port(), builder, period),
        "u": LogVectorOutput(u_hold.get_output_port(), builder, period),
        "error": LogVectorOutput(err.GetOutputPort("e"), builder, period),
    }
    if "lookahead" in blocks:
        loggers["warp"] = LogVectorOutput(blocks["vcc"].GetOutputPort("warp"), builder, period)
    if tracking:
        loggers["reference"] = LogVectorOutput(ref.GetOutputPort("state"), builder, period)
        loggers["nu_ddot"] = LogVectorOutput(track.GetOutputPort("nu_ddot"), builder, period)
    elastic = add("elastic_signals", ElasticSignals(yb.plant, yb.state_map))
    builder.Connect(plant_box.GetOutputPort("state"), elastic.GetInputPort("plant_state"))
    builder.Connect(plant_box.GetOutputPort("body_poses"), elastic.GetInputPort("body_poses"))
    loggers["deflection"] = LogVectorOutput(elastic.GetOutputPort("deflection"), builder, period)
    loggers["tip_true"] = LogVectorOutput(elastic.GetOutputPort("tip"), builder, period)
    for name, log in loggers.items():
        log.set_name(f"log_{name}")
    assert yb.accelerometer is not None
    loggers["accel"] = yb.accelerometer.logger  # inside the plant's box; FindLog takes the root context

    if meshcat is not None:
        from etg_drake.plant.meshcat import add_meshcat_visualizer

        add_meshcat_visualizer(builder, plant_box.GetOutputPort("query"), meshcat)
    diagram = builder.Build()
    diagram.set_name(f"etg_drake_{scenario.generator}")
    return BuiltDiagram(diagram, scenario, yb, blocks, loggers, rigid)
