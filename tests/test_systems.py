"""Each block of Figs. 1–2 alone, with a fixed context: its output is the pure function's."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import DiagramBuilder

from etg_drake.coordinates import N_Q, THETA
from etg_drake.model import tg_acceleration, tg_directions
from etg_drake.model.constraints import actuation_matrix, null_space_basis, pfaffian
from etg_drake.model.dynamic_model import control_projection, controls
from etg_drake.model.dynamic_parameters import dynamic_parameters
from etg_drake.model.kinematics import end_effector_position
from etg_drake.model.trajectory_generator import error_terms, scaled_acceleration
from etg_drake.model.transversality import transversality_direct
from etg_drake.model.virtual_control import (
    growth_coefficient,
    recover,
    safety_margins,
    select_virtual_control,
)
from etg_drake.params import ControllerParams, RobotParams
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.plant.youbot import add_youbot_plant
from etg_drake.systems import (
    DynamicModel,
    DynamicParameters,
    ErrorBlock,
    RigidModelBlock,
    StateProjection,
    TrajectoryGenerator,
    TrajectoryScaling,
    VirtualControlCalculator,
)
from etg_drake.systems.rigid_model import RigidModelTerms
from etg_drake.systems.signals import AffineControls, Directions, TrackingFeedback, size

ROBOT, CTRL = RobotParams(), ControllerParams()
TARGET = np.array([2.0, 1.0, 0.3])
RNG = np.random.default_rng(42)
Q = np.array([0.3, -0.2, 0.4, 1.0, 2.0, 0.1, -0.5, 0.6, 0.3])
QD = RNG.normal(size=N_Q)


@pytest.fixture(scope="module")
def rigid() -> RigidModel:
    return RigidModel(ROBOT)


def dyn_terms(rigid: RigidModel) -> RigidModelTerms:
    n, b = null_space_basis(Q, ROBOT), actuation_matrix()
    m, c, p = rigid.mass_matrix(Q), rigid.bias(Q, QD), control_projection(n, b)
    return RigidModelTerms(m, c, n, b, p, p @ m, p @ c)


def test_state_projection_maps_and_unwraps_heading() -> None:
    builder = DiagramBuilder()
    yb = add_youbot_plant(builder, ROBOT, accelerometer=False)
    proj = StateProjection(yb.state_map)
    ctx = proj.CreateDefaultContext()
    q = Q.copy()
    q[THETA] = 2 * math.pi + 0.4  # one full turn plus 0.4
    x = yb.from_paper(q, QD)
    proj.GetInputPort("plant_state").FixValue(ctx, x)
    held = np.zeros(2 * len(Q))
    held[THETA] = 2 * math.pi  # last sampled heading: a turn already made
    proj.GetInputPort("held").FixValue(ctx, held)
    np.testing.assert_allclose(proj.GetOutputPort("state").Eval(ctx), np.concatenate([q, QD]), atol=1e-12)
    proj.GetInputPort("held").FixValue(ctx, np.zeros(2 * len(Q)))  # no turn made yet
    assert proj.GetOutputPort("state").Eval(ctx)[THETA] == pytest.approx(0.4)


def _task_error(q: np.ndarray) -> np.ndarray:
    """e_I(q) = [k(q) − p_f; T(q)] of Eq. (10) from k of Eq. (24) and Eq. (9) evaluated literally."""
    return np.concatenate([end_effector_position(q, ROBOT) - TARGET, transversality_direct(q, ROBOT, CTRL)])


def test_error_block_equals_eq10_and_the_right_hand_sides_of_eq12() -> None:
    """The block against e = [k − p_f; T; A q̇] assembled here from the model's pure functions (not
    through ErrorTermsEvaluator), and v₁, v₂ of Eq. (12) from their derivatives along q̇ by central
    differences:
    ė_I = d/ds e_I(q + s q̇), v₁ = [d²/ds² e_I(q + s q̇); (d/ds A(q + s q̇)) q̇] at s = 0."""
    blk = ErrorBlock(TARGET, ROBOT, CTRL)
    ctx = blk.CreateDefaultContext()
    blk.GetInputPort("state").FixValue(ctx, np.concatenate([Q, QD]))
    e_ii = pfaffian(Q, ROBOT) @ QD
    e = np.concatenate([_task_error(Q), e_ii])
    np.testing.assert_allclose(blk.GetOutputPort("e").Eval(ctx), e, rtol=1e-12, atol=1e-12)

    h1, h2 = 1e-6, 1e-4
    e_rate = (_task_error(Q + h1 * QD) - _task_error(Q - h1 * QD)) / (2 * h1)
    e_curv = (_task_error(Q + h2 * QD) - 2 * _task_error(Q) + _task_error(Q - h2 * QD)) / h2**2
    a_rate = (pfaffian(Q + h1 * QD, ROBOT) - pfaffian(Q - h1 * QD, ROBOT)) / (2 * h1) @ QD
    v1 = np.concatenate([e_curv, a_rate])
    v_v = np.concatenate([CTRL.lambda_v * e_rate, np.zeros(3)])
    v_p = np.concatenate([CTRL.lambda_p * e[:6], np.zeros(3)])
    v_ii = np.concatenate([np.zeros(6), CTRL.lambda_ii * e_ii])
    terms = blk.GetOutputPort("terms").Eval(ctx)
    np.testing.assert_allclose(terms.error, e, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(terms.rhs[0], v1, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(terms.v2_parts, [v_v, v_p, v_ii], rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(terms.rhs[1], v_v + v_p + v_ii, rtol=1e-7, atol=1e-8)


def test_trajectory_generator_equals_eq12() -> None:
    blk = TrajectoryGenerator()
    ctx = blk.CreateDefaultContext()
    blk.GetInputPort("terms").FixValue(ctx, AbstractValue.Make(error_terms(Q, QD, TARGET, ROBOT, CTRL)))
    x1, x2 = tg_directions(Q, QD, TARGET, ROBOT, CTRL)
    np.testing.assert_allclose(
        blk.GetOutputPort("directions").Eval(ctx), np.concatenate([x1, x2]), rtol=1e-12
    )
    np.testing.assert_allclose(
        blk.GetOutputPort("qddot").Eval(ctx),
        tg_acceleration(Q, QD, TARGET, ROBOT, CTRL),
        rtol=1e-10,
        atol=1e-12,
    )


def test_rigid_model_block_equals_rigid_model(rigid: RigidModel) -> None:
    blk = RigidModelBlock(rigid)
    ctx = blk.CreateDefaultContext()
    blk.GetInputPort("state").FixValue(ctx, np.concatenate([Q, QD]))
    out = blk.GetOutputPort("dynamics").Eval(ctx)
    np.testing.assert_allclose(out.m, rigid.mass_matrix(Q))
    np.testing.assert_allclose(out.c, rigid.bias(Q, QD))
    np.testing.assert_allclose(out.n, null_space_basis(Q, ROBOT))
    np.testing.assert_allclose(out.p @ out.b, np.eye(6), atol=1e-14)
    np.testing.assert_allclose(out.p, control_projection(out.n, out.b), atol=1e-15)


def test_dynamic_parameters_equal_eq18_and_agree_with_eq15(rigid: RigidModel) -> None:
    blk = DynamicParameters()
    ctx = blk.CreateDefaultContext()
    x1, x2 = tg_directions(Q, QD, TARGET, ROBOT, CTRL)
    dyn = dyn_terms(rigid)
    blk.GetInputPort("directions").FixValue(ctx, np.concatenate([x1, x2]))
    blk.GetInputPort("dynamics").FixValue(ctx, AbstractValue.Make(dyn))
    a, b = blk.GetOutputPort("a").Eval(ctx), blk.GetOutputPort("b").Eval(ctx)
    np.testing.assert_array_equal(blk.GetOutputPort("ab").Eval(ctx), np.concatenate([a, b]))
    ea, eb = dynamic_parameters(dyn.m, dyn.c, dyn.p, x1, x2)
    np.testing.assert_allclose(a, ea)
    np.testing.assert_allclose(b, eb)
    for u in (0.0, 0.3, 1.0):  # τ(u) = a u + b is Eq. (15) applied to Eq. (17)
        tau = controls(dyn.m, dyn.c, dyn.p, scaled_acceleration(x1, x2, u))
        np.testing.assert_allclose(a * u + b, tau, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(tau, rigid.controls(Q, QD, scaled_acceleration(x1, x2, u)), rtol=1e-9)


def test_trajectory_scaling_equals_eq17() -> None:
    blk = TrajectoryScaling()
    ctx = blk.CreateDefaultContext()
    d = RNG.normal(size=2 * N_Q)
    blk.GetInputPort("directions").FixValue(ctx, d)
    blk.GetInputPort("u").FixValue(ctx, [0.25])
    np.testing.assert_allclose(blk.GetOutputPort("qddot").Eval(ctx), -(d[:N_Q] + 0.25 * d[N_Q:]))


def test_dynamic_model_equals_eq15(rigid: RigidModel) -> None:
    blk = DynamicModel()
    ctx = blk.CreateDefaultContext()
    qdd = RNG.normal(size=N_Q)
    dyn = dyn_terms(rigid)
    blk.GetInputPort("qddot").FixValue(ctx, qdd)
    blk.GetInputPort("dynamics").FixValue(ctx, AbstractValue.Make(dyn))
    np.testing.assert_allclose(blk.GetOutputPort("tau").Eval(ctx), rigid.controls(Q, QD, qdd), rtol=1e-9)


def vcc_context(blk: VirtualControlCalculator, a: np.ndarray, b: np.ndarray, dist: float, u_prev: float):  # type: ignore[no-untyped-def]
    ctx = blk.CreateDefaultContext()
    blk.GetInputPort("ab").FixValue(ctx, np.concatenate([a, np.zeros(4), b, np.zeros(4)]))
    e = np.zeros(N_Q)
    e[0] = dist
    blk.GetInputPort("e").FixValue(ctx, e)
    ctx.SetDiscreteState(np.array([u_prev, 0.0]))
    return ctx


def test_vcc_block_equals_eqs19_to_22_and_updates_its_state() -> None:
    blk = VirtualControlCalculator(CTRL)
    lo, hi = safety_margins(np.array(CTRL.tau_min), np.array(CTRL.tau_max), CTRL.eps_tau)
    a, b, dist, u_prev = np.array([2.3, 1.2]), np.array([0.0, 0.01]), 1.6, 0.05
    ctx = vcc_context(blk, a, b, dist, u_prev)
    u_rec = recover(u_prev, growth_coefficient(dist, CTRL.rho_min, CTRL.rho_max), CTRL.period)
    expected = select_virtual_control(a, b, lo, hi, u_rec).u
    assert blk.GetOutputPort("u").Eval(ctx)[0] == pytest.approx(expected)
    state = blk.AllocateDiscreteVariables()
    blk.CalcForcedDiscreteVariableUpdate(ctx, state)
    np.testing.assert_allclose(state.get_vector(0).CopyToVector(), [expected, 0.0])


def test_vcc_recovers_toward_one_at_the_rate_of_eq21() -> None:
    blk = VirtualControlCalculator(CTRL)
    a, b, dist = np.array([0.01, 0.01]), np.array([0.0, 0.0]), 0.3  # far inside the margins
    u = 0.2
    rho = growth_coefficient(dist, CTRL.rho_min, CTRL.rho_max)
    for _ in range(50):
        ctx = vcc_context(blk, a, b, dist, u)
        u_next = blk.GetOutputPort("u").Eval(ctx)[0]
        assert u_next == pytest.approx(1 - (1 - u) * math.exp(-CTRL.period / rho))
        u = u_next
    assert u == pytest.approx(1 - 0.8 * math.exp(-50 * CTRL.period / rho))


def test_vcc_counts_empty_intersections() -> None:
    blk = VirtualControlCalculator(CTRL)
    ctx = vcc_context(blk, np.array([0.0, 0.1]), np.array([0.5, 0.0]), 1.0, 1.0)
    state = blk.AllocateDiscreteVariables()
    blk.CalcForcedDiscreteVariableUpdate(ctx, state)
    assert state.get_vector(0).GetAtIndex(1) == 1.0


def test_signal_views_name_the_packed_ports() -> None:
    """The namedviews of the packed vectors: fields in port order, halves as write-through views."""
    assert size(Directions) == 2 * N_Q and size(AffineControls) == 12 and size(TrackingFeedback) == 18
    d = np.arange(2.0 * N_Q)
    view = Directions(d)
    assert view.e_inv_v1_theta == d[THETA] and view.e_inv_v2_x_c == d[N_Q]
    np.testing.assert_array_equal(view.e_inv_v2, d[N_Q:])
    view.e_inv_v1[:] = -1.0  # a view, not a copy
    assert np.all(d[:N_Q] == -1.0)
    ab = np.arange(12.0)
    assert AffineControls(ab).b_phi1 == 6.0 and AffineControls(ab).a_q4 == 5.0
    fb = TrackingFeedback(np.arange(18.0))
    assert fb.w_phi1 == 6.0 and fb.position_error[0] == 12.0 and fb.nu_ddot[-1] == 5.0
    for port_size, blk in (
        (size(Directions), TrajectoryGenerator().GetOutputPort("directions")),
        (size(AffineControls), DynamicParameters().GetOutputPort("ab")),
    ):
        assert blk.size() == port_size
