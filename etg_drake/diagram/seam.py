"""The reference seam of the diagram: what the generator closes on, one builder per variant.

:func:`add_reference` dispatches the scenario's ``reference`` (etg_drake/reference.py) to the
builder of its variant; each wires the generator's blocks (error block, TG, DP, VCC, TS, or the
``etg_timewarp`` blocks, and the tracking loop where there is one) into :class:`Parts` and
returns the port of u.  The picture of each variant is in :mod:`etg_drake.diagram`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
from pydrake.systems.framework import DiagramBuilder, LeafSystem, OutputPort
from pydrake.systems.primitives import ConstantVectorSource, ZeroOrderHold

from etg_drake.plant.rigid_model import RigidModel
from etg_drake.reference import OnlineReference, ReferenceSource, StateFeedback, TrajectoryReference
from etg_drake.scenario import Scenario
from etg_drake.systems import (
    DynamicParameters,
    ErrorBlock,
    JointTracking,
    ReferenceModel,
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


@dataclasses.dataclass
class Parts:
    """What the reference seam's builders wire into: the builder and the blocks every variant shares."""

    builder: DiagramBuilder
    add: Callable[[str, LeafSystem], LeafSystem]
    blocks: dict[str, LeafSystem]
    scenario: Scenario
    rigid: RigidModel
    state_held: OutputPort | None = None
    """The robot's [q; q̇] of the last controller step (the ``state_hold`` of the projection, the
    first of :attr:`holds`)."""
    logged: dict[str, OutputPort] = dataclasses.field(default_factory=dict)
    """The signals a variant adds to the loggers (error, reference, feedback, warp), by log name."""
    generator_state: OutputPort | None = None
    """See ``BuiltDiagram.generator_state``."""
    holds: list[ZeroOrderHold] = dataclasses.field(default_factory=list)
    """See ``BuiltDiagram.holds``: :meth:`hold` appends to it, the one way the diagram adds a hold."""

    def port(self, block: str, name: str) -> OutputPort:
        return self.blocks[block].GetOutputPort(name)

    def connect(self, src: OutputPort, block: str, name: str) -> None:
        self.builder.Connect(src, self.blocks[block].GetInputPort(name))

    def hold(self, name: str, src: OutputPort) -> OutputPort:
        """``src`` sampled every controller period by a C++ ``ZeroOrderHold`` (for a logger: it reads
        the step's value, held, instead of re-evaluating ``src`` after the step's update)."""
        zoh = ZeroOrderHold(self.scenario.controller.period, src.size())
        self.add(name, zoh)
        self.builder.Connect(src, zoh.get_input_port())
        self.holds.append(zoh)
        return zoh.get_output_port()


def _add_time_warp(parts: Parts, state: OutputPort, nu_ddot: OutputPort | None = None) -> OutputPort:
    """The blocks of ``etg_timewarp`` (docs/controller.md, "The time-warped generator") on ``state``
    (the generator's [q; q̇]: the robot's, or the reference model's x_r with JointTracking's
    ``nu_ddot`` added to the unscaled directions by WarpFeedback); returns u."""
    add, blocks, scenario = parts.add, parts.blocks, parts.scenario
    robot, ctrl, target = scenario.robot, scenario.controller, scenario.target_array
    paper_damping = ctrl.time_warp.paper_damping
    dirs = add("TW_directions", WarpDirections())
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
    parts.logged["warp"] = parts.hold("warp_hold", vcc.GetOutputPort("warp"))
    return vcc.GetOutputPort("u")


def _add_generator(parts: Parts, state: OutputPort) -> OutputPort:
    """The error block and TG on ``state`` (the robot's or the reference's [q; q̇]); returns directions."""
    sc = parts.scenario
    robot = state is parts.port("projection", "state")
    err = parts.add("error_e", ErrorBlock(sc.target_array, sc.robot, sc.controller))
    tg = parts.add("TG", TrajectoryGenerator())
    parts.blocks.update(error=err, tg=tg)
    parts.generator_state = parts.state_held if robot else state
    parts.builder.Connect(state, err.GetInputPort("state"))
    parts.builder.Connect(err.GetOutputPort("terms"), tg.GetInputPort("terms"))
    # e beside the logged q: the robot's is held like q; on a reference model's discrete state
    # the logger's e is the next step's, which that step reuses from the cache
    e = err.GetOutputPort("e")
    parts.logged["error"] = parts.hold("e_hold", e) if robot else e
    return tg.GetOutputPort("directions")


def _add_virtual_control(parts: Parts, directions: OutputPort) -> OutputPort:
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


def _add_scaling(parts: Parts, directions: OutputPort, u: OutputPort) -> None:
    """TS (Eq. 17) from ``directions`` and u into DM."""
    ts = parts.add("TS", TrajectoryScaling())
    parts.blocks["ts"] = ts
    parts.builder.Connect(directions, ts.GetInputPort("directions"))
    parts.builder.Connect(u, ts.GetInputPort("u"))
    parts.connect(ts.GetOutputPort("qddot"), "dm", "qddot")


def _add_joint_tracking(parts: Parts, reference: OutputPort) -> LeafSystem:
    """The joint-level loop (JointTracking) on ``reference`` (x_r, 18) and the robot's state."""
    ctrl = parts.scenario.controller
    track = parts.add("joint_tracking", JointTracking(ctrl.tracking, ctrl.period))
    parts.blocks["tracking"] = track
    parts.builder.Connect(reference, track.GetInputPort("reference"))
    parts.connect(parts.port("projection", "state"), "tracking", "state")
    parts.connect(parts.port("dynamics", "dynamics"), "tracking", "dynamics")
    return track


def _add_tracking(parts: Parts, reference: OutputPort, directions: OutputPort) -> OutputPort:
    """The joint-level loop on ``reference`` (x_r, 18) shifting ``directions``; returns the shifted ones."""
    track = _add_joint_tracking(parts, reference)
    parts.builder.Connect(directions, track.GetInputPort("directions"))
    parts.logged["reference"] = reference
    parts.logged["feedback"] = parts.hold("feedback_hold", track.GetOutputPort("feedback"))
    return track.GetOutputPort("directions")


def _close_on_robot(source: StateFeedback, parts: Parts) -> OutputPort:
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


def _track_reference_model(source: OnlineReference, parts: Parts) -> OutputPort:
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


def _warp_reference_model(parts: Parts, ref: LeafSystem) -> OutputPort:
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


def _track_trajectory(source: TrajectoryReference, parts: Parts) -> OutputPort:
    """An offline q(t) tracked by the joint-level loop, q̈(t) the feed-forward; no generator; returns u ≡ 1."""
    ref = parts.add("reference_trajectory", TrajectoryReferenceSource(source.load()))
    parts.blocks["reference"] = ref
    directions = _add_tracking(parts, ref.GetOutputPort("state"), ref.GetOutputPort("directions"))
    u = parts.add("u_identically_one", ConstantVectorSource(as_drake([1.0]))).get_output_port()
    _add_scaling(parts, directions, u)
    return u


def add_reference(source: ReferenceSource, parts: Parts) -> OutputPort:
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
