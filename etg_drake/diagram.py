"""The one place that builds the controller-and-plant diagram of Figs. 1–2 from a scenario.

    plant state ─► StateProjection ─► [q; q̇] ─► ErrorBlock (Eq. 10) ─► TG (Eq. 12)
                                        └──► RigidDynamics (M, c, N, B)
    tg:   TG.q̈' ───────────────────────────────────────────► DM (Eq. 15) ─► ZOH ─► τ ─► plant
    etg:  TG ─► DP (Eq. 18) ─► VCC (Eqs. 19–22) ─► TS (Eq. 17) ─► DM ─► ZOH ─► τ ─► plant
    etg_timewarp (not in the paper): e's terms ─► WarpDirections ─► DP ─► VCC (σ, β) ─► TS ─► DM …,
          with a LookAhead (prediction from the state, σ cap and β_des) into VCC; on the online
          reference WarpFeedback adds JointTracking's N ν̈_fb between WarpDirections and DP / TS,
          and a second TS (without the feedback) drives the reference model

What the generator closes on is the reference seam (:func:`add_reference`, one builder per
variant of the scenario's ``reference``, etg_drake/reference.py).  The paper's loop is
``StateFeedback`` (above).  With ``OnlineReference`` (not in the paper; what
``controller.tracking.enabled`` selects) the generator reads a reference model instead of the
plant, and a tracking PID makes the robot follow it:

    ReferenceModel x_r ─► ErrorBlock ─► TG ─► JointTracking (+ N ν̈_fb from x_r − x) ─► DP / TS ─► DM
          ▲───────────────── q̈ of Eq. (17) at x_r (TG's directions, u) ◄──┘

With ``TrajectoryReference`` an offline q(t) replaces the generator:

    TrajectoryReferenceSource [q; q̇](t), [−q̈(t); 0] ─► JointTracking ─► TS (u ≡ 1) ─► DM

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
from pydrake.systems.framework import Context, Diagram, DiagramBuilder, LeafSystem, OutputPort
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LogVectorOutput,
    MatrixGain,
    VectorLogSink,
    ZeroOrderHold,
)

from etg_drake.coordinates import N_CONTROLS, N_Q
from etg_drake.plant.elastic_log import ElasticSignals
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.plant.youbot import YoubotPlant, actuation_gain_matrix, add_youbot_plant
from etg_drake.reference import OnlineReference, ReferenceSource, StateFeedback, TrajectoryReference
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
    TrajectoryReferenceSource,
    TrajectoryScaling,
    VirtualControlCalculator,
)
from etg_drake.systems._ports import as_drake
from etg_drake.systems.time_warp import (
    LookAhead,
    WarpControl,
    WarpDirections,
    WarpFeedback,
    WarpParameters,
    WarpScaling,
)

LOGGED = ("q", "qdot", "tau", "u", "error", "accel", "deflection", "tip_true")
"""Signals logged by :func:`build_diagram` (see ``BuiltDiagram.loggers``; ``error`` only where a
generator is built); with a tracking reference also
``reference`` (x_r, 18) and ``nu_ddot`` (the feedback acceleration, 6).  ``deflection`` is the
gears' δ (4), ``tip_true`` the link-side tip (3), next to the encoder-side k(q) of ``q``."""


SOURCES = ("state", "plant_state")
"""Loggers whose samples only feed ``BuiltDiagram.derived`` (not part of the run's log)."""


@dataclasses.dataclass(frozen=True)
class DerivedLog:
    """A logged signal computed after the run from the samples of the logger ``source``, at its sample
    times: the same function of the same sampled state as a block the logger would read, without a
    Python callback per step."""

    source: str
    rows: Callable[[np.ndarray], np.ndarray]
    """(N, dim of the source) → (N, dim of the signal)."""


