"""The elastic arm on the full 12 s paper runs: ablation (gears welded) and time-step halving.

Prints, for TG and ETG (the experiment's loop: tracking on), the 10–20 Hz band RMS of the
gravity-removed tip acceleration (X / Y / Z), the task time and the residual vibration with

* the elastic gears (default),
* the gears welded (``plant: {rigid_arm: true}``, the cause removed),
* the elastic gears at half the plant's time step (0.5 ms; the controller stays at 1 ms),

and the ratios elastic / welded and h/2 vs h.  Figures in docs/plant.md.

Run: .venv/bin/python benchmarks/bench_elastic.py [--generators tg etg] [--duration 12]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

import numpy as np

from etg_drake.metrics import compute_metrics
from etg_drake.plant.params import PlantParams
from etg_drake.scenario import paper_scenario
from etg_drake.simulate import run


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--generators", nargs="+", default=["tg", "etg"], choices=["tg", "etg"])
    parser.add_argument("--duration", type=float, default=12.0)
    args = parser.parse_args()
    cases = {
        "elastic": PlantParams(),
        "welded": PlantParams(rigid_arm=True),
        "elastic, h/2": PlantParams(time_step=5e-4),
    }
    print("| generator | plant | status | task time, s | 10–20 Hz band RMS X / Y / Z, m/s² "
          "| residual tip deflection RMS / peak, mm | wall, s |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for gen in args.generators:
        res = {}
        for name, plant in cases.items():
            sc = dataclasses.replace(paper_scenario(gen), plant=plant, duration=args.duration)
            wall0 = time.perf_counter()
            out = run(sc)
            m = compute_metrics(out.log, sc.robot, sc.tolerance_m, status=out.status)
            res[name] = m
            band = " / ".join(f"{v:.4f}" for v in m["tip_accel_band_10_20hz"])
            tt = m["task_time_s"]
            rms, peak = m.get("residual_tip_deflection_rms_m"), m.get("residual_tip_deflection_peak_m")
            resid = "—" if rms is None else f"{1e3 * rms:.3f} / {1e3 * peak:.3f}"
            print(
                f"| {gen} | {name} | {m['status']} | {'—' if tt is None else f'{tt:.3f}'} | {band} | {resid} "
                f"| {time.perf_counter() - wall0:.0f} |",
                flush=True,
            )
        b = {n: np.array(r["tip_accel_band_10_20hz"], dtype=float) for n, r in res.items()}
        ratio = b["elastic"] / b["welded"]
        half = b["elastic, h/2"] / b["elastic"] - 1.0
        t1, t2 = res["elastic"]["task_time_s"], res["elastic, h/2"]["task_time_s"]
        dt = "—" if t1 is None or t2 is None else f"{100 * (t2 / t1 - 1):+.2f} %"
        print(
            f"\n{gen}: band RMS elastic / welded X / Y / Z = {' / '.join(f'{r:.2f}' for r in ratio)}; "
            f"h/2 vs h: band RMS {' / '.join(f'{100 * r:+.1f} %' for r in half)}, task time {dt}\n",
            flush=True,
        )


if __name__ == "__main__":
    main()
