"""The virtual control of Eqs. (19)–(22) as pure functions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from etg_drake.model.virtual_control import (
    feasible_interval,
    growth_coefficient,
    least_violating,
    recover,
    safety_margins,
    select_virtual_control,
    worst_violation,
)

LO, HI = safety_margins(np.array([-0.2, -0.2]), np.array([0.2, 0.2]), 0.1)


def test_safety_margins_eq19() -> None:
    np.testing.assert_allclose(LO, [-0.18, -0.18])
    np.testing.assert_allclose(HI, [0.18, 0.18])
    lo, hi = safety_margins(np.array([-1.0]), np.array([3.0]), 0.5)
    np.testing.assert_allclose([lo[0], hi[0]], [0.0, 2.0])


def test_growth_coefficient_eq22_limits() -> None:
    assert growth_coefficient(0.0, 0.01, 10.0) == pytest.approx(0.01)
    assert growth_coefficient(50.0, 0.01, 10.0) == pytest.approx(10.0)
    assert growth_coefficient(1.0, 0.01, 10.0) == pytest.approx(10 - 9.99 * math.exp(-1))


def test_recovery_follows_eq21() -> None:
    # u = 1 − ρ u̇  ⇔  u̇ = (1 − u)/ρ: exact solution over dt
    u, rho, dt = 0.2, 2.0, 0.01
    assert recover(u, rho, dt) == pytest.approx(1 - 0.8 * math.exp(-dt / rho))
    # the discrete rate matches (1 − u)/ρ to first order
    assert (recover(u, rho, 1e-6) - u) / 1e-6 == pytest.approx((1 - u) / rho, rel=1e-5)
    assert recover(1.0, rho, dt) == 1.0


def test_no_violation_keeps_recovering_value() -> None:
    a, b = np.array([0.05, -0.05]), np.array([0.01, 0.0])
    vc = select_virtual_control(a, b, LO, HI, 0.7)
    assert vc == (0.7, True)
    assert select_virtual_control(a, b, LO, HI, 1.0).u == 1.0


def test_one_violation_puts_that_control_on_its_margin() -> None:
    a, b = np.array([2.0, 0.5]), np.array([0.0, 0.0])
    vc = select_virtual_control(a, b, LO, HI, 1.0)
    assert vc.feasible
    assert a[0] * vc.u + b[0] == pytest.approx(HI[0])
    assert abs(a[1] * vc.u + b[1]) < HI[1]


def test_several_violations_take_the_largest_u_of_the_intersection() -> None:
    a, b = np.array([2.0, -3.0]), np.array([0.05, 0.0])
    vc = select_virtual_control(a, b, LO, HI, 1.0)
    tau = a * vc.u + b
    assert np.all(tau <= HI + 1e-12) and np.all(tau >= LO - 1e-12)
    # the binding one is on its margin, and no larger u is feasible
    assert np.any(np.isclose(tau, HI) | np.isclose(tau, LO))
    assert worst_violation(vc.u + 1e-6, a, b, LO, HI) > 0


def test_recovering_value_below_the_feasible_set_takes_its_lowest_point() -> None:
    # b alone violates; only u ≥ 0.5 brings τ back inside
    a, b = np.array([-0.4, 0.0]), np.array([0.3, 0.0])
    u_lo, u_hi = feasible_interval(a, b, LO, HI)
    assert u_lo == pytest.approx(0.3) and u_hi == 1.0
    assert select_virtual_control(a, b, LO, HI, 0.1).u == pytest.approx(0.3)


def test_empty_intersection_falls_back_to_least_violation() -> None:
    a, b = np.array([0.0, 1.0]), np.array([0.5, 0.0])  # control 0 violates whatever u is
    vc = select_virtual_control(a, b, LO, HI, 1.0)
    assert not vc.feasible
    grid = np.linspace(0, 1, 10001)
    best = min(worst_violation(u, a, b, LO, HI) for u in grid)
    assert worst_violation(vc.u, a, b, LO, HI) <= best + 1e-12


DELTA = 1e-9
"""A step in u past the end of Eq. (20)'s feasible set, far above the rounding of a u + b."""


