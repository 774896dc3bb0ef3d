"""``etg_fast`` with each of its pieces switched off alone (docs/etg_fast.md, "Ablations").

    python benchmarks/etg_fast_ablation.py [--out out/etg_fast_ablation] [--jobs 2]

On the elastic arm with the experiment's controller, as ``etg-drake compare`` runs an online
generator (each run ends 2 s after arrival; compare's residual and band figures), on two cases: the
paper's task, and the paper's task with the events catalogue's ``goal_three`` case (the goal moves
three times; ``examples/compare/events.yaml``).  Prints and writes ``table.md``: per case and
variant, the task time, the excess over the limits and over the margins, the infeasible VCC steps,
the residual vibration (10–20 Hz over the second after the task time) and the 10–20 Hz band of the
whole run (Y, Z).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

VARIANTS: dict[str, dict[str, Any]] = {
    "etg_fast": {},
    "no stopping bound (stopping_fraction: 0)": {"stopping_fraction": 0.0},
    "no shaping (shaping_time_s: 0)": {"shaping_time_s": 0.0},
    "no stop and restart (sigma_floor: 0)": {"sigma_floor": 0.0},
    "arrival above the TG's pace (sigma_max: 8)": {"sigma_max": 8.0},
}
CASES = ("paper task", "goal_three")
CATALOGUE = Path(__file__).resolve().parents[1] / "examples" / "compare" / "events.yaml"


def scenario(case: str, fields: dict[str, Any]) -> Any:
    """The case's scenario with ``etg_fast`` configured by ``fields``, and its duration."""
    from etg_drake.compare.catalogue import case_scenario, load_catalogue
    from etg_drake.generators.etg_fast import EtgFastConfig
    from etg_drake.scenario import paper_scenario

    sc = paper_scenario(EtgFastConfig(**fields))
    if case == "paper task":
        return sc, sc.duration
    catalogue = load_catalogue(CATALOGUE)
    index, entry = next((i, c) for i, c in enumerate(catalogue.cases) if c.name == case)
    return case_scenario(sc, entry, index, catalogue.duration_s), catalogue.duration_s


def run_one(args: tuple[str, str, Path]) -> dict[str, Any]:
    """One run's compare row figures."""
    from etg_drake import generators
    from etg_drake.compare.experiment import RUN_TAIL_S
    from etg_drake.compare.runs import RunTask, run_task

    case, variant, out = args
    sc, duration = scenario(case, VARIANTS[variant])
    task = RunTask("etg_fast", sc, None, duration, out, generators.spec("etg_fast"), done_hold_s=RUN_TAIL_S)
    m = run_task(task)["metrics"]
    resid = m.get("residual_band_rms")
    return {
        "case": case,
        "variant": variant,
        "status": m["status"],
        "task_time_s": m.get("task_time_s"),
        "tau_limit_excess": m.get("tau_limit_excess"),
        "tau_margin_excess": m.get("tau_margin_excess"),
        "vcc_infeasible_steps": m.get("vcc_infeasible_steps"),
        "residual_vibration": math.sqrt(sum(v * v for v in resid)) if resid else None,
        "band": m.get("tip_accel_band_10_20hz"),
    }


def table(rows: list[dict[str, Any]]) -> str:
    from etg_drake.compare.rows import fmt as f
    from etg_drake.compare.rows import residual_text

    lines = [
        "| case | variant | status | task time, s | limit excess, N·m | margin excess, N·m | "
        "infeasible VCC steps | residual, m/s² | 10–20 Hz Y / Z, m/s² |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        band = r["band"] or [None, None, None]
        lines.append(
            f"| {r['case']} | {r['variant']} | {r['status']} | {f(r['task_time_s'], '.3f')} | "
            f"{f(r['tau_limit_excess'], '.3f')} | {f(r['tau_margin_excess'], '.3f')} | "
            f"{r['vcc_infeasible_steps']} | "
            f"{residual_text(r['residual_vibration'])} | {f(band[1], '.4f')} / {f(band[2], '.4f')} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/etg_fast_ablation"))
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    from concurrent.futures import ProcessPoolExecutor

    todo = [(c, v, args.out / c.replace(" ", "_") / str(i)) for c in CASES for i, v in enumerate(VARIANTS)]
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(run_one, todo))
    text = table(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "table.md").write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
