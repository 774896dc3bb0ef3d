"""The ideal-model run of Eq. (12) from the paper's q₀ to p_f (Section 5.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from etg_drake.metrics import task_time
from etg_drake.model.ideal import IdealRun, closed_form_error_profile, simulate_ideal
from etg_drake.model.transversality import transversality
from etg_drake.params import ControllerParams, RobotParams

ROBOT = RobotParams()
CTRL = ControllerParams()
Q0 = np.array([0, 0, 0, 0, 0, 0, -math.pi / 8, math.pi / 8, 0.0])
TARGET = np.array([2.0, 1.0, 0.3])


@pytest.fixture(scope="module")
def run() -> IdealRun:
    return simulate_ideal(Q0, TARGET, ROBOT, CTRL, duration=12.0, dt=1e-3, record_every=10)


def test_reaches_target_within_1mm_by_12s(run: IdealRun) -> None:
    assert np.linalg.norm(run.tip[-1] - TARGET) < 1e-3


def test_nonholonomic_constraints_hold_throughout(run: IdealRun) -> None:
    assert run.nonholonomic_residual.max() <= 1e-12  # docs/commands.md: below 10⁻¹² (rounding only)


def test_task_error_follows_closed_form_of_eq11(run: IdealRun) -> None:
    f = closed_form_error_profile(run.t, CTRL.lambda_p, CTRL.lambda_v)
    expected = (run.tip[0] - TARGET)[None, :] * f[:, None]
    assert np.max(np.abs((run.tip - TARGET) - expected)) < 1e-9


def test_manipulability_not_lower_at_end(run: IdealRun) -> None:
    assert run.manipulability[-1] >= run.manipulability[0]


def test_transversality_error_decays_like_the_task_error(run: IdealRun) -> None:
    t0 = transversality(run.q[0], ROBOT, CTRL)
    f = closed_form_error_profile(run.t[-1:], CTRL.lambda_p, CTRL.lambda_v)[0]
    np.testing.assert_allclose(transversality(run.q[-1], ROBOT, CTRL), f * t0, atol=1e-10)


def test_split_invariance_at_the_zeros_of_eq9(run: IdealRun) -> None:
    """At the converged configuration (T ≈ 0) every invertible split's condition vanishes too."""
    other = ControllerParams(r_columns=["x_c", "y_c", "phi1", "q1", "q2", "q4"])
    third = ControllerParams(r_columns=["y_c", "x_c", "phi2", "q1", "q2", "q3"])
    for ctrl in (other, third):
        start = np.linalg.norm(transversality(run.q[0], ROBOT, ctrl))
        end = np.linalg.norm(transversality(run.q[-1], ROBOT, ctrl))
        assert start > 1e-3
        assert end < 1e-4 * start


def test_task_time_matches_paper_tg_time_with_default_tolerance(run: IdealRun) -> None:
    """By construction: the 3.7 mm tolerance was chosen to give the paper's 7.13 s here (paper-notes 11);
    the test guards that choice, not an agreement with the paper."""
    dist = np.linalg.norm(run.tip - TARGET, axis=1)
    assert task_time(run.t, dist) == pytest.approx(7.13, abs=0.011)


def test_closed_form_profile_cases() -> None:
    t = np.linspace(0, 5, 501)
    for lp, lv in ((1.75, 2.1 * math.sqrt(1.75)), (1.0, 2.0), (1.0, 1.0)):
        f = closed_form_error_profile(t, lp, lv)
        fd = np.gradient(f, t)
        fdd = np.gradient(fd, t)
        assert f[0] == pytest.approx(1.0)
        assert np.max(np.abs(fdd + lv * fd + lp * f)[5:-5]) < 1e-3
