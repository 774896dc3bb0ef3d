"""Tests of the controller's rigid model (etg_drake.plant.rigid_model) against the simulated plant."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from etg_drake.coordinates import PHI1, PHI2, THETA
from etg_drake.model.constraints import null_space_basis, pfaffian
from etg_drake.params import RobotParams
from etg_drake.plant import rigid_model
from etg_drake.plant.friction import wheel_friction_torque
from etg_drake.plant.params import PlantParams
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.plant.sdf import ARM_JOINTS
from etg_drake.plant.youbot import build_plant_diagram

ROOT = Path(__file__).resolve().parents[1]
ROBOT = RobotParams()
Q0 = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -math.pi / 8, math.pi / 8, 0.0])


@pytest.fixture(scope="module")
def model() -> RigidModel:
    return RigidModel()


def _random_states(n: int, seed: int = 11) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q = Q0 + rng.uniform(-0.6, 0.6, 9)
        qd = rng.uniform(-1.5, 1.5, 9)
        out.append((q, qd))
    return out


def test_mass_matrix_is_spd_with_the_total_mass(model: RigidModel) -> None:
    robot = RobotParams()
    total = robot.m_p + 2 * robot.m_w + sum(robot.m_arm)
    assert model.total_mass() == pytest.approx(total, rel=1e-12)
    for q, _ in _random_states(10):
        m = model.mass_matrix(q)
        np.testing.assert_allclose(m, m.T, atol=1e-12)
        assert np.linalg.eigvalsh(m).min() > 1e-4
        assert m[0, 0] == pytest.approx(total, rel=1e-12) and m[1, 1] == pytest.approx(total, rel=1e-12)
        assert m[0, 1] == pytest.approx(0.0, abs=1e-12)


def test_kinetic_energy_matches_the_simulated_plant(model: RigidModel) -> None:
    """½ q̇ᵀ M q̇ (planar-joint model) = kinetic energy of the floating-base plant at the mapped state."""
    _, yb = build_plant_diagram(params=PlantParams(rigid_arm=True), accelerometer=False)
    pc = yb.plant.CreateDefaultContext()
    for q, qd in _random_states(10):
        yb.plant.SetPositionsAndVelocities(pc, yb.from_paper(q, qd))
        ke_plant = yb.plant.CalcKineticEnergy(pc)
        assert 0.5 * qd @ model.mass_matrix(q) @ qd == pytest.approx(ke_plant, rel=1e-10)


def test_bias_gravity_is_the_potential_gradient(model: RigidModel) -> None:
    """c(q, 0) = ∂V/∂q (friction is zero at rest), V from the plant's potential energy."""
    plant, ctx = model.plant, model.context
    for q, _ in _random_states(5):
        c0 = model.bias(q, np.zeros(9))
        grad = np.empty(9)
        h = 1e-6
        for i in range(9):
            vals = []
            for s in (h, -h):
                qq = q.copy()
                qq[i] += s
                x = np.zeros(9)
                x[model.perm] = qq
                plant.SetPositions(ctx, x)
                vals.append(plant.CalcPotentialEnergy(ctx))
            grad[i] = (vals[0] - vals[1]) / (2 * h)
        model._last_q = None  # the context was changed behind the cache
        np.testing.assert_allclose(c0, grad, atol=1e-6)


def test_bias_coriolis_is_passive_and_friction_is_eq26(model: RigidModel) -> None:
    """q̇ᵀ C q̇ = ½ q̇ᵀ Ṁ q̇, and the wheel rows carry r μ_c tanh(r φ̇ / v_s) + r² μ_v φ̇."""
    robot, v_s = RobotParams(), PlantParams().coulomb_smoothing_velocity
    for q, qd in _random_states(10):
        f = np.zeros(9)
        f[[PHI1, PHI2]] = wheel_friction_torque(qd[[PHI1, PHI2]], robot, v_s)
        expected_f = (
            robot.r * robot.mu_c * np.tanh(robot.r * qd[PHI1] / v_s) + robot.r**2 * robot.mu_v * qd[PHI1]
        )
        assert f[PHI1] == pytest.approx(expected_f, rel=1e-12)
        cv = model.bias(q, qd) - model.bias(q, np.zeros(9)) - f
        h = 1e-6
        m_dot = (model.mass_matrix(q + h * qd) - model.mass_matrix(q - h * qd)) / (2 * h)
        assert qd @ cv == pytest.approx(0.5 * qd @ m_dot @ qd, rel=1e-5, abs=1e-9)
        # Pure quadratic in q̇: C(q, 2q̇) 2q̇ = 4 C(q, q̇) q̇.
        cv2 = model.bias(q, 2 * qd) - model.bias(q, np.zeros(9)) - model.friction(2 * qd)
        np.testing.assert_allclose(cv2, 4 * cv, atol=1e-9)


