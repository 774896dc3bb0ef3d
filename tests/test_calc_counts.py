"""Each block computes once per controller step: calc and update calls counted over short runs."""

from __future__ import annotations

import collections
import dataclasses
from collections.abc import Callable, Iterator

import numpy as np
import pytest
from calc_counts import CALLBACKS, counted_calls
from pydrake.trajectories import PiecewisePolynomial

from etg_drake.params import ControllerParams
from etg_drake.reference import TrajectoryReference
from etg_drake.scenario import Scenario, paper_scenario
from etg_drake.simulate import run
from etg_drake.systems import DynamicModel, VirtualControlCalculator

DURATION = 0.1


@pytest.fixture
def counts() -> Iterator[collections.Counter[str]]:
    """Calls of every work method of every block by ``Class.method`` (patched before the build)."""
    with counted_calls() as counter:
        yield counter


def offline() -> Scenario:
    sc = paper_scenario("etg", duration=DURATION)
    q0 = sc.q0_array
    zero = np.zeros((9, 1))
    traj = PiecewisePolynomial.CubicWithContinuousSecondDerivatives(
        [0.0, 0.1], [q0.reshape(9, 1), (q0 + 0.01).reshape(9, 1)], zero, zero
    )
    return dataclasses.replace(sc, reference=TrajectoryReference(trajectory=traj))


SCENARIOS: dict[str, Callable[[], Scenario]] = {
    "etg_tracking": lambda: paper_scenario("etg", duration=DURATION),
    "etg_paper_loop": lambda: paper_scenario("etg", duration=DURATION, controller=ControllerParams()),
    "tg_tracking": lambda: paper_scenario("tg", duration=DURATION),
    "tg_paper_loop": lambda: paper_scenario("tg", duration=DURATION, controller=ControllerParams()),
    "etg_timewarp": lambda: paper_scenario("etg_timewarp", duration=DURATION, controller=ControllerParams()),
    "offline_trajectory": offline,
}


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_no_block_computes_more_than_once_per_step(name: str, counts: collections.Counter[str]) -> None:
    sc = SCENARIOS[name]()
    outcome = run(sc)
    assert outcome.status == "ok", outcome.detail  # the simulation went through (not_reached is the metrics')
    steps = round(DURATION / sc.controller.period)
    assert counts["DynamicModel._calc"] >= steps  # the counting sees the run
    # one call per step, at most two more at the ends: the initialization (or the run's priming) at
    # t = 0 and the logger's sample at the end time (a time-dependent source there)
    over = {key: n for key, n in counts.items() if n > steps + 2}
    assert not over, f"more than once per step over {steps} steps: {over}"


def test_the_counting_patches_inside_its_block_only() -> None:
    calc, select = DynamicModel._calc, VirtualControlCalculator._select
    with counted_calls(CALLBACKS):  # what benchmarks/bench_framework.py counts: Drake's callbacks
        assert DynamicModel._calc is not calc
        assert VirtualControlCalculator._select is select  # called from a calc, not by Drake
    with counted_calls():
        assert VirtualControlCalculator._select is not select
    assert (DynamicModel._calc, VirtualControlCalculator._select) == (calc, select)