def _assert_eq20_choice(u: float, u_rec: float, a: np.ndarray, b: np.ndarray) -> None:
    """u is feasible for Eq. (20), and it is u_rec whenever u_rec is feasible; otherwise it is the end
    of the feasible set nearest u_rec (one step further towards u_rec is not feasible): the largest
    feasible u not above u_rec, or the lowest one when u_rec lies below the set."""
    assert worst_violation(u, a, b, LO, HI) <= 1e-12
    if u != pytest.approx(u_rec, abs=1e-12):
        assert worst_violation(u_rec, a, b, LO, HI) > 0, (u, u_rec)
        towards = DELTA if u < u_rec else -DELTA
        assert worst_violation(u + towards, a, b, LO, HI) > 0, (u, u_rec)


def _assert_least_violating(u: float, a: np.ndarray, b: np.ndarray) -> None:
    """No u of a grid over [0, 1] is feasible (the set is empty), and none violates less than u."""
    least = min(worst_violation(g, a, b, LO, HI) for g in np.linspace(0, 1, 2001))
    assert least > 0
    assert worst_violation(u, a, b, LO, HI) <= least + 1e-9


@pytest.mark.parametrize("seed", range(5))
def test_random_a_b_give_the_eq20_choice_or_the_least_violation(seed: int) -> None:
    """select_virtual_control and the VCC's compiled step, against Eq. (20) checked point by point
    (u_rec of Eqs. 21–22 written out here)."""
    from etg_drake.model.virtual_control import virtual_control_step

    rng = np.random.default_rng(seed)
    idx = np.array([0, 1], dtype=np.int64)
    rho_min, rho_max, dt = 0.5, 2.0, 0.01
    kinds = {"u_rec": 0, "top": 0, "lowest": 0, "empty": 0}
    for _ in range(200):
        a = rng.normal(scale=1.0, size=2)
        b = rng.normal(scale=0.15, size=2)
        e = rng.normal(scale=0.5, size=9)
        u_prev = rng.uniform(0, 1)
        rho = rho_max - (rho_max - rho_min) * math.exp(-float(np.linalg.norm(e[:3])))
        u_rec = 1.0 - (1.0 - u_prev) * math.exp(-dt / rho)
        vc = select_virtual_control(a, b, LO, HI, u_rec)
        ab = np.zeros(12)
        ab[idx], ab[6 + idx] = a, b
        u_step, found = virtual_control_step(ab, e, u_prev, idx, LO, HI, rho_min, rho_max, dt)
        assert 0.0 <= vc.u <= 1.0
        assert found == vc.feasible
        if vc.feasible:
            _assert_eq20_choice(vc.u, u_rec, a, b)
            _assert_eq20_choice(u_step, u_rec, a, b)
            near = vc.u == pytest.approx(u_rec, abs=1e-12)
            kinds["u_rec" if near else "top" if vc.u < u_rec else "lowest"] += 1
        else:
            _assert_least_violating(vc.u, a, b)
            assert math.isnan(u_step)
            kinds["empty"] += 1
    assert all(kinds.values()), kinds  # every branch was exercised


def test_least_violating_prefers_larger_u_on_ties() -> None:
    a, b = np.array([0.0]), np.array([0.5])
    assert least_violating(a, b, LO[:1], HI[:1]) == 1.0


@pytest.mark.parametrize("seed", range(4))
def test_virtual_control_step_is_the_plain_chain_of_eqs20_to_22(seed: int) -> None:
    """The VCC's compiled step (ρ, u_rec, Eq. 20 selection) against select_virtual_control."""
    from etg_drake.model.virtual_control import (
        growth_coefficient,
        recover,
        safety_margins,
        select_virtual_control,
        virtual_control_step,
    )

    rng = np.random.default_rng(seed)
    lo, hi = safety_margins(np.array([-0.2, -0.2, -1.0]), np.array([0.2, 0.2, 1.0]), 0.1)
    idx = np.array([0, 1, 4], dtype=np.int64)
    empty = 0
    for trial in range(300):
        ab = rng.normal(scale=0.3, size=12)
        if trial % 7 == 0:
            ab[idx[trial % 3]] = 0.0  # a zero slope: feasible or empty depending on b
        e = rng.normal(size=9)
        u_prev = float(rng.uniform(0.0, 1.0))
        u, found = virtual_control_step(ab, e, u_prev, idx, lo, hi, 0.5, 2.0, 0.01)
        rho = growth_coefficient(math.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2), 0.5, 2.0)
        ref = select_virtual_control(ab[idx], ab[6 + idx], lo, hi, recover(u_prev, rho, 0.01))
        if found:
            assert ref.feasible
            assert u == pytest.approx(ref.u, rel=1e-12, abs=1e-12)
        else:
            assert not ref.feasible and math.isnan(u)
            empty += 1
    assert 0 < empty < 300  # both branches were exercised