@dataclasses.dataclass
class BuiltDiagram:
    """The diagram and the handles a caller needs to run and read it."""

    diagram: Diagram
    scenario: Scenario
    youbot: YoubotPlant
    blocks: dict[str, LeafSystem]
    """The controller's blocks by their Fig. 1–2 names: projection, error, tg, dynamics, dp, vcc, ts, dm
    (reference, tracking with a tracking reference; no error, tg, dp, vcc with ``TrajectoryReference``)."""
    loggers: dict[str, VectorLogSink]
    """One logger per sampled signal: each entry of :data:`LOGGED` not in ``derived``, and the
    sources of ``derived`` (``state``: the held [q; q̇]; ``plant_state``)."""
    rigid_model: RigidModel
    derived: dict[str, DerivedLog] = dataclasses.field(default_factory=dict)
    """The entries of :data:`LOGGED` computed after the run from a logger's samples."""
    generator_state: OutputPort | None = None
    """The [q; q̇] the generator reads, held (the robot's, sampled at the last step) or discrete (the
    reference model's, for the next step): where the run checks cond(E); None without a generator."""

    def start_reference(self, context: Context, x: np.ndarray) -> None:
        """Start a reference that has state (the reference model) at [q; q̇] = ``x``, where the robot rests."""
        ref = self.blocks.get("reference")
        if isinstance(ref, ReferenceModel):
            ref.GetMyMutableContextFromRoot(context).SetDiscreteState(as_drake(x))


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


def _add_time_warp(parts: _Parts, state: OutputPort, nu_ddot: OutputPort | None = None) -> OutputPort:
    """The blocks of ``etg_timewarp`` (docs/controller.md, "The time-warped generator") on ``state``
    (the generator's [q; q̇]: the robot's, or the reference model's x_r with JointTracking's
    ``nu_ddot`` added to the unscaled directions by WarpFeedback); returns u."""
    add, blocks, scenario = parts.add, parts.blocks, parts.scenario
    robot, ctrl, target = scenario.robot, scenario.controller, scenario.target_array
    paper_damping = ctrl.time_warp.paper_damping
    dirs = add("TW_directions", WarpDirections(target, robot, ctrl))
    dp = add("DP", WarpParameters(paper_damping))
    vcc = add("VCC", WarpControl(ctrl))
    look = add("look_ahead", LookAhead(target, robot, ctrl, parts.rigid))
    ts = add("TS", WarpScaling(paper_damping))
    err, dyn = blocks["error"], blocks["dynamics"]
    blocks.update(warp_directions=dirs, dp=dp, vcc=vcc, lookahead=look, ts=ts)
    shifted = dirs
    if nu_ddot is not None:
        shifted = blocks["warp_feedback"] = add("TW_feedback", WarpFeedback())
        parts.builder.Connect(nu_ddot, shifted.GetInputPort("nu_ddot"))
        for src, out, inp in ((dirs, "directions", "directions"), (dyn, "dynamics", "dynamics")):
            parts.builder.Connect(src.GetOutputPort(out), shifted.GetInputPort(inp))
    wiring = (  # (from block, its output port, to block, its input port)
        (err, "terms", dirs, "terms"),
        (shifted, "directions", dp, "directions"),
        (dyn, "dynamics", dp, "dynamics"),
        (dp, "coef", vcc, "coef"),
        (err, "e", vcc, "e"),
        (look, "bound", vcc, "bound"),
        (vcc, "warp", look, "warp"),
        (shifted, "directions", ts, "directions"),
        (vcc, "warp", ts, "warp"),
    )
    for src, out, dst, inp in wiring:
        parts.builder.Connect(src.GetOutputPort(out), dst.GetInputPort(inp))
    for dst in (dp, look, ts):
        parts.builder.Connect(state, dst.GetInputPort("state"))
    parts.logged["warp"] = vcc.GetOutputPort("warp_held")
    return vcc.GetOutputPort("u")


