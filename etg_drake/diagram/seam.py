"""The reference seam of the diagram: what the generator closes on, one builder per variant.

:func:`add_reference` dispatches the scenario's ``reference`` (etg_drake/reference.py) to the
builder of its variant.  Each variant builds what is its own (the reference model and the
joint-level tracking loop, or the offline trajectory), hands the generator its inputs through the
registry (:mod:`etg_drake.generators`, one call, whatever the generator) and connects what the
generator returns: DM's q̈, the reference model's input.  The picture of each variant is in
:mod:`etg_drake.diagram`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np
from pydrake.systems.framework import Context, OutputPort

from etg_drake import generators
from etg_drake.generators.base import GeneratorInputs, GeneratorOutputs, LoopBuilder, no_infeasible_steps
from etg_drake.generators.paper_blocks import add_constant_u, add_scaling, shift_by_tracking
from etg_drake.reference import OnlineReference, ReferenceSource, StateFeedback, TrajectoryReference
from etg_drake.scenario import Scenario
from etg_drake.systems import (
    DynamicModel,
    JointTracking,
    ReferenceModel,
    RigidModelBlock,
    StateProjection,
    TrajectoryReferenceSource,
)


@dataclasses.dataclass(frozen=True)
class LoopBlocks:
    """The controller's blocks, typed, by their names in the diagram."""

    state_projection: StateProjection
    rigid_model: RigidModelBlock
    DM: DynamicModel
    reference_model: ReferenceModel | TrajectoryReferenceSource | None = None
    """The reference model x_r (``OnlineReference``) or the offline q(t) (``TrajectoryReference``)."""
    joint_tracking: JointTracking | None = None
    """The joint-level tracking loop, in both tracking variants."""
    generator: Any = None
    """The generator's own blocks (its module's typed blocks, e.g. ``EtgBlocks``); None without one."""

    def all(self) -> list[Any]:
        """Every block, the generator's included, in this order (fields that are None left out)."""
        own = [getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "generator"]
        if self.generator is not None:
            own += [getattr(self.generator, f.name) for f in dataclasses.fields(self.generator)]
        return [b for b in own if b is not None]


@dataclasses.dataclass
class Seam:
    """What a variant builds on: the loop, the scenario, and the loop's shared blocks and ports."""

    loop: LoopBuilder
    scenario: Scenario
    projection: StateProjection
    dynamics: RigidModelBlock
    dm: DynamicModel
    state_held: OutputPort
    """The robot's [q; q̇] of the last controller step (``state_hold``)."""


@dataclasses.dataclass
class SeamOutputs:
    """What the seam hands the builder."""

    u: OutputPort
    """The u the run logs."""
    blocks: LoopBlocks
    logged: dict[str, OutputPort]
    """The signals the variant adds to the loggers (error, warp, reference, feedback), by log name."""
    generator_state: OutputPort | None = None
    """See ``BuiltDiagram.generator_state``."""
    infeasible_steps: Callable[[Context], int] = no_infeasible_steps
    """See ``BuiltDiagram.infeasible_steps`` (the generator's count; 0 without a generator)."""


def _add_generator(seam: Seam, inputs: GeneratorInputs) -> GeneratorOutputs:
    """The scenario's generator on ``inputs`` (the registry's module for its name); DM reads its q̈."""
    sc = seam.scenario
    module = generators.spec(sc.generator_name).load()
    out: GeneratorOutputs = module.add(sc.generator_config, seam.loop, inputs)
    seam.loop.connect(out.qddot, seam.dm, "qddot")
    return out


def _add_joint_tracking(seam: Seam, reference: OutputPort) -> JointTracking:
    """The joint-level loop (JointTracking) on ``reference`` (x_r, 18) and the robot's state."""
    ctrl = seam.scenario.controller
    track = seam.loop.add("joint_tracking", JointTracking(ctrl.tracking, ctrl.period))
    seam.loop.connect(reference, track, "reference")
    seam.loop.connect(seam.projection.GetOutputPort("state"), track, "state")
    seam.loop.connect(seam.dynamics.GetOutputPort("dynamics"), track, "dynamics")
    return track


