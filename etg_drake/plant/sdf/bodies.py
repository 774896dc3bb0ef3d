"""The model's bodies: the inertials of platform, wheels and arm links, and the link frames' poses.

Primitive shapes (box, disc, cylinder) with principal body axes; :func:`inertia_about_axis`
combines rigidly joined bodies about an axis (the outboard inertia of an elastic joint).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from numpy.typing import NDArray

from etg_drake.params import RobotParams
from etg_drake.plant.params import PlantParams
from etg_drake.plant.sdf.layout import ARM_LINK_WIDTH, PLATFORM_HEIGHT, WHEEL_WIDTH, platform_width

FloatArray = NDArray[np.float64]


@dataclasses.dataclass(frozen=True)
class Inertial:
    """Mass, centre of mass and rotational inertia about the CoM, in the body frame."""

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float]
    """Principal moments (ixx, iyy, izz); the body axes are principal."""


def _box(m: float, a: float, b: float, c: float, com: tuple[float, float, float]) -> Inertial:
    return Inertial(m, com, (m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12))


def _cylinder_z(m: float, radius: float, h: float, com: tuple[float, float, float]) -> Inertial:
    side = m * (3 * radius * radius + h * h) / 12
    return Inertial(m, com, (side, side, 0.5 * m * radius * radius))


def platform_inertial(robot: RobotParams, plant: PlantParams) -> Inertial:
    """The platform box; its mass is m_p (times ``platform_mass_scale``)."""
    m = robot.m_p * plant.platform_mass_scale
    return _box(m, 2 * robot.d1, platform_width(robot), PLATFORM_HEIGHT, (0.0, 0.0, -PLATFORM_HEIGHT / 2))


def wheel_inertial(robot: RobotParams) -> Inertial:
    """A solid disc of radius r and width WHEEL_WIDTH spinning about its y axis."""
    m, r, w = robot.m_w, robot.r, WHEEL_WIDTH
    side = m * (3 * r * r + w * w) / 12
    return Inertial(m, (0.0, 0.0, 0.0), (side, 0.5 * m * r * r, side))


def arm_inertials(
    robot: RobotParams, mass_scale: float = 1.0, tip_payload: float = 0.0
) -> tuple[Inertial, Inertial, Inertial, Inertial]:
    """Links 1…4 in their own frames (origin on the joint axis that moves them).

    ``mass_scale`` scales masses (and so inertias); ``tip_payload`` adds a point
    mass at the tip, l₄ along link 4's x axis (the axes stay principal)."""
    m1, m2, m3, m4 = (mass_scale * m for m in robot.m_arm)
    w1, w2, w3, w4 = ARM_LINK_WIDTH
    link4 = _box(m4, robot.l4, w4, w4, (robot.l4 / 2, 0.0, 0.0))
    if tip_payload > 0.0:
        m = m4 + tip_payload
        x = (m4 * robot.l4 / 2 + tip_payload * robot.l4) / m
        extra = m4 * (x - robot.l4 / 2) ** 2 + tip_payload * (robot.l4 - x) ** 2
        ixx, iyy, izz = link4.inertia
        link4 = Inertial(m, (x, 0.0, 0.0), (ixx, iyy + extra, izz + extra))
    return (
        _cylinder_z(m1, w1 / 2, robot.z_r, (robot.l1 / 2, 0.0, robot.z_r / 2)),
        _box(m2, robot.l2, w2, w2, (robot.l2 / 2, 0.0, 0.0)),
        _box(m3, robot.l3, w3, w3, (robot.l3 / 2, 0.0, 0.0)),
        link4,
    )


def _rz(a: float) -> FloatArray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(a: float) -> FloatArray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def arm_link_poses(robot: RobotParams, qa: tuple[float, ...]) -> list[tuple[FloatArray, FloatArray]]:
    """(R, p) of link frames 1…4 in the platform frame at arm pose q_a (springs undeflected)."""
    r1 = _rz(-qa[0])
    p1 = np.array([robot.x_r, robot.y_r, 0.0])
    r2 = r1 @ _ry(qa[1])
    p2 = p1 + r1 @ np.array([robot.l1, 0.0, robot.z_r])
    r3 = r2 @ _ry(qa[2])
    p3 = p2 + r2 @ np.array([robot.l2, 0.0, 0.0])
    r4 = r3 @ _ry(qa[3])
    p4 = p3 + r3 @ np.array([robot.l3, 0.0, 0.0])
    return [(r1, p1), (r2, p2), (r3, p3), (r4, p4)]


def inertia_about_axis(
    bodies: list[tuple[Inertial, FloatArray, FloatArray]], point: FloatArray, axis: FloatArray
) -> tuple[float, float, FloatArray]:
    """Moment of inertia of rigidly joined bodies about an axis, their mass and CoM.

    ``bodies`` holds (inertial, R, p) with the body frame's pose in a common frame.
    """
    a = axis / np.linalg.norm(axis)
    total_i, total_m, first_moment = 0.0, 0.0, np.zeros(3)
    for inertial, rot, pos in bodies:
        com = pos + rot @ np.array(inertial.com)
        i_cm = rot @ np.diag(inertial.inertia) @ rot.T
        rel = com - point
        perp = rel - (rel @ a) * a
        total_i += float(a @ i_cm @ a) + inertial.mass * float(perp @ perp)
        total_m += inertial.mass
        first_moment += inertial.mass * com
    return total_i, total_m, first_moment / total_m
