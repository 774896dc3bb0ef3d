"""The paper's scenario (Section 5.2) with the paper's ETG and with ``etg_timewarp`` (issue 14).

    python benchmarks/timewarp_paper.py [--duration 10] [--ablations] [--out out/timewarp_paper]

Prints (and writes to ``--out``/table.md) one row per run: task time, first entry into the 3.7 mm
ball and whether the tip left it afterwards, peak wheel torques, the excess over the limits, the
infeasible VCC steps, the tip-acceleration RMS and 10–20 Hz band.  ``--ablations`` adds
``etg_timewarp`` with each of its pieces switched off in turn (docs/controller.md).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

VARIANTS: dict[str, tuple[str, dict[str, Any]]] = {
    "etg (paper)": ("etg", {}),
    "etg_timewarp": ("etg_timewarp", {}),
}
ABLATIONS: dict[str, tuple[str, dict[str, Any]]] = {
    "etg_timewarp, damping: paper": ("etg_timewarp", {"damping": "paper"}),
    "etg_timewarp, no braking": ("etg_timewarp", {"brake_rate_max": 0.0}),
    "etg_timewarp, no look-ahead": ("etg_timewarp", {"lookahead_horizon_s": 0.0}),
    "etg_timewarp, sigma_max: 1": ("etg_timewarp", {"sigma_max": 1.0}),
}


def run_variant(generator: str, time_warp: dict[str, Any], duration: float) -> dict[str, Any]:
    """metrics.json of the paper scenario for ``generator`` with these ``TimeWarpParams`` fields.

    On the paper's loop (no tracking: ``etg_timewarp`` has none yet) and therefore on the welded
    plant (``plant: {rigid_arm: true}``): the paper's loop cannot hold the elastic arm at the
    target (README, "The elastic arm"), so both generators run where it can.
    """
    from etg_drake.params import ControllerParams, TimeWarpParams
    from etg_drake.plant.params import PlantParams
    from etg_drake.scenario import paper_scenario
    from etg_drake.simulate import outcome_metrics, run

    ctrl = ControllerParams(time_warp=TimeWarpParams(**time_warp))
    plant = PlantParams(rigid_arm=True)
    outcome = run(paper_scenario(generator, duration=duration, controller=ctrl, plant=plant))
    m = outcome_metrics(outcome)
    if "warp" in outcome.log:
        m["braking_steps"] = int((outcome.log["warp"][:, 1] < 0.0).sum())
    return m


def left_the_ball(m: dict[str, Any]) -> bool | None:
    """True if the tip left the tolerance ball after its first entry (None if it never entered)."""
    t, t1 = m.get("task_time_s"), m.get("task_time_first_reach_s")
    if t is None or t1 is None:
        return None
    return bool(t > t1 + 1e-9)


def _f(x: Any, spec: str) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, list):
        return " / ".join(_f(v, spec) for v in x)
    return format(x, spec)


def table(rows: dict[str, dict[str, Any]]) -> str:
    lines = [
        "| run | task time, s | first entry, s | left the ball after | peak wheel τ, N·m | limit excess, N·m "
        "| infeasible VCC steps | tip RMS X / Y / Z, m/s² | 10–20 Hz X / Y / Z, m/s² |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, m in rows.items():
        left = left_the_ball(m)
        lines.append(
            f"| {name} | {_f(m['task_time_s'], '.3f')} | {_f(m['task_time_first_reach_s'], '.3f')} "
            f"| {'—' if left is None else ('yes' if left else 'no')} | {_f(m['tau_peak'][:2], '.3f')} "
            f"| {_f(m['tau_limit_excess'], '.3f')} | {m['vcc_infeasible_steps']} "
            f"| {_f(m['tip_accel_rms'], '.3f')} | {_f(m['tip_accel_band_10_20hz'], '.4f')} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated time, s (default 10)")
    parser.add_argument("--ablations", action="store_true", help="also run each piece switched off")
    parser.add_argument("--out", default="out/timewarp_paper")
    args = parser.parse_args()
    variants = {**VARIANTS, **(ABLATIONS if args.ablations else {})}
    rows = {}
    for name, (generator, tw) in variants.items():
        rows[name] = run_variant(generator, tw, args.duration)
        print(f"  {name}: {rows[name]['status']}", flush=True)
    text = table(rows)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "table.md").write_text(text + "\n")
    print(text)
    print(f"wrote {out / 'table.md'}")


if __name__ == "__main__":
    main()
