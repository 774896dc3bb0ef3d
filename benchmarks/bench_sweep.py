"""Throughput of `etg-drake sweep`: the same 8 paper-length runs serially and on a 2-worker LocalCluster.

The runs are the paper's scenario (Section 5.2, 12 s simulated) with both generators and four safety
margins ε_τ (2 × 4).  Serially, each run is :func:`etg_drake.sweep.worker.run_task` called in this process
after one :func:`warm_up` (what a worker does, without Dask).  On the cluster, the runs are one sweep on a
LocalCluster of 2 single-threaded worker processes that is already started and warm; the one-time costs
(starting the cluster, importing pydrake in the workers, loading the compiled kernels) are printed
apart, and so is the per-task overhead:

* scheduling: from submission to the result on the client, less the task's own time on the worker
  (latency of the last task / tasks per worker, averaged);
* set-up in the task: the task's time less the simulation loop (loading the scenario, building the
  diagram, settling the plant on its contacts, computing and writing the metrics).

Prints the machine's load and the reference loop of benchmarks/_reference.py; the last line is
``speedup = S`` (serial wall / sweep wall, warm cluster).

Run: .venv/bin/python benchmarks/bench_sweep.py [--duration 12] [--workers 2]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _reference import reference_ns

from etg_drake.scenario import Scenario
from etg_drake.sweep import (
    Axis,
    SweepSpec,
    WarmUpPlugin,
    expand_runs,
    local_cluster,
    run_sweep,
    run_task,
    warm_up,
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=12.0, help="simulated s per run (paper: 12)")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    from distributed import Client

    spec = SweepSpec(
        base=Scenario(duration=args.duration),
        axes=[
            Axis(field="generator", values=["tg", "etg"]),
            Axis(field="controller.eps_tau", values=[0.05, 0.1, 0.15, 0.2]),
        ],
    )
    runs = expand_runs(spec)
    print(
        f"machine: load {os.getloadavg()[0]:.2f} (1 min), {os.cpu_count()} cores; "
        f"reference {reference_ns():.1f} ns"
    )
    print(f"{len(runs)} runs of {args.duration:g} s simulated (generator tg/etg x eps_tau 0.05-0.2)")

    with tempfile.TemporaryDirectory() as tmp:
        warm = warm_up()
        serial_rows: list[dict] = []

        def serial_half(half: list) -> float:
            t = time.perf_counter()
            serial_rows.extend(run_task(r.id, r.scenario_json, f"{tmp}/serial", False) for r in half)
            return time.perf_counter() - t

        # serially: half of the runs before the sweep and half after it, so that a drift of the shared
        # machine's speed weighs on both sides alike
        first = serial_half(runs[0::2])
        print(f"serial, first half: {first:.1f} s for {len(runs) // 2} runs, after a warm-up of {warm:.1f} s")

        t2 = time.perf_counter()
        cluster = local_cluster(args.workers)
        t3 = time.perf_counter()
        with Client(cluster) as client:
            client.register_plugin(WarmUpPlugin(), name=WarmUpPlugin.name)
            t4 = time.perf_counter()
            warm_workers = client.run(lambda dask_worker: dask_worker.etg_drake_warm_up_s)
            report = run_sweep(runs, Path(tmp) / "sweep", client=client, show_progress=False)
        cluster.close()
        sweep = max(r["latency_s"] for r in report.rows)  # submission to the last result
        print(f"writing sweep.json, results.csv, summary and figures: {report.wall_s - sweep:.1f} s")
        print(
            f"cluster: start (scheduler, {args.workers} worker processes importing pydrake) {t3 - t2:.1f} s, "
            f"warm-up on the workers {t4 - t3:.1f} s (each: "
            + ", ".join(f"{v:.1f}" for v in warm_workers.values())
            + " s)"
        )
        print(f"sweep:  {sweep:.1f} s for {len(runs)} runs on {args.workers} workers (warm cluster)")
        print(f"end to end with the cluster's start and warm-up: {sweep + t4 - t2:.1f} s")
        second = serial_half(runs[1::2])
        serial = first + second
        print(
            f"serial, second half: {second:.1f} s; serial total {serial:.1f} s "
            f"({serial / len(runs):.2f} s/run)"
        )

    rows = report.rows
    statuses = sorted({r["status"] for r in rows} | {r["status"] for r in serial_rows})
    sim = [r["metrics"]["wall_time_s"] for r in rows]
    task = [r["task_wall_s"] for r in rows]
    setup = [t - s for t, s in zip(task, sim, strict=True)]
    # the client sees a task's result `latency` after submission; per worker, the tasks run one after another
    per_worker: dict[str, list[dict]] = {}
    for r in rows:
        per_worker.setdefault(r["worker"], []).append(r)
    sched = []
    for worker_rows in per_worker.values():
        last = max(r["latency_s"] for r in worker_rows)
        sched.append((last - sum(r["task_wall_s"] for r in worker_rows)) / len(worker_rows))
    serial_task = statistics.mean(r["task_wall_s"] for r in serial_rows)
    serial_sim = statistics.mean(r["metrics"]["wall_time_s"] for r in serial_rows)
    print(f"statuses: {', '.join(statuses)}")
    print(
        f"per task on the cluster: {statistics.mean(task):.2f} s, of which simulation loop "
        f"{statistics.mean(sim):.2f} s and set-up {statistics.mean(setup):.2f} s; serially "
        f"{serial_task:.2f} s (loop {serial_sim:.2f} s, set-up {serial_task - serial_sim:.2f} s)"
    )
    print(f"scheduling and transfer per task: {statistics.mean(sched) * 1e3:.0f} ms")
    cpu_sweep = statistics.mean(r["task_cpu_s"] for r in rows)
    cpu_serial = statistics.mean(r["task_cpu_s"] for r in serial_rows)
    print(
        f"CPU time per task (its thread): {cpu_sweep:.2f} s on the workers, {cpu_serial:.2f} s serially; "
        f"on {args.workers} idle cores the sweep would be "
        f"{args.workers * cpu_serial / cpu_sweep:.2f}x faster, less the scheduling"
    )
    print(f"machine after: {os.getloadavg()[0]:.2f} load (1 min); reference {reference_ns():.1f} ns")
    print(f"speedup = {serial / sweep:.2f}")


if __name__ == "__main__":
    main()
