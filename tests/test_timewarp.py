"""The time-warped ETG (``etg_timewarp``, not in the paper) piece by piece against its math."""

from __future__ import annotations

import math

import numpy as np
import pytest

from etg_drake._jit import interpreted
from etg_drake.coordinates import N_CONTROLS, N_Q
from etg_drake.errors import ConfigError
from etg_drake.generators.etg_timewarp import EtgTimewarpConfig
from etg_drake.ideal_report import PAPER_Q0, PAPER_TARGET
from etg_drake.model.dynamic_model import controls_projected
from etg_drake.model.ideal import closed_form_error_profile, simulate_ideal
from etg_drake.model.lookahead import braking_rate, speed_bound
from etg_drake.model.time_warp import (
    N_COEF_ROWS,
    warp_coefficients_into,
    warp_directions,
    warped_acceleration,
)
from etg_drake.model.trajectory_generator import error_terms, generator_terms, tg_acceleration
from etg_drake.model.virtual_control import safety_margins
from etg_drake.model.warp_control import feasible_scales_into, select_warp
from etg_drake.params import ControllerParams, RobotParams, load_params
from etg_drake.scenario import load_scenario

ROBOT, CTRL = RobotParams(), ControllerParams()
LO, HI = safety_margins(np.array([-0.2, -0.2]), np.array([0.2, 0.2]), 0.1)
IDX = np.array([0, 1], dtype=np.int64)


