"""The joint-level tracking loop's gains (not in the paper)."""

# No `from __future__ import annotations` here: yaml_load_typed reads the
# dataclass field types at run time and needs them as real types.
import dataclasses
import math

from etg_drake.errors import ConfigError
from etg_drake.params.checks import check_nonnegative, check_positive


@dataclasses.dataclass
class TrackingParams:
    """Joint-space tracking of the generator's reference model (not in the paper; off by default).

    When ``enabled``, the generator (TG, or DP/VCC/TS) runs on a reference model
    x_r = [q_r; q̇_r] that integrates its own output, and a computed-torque PID
    on the driven coordinates ν = (φ₁, φ₂, q₁…q₄) makes the robot follow it
    (docs/controller.md, "Tracking the reference").  The paper's loop closes the
    generator on the measured state instead, which holds the arm only with the
    stiffness M Λ_P of Eq. (11): an arm heavier or lighter than the model sags
    until the loop diverges.  Gains are given as the closed-loop natural
    frequency f and damping ratio ζ of each driven coordinate:
    K_P = (2πf)², K_D = 2ζ(2πf), K_I = K_P / T_I (in acceleration units; DM
    multiplies by the model's inertia).
    """

    enabled: bool = False
    """Run the generator on its reference model and track it (True), or close it on the measured state
    as the paper does (False)."""
    wheel_frequency_hz: float = 1.0
    """f of the two wheel angles φ₁, φ₂, Hz."""
    arm_frequency_hz: float = 3.0
    """f of the arm joints q₁…q₄, Hz."""
    damping_ratio: float = 0.7
    """ζ of every driven coordinate."""
    wheel_integral_time_s: float = 0.0
    """T_I of the wheel angles, s; 0 switches their integral action off."""
    arm_integral_time_s: float = 0.5
    """T_I of the arm joints, s (removes the steady offset of an unmodelled gravity torque); 0 = off."""
    velocity_filter_s: float = 0.01
    """Time constant of the first-order low-pass on the velocity error w, s; 0 = unfiltered (the
    velocity gain then acts on the step-to-step velocity error at the controller's 1 kHz)."""

    def validate(self, prefix: str = "controller.tracking", period: float = 1.0e-3) -> None:
        # ω h below 0.5 keeps the discrete loop (one period of delay) close to the continuous design
        f_max = 0.5 / (2.0 * math.pi * period)
        for name in ("wheel_frequency_hz", "arm_frequency_hz"):
            check_positive(f"{prefix}.{name}", getattr(self, name))
            if getattr(self, name) > f_max:
                raise ConfigError(
                    f"{prefix}.{name}",
                    f"must lie in (0, {f_max:.4g}] Hz for the controller period {period:g} s "
                    f"(2π f · period <= 0.5), got {getattr(self, name)!r}",
                )
        check_positive(f"{prefix}.damping_ratio", self.damping_ratio)
        check_nonnegative(f"{prefix}.wheel_integral_time_s", self.wheel_integral_time_s)
        check_nonnegative(f"{prefix}.arm_integral_time_s", self.arm_integral_time_s)
        check_nonnegative(f"{prefix}.velocity_filter_s", self.velocity_filter_s)
