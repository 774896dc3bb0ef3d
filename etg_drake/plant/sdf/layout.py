"""The youBot model's layout: names of its joints, bodies and frames, sizes of its shapes, the arm's axes.

Also the arm pose q₀ at which the compliance is tuned (:mod:`~etg_drake.plant.sdf.joints`).
"""

from __future__ import annotations

import math

from etg_drake.params import RobotParams

MODEL_NAME = "youbot"
PLATFORM_HEIGHT = 0.05
"""Thickness of the platform box below its top face, m."""
WHEEL_WIDTH = 0.04
ARM_LINK_WIDTH = (0.08, 0.06, 0.05, 0.04)
"""Link 1 is a vertical cylinder of this diameter; links 2–4 square bars of these widths."""

WHEEL_JOINTS = ("wheel_right", "wheel_left")
"""Joint names of φ₁ (right, y = −d) and φ₂ (left, y = +d)."""
ARM_JOINTS = ("q1", "q2", "q3", "q4")
ACTUATED_JOINTS = WHEEL_JOINTS + ARM_JOINTS
"""Joint names in the order of τ = [τ_φ₁, τ_φ₂, τ_q₁ … τ_q₄]."""
WHEEL_LINKS = ("right_wheel", "left_wheel")
SPRING_JOINTS = ("q1_spring", "q2_spring", "q3_spring", "q4_spring")
"""The link-side joint of each arm joint: passive, spring–damped when elastic, welded otherwise.
The deflection δᵢ = link angle − motor angle is its position."""
ROTOR_BODIES = ("rotor1", "rotor2", "rotor3", "rotor4")
"""Massless bodies between each motor-side joint ``qi`` and its ``qi_spring``."""
PLATFORM_BODY = "platform"
TIP_BODY = "link4"
TIP_FRAME = "tip"

Q0_ARM = (0.0, -math.pi / 8.0, math.pi / 8.0, 0.0)
"""Arm pose of q₀ (Section 5.2), at which the compliance is tuned."""
ARM_AXES = ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0))
"""Joint axes of q1…q4 in the link frames (q1 about −z: Eq. 24's heading θ − q₁)."""


def platform_width(robot: RobotParams) -> float:
    """Width of the platform box along y, m: 2d less two wheel widths, at least 0.05."""
    return max(2 * robot.d - 2 * WHEEL_WIDTH, 0.05)