def test_controls_is_eq15(model: RigidModel) -> None:
    robot = RobotParams()
    b = model.actuation_matrix()
    for q, qd in _random_states(5):
        qdd = np.random.default_rng(1).uniform(-1, 1, 9)
        n = null_space_basis(q, robot)
        expected = np.linalg.solve(n.T @ b, n.T @ (model.mass_matrix(q) @ qdd + model.bias(q, qd)))
        np.testing.assert_allclose(model.controls(q, qd, qdd), expected, atol=1e-12)


def _admissible_qdd(q: np.ndarray, qd: np.ndarray, nu_dot: np.ndarray, robot: RobotParams) -> np.ndarray:
    """q̈ = N(q) ν̇ + Ṅ(q, q̇) ν with ν the driven velocities: satisfies d/dt (A q̇) = 0."""
    n = null_space_basis(q, robot)
    n_dot = np.zeros_like(n)
    s, c = math.sin(q[THETA]), math.cos(q[THETA])
    n_dot[0, :2] = -0.5 * robot.r * s * qd[THETA]
    n_dot[1, :2] = 0.5 * robot.r * c * qd[THETA]
    return n @ nu_dot + n_dot @ qd[3:]


def test_eq15_reproduces_commanded_accelerations_on_the_contact_plant() -> None:
    """τ from Eq. (15) at each 1 ms step, no feedback on the error: the rigid-arm contact plant
    accelerates as commanded.  The contact is stiffened here (10⁸ N/m): with the default 10⁷ N/m the
    platform tilts 0.04 mrad on its contacts, which changes the q₂ gravity torque by ~10⁻⁴ N·m, and
    the small distal inertia turns that into 1–2 % errors in q̈₂…q̈₄ (6–15 % at 10⁶ N/m; docs/plant.md)."""
    params = PlantParams(rigid_arm=True, contact_stiffness=1e8)
    diagram, yb = build_plant_diagram(params=params, accelerometer=False)
    robot = yb.robot
    model = RigidModel(robot, params)
    ctx = diagram.CreateDefaultContext()
    pc = yb.plant.GetMyMutableContextFromRoot(ctx)
    yb.plant.SetPositionsAndVelocities(pc, yb.from_paper(Q0, np.zeros(9)))
    arm = [yb.plant.GetJointByName(n) for n in ARM_JOINTS]
    for joint in arm:
        joint.Lock(pc)
    diagram.get_input_port(0).FixValue(ctx, model.controls(Q0, np.zeros(9), np.zeros(9)))
    sim = Simulator(diagram, ctx)
    sim.AdvanceTo(0.3)  # settle on the contacts
    for joint in arm:
        joint.Unlock(pc)
    nu_dot = np.array([6.0, 2.0, 0.5, -0.4, 0.6, 0.3])  # φ̈₁, φ̈₂, q̈₁…q̈₄
    qds, cmds, slips = [], [], []
    theta = 0.0
    steps = 250
    t0 = sim.get_context().get_time()
    for k in range(steps + 1):
        q, qd = yb.to_paper(yb.plant.GetPositionsAndVelocities(pc), theta)
        theta = q[THETA]
        qdd = _admissible_qdd(q, qd, nu_dot, robot)
        diagram.get_input_port(0).FixValue(ctx, model.controls(q, qd, qdd))
        qds.append(qd)
        cmds.append(qdd)
        slips.append(np.abs(pfaffian(q, robot) @ qd).max())
        sim.AdvanceTo(t0 + (k + 1) * 1e-3)
    measured = np.diff(np.array(qds), axis=0) / 1e-3
    commanded = np.array(cmds)[:-1]
    window = slice(20, steps)  # after the contact forces have built up
    err = np.abs(measured[window].mean(axis=0) - commanded[window].mean(axis=0))
    scale = np.abs(commanded[window]).mean(axis=0) + 0.05  # coordinates with ~0 command: absolute
    assert np.all(err / scale < 0.01), err / scale
    assert max(slips) < 1e-3  # Eq. (25) holds on the contact plant
    assert qds[-1][0] > 0.005 and qds[-1][THETA] > 0.1  # it did move


