"""The ``etg-drake`` command line.

Heavy imports (pydrake, matplotlib) happen inside the subcommands, so that
``etg-drake --help`` answers at once.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

EXIT_BAD_INPUT = 2


def _cmd_ideal(args: argparse.Namespace) -> int:
    from etg_drake.ideal_report import run_ideal_report
    from etg_drake.params import ControllerParams, RobotParams, load_params

    robot = load_params(RobotParams, filename=args.robot) if args.robot else RobotParams()
    controller = (
        load_params(ControllerParams, filename=args.controller) if args.controller else ControllerParams()
    )
    if args.duration <= 0:
        raise _BadInput("--duration: must be > 0 (allowed range (0, inf))")
    report = run_ideal_report(robot, controller, duration=args.duration)
    print("Ideal model, Eq. (12) integrated from q0 of Section 5.2 to p_f = [2.0, 1.0, 0.3]:")
    for line in report.lines():
        print("  " + line)
    if args.json:
        path = Path(args.json)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(json.dumps(dataclasses.asdict(report), indent=2) + "\n")
        tmp.replace(path)
        print(f"wrote {path}")
    return 0


class _BadInput(Exception):
    pass


def _prepare_out_dir(path: Path, overwrite: bool) -> Path:
    """An output directory that does not hold an earlier run (unless ``overwrite``)."""
    if path.exists() and any(path.iterdir()) and not overwrite:
        raise _BadInput(f"--out: {path} already holds files; choose another directory or pass --overwrite")
    path.mkdir(parents=True, exist_ok=True)
    return path


def _start_meshcat():  # type: ignore[no-untyped-def]
    from pydrake.geometry import StartMeshcat

    meshcat = StartMeshcat()
    print(f"Meshcat is serving the live view at {meshcat.web_url()}", flush=True)
    return meshcat


def _cmd_simulate(args: argparse.Namespace) -> int:
    from etg_drake.scenario import load_scenario
    from etg_drake.simulate import StopRequest, run, stop_on_signals, terminal_progress, write_outputs

    scenario = load_scenario(filename=args.scenario)
    if args.generator:
        scenario.generator = args.generator
        scenario.validate()
    out = _prepare_out_dir(
        Path(args.out or f"out/{Path(args.scenario).stem}-{scenario.generator}"), args.overwrite
    )
    meshcat = _start_meshcat() if args.meshcat else None
    with stop_on_signals(StopRequest()) as stop:
        outcome = run(scenario, meshcat=meshcat, stop=stop, progress=terminal_progress(scenario.generator))
        metrics = write_outputs(outcome, out)
    print(_summary_line(metrics))
    print(f"wrote {out / 'metrics.json'} and {out / 'log.npz'}")
    return 0 if metrics["status"] == "ok" else 1


def _cmd_paper(args: argparse.Namespace) -> int:
    from etg_drake.paper import run_paper, run_variants, summary_table, variants_table
    from etg_drake.simulate import StopRequest, stop_on_signals

    out = _prepare_out_dir(Path(args.out), args.overwrite)
    meshcat = _start_meshcat() if args.meshcat else None
    with stop_on_signals(StopRequest()) as stop:
        result = run_paper(out, meshcat=meshcat, stop=stop)
        for name in result.metrics:
            print(_summary_line(result.metrics[name]))
        if result.status != "interrupted":
            print()
            print(summary_table(result.summary))
        if args.variants and result.status != "interrupted":
            print("\nReadings of the paper (etg-drake paper --variants):")
            rows = run_variants(
                out / "variants", stop=stop, progress=lambda n: print(f"  running {n} ...", flush=True)
            )
            print(variants_table(rows))
    print(f"\nwrote {len(result.files)} files into {out} in {result.summary['wall_time_s']:.1f} s")
    return 0 if result.status == "ok" else 1


def _summary_line(m: dict[str, Any]) -> str:
    tt = m.get("task_time_s")
    task = f"{tt:.3f} s" if isinstance(tt, float) else "not reached"
    peak = m.get("tau_peak") or [float("nan")] * 2
    detail = f" ({m['status_detail']})" if m.get("status_detail") else ""
    return (
        f"{m['generator']}: status {m['status']}{detail}; task time {task}; "
        f"final error {m['final_position_error_m']:.2e} m; "
        f"wheel torque peak {peak[0]:.3f}, {peak[1]:.3f} N·m; "
        f"u(0) {m['u_initial']:.3f}, u_min {m['u_min']:.3f}"
    )


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="etg-drake",
        description=(
            "Extended trajectory generator (Pajak 2021) for a nonholonomic mobile manipulator "
            "as a Drake systems diagram."
        ),
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    ideal = sub.add_parser(
        "ideal",
        help="integrate the TG (Eq. 12) on the ideal model, no dynamics, and print the task figures",
        description="Integrate Eq. (12) from q0 of Section 5.2 to p_f; print the task figures.",
    )
    ideal.add_argument("--robot", metavar="YAML", help="RobotParams overrides (Table 1 by default)")
    ideal.add_argument("--controller", metavar="YAML", help="ControllerParams overrides (Table 1 by default)")
    ideal.add_argument("--duration", type=float, default=12.0, help="simulated time in s (default 12)")
    ideal.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    ideal.set_defaults(func=_cmd_ideal)

    simulate = sub.add_parser(
        "simulate",
        help="run a scenario's diagram (controller + simulated youBot) and write metrics.json and log.npz",
        description=(
            "Run the closed loop of Figs. 1-2 on the compliant youBot for a YAML scenario "
            "(keys q0, target, generator, duration, tolerance_m, robot, controller, plant; all optional). "
            "Exit status 0 when the task is done, 1 when the run ended otherwise, 2 for bad input."
        ),
    )
    simulate.add_argument("scenario", metavar="SCENARIO.yaml", help="the scenario file")
    simulate.add_argument(
        "--generator",
        choices=("tg", "etg", "etg_timewarp"),
        help="override the scenario's generator (etg_timewarp: the time-warped ETG, not in the paper)",
    )
    simulate.add_argument(
        "--out", metavar="DIR", help="output directory (default out/<scenario>-<generator>)"
    )
    simulate.add_argument("--meshcat", action="store_true", help="serve the live Meshcat view while it runs")
    simulate.add_argument("--overwrite", action="store_true", help="allow writing into a non-empty --out")
    simulate.set_defaults(func=_cmd_simulate)

    paper = sub.add_parser(
        "paper",
        help="reproduce Section 5.3: TG vs ETG on the compliant youBot; figures, metrics, replay.html",
        description=(
            "Run the paper's experiment (Section 5.2) with TG and ETG on the compliant youBot and write "
            "per-run metrics.json and log.npz, summary.json/summary.md, the PNG figures of Figs. 5-9 and "
            "replay.html (offline Meshcat recording of both runs) into --out. Headless by default."
        ),
    )
    paper.add_argument(
        "--out", metavar="DIR", default="out/paper", help="output directory (default out/paper)"
    )
    paper.add_argument(
        "--meshcat", action="store_true", help="also serve the live Meshcat view and print its URL"
    )
    paper.add_argument(
        "--variants",
        action="store_true",
        help="also run the paper's open readings (r, u(0)) and print their table",
    )
    paper.add_argument("--overwrite", action="store_true", help="allow writing into a non-empty --out")
    paper.set_defaults(func=_cmd_paper)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_BAD_INPUT
    from etg_drake.errors import ConfigError, SingularConfigurationError

    try:
        return int(args.func(args))
    except (ConfigError, SingularConfigurationError, _BadInput) as err:
        print(f"etg-drake: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except FileNotFoundError as err:
        print(f"etg-drake: error: no such file: {err.filename or err}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    raise SystemExit(main())
