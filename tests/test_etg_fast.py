"""``etg_fast`` (not in the paper) piece by piece against its math, its blocks with fixed contexts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from etg_drake._jit import interpreted
from etg_drake.coordinates import N_CONTROLS, N_Q
from etg_drake.errors import ConfigError
from etg_drake.generators.etg_fast import EtgFastConfig
from etg_drake.ideal_report import PAPER_Q0, PAPER_TARGET
from etg_drake.model import stopping_bound as sb
from etg_drake.model.constraints import null_space_basis
from etg_drake.model.error_block import ErrorTermsEvaluator
from etg_drake.model.lookahead import predicted_step
from etg_drake.model.time_warp import N_COEF_ROWS, warp_directions_and_error_into, warped_acceleration
from etg_drake.model.tracking import reference_step
from etg_drake.model.virtual_control import least_violating, safety_margins
from etg_drake.model.warp_control import braking_interval, select_warp, torque_terms
from etg_drake.params import ControllerParams, RobotParams
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.scenario import load_scenario

ROBOT, CTRL = RobotParams(), ControllerParams()
LO, HI = safety_margins(np.array([-0.2, -0.2]), np.array([0.2, 0.2]), 0.1)
IDX = np.array([0, 1], dtype=np.int64)
TARGET = np.array(PAPER_TARGET)
RIGID = RigidModel(ROBOT)


def alpha_exists(gh: np.ndarray, c: np.ndarray, d: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Brute force over z: whether the α-intervals of the controls, [(lo − f) / ĝ, (hi − f) / ĝ] (ends
    swapped for ĝ < 0; for ĝ = 0 the torque itself inside), f = z c + d, have a common point."""
    f = z[:, None] * c[None, :] + d[None, :]
    lo_a, hi_a = np.full(z.shape, -np.inf), np.full(z.shape, np.inf)
    for k in range(gh.size):
        if gh[k] == 0.0:
            bad = (f[:, k] < LO[k]) | (f[:, k] > HI[k])
            hi_a[bad] = -np.inf
            continue
        ends = np.sort(np.stack([(LO[k] - f[:, k]) / gh[k], (HI[k] - f[:, k]) / gh[k]]), axis=0)
        lo_a, hi_a = np.maximum(lo_a, ends[0]), np.minimum(hi_a, ends[1])
    return lo_a <= hi_a


@pytest.mark.parametrize("seed", range(6))
def test_the_speed_limit_is_the_largest_speed_at_which_some_rate_meets_the_margins(seed: int) -> None:
    rng = np.random.default_rng(seed)
    gh = rng.normal(scale=0.3, size=2)
    c = rng.normal(scale=0.1, size=2)
    d = rng.normal(scale=0.02, size=2)
    z_max = sb.speed_limit(gh, c, d, LO, HI, 25.0)
    grid = np.linspace(0.0, 25.0, 250001)
    ok = alpha_exists(gh, c, d, grid)
    assert 0.0 <= z_max <= 25.0
    assert np.all(ok[grid <= z_max - 1e-9]) and not np.any(ok[grid > z_max + 2e-4])


def test_the_deepest_rate_and_the_held_limit() -> None:
    gh, c, d = np.array([0.4, 0.3]), np.array([-0.05, -0.04]), np.array([0.01, 0.01])
    for z in (0.0, 1.0, 4.0, 9.0):
        a = sb.deepest_rate(gh, c, d, LO, HI, z)
        tau = a * gh + z * c + d
        assert np.all(tau >= LO - 1e-12) and np.all(tau <= HI + 1e-12)
        assert np.any(np.isclose(tau, LO) | np.isclose(tau, HI))  # a margin binds at the deepest rate
        assert not np.all(((a - 1e-6) * gh + z * c + d >= LO) & ((a - 1e-6) * gh + z * c + d <= HI))
    # at large z the flow brakes harder than the margins allow: σ is forced up (a positive deepest rate)
    assert sb.deepest_rate(gh, c, d, LO, HI, 9.0) > 0.0
    z_held = sb.held_limit(gh, c, d, LO, HI, 9.0)
    assert 0.0 < z_held < 9.0
    assert (
        sb.deepest_rate(gh, c, d, LO, HI, z_held) <= 1e-9 < sb.deepest_rate(gh, c, d, LO, HI, z_held + 1e-3)
    )
    assert sb.deepest_rate(np.zeros(2), c, d, LO, HI, 1.0) == -math.inf  # nothing depends on α
    assert sb.deepest_rate(np.zeros(2), c, np.array([0.5, 0.0]), LO, HI, 1.0) == math.inf


