"""The controller's rigid dynamics: the generated kernel against the MultibodyPlant it was generated from.

Prints µs per call of ``RigidModel.controller_terms`` (M, c, N, P M, P c from the generated,
numba-compiled code) and of ``RigidModel.mass_matrix_and_bias_mbp`` (M, c through pydrake), best
of 5 × 2000 calls, with the machine's reference loop before and after.

Run: python benchmarks/bench_rigid.py
"""

from __future__ import annotations

import sys
import timeit
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

import numpy as np
from _reference import reference_ns

from etg_drake.params import RobotParams
from etg_drake.plant.rigid_model import RigidModel


def main() -> None:
    rigid = RigidModel(RobotParams())
    q, v = np.linspace(0.1, 0.9, 9), np.linspace(-0.5, 0.5, 9)
    rigid.controller_terms(q, v)  # compile or load the kernel
    print(f"reference loop before: {reference_ns():.0f} ns/iteration")
    for name, call in (
        ("generated controller_terms (M, c, N, P M, P c)", lambda: rigid.controller_terms(q, v)),
        ("pydrake mass_matrix_and_bias_mbp (M, c)", lambda: rigid.mass_matrix_and_bias_mbp(q, v)),
    ):
        best = min(timeit.repeat(call, number=2000, repeat=5)) / 2000 * 1e6
        print(f"{name}: {best:.1f} µs per call")
    print(f"reference loop after: {reference_ns():.0f} ns/iteration")


if __name__ == "__main__":
    main()
