"""The SDFormat text of the simulated youBot, rendered from RobotParams + PlantParams.

Section 5.1's robot from primitive shapes: a (2,0) differential-drive
platform (two driven wheels 2d apart, two frictionless casters) and the 4R
arm with elastic joints (Spong's model: for each elastic joint ``qi`` a
motor-side revolute joint carrying the reflected rotor inertia, a massless
``rotori`` body and a passive, spring–damped ``qi_spring`` joint to the
link, see :class:`~etg_drake.plant.params.CompliantJointParams`).

Frames and signs follow Eqs. (23)–(25):

* the model frame is the **platform frame** O_p: on top of the platform, at
  the midpoint between the two driving wheels (z_c above the ground), x
  forward, z up;
* ``wheel_right`` (φ₁, at y = −d) and ``wheel_left`` (φ₂, at y = +d) spin
  about +y, so a positive spin rolls forward (Eq. 25);
* ``q1`` turns about −z (the arm heading is θ − q₁, Eq. 24); ``q2``–``q4``
  turn about +y (positive lowers the tip); at q = 0 links 2–4 point along
  +x at height z_r, and the frame ``tip`` is l₄ beyond the ``q4`` axis.

``models/youbot.sdf`` is :func:`render_sdf` of the defaults.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from etg_drake.coordinates import GRAVITY
from etg_drake.params import RobotParams
from etg_drake.plant.params import PlantParams

FloatArray = NDArray[np.float64]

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

DEFAULT_SDF_PATH = Path(__file__).resolve().parents[3] / "models" / "youbot.sdf"

Q0_ARM = (0.0, -math.pi / 8.0, math.pi / 8.0, 0.0)
"""Arm pose of q₀ (Section 5.2), at which the compliance is tuned."""
ARM_AXES = ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0))
"""Joint axes of q1…q4 in the link frames (q1 about −z: Eq. 24's heading θ − q₁)."""


# ------------------------------------------------------------------ inertia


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
    return _box(m, 2 * robot.d1, _platform_width(robot), PLATFORM_HEIGHT, (0.0, 0.0, -PLATFORM_HEIGHT / 2))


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


def _platform_width(robot: RobotParams) -> float:
    return max(2 * robot.d - 2 * WHEEL_WIDTH, 0.05)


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


@dataclasses.dataclass(frozen=True)
class SpringGains:
    """Stiffness (N·m/rad) and damping (N·m·s/rad) of one elastic joint, with the inertia used."""

    stiffness: float
    damping: float
    inertia: float
    """Inertia of the links outboard of the joint about its axis at q₀, kg·m²."""
    gravity_stiffness: float


def compliance_gains(robot: RobotParams, plant: PlantParams) -> dict[str, SpringGains]:
    """k and c of each enabled elastic joint (keyed by its ``qi_spring`` name) from (f, ζ) at q₀.

    See :class:`~etg_drake.plant.params.CompliantJointParams`.  The outboard
    inertia is computed here from the primitive shapes; the tests check the
    resulting frequency against the plant's own mass matrix.
    """
    poses = arm_link_poses(robot, Q0_ARM)
    arm = [(inr, r, p) for inr, (r, p) in zip(arm_inertials(robot), poses, strict=True)]
    gains: dict[str, SpringGains] = {}
    for i, cfg in enumerate(plant.elastic.joints()):
        if not cfg.enabled:
            continue
        rot, point = poses[i]
        axis = rot @ np.array(ARM_AXES[i])
        inertia, mass, com = inertia_about_axis(arm[i:], point, axis)
        # Potential energy m g z(α); for a horizontal axis d²z/dα² = −h (height of the CoM above it).
        k_g = -mass * GRAVITY * (com[2] - point[2]) if abs(axis[2]) < 0.5 else 0.0
        omega = 2.0 * math.pi * cfg.frequency_hz
        gains[SPRING_JOINTS[i]] = SpringGains(
            stiffness=inertia * omega**2 - k_g,
            damping=2.0 * cfg.damping_ratio * omega * inertia,
            inertia=inertia,
            gravity_stiffness=k_g,
        )
    return gains


def reflected_inertia(plant: PlantParams) -> tuple[float, float, float, float]:
    """J_m n² of the four arm motors, kg·m² (what the motor side adds to the mass matrix)."""
    j, n = plant.rotor_inertia, plant.gear_ratio
    return (j[0] * n[0] ** 2, j[1] * n[1] ** 2, j[2] * n[2] ** 2, j[3] * n[3] ** 2)


# ------------------------------------------------------------------ text


def _f(x: float) -> str:
    return repr(float(x))


def _v(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def _inertial_xml(inr: Inertial) -> str:
    ixx, iyy, izz = inr.inertia
    return (
        f"      <inertial>\n        <pose>{_v(*inr.com, 0, 0, 0)}</pose>\n"
        f"        <mass>{_f(inr.mass)}</mass>\n"
        f"        <inertia><ixx>{_f(ixx)}</ixx><ixy>0</ixy><ixz>0</ixz>"
        f"<iyy>{_f(iyy)}</iyy><iyz>0</iyz><izz>{_f(izz)}</izz></inertia>\n      </inertial>\n"
    )


def _visual(name: str, geometry: str, pose: tuple[float, ...], rgba: str) -> str:
    return (
        f'      <visual name="{name}">\n        <pose>{_v(*pose)}</pose>\n'
        f"        <geometry>{geometry}</geometry>\n"
        f"        <material><diffuse>{rgba}</diffuse></material>\n      </visual>\n"
    )


def _collision_sphere(name: str, radius: float, mu: float, plant: PlantParams) -> str:
    return (
        f'      <collision name="{name}">\n        <pose>0 0 0 0 0 0</pose>\n'
        f"        <geometry><sphere><radius>{_f(radius)}</radius></sphere></geometry>\n"
        "        <drake:proximity_properties>\n"
        f"          <drake:point_contact_stiffness>{_f(plant.contact_stiffness)}"
        "</drake:point_contact_stiffness>\n"
        f"          <drake:relaxation_time>{_f(plant.contact_relaxation_time)}</drake:relaxation_time>\n"
        f"          <drake:mu_dynamic>{_f(mu)}</drake:mu_dynamic>\n"
        f"          <drake:mu_static>{_f(mu)}</drake:mu_static>\n"
        "        </drake:proximity_properties>\n      </collision>\n"
    )


def _link(name: str, pose: tuple[float, ...], inr: Inertial, body: str) -> str:
    head = f'    <link name="{name}">\n      <pose>{_v(*pose)}</pose>\n'
    return f"{head}{_inertial_xml(inr)}{body}    </link>\n"


def _joint(
    name: str,
    parent: str,
    child: str,
    axis: tuple[float, float, float] | None,
    *,
    lower: float = -1e16,
    upper: float = 1e16,
    effort: float | None = None,
    damping: float = 0.0,
    stiffness: float | None = None,
    rotor: tuple[float, float] | None = None,
) -> str:
    if axis is None:
        return (
            f'    <joint name="{name}" type="fixed">\n'
            f"      <parent>{parent}</parent><child>{child}</child>\n    </joint>\n"
        )
    lim = f"<lower>{_f(lower)}</lower><upper>{_f(upper)}</upper>"
    if effort is not None:
        lim += f"<effort>{_f(effort)}</effort>"
    dyn = f"<damping>{_f(damping)}</damping>"
    if stiffness is not None:
        dyn += f"<spring_reference>0.0</spring_reference><spring_stiffness>{_f(stiffness)}</spring_stiffness>"
    drive = ""
    if rotor is not None:  # Drake's JointActuator reflected inertia ρ n² (enters the mass matrix)
        drive = f"      <drake:rotor_inertia>{_f(rotor[0])}</drake:rotor_inertia>\n"
        drive += f"      <drake:gear_ratio>{_f(rotor[1])}</drake:gear_ratio>\n"
    return (
        f'    <joint name="{name}" type="revolute">\n      <parent>{parent}</parent><child>{child}</child>\n'
        f"{drive}      <axis>\n        <xyz>{_v(*axis)}</xyz>\n        <limit>{lim}</limit>\n"
        f"        <dynamics>{dyn}</dynamics>\n      </axis>\n    </joint>\n"
    )


def wheel_damping(robot: RobotParams, plant: PlantParams) -> float:
    """Viscous part of Eq. (26) as a wheel-joint damping, r²·μ_v (N·m·s/rad)."""
    return robot.r**2 * robot.mu_v * plant.friction_scale


def render_sdf(robot: RobotParams | None = None, plant: PlantParams | None = None) -> str:
    """SDFormat 1.9 text of the robot (one model named ``youbot``)."""
    robot = robot if robot is not None else RobotParams()
    plant = plant if plant is not None else PlantParams()
    robot.validate()
    plant.validate()
    r, d = robot.r, robot.d
    zc = robot.z_c
    rc = plant.caster_radius
    gains = compliance_gains(robot, plant.nominal())
    grey, dark, orange = "0.6 0.6 0.6 1", "0.15 0.15 0.15 1", "0.95 0.55 0.1 1"
    out = [
        '<?xml version="1.0"?>\n',
        "<!-- Generated by etg_drake.plant.sdf.render_sdf; do not edit by hand. -->\n",
        '<sdf version="1.9" xmlns:drake="http://drake.mit.edu">\n',
        f'  <model name="{MODEL_NAME}">\n',
    ]
    # Platform (model frame = platform frame O_p) with two frictionless casters.
    width = _platform_width(robot)
    caster_x = max(robot.d1 - rc, rc)
    body = _visual(
        "box",
        f"<box><size>{_v(2 * robot.d1, width, PLATFORM_HEIGHT)}</size></box>",
        (0, 0, -PLATFORM_HEIGHT / 2, 0, 0, 0),
        grey,
    )
    for tag, x, gap in (("front", caster_x, 0.0), ("back", -caster_x, plant.back_caster_clearance)):
        pose = (x, 0.0, rc - zc + gap, 0, 0, 0)
        body += _visual(f"caster_{tag}", f"<sphere><radius>{_f(rc)}</radius></sphere>", pose, dark)
        body += _collision_sphere(f"caster_{tag}", rc, 0.0, plant).replace(
            "<pose>0 0 0 0 0 0</pose>", f"<pose>{_v(*pose)}</pose>", 1
        )
    out.append(_link(PLATFORM_BODY, (0, 0, 0, 0, 0, 0), platform_inertial(robot, plant), body))
    # Driving wheels: sphere collision (point contact under the axle), cylinder visual.
    for name, y in ((WHEEL_LINKS[0], -d), (WHEEL_LINKS[1], d)):
        vis = _visual(
            "tyre",
            f"<cylinder><radius>{_f(r)}</radius><length>{_f(WHEEL_WIDTH)}</length></cylinder>",
            (0, 0, 0, math.pi / 2, 0, 0),
            dark,
        )
        out.append(
            _link(
                name,
                (0, y, r - zc, 0, 0, 0),
                wheel_inertial(robot),
                vis + _collision_sphere("contact", r, plant.wheel_mu, plant),
            )
        )
    wd = wheel_damping(robot, plant)
    for name, link in zip(WHEEL_JOINTS, WHEEL_LINKS, strict=True):
        out.append(_joint(name, PLATFORM_BODY, link, (0, 1, 0), damping=wd))
    # Arm links at q = 0.
    links = arm_inertials(robot, plant.arm_mass_scale, plant.tip_payload_mass)
    poses = arm_link_poses(robot, (0.0, 0.0, 0.0, 0.0))
    lengths = robot.lengths
    for i in range(4):
        p = poses[i][1]
        w = ARM_LINK_WIDTH[i]
        if i == 0:
            vis = _visual(
                "column",
                f"<cylinder><radius>{_f(w / 2)}</radius><length>{_f(robot.z_r)}</length></cylinder>",
                (0, 0, robot.z_r / 2, 0, 0, 0),
                orange,
            )
            vis += _visual(
                "offset",
                f"<box><size>{_v(robot.l1 + w, w, w)}</size></box>",
                (robot.l1 / 2, 0, robot.z_r, 0, 0, 0),
                orange,
            )
        else:
            vis = _visual(
                "bar",
                f"<box><size>{_v(lengths[i], w, w)}</size></box>",
                (lengths[i] / 2, 0, 0, 0, 0, 0),
                orange if i % 2 else grey,
            )
        out.append(_link(f"link{i + 1}", (p[0], p[1], p[2], 0, 0, 0), links[i], vis))
    # Elastic joints: parent -> qi (motor, encoder, rotor inertia) -> rotori -> qi_spring -> linki.
    parents = (PLATFORM_BODY, "link1", "link2", "link3")
    reflected = plant.rotor_inertia, plant.gear_ratio
    for i, name in enumerate(ARM_JOINTS):
        p = poses[i][1]
        out.append(
            _link(
                ROTOR_BODIES[i],
                (p[0], p[1], p[2], 0, 0, 0),
                Inertial(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
                "",
            )
        )
        out.append(
            _joint(
                name,
                parents[i],
                ROTOR_BODIES[i],
                ARM_AXES[i],
                lower=robot.q_arm_lower[i],
                upper=robot.q_arm_upper[i],
                rotor=(reflected[0][i], reflected[1][i]),
            )
        )
        spring = SPRING_JOINTS[i]
        if plant.rigid_arm or spring not in gains:
            out.append(_joint(spring, ROTOR_BODIES[i], f"link{i + 1}", None))
        else:
            g = gains[spring]
            out.append(
                _joint(
                    spring,
                    ROTOR_BODIES[i],
                    f"link{i + 1}",
                    ARM_AXES[i],
                    effort=0.0,
                    damping=g.damping,
                    stiffness=g.stiffness,
                )
            )
    out.append(
        f'    <frame name="{TIP_FRAME}" attached_to="{TIP_BODY}">\n'
        f'      <pose relative_to="{TIP_BODY}">{_v(robot.l4, 0, 0, 0, 0, 0)}</pose>\n    </frame>\n'
    )
    out.append("  </model>\n</sdf>\n")
    return "".join(out)


def write_default_sdf(path: Path = DEFAULT_SDF_PATH) -> Path:
    """Write :func:`render_sdf` of the defaults to ``models/youbot.sdf``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(render_sdf())
    return path
