"""Benchmark of the simulated youBot and of the rigid model.

Prints (median of several runs):
* wall time per simulated second of the plant alone — elastic arm gears, wheel–ground
  contact (SAP, 1 ms), Coulomb friction system, accelerometer logged at 1 kHz, no Meshcat —
  driving with constant wheel torques and gravity-compensating arm torques;
* µs per call of RigidModel.controls() (Eq. 15), mass_matrix() and bias().

Run: /work/venv/bin/python benchmarks/bench_plant.py [--runs N] [--sim-seconds T]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram

from etg_drake.plant.params import PlantParams
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.plant.youbot import YoubotPlant, build_plant_diagram

Q0 = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -math.pi / 8, math.pi / 8, 0.0])


def constant_torques(yb: YoubotPlant) -> np.ndarray:
    """The torques the plant is driven with: constant wheel torques, the arm's gravity compensation at Q0."""
    tau = RigidModel(yb.robot).controls(Q0, np.zeros(9), np.zeros(9))
    tau[:2] = [0.15, 0.05]
    return tau


def simulator_at_q0(diagram: Diagram, yb: YoubotPlant) -> Simulator:
    """A simulator of ``diagram`` (which holds ``yb``) with the robot at rest at Q0, not yet initialized."""
    sim = Simulator(diagram)
    pc = yb.plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    yb.plant.SetPositionsAndVelocities(pc, yb.from_paper(Q0, np.zeros(9)))
    return sim


def check_accelerometer_log(sim: Simulator, yb: YoubotPlant) -> None:
    """The accelerometer logged every 1 ms step of the simulation so far."""
    assert yb.accelerometer is not None
    ctx = sim.get_context()
    n_log = yb.accelerometer.logger.FindLog(ctx).num_samples()
    assert n_log >= round(ctx.get_time() * 1000), n_log


def plant_alone() -> tuple[Simulator, YoubotPlant]:
    """The plant alone at Q0, ``constant_torques`` fixed on its input."""
    diagram, yb = build_plant_diagram(params=PlantParams(), accelerometer=True)
    sim = simulator_at_q0(diagram, yb)
    diagram.get_input_port(0).FixValue(sim.get_mutable_context(), constant_torques(yb))
    return sim, yb


def advance_in_turn(
    advances: list[Callable[[float], None]], sim_seconds: float, chunk_s: float
) -> list[float]:
    """Call every ``advance(t)`` for t = chunk_s, 2 chunk_s, … sim_seconds, one loop after the other with
    the order rotated at each chunk, so that the machine's drift hits them alike; the wall seconds each
    spent, in the order given (what the paired benchmarks, bench_framework and bench_before_after, time)."""
    wall = [0.0] * len(advances)
    chunks = max(1, round(sim_seconds / chunk_s))
    order = list(range(len(advances)))
    for k in range(1, chunks + 1):
        for i in order[k % len(order) :] + order[: k % len(order)]:
            start = time.perf_counter()
            advances[i](k * sim_seconds / chunks)
            wall[i] += time.perf_counter() - start
    return wall


def plant_wall_per_sim_second(sim_seconds: float) -> float:
    sim, yb = plant_alone()
    sim.Initialize()
    start = time.perf_counter()
    sim.AdvanceTo(sim_seconds)
    wall = time.perf_counter() - start
    check_accelerometer_log(sim, yb)
    return wall / sim_seconds


def per_call_us(fn, n: int) -> float:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(0)
    qs = Q0 + rng.uniform(-0.3, 0.3, (n, 9))
    qds = rng.uniform(-1, 1, (n, 9))
    qdds = rng.uniform(-1, 1, (n, 9))
    start = time.perf_counter()
    for i in range(n):
        fn(qs[i], qds[i], qdds[i])
    return (time.perf_counter() - start) / n * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--sim-seconds", type=float, default=5.0)
    parser.add_argument("--calls", type=int, default=5000)
    args = parser.parse_args()

    walls = [plant_wall_per_sim_second(args.sim_seconds) for _ in range(args.runs)]
    print(
        f"plant (elastic gears, SAP contact 1 ms, friction, accelerometer log 1 kHz, no Meshcat): "
        f"median {statistics.median(walls):.3f} s wall per simulated s "
        f"(runs: {', '.join(f'{w:.3f}' for w in walls)}; {args.sim_seconds} s each)"
    )
    model = RigidModel()
    for name, fn in (
        ("controls(q, qdot, qddot)", model.controls),
        ("mass_matrix(q)", lambda q, qd, qdd: model.mass_matrix(q)),
        ("bias(q, qdot)", lambda q, qd, qdd: model.bias(q, qd)),
    ):
        times = [per_call_us(fn, args.calls) for _ in range(args.runs)]
        med = statistics.median(times)
        print(f"RigidModel.{name}: median {med:.1f} µs per call ({args.calls} calls x {args.runs})")


if __name__ == "__main__":
    main()
