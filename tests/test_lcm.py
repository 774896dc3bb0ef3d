"""The controller and the simulated youBot over LCM (etg_drake/realtime, docs/lcm.md).

One process: the messages, the guard, the cycle report, and the controller's diagram on Drake's
in-process ``memq://`` LCM.  Two processes (robot-sim and run): only through tools/lcm_pair.py,
which runs them in a private network namespace of their own (the multicast never leaves it).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from etg_drake.coordinates import N_Q
from etg_drake.realtime import codec
from etg_drake.realtime.cycle import CycleLog, cycle_report, report_markdown
from etg_drake.realtime.etg_lcm import youbot_command_t, youbot_status_t
from etg_drake.realtime.guard import guard_step, is_fresh

ROOT = Path(__file__).resolve().parents[1]
PAIR = [sys.executable, str(ROOT / "tools" / "lcm_pair.py")]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def test_committed_message_classes_match_lcm_gen() -> None:
    """The committed classes are lcm-gen's of messages/*.lcm (the lcm extra brings lcm-gen)."""
    sys.path.insert(0, str(ROOT / "tools"))
    try:
        import generate_lcm
    finally:
        sys.path.pop(0)
    if generate_lcm.find_lcm_gen() is None:
        pytest.skip("lcm-gen is not installed (pip install 'etg-drake[lcm]')")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "generate_lcm.py"), "--check"], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr


