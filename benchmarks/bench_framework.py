"""What one Python block costs in the closed loop: pydrake's price per callback, with no work in it.

Each round simulates three loops side by side, advanced in turn by 50 ms chunks (a run's chunk,
the order rotated at each chunk) so that the machine's drift hits all three alike:
* the plant alone (``bench_plant.plant_alone``, the plant of ``plant_wall_per_sim_second``, the
  denominator of ``bench_closed_loop.py``'s ratio: constant wheel torques, gravity-compensating
  arm torques fixed on its input, accelerometer logged);
* the same plant and torques through a path that depends on the plant's state, C++ only: the
  state through a ``MatrixGain`` of zeros, added (``Adder``) to a ``ConstantVectorSource`` of
  the torques, into the plant's input;
* the same with a chain of ``--blocks`` trivial Python ``LeafSystem``s between the adder and the
  plant (each calc copies its 6-vector input to its output), so the chain is recomputed at every
  plant step (its first input depends on the state) and the plant does the same physics (the
  zeros add nothing: the final state is checked equal to the C++ path's);
and then, in the same round, the same chain alone, evaluated warm in a tight loop (``FixValue`` on
its input, ``Eval`` of its output, less the loop with ``FixValue`` only).

Then it counts the Python callbacks per step of the paper ETG run (``paper_scenario("etg")``,
tracking, through :func:`etg_drake.simulate.run`): the calls of the blocks' ``_calc*``
and ``_update*`` methods (``tests/calc_counts.py``, the counting of
``tests/test_calc_counts.py``) between a short run and a longer one, per extra step.  The plant's
own Python wheel-friction system is in the plant alone and is not counted.

Prints µs per 1 ms plant step (median over the rounds) for each loop, µs per Python callback in
the loop ((chain − C++ path) / blocks, per round) and warm, the callbacks per step, and as its
last line ``floor ratio (callbacks only) = R``: (plant alone + callbacks × µs per callback in the
loop) / plant alone.

Run: python benchmarks/bench_framework.py [--rounds N] [--sim-seconds T] [--blocks N] [--evals N]
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # tests/calc_counts.py

import numpy as np
from _reference import reference_ns
from bench_plant import (
    advance_in_turn,
    check_accelerometer_log,
    constant_torques,
    plant_alone,
    simulator_at_q0,
)
from calc_counts import CALLBACKS, counted_calls
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, Context, DiagramBuilder, LeafSystem, OutputPort
from pydrake.systems.primitives import Adder, ConstantVectorSource, MatrixGain

from etg_drake.coordinates import N_CONTROLS
from etg_drake.plant.params import PlantParams
from etg_drake.plant.youbot import YoubotPlant, build_plant_diagram
from etg_drake.scenario import paper_scenario
from etg_drake.simulate import CHUNK_S, run

COUNT_SECONDS = (0.1, 0.3)
"""The two ETG runs whose difference in callbacks gives the callbacks per step."""


class Copy(LeafSystem):
    """A trivial Python block: output ``y`` (6) = input ``u`` (6); counts its calls."""

    def __init__(self) -> None:
        super().__init__()
        self.calls = 0
        self._u = self.DeclareVectorInputPort("u", N_CONTROLS)
        self.DeclareVectorOutputPort(
            "y", N_CONTROLS, self._calc, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def _calc(self, context: Context, output: BasicVector) -> None:
        self.calls += 1
        output.get_mutable_value()[:] = self._u.Eval(context)


def add_chain(builder: DiagramBuilder, upstream: OutputPort | None, blocks: int) -> list[Copy]:
    """``blocks`` Copy blocks in series, the first fed by ``upstream`` (None: left unconnected)."""
    chain: list[Copy] = []
    for _ in range(blocks):
        block = builder.AddSystem(Copy())
        if upstream is not None:
            builder.Connect(upstream, block.get_input_port())
        upstream = block.get_output_port()
        chain.append(block)
    return chain


@dataclasses.dataclass
class Loop:
    """A simulated loop being timed: its simulator, its robot, its Python blocks (none for the C++ ones)."""

    sim: Simulator
    yb: YoubotPlant
    chain: list[Copy]
    wall: float = 0.0

    def final_state(self) -> np.ndarray:
        pc = self.yb.plant.GetMyContextFromRoot(self.sim.get_context())
        return np.asarray(self.yb.plant.GetPositionsAndVelocities(pc))


def plant_alone_loop() -> Loop:
    """``bench_plant``'s plant alone (the denominator of ``bench_closed_loop.py``'s ratio)."""
    sim, yb = plant_alone()
    return Loop(sim, yb, [])


def plant_with_chain(blocks: int) -> Loop:
    """The plant at Q0 driven with ``constant_torques`` through the C++ state path (the plant state
    through a MatrixGain of zeros, added to the torques) and then ``blocks`` Python blocks."""
    builder = DiagramBuilder()
    plant_diagram, yb = build_plant_diagram(params=PlantParams(), accelerometer=True)
    builder.AddSystem(plant_diagram)
    state = plant_diagram.GetOutputPort("state")
    source = builder.AddSystem(ConstantVectorSource(constant_torques(yb)))
    zeros = builder.AddSystem(MatrixGain(np.zeros((N_CONTROLS, state.size()))))
    adder = builder.AddSystem(Adder(2, N_CONTROLS))
    builder.Connect(state, zeros.get_input_port())
    builder.Connect(source.get_output_port(), adder.get_input_port(0))
    builder.Connect(zeros.get_output_port(), adder.get_input_port(1))
    chain = add_chain(builder, adder.get_output_port(), blocks)
    tail = chain[-1].get_output_port() if chain else adder.get_output_port()
    builder.Connect(tail, plant_diagram.GetInputPort("tau"))
    diagram = builder.Build()
    return Loop(simulator_at_q0(diagram, yb), yb, chain)


def advance_interleaved(loops: list[Loop], sim_seconds: float) -> None:
    """Advance every loop to ``sim_seconds`` in chunks of ``CHUNK_S`` (a run's chunk), in turn
    (``bench_plant.advance_in_turn``); each loop's ``wall`` sums its own chunks."""
    for loop in loops:
        loop.sim.Initialize()
    walls = advance_in_turn([loop.sim.AdvanceTo for loop in loops], sim_seconds, CHUNK_S)
    for loop, wall in zip(loops, walls, strict=True):
        loop.wall += wall
        check_accelerometer_log(loop.sim, loop.yb)


def warm_chain_us(blocks: int, evals: int) -> float:
    """µs per callback of the chain alone: ``evals`` times FixValue on its input and Eval of its
    output, less the same loop with FixValue only, divided by ``blocks``."""
    builder = DiagramBuilder()
    chain = add_chain(builder, None, blocks)
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    head, head_ctx = chain[0].get_input_port(), chain[0].GetMyMutableContextFromRoot(ctx)
    tail, tail_ctx = chain[-1].get_output_port(), chain[-1].GetMyContextFromRoot(ctx)
    values = [np.full(N_CONTROLS, float(i)) for i in range(evals)]
    start = time.perf_counter()
    for v in values:
        head.FixValue(head_ctx, v)
    fix_only = time.perf_counter() - start
    start = time.perf_counter()
    for v in values:
        head.FixValue(head_ctx, v)
        tail.Eval(tail_ctx)
    fix_and_eval = time.perf_counter() - start
    assert chain[0].calls == evals and np.array_equal(tail.Eval(tail_ctx), values[-1])
    return (fix_and_eval - fix_only) / evals / blocks * 1e6


def etg_callbacks_per_step() -> tuple[float, dict[str, float]]:
    """Python callbacks per controller step of the paper ETG run: (total, by ``Class.method``),
    the calls of a ``COUNT_SECONDS[1]`` run less those of a ``COUNT_SECONDS[0]`` run, per extra step."""
    counts: list[collections.Counter[str]] = []
    steps: list[int] = []
    for seconds in COUNT_SECONDS:
        scenario = paper_scenario("etg", duration=seconds)
        with counted_calls(CALLBACKS) as counter:
            outcome = run(scenario)
        if outcome.status not in ("ok", "not_reached"):
            raise RuntimeError(f"etg: run ended {outcome.status}: {outcome.detail}")
        counts.append(counter)
        steps.append(round(seconds / scenario.controller.period))
    extra = steps[1] - steps[0]
    by_method = {key: (counts[1][key] - counts[0][key]) / extra for key in sorted(counts[1])}
    by_method = {key: n for key, n in by_method.items() if n}
    return sum(by_method.values()), by_method


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--sim-seconds", type=float, default=2.0)
    parser.add_argument("--blocks", type=int, default=16, help="Python blocks in the chain (default 16)")
    parser.add_argument("--evals", type=int, default=5000, help="evaluations of the warm chain per round")
    args = parser.parse_args()
    if args.rounds < 1 or args.sim_seconds <= 0 or args.blocks < 1 or args.evals < 1:
        parser.error("--rounds, --blocks and --evals must be >= 1 and --sim-seconds > 0")

    callbacks, by_method = etg_callbacks_per_step()  # also loads the compiled kernels
    advance_interleaved([plant_alone_loop(), plant_with_chain(0), plant_with_chain(args.blocks)], 0.1)
    walls: dict[str, list[float]] = {"plant": [], "path": [], "chain": []}
    in_loop: list[float] = []
    warm: list[float] = []
    step = 0.0
    print(f"reference loop before: {reference_ns():.0f} ns/iteration")
    for _ in range(args.rounds):
        loops = {
            "plant": plant_alone_loop(),
            "path": plant_with_chain(0),
            "chain": plant_with_chain(args.blocks),
        }
        advance_interleaved(list(loops.values()), args.sim_seconds)
        step = loops["plant"].yb.plant.time_step()
        if not np.array_equal(loops["path"].final_state(), loops["chain"].final_state()):
            raise RuntimeError("the chain changed the plant's motion")
        calls = sum(block.calls for block in loops["chain"].chain)
        if calls != args.blocks * round(args.sim_seconds / step):
            raise RuntimeError(f"the chain's blocks computed {calls} times, not once per step")
        for name, loop in loops.items():
            walls[name].append(loop.wall / args.sim_seconds)
        in_loop.append((walls["chain"][-1] - walls["path"][-1]) * step * 1e6 / args.blocks)
        warm.append(warm_chain_us(args.blocks, args.evals))
    print(f"reference loop after: {reference_ns():.0f} ns/iteration")

    per_step = {name: statistics.median(w) * step * 1e6 for name, w in walls.items()}
    labels = {
        "plant": "plant alone (bench_plant)",
        "path": "plant + C++ state path (MatrixGain of zeros, Adder; no Python block)",
        "chain": f"plant + C++ state path + {args.blocks} trivial Python blocks",
    }
    for name, label in labels.items():
        runs = ", ".join(f"{w * step * 1e6:.0f}" for w in walls[name])
        print(f"{label}: median {per_step[name]:.0f} µs per {step * 1e3:g} ms step (runs: {runs})")
    print("each Python block of the chain computed once per step (counted)")
    us_loop, us_warm = statistics.median(in_loop), statistics.median(warm)
    runs = ", ".join(f"{u:.1f}" for u in in_loop)
    print(
        f"per Python callback in the loop, (chain - C++ path) / {args.blocks}: {us_loop:.1f} µs "
        f"(runs: {runs})"
    )
    runs = ", ".join(f"{u:.1f}" for u in warm)
    print(
        f"per Python callback warm, the chain alone, {args.evals} evaluations: {us_warm:.1f} µs "
        f"(runs: {runs})"
    )
    listed = ", ".join(f"{key} {n:g}" for key, n in by_method.items())
    print(f"ETG run (paper_scenario('etg'), simulate.run): {callbacks:g} Python callbacks per step: {listed}")
    floor = per_step["plant"] + callbacks * us_loop
    print(
        f"floor = plant alone + {callbacks:g} callbacks x {us_loop:.1f} µs = {floor:.0f} µs per step: "
        "it leaves out the math in the callbacks and every port or state access beyond one Eval and one write"
    )
    print(f"floor ratio (callbacks only) = {floor / per_step['plant']:.2f}")


if __name__ == "__main__":
    main()
