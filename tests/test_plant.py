"""Tests of the simulated youBot (etg_drake.plant): model file, maps, contact, compliance, sensor."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from pydrake.multibody.tree import ForceElementIndex, RevoluteSpring
from pydrake.systems.analysis import Simulator

from etg_drake.errors import ConfigError
from etg_drake.model.kinematics import end_effector_position
from etg_drake.params import RobotParams, load_params
from etg_drake.plant.params import PlantParams
from etg_drake.plant.sdf import (
    ARM_JOINTS,
    DEFAULT_SDF_PATH,
    SPRING_JOINTS,
    WHEEL_LINKS,
    compliance_gains,
    reflected_inertia,
    render_sdf,
)
from etg_drake.plant.youbot import build_plant_diagram

Q0 = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -math.pi / 8, math.pi / 8, 0.0])


def _sim(params: PlantParams | None = None, robot: RobotParams | None = None, accelerometer: bool = False):
    diagram, yb = build_plant_diagram(robot, params, accelerometer=accelerometer)
    ctx = diagram.CreateDefaultContext()
    pc = yb.plant.GetMyMutableContextFromRoot(ctx)
    yb.plant.SetPositionsAndVelocities(pc, yb.from_paper(Q0, np.zeros(9)))
    yb.rest_springs(pc)
    diagram.get_input_port(0).FixValue(ctx, np.zeros(6))
    return diagram, yb, ctx, pc, Simulator(diagram, ctx)


def _springs(plant) -> list[RevoluteSpring]:
    elements = [plant.get_force_element(ForceElementIndex(i)) for i in range(plant.num_force_elements())]
    return [e for e in elements if isinstance(e, RevoluteSpring)]


# ------------------------------------------------------------------ params and model file


def test_default_sdf_file_matches_renderer() -> None:
    assert DEFAULT_SDF_PATH.read_text() == render_sdf(RobotParams(), PlantParams())


def test_sdf_follows_robot_params() -> None:
    text = render_sdf(RobotParams(r=0.005))
    assert "<radius>0.005</radius>" in text
    assert text != render_sdf()
    rigid = render_sdf(plant=PlantParams(rigid_arm=True))
    assert "spring_stiffness" not in rigid and rigid.count('type="fixed"') == 4
    assert render_sdf().count('type="fixed"') == 1  # q4's gear is stiff by default


def test_plant_params_load_and_validate() -> None:
    p = load_params(PlantParams, data="elastic: {q3: {frequency_hz: 17.5}}\nrigid_arm: true\n")
    assert p.elastic.q3.frequency_hz == 17.5 and p.rigid_arm
    assert p.elastic.q2.frequency_hz == PlantParams().elastic.q2.frequency_hz
    bad = dataclasses.replace(
        PlantParams().elastic, q2=dataclasses.replace(PlantParams().elastic.q2, damping_ratio=-0.1)
    )
    with pytest.raises(ConfigError, match=r"plant\.elastic\.q2\.damping_ratio"):
        PlantParams(elastic=bad).validate()
    with pytest.raises(ConfigError, match=r"plant\.gear_ratio\[3\]"):
        PlantParams(gear_ratio=[156.0, 156.0, 100.0, 0.5]).validate()
    with pytest.raises(ConfigError, match=r"plant\.sensor_log_period"):
        PlantParams(sensor_log_period=0.002).validate()
    with pytest.raises(ConfigError, match=r"plant\.time_step"):
        load_params(PlantParams, data="time_step: 0.5\n")


def test_plant_structure() -> None:
    _, yb, _, pc, _ = _sim()
    plant = yb.plant
    assert plant.num_actuators() == 6
    springs = _springs(plant)
    assert sorted(s.joint().name() for s in springs) == sorted(compliance_gains(yb.robot, yb.params))
    assert sorted(s.joint().name() for s in springs) == ["q1_spring", "q2_spring", "q3_spring"]
    # The motor side carries the reflected rotor inertia J_m n² (Drake's JointActuator).
    for name, rho in zip(ARM_JOINTS, reflected_inertia(yb.params), strict=True):
        (act,) = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()
                  if plant.get_joint_actuator(i).joint().name() == name]  # fmt: skip
        assert act.default_reflected_inertia() == pytest.approx(rho, rel=1e-12) and rho > 0.04
    robot = yb.robot
    expected_mass = robot.m_p + 2 * robot.m_w + sum(robot.m_arm)
    assert plant.CalcTotalMass(pc) == pytest.approx(expected_mass, rel=1e-12)
    for i, name in enumerate(ARM_JOINTS):
        joint = plant.GetJointByName(name)
        assert joint.position_lower_limits()[0] == pytest.approx(robot.q_arm_lower[i])
        assert joint.position_upper_limits()[0] == pytest.approx(robot.q_arm_upper[i])
        assert robot.q_arm_lower[i] < Q0[5 + i] < robot.q_arm_upper[i]


# ------------------------------------------------------------------ maps


def test_state_map_round_trips() -> None:
    _, yb, _, pc, sim = _sim()
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-3, 3, 9)
        qd = rng.uniform(-2, 2, 9)
        q2, qd2 = yb.to_paper(yb.from_paper(q, qd))
        np.testing.assert_allclose(q2, q, atol=1e-12)
        np.testing.assert_allclose(qd2, qd, atol=1e-12)
    # θ beyond π comes back on the branch of theta_ref.
    q = Q0.copy()
    q[2] = 4.0
    assert yb.to_paper(yb.from_paper(q, np.zeros(9)), theta_ref=3.9)[0][2] == pytest.approx(4.0)
    # A real simulated state (tilted, sunk, springs deflected) round-trips through x_base.
    sim.AdvanceTo(0.05)
    x = yb.plant.GetPositionsAndVelocities(pc)
    q, qd = yb.to_paper(x)
    np.testing.assert_allclose(yb.state_map.from_paper(q, qd, x_base=x), x, atol=1e-12)


def test_tip_point_matches_eq24() -> None:
    _, yb, _, pc, _ = _sim()
    rng = np.random.default_rng(7)
    configs = [Q0] + [rng.uniform(-1.2, 1.2, 9) for _ in range(10)]
    for q in configs:
        yb.plant.SetPositionsAndVelocities(pc, yb.from_paper(q, np.zeros(9)))
        np.testing.assert_allclose(yb.tip_position(pc), end_effector_position(q, yb.robot), atol=1e-12)


def test_control_map_reaches_the_named_joints() -> None:
    _, yb, _, _, _ = _sim()
    plant = yb.plant
    for i, name in enumerate(("wheel_right", "wheel_left", *ARM_JOINTS)):
        tau = np.zeros(6)
        tau[i] = 1.0
        u = yb.actuation_from_controls(tau)
        # B_plant u is the generalized force; it must be 1 on exactly the named joint's velocity.
        gen = plant.MakeActuationMatrix() @ u
        v = plant.GetJointByName(name).velocity_start()
        assert gen[v] == 1.0 and np.count_nonzero(gen) == 1
        np.testing.assert_array_equal(yb.controls_from_actuation(u), tau)


# ------------------------------------------------------------------ contact: driving


def _drive(tau_wheels: tuple[float, float], duration: float = 2.0):
    """Constant wheel torques from rest (settled), arm joints locked at q₀; returns q, q̇ and the
    lateral (−sθ ẋ + cθ ẏ) and longitudinal (cθ ẋ + sθ ẏ − r(φ̇₁+φ̇₂)/2) slip velocities."""
    _, yb, ctx, pc, sim = _sim()
    for name in ARM_JOINTS:
        yb.plant.GetJointByName(name).Lock(pc)
    sim.AdvanceTo(0.3)  # settle onto the contacts with zero torque
    ctx_tau = np.zeros(6)
    ctx_tau[:2] = tau_wheels
    sim.get_system().get_input_port(0).FixValue(ctx, ctx_tau)
    lateral, longitudinal, wheel_slip = [], [], []
    theta = 0.0
    r = yb.robot.r
    for k in range(1, round(duration / 1e-3) + 1):
        sim.AdvanceTo(0.3 + k * 1e-3)
        q, qd = yb.to_paper(yb.plant.GetPositionsAndVelocities(pc), theta)
        theta = q[2]
        c, s = math.cos(theta), math.sin(theta)
        lateral.append(-s * qd[0] + c * qd[1])
        wheel_slip.append(_wheel_contact_slip(yb, pc))
        longitudinal.append(c * qd[0] + s * qd[1] - 0.5 * r * (qd[3] + qd[4]))
    return yb, q, qd, np.abs(lateral), np.abs(longitudinal), np.array(wheel_slip)


def _wheel_contact_slip(yb, pc) -> float:  # type: ignore[no-untyped-def]
    """Largest tangential slip speed of the wheel contacts, as the contact solver reports it."""
    results = yb.plant.get_contact_results_output_port().Eval(pc)
    wheels = {yb.plant.GetBodyByName(n).index() for n in WHEEL_LINKS}
    slips = [0.0]
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        if info.bodyA_index() in wheels or info.bodyB_index() in wheels:
            slips.append(info.slip_speed())
    return max(slips)


def test_equal_wheel_torques_drive_straight() -> None:
    _yb, q, qd, lat, lon, _ = _drive((0.15, 0.15))
    assert q[0] > 0.2 and qd[0] > 0.2  # moved forward
    assert abs(q[1]) < 1e-6 and abs(q[2]) < 1e-6
    assert qd[3] == pytest.approx(qd[4], rel=1e-9)
    assert lat.max() < 1e-3 and lon.max() < 5e-4


def test_opposite_wheel_torques_turn_without_lateral_slip() -> None:
    yb, q, qd, lat, lon, wheel_slip = _drive((0.15, -0.15))
    assert q[2] > 0.5 and qd[2] > 0.5  # φ₁ (right) forward, φ₂ back: counter-clockwise
    r, d = yb.robot.r, yb.robot.d
    assert qd[2] == pytest.approx(r / (2 * d) * (qd[3] - qd[4]), rel=2e-3)  # Eq. (25), first row
    assert lat.max() < 1e-3 and lon.max() < 5e-4
    assert wheel_slip.max() < 1e-4
    print(
        f"turning: Eq. 25 residual: max lateral {lat.max():.2e} m/s, max longitudinal {lon.max():.2e} m/s;"
        f" wheel contact slip speed max {wheel_slip.max():.2e} m/s"
    )


# ------------------------------------------------------------------ compliance


@pytest.mark.parametrize("joint_name", SPRING_JOINTS[:3])
def test_compliant_mode_frequency_and_damping(joint_name: str) -> None:
    """The link on its gear, motor held and every other joint locked: f and ζ as designed."""
    params = PlantParams()
    cfg = params.elastic.joints()[SPRING_JOINTS.index(joint_name)]
    _, yb, _ctx, pc, sim = _sim(params)
    plant = yb.plant
    joint = plant.GetJointByName(joint_name)
    for j in plant.GetJointIndices():
        other = plant.get_joint(j)
        if other.num_velocities() > 0 and other.index() != joint.index():
            other.Lock(pc)
    # Expectation from the plant itself: ω² = (k + K_g) / M_jj, ζ = c / (2 √((k + K_g) M_jj)).
    iv, iq = joint.velocity_start(), joint.position_start()
    (spring,) = [s for s in _springs(plant) if s.joint().index() == joint.index()]
    k = spring.default_stiffness()
    c = joint.default_damping()
    m_jj = plant.CalcMassMatrix(pc)[iv, iv]
    h = 1e-5
    g0 = plant.CalcGravityGeneralizedForces(pc)[iv]
    x = plant.GetPositions(pc)
    rest = x[iq]  # the static deflection under gravity
    x[iq] = rest + h
    plant.SetPositions(pc, x)
    k_g = -(plant.CalcGravityGeneralizedForces(pc)[iv] - g0) / h
    omega_exp = math.sqrt((k + k_g) / m_jj)
    zeta_exp = c / (2 * math.sqrt((k + k_g) * m_jj))
    # Free vibration from an initial deflection of 10 mrad beyond the rest.
    x[iq] = rest + 0.01
    plant.SetPositions(pc, x)
    n = 1200
    t = np.arange(1, n + 1) * 1e-3
    y = np.empty(n)
    for i in range(n):
        sim.AdvanceTo(t[i])
        y[i] = plant.GetPositions(pc)[iq]
    y -= np.mean(y[-300:])  # static sag under gravity
    up = np.where((y[:-1] < 0) & (y[1:] >= 0))[0]
    t_up = t[up] - y[up] * (t[up + 1] - t[up]) / (y[up + 1] - y[up])  # interpolated zero crossings
    omega_d = 2 * math.pi / np.mean(np.diff(t_up))
    peaks = [i for i in range(1, n - 1) if y[i] > y[i - 1] and y[i] >= y[i + 1] and y[i] > 0]
    cycles = min(8, len(peaks) - 1)
    delta = math.log(y[peaks[0]] / y[peaks[cycles]]) / cycles
    zeta = delta / math.sqrt(4 * math.pi**2 + delta**2)
    omega_n = omega_d / math.sqrt(1 - zeta**2)
    print(f"{joint_name}: f = {omega_n / 2 / math.pi:.3f} Hz (set {cfg.frequency_hz}), ζ = {zeta:.4f}")
    assert omega_n == pytest.approx(omega_exp, rel=0.03)
    assert omega_n / (2 * math.pi) == pytest.approx(cfg.frequency_hz, rel=0.03)
    # ζ = 0.02 from an 8-cycle log decrement: measured 0.019–0.021
    assert zeta == pytest.approx(zeta_exp, rel=0.1)
    assert zeta == pytest.approx(cfg.damping_ratio, rel=0.1)


def test_rigid_arm_switch_welds_every_spring() -> None:
    _, yb, _, _, _ = _sim(PlantParams(rigid_arm=True))
    assert yb.plant.num_velocities() == 6 + 2 + 4
    assert all(yb.plant.GetJointByName(n).num_velocities() == 0 for n in SPRING_JOINTS)
    assert not _springs(yb.plant) and not yb.state_map.spring_q
    _, yb, _, _, _ = _sim(PlantParams())
    assert yb.plant.num_velocities() == 6 + 2 + 4 + 3 and sorted(yb.state_map.spring_q) == list(
        SPRING_JOINTS[:3]
    )


def _tip_acceleration_after_step(tau_wheels: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Accelerometer log (t, 3×n) of a wheel-torque step with the arm joints locked."""
    _, yb, ctx, pc, sim = _sim(accelerometer=True)
    for name in ARM_JOINTS:
        yb.plant.GetJointByName(name).Lock(pc)
    sim.AdvanceTo(1.0)  # settle on the contacts
    tau = np.zeros(6)
    tau[:2] = tau_wheels
    sim.get_system().get_input_port(0).FixValue(ctx, tau)
    sim.AdvanceTo(2.0)
    assert yb.accelerometer is not None
    log = yb.accelerometer.logger.FindLog(ctx)
    keep = log.sample_times() > 1.0
    return log.sample_times()[keep], log.data()[:, keep]


