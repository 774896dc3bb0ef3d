"""``etg_fast`` in closed loop (docs/etg_fast.md): a task on which ``etg_timewarp`` stalls, run by both;
the docs' ablation table against the command that writes it (slow)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from etg_drake.compare.experiment import RUN_TAIL_S
from etg_drake.sweep.tasks import RANDOM_TASK_DURATION_S, draw_random_tasks

ROOT = Path(__file__).resolve().parents[1]
STALL_TASK = (4, 75)
"""(seed, index) of ``compare --random``'s task on which ``etg_timewarp`` stalls: found by running it
on the 100 tasks of seed 4 (docs/etg_fast.md, "It does not stall")."""


def run_task_as_compare(generator: str, tmp_path: Path) -> dict[str, Any]:
    """The stall task's run of ``generator`` as ``compare --random`` runs it (15 s, ending 2 s after
    arrival): its log and metrics."""
    from etg_drake import generators
    from etg_drake.compare.runs import RunTask, run_task

    seed, index = STALL_TASK
    task = draw_random_tasks(seed, index + 1)[index]
    sc = task.scenario(generator, duration=RANDOM_TASK_DURATION_S)
    spec = generators.spec(generator)
    run = RunTask(generator, sc, None, sc.duration, tmp_path / generator, spec, done_hold_s=RUN_TAIL_S)
    return run_task(run)


def stalled_s(log: dict[str, Any], sigma_low: float = 0.05, wheels_moving: float = 1.0) -> float:
    """How long σ stayed below ``sigma_low`` while a wheel turned faster than ``wheels_moving`` rad/s."""
    sigma = log["warp"][:, 0]
    wheels = np.max(np.abs(log["qdot"][:, 3:5]), axis=1)
    dt = float(np.median(np.diff(log["warp_t"])))
    n = min(sigma.size, wheels.size)
    return float(np.sum((sigma[:n] < sigma_low) & (wheels[:n] > wheels_moving)) * dt)


def test_on_the_stall_task_etg_timewarp_stalls_and_etg_fast_does_not(tmp_path: Path) -> None:
    warp = run_task_as_compare("etg_timewarp", tmp_path)
    fast = run_task_as_compare("etg_fast", tmp_path)
    # the time warp's look-ahead pins σ near 0 for over a second while the wheels still turn
    assert stalled_s(warp["log"]) > 0.8
    assert warp["metrics"]["reached"] and warp["metrics"]["task_time_s"] > 12.0
    # etg_fast: σ is near 0 only where the motion is; it reaches, inside the limits, in 3/4 of the time
    assert stalled_s(fast["log"]) == 0.0
    m = fast["metrics"]
    assert m["reached"] and m["tau_limit_excess"] == 0.0 and m["vcc_infeasible_steps"] == 0
    assert m["task_time_s"] < 0.8 * warp["metrics"]["task_time_s"]


def test_after_a_goal_jump_across_its_motion_it_stops_brakes_to_rest_and_goes_on() -> None:
    """tests/test_events.py's goal jump (10 cm to the left of the goal it runs for, at 1 s): no rate of σ
    meets the margins at the jump, so etg_fast stops its trajectory (σ at its floor), brakes the motion
    to rest inside the limits, chooses σ afresh and heads for the new goal, which it reaches."""
    from test_events import JUMPED, jump_scenario

    from etg_drake.metrics import tip_positions
    from etg_drake.simulate import outcome_metrics, run

    sc = jump_scenario("etg_fast", 4.0)
    outcome = run(sc)
    log, m = outcome.log, outcome_metrics(outcome)
    t, sigma = log["warp_t"], log["warp"][:, 0]
    floor = sc.generator_config.sigma_floor  # type: ignore[attr-defined]
    stopped = t[np.isclose(sigma, floor) & (t > 1.0)]
    assert stopped.size and stopped[0] < 1.1  # it stops within 0.1 s of the jump
    restart = stopped[-1]
    assert m["reached"] and m["tau_limit_excess"] == 0.0 and m["vcc_infeasible_steps"] == 0
    assert m["tau_margin_excess"] == 0.0  # braked at the deepest rate that meets them
    # docs/etg_fast.md: it brakes to rest in 0.78 s and reaches the new goal 2.21 s after the jump
    assert abs(restart - stopped[0] - 0.78) < 0.01 and abs(m["goal_reach_times_s"][1] - 2.21) < 0.01
    tip = tip_positions(log["q"], sc.robot)
    i0, i1 = np.searchsorted(log["q_t"], restart), len(log["q_t"]) - 1
    move, to_goal = tip[i1] - tip[i0], np.asarray(JUMPED) - tip[i0]
    assert move @ to_goal / (np.linalg.norm(move) * np.linalg.norm(to_goal)) > 0.9


def test_after_a_goal_move_the_growing_bound_dips_for_a_period_and_sigma_holds() -> None:
    """The events catalogue's goal_once jump (at 2 s, σ = 0.4945): the bound's new horizon grows from
    one point at rest, so the σ VCC aims at is 0 in the first period that sees the new goal, above σ
    again 13 ms later and 0.83 after 40 ms; the rate bound keeps σ within 0.001 of its value meanwhile
    (β down to −0.12 1/s).  The figures of docs/etg_fast.md's "Known limits"."""
    import dataclasses

    from etg_drake.compare.catalogue import case_scenario, load_catalogue
    from etg_drake.scenario import paper_scenario
    from etg_drake.simulate import run

    catalogue = load_catalogue(ROOT / "examples" / "compare" / "events.yaml")
    index, entry = next((i, c) for i, c in enumerate(catalogue.cases) if c.name == "goal_once")
    sc = case_scenario(paper_scenario("etg_fast"), entry, index, catalogue.duration_s)
    log = run(dataclasses.replace(sc, duration=2.1)).log
    t, w = log["warp_t"], log["warp"]
    sigma0 = w[np.searchsorted(t, 2.0 - 1e-9), 0]
    zero = t[(t > 2.0) & (w[:, 2] == 0.0)]
    assert zero.size == 1 and zero[0] <= 2.0025  # one period, the first after the jump reaches it
    above = t[(t > zero[0]) & (w[:, 2] > w[:, 0])][0]
    assert round((above - zero[0]) * 1e3) == 13
    assert abs(w[np.searchsorted(t, zero[0] + 0.040 - 1e-9), 2] - 0.83) < 0.005
    window = (t >= zero[0]) & (t <= zero[0] + 0.040)
    assert abs(sigma0 - 0.4945) < 0.00005 and np.max(np.abs(w[window, 0] - sigma0)) < 0.001
    assert abs(w[window, 1].min() + 0.12) < 0.005


