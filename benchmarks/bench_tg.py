"""Cost of one trajectory-generator evaluation (Eq. 12), and of the ways to get its exact derivatives.

    python benchmarks/bench_tg.py [--calls 20000]

Prints medians over repeated batches (µs per call):
* the first call in this process (numba loading its on-disk cache, or compiling on a fresh install);
* ``tg_acceleration`` (default split: generated derivatives + block-structured solve) — budget ≤ 50 µs;
* its parts: the generated terms alone, compiled (numba) and interpreted, and the dense 9×9 solve it avoids;
* ``tg_acceleration`` with a non-default column split (dense path);
* the same objective derivatives (gradient, Hessian, third derivative of H)
  evaluated through ``pydrake.symbolic`` instead of generated code, for the
  choice of code generation (docs/paper-notes.md);
* a pure-Python reference loop in ns per iteration: this shared machine's
  speed drifts by up to ~1.7×, and this figure tells a slow moment from a slow change.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
import timeit
from collections.abc import Callable

import numpy as np
from _reference import reference_ns

from etg_drake.model import _kernels
from etg_drake.model.objective import objective_derivatives
from etg_drake.model.trajectory_generator import generator_terms, tg_acceleration
from etg_drake.model.transversality import N_GENERATED, _call_generated, generated_constants
from etg_drake.params import ControllerParams, RobotParams


def median_us(fn: Callable[[], object], calls: int, repeats: int = 7) -> float:
    fn()
    times = timeit.repeat(fn, number=calls, repeat=repeats)
    return statistics.median(times) / calls * 1e6


def symbolic_objective(
    robot: RobotParams, weights: list[float]
) -> Callable[[np.ndarray, np.ndarray], object]:
    """H's gradient, Hessian and contracted third derivative with pydrake.symbolic, evaluated per call."""
    from pydrake.symbolic import Evaluate, Jacobian, Variable, cos, sin, sqrt

    a = [Variable(f"a{i}") for i in range(1, 5)]
    v = [Variable(f"v{i}") for i in range(1, 5)]
    l1, l2, l3, l4 = robot.lengths
    rho = l1 + l2 * cos(a[1]) + l3 * cos(a[1] + a[2]) + l4 * cos(a[1] + a[2] + a[3])
    m23 = l2 * l3 * sin(a[2]) + l2 * l4 * sin(a[2] + a[3])
    m24 = l2 * l4 * sin(a[2] + a[3]) + l3 * l4 * sin(a[3])
    m34 = l3 * l4 * sin(a[3])
    h = -rho * sqrt(m23 * m23 + m24 * m24 + m34 * m34)
    for q, weight, lo, hi in zip(a, weights, robot.q_arm_lower, robot.q_arm_upper, strict=True):
        h = h + weight / (q - lo) + weight / (hi - q)
    g = Jacobian([h], a)[0]
    hess = Jacobian(g, a)
    hv = hess @ np.array(v)
    third = Jacobian(hv, a) @ np.array(v)
    exprs = np.concatenate([g, hess.ravel(), third]).reshape(-1, 1)

    def evaluate(qa: np.ndarray, va: np.ndarray) -> object:
        env = {**dict(zip(a, qa.tolist(), strict=True)), **dict(zip(v, va.tolist(), strict=True))}
        return Evaluate(exprs, env)

    return evaluate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=20000, help="calls per timed batch")
    args = parser.parse_args()
    robot, ctrl = RobotParams(), ControllerParams()
    other = ControllerParams(r_columns=["x_c", "y_c", "phi1", "q1", "q2", "q4"])
    q = np.array([0.3, -0.2, 0.4, 1.0, 2.0, 0.05, -math.pi / 8 - 0.1, math.pi / 8 + 0.1, 0.1])
    qd = np.random.default_rng(0).normal(size=9)
    target = np.array([2.0, 1.0, 0.3])
    start = time.perf_counter()
    terms = generator_terms(q, qd, target, robot, ctrl)
    first_ms = (time.perf_counter() - start) * 1e3
    print(f"first call (numba {'on' if _kernels.jit_enabled() else 'off'}): {first_ms:.0f} ms")
    interpreted = _kernels.interpreted("tg_terms_into")
    x, p, out = (
        np.concatenate([q, qd]),
        np.array(generated_constants(robot, ctrl.penalty_weights)),
        np.empty(N_GENERATED),
    )
    n = args.calls
    rows = [
        (
            "tg_acceleration, default split (budget 50)",
            median_us(lambda: tg_acceleration(q, qd, target, robot, ctrl), n),
        ),
        (
            "  generated terms alone",
            median_us(lambda: _call_generated(q, qd, robot, ctrl.penalty_weights), n),
        ),
        ("  generated terms alone, interpreted", median_us(lambda: interpreted(x, p, out), n // 4)),
        ("  numpy dense 9x9 solve (avoided)", median_us(lambda: np.linalg.solve(terms.E, terms.v1), n)),
        (
            "tg_acceleration, other split (dense path)",
            median_us(lambda: tg_acceleration(q, qd, target, robot, other), n // 10),
        ),
        (
            "objective derivatives, generated",
            median_us(lambda: objective_derivatives(q[5:], qd[5:], robot, ctrl.penalty_weights), n),
        ),
    ]
    sym = symbolic_objective(robot, ctrl.penalty_weights)
    rows.append(
        ("objective derivatives, pydrake.symbolic", median_us(lambda: sym(q[5:], qd[5:]), max(n // 100, 10)))
    )
    rows.append(("reference loop (x = i * 1.5 + 2.0), ns/iteration", reference_ns()))
    width = max(len(r[0]) for r in rows)
    for name, us in rows:
        unit = "ns" if name.endswith("ns/iteration") else "us"
        print(f"{name:<{width}}  {us:9.1f} {unit}")


if __name__ == "__main__":
    main()
