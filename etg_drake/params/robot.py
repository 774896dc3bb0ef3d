"""The mobile manipulator's geometry, masses, friction and joint limits (Section 5.1, Table 1)."""

# No `from __future__ import annotations` here: yaml_load_typed reads the
# dataclass field types at run time and needs them as real types.
import dataclasses
import math

from etg_drake.errors import ConfigError
from etg_drake.params.checks import check_finite, check_nonnegative, check_positive, check_vector

# Arm joint ranges (rad) of the public youBot description, J1…J4.  The paper
# does not list its limits (Eq. 6); we centre each range on the arm pose of
# q₀ (Section 5.2), see docs/paper-notes.md.
_ARM_RANGES = (5.899, 2.705, 5.184, 3.578)
_ARM_Q0 = (0.0, -math.pi / 8, math.pi / 8, 0.0)


def _arm_lower() -> list[float]:
    return [c - 0.5 * w for c, w in zip(_ARM_Q0, _ARM_RANGES, strict=True)]


def _arm_upper() -> list[float]:
    return [c + 0.5 * w for c, w in zip(_ARM_Q0, _ARM_RANGES, strict=True)]


@dataclasses.dataclass
class RobotParams:
    """Geometry, masses and friction of the mobile manipulator (Section 5.1, Table 1).

    Lengths in m, masses in kg, angles in rad.
    """

    r: float = 0.05
    """Wheel radius.  Table 1 prints 0.005; we read 0.05 (docs/paper-notes.md, item 1)."""
    d: float = 0.158
    """Half the distance between the two driving wheels (d = d₂)."""
    d1: float = 0.228
    """Half the length of the youBot platform (used only for its box shape)."""
    z_c: float = 0.084
    """Height of the platform frame (top of the platform) above the ground."""
    x_r: float = 0.167
    y_r: float = 0.0
    z_r: float = 0.161
    """Arm base [x_r, y_r, z_r] in the platform frame."""
    l1: float = 0.033
    l2: float = 0.155
    l3: float = 0.135
    l4: float = 0.1708
    m_p: float = 19.803
    """Mass of the platform body."""
    m_w: float = 1.4
    """Mass of one driving wheel."""
    m_arm: list[float] = dataclasses.field(default_factory=lambda: [1.39, 1.318, 0.821, 1.675])
    """Masses of arm links 1…4."""
    mu_c: float = 0.2
    """Coulomb coefficient of Eq. (26): a force at the wheel rim, N (paper-notes item 3)."""
    mu_v: float = 0.045
    """Viscous coefficient of Eq. (26), N·s/m at the wheel rim."""
    q_arm_lower: list[float] = dataclasses.field(default_factory=_arm_lower)
    q_arm_upper: list[float] = dataclasses.field(default_factory=_arm_upper)
    """Joint limits of q₁…q₄ (Eq. 6)."""

    @property
    def lengths(self) -> tuple[float, float, float, float]:
        return (self.l1, self.l2, self.l3, self.l4)

    def validate(self, prefix: str = "robot") -> None:
        for name in ("r", "d", "d1", "z_c", "l1", "l2", "l3", "l4", "m_p", "m_w"):
            check_positive(f"{prefix}.{name}", getattr(self, name))
        for name in ("x_r", "y_r", "z_r"):
            check_finite(f"{prefix}.{name}", getattr(self, name))
        for name in ("mu_c", "mu_v"):
            check_nonnegative(f"{prefix}.{name}", getattr(self, name))
        check_vector(f"{prefix}.m_arm", self.m_arm, 4)
        for i, m in enumerate(self.m_arm):
            check_positive(f"{prefix}.m_arm[{i}]", m)
        check_vector(f"{prefix}.q_arm_lower", self.q_arm_lower, 4)
        check_vector(f"{prefix}.q_arm_upper", self.q_arm_upper, 4)
        for i, (lo, hi) in enumerate(zip(self.q_arm_lower, self.q_arm_upper, strict=True)):
            if not lo < hi:
                raise ConfigError(
                    f"{prefix}.q_arm_lower[{i}]",
                    f"must be below q_arm_upper[{i}] = {hi}, got {lo}",
                )