@pytest.mark.slow
def test_the_docs_ablation_table_is_the_commands(tmp_path: Path) -> None:
    """docs/etg_fast.md's ablation table is what `python benchmarks/etg_fast_ablation.py` writes (run
    here), cell for cell; and each piece's figure moves when it alone is switched off."""
    import subprocess
    import sys

    out = tmp_path / "ablation"
    subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "etg_fast_ablation.py"), "--out", str(out)],
        check=True,
        cwd=ROOT,
        capture_output=True,
    )
    table = (out / "table.md").read_text().strip()
    assert table in (ROOT / "docs" / "etg_fast.md").read_text(), table
    cells = {
        (c[0], c[1]): c[2:] for c in ([x.strip() for x in r.split("|")[1:-1]] for r in table.splitlines()[2:])
    }
    paper, jumps = "paper task", "goal_three"
    full_paper, full_jumps = cells[(paper, "etg_fast")], cells[(jumps, "etg_fast")]
    assert full_paper[0] == "ok" and full_paper[2] == "0.000" and full_jumps[2] == "0.000"
    # without the stopping bound it misses the paper's task; without the shaping the band grows;
    # without the stop and restart the goal jumps break the limits; above the TG's pace it rings
    assert cells[(paper, "no stopping bound (stopping_fraction: 0)")][0] == "not_reached"
    assert full_paper[3] == "0.000" and full_jumps[3] == "0.000"  # inside the margins too
    band = lambda row: float(row[6].split("/")[0])  # noqa: E731  (Y)
    assert band(cells[(paper, "no shaping (shaping_time_s: 0)")]) > 2.0 * band(full_paper)
    assert float(cells[(jumps, "no stop and restart (sigma_floor: 0)")][2]) > 0.1
    assert float(cells[(paper, "arrival above the TG's pace (sigma_max: 8)")][5]) > 5.0 * float(full_paper[5])