def test_generate_lcm_without_lcm_gen_names_the_extra(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    sys.path.insert(0, str(ROOT / "tools"))
    try:
        import generate_lcm
    finally:
        sys.path.pop(0)
    monkeypatch.setattr(generate_lcm, "find_lcm_gen", lambda: None)
    monkeypatch.setattr(sys, "argv", ["generate_lcm.py", "--check"])
    assert generate_lcm.main() == 2
    assert "pip install 'etg-drake[lcm]'" in capsys.readouterr().err


def test_the_messages_need_only_drake() -> None:
    """run and robot-sim need no lcm package: Drake carries the messages, the classes are plain Python."""
    code = (
        "import sys; sys.modules['lcm'] = None\n"
        "import numpy as np\n"
        "from pydrake.lcm import DrakeLcm\n"
        "from etg_drake.realtime import codec\n"
        "from etg_drake.realtime.etg_lcm import youbot_status_t\n"
        "lcm, got = DrakeLcm('memq://'), []\n"
        "lcm.Subscribe(channel='S', handler=got.append)\n"
        "lcm.Publish(channel='S', buffer=codec.status_message(7, np.arange(18.0), np.zeros(6)).encode())\n"
        "lcm.HandleSubscriptions(0)\n"
        "assert youbot_status_t.decode(got[0]).utime == 7\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV)
    assert proc.returncode == 0, proc.stderr


def test_status_carries_the_papers_state_and_torques() -> None:
    rng = np.random.default_rng(3)
    x, tau = rng.normal(size=2 * N_Q), rng.normal(size=6)
    msg = youbot_status_t.decode(codec.status_message(123_000, x, tau).encode())
    assert codec.check_status(msg) == ""
    out = np.empty(codec.N_SAMPLE)
    codec.status_sample(msg, out, utime0=100_000)
    assert out[0] == pytest.approx(0.023)
    np.testing.assert_array_equal(out[1:], x)
    np.testing.assert_array_equal([*msg.wheel_torque, *msg.arm_torque], tau)
    assert codec.message_utime(msg.encode()) == 123_000


def test_a_status_of_other_joints_is_refused() -> None:
    msg = youbot_status_t()
    msg.num_wheels, msg.num_arm_joints = 4, 5
    assert "4 wheels and 5 arm joints" in codec.check_status(msg)
    out = np.zeros(codec.N_SAMPLE)
    codec.status_sample(msg, out)
    assert np.all(np.isnan(out))


def test_command_torque_and_velocity_modes() -> None:
    tau = np.array([0.1, -0.1, 1.0, 2.0, 3.0, 4.0])
    msg = youbot_command_t.decode(codec.command_message(5, codec.ORIGIN_CONTROL, tau).encode())
    out = np.empty(6)
    codec.command_torques(msg, np.zeros(6), 0.5, out)
    np.testing.assert_array_equal(out, tau)
    msg.mode = codec.MODE_VELOCITY
    msg.wheel_velocity, msg.arm_velocity = [2.0, 2.0], [0.0, 0.0, 0.0, 1.0]
    codec.command_torques(msg, np.array([1.0, 3.0, 0.0, 0.0, 0.0, 0.0]), 0.5, out)
    np.testing.assert_allclose(out, [0.5, -0.5, 0.0, 0.0, 0.0, 0.5])
    codec.command_torques(youbot_command_t(), np.zeros(6), 0.5, out)  # before any command: nothing
    np.testing.assert_array_equal(out, np.zeros(6))


def test_guard_holds_then_makes_safe_then_resumes() -> None:
    tau, last, gravity = np.full(6, 0.2), np.full(6, 0.1), np.array([0.0, 1.0, 2.0, 3.0])
    step = guard_step(True, 3, last, tau, 2, None)
    assert (step.origin, step.missed) == (codec.ORIGIN_CONTROL, 0)
    np.testing.assert_array_equal(step.command, tau)
    origins = []
    missed = 0
    for _ in range(4):
        step = guard_step(False, missed, last, tau, 2, gravity)
        missed = step.missed
        origins.append(step.origin)
    assert origins == [codec.ORIGIN_HELD, codec.ORIGIN_HELD, codec.ORIGIN_SAFE, codec.ORIGIN_SAFE]
    np.testing.assert_array_equal(step.command, [0.0, 0.0, 0.0, 1.0, 2.0, 3.0])
    assert guard_step(True, missed, step.command, tau, 2, None).origin == codec.ORIGIN_CONTROL
    assert is_fresh(0.0104, 0.0100, 1e-3) and not is_fresh(0.0090, 0.0100, 1e-3)


def test_no_command_exceeds_the_controllers_wheel_limits() -> None:
    from etg_drake.realtime.controller import control_limits
    from etg_drake.scenario import paper_scenario

    lower, upper = control_limits(paper_scenario("etg"))
    np.testing.assert_array_equal(lower[:2], [-0.2, -0.2])
    np.testing.assert_array_equal(upper[:2], [0.2, 0.2])
    assert np.all(np.isinf(lower[2:])) and np.all(np.isinf(upper[2:]))


def test_cycle_report_counts_misses_and_leaves_the_start_out() -> None:
    log = CycleLog()
    log.add(0.0, -50.0, 0.0, 0.0, 0.0, 0.001, 0)  # the start: its status waited for the build
    for k in range(1, 11):
        t = k * 1e-3
        sent = t + (2e-3 if k == 5 else 2e-4)  # one command leaves after its deadline
        log.add(t, t, t + 1e-5, sent - 5e-5, sent, t + 1e-3, 0, skipped=1 if k == 7 else 0)
    report = cycle_report(log.arrays(0.0), 1e-3, 1e-3)
    assert report["periods"] == 11 and report["skipped_periods"] == 1
    assert report["deadline_misses"] == 2
    assert report["compute"]["max_us"] == pytest.approx(1990.0)
    assert report["compute_over_budget"] == 1
    assert "deadline misses: 2" in report_markdown(report)


def _state(scenario):  # type: ignore[no-untyped-def]
    """A moving state of the paper's robot: its settled rest with the platform and the arm moving."""
    from etg_drake.plant.youbot import build_plant_diagram
    from etg_drake.simulate import settled_plant_state

    _, yb = build_plant_diagram(scenario.robot, scenario.plant, accelerometer=False)
    x = settled_plant_state(scenario)
    q, qd = yb.to_paper(x)
    qd[[3, 4, 5, 6]] = [1.5, 1.2, 0.05, -0.1]  # wheels rolling (the platform follows), the arm moving
    qd[:3] = 0.0
    return yb.state_map.from_paper(q, qd, x_base=x), np.concatenate([q, qd])


def test_the_controller_over_lcm_commands_what_simulates_does() -> None:
    """The same blocks behind the seam: at one status, run's first command is simulate's first τ."""
    from pydrake.lcm import DrakeLcm
    from pydrake.systems.analysis import Simulator

    from etg_drake.diagram import build_diagram
    from etg_drake.realtime.controller import build_lcm_controller
    from etg_drake.realtime.link import STEP_PAST, LinkParams
    from etg_drake.scenario import paper_scenario
    from etg_drake.simulate import _prime_holds
    from etg_drake.systems._ports import as_drake

    scenario = paper_scenario("etg")
    x_plant, x = _state(scenario)

    built = build_diagram(scenario)
    ctx = built.diagram.CreateDefaultContext()
    built.youbot.plant.SetPositionsAndVelocities(
        built.youbot.plant.GetMyMutableContextFromRoot(ctx), as_drake(x_plant)
    )
    built.start_reference(ctx, x)
    _prime_holds(built, ctx)
    dm = built.blocks.DM
    expected = np.asarray(dm.GetOutputPort("tau").Eval(dm.GetMyContextFromRoot(ctx)))

    lcm = DrakeLcm("memq://")
    link = LinkParams(lcm_url="memq://")
    ctl = build_lcm_controller(scenario, link, lcm)
    got: list[bytes] = []
    lcm.Subscribe(channel=link.command_channel, handler=got.append)
    lcm.Publish(channel=link.status_channel, buffer=codec.status_message(0, x, np.zeros(6)).encode())
    lcm.HandleSubscriptions(0)
    sim = Simulator(ctl.diagram)
    c2 = sim.get_mutable_context()
    ctl.diagram.ExecuteInitializationEvents(c2)
    ctl.start_reference(c2, x)
    _prime_holds(ctl, c2)
    sim.Initialize()
    sim.AdvanceTo(STEP_PAST)
    ctl.publisher.ForcedPublish(ctl.publisher.GetMyContextFromRoot(c2))
    lcm.HandleSubscriptions(0)
    cmd = youbot_command_t.decode(got[-1])
    assert (cmd.utime, cmd.origin, cmd.mode) == (0, codec.ORIGIN_CONTROL, codec.MODE_TORQUE)
    np.testing.assert_allclose([*cmd.wheel_torque, *cmd.arm_torque], expected, rtol=1e-12, atol=1e-12)


def _namespaces_work() -> bool:
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        return False
    probe = ["unshare", "--net"] if os.geteuid() == 0 else ["unshare", "--net", "--map-root-user"]
    return subprocess.run([*probe, "true"], capture_output=True).returncode == 0


needs_netns = pytest.mark.skipif(
    not _namespaces_work(), reason="needs unshare --net (a private network namespace for the LCM)"
)


def _pair(scenario: Path, out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*PAIR, str(scenario), "--out", str(out), *extra],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=600,
    )


def _task_over_lcm_as_simulated(scenario: Path, tmp_path: Path) -> dict[str, object]:
    """Run the scenario as two processes over LCM and with simulate; check what both must hold and
    return run's cycle report."""
    from etg_drake.scenario import load_scenario
    from etg_drake.simulate import outcome_metrics, run

    proc = _pair(scenario, tmp_path / "run", "--robot-out", str(tmp_path / "robot"))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    over_lcm = json.loads((tmp_path / "run" / "metrics.json").read_text())
    simulated = outcome_metrics(run(load_scenario(filename=scenario)))
    assert over_lcm["status"] == "ok" and over_lcm["reached"], over_lcm["status_detail"]
    assert simulated["status"] == "ok"
    assert abs(over_lcm["task_time_s"] / simulated["task_time_s"] - 1.0) < 0.02
    for name in ("log.npz", "cycle.json", "cycle.md", "cycle.npz", "cycle.png"):
        assert (tmp_path / "run" / name).exists(), name
    robot = json.loads((tmp_path / "robot" / "metrics.json").read_text())
    assert robot["reached"]
    report: dict[str, object] = json.loads((tmp_path / "run" / "cycle.json").read_text())
    return report


@pytest.mark.slow
@needs_netns
def test_robot_sim_and_run_over_lcm_reach_the_target_as_simulate_does(tmp_path: Path) -> None:
    """Two processes over LCM on a shorter task than the paper's (5.6 s): the target is reached, and
    the task time is within 2 % of simulate's on the same scenario.  Marked slow, out of the default
    run: both processes keep real time, so on a machine loaded enough to make them miss periods the
    task time moves (docs/lcm.md, "Measured"); the tests that do not race the clock stay in."""
    scenario = tmp_path / "short.yaml"
    scenario.write_text("target: [1.0, 0.0, 0.3]\nduration: 6.5\n")
    _task_over_lcm_as_simulated(scenario, tmp_path)


@pytest.mark.slow
@pytest.mark.xfail(
    reason="the 2 % on the paper's 12 s run depends on the machine's load: +0.6 to +1.9 % in three quiet "
    "runs, +3.4 to +11.7 % in earlier ones (docs/lcm.md, 'Measured')",
    strict=False,
)
@needs_netns
def test_the_papers_task_over_lcm(tmp_path: Path) -> None:
    """The paper's scenario (12 s, ETG, tracking) as two processes: as above, and its cycle report
    (reported in docs/lcm.md, "Measured", not asserted)."""
    report = _task_over_lcm_as_simulated(ROOT / "examples" / "paper_scenario.yaml", tmp_path)
    print(json.dumps(report, indent=1))


@needs_netns
def test_dropped_statuses_hold_the_command_then_make_it_safe(tmp_path: Path) -> None:
    """robot-sim drops 20 statuses: run holds its command for --max-hold steps, then sends zero wheel
    torque and the arm held against gravity, says why, and takes control again after."""
    scenario = tmp_path / "drop.yaml"
    scenario.write_text("duration: 1.0\n")
    proc = _pair(scenario, tmp_path / "run", "--drop-status", "0.5:0.52", "--max-hold", "4")
    assert proc.returncode == 1, proc.stdout + proc.stderr  # 1 s is not the whole task
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    whats = [e["what"] for e in metrics["link_events"]]
    assert any("holding the last command" in w for w in whats), whats
    assert any("safe command" in w for w in whats), whats
    assert any("status back" in w for w in whats), whats
    cycle = np.load(tmp_path / "run" / "cycle.npz")
    window = (cycle["t"] >= 0.5 - 1e-9) & (cycle["t"] < 0.52 - 1e-9)
    origins = set(cycle["origin"][window].astype(int).tolist())
    assert origins <= {codec.ORIGIN_HELD, codec.ORIGIN_SAFE} and codec.ORIGIN_SAFE in origins, origins


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["run", "{s}", "--max-hold", "-1"], ["--max-hold", "[0, 1000]"]),
        (["run", "{s}", "--timeout", "0"], ["--timeout", "> 0"]),
        (["run", "{s}", "--lcm-url", "bogus://x"], ["--lcm-url", "bogus://x"]),
        (["robot-sim", "{s}", "--drop-status", "1.0"], ["--drop-status", "A:B"]),
        (["robot-sim", "{s}", "--drop-status", "0.6:0.5"], ["--drop-status", "A < B"]),
        (["robot-sim", "{s}", "--velocity-gain", "0"], ["--velocity-gain", "> 0"]),
    ],
)
def test_bad_link_options_exit_2_naming_the_option(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], words: list[str]
) -> None:
    from etg_drake.cli import main

    scenario = tmp_path / "s.yaml"
    scenario.write_text("duration: 1.0\n")
    args = [a.format(s=scenario) for a in argv] + ["--out", str(tmp_path / "out"), "--start-timeout", "0.1"]
    assert main(args) == 2
    err = capsys.readouterr().err
    for word in words:
        assert word in err, err