def random_state(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    q = np.array(PAPER_Q0) + rng.normal(scale=0.2, size=N_Q)
    qdot = rng.normal(scale=0.3, size=N_Q)
    return q, qdot


def intervals(coef: np.ndarray, beta: float, lo: np.ndarray, hi: np.ndarray, idx: np.ndarray) -> np.ndarray:
    out = np.empty(2 * (4 * idx.size + 2))
    n = feasible_scales_into(coef, idx, lo, hi, beta, 1.0, 1e-12, out)
    return out[: 2 * n].reshape(n, 2)


def feasible_on_grid(coef: np.ndarray, beta: float, grid: np.ndarray, idx: np.ndarray) -> np.ndarray:
    n_c = coef.size // 4
    tau = (coef[3 * n_c + idx] + beta * coef[idx])[None, :] + grid[:, None] * (
        coef[n_c + idx][None, :] + grid[:, None] * coef[2 * n_c + idx][None, :]
    )
    return np.all((tau >= LO[: idx.size]) & (tau <= HI[: idx.size]), axis=1)


@pytest.mark.parametrize("seed", range(4))
def test_closed_form_feasible_set_matches_a_fine_grid(seed: int) -> None:
    """The σ-set of Eq. (20) for τ quadratic in σ (TW-18), against brute force over 5001 values of σ."""
    rng = np.random.default_rng(seed)
    grid = np.linspace(0.0, 1.0, 5001)
    kinds = {0: 0, 1: 0, 2: 0}
    for trial in range(150):
        coef = rng.normal(scale=0.3, size=N_COEF_ROWS * N_CONTROLS)
        if trial % 5 == 0:
            coef[2 * N_CONTROLS + IDX] = 0.0  # linear (the paper's damping)
        elif trial % 5 == 1:  # a dip below the margin in mid-range: two intervals
            p = float(rng.uniform(1.0, 3.0))
            coef[[2 * N_CONTROLS, N_CONTROLS, 3 * N_CONTROLS]] = [
                p,
                -p * rng.uniform(0.8, 1.2),
                rng.uniform(0, 0.15),
            ]
            coef[[1, N_CONTROLS + 1, 2 * N_CONTROLS + 1, 3 * N_CONTROLS + 1]] = 0.0
        beta = float(rng.uniform(-1.0, 0.0)) if trial % 3 == 0 else 0.0
        iv = intervals(coef, beta, LO, HI, IDX)
        kinds[min(len(iv), 2)] += 1
        in_set = np.zeros(grid.size, dtype=bool)
        for lo_j, hi_j in iv:
            in_set |= (grid >= lo_j) & (grid <= hi_j)
        brute = feasible_on_grid(coef, beta, grid, IDX)
        ends = iv.reshape(-1)
        near_end = (
            np.min(np.abs(grid[:, None] - ends[None, :]), axis=1) < 2.5e-4
            if ends.size
            else np.zeros_like(brute)
        )
        assert np.array_equal(in_set[~near_end], brute[~near_end])
        assert np.all(np.diff(ends) >= 0.0)  # sorted, disjoint
    assert kinds[0] > 0 and kinds[1] > 0 and kinds[2] > 0  # empty, one interval and several were exercised


def test_feasible_set_compiled_and_interpreted_agree() -> None:
    rng = np.random.default_rng(7)
    for _ in range(100):
        coef = rng.normal(scale=0.3, size=N_COEF_ROWS * N_CONTROLS)
        a, b = np.empty(20), np.empty(20)
        na = feasible_scales_into(coef, IDX, LO, HI, -0.2, 1.0, 1e-12, a)
        nb = interpreted(feasible_scales_into)(coef, IDX, LO, HI, -0.2, 1.0, 1e-12, b)
        assert na == nb
        np.testing.assert_allclose(a[: 2 * na], b[: 2 * nb], rtol=0, atol=1e-14)


@pytest.mark.parametrize("seed", range(3))
def test_select_warp_takes_the_largest_feasible_scale_not_above_the_recovering_value(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    grid = np.linspace(0.0, 1.0, 4001)
    for _ in range(200):
        coef = rng.normal(scale=0.3, size=N_COEF_ROWS * N_CONTROLS)
        x_rec = float(rng.uniform(0.0, 1.0))
        vc = select_warp(coef, IDX, LO, HI, x_rec, 0.0, 50.0)
        assert 0.0 <= vc.sigma <= 1.0 and -50.0 <= vc.beta <= 0.0
        tau = (
            vc.beta * coef[IDX]
            + coef[3 * N_CONTROLS + IDX]
            + vc.sigma * (coef[N_CONTROLS + IDX] + vc.sigma * coef[2 * N_CONTROLS + IDX])
        )
        if not vc.braked:
            assert vc.feasible and vc.beta == 0.0
            assert np.all(tau >= LO - 1e-9) and np.all(tau <= HI + 1e-9)
            ok = feasible_on_grid(coef, 0.0, grid, IDX)
            if vc.sigma <= x_rec:  # no feasible σ between the choice and x_rec
                assert not np.any(ok & (grid > vc.sigma + 1e-3) & (grid <= x_rec))
            else:  # the set lies above x_rec: its lowest point
                assert not np.any(ok & (grid < vc.sigma - 1e-3))
        else:
            assert not np.any(feasible_on_grid(coef, 0.0, grid, IDX))  # braking only when β = 0 has no σ
            if vc.feasible:
                assert np.all(tau >= LO - 1e-9) and np.all(tau <= HI + 1e-9)


def test_braking_restores_the_limits_when_the_velocity_terms_alone_break_them() -> None:
    """b alone is outside the margins on both wheels, no σ helps; β q̇ (g > 0 on both) brings τ back."""
    coef = np.zeros(N_COEF_ROWS * N_CONTROLS)
    coef[IDX] = [0.05, 0.04]  # g = P M q̇
    coef[3 * N_CONTROLS + IDX] = [0.3, 0.25]  # b
    coef[N_CONTROLS + IDX] = [0.02, 0.02]
    vc = select_warp(coef, IDX, LO, HI, 0.8, 0.0, 50.0)
    assert vc.braked and vc.feasible and vc.beta < 0.0
    tau = vc.beta * coef[IDX] + coef[3 * N_CONTROLS + IDX] + vc.sigma * coef[N_CONTROLS + IDX]
    assert np.all(tau <= HI + 1e-12) and np.isclose(np.max(tau - HI), 0.0, atol=1e-9)  # least braking
    # the paper's u (no β) cannot: the least-violating choice stays outside
    none = select_warp(coef, IDX, LO, HI, 0.8, 0.0, 0.0)
    assert not none.feasible


def test_directions_at_unit_scale_are_the_tg_and_the_error_dynamics_keep_zeta() -> None:
    """(TW) at σ = 1, β = 0 is Eq. (12); at any (σ, β), ë_I = (β − σΛ_V) ė_I − σ²Λ_P e_I and
    (d/dt) A q̇ = (β − Λ_II) A q̇, exactly."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, qdot = random_state(rng)
        target = np.array(PAPER_TARGET)
        d = warp_directions(error_terms(q, qdot, target, ROBOT, CTRL))
        np.testing.assert_allclose(
            warped_acceleration(d, qdot, 1.0, 0.0),
            tg_acceleration(q, qdot, target, ROBOT, CTRL),
            rtol=1e-9,
            atol=1e-9,
        )
        sigma, beta = float(rng.uniform(0, 1)), float(rng.uniform(-3, 0))
        qdd = warped_acceleration(d, qdot, sigma, beta)
        gt = generator_terms(q, qdot, target, ROBOT, CTRL)
        edot = gt.E @ qdot  # [ė_I; A q̇]
        eddot = gt.E @ qdd + gt.v1  # (d/dt) of ė_I and of A q̇
        lp, lv, lii = CTRL.lambda_p, CTRL.lambda_v, CTRL.lambda_ii
        np.testing.assert_allclose(
            eddot[:6], (beta - sigma * lv) * edot[:6] - sigma**2 * lp * gt.error[:6], rtol=1e-8, atol=1e-8
        )
        np.testing.assert_allclose(eddot[6:], (beta - lii) * edot[6:], rtol=1e-8, atol=1e-8)
        # the dense path (another split's solve, LU of E) gives the same directions
        dense = warp_directions(error_terms(q, qdot, target, ROBOT, CTRL)._replace(raw=None, dense=gt))
        np.testing.assert_allclose(dense, d, rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("paper_damping", [False, True])
def test_coefficients_give_the_torque_of_eq15(paper_damping: bool) -> None:
    """τ(σ, β) = β g + σ a_V + σ² a_P + b (TW-18) is P M q̈ + P c for q̈ of (TW)."""
    rng = np.random.default_rng(5)
    pm, pc = rng.normal(size=(N_CONTROLS, N_Q)), rng.normal(size=N_CONTROLS)
    d, qdot = rng.normal(size=3 * N_Q), rng.normal(size=N_Q)
    coef = np.empty(N_COEF_ROWS * N_CONTROLS)
    warp_coefficients_into(pm, pc, d, qdot, paper_damping, coef)
    g, av, ap, b = coef.reshape(N_COEF_ROWS, N_CONTROLS)
    for sigma, beta in ((0.3, -2.0), (1.0, 0.0), (0.0, -0.5)):
        tau = controls_projected(pm, pc, warped_acceleration(d, qdot, sigma, beta, paper_damping))
        np.testing.assert_allclose(tau, beta * g + sigma * av + sigma**2 * ap + b, rtol=1e-12, atol=1e-12)
    if paper_damping:
        assert np.all(ap == 0.0)


def test_no_overshoot_of_the_task_error_in_the_ideal_model_under_constant_scaling() -> None:
    """Ideal model, paper task, σ = 0.5 held: e_I(t) = f(σ t) e_I(0) with f of Eq. (11) (overdamped,
    monotonic); the paper's scaling u = 0.5 (ë + u(Λ_V ė + Λ_P e) = 0) does overshoot (ablation)."""
    target = np.array(PAPER_TARGET)
    sigma, dt, duration = 0.5, 0.01, 16.0

    def acc(q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        d = warp_directions(error_terms(q, qdot, target, ROBOT, CTRL))
        return warped_acceleration(d, qdot, sigma, 0.0)

    run = simulate_ideal(
        np.array(PAPER_Q0), target, ROBOT, CTRL, duration, dt=dt, record_every=10, acceleration=acc
    )
    err = run.tip - target
    f = closed_form_error_profile(sigma * run.t, CTRL.lambda_p, CTRL.lambda_v)
    np.testing.assert_allclose(err, f[:, None] * err[0][None, :], atol=2e-4)
    assert np.all(np.sign(err[:, :2]) == np.sign(err[0, :2]))  # x, y never cross the target
    dist = np.linalg.norm(err, axis=1)
    assert np.all(np.diff(dist) <= 1e-9)
    paper = simulate_ideal(np.array(PAPER_Q0), target, ROBOT, CTRL, duration, dt=dt, record_every=10, u=0.5)
    assert np.any(np.sign(paper.tip[:, 0] - target[0]) != np.sign(err[0, 0]))  # the paper's u overshoots


def test_speed_bound_and_braking_rate() -> None:
    assert speed_bound(np.array([0.1, -0.1]), LO, HI, 0.8) == 1.0
    lam = speed_bound(np.array([0.36, -0.05]), LO, HI, 0.8)  # 0.36 λ² = 0.8 · 0.18
    assert lam == pytest.approx(math.sqrt(0.8 * 0.18 / 0.36))
    assert speed_bound(np.array([0.0, -0.288]), LO, HI, 0.8) == pytest.approx(math.sqrt(0.5))
    assert braking_rate(1.0, 0.25) == 0.0
    assert braking_rate(0.5, 0.25) == pytest.approx(math.log(0.5) / 0.25)


def test_time_warp_parameters_load_and_are_validated_by_field() -> None:
    sc = load_scenario(data="generator: !EtgTimewarpConfig {damping: paper, brake_rate_max: 0}\n")
    assert sc.generator_name == "etg_timewarp" and isinstance(sc.generator, EtgTimewarpConfig)
    assert sc.generator.paper_damping and sc.generator.brake_rate_max == 0.0
    assert load_scenario(data="generator: etg_timewarp\n").generator_config == EtgTimewarpConfig()
    tw = load_params(EtgTimewarpConfig, data="lookahead_horizon_s: 0.0\n")
    assert tw.lookahead_steps() == 0 and EtgTimewarpConfig().lookahead_steps() == 20
    bad = {
        "damping: sqrt\n": "generator.damping",
        "brake_rate_max: 600\n": "generator.brake_rate_max",
        "lookahead_horizon_s: -1\n": "generator.lookahead_horizon_s",
        "lookahead_step_s: 1.0\n": "generator.lookahead_step_s",
        "lookahead_torque_fraction: 0\n": "generator.lookahead_torque_fraction",
        "brake_time_s: 0\n": "generator.brake_time_s",
        "rho_scale: 2\n": "generator.rho_scale",
    }
    for text, field in bad.items():
        with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
            load_scenario(data="generator: !EtgTimewarpConfig\n  " + text)
    tracked = load_scenario(data="generator: etg_timewarp\ncontroller: {tracking: {enabled: true}}\n")
    assert tracked.controller.tracking.enabled  # accepted: the warp closes on the reference model
    with pytest.raises(ConfigError, match="generator"):
        load_scenario(data="generator: warp\n")


def test_the_other_kernels_compiled_and_interpreted_agree() -> None:
    from etg_drake.model.time_warp import warp_rhs_into, warped_acceleration_into

    rng = np.random.default_rng(11)
    rhs, parts = rng.normal(size=(2, N_Q)), rng.normal(size=(3, N_Q))
    pm, pc = rng.normal(size=(N_CONTROLS, N_Q)), rng.normal(size=N_CONTROLS)
    d, qdot = rng.normal(size=3 * N_Q), rng.normal(size=N_Q)
    for k, args in (
        (warp_rhs_into, (rhs, parts)),
        (warp_coefficients_into, (pm, pc, d, qdot, False)),
        (warped_acceleration_into, (d, qdot, 0.7, -0.3, False)),
    ):
        shape = (
            (3, N_Q)
            if k is warp_rhs_into
            else (N_COEF_ROWS * N_CONTROLS if k is warp_coefficients_into else N_Q)
        )
        a, b = np.full(shape, np.nan), np.full(shape, np.nan)
        k(*args, a)  # type: ignore[operator]
        interpreted(k)(*args, b)  # type: ignore[operator]
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-13)
        assert np.all(np.isfinite(a))
