"""The paper's scenario (Section 5.2) with the paper's ETG and with ``etg_timewarp`` (docs/timewarp.md).

    python benchmarks/timewarp_paper.py [--duration 12] [--ablations] [--out out/timewarp_paper]

On the elastic arm with the experiment's controller (``scenario.experiment_controller()``: the
tracking loop, what ``etg-drake paper`` runs).  Prints (and writes to ``--out``/table.md) one row
per run: task time, first entry into the 3.7 mm ball, the largest tip error after it (and whether
the tip left the ball), peak wheel torques, the excess over the limits, the infeasible VCC steps,
the tip acceleration's 10–20 Hz band, the residual vibration (the 10–20 Hz band over the second
after the task time) and u (σ) at t = 0.  ``--ablations`` adds ``etg_timewarp`` with each of its
pieces switched off in turn (docs/timewarp.md, "Ablations").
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


def warp_figures(log: Any) -> dict[str, Any]:
    """``sigma_initial`` (σ at t = 0), ``braking_steps`` (steps with β < 0) and ``speed_capped_steps``
    (steps with the look-ahead's σ cap below 1) of a log with a ``warp`` signal (``etg_timewarp``);
    empty otherwise.  Also read by ``benchmarks/random_suite.py``."""
    if "warp" not in log:
        return {}
    warp = log["warp"]
    return {
        "sigma_initial": float(warp[0, 0]),
        "braking_steps": int((warp[:, 1] < 0.0).sum()),
        "speed_capped_steps": int((warp[:, 2] < 1.0).sum()),
    }


def run_variant(generator: str, time_warp: dict[str, Any], duration: float) -> dict[str, Any]:
    """metrics.json of the paper scenario for ``generator`` with these ``EtgTimewarpConfig`` fields, on
    the elastic arm with the experiment's controller (its ``max_error_after_first_reach_m`` is the
    largest ‖k(q) − p_f‖ after the first entry into the ball), plus for ``etg_timewarp`` the figures
    of :func:`warp_figures`."""
    from etg_drake.generators.etg_timewarp import EtgTimewarpConfig
    from etg_drake.scenario import paper_scenario
    from etg_drake.simulate import outcome_metrics, run

    config = EtgTimewarpConfig(**time_warp) if generator == "etg_timewarp" else generator
    sc = paper_scenario(config, duration=duration)
    outcome = run(sc)
    m = outcome_metrics(outcome)
    m.update(warp_figures(outcome.log))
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
        "| run | task time, s | first entry, s | max error after first entry, mm (left the ball?) "
        "| peak wheel τ, N·m | limit excess, N·m | infeasible VCC steps | 10–20 Hz X / Y / Z, m/s² "
        "| residual 10–20 Hz X / Y / Z, m/s² | u(0) / σ(0) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, m in rows.items():
        left = left_the_ball(m)
        err = m.get("max_error_after_first_reach_m")
        err_mm = None if err is None else 1e3 * err
        sigma0 = _f(m.get("sigma_initial"), ".3f")
        lines.append(
            f"| {name} | {_f(m['task_time_s'], '.3f')} | {_f(m['task_time_first_reach_s'], '.3f')} "
            f"| {_f(err_mm, '.2f')} ({'—' if left is None else ('yes' if left else 'no')}) "
            f"| {_f(m['tau_peak'][:2], '.3f')} | {_f(m['tau_limit_excess'], '.3f')} "
            f"| {m['vcc_infeasible_steps']} | {_f(m['tip_accel_band_10_20hz'], '.4f')} "
            f"| {_f(m.get('residual_band_accel_rms'), '.5f')} | {_f(m['u_initial'], '.3f')} / {sigma0} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=12.0, help="simulated time, s (default 12)")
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