def test_generated_dynamics_equal_the_multibody_plant(model: RigidModel) -> None:
    """M and c from tools/generate_rigid_dynamics.py agree with Drake's plant at random states."""
    assert model.uses_generated_code  # the default model is the generated one
    rng = np.random.default_rng(11)
    for _ in range(20):
        q = rng.uniform(-3.0, 3.0, size=9)
        qdot = rng.uniform(-5.0, 5.0, size=9)
        m, c = model.mass_matrix_and_bias(q, qdot)
        m_ref, c_ref = model.mass_matrix_and_bias_mbp(q, qdot)
        np.testing.assert_allclose(m, m_ref, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(c, c_ref, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(model.mass_matrix(q), m_ref, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(model.bias(q, qdot), c_ref, rtol=1e-12, atol=1e-12)
        _, _, n, pm, pc = model.controller_terms(q, qdot)
        n_ref = null_space_basis(q, ROBOT)
        np.testing.assert_array_equal(n, n_ref)
        np.testing.assert_allclose(pm, n_ref.T @ m_ref, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(pc, n_ref.T @ c_ref, rtol=1e-12, atol=1e-12)


def test_the_interpreted_generated_dynamics_equal_the_compiled() -> None:
    from etg_drake.plant import _generated_rigid

    rng = np.random.default_rng(3)
    q, v = rng.normal(size=9), rng.normal(size=9)
    outs = []
    for fn in (_generated_rigid.rigid_dynamics_into, rigid_model._GENERATED):
        arrays = (np.empty((9, 9)), np.empty(9))
        fn(q, v, *arrays)
        outs.append(arrays)
    for interpreted, compiled in zip(*outs, strict=True):
        np.testing.assert_allclose(interpreted, compiled, rtol=1e-13, atol=1e-14)


def test_the_controller_and_the_plant_share_one_friction_formula(model: RigidModel) -> None:
    """The rigid model's friction (compiled) is the plant's Coulomb + viscous parts (numpy), Eq. (26)."""
    qd = np.random.default_rng(5).uniform(-8.0, 8.0, size=9)
    f = model.friction(qd)
    np.testing.assert_allclose(
        f[[PHI1, PHI2]], wheel_friction_torque(qd[[PHI1, PHI2]], ROBOT, model.v_s), rtol=1e-14, atol=1e-18
    )
    assert np.count_nonzero(f) == 2


def test_another_model_uses_the_plant_not_the_generated_code() -> None:
    """A changed parameter changes the fingerprint: M and c then come from the MultibodyPlant."""
    heavier = RigidModel(dataclasses.replace(RobotParams(), m_p=RobotParams().m_p + 1.0))
    assert not heavier.uses_generated_code
    default = RigidModel()
    q = np.array([0.1, 0.2, 0.3, 0.0, 0.0, 0.2, -0.4, 0.6, 0.1])
    qd = np.linspace(-1.0, 1.0, 9)
    m_heavy, _ = heavier.mass_matrix_and_bias(q, qd)
    np.testing.assert_allclose(m_heavy, heavier.mass_matrix_and_bias_mbp(q, qd)[0])
    assert heavier.total_mass() == pytest.approx(default.total_mass() + 1.0)
    assert m_heavy[0, 0] == pytest.approx(default.mass_matrix(q)[0, 0] + 1.0)


def test_the_rigid_model_carries_the_reflected_rotor_inertia(model: RigidModel) -> None:
    """M(q) − M(q) without rotors is J_m n² on q₁…q₄'s diagonal and zero elsewhere (the arm's motors)."""
    from etg_drake.plant.sdf import reflected_inertia

    bare = RigidModel(plant_params=PlantParams(rotor_inertia=[0.0] * 4))
    assert model.uses_generated_code and not bare.uses_generated_code
    for q, _ in _random_states(3):
        diff = model.mass_matrix(q) - bare.mass_matrix(q)
        np.testing.assert_allclose(diff[5:, 5:], np.diag(reflected_inertia(PlantParams())), atol=1e-12)
        diff[5:, 5:] = 0.0
        np.testing.assert_allclose(diff, 0.0, atol=1e-12)
