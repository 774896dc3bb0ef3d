"""Cost of one full controller update through the diagram (projection, e, TG, M/c, DP, VCC, TS, DM).

    python benchmarks/bench_controller.py [--updates 2000]

Each update moves the plant state a little (so that every cached port value
is invalid) and evaluates the DM's τ output, which pulls the whole chain of
Fig. 2.  Prints the median over batches, the cost of the state change alone,
and the difference (budget 150 µs, for the paper's loop and for ``etg_timewarp`` and ``etg_fast`` on
both loops, whose look-ahead and stopping-bound updates, discrete events outside the τ chain, are
timed on their own lines).  The ``+ tracking``
lines are the same with ``controller.tracking`` on (not in the paper; the
reference model's state is moved too, so the generator on it recomputes).
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

import numpy as np
from _reference import reference_ns

from etg_drake.diagram import build_diagram
from etg_drake.generators.etg_fast import EtgFastConfig
from etg_drake.params import ControllerParams, TrackingParams
from etg_drake.scenario import paper_scenario


def measure(generator: str, updates: int, batches: int, tracking: bool = False) -> tuple[float, float]:
    """(median µs of state change + full update, median µs of the state change alone)."""
    ctrl = ControllerParams(tracking=TrackingParams(enabled=tracking))
    built = build_diagram(paper_scenario(generator, controller=ctrl))
    ctx = built.diagram.CreateDefaultContext()
    plant = built.youbot.plant
    pctx = plant.GetMyMutableContextFromRoot(ctx)
    qd = np.zeros(9)
    qd[[0, 2, 3, 4]] = [0.3, 0.1, 6.0, 5.0]
    x0 = built.youbot.from_paper(built.scenario.q0_array, qd)
    dm = built.blocks.DM
    dm_ctx = dm.GetMyContextFromRoot(ctx)
    tau_port = dm.GetOutputPort("tau")
    states = [x0 + 1e-6 * np.random.default_rng(i).normal(size=x0.size) for i in range(64)]
    ref = built.blocks.reference_model
    rctx = ref.GetMyMutableContextFromRoot(ctx) if ref is not None else None
    x_ref = np.concatenate([built.scenario.q0_array, qd])
    refs = [x_ref + 1e-6 * np.random.default_rng(100 + i).normal(size=x_ref.size) for i in range(64)]

    def batch(evaluate: bool) -> float:
        t0 = time.perf_counter()
        for k in range(updates):
            plant.SetPositionsAndVelocities(pctx, states[k % 64])
            if rctx is not None:
                rctx.SetDiscreteState(refs[k % 64])
            if evaluate:
                tau_port.Eval(dm_ctx)
        return (time.perf_counter() - t0) / updates * 1e6

    batch(True)
    full = statistics.median(batch(True) for _ in range(batches))
    setting = statistics.median(batch(False) for _ in range(batches))
    return full, setting


def speed_bound_block(generator: str, name: str) -> tuple[Any, Any, np.ndarray]:
    """(block, its context, x) for a generator's speed-bound block ``name`` (the look-ahead, the
    stopping bound) on the experiment's controller, its ``state`` and ``warp`` inputs fixed at a moving
    state x and σ = 0.5."""
    built = build_diagram(paper_scenario(generator))  # the experiment's controller: x_r is its input
    ctx = built.diagram.CreateDefaultContext()
    block = getattr(built.blocks.generator, name)
    bctx = block.GetMyMutableContextFromRoot(ctx)
    qd = np.zeros(9)
    qd[[0, 2, 3, 4]] = [0.3, 0.1, 6.0, 5.0]
    x = np.concatenate([built.scenario.q0_array, qd])
    block.GetInputPort("state").FixValue(bctx, x)
    block.GetInputPort("warp").FixValue(bctx, np.array([0.5, 0.0, 2.0]))
    return block, bctx, x


def measure_lookahead(updates: int, batches: int) -> float:
    """Median µs of one update of etg_timewarp's look-ahead (one predicted step from the reference
    model's x_r: e's terms, the warp directions, M and c, the speed bound, the Euler step), through
    its forced discrete update."""
    look, lctx, _ = speed_bound_block("etg_timewarp", "look_ahead")
    out = look.AllocateDiscreteVariables()

    def batch() -> float:
        t0 = time.perf_counter()
        for _ in range(updates):
            look.CalcForcedDiscreteVariableUpdate(lctx, out)
        return (time.perf_counter() - t0) / updates * 1e6

    batch()
    return statistics.median(batch() for _ in range(batches))


def measure_stopping_bound(updates: int, batches: int) -> dict[str, float]:
    """Median µs of one update of etg_fast's stopping bound, through its forced discrete update, in its
    three kinds: a step of a receding horizon (one predicted point: e's terms, the warp directions, M
    and c, the point's terms), the step that completes the next horizon (and the braking curve over
    it), and a late step of a growing horizon (the start, after a pause or a goal move: a point and
    the curve over the points so far).  Each is timed from the bound's own state at that step of a
    horizon grown and receded from a moving state, so every curve is over real predicted points
    (each update writes into its own values, so every one starts from that state, as the look-ahead's
    do)."""
    bound, bctx, _ = speed_bound_block("etg_fast", "stopping_bound")
    bound.GetInputPort("paused").FixValue(bctx, np.array([1.0, 0.0]))
    out = bound.AllocateDiscreteVariables()
    n = EtgFastConfig().horizon_steps
    snapshots = {}
    at = {n - 2: "growing", n + 5: "step", 2 * n - 1: "completing"}  # updates done before the timed one
    for done in range(2 * n):
        if done in at:
            snapshots[at[done]] = bctx.get_discrete_state(0).CopyToVector()
        bound.CalcForcedDiscreteVariableUpdate(bctx, out)
        bctx.SetDiscreteState(out)

    def batch(count: int) -> float:  # the update writes into ``out``: the context's state stays
        t0 = time.perf_counter()
        for _ in range(count):
            bound.CalcForcedDiscreteVariableUpdate(bctx, out)
        return (time.perf_counter() - t0) / count * 1e6

    out_us = {}
    for name in ("step", "completing", "growing"):
        bctx.get_mutable_discrete_state(0).SetFromVector(snapshots[name])
        batch(updates)
        out_us[name] = statistics.median(batch(updates) for _ in range(batches))
    return out_us


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=2000, help="updates per timed batch")
    parser.add_argument("--batches", type=int, default=7)
    parser.add_argument(
        "--interleave",
        type=int,
        default=0,
        help="only ETG + tracking, etg_timewarp + tracking and its look-ahead, alternately, N rounds "
        "(on a loaded machine: the ratios, measured side by side)",
    )
    args = parser.parse_args()
    before = reference_ns()
    for k in range(args.interleave):
        etg = measure("etg", args.updates, args.batches, True)
        warp = measure("etg_timewarp", args.updates, args.batches, True)
        look = measure_lookahead(args.updates // 4, args.batches)
        d_etg, d_warp = etg[0] - etg[1], warp[0] - warp[1]
        print(
            f"round {k + 1}: etg + tracking {d_etg:7.1f} us, etg_timewarp + tracking {d_warp:7.1f} us "
            f"({d_warp / d_etg:.2f}x), its look-ahead {look:7.1f} us ({look / d_etg:.2f}x); "
            f"reference loop {reference_ns():.1f} ns",
            flush=True,
        )
    if args.interleave:
        return
    cases = (
        ("etg", False),
        ("etg_timewarp", False),
        ("tg", False),
        ("etg", True),
        ("etg_timewarp", True),
        ("etg_fast", False),
        ("etg_fast", True),
        ("tg", True),
    )
    for generator, tracking in cases:
        full, setting = measure(generator, args.updates, args.batches, tracking)
        label = f"{generator} + tracking" if tracking else generator
        budgeted = not tracking or generator in ("etg_timewarp", "etg_fast")
        budget = "budget 150 us" if budgeted else "not budgeted"
        if generator == "etg_timewarp":
            budget += "; without its look-ahead, timed next"
        if generator == "etg_fast":
            budget += "; without its stopping bound, timed next"
        print(
            f"{label}: full controller update {full - setting:7.1f} us "
            f"(with state change {full:7.1f} us; state change alone {setting:5.1f} us; {budget})"
        )
        if generator == "etg_timewarp" and tracking:
            look = measure_lookahead(args.updates // 4, args.batches)
            print(
                f"etg_timewarp look-ahead (on x_r): one update (one predicted step per period) {look:7.1f} us"
            )
        if generator == "etg_fast" and tracking:
            sb = measure_stopping_bound(args.updates // 4, args.batches)
            print(
                f"etg_fast stopping bound (on x_r): a step of its horizon {sb['step']:7.1f} us, "
                f"the step that completes it {sb['completing']:7.1f} us, "
                f"a late step of a growing horizon {sb['growing']:7.1f} us"
            )
    print(f"reference loop: {before:.1f} ns/iteration before, {reference_ns():.1f} after (machine speed)")


if __name__ == "__main__":
    main()
