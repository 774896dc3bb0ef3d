"""The time-warp random suite: the paper's ETG and ``etg_timewarp`` on random point-to-point tasks.

    python benchmarks/random_suite.py [--n 30] [--seed 0] [--generators etg etg_timewarp]
                                      [--out out/random_suite]
    python benchmarks/random_suite.py --sweep DIR [DIR ...] [--out out/random_suite]

``--sweep`` tabulates the runs of ``etg-drake sweep`` directories instead (the suite of docs/timewarp.md:
``examples/sweeps/timewarp_random.yaml`` and ``timewarp_random_etg.yaml``): each run's task is
read back from its scenario in ``sweep.json`` (the draw's index, heading, distance, bearing), its
figures from its ``metrics.json``; runs not finished (no metrics, or ``interrupted``) are left out.

Tasks from :func:`etg_drake.sweep.tasks.draw_random_tasks` (heading, target 0.8–2.8 m away in any
direction, the paper's arm pose, 15 s).  Each finished run appends one line to ``runs.jsonl`` in
``--out`` (a rerun skips the runs already there, so an interrupted suite resumes); ``--table``
only prints the table of what is there.  ≈ 10 s of CPU per run on a quiet machine.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np
from timewarp_paper import warp_figures  # the script's own directory is on sys.path

KEYS = (
    "status",
    "reached",
    "task_time_s",
    "task_time_first_reach_s",
    "tau_limit_excess",
    "tau_margin_excess",
    "vcc_infeasible_steps",
    "u_min",
    "final_position_error_m",
    "tip_accel_rms",
    "tip_accel_band_10_20hz",
    "wall_time_s",
)


def run_one(task: Any, generator: str) -> dict[str, Any]:
    from etg_drake.simulate import outcome_metrics, run

    outcome = run(task.scenario(generator))
    m = outcome_metrics(outcome)
    row = {"generator": generator, "index": task.index, "heading": task.heading, "distance": task.distance,
           "direction": task.direction, **{k: m.get(k) for k in KEYS}}  # fmt: skip
    row.update(warp_figures(outcome.log))
    return row


def sweep_rows(dirs: list[Path], seed: int, n: int) -> list[dict[str, Any]]:
    """The finished runs of sweep directories as this script's rows (task matched to the draw)."""
    from etg_drake.sweep import draw_random_tasks

    tasks = draw_random_tasks(seed, n)
    rows = []
    for d in dirs:
        for spec in json.loads((d / "sweep.json").read_text())["runs"]:
            path = d / "runs" / spec["id"] / "metrics.json"
            if not path.exists():
                continue
            m = json.loads(path.read_text())
            if m.get("status") in ("interrupted", "error", "worker_lost"):
                continue
            sc = spec["scenario"]
            task = next(
                t
                for t in tasks
                if abs(t.heading - sc["q0"][2]) < 1e-12 and np.allclose(t.target, sc["target"])
            )
            if any(r["generator"] == sc["generator"] and r["index"] == task.index for r in rows):
                continue  # the same run in two directories (one copied into the other to resume)
            rows.append(
                {"generator": sc["generator"], "index": task.index, "heading": task.heading,
                 "distance": task.distance, "direction": task.direction, **{k: m.get(k) for k in KEYS}}
            )  # fmt: skip
    return rows


def load(path: Path) -> list[dict[str, Any]]:
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def _pct(xs: list[float], p: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, max(0, round(p * (len(xs) - 1))))]


def table(rows: list[dict[str, Any]], generators: list[str]) -> str:
    """Per-generator summary, then per-task rows side by side."""
    lines = [
        "| generator | runs | reached | limit excess > 0 | largest limit excess, N·m "
        "| runs with infeasible VCC steps | task time median / p10 / p90 / max, s (reached runs) |",
        "|---|---|---|---|---|---|---|",
    ]
    for g in generators:
        rs = [r for r in rows if r["generator"] == g]
        if not rs:
            continue
        reached = [r for r in rs if r["reached"]]
        exc = [r["tau_limit_excess"] or 0.0 for r in rs]
        times = [r["task_time_s"] for r in reached if r["task_time_s"] is not None]
        tt = "—"
        if times:
            tt = f"{statistics.median(times):.2f} / {_pct(times, 0.1):.2f} / {_pct(times, 0.9):.2f}"
            tt += f" / {max(times):.2f}"
        lines.append(
            f"| {g} | {len(rs)} | {len(reached)} | {sum(e > 0 for e in exc)} | {max(exc):.3f} "
            f"| {sum((r['vcc_infeasible_steps'] or 0) > 0 for r in rs)} | {tt} |"
        )
    lines += ["", "| task | heading, rad | target ρ, m / α, rad | " + " | ".join(
        f"{g}: status, time s, excess N·m, infeasible" for g in generators) + " |",
        "|---|---|---|" + "---|" * len(generators)]  # fmt: skip
    by = {(r["generator"], r["index"]): r for r in rows}
    for i in sorted({r["index"] for r in rows}):
        first = next(r for r in rows if r["index"] == i)
        cells = []
        for g in generators:
            r = by.get((g, i))
            if r is None:
                cells.append("—")
                continue
            t = r["task_time_s"]
            cells.append(
                f"{r['status']}, {t:.2f}"
                if isinstance(t, float) and math.isfinite(t)
                else f"{r['status']}, —"
            )
            cells[-1] += f", {r['tau_limit_excess'] or 0.0:.3f}, {r['vcc_infeasible_steps']}"
        lines.append(
            f"| {i} | {first['heading']:.3f} | {first['distance']:.2f} / {first['direction']:.3f} | "
            + " | ".join(cells) + " |"
        )  # fmt: skip
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=30, help="number of tasks (default 30)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--generators", nargs="+", default=["etg", "etg_timewarp"])
    parser.add_argument("--out", default="out/random_suite")
    parser.add_argument("--first", type=int, default=0, help="skip the tasks before this index (default 0)")
    parser.add_argument("--table", action="store_true", help="only print the table of the runs already done")
    parser.add_argument("--sweep", nargs="+", type=Path, help="tabulate these etg-drake sweep directories")
    args = parser.parse_args()
    if args.sweep:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        text = table(sweep_rows(args.sweep, args.seed, args.n), args.generators)
        (out / "table.md").write_text(text + "\n")
        print(text)
        print(f"wrote {out / 'table.md'}")
        return
    from etg_drake.sweep import draw_random_tasks

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "runs.jsonl"
    if not args.table:
        for task in draw_random_tasks(args.seed, args.n)[args.first :]:
            for g in args.generators:
                if (g, task.index) in {(r["generator"], r["index"]) for r in load(path)}:
                    continue
                t0 = time.perf_counter()
                row = run_one(task, g)
                with path.open("a") as f:
                    f.write(json.dumps(row) + "\n")
                wall = time.perf_counter() - t0
                print(
                    f"task {task.index} {g}: {row['status']}, excess {row['tau_limit_excess']}, "
                    f"infeasible {row['vcc_infeasible_steps']} ({wall:.0f} s)",
                    flush=True,
                )
    text = table([r for r in load(path) if r["index"] < args.n], args.generators)
    (out / "table.md").write_text(text + "\n")
    print(text)
    print(f"wrote {out / 'table.md'}")


if __name__ == "__main__":
    main()