def test_the_braking_curve_brakes_at_the_counted_share_into_a_dip() -> None:
    """A path whose speed limit is σ² = 4 but for one point where it is 1, with nothing else to brake:
    before the dip the curve is 1 + 2 κ |α_min| (i_dip − i) Δs exactly."""
    n, i_dip, ds, frac = 80, 50, 0.05, 0.8
    gh = np.tile([0.5, 0.4], (n, 1))
    c = np.zeros((n, 2))
    d = np.zeros((n, 2))
    c[i_dip] = [HI[0], HI[1]]  # there the torque does not depend on α, and σ² c ≤ hi for σ² ≤ 1
    gh[i_dip] = 0.0
    z = np.empty(n)
    sb.braking_curve_into(gh, c, d, LO, HI, ds, 4.0, frac, 1.0, n, z)
    a_min = sb.deepest_rate(gh[0], c[0], d[0], LO, HI, 1.0)  # −0.18 / 0.5: the first wheel binds
    assert a_min == pytest.approx(LO[0] / 0.5)
    assert z[i_dip] == pytest.approx(1.0)
    for i in range(i_dip):
        assert z[i] == pytest.approx(min(4.0, 1.0 - 2.0 * frac * a_min * (i_dip - i) * ds))
    np.testing.assert_allclose(z[i_dip + 1 :], 4.0)
    limits = np.array([sb.speed_limit(gh[i], c[i], d[i], LO, HI, 4.0) for i in range(n)])
    assert np.all(z <= limits + 1e-12)


def test_where_the_margins_force_the_speed_up_the_curve_lies_below_by_the_forced_rise() -> None:
    """A flow that brakes harder than the margins allow, less and less towards the horizon's end (as the
    TG's exponential approach does in the flow's own time): the curve ends where σ can be held, and
    before that lies below by the rise the margins force, z_i = z_{i+1} − 2 α_min Δs."""
    n, ds = 40, 0.05
    gh = np.tile([0.4, 0.3], (n, 1))
    fade = np.linspace(1.0, 0.1, n)[:, None]
    c = np.array([-0.05, -0.04])[None, :] * fade
    d = np.tile([0.01, 0.01], (n, 1))
    z = np.empty(n)
    sb.braking_curve_into(gh, c, d, LO, HI, ds, 16.0, 0.8, 1.0, n, z)
    assert z[-1] == pytest.approx(sb.held_limit(gh[-1], c[-1], d[-1], LO, HI, 16.0))
    forced = 0
    for i in range(n - 1):
        a = sb.deepest_rate(gh[i], c[i], d[i], LO, HI, z[i + 1])
        if a > 0.0:
            forced += 1
            assert z[i] == pytest.approx(z[i + 1] - 2.0 * a * ds)
        assert z[i] <= z[i + 1] + 1e-12
    assert forced > n // 2  # all but the last few, where σ_max can be held


def test_the_compiled_kernels_and_the_interpreted_agree() -> None:
    rng = np.random.default_rng(3)
    n = 30
    gh, c, d = (
        rng.normal(scale=0.3, size=(n, 2)),
        rng.normal(scale=0.1, size=(n, 2)),
        rng.normal(scale=0.01, size=(n, 2)),
    )
    for z_end in (math.inf, 0.0):  # a complete horizon, one still growing (at rest at its end)
        z1, z2 = np.empty(n), np.empty(n)
        sb.braking_curve_into(gh, c, d, LO, HI, 0.05, 16.0, 0.8, 1.0, n, z1, z_end)
        interpreted(sb.braking_curve_into)(gh, c, d, LO, HI, 0.05, 16.0, 0.8, 1.0, n, z2, z_end)
        np.testing.assert_array_equal(z1, z2)
        assert (z1[-1] == 0.0) == (z_end == 0.0)


