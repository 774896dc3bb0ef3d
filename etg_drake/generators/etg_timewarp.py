"""``etg_timewarp`` (not in the paper): the time-warped extended generator.

The TG's trajectory run at a warp speed σ(t) that may exceed 1 where the torques allow, with a
braking term β q̇ (so that the velocity-dependent torque is within the scaling's reach) and a
look-ahead that predicts the generator's own trajectory to bound the speed ahead of time
(docs/controller.md, "The time-warped generator"; the math is :mod:`etg_drake.model.time_warp`,
:mod:`etg_drake.model.warp_control`, :mod:`etg_drake.model.lookahead`).

Blocks: ``warp_directions`` (e of Eq. 10 and the unscaled directions from its terms),
``warp_parameters`` (DP of the warp: τ as a function of σ, β), ``warp_control`` (VCC of the warp:
σ, β), ``look_ahead`` and ``warp_scaling`` (TS of the warp: DM's q̈).  Where the robot tracks a
reference model, the tracking loop adds its N ν̈_fb to the unscaled directions that DP and TS read,
and ``warp_scaling`` also forms the warped q̈ without the feedback, which the reference model
integrates.
"""

# No `from __future__ import annotations`: yaml_load_typed reads Config's field types at run time.
import dataclasses
from collections.abc import Callable
from typing import Any, ClassVar

from pydrake.systems.framework import OutputPort

from etg_drake.coordinates import N_Q
from etg_drake.errors import ConfigError
from etg_drake.generators.base import (
    GeneratorConfig,
    GeneratorInputs,
    GeneratorOutputs,
    LoopBuilder,
    state_count,
)
from etg_drake.generators.paper_blocks import logged_error, shift_by_tracking
from etg_drake.model.time_warp import N_DIRECTIONS
from etg_drake.params import check_in_range, check_nonnegative, check_positive
from etg_drake.systems.lookahead import LookAhead
from etg_drake.systems.time_warp import WarpDirections, WarpParameters, WarpScaling
from etg_drake.systems.warp_control import CONTROL_SPLIT, WarpControl

DAMPINGS = ("constant_zeta", "paper")


@dataclasses.dataclass
class EtgTimewarpConfig(GeneratorConfig):
    """``generator: !EtgTimewarpConfig {...}`` (or ``generator: etg_timewarp`` for the defaults).

    Three pieces, each switched by one field so that it can be ablated alone:

    * ``damping``: how the error terms scale.  "constant_zeta" warps them as time does (Λ_V by σ,
      Λ_P by σ², u = σ²): the task error keeps Eq. (11)'s damping ratio under any constant scale;
      "paper" scales both by u (u = σ), as Eq. (17) does.
    * ``brake_rate_max``: the largest braking rate β (1/s) of the term β q̇; 0 switches braking off
      (then, as in the paper, the velocity-dependent torque is out of the scaling's reach).
    * ``lookahead_horizon_s``: how far the generator's own trajectory is predicted, at the current
      scale, to bound the speed so that the predicted velocity-dependent torque stays inside
      ``lookahead_torque_fraction`` of the margins; 0 switches the look-ahead off.
    """

    name: ClassVar[str] = "etg_timewarp"

    damping: str = "constant_zeta"
    """"constant_zeta" (Λ_V σ, Λ_P σ², u = σ²) or "paper" (Λ_V u, Λ_P u, u = σ)."""
    brake_rate_max: float = 50.0
    """Largest braking rate |β| of q̈ = β q̇ + …, 1/s (0 = no braking); at most 0.5 / period."""
    lookahead_horizon_s: float = 0.5
    """Prediction horizon of the look-ahead, s (0 = no look-ahead)."""
    lookahead_step_s: float = 0.025
    """Step of the look-ahead's prediction (semi-implicit Euler), s; one step is taken per controller
    period, so the horizon is refreshed every horizon / step periods."""
    lookahead_torque_fraction: float = 0.5
    """The predicted velocity-dependent torque must stay inside this fraction of the margins, (0, 1].
    0.5: at 0.8 one task of the seed-0 random suite on the tracking loop ran into a state with no
    feasible (σ, β) (docs/controller.md, "On random tasks")."""
    sigma_max: float = 2.0
    """Largest warp speed σ, [1, 4]: 1 is the TG's own speed (the paper's u ≤ 1); above 1 the warp
    may run the TG's trajectory faster where the torques allow (the gains become σ Λ_V, σ² Λ_P)."""
    sigma_max_distance_m: float = 0.05
    """Within this distance of the target (‖k − p_f‖, m) the ceiling of σ falls linearly from
    ``sigma_max`` to 1, so that at the goal the gains are Eq. (11)'s; 0 keeps ``sigma_max`` everywhere."""
    rho_scale: float = 1.0
    """σ recovers by Eq. (21) with ρ of Eq. (22) times this factor, (0, 1]."""
    brake_time_s: float = 0.25
    """When the look-ahead bounds the speed to λ < 1 of the current one, the generator brakes at
    β_des = ln(λ) / brake_time_s, s."""

    def validate(self, prefix: str = "generator", period: float = 1.0e-3) -> None:
        if self.damping not in DAMPINGS:
            raise ConfigError(
                f"{prefix}.damping", f"must be one of {', '.join(DAMPINGS)}, got {self.damping!r}"
            )
        check_in_range(f"{prefix}.brake_rate_max", self.brake_rate_max, 0.0, 0.5 / period)
        check_nonnegative(f"{prefix}.lookahead_horizon_s", self.lookahead_horizon_s)
        check_positive(f"{prefix}.lookahead_step_s", self.lookahead_step_s)
        if self.lookahead_horizon_s > 0.0 and self.lookahead_step_s > self.lookahead_horizon_s:
            raise ConfigError(
                f"{prefix}.lookahead_step_s",
                f"must lie in (0, lookahead_horizon_s = {self.lookahead_horizon_s}], "
                f"got {self.lookahead_step_s!r}",
            )
        check_in_range(f"{prefix}.lookahead_torque_fraction", self.lookahead_torque_fraction, 1e-6, 1.0)
        check_positive(f"{prefix}.brake_time_s", self.brake_time_s)
        check_in_range(f"{prefix}.rho_scale", self.rho_scale, 1e-6, 1.0)
        check_in_range(f"{prefix}.sigma_max", self.sigma_max, 1.0, 4.0)
        check_nonnegative(f"{prefix}.sigma_max_distance_m", self.sigma_max_distance_m)

    @property
    def paper_damping(self) -> bool:
        return self.damping == "paper"

    def lookahead_steps(self) -> int:
        """Predicted steps per horizon (0 without look-ahead)."""
        if self.lookahead_horizon_s <= 0.0:
            return 0
        return max(1, round(self.lookahead_horizon_s / self.lookahead_step_s))


