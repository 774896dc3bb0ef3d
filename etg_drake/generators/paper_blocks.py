"""The paper's blocks added to a loop, one function per box of Figs. 1–2, shared by the generators.

Each function adds one group of blocks through :class:`~etg_drake.generators.base.LoopBuilder` and
returns the ports the next box reads; the generator modules (``tg``, ``etg``, and any new one)
compose them, and ``examples/build_diagram_by_hand.py`` builds the ETG from them step by step.
"""

from __future__ import annotations

from pydrake.systems.framework import OutputPort
from pydrake.systems.primitives import ConstantVectorSource

from etg_drake.generators.base import GeneratorInputs, LoopBuilder
from etg_drake.systems import (
    DynamicParameters,
    ErrorBlock,
    TrajectoryGenerator,
    TrajectoryScaling,
    VirtualControlCalculator,
)
from etg_drake.systems._ports import as_drake


def add_error(loop: LoopBuilder, inputs: GeneratorInputs) -> tuple[ErrorBlock, OutputPort]:
    """The error block (Eq. 10) on the generator's state; returns it and the e to log (on the robot's
    state held like q; on a reference model's discrete state the step's own, reused from the cache)."""
    err = loop.add("error_e", ErrorBlock(loop.target, loop.robot, loop.controller))
    loop.connect(inputs.state, err, "state")
    e = err.GetOutputPort("e")
    return err, loop.hold("e_hold", e) if inputs.on_robot else e


def add_trajectory_generator(loop: LoopBuilder, err: ErrorBlock) -> TrajectoryGenerator:
    """TG (Eq. 12) on the error block's terms: outputs ``directions`` [E⁻¹v₁, E⁻¹v₂] and ``qddot``."""
    tg = loop.add("TG", TrajectoryGenerator())
    loop.connect(err.GetOutputPort("terms"), tg, "terms")
    return tg


def shift_by_tracking(loop: LoopBuilder, inputs: GeneratorInputs, directions: OutputPort) -> OutputPort:
    """``directions`` with the joint-level loop's N ν̈_fb added where the robot tracks a reference model
    (so that DP sees the feedback in b of Eq. 18 and VCC limits the torque with it); else unchanged."""
    if inputs.tracking is None:
        return directions
    loop.connect(directions, inputs.tracking, "directions")
    return inputs.tracking.GetOutputPort("directions")


def add_virtual_control(
    loop: LoopBuilder, inputs: GeneratorInputs, directions: OutputPort, e: OutputPort
) -> tuple[DynamicParameters, VirtualControlCalculator]:
    """DP (Eq. 18) on ``directions`` and the dynamics, and VCC (Eqs. 19–22) on its a, b and e."""
    dp = loop.add("DP", DynamicParameters())
    vcc = loop.add("VCC", VirtualControlCalculator(loop.controller))
    loop.connect(directions, dp, "directions")
    loop.connect(inputs.dynamics, dp, "dynamics")
    loop.connect(dp.GetOutputPort("ab"), vcc, "ab")
    loop.connect(e, vcc, "e")
    return dp, vcc


def add_constant_u(loop: LoopBuilder, value: float, name: str = "u_constant") -> OutputPort:
    """A constant virtual control u ≡ ``value`` (a C++ source)."""
    return loop.add(name, ConstantVectorSource(as_drake([value]))).get_output_port()


def add_scaling(loop: LoopBuilder, directions: OutputPort, u: OutputPort) -> TrajectoryScaling:
    """TS (Eq. 17): q̈ = −E⁻¹(v₁ + u v₂) from ``directions`` and ``u``; output ``qddot``."""
    ts = loop.add("TS", TrajectoryScaling())
    loop.connect(directions, ts, "directions")
    loop.connect(u, ts, "u")
    return ts


__all__ = [
    "add_constant_u",
    "add_error",
    "add_scaling",
    "add_trajectory_generator",
    "add_virtual_control",
    "shift_by_tracking",
]