@dataclasses.dataclass
class _Parts:
    """What the reference seam's builders wire into: the builder and the blocks every variant shares."""

    builder: DiagramBuilder
    add: Callable[[str, LeafSystem], LeafSystem]
    blocks: dict[str, LeafSystem]
    scenario: Scenario
    rigid: RigidModel
    logged: dict[str, OutputPort] = dataclasses.field(default_factory=dict)
    """The signals a variant adds to the loggers (error, reference, nu_ddot, warp), by log name."""
    generator_state: OutputPort | None = None
    """See ``BuiltDiagram.generator_state``."""

    def port(self, block: str, name: str) -> OutputPort:
        return self.blocks[block].GetOutputPort(name)

    def connect(self, src: OutputPort, block: str, name: str) -> None:
        self.builder.Connect(src, self.blocks[block].GetInputPort(name))


def _add_generator(parts: _Parts, state: OutputPort) -> OutputPort:
    """The error block and TG on ``state`` (the robot's or the reference's [q; q̇]); returns directions."""
    sc = parts.scenario
    robot = state is parts.port("projection", "state")
    err = parts.add("error_e", ErrorBlock(sc.target_array, sc.robot, sc.controller, hold=robot))
    tg = parts.add("TG", TrajectoryGenerator(sc.target_array, sc.robot, sc.controller))
    parts.blocks.update(error=err, tg=tg)
    parts.generator_state = parts.port("projection", "state_held") if robot else state
    parts.builder.Connect(state, err.GetInputPort("state"))
    parts.builder.Connect(err.GetOutputPort("terms"), tg.GetInputPort("terms"))
    # e beside the logged q: the robot's is held like q (StateProjection); a reference model's
    # state is discrete, so its e at the logger's instant is this step's, already computed
    parts.logged["error"] = err.GetOutputPort("e_held" if robot else "e")
    return tg.GetOutputPort("directions")


def _add_virtual_control(parts: _Parts, directions: OutputPort) -> OutputPort:
    """u: DP and VCC (Eqs. 18–22) reading ``directions`` for the ETG, u ≡ 1 for the TG; returns u."""
    if parts.scenario.generator != "etg":
        return parts.add("u_identically_one", ConstantVectorSource(as_drake([1.0]))).get_output_port()
    dp = parts.add("DP", DynamicParameters())
    vcc = parts.add("VCC", VirtualControlCalculator(parts.scenario.controller))
    parts.blocks.update(dp=dp, vcc=vcc)
    parts.builder.Connect(directions, dp.GetInputPort("directions"))
    parts.connect(parts.port("dynamics", "dynamics"), "dp", "dynamics")
    parts.builder.Connect(dp.GetOutputPort("ab"), vcc.GetInputPort("ab"))
    parts.connect(parts.port("error", "e"), "vcc", "e")
    return vcc.GetOutputPort("u")


def _add_scaling(parts: _Parts, directions: OutputPort, u: OutputPort) -> None:
    """TS (Eq. 17) from ``directions`` and u into DM."""
    ts = parts.add("TS", TrajectoryScaling())
    parts.blocks["ts"] = ts
    parts.builder.Connect(directions, ts.GetInputPort("directions"))
    parts.builder.Connect(u, ts.GetInputPort("u"))
    parts.connect(ts.GetOutputPort("qddot"), "dm", "qddot")


def _add_joint_tracking(parts: _Parts, reference: OutputPort) -> LeafSystem:
    """The joint-level loop (JointTracking) on ``reference`` (x_r, 18) and the robot's state."""
    ctrl = parts.scenario.controller
    track = parts.add("joint_tracking", JointTracking(ctrl.tracking, ctrl.period))
    parts.blocks["tracking"] = track
    parts.builder.Connect(reference, track.GetInputPort("reference"))
    parts.connect(parts.port("projection", "state"), "tracking", "state")
    parts.connect(parts.port("dynamics", "dynamics"), "tracking", "dynamics")
    return track