Config = EtgTimewarpConfig


@dataclasses.dataclass(frozen=True)
class WarpBlocks:
    """The time warp's blocks, by their names in the diagram."""

    warp_directions: WarpDirections
    warp_parameters: WarpParameters
    warp_control: WarpControl
    look_ahead: LookAhead
    warp_scaling: WarpScaling


def add(config: EtgTimewarpConfig, loop: LoopBuilder, inputs: GeneratorInputs) -> GeneratorOutputs:
    """The time warp's blocks on ``inputs.state``; DM's q̈ is ``warp_scaling``'s."""
    look = LookAhead(loop.robot, loop.controller, config, loop.rigid, loop.fixed_target())
    vcc = WarpControl(loop.controller, config)
    return add_warp(loop, inputs, config.paper_damping, vcc, ("look_ahead", look), WarpBlocks)


def add_warp(
    loop: LoopBuilder,
    inputs: GeneratorInputs,
    paper: bool,
    vcc: Any,
    bound: tuple[str, Any],
    blocks_type: type,
    connect_parts: Callable[[list[OutputPort]], None] | None = None,
) -> GeneratorOutputs:
    """The time warp's blocks around ``vcc`` (``warp_control``: inputs ``coef``, ``bound``, ``last``
    and, if it has one, ``e``; its ``control`` output starts with the parts of :data:`CONTROL_SPLIT`)
    and the block ``bound`` = (name, system) that bounds its speed (inputs ``state``, ``warp`` and,
    without a fixed target, ``target``; output ``bound``), collected as ``blocks_type``:
    ``etg_timewarp``'s (with its look-ahead) and ``etg_fast``'s (with its stopping bound).
    ``connect_parts`` is handed the parts of ``control`` (a generator's own wiring of its memory)."""
    tracking = inputs.tracking is not None
    gen = loop.add("warp_directions", WarpDirections(loop.robot, loop.controller, loop.fixed_target()))
    dp = loop.add("warp_parameters", WarpParameters(paper))
    loop.add("warp_control", vcc)
    look = loop.add(*bound)
    ts = loop.add("warp_scaling", WarpScaling(paper, reference=tracking))
    loop.connect(inputs.state, gen, "state")
    raw, e = loop.split("warp_directions_split", gen.GetOutputPort("generated"), [N_DIRECTIONS, N_Q])
    directions = shift_by_tracking(loop, inputs, raw)
    control = vcc.GetOutputPort("control")
    memory = loop.memory("warp_control_memory", control, vcc.initial_state())
    parts = loop.split("warp_control_split", control, vcc.SPLIT)
    warp, u = parts[0], parts[1]
    if connect_parts is not None:
        connect_parts(parts)
    for src, dst, port in (
        (directions, dp, "directions"),
        (inputs.dynamics, dp, "dynamics"),
        (dp.GetOutputPort("coef"), vcc, "coef"),
        (look.GetOutputPort("bound"), vcc, "bound"),
        (memory, vcc, "last"),
        (warp, look, "warp"),
        (directions, ts, "directions"),
        (warp, ts, "warp"),
    ):
        loop.connect(src, dst, port)
    if vcc.HasInputPort("e"):
        loop.connect(e, vcc, "e")
    for dst in (dp, look, ts, vcc):
        if dst.HasInputPort("state"):
            loop.connect(inputs.state, dst, "state")
    for dst in (gen, look):
        loop.connect_target(dst)
    logged = {"error": logged_error(loop, inputs, e), "warp": loop.hold("warp_hold", warp)}
    infeasible = state_count(memory, CONTROL_SPLIT[0] + CONTROL_SPLIT[1])
    blocks: Any = loop.collect(blocks_type)
    if not tracking:
        return GeneratorOutputs(u, ts.GetOutputPort("qddot"), blocks, logged, infeasible_steps=infeasible)
    loop.connect(raw, ts, "reference_directions")
    qddot, qddot_r = loop.split("warp_scaling_split", ts.GetOutputPort("qddot_and_reference"), [N_Q, N_Q])
    return GeneratorOutputs(u, qddot, blocks, logged, qddot_r, infeasible)
