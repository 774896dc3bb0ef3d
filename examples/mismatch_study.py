"""The paper's experiment on robots that are not the controller's model, with or without tracking.

For each case (nominal, +0.5 kg tip payload, link and platform masses ×1.2 and ×0.8, friction ×2)
run the scenario of Section 5.2 on the perturbed plant and print one Markdown row: status, task
time, final error, peak wheel torques, limit and margin excess, tip-acceleration RMS and 10–20 Hz
band, and (with tracking) the largest gap between the reference model and the robot.

    python examples/mismatch_study.py                      # ETG with tracking, 12 s, all cases
    python examples/mismatch_study.py --no-tracking        # the paper's loop (the arm cases diverge)
    python examples/mismatch_study.py --generator tg --cases payload,x1.2
    python examples/mismatch_study.py --plot docs/figures/mismatch_tracking.png
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from etg_drake.metrics import compute_metrics
from etg_drake.params import ControllerParams, TrackingParams
from etg_drake.plant.params import PlantParams
from etg_drake.scenario import paper_scenario
from etg_drake.simulate import run

CASES = {
    "nominal": PlantParams(),
    "payload": PlantParams(tip_payload_mass=0.5),
    "x1.2": PlantParams(arm_mass_scale=1.2, platform_mass_scale=1.2),
    "x0.8": PlantParams(arm_mass_scale=0.8, platform_mass_scale=0.8),
    "friction2": PlantParams(friction_scale=2.0),
}


def fmt(x: object, digits: int = 4) -> str:
    if x is None:
        return "—"
    arr = np.atleast_1d(np.asarray(x, dtype=float))
    return " / ".join(f"{v:.{digits}g}" for v in arr)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generator", choices=("tg", "etg"), default="etg")
    parser.add_argument("--duration", type=float, default=12.0, help="simulated seconds per case")
    parser.add_argument("--cases", default=",".join(CASES), help=f"comma-separated, of {', '.join(CASES)}")
    parser.add_argument("--no-tracking", action="store_true", help="the paper's loop, without tracking")
    parser.add_argument("--plot", metavar="PNG", help="also plot each case's wheel torques and q₄")
    args = parser.parse_args()
    names = [c.strip() for c in args.cases.split(",") if c.strip()]
    unknown = sorted(set(names) - set(CASES))
    if unknown:
        parser.error(f"--cases: unknown {', '.join(unknown)}; allowed: {', '.join(CASES)}")
    ctrl = ControllerParams(tracking=TrackingParams(enabled=not args.no_tracking))
    print(
        "| case | status | task time [s] | final error [m] | peak wheel τ [N·m] | limit / margin excess | "
        "tip RMS X/Y/Z [m/s²] | 10–20 Hz X/Y/Z [m/s²] | max gap q₄ / φ₁ [rad] | wall [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    logs: dict[str, dict[str, np.ndarray]] = {}
    for name in names:
        sc = paper_scenario(args.generator, plant=CASES[name], duration=args.duration, controller=ctrl)
        wall = time.perf_counter()
        outcome = run(sc)
        wall = time.perf_counter() - wall
        logs[name] = outcome.log
        status = outcome.status if outcome.status == "ok" else f"{outcome.status}: {outcome.detail[:60]}"
        if outcome.status != "ok":
            print(f"| {name} | {status} | — | — | — | — | — | — | — | {wall:.0f} |")
            continue
        m = compute_metrics(outcome.log, sc.robot, tolerance_m=sc.tolerance_m)
        gap = m.get("tracking_error_max")  # φ₁, φ₂, q₁…q₄; present with tracking
        gap = "—" if gap is None else fmt([gap[5], gap[0]], 2)
        print(
            f"| {name} | {status} | {fmt(m['task_time_s'])} | {fmt(m['final_position_error_m'], 2)} | "
            f"{fmt(m['tau_peak'][:2], 3)} | {fmt([m['tau_limit_excess'], m['tau_margin_excess']], 2)} | "
            f"{fmt(m['tip_accel_rms'], 3)} | {fmt(m['tip_accel_band_10_20hz'], 2)} | {gap} | {wall:.0f} |",
            flush=True,
        )
    if args.plot:
        plot(logs, args.plot, limit=float(sc.controller.tau_max[0]))
        print(f"wrote {args.plot}")


def plot(logs: dict[str, dict[str, np.ndarray]], png: str, limit: float) -> None:
    """Per case: the wheel torques against the limit, and q₄ of the robot and of the reference."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(logs), figsize=(3.2 * len(logs), 5.2), sharex=True, squeeze=False)
    for col, (name, log) in enumerate(logs.items()):
        top, bottom = axes[0, col], axes[1, col]
        top.plot(log["tau_t"], log["tau"][:, 0], label="τ_φ₁")
        top.plot(log["tau_t"], log["tau"][:, 1], label="τ_φ₂")
        for sign in (-1, 1):
            top.axhline(sign * limit, color="r", ls="--", lw=0.8)
        top.set_title(name)
        bottom.plot(log["q_t"], log["q"][:, 8], label="q₄ robot")
        if "reference" in log:
            bottom.plot(log["reference_t"], log["reference"][:, 8], "--", label="q₄ reference")
        bottom.set_xlabel("t [s]")
    axes[0, 0].set_ylabel("wheel torque [N·m]")
    axes[1, 0].set_ylabel("q₄ [rad]")
    axes[0, 0].legend(fontsize=7)
    axes[1, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