def rigid_state(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(x, coef of TW-18 at x) at a random moving state (A q̇ = 0)."""
    rng = np.random.default_rng(seed)
    q = np.array(PAPER_Q0) + rng.normal(scale=0.2, size=N_Q)
    qdot = null_space_basis(q, ROBOT) @ rng.normal(scale=2.0, size=N_CONTROLS)
    x = np.concatenate([q, qdot])
    _, coef = predicted_step(ErrorTermsEvaluator(TARGET, ROBOT, CTRL), RIGID, x, 1.0, 1e-3, False)
    return x, coef


@pytest.mark.parametrize("seed", range(3))
def test_the_rate_interval_is_eq20_for_the_torque_with_beta_tied_to_the_rate(seed: int) -> None:
    """τ(σ, α) = α g / σ + σ a_V + σ² a_P + b (F-18) is (TW-18) at β = α / σ; the interval's ends put a
    limited torque on its margin (or |β| on its bound)."""
    _, coef = rigid_state(seed)
    n_c = N_CONTROLS
    sigma, brake = 1.3, 50.0
    a_lo, a_hi, g, f = sb.rate_interval(coef, IDX, LO, HI, sigma, brake)

    def tau(alpha: float) -> np.ndarray:
        beta = alpha / sigma
        rows = [coef[r * n_c + IDX] for r in range(N_COEF_ROWS)]
        return beta * rows[0] + sigma * rows[1] + sigma**2 * rows[2] + rows[3]

    if a_lo <= a_hi:
        for a in (a_lo, a_hi):
            t = tau(a)
            np.testing.assert_allclose(t, a * g + f, atol=1e-12)
            assert np.all(t >= LO - 1e-9) and np.all(t <= HI + 1e-9)
            on_margin = np.any(np.isclose(t, LO, atol=1e-9) | np.isclose(t, HI, atol=1e-9))
            assert on_margin or math.isclose(abs(a) / sigma, brake)


def test_the_unit_speed_terms_give_the_torque_at_any_speed_with_the_coulomb_friction_held() -> None:
    """τ(σ, α) ≈ α ĝ + σ² c + d from the terms at (q, q̇ / σ) against (TW-18) at (q, q̇) itself: ĝ exact,
    the rest but for the viscous friction, which the terms read as quadratic in the speed."""
    x, coef = rigid_state(0)
    ev = ErrorTermsEvaluator(TARGET, ROBOT, CTRL)
    viscous = ROBOT.r**2 * ROBOT.mu_v * np.abs(x[N_Q + 3 : N_Q + 5])  # r² μ_v |φ̇| at the state
    for sigma in (0.5, 2.0, 4.0):
        xu = x.copy()
        xu[N_Q:] /= sigma
        _, coef_u = predicted_step(ev, RIGID, xu, 1.0, 1e-3, False)
        terms = np.empty(6)
        sb.point_terms_into(coef_u, RIGID.coulomb_controls(xu[N_Q:]), IDX, terms, 0, 2)
        gh, c, d = terms[:2], terms[2:4], terms[4:]
        exact_g, exact_f = sb.rate_interval(coef, IDX, LO, HI, sigma, 50.0)[2:]
        np.testing.assert_allclose(gh, exact_g, rtol=1e-12)
        # the Coulomb part held: at unit speed as at speed σ, up to tanh's saturation (8 % at σ = 4)
        coulomb = RIGID.coulomb_controls(x[N_Q:])[IDX]
        np.testing.assert_allclose(d, coulomb, rtol=0.1)
        error = np.abs(0.7 * gh + sigma**2 * c + d - (0.7 * exact_g + exact_f))
        budget = viscous * abs(sigma - 1.0) + np.abs(d - coulomb) + 1e-12
        assert np.all(error <= budget), (sigma, error, budget)


def test_the_warp_with_beta_tied_to_the_rate_keeps_the_tgs_path() -> None:
    """The path-consistency of (TW) with β = σ̇ / σ in the ideal model: the warped run at a varying
    σ(t) = 1 + 0.6 sin 2t passes through the TG's own states q(s) at s = ∫ σ dt (the flow at unit
    speed), up to the steps' first-order error (halved with the step); with β left at 0, as
    ``etg_timewarp``'s VCC may leave it, the motion leaves the TG's path (by radians)."""
    ev = ErrorTermsEvaluator(TARGET, ROBOT, CTRL)
    x0 = np.concatenate([np.array(PAPER_Q0), np.zeros(N_Q)])

    def step(x: np.ndarray, sigma: float, beta: float, h: float) -> np.ndarray:
        d = np.empty(3 * N_Q)
        warp_directions_and_error_into(ev, x, d, np.empty(N_Q))
        return reference_step(x, warped_acceleration(d, x[N_Q:], sigma, beta), h)

    def worst(h: float, tied: bool) -> float:
        n = int(3.0 / h)
        tg, s_grid, x = [x0], [0.0], x0
        for _ in range(int(1.6 * n)):  # the TG at unit speed, far enough in s
            x = step(x, 1.0, 0.0, h)
            tg.append(x)
            s_grid.append(s_grid[-1] + h)
        tg_q = np.array(tg)[:, :N_Q]
        x, s, err = x0.copy(), 0.0, 0.0
        for k in range(n):
            t = k * h
            sigma = 1.0 + 0.6 * math.sin(2.0 * t)
            x = step(x, sigma, 1.2 * math.cos(2.0 * t) / sigma if tied else 0.0, h)
            s += sigma * h
            q_tg = np.array([np.interp(s, s_grid, tg_q[:, j]) for j in range(N_Q)])
            err = max(err, float(np.max(np.abs(x[:N_Q] - q_tg))))
        return err

    coarse, fine = worst(2e-3, True), worst(1e-3, True)
    assert fine < 0.01 and 1.8 < coarse / fine < 2.2, (coarse, fine)
    assert worst(2e-3, False) > 1.0


def test_choose_rate_closes_the_gap_within_the_rate_bound_and_the_margins() -> None:
    # a moving state's coefficients [g; a_V; a_P; b] (the wheels; the arm's controls unlimited)
    coef = np.zeros(N_COEF_ROWS * N_CONTROLS)
    coef[[0, 1]] = [0.2, 0.15]  # g = P M q̇
    coef[[N_CONTROLS, N_CONTROLS + 1]] = [0.02, 0.01]
    coef[[2 * N_CONTROLS, 2 * N_CONTROLS + 1]] = [0.05, 0.04]
    coef[[3 * N_CONTROLS, 3 * N_CONTROLS + 1]] = [0.01, -0.02]
    sigma, h, shaping = 0.8, 1e-3, 0.0744
    a_lo, a_hi, g, _ = sb.rate_interval(coef, IDX, LO, HI, sigma, 50.0)
    assert a_lo < 0.0 < a_hi
    step = float(np.min(HI - LO)) / float(np.max(np.abs(g))) * h / shaping
    # no rate bound: the gap closed over ten periods (or the interval's end)
    a, ok, shaped = sb.choose_rate(coef, IDX, LO, HI, sigma, sigma + 0.01, 0.0, 4.0, 0.0, 50.0, 0.0, h)
    assert ok and not shaped and a == pytest.approx(min(max(0.01 / (10 * h), a_lo), a_hi))
    # with it: at most one step from the last rate (inside the interval)
    a, ok, shaped = sb.choose_rate(coef, IDX, LO, HI, sigma, 3.0, 0.0, 4.0, 0.0, 50.0, shaping, h)
    assert ok and shaped and a == pytest.approx(min(step, a_hi))
    # the margins first: a last rate far outside the interval is not followed
    a, ok, _ = sb.choose_rate(coef, IDX, LO, HI, sigma, 3.0, 0.0, 4.0, a_hi + 100.0, 50.0, shaping, h)
    assert ok and a == pytest.approx(a_hi)
    # never above σ_max
    a, _, _ = sb.choose_rate(coef, IDX, LO, HI, 3.9999, 10.0, 0.0, 4.0, 0.0, 50.0, 0.0, h)
    assert 3.9999 + h * a <= 4.0 + 1e-12


def test_the_config_is_validated_by_field() -> None:
    sc = load_scenario(data="generator: !EtgFastConfig {sigma_max: 6.0, shaping_time_s: 0.0}\n")
    assert sc.generator_name == "etg_fast" and sc.generator_config == EtgFastConfig(
        sigma_max=6.0, shaping_time_s=0.0
    )
    assert load_scenario(data="generator: etg_fast\n").generator_config == EtgFastConfig()
    for text, field in (
        ("{sigma_max: 30.0}", "generator.sigma_max"),
        ("{stopping_fraction: 1.5}", "generator.stopping_fraction"),
        ("{horizon_steps: 1}", "generator.horizon_steps"),
        ("{bound_margin: 0.7}", "generator.bound_margin"),
        ("{sigma_floor: 1.0}", "generator.sigma_floor"),
        ("{shaping_time_s: -1.0}", "generator.shaping_time_s"),
    ):
        with pytest.raises(ConfigError) as err:
            load_scenario(data=f"generator: !EtgFastConfig {text}\n")
        assert err.value.field == field


def test_stop_and_restart_choose_from_the_time_warps_feasible_sets() -> None:
    coef = np.zeros(N_COEF_ROWS * N_CONTROLS)
    coef[[0, 1]] = [0.2, 0.15]
    coef[[2 * N_CONTROLS, 2 * N_CONTROLS + 1]] = [0.05, 0.04]
    coef[[3 * N_CONTROLS, 3 * N_CONTROLS + 1]] = [0.17, 0.12]  # moving fast: b near the upper margin
    sigma, beta, ok = sb.stop_warp(coef, IDX, LO, HI, 0.02, 1.0, 50.0)
    tau = beta * coef[[0, 1]] + coef[[3 * N_CONTROLS, 3 * N_CONTROLS + 1]] + sigma**2 * coef[[12, 13]]
    assert ok and beta < 0.0 and 0.02 <= sigma <= 1.0
    assert np.all(tau >= LO - 1e-9) and np.all(tau <= HI + 1e-9)
    # β is the deepest braking that meets the margins at the σ returned
    _, w_hi = braking_interval(coef, IDX, LO, HI, sigma, 50.0)
    assert beta == pytest.approx(-50.0 * w_hi, rel=1e-12)
    # where select_warp's σ lies below the floor (here σ = 0: the TG's pull, σ a_V, adds to the
    # braking torque, so it brakes deepest without it), the braking is the deepest at the floor:
    # select_warp's β there would miss the margins by σ a_V (0.02 N·m)
    pull = coef.copy()
    pull[[N_CONTROLS, N_CONTROLS + 1]] = [-1.0, -0.8]
    chosen = select_warp(pull, IDX, LO, HI, 0.02, -50.0, 50.0, 1.0)
    sigma_f, beta_f, ok_f = sb.stop_warp(pull, IDX, LO, HI, 0.02, 1.0, 50.0)
    assert chosen.sigma == 0.0 and ok_f and sigma_f == 0.02
    missed = chosen.beta * pull[[0, 1]] + torque_terms(pull, IDX, sigma_f)[1]
    assert missed.min() == pytest.approx(LO[0] - 0.02, abs=1e-4)  # σ a_V + σ² a_P past the margin
    tau_f = beta_f * pull[[0, 1]] + torque_terms(pull, IDX, sigma_f)[1]
    assert tau_f.min() == pytest.approx(LO[0], abs=1e-12) and np.all(tau_f <= HI)
    assert beta_f == pytest.approx(-50.0 * braking_interval(pull, IDX, LO, HI, 0.02, 50.0)[1], rel=1e-12)
    # where no braking meets the margins at the floor (select_warp's pair at σ = 0 does), the least-
    # violating braking there, counted infeasible
    lifted = np.zeros(N_COEF_ROWS * N_CONTROLS)
    lifted[0] = 0.2
    lifted[[N_CONTROLS, N_CONTROLS + 1]] = [0.0, -10.0]
    lifted[[2 * N_CONTROLS, 2 * N_CONTROLS + 1]] = [-0.05, 10.0]
    lifted[3 * N_CONTROLS] = 0.17
    assert select_warp(lifted, IDX, LO, HI, 0.02, -50.0, 50.0, 1.0).feasible
    sigma_e, beta_e, ok_e = sb.stop_warp(lifted, IDX, LO, HI, 0.02, 1.0, 50.0)
    g, f = torque_terms(lifted, IDX, sigma_e)
    assert sigma_e == 0.02 and not ok_e
    assert beta_e == pytest.approx(-50.0 * least_violating(-50.0 * g, f, LO, HI), rel=1e-12)
    # at rest (g = 0, b = 0) σ is the largest at which σ² a_P stays inside: √(0.18 / 0.05)
    coef[[0, 1, 3 * N_CONTROLS, 3 * N_CONTROLS + 1]] = 0.0
    assert sb.restart_speed(coef, IDX, LO, HI, 4.0) == pytest.approx(math.sqrt(0.18 / 0.05))
    assert sb.restart_speed(coef, IDX, LO, HI, 1.0) == pytest.approx(1.0)


def fast_blocks(tracking: bool = False, goal_moves: bool = False):  # type: ignore[no-untyped-def]
    """etg_fast's blocks on the paper's scenario (with a goal jump: their ``target`` inputs)."""
    from etg_drake.diagram import build_diagram
    from etg_drake.events import Events, GoalJump
    from etg_drake.params import TrackingParams
    from etg_drake.scenario import paper_scenario

    ctrl = ControllerParams(tracking=TrackingParams(enabled=tracking))
    events = Events([GoalJump(1.0, [2.0, 1.5, 0.3])]) if goal_moves else Events()
    built = build_diagram(paper_scenario("etg_fast", controller=ctrl, events=events))
    return built.blocks.generator


def test_the_vcc_block_is_choose_rate_on_its_inputs_with_sigma_as_a_state() -> None:
    vcc = fast_blocks().warp_control
    ctx = vcc.CreateDefaultContext()
    coef = np.zeros(N_COEF_ROWS * N_CONTROLS)
    coef[[0, 1]] = [0.2, 0.15]
    coef[[N_CONTROLS, N_CONTROLS + 1]] = [0.02, 0.01]
    coef[[2 * N_CONTROLS, 2 * N_CONTROLS + 1]] = [0.05, 0.04]
    coef[[3 * N_CONTROLS, 3 * N_CONTROLS + 1]] = [0.01, -0.02]
    last = vcc.initial_state()
    last[0], last[6] = 0.8, 2.0  # σ and α of the last step, its ramp done
    x = np.concatenate([np.array(PAPER_Q0), np.full(N_Q, 0.5)])
    for name, value in (("coef", coef), ("bound", [2.0, 0.0]), ("last", last), ("state", x)):
        vcc.GetInputPort(name).FixValue(ctx, value)
    out = vcc.GetOutputPort("control").Eval(ctx)
    sigma = 0.8 + 1e-3 * 2.0
    cfg = EtgFastConfig()
    alpha, ok, shaped = sb.choose_rate(
        coef, IDX, LO, HI, sigma, 2.0 * (1 - cfg.bound_margin), 0.0, cfg.sigma_max, 2.0, cfg.brake_rate_max,
        cfg.shaping_time_s, 1e-3,
    )  # fmt: skip
    assert ok
    np.testing.assert_allclose(out[[0, 1, 3, 6]], [sigma, alpha / sigma, sigma**2, alpha], rtol=1e-12)
    assert out[5] == float(shaped)


def test_a_ramp_step_is_lowered_to_what_the_margins_allow_at_that_steps_state() -> None:
    """At rest (g = 0, b = 0) σ² a_P meets the first wheel's margin at σ² = 0.18 / 0.05; a ramp step
    asking more (the ramp's σ chosen where the state was another) gets that σ, one asking less its own."""
    vcc = fast_blocks().warp_control
    ctx = vcc.CreateDefaultContext()
    coef = np.zeros(N_COEF_ROWS * N_CONTROLS)
    coef[[2 * N_CONTROLS, 2 * N_CONTROLS + 1]] = [0.05, 0.04]
    x = np.concatenate([np.array(PAPER_Q0), np.zeros(N_Q)])
    for sigma_start, capped in ((3.0, True), (1.0, False)):
        last = vcc.initial_state()
        last[0], last[8], last[9] = 0.5, sigma_start, 0.5  # half-way through a ramp to σ_start
        for name, value in (("coef", coef), ("bound", [4.0, 0.0]), ("last", last), ("state", x)):
            vcc.GetInputPort(name).FixValue(ctx, value)
        out = vcc.GetOutputPort("control").Eval(ctx)
        ramp = 0.5 + CTRL.period / EtgFastConfig().shaping_time_s
        own = sigma_start * math.sqrt(ramp)
        assert (own > math.sqrt(0.18 / 0.05)) == capped
        assert out[0] == pytest.approx(math.sqrt(0.18 / 0.05) if capped else own, rel=1e-9)
        assert out[9] == pytest.approx(ramp)


def _expected_bound(z: np.ndarray, s: float, sigma: float, cfg: EtgFastConfig) -> float:
    """σ_bound of the curve ``z`` at the progress ``s``: its square root there, or a ramp's delay ahead
    where it is lower there (0 past the curve's last point, where it ends at rest)."""

    def at(p: float) -> float:
        if p >= len(z) - 1:
            return max(float(z[-1]), 0.0)
        i = int(p)
        return float((1 - (p - i)) * z[i] + (p - i) * z[i + 1])

    here = at(s / cfg.horizon_step_s)
    ahead = at((s + sigma * cfg.shaping_time_s) / cfg.horizon_step_s)
    return math.sqrt(max(min(here, ahead), 0.0))


def test_the_stopping_bound_block_grows_its_first_horizon_a_point_a_period_ending_at_rest() -> None:
    """From its first update (at a start, after the ramp) it predicts one point a period from
    x_p = [q; q̇ / σ], as the model's functions compute them; while the horizon grows, the bound is the
    braking curve over the points predicted so far, at rest at the last one; once all are predicted, the
    curve over the whole horizon, its last point held (:func:`braking_curve_into`'s terminal)."""
    bound = fast_blocks(tracking=True).stopping_bound
    ctx = bound.CreateDefaultContext()
    cfg = EtgFastConfig()
    x = np.concatenate([np.array(PAPER_Q0), np.zeros(N_Q)])
    x[N_Q:] = null_space_basis(x[:N_Q], ROBOT) @ np.array([2.0, 2.5, 0.0, 0.0, 0.0, 0.0])  # the wheels turn
    sigma = 0.5
    bound.GetInputPort("state").FixValue(ctx, x)
    bound.GetInputPort("warp").FixValue(ctx, [sigma, 0.0, 1.0])
    bound.GetInputPort("paused").FixValue(ctx, [1.0, 0.0])
    # the same horizon by the model's functions
    ev = ErrorTermsEvaluator(TARGET, ROBOT, CTRL)
    n, k = cfg.horizon_steps, 2
    rows = np.empty(3 * n * k)
    xp = x.copy()
    xp[N_Q:] /= sigma
    for i in range(n):
        x_next, coef = predicted_step(ev, RIGID, xp, 1.0, cfg.horizon_step_s, False)
        sb.point_terms_into(coef, RIGID.coulomb_controls(xp[N_Q:]), IDX, rows, i * k, n * k)
        xp = x_next
    gh, c, d = (rows[r * n * k : (r + 1) * n * k].reshape(n, k) for r in range(3))
    values = bound.AllocateDiscreteVariables()
    seen = []
    for m in range(1, n + 1):
        bound.CalcForcedDiscreteVariableUpdate(ctx, values)
        ctx.SetDiscreteState(values)
        if m in (1, 2, 40, n - 1, n):
            z = np.empty(m)
            end = 0.0 if m < n else math.inf
            sb.braking_curve_into(gh, c, d, LO, HI, cfg.horizon_step_s, cfg.sigma_max**2,
                                  cfg.stopping_fraction, cfg.forced_factor, m, z, end)  # fmt: skip
            expected = _expected_bound(z, m * sigma * CTRL.period, sigma, cfg)
            out = values.get_vector(1).CopyToVector()
            assert out[0] == pytest.approx(expected, rel=1e-9, abs=1e-12)
            seen.append(out[0])
    assert seen[0] == 0.0 < seen[2] < seen[4]  # at rest a point ahead; the bound rises as the horizon grows
    # while VCC ramps σ in or has stopped the trajectory, the bound is σ_max and nothing is predicted
    bound.GetInputPort("paused").FixValue(ctx, [0.5, 0.0])
    bound.CalcForcedDiscreteVariableUpdate(ctx, values)
    np.testing.assert_allclose(values.get_vector(1).CopyToVector(), [cfg.sigma_max, 0.0])


def test_a_complete_horizon_recedes_and_a_goal_move_starts_a_growing_one() -> None:
    """After horizon_steps updates the horizon is complete (receding: the next one is predicted from
    k = 0 while it is in use, and it is replaced after as many updates again); a goal move starts a
    growing horizon at once, its first bound 0 (a one-point curve at rest)."""
    from etg_drake.systems.stopping_bound import GROWING, RECEDING

    bound = fast_blocks(tracking=True, goal_moves=True).stopping_bound
    ctx = bound.CreateDefaultContext()
    n = EtgFastConfig().horizon_steps
    x = np.concatenate([np.array(PAPER_Q0), np.zeros(N_Q)])
    x[N_Q:] = null_space_basis(x[:N_Q], ROBOT) @ np.array([2.0, 2.5, 0.0, 0.0, 0.0, 0.0])
    for name, value in (("state", x), ("warp", [0.5, 0.0, 1.0]), ("paused", [1.0, 0.0]), ("target", TARGET)):
        bound.GetInputPort(name).FixValue(ctx, value)
    values = bound.AllocateDiscreteVariables()
    at = 2 * N_Q

    def update() -> tuple[np.ndarray, np.ndarray]:
        bound.CalcForcedDiscreteVariableUpdate(ctx, values)
        ctx.SetDiscreteState(values)
        return values.get_vector(0).CopyToVector(), values.get_vector(1).CopyToVector()

    for _ in range(n):
        s, out = update()
    assert s[at + 3] == RECEDING and s[at] == 0.0
    curve = s[at + 4 + 3 * n * 2 : at + 4 + 3 * n * 2 + n].copy()
    s, out = update()
    assert s[at] == 1.0 and out[0] > 0.0  # the next horizon's first point; the complete one in use
    np.testing.assert_array_equal(s[at + 4 + 3 * n * 2 : at + 4 + 3 * n * 2 + n], curve)
    for _ in range(n - 1):
        s, out = update()
    assert s[at] == 0.0 and s[at + 3] == RECEDING and s[at + 2] == pytest.approx(s[at + 1])  # replaced
    bound.GetInputPort("target").FixValue(ctx, [2.0, 1.5, 0.3])  # the goal moves
    s, out = update()
    assert s[at + 3] == GROWING and s[at] == 1.0 and out[0] == 0.0
    np.testing.assert_array_equal(s[-3:], [2.0, 1.5, 0.3])