def _add_tracking(parts: _Parts, reference: OutputPort, directions: OutputPort) -> OutputPort:
    """The joint-level loop on ``reference`` (x_r, 18) shifting ``directions``; returns the shifted ones."""
    track = _add_joint_tracking(parts, reference)
    parts.builder.Connect(directions, track.GetInputPort("directions"))
    parts.logged["reference"] = reference
    parts.logged["nu_ddot"] = track.GetOutputPort("nu_ddot_held")
    return track.GetOutputPort("directions")


def _close_on_robot(source: StateFeedback, parts: _Parts) -> OutputPort:
    """The paper's loop: the generator on the robot's state (Figs. 1–2); returns u."""
    robot_state = parts.port("projection", "state")
    directions = _add_generator(parts, robot_state)
    if parts.scenario.generator == "etg_timewarp":
        u = _add_time_warp(parts, robot_state)
        parts.connect(parts.port("ts", "qddot"), "dm", "qddot")
        return u
    u = _add_virtual_control(parts, directions)
    if parts.scenario.generator == "etg":
        _add_scaling(parts, directions, u)
    else:
        parts.connect(parts.port("tg", "qddot"), "dm", "qddot")
    return u


def _track_reference_model(source: OnlineReference, parts: _Parts) -> OutputPort:
    """The generator on a reference model x_r, which the robot tracks; returns u."""
    sc = parts.scenario
    x_init = np.concatenate([sc.q0_array, np.zeros(len(sc.q0))])
    ref = parts.add("reference_model", ReferenceModel(x_init, sc.controller.period))
    parts.blocks["reference"] = ref
    raw = _add_generator(parts, ref.GetOutputPort("state"))
    if sc.generator == "etg_timewarp":
        return _warp_reference_model(parts, ref)
    directions = _add_tracking(parts, ref.GetOutputPort("state"), raw)
    u = _add_virtual_control(parts, directions)
    _add_scaling(parts, directions, u)
    parts.builder.Connect(raw, ref.GetInputPort("directions"))
    parts.builder.Connect(u, ref.GetInputPort("u"))
    return u


def _warp_reference_model(parts: _Parts, ref: LeafSystem) -> OutputPort:
    """``etg_timewarp`` on the reference model: the warp blocks on x_r, JointTracking's N ν̈_fb in the
    unscaled directions (WarpFeedback), and x_r integrating the warped q̈ at x_r without the feedback
    (a second TS; JointTracking's ``directions`` input is not used, so it is left unconnected); returns u."""
    x_r = ref.GetOutputPort("state")
    track = _add_joint_tracking(parts, x_r)
    u = _add_time_warp(parts, x_r, track.GetOutputPort("nu_ddot"))
    parts.connect(parts.port("ts", "qddot"), "dm", "qddot")
    ts_ref = parts.add("TS_reference", WarpScaling(parts.scenario.controller.time_warp.paper_damping))
    parts.blocks["ts_reference"] = ts_ref
    parts.builder.Connect(parts.port("warp_directions", "directions"), ts_ref.GetInputPort("directions"))
    parts.builder.Connect(x_r, ts_ref.GetInputPort("state"))
    parts.builder.Connect(parts.port("vcc", "warp"), ts_ref.GetInputPort("warp"))
    parts.builder.Connect(ts_ref.GetOutputPort("reference_directions"), ref.GetInputPort("directions"))
    parts.builder.Connect(u, ref.GetInputPort("u"))  # multiplies the zero half: any u would do
    return u


def _track_trajectory(source: TrajectoryReference, parts: _Parts) -> OutputPort:
    """An offline q(t) tracked by the joint-level loop, q̈(t) the feed-forward; no generator; returns u ≡ 1."""
    ref = parts.add("reference_trajectory", TrajectoryReferenceSource(source.load()))
    parts.blocks["reference"] = ref
    directions = _add_tracking(parts, ref.GetOutputPort("state"), ref.GetOutputPort("directions"))
    u = parts.add("u_identically_one", ConstantVectorSource(as_drake([1.0]))).get_output_port()
    _add_scaling(parts, directions, u)
    return u