def _tracking_logs(seam: Seam, reference: OutputPort, track: JointTracking) -> dict[str, OutputPort]:
    return {
        "reference": reference,
        "feedback": seam.loop.hold("feedback_hold", track.GetOutputPort("feedback")),
    }


def _blocks(seam: Seam, **more: Any) -> LoopBlocks:
    return LoopBlocks(seam.projection, seam.dynamics, seam.dm, **more)


def _close_on_robot(source: StateFeedback, seam: Seam) -> SeamOutputs:
    """The paper's loop: the generator on the robot's state (Figs. 1–2)."""
    robot_state = seam.projection.GetOutputPort("state")
    gen = _add_generator(seam, GeneratorInputs(robot_state, True, seam.dynamics.GetOutputPort("dynamics")))
    blocks = _blocks(seam, generator=gen.blocks)
    return SeamOutputs(gen.u, blocks, dict(gen.logged), seam.state_held, gen.infeasible_steps)


def _track_reference_model(source: OnlineReference, seam: Seam) -> SeamOutputs:
    """The generator on a reference model x_r, which the robot tracks by the joint-level loop."""
    sc = seam.scenario
    x_init = np.concatenate([sc.q0_array, np.zeros(len(sc.q0))])
    ref = seam.loop.add("reference_model", ReferenceModel(x_init, sc.controller.period))
    x_r = ref.GetOutputPort("state")
    track = _add_joint_tracking(seam, x_r)
    gen = _add_generator(seam, GeneratorInputs(x_r, False, seam.dynamics.GetOutputPort("dynamics"), track))
    if gen.reference is None:
        raise ValueError(f"generator {sc.generator_name!r} gave no reference for the reference model")
    directions, u = gen.reference
    seam.loop.connect(directions, ref, "directions")
    seam.loop.connect(u, ref, "u")
    logged = {**gen.logged, **_tracking_logs(seam, x_r, track)}
    blocks = _blocks(seam, reference_model=ref, joint_tracking=track, generator=gen.blocks)
    return SeamOutputs(gen.u, blocks, logged, x_r, gen.infeasible_steps)


def _track_trajectory(source: TrajectoryReference, seam: Seam) -> SeamOutputs:
    """An offline q(t) tracked by the joint-level loop, q̈(t) the feed-forward; no generator; u ≡ 1."""
    loop = seam.loop
    ref = loop.add("reference_trajectory", TrajectoryReferenceSource(source.load()))
    state = ref.GetOutputPort("state")
    track = _add_joint_tracking(seam, state)
    inputs = GeneratorInputs(state, False, seam.dynamics.GetOutputPort("dynamics"), track)
    directions = shift_by_tracking(loop, inputs, ref.GetOutputPort("directions"))
    u = add_constant_u(loop, 1.0, "u_identically_one")
    loop.connect(add_scaling(loop, directions, u).GetOutputPort("qddot"), seam.dm, "qddot")
    blocks = _blocks(seam, reference_model=ref, joint_tracking=track)
    return SeamOutputs(u, blocks, _tracking_logs(seam, state, track))


def add_reference(source: ReferenceSource, seam: Seam) -> SeamOutputs:
    """The reference seam: build the scenario's variant (etg_drake.reference) on ``seam``."""
    if isinstance(source, StateFeedback):
        return _close_on_robot(source, seam)
    if isinstance(source, OnlineReference):
        return _track_reference_model(source, seam)
    if isinstance(source, TrajectoryReference):
        return _track_trajectory(source, seam)
    raise TypeError(f"unknown reference variant {type(source).__name__}")


__all__ = ["LoopBlocks", "Seam", "SeamOutputs", "add_reference"]
