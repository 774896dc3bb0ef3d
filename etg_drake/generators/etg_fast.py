"""``etg_fast`` (not in the paper): the TG's own path run at a warp speed σ that a stopping bound
raises as far as the margins can brake from, with a shaped rate (docs/etg_fast.md).

The time warp's blocks, shared (:mod:`etg_drake.generators.etg_timewarp`: ``warp_directions``,
``warp_parameters``, ``warp_scaling``), with its own two decision blocks: ``stopping_bound``
(:class:`~etg_drake.systems.stopping_bound.StoppingBound`, the braking curve over its predicted path)
and ``warp_control`` (:class:`~etg_drake.systems.fast_warp_control.FastWarpControl`: σ a state, its
rate α chosen under the margins, β = α / σ so that the motion stays on the TG's path); the math is
:mod:`etg_drake.model.stopping_bound`.
"""

# No `from __future__ import annotations`: yaml_load_typed reads Config's field types at run time.
import dataclasses
from typing import ClassVar

from pydrake.systems.framework import OutputPort

from etg_drake.errors import ConfigError
from etg_drake.generators.base import GeneratorConfig, GeneratorInputs, GeneratorOutputs, LoopBuilder
from etg_drake.generators.etg_timewarp import add_warp
from etg_drake.params import check_in_range, check_nonnegative, check_positive
from etg_drake.systems.fast_warp_control import FastWarpControl
from etg_drake.systems.stopping_bound import StoppingBound
from etg_drake.systems.time_warp import WarpDirections, WarpParameters, WarpScaling

SIGMA_MAX_LIMIT = 20.0
"""The largest ``sigma_max`` accepted: gains up to 20 Λ_V and 400 Λ_P on the reference model."""


@dataclasses.dataclass
class EtgFastConfig(GeneratorConfig):
    """``generator: !EtgFastConfig {...}`` (or ``generator: etg_fast`` for the defaults).

    Its three pieces are each switched off by one field (the ablations of docs/etg_fast.md):
    ``stopping_fraction: 0`` (no stopping bound: σ aims at σ_max, the margins of this step alone),
    ``shaping_time_s: 0`` (no rate bound on α) and ``sigma_floor: 0`` (no restart: σ is never chosen
    afresh after the start).
    """

    name: ClassVar[str] = "etg_fast"

    sigma_max: float = 4.0
    """Largest warp speed σ, [1, 20] (1: the TG's own speed)."""
    brake_rate_max: float = 50.0
    """Largest |β| = |α| / σ, 1/s, at most 0.5 / period."""
    stopping_fraction: float = 0.8
    """κ: the stopping bound counts on this share of the deepest braking the margins allow, [0, 1]
    (0: no stopping bound)."""
    forced_factor: float = 1.0
    """Where the margins force σ up (the TG's flow would brake harder than they allow), the bound
    counts on σ rising this many times as fast as they force, ≥ 1."""
    bound_margin: float = 0.08
    """VCC aims this share below the stopping bound, [0, 0.5): the room its rate bound needs to turn
    (above the bound, where the margins force σ up, nothing brings σ back under it)."""
    horizon_steps: int = 160
    """Predicted points of the stopping bound's horizon (≥ 2); one is predicted per controller period."""
    horizon_step_s: float = 0.05
    """Step of the prediction in the TG's own time, s; the horizon reaches horizon_steps × this."""
    shaping_time_s: float = 0.0744
    """α moves a limited torque across its whole margin in no less than this time, s (0: no rate
    bound).  One period of the lowest mode `etg-drake modes` identifies on the paper's elastic arm
    (13.44 Hz): a torque ramp of that length does not excite it."""
    sigma_floor: float = 0.02
    """Where no rate of σ meets the margins, the trajectory stops: σ is held at this floor and the
    motion braked to rest, then σ is chosen afresh from the feasible set and the generator goes on
    (also where the margins brake σ down to it), [0, 1) (0: no stop, no restart after the start)."""
    rest_speed: float = 0.05
    """The stopped motion is at rest once ‖q̇‖ of the generator's state is below this, rad/s (> 0)."""

    def validate(self, prefix: str = "generator", period: float = 1.0e-3) -> None:
        check_in_range(f"{prefix}.sigma_max", self.sigma_max, 1.0, SIGMA_MAX_LIMIT)
        check_in_range(f"{prefix}.brake_rate_max", self.brake_rate_max, 1e-6, 0.5 / period)
        check_in_range(f"{prefix}.stopping_fraction", self.stopping_fraction, 0.0, 1.0)
        check_in_range(f"{prefix}.forced_factor", self.forced_factor, 1.0, 10.0)
        check_in_range(f"{prefix}.bound_margin", self.bound_margin, 0.0, 0.5)
        if not isinstance(self.horizon_steps, int) or self.horizon_steps < 2:
            raise ConfigError(
                f"{prefix}.horizon_steps", f"must be an integer ≥ 2, got {self.horizon_steps!r}"
            )
        check_positive(f"{prefix}.horizon_step_s", self.horizon_step_s)
        check_nonnegative(f"{prefix}.shaping_time_s", self.shaping_time_s)
        check_in_range(f"{prefix}.sigma_floor", self.sigma_floor, 0.0, 0.999)
        check_positive(f"{prefix}.rest_speed", self.rest_speed)


Config = EtgFastConfig


@dataclasses.dataclass(frozen=True)
class FastBlocks:
    """``etg_fast``'s blocks, by their names in the diagram."""

    warp_directions: WarpDirections
    warp_parameters: WarpParameters
    warp_control: FastWarpControl
    stopping_bound: StoppingBound
    warp_scaling: WarpScaling


def add(config: EtgFastConfig, loop: LoopBuilder, inputs: GeneratorInputs) -> GeneratorOutputs:
    """``etg_fast``'s blocks on ``inputs.state``; DM's q̈ is ``warp_scaling``'s."""
    bound = StoppingBound(loop.robot, loop.controller, config, loop.rigid, loop.fixed_target())
    vcc = FastWarpControl(loop.controller, config)

    def pause_input(parts: list[OutputPort]) -> None:  # [ramp, stopped] of this step's ``control``
        loop.connect(parts[4], bound, "paused")

    return add_warp(loop, inputs, False, vcc, ("stopping_bound", bound), FastBlocks, pause_input)


__all__ = ["EtgFastConfig", "FastBlocks", "add"]