def add_reference(source: ReferenceSource, parts: _Parts) -> OutputPort:
    """The reference seam: build the scenario's variant (etg_drake.reference) into ``parts``; returns u.

    Each variant wires what drives DM's ``qddot`` and returns the port of u (what ``u_hold`` logs).
    """
    if isinstance(source, StateFeedback):
        return _close_on_robot(source, parts)
    if isinstance(source, OnlineReference):
        return _track_reference_model(source, parts)
    if isinstance(source, TrajectoryReference):
        return _track_trajectory(source, parts)
    raise TypeError(f"unknown reference variant {type(source).__name__}")


def build_diagram(scenario: Scenario, meshcat: Meshcat | None = None) -> BuiltDiagram:
    """The closed loop of the scenario's generator on the simulated youBot, with loggers (and Meshcat)."""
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
    dm = add("DM", DynamicModel())
    blocks: dict[str, LeafSystem] = {"projection": proj, "dynamics": dyn, "dm": dm}
    builder.Connect(plant_box.GetOutputPort("state"), proj.GetInputPort("plant_state"))
    builder.Connect(proj.GetOutputPort("state"), dyn.GetInputPort("state"))
    builder.Connect(dyn.GetOutputPort("dynamics"), dm.GetInputPort("dynamics"))
    parts = _Parts(builder, add, blocks, scenario, rigid)
    u_port = add_reference(scenario.reference_source, parts)

    tau_hold = add("tau_hold", ZeroOrderHold(period, N_CONTROLS))
    u_hold = add("u_hold", ZeroOrderHold(period, 1))
    builder.Connect(dm.GetOutputPort("tau"), tau_hold.get_input_port())
    builder.Connect(u_port, u_hold.get_input_port())
    to_actuation = add("tau_to_actuation", MatrixGain(as_drake(actuation_gain_matrix(yb))))
    builder.Connect(tau_hold.get_output_port(), to_actuation.get_input_port())
    builder.Connect(to_actuation.get_output_port(), plant_box.GetInputPort("actuation"))

    loggers = {
        "state": LogVectorOutput(proj.GetOutputPort("state_held"), builder, period),
        "tau": LogVectorOutput(tau_hold.get_output_port(), builder, period),
        "u": LogVectorOutput(u_hold.get_output_port(), builder, period),
    }
    for name in ("error", "warp", "reference", "nu_ddot"):  # the order of the logs before the seam
        if name in parts.logged:
            loggers[name] = LogVectorOutput(parts.logged[name], builder, period)
    loggers["plant_state"] = LogVectorOutput(plant_box.GetOutputPort("state"), builder, period)
    elastic = ElasticSignals(yb.plant, yb.state_map)
    derived = {
        "q": DerivedLog("state", lambda x: x[:, :N_Q].copy()),
        "qdot": DerivedLog("state", lambda x: x[:, N_Q:].copy()),
        "deflection": DerivedLog("plant_state", elastic.deflection),
        "tip_true": DerivedLog("plant_state", elastic.tip),
    }
    for name, log in loggers.items():
        log.set_name(f"log_{name}")
    assert yb.accelerometer is not None
    loggers["accel"] = yb.accelerometer.logger  # inside the plant's box; FindLog takes the root context

    if meshcat is not None:
        from etg_drake.plant.meshcat import add_meshcat_visualizer

        add_meshcat_visualizer(builder, plant_box.GetOutputPort("query"), meshcat)
    diagram = builder.Build()
    diagram.set_name(f"etg_drake_{scenario.generator}")
    return BuiltDiagram(diagram, scenario, yb, blocks, loggers, rigid, derived, parts.generator_state)
