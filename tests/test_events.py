"""A scenario's events (docs/events.md): the goal's jumps and the pushes, checked as input, followed by
every online generator, applied for exactly their interval, logged, judged by the metrics, swept."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from etg_drake.cli import EXIT_BAD_INPUT, main
from etg_drake.events import PUSH_BODIES, Events, GoalJump, Push
from etg_drake.metrics import tip_positions
from etg_drake.plant.youbot import build_plant_diagram
from etg_drake.scenario import Scenario, load_scenario, paper_scenario, scenario_from_tree, scenario_tree
from etg_drake.simulate import outcome_metrics, run
from etg_drake.sweep.expand import expand_runs
from etg_drake.sweep.spec import load_sweep

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "events"

NEAR = [0.8, 0.0, 0.3]
"""A goal 15 cm ahead of the tip at q₀ (0.649, 0, 0.304)."""
JUMPED = [0.8, 0.1, 0.3]
"""The goal it jumps to: 10 cm to the left of NEAR."""

BAD_EVENTS = {
    "a jump after the run": (
        "duration: 2.0\nevents: {goal_jumps: [{time_s: 2.5, target: [0.8, 0.1, 0.3]}]}\n",
        ["events.goal_jumps[0].time_s", "inside the run", "2.5"],
    ),
    "jumps out of order": (
        "duration: 3.0\nevents: {goal_jumps: [{time_s: 2.0, target: [0.8, 0.1, 0.3]},"
        " {time_s: 1.0, target: [0.8, 0.0, 0.3]}]}\n",
        ["events.goal_jumps[1].time_s", "after goal_jumps[0].time_s = 2.0"],
    ),
    "a jump's target out of reach": (
        "events: {goal_jumps: [{time_s: 1.0, target: [0.8, 0.1, 3.0]}]}\n",
        ["events.goal_jumps[0].target[2]", "reach"],
    ),
    "a jump without a target": (
        "events: {goal_jumps: [{time_s: 1.0}]}\n",
        ["events.goal_jumps[0].target[0]", "finite"],
    ),
    "an unknown body": (
        "events: {pushes: [{body: arm, start_s: 1.0, end_s: 1.1, force: [0, 10, 0]}]}\n",
        ["events.pushes[0].body", "'arm'", ", ".join(PUSH_BODIES)],
    ),
    "a non-finite force": (
        "events: {pushes: [{body: platform, start_s: 1.0, end_s: 1.1, force: [0, .inf, 0]}]}\n",
        ["events.pushes[0].force[1]", "finite"],
    ),
    "a push that ends after the run": (
        "duration: 2.0\nevents: {pushes: [{body: tip, start_s: 1.0, end_s: 2.5, force: [0, 1, 0]}]}\n",
        ["events.pushes[0].end_s", "duration = 2.0"],
    ),
    "a push that ends before it starts": (
        "events: {pushes: [{body: tip, start_s: 1.0, end_s: 0.5, force: [0, 1, 0]}]}\n",
        ["events.pushes[0].end_s", "start_s = 1.0"],
    ),
    "a push shorter than a plant step": (
        "events: {pushes: [{body: tip, start_s: 1.0, end_s: 1.0001, force: [0, 1, 0]}]}\n",
        ["events.pushes[0].end_s", "one plant step"],
    ),
    "an unknown key of a push": (
        "events: {pushes: [{body: tip, begin: 1.0}]}\n",
        ["events.pushes[0].begin", "unknown key", "start_s"],
    ),
}


@pytest.mark.parametrize("case", list(BAD_EVENTS))
def test_simulate_refuses_a_bad_event_naming_its_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str
) -> None:
    text, words = BAD_EVENTS[case]
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert main(["simulate", str(path), "--out", str(tmp_path / "out")]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    for word in [str(path), *words]:
        assert word in err, f"{word!r} not in {err!r}"
    assert "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_every_push_body_is_a_body_or_frame_of_the_plant() -> None:
    _, yb = build_plant_diagram(accelerometer=False)
    for name in PUSH_BODIES:
        assert yb.plant.HasBodyNamed(name) or yb.plant.HasFrameNamed(name), name


def test_the_examples_load() -> None:
    jump = load_scenario(EXAMPLES / "goal_jump.yaml")
    assert len(jump.events.goal_jumps) >= 1 and not jump.events.pushes
    push = load_scenario(EXAMPLES / "push.yaml")
    assert len(push.events.pushes) >= 1 and not push.events.goal_jumps


def test_a_scenario_with_events_survives_the_round_trip_of_a_sweep() -> None:
    sc = paper_scenario(
        "etg",
        events=Events([GoalJump(1.0, JUMPED)], [Push("link2", 0.5, 0.6, [1.0, 2.0, 3.0], [0.0, 0.0, 0.5])]),
    )
    assert scenario_from_tree(scenario_tree(sc)) == sc


def test_a_sweep_axis_sets_an_event_field() -> None:
    spec = load_sweep(
        data="base: {duration: 3.0, events: {goal_jumps: [{time_s: 1.0, target: [0.8, 0.1, 0.3]}],"
        " pushes: [{body: platform, start_s: 0.5, end_s: 0.6, force: [0, 10, 0]}]}}\n"
        "axes:\n"
        "  - {field: 'events.goal_jumps[0].time_s', values: [0.5, 2.0]}\n"
        "  - {field: 'events.pushes[0].force', values: [[0, 10, 0], [0, 0, -20]]}\n"
    )
    runs = expand_runs(spec)
    assert len(runs) == 4
    loaded = [load_scenario(data=r.scenario_json) for r in runs]
    assert sorted({s.events.goal_jumps[0].time_s for s in loaded}) == [0.5, 2.0]
    assert {tuple(s.events.pushes[0].force) for s in loaded} == {(0.0, 10.0, 0.0), (0.0, 0.0, -20.0)}
    with pytest.raises(Exception, match=r"axes\[0\].values\[0\].*inside the run"):
        expand_runs(
            load_sweep(
                data="base: {duration: 3.0, events: {goal_jumps: [{time_s: 1.0, target: [0.8, 0.1, 0.3]}]}}\n"
                "axes: [{field: 'events.goal_jumps[0].time_s', values: [4.0]}]\n"
            )
        )


def jump_scenario(generator: str, duration: float) -> Scenario:
    return paper_scenario(generator, duration=duration, target=NEAR, events=Events([GoalJump(1.0, JUMPED)]))


@pytest.mark.parametrize("generator", ["tg", "etg", "etg_timewarp"])
def test_after_a_goal_jump_the_generator_heads_for_the_new_goal(generator: str) -> None:
    sc = jump_scenario(generator, 2.0)
    outcome = run(sc)
    assert outcome.status == "ok", outcome.detail
    log = outcome.log
    t, tip = log["q_t"], tip_positions(log["q"], sc.robot)
    # the logged goal: NEAR until 1.0 s, JUMPED from then on; the log's target is the last goal
    goal_t, goal = log["goal_t"], log["goal"]
    np.testing.assert_array_equal(goal[goal_t < 1.0], np.tile(NEAR, (np.sum(goal_t < 1.0), 1)))
    np.testing.assert_array_equal(goal[goal_t >= 1.0], np.tile(JUMPED, (np.sum(goal_t >= 1.0), 1)))
    np.testing.assert_array_equal(log["target"], JUMPED)
    # e of Eq. (10) jumps with it: its task part is k(q) − p_f of the new goal from the jump on
    e_t, e = log["error_t"], log["error"]
    after = np.searchsorted(e_t, 1.0)
    assert abs(np.linalg.norm(e[after - 1, :3] - e[after, :3]) - 0.1) < 1e-3
    # before the jump the tip moves along x only; after it, it heads for the new goal
    i0, i1 = np.searchsorted(t, 1.0), len(t) - 1
    d = np.linalg.norm(tip - np.asarray(JUMPED)[None, :], axis=1)
    assert abs(tip[i0, 1]) < 1e-3
    assert d[i1] < 0.65 * d[i0], (d[i0], d[i1])
    move = tip[i1] - tip[i0]
    to_goal = np.asarray(JUMPED) - tip[i0]
    assert move @ to_goal / (np.linalg.norm(move) * np.linalg.norm(to_goal)) > 0.9


@pytest.mark.slow
@pytest.mark.parametrize("generator", ["tg", "etg"])
def test_after_a_goal_jump_the_generator_reaches_the_new_goal(generator: str) -> None:
    sc = jump_scenario(generator, 8.0)
    outcome = run(sc)
    metrics = outcome_metrics(outcome)
    assert metrics["status"] == "ok" and metrics["reached"], metrics["status_detail"]
    assert metrics["goal_times_s"] == [0.0, 1.0]
    assert metrics["goals"] == [NEAR, JUMPED]
    # the first goal is left before it is reached; the second is reached 4.4 s after its jump
    assert metrics["goal_reach_times_s"][0] is None
    assert 3.0 < metrics["goal_reach_times_s"][1] < 6.0
    assert 1.0 + metrics["goal_reach_times_s"][1] <= metrics["task_time_s"] + 1e-9


def _plant_states(
    events: Events, duration: float = 0.35
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    sc = paper_scenario("etg", duration=duration, events=events)
    outcome = run(sc)
    assert outcome.status == "ok", outcome.detail
    log = outcome.built.loggers["plant_state"].FindLog(outcome.simulator.get_context())
    return np.asarray(log.sample_times()), np.asarray(log.data()).T, outcome.log


def _first_difference(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> float:
    differs = np.nonzero(np.any(a != b, axis=1))[0]
    return float(t[differs[0]]) if differs.size else float("nan")


def test_a_push_is_applied_for_exactly_its_interval() -> None:
    push = Push("platform", 0.2, 0.3, [0.0, 40.0, 0.0], [0.0, 0.0, 1.0])
    t, free, _ = _plant_states(Events())
    t1, pushed, log = _plant_states(Events(pushes=[push]))
    _, longer, _ = _plant_states(Events(pushes=[dataclasses.replace(push, end_s=0.31)]))
    np.testing.assert_array_equal(t, t1)
    # the log: [force; torque] in the samples of [start, end), zeros elsewhere
    f_t, f = log["external_force_t"], log["external_force"]
    on = (f_t >= 0.2 - 1e-9) & (f_t < 0.3 - 1e-9)
    assert np.sum(on) == 100
    np.testing.assert_array_equal(f[on], np.tile([0.0, 40.0, 0.0, 0.0, 0.0, 1.0], (100, 1)))
    np.testing.assert_array_equal(f[~on], 0.0)
    # the plant: the state sampled at 0.2 s is the unpushed one, the next differs (the push acts
    # from the step at 0.2 s); a push one step longer changes the state first after the step at 0.3 s
    dt = 1e-3
    assert _first_difference(free, pushed, t) == pytest.approx(0.2 + dt, abs=1e-9)
    assert _first_difference(pushed, longer, t) == pytest.approx(0.3 + dt, abs=1e-9)


def test_a_push_on_the_tip_moves_the_tip_its_way() -> None:
    _, _, free = _plant_states(Events(), 0.3)
    _, _, pushed = _plant_states(Events(pushes=[Push("tip", 0.0, 0.3, [0.0, 0.0, -20.0])]), 0.3)
    assert np.sum(pushed["external_force"][:, 2] == -20.0) == 300  # on from the first step to the end
    # 20 N down on the tip: the link-side tip sinks (the gears give), more than a millimetre
    assert pushed["tip_true"][-1, 2] < free["tip_true"][-1, 2] - 1e-3


def test_without_events_nothing_is_added() -> None:
    sc = paper_scenario("etg", duration=0.05)
    assert sc.events == Events()
    outcome = run(sc)
    assert "goal" not in outcome.log and "external_force" not in outcome.log
    box = outcome.built.diagram.GetSubsystemByName("youBot")
    assert "pushes" not in {s.get_name() for s in box.GetSystems()}
