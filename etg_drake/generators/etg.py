"""``etg``: the paper's extended trajectory generator (Fig. 2).

Blocks: the error block (Eq. 10), TG (Eq. 12), DP (Eq. 18: τ = a u + b), VCC (Eqs. 19–22: the
virtual control u that keeps the limited torques inside their margins) and TS (Eq. 17: the scaled
q̈ that DM turns into τ).  Where the robot tracks a reference model, DP and TS read TG's directions
shifted by the tracking feedback (so that VCC limits the torque with it), and the reference model
integrates TG's own directions at the same u.
"""

# No `from __future__ import annotations`: yaml_load_typed reads Config's field types at run time.
import dataclasses
from typing import ClassVar

from etg_drake.generators.base import (
    GeneratorConfig,
    GeneratorInputs,
    GeneratorOutputs,
    LoopBuilder,
    state_count,
)
from etg_drake.generators.paper_blocks import (
    add_error,
    add_scaling,
    add_trajectory_generator,
    add_virtual_control,
    shift_by_tracking,
)
from etg_drake.generators.tg import TgBlocks
from etg_drake.systems import DynamicParameters, TrajectoryScaling, VirtualControlCalculator
from etg_drake.systems.virtual_control import VccState


@dataclasses.dataclass
class EtgConfig(GeneratorConfig):
    """``generator: !EtgConfig {}`` (or ``generator: etg``): the ETG's parameters are the controller's
    limits, margin ε_τ, ρ range and u(0) rule (``controller``: tau_min, tau_max, eps_tau, rho_min,
    rho_max, u_initial, u0), which the offline generators' margins and the tracking loop share."""

    name: ClassVar[str] = "etg"


Config = EtgConfig


@dataclasses.dataclass(frozen=True)
class EtgBlocks(TgBlocks):
    """The ETG's blocks, by their names in the diagram: the TG's, then DP, VCC and TS."""

    DP: DynamicParameters
    VCC: VirtualControlCalculator
    TS: TrajectoryScaling


def add(config: EtgConfig, loop: LoopBuilder, inputs: GeneratorInputs) -> GeneratorOutputs:
    """The ETG's blocks on ``inputs.state``; DM's q̈ is TS's."""
    err, e = add_error(loop, inputs)
    raw = add_trajectory_generator(loop, err).GetOutputPort("directions")
    directions = shift_by_tracking(loop, inputs, raw)
    _, vcc = add_virtual_control(loop, inputs, directions, err.GetOutputPort("e"))
    u = vcc.GetOutputPort("u")
    ts = add_scaling(loop, directions, u)
    return GeneratorOutputs(
        u,
        ts.GetOutputPort("qddot"),
        loop.collect(EtgBlocks),
        {"error": e},
        reference=(raw, u) if inputs.tracking is not None else None,
        infeasible_steps=state_count(vcc, VccState.get_fields().index("infeasible_steps")),
    )