def test_help_lists_run_and_robot_sim() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "etg_drake.cli", "--help"], capture_output=True, text=True, env=ENV
    )
    assert proc.returncode == 0
    assert "run" in proc.stdout and "robot-sim" in proc.stdout


def test_run_without_a_robot_gives_up_with_its_files_written(tmp_path: Path) -> None:
    """No robot on the (in-process) LCM: run waits --start-timeout, then ends interrupted, and says so."""
    from etg_drake.cli import main

    scenario = tmp_path / "s.yaml"
    scenario.write_text("duration: 1.0\n")
    out = tmp_path / "out"
    assert (
        main(["run", str(scenario), "--lcm-url", "memq://", "--start-timeout", "0.2", "--out", str(out)]) == 1
    )
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "interrupted" and "no status from the robot" in metrics["status_detail"]


def test_pump_until_hands_over_what_came_and_gives_up_at_the_deadline() -> None:
    import time

    from pydrake.lcm import DrakeLcm

    from etg_drake.realtime.link import Arrivals, pump_until

    lcm = DrakeLcm("memq://")
    arrivals = Arrivals(lcm, "S", codec.message_utime)
    lcm.Publish(channel="S", buffer=codec.status_message(2000, np.zeros(18), np.zeros(6)).encode())
    assert pump_until(lcm, time.perf_counter() + 1.0, lambda: arrivals.has(2000))
    assert arrivals.latest_utime == 2000 and 2000 in arrivals.wall_of
    lcm.Publish(channel="S", buffer=codec.status_message(1000, np.zeros(18), np.zeros(6)).encode())
    assert not pump_until(lcm, time.perf_counter() + 0.003, lambda: arrivals.has(3000))
    assert arrivals.count == 2 and arrivals.latest_utime == 2000  # an older one is noted, not the newest