def _dominant_frequency(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    y = y - np.mean(y)
    spec = np.abs(np.fft.rfft(y * np.hanning(len(y))))
    freqs = np.fft.rfftfreq(len(y), t[1] - t[0])
    band = freqs > 2.0
    i = int(np.argmax(spec[band]))
    return float(freqs[band][i]), float(np.std(y))


def test_platform_acceleration_excites_the_compliant_modes() -> None:
    """Motors held, robot free on its wheels: a wheel-torque step rings the gears (7 Hz Z, 12 Hz Y)."""
    elastic = PlantParams().elastic
    # Forward step: the arm pitches on the q2 gear, the tip vibrates in Z near its locked frequency
    # (a little below: the platform pitches on its contacts with it).
    t, a = _tip_acceleration_after_step((0.2, 0.2))
    f_z, std_z = _dominant_frequency(t, a[2])
    assert f_z == pytest.approx(elastic.q2.frequency_hz, rel=0.15) and std_z > 0.01
    assert np.std(a[1]) < 1e-6  # symmetric: no lateral vibration when driving straight
    # Turning step: the arm yaws on the q1 gear against the platform, which is free to yaw on its
    # wheels, so the tip's Y mode lies above the locked-platform frequency of q1.
    t, a = _tip_acceleration_after_step((0.2, -0.2))
    f_y, std_y = _dominant_frequency(t, a[1])
    assert elastic.q1.frequency_hz < f_y < 2.0 * elastic.q1.frequency_hz and std_y > 0.01
    print(f"step excitation: Z {f_z:.1f} Hz (std {std_z:.3f}), Y {f_y:.1f} Hz (std {std_y:.3f})")


# ------------------------------------------------------------------ sensor


def test_accelerometer_reads_plus_g_up_at_rest() -> None:
    _, yb, ctx, pc, sim = _sim(accelerometer=True)
    for name in ARM_JOINTS:
        yb.plant.GetJointByName(name).Lock(pc)
    sim.AdvanceTo(2.5)
    assert yb.accelerometer is not None
    log = yb.accelerometer.logger.FindLog(ctx)
    times = log.sample_times()
    assert np.all(np.diff(times) <= 1e-3 + 1e-12)  # ≥ 1 kHz
    reading = log.data()[:, times > 2.3].mean(axis=1)
    # Expected: R_SW (0, 0, +g), from the sensor frame's pose in the plant (the gears sag a little).
    sensor_frame_pose = yb.plant.GetFrameByName("tip").CalcPoseInWorld(pc)
    expected = sensor_frame_pose.rotation().inverse().multiply(np.array([0.0, 0.0, 9.81]))
    np.testing.assert_allclose(reading, expected, atol=2e-3)
    assert reading[2] == pytest.approx(9.81, rel=1e-3)
    assert abs(reading[1]) < 1e-3
    # The gears sag under gravity (the encoders do not see it): the tip rests below k(q₀).
    sag = end_effector_position(Q0, yb.robot)[2] - yb.tip_position(pc)[2]
    assert 6e-3 < sag < 1e-2  # measured 7.9 mm with the default gears
    # ... and tilts the sensor by the pitch gears' sag δ₂ + δ₃: gravity leaks into S_x.
    delta = yb.state_map.deflections(yb.plant.GetPositionsAndVelocities(pc))
    assert reading[0] == pytest.approx(-9.81 * math.sin(delta[1] + delta[2] + delta[3]), abs=0.02)


def test_springs_sag_under_gravity_by_tau_g_over_k() -> None:
    """The arm at rest on its gears, motors held at q₀: k δ = τ_g, and the plant stays there."""
    _, yb, _, pc, sim = _sim()  # _sim starts from rest_springs
    for name in ARM_JOINTS:
        yb.plant.GetJointByName(name).Lock(pc)
    x0 = yb.plant.GetPositionsAndVelocities(pc)
    delta0 = yb.state_map.deflections(x0)
    tau_g = yb.plant.CalcGravityGeneralizedForces(pc)
    stiff = {s.joint().name(): s.default_stiffness() for s in _springs(yb.plant)}
    for name, iq in yb.state_map.spring_q.items():
        assert stiff[name] * x0[iq] == pytest.approx(tau_g[yb.state_map.spring_v[name]], rel=1e-6), name
    assert delta0[1] > 5e-3 and delta0[2] > 5e-3 and delta0[3] == 0.0  # positive = the arm droops
    sim.AdvanceTo(1.0)
    delta1 = yb.state_map.deflections(yb.plant.GetPositionsAndVelocities(pc))
    np.testing.assert_allclose(delta1, delta0, rtol=0.02, atol=2e-5)  # at rest: nothing rings
    # Dropped from undeflected, the arm rings about that rest (here: its first swing overshoots it).
    x = yb.plant.GetPositions(pc)
    for iq in yb.state_map.spring_q.values():
        x[iq] = 0.0
    yb.plant.SetPositions(pc, x)
    sim.AdvanceTo(1.06)  # about half a period of the 8 Hz gears
    assert yb.state_map.deflections(yb.plant.GetPositionsAndVelocities(pc))[1] > 1.3 * delta0[1]


def test_perturbations_reach_the_plant_only() -> None:
    from etg_drake.plant.rigid_model import RigidModel

    nominal = PlantParams()
    perturbed = PlantParams(tip_payload_mass=0.5, arm_mass_scale=1.2, platform_mass_scale=0.9)
    _, yb, _, pc, _ = _sim(perturbed)
    robot = yb.robot
    expected = 0.9 * robot.m_p + 2 * robot.m_w + 1.2 * sum(robot.m_arm) + 0.5
    assert yb.plant.CalcTotalMass(pc) == pytest.approx(expected, rel=1e-12)
    assert RigidModel(robot, perturbed).total_mass() == pytest.approx(RigidModel(robot, nominal).total_mass())
    # The springs are tuned on the nominal robot: the payload does not retune them.
    assert render_sdf(plant=perturbed).count("<spring_stiffness>") == 3
    k_nom = [s.default_stiffness() for s in _springs(_sim(nominal)[1].plant)]
    k_pert = [s.default_stiffness() for s in _springs(yb.plant)]
    assert k_pert == k_nom


def test_meshcat_visualizer_draws_the_robot() -> None:
    from etg_drake.live import start_meshcat

    meshcat = start_meshcat()
    diagram, _ = build_plant_diagram(meshcat=meshcat, accelerometer=False)
    assert not meshcat.HasPath("/drake/visualizer/youbot")
    diagram.ForcedPublish(diagram.CreateDefaultContext())
    assert meshcat.HasPath("/drake/visualizer/youbot/link4")


def test_accelerometer_noise_has_the_set_std() -> None:
    _, yb, ctx, pc, sim = _sim(PlantParams(rigid_arm=True, sensor_noise_std=0.05), accelerometer=True)
    for name in ARM_JOINTS:
        yb.plant.GetJointByName(name).Lock(pc)
    sim.AdvanceTo(1.5)
    assert yb.accelerometer is not None
    log = yb.accelerometer.logger.FindLog(ctx)
    data = log.data()[:, log.sample_times() > 0.5]  # settled: the clean reading is constant to < 1e-4
    np.testing.assert_allclose(data.std(axis=1), 0.05, rtol=0.1)
    np.testing.assert_allclose(data.mean(axis=1), [0.0, 0.0, 9.81], atol=0.01)


@pytest.mark.parametrize("tau", [(0.02, 0.02), (0.02, -0.02)])
def test_small_wheel_reading_r_0005_drives(tau: tuple[float, float]) -> None:
    """Table 1's printed r = 0.005 (paper-notes item 1) builds and rolls the same way."""
    robot = RobotParams(r=0.005)
    _, yb, ctx, pc, sim = _sim(robot=robot)
    for name in ARM_JOINTS:
        yb.plant.GetJointByName(name).Lock(pc)
    sim.AdvanceTo(0.3)
    sim.get_system().get_input_port(0).FixValue(ctx, np.array([*tau, 0, 0, 0, 0]))
    sim.AdvanceTo(1.3)
    q, qd = yb.to_paper(yb.plant.GetPositionsAndVelocities(pc))
    c, s = math.cos(q[2]), math.sin(q[2])
    assert abs(-s * qd[0] + c * qd[1]) < 1e-3
    assert c * qd[0] + s * qd[1] == pytest.approx(0.5 * robot.r * (qd[3] + qd[4]), abs=1e-3)
    assert qd[2] == pytest.approx(robot.r / (2 * robot.d) * (qd[3] - qd[4]), abs=2e-3)
    assert (qd[0] > 0.05) if tau[1] > 0 else (qd[2] > 0.3)
