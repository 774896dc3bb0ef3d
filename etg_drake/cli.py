"""The ``etg-drake`` command line.

Heavy imports (pydrake, matplotlib) happen inside the subcommands, so that
``etg-drake --help`` answers at once.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from etg_drake.params import GENERATORS

EXIT_BAD_INPUT = 2


def _cmd_ideal(args: argparse.Namespace) -> int:
    from etg_drake.ideal_report import run_ideal_report
    from etg_drake.io import write_json_atomic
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
        write_json_atomic(path, dataclasses.asdict(report))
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
    from etg_drake.live import LiveRecording, realtime_rate, serve_until_stopped
    from etg_drake.scenario import load_scenario
    from etg_drake.simulate import StopRequest, run, stop_on_signals, terminal_progress, write_outputs

    rate = realtime_rate(args.realtime_rate, meshcat=args.meshcat)
    scenario = load_scenario(filename=args.scenario)
    if args.generator:
        scenario.generator = args.generator
        scenario.validate()
    out = _prepare_out_dir(
        Path(args.out or f"out/{Path(args.scenario).stem}-{scenario.generator}"), args.overwrite
    )
    meshcat = _start_meshcat() if args.meshcat else None
    live = LiveRecording(meshcat) if meshcat is not None else None
    with stop_on_signals(StopRequest()) as stop:
        outcome = run(
            scenario,
            meshcat=meshcat,
            stop=stop,
            progress=terminal_progress(scenario.generator),
            before_start=live.before_start if live else None,
            realtime_rate=rate,
        )
        metrics = write_outputs(outcome, out)
    print(_summary_line(metrics))
    print(f"wrote {out / 'metrics.json'} and {out / 'log.npz'}")
    if live is not None and meshcat is not None and outcome.status != "interrupted":
        with stop_on_signals(StopRequest()) as early:  # Ctrl-C while publishing: no serving, no traceback
            live.publish(outcome)
        if not early.requested:
            serve_until_stopped(meshcat)  # Ctrl-C here ends the viewing, not the run: the status stands
    return 0 if metrics["status"] == "ok" else 1


def _cmd_sweep(args: argparse.Namespace) -> int:
    from etg_drake.simulate import StopRequest, stop_on_signals
    from etg_drake.sweep import MissingExtraError, SweepDirError, require_distributed, run_sweep
    from etg_drake.sweep_spec import expand_runs, load_sweep, random_suite

    try:
        require_distributed()
    except MissingExtraError as err:
        raise _BadInput(str(err)) from None
    if args.workers < 1:
        raise _BadInput(f"--workers: must be >= 1, got {args.workers}")
    if args.sweep is None and args.random is None:
        raise _BadInput("give SWEEP.yaml, or --random N for the built-in random suite")
    if args.random is not None and args.random < 1:
        raise _BadInput(f"--random: must be >= 1, got {args.random}")
    if args.sweep is not None:
        spec = load_sweep(filename=args.sweep)
        if args.random is not None:
            if spec.random is None:
                raise _BadInput(f"--random: {args.sweep} has no random: section to draw")
            spec.random.n, spec.random.seed = args.random, args.seed
        name = Path(args.sweep).stem
    else:
        spec = random_suite(args.random, args.seed)
        name = f"random-{args.random}-seed{args.seed}"
    spec.save_logs = spec.save_logs or args.save_logs
    runs = expand_runs(spec)
    out = Path(args.out or f"out/sweep-{name}")
    with stop_on_signals(StopRequest()) as stop:
        try:
            report = run_sweep(
                runs,
                out,
                save_logs=spec.save_logs,
                workers=args.workers,
                scheduler=args.scheduler,
                resume=args.resume,
                stop=stop,
            )
        except SweepDirError as err:
            raise _BadInput(str(err)) from None
    print((out / "summary.md").read_text(), end="")
    print(
        f"{report.n_done} runs done here, {report.n_skipped} already complete, {report.n_failed} failed, "
        f"{report.wall_s:.1f} s; wrote {out / 'results.csv'}, {out / 'summary.md'}, {out / 'summary.json'}"
    )
    if report.interrupted:
        print(f"interrupted: finish with  etg-drake sweep ... --out {out} --resume", file=sys.stderr)
        return 1
    return 0


def _cmd_paper(args: argparse.Namespace) -> int:
    from etg_drake.live import realtime_rate, serve_until_stopped
    from etg_drake.paper import run_paper, run_variants, summary_markdown, variants_table
    from etg_drake.simulate import StopRequest, stop_on_signals

    rate = realtime_rate(args.realtime_rate, meshcat=args.meshcat)
    out = _prepare_out_dir(Path(args.out), args.overwrite)
    meshcat = _start_meshcat() if args.meshcat else None
    with stop_on_signals(StopRequest()) as stop:
        result = run_paper(out, meshcat=meshcat, stop=stop, realtime_rate=rate)
        for name in result.metrics:
            print(_summary_line(result.metrics[name], label=name))
        if result.status != "interrupted":
            print()
            print(summary_markdown(result.summary), end="")
        if args.variants and result.status != "interrupted":
            print("\nReadings of the paper (etg-drake paper --variants):")
            rows = run_variants(
                out / "variants", stop=stop, progress=lambda n: print(f"  running {n} ...", flush=True)
            )
            print(variants_table(rows))
    print(f"\nwrote {len(result.files)} files into {out} in {result.summary['wall_time_s']:.1f} s")
    if meshcat is not None and (out / "replay.html") in result.files:
        serve_until_stopped(meshcat, what="both runs' recording (TG in front, ETG beside it)")
    return 0 if result.status == "ok" else 1


def _cmd_diagram(args: argparse.Namespace) -> int:
    from etg_drake.diagram import PLANT_BOX, build_diagram
    from etg_drake.graphviz import GraphvizError, block_names, draw_diagram
    from etg_drake.scenario import load_scenario, paper_scenario

    scenario = load_scenario(filename=args.scenario) if args.scenario else paper_scenario("etg")
    if args.generator:
        scenario.generator = args.generator
        scenario.validate()
    out = Path(args.out or f"out/diagram_{scenario.generator}.svg")
    built = build_diagram(scenario)
    try:
        draw_diagram(built.diagram, out, max_depth=args.depth)
    except (ValueError, GraphvizError) as err:
        raise _BadInput(str(err)) from err
    names = block_names(built.diagram)
    inside = " (drawn as one box; --depth 2 opens it)" if args.depth == 1 else ""
    print(f"wrote {out}: {len(names)} blocks, the plant is {PLANT_BOX!r}{inside}")
    print("  " + ", ".join(names))
    return 0


def _cmd_modes(args: argparse.Namespace) -> int:
    from etg_drake.io import write_json_atomic
    from etg_drake.modes import format_table, identify_modes, plot_modes
    from etg_drake.scenario import load_scenario

    scenario = load_scenario(filename=args.scenario) if args.scenario else load_scenario(data="{}")
    if args.generator:
        scenario.generator = args.generator
        scenario.validate()
    out = _prepare_out_dir(Path(args.out), args.overwrite)
    result = identify_modes(scenario)
    loop = "tracking" if result.tracking else "paper loop"
    print(f"closed-loop modes ({scenario.generator}, {loop}): {result.status}")
    print(format_table(result))
    write_json_atomic(out / "modes.json", result.to_json())
    plot_modes(result, out / "modes.png")
    print(f"wrote {out / 'modes.json'} and {out / 'modes.png'}")
    return 0 if result.status in ("ok", "not_reached") else 1


def _cmd_compare(args: argparse.Namespace) -> int:
    from etg_drake.compare import MissingExtraError, require
    from etg_drake.scenario import load_scenario

    try:
        require("toppra")
        require("ruckig")
    except MissingExtraError as err:
        raise _BadInput(str(err)) from None
    from etg_drake.compare.experiment import GENERATORS, run_compare
    from etg_drake.compare.planning import parse_modes
    from etg_drake.compare.rows import table

    only = [n.strip() for n in args.only.split(",")] if args.only else list(GENERATORS)
    bad = [n for n in only if n not in GENERATORS]
    if bad or not only:
        raise _BadInput(
            f"--only: unknown generator {', '.join(bad) or '(none)'}; allowed: {', '.join(GENERATORS)}"
        )
    modes = None
    if args.modes:
        try:
            modes = parse_modes(args.modes)
        except ValueError as err:
            raise _BadInput(
                f"--modes: {err} (expected F:ZETA,F:ZETA,..., e.g. 13.44:0.114,16.75:0.101)"
            ) from None
    if args.jobs < 1:
        raise _BadInput(f"--jobs: must be >= 1, got {args.jobs}")
    scenario = load_scenario(filename=args.scenario) if args.scenario else load_scenario(data="{}")
    out = _prepare_out_dir(Path(args.out), args.overwrite)
    result = run_compare(
        scenario, out, only=only, modes=modes, jobs=args.jobs, replay=not args.no_replay,
        log=lambda m: print(m, flush=True),
    )  # fmt: skip
    print()
    print(table(result.rows))
    parts = ", ".join(f"{k} {v:.1f} s" for k, v in result.timings_s.items())
    print(f"\nwrote {len(result.files)} files into {out}; {parts}")
    return 0 if result.status == "ok" else 1


def _summary_line(m: dict[str, Any], label: str | None = None) -> str:
    tt = m.get("task_time_s")
    task = f"{tt:.3f} s" if isinstance(tt, float) else "not reached"
    peak = m.get("tau_peak") or [float("nan")] * 2
    detail = f" ({m['status_detail']})" if m.get("status_detail") else ""
    return (
        f"{label or m['generator']}: status {m['status']}{detail}; task time {task}; "
        f"final error {m['final_position_error_m']:.2e} m; "
        f"wheel torque peak {peak[0]:.3f}, {peak[1]:.3f} N·m; "
        f"u(0) {m['u_initial']:.3f}, u_min {m['u_min']:.3f}"
    )


def _add_realtime_rate(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--realtime-rate",
        type=float,
        metavar="R",
        help="with --meshcat: simulated seconds per wall-clock second (default 1; 0 = as fast as possible)",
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
        choices=GENERATORS,
        help="override the scenario's generator (etg_timewarp: the time-warped ETG, not in the paper)",
    )
    simulate.add_argument(
        "--out", metavar="DIR", help="output directory (default out/<scenario>-<generator>)"
    )
    simulate.add_argument(
        "--meshcat",
        action="store_true",
        help="serve the live Meshcat view: paced while it runs, then its recording until Ctrl-C",
    )
    _add_realtime_rate(simulate)
    simulate.add_argument("--overwrite", action="store_true", help="allow writing into a non-empty --out")
    simulate.set_defaults(func=_cmd_simulate)

    paper = sub.add_parser(
        "paper",
        help="reproduce Section 5.3: TG vs ETG, elastic and welded; figures, metrics, replay.html",
        description=(
            "Run the paper's experiment (Section 5.2) with TG and ETG on the elastic youBot and on it with "
            "the gears welded, and write per-run metrics.json and log.npz, summary.json/summary.md (the "
            "results, elastic against welded, and the paper against these runs), the PNG figures of "
            "Figs. 5-9 and replay.html (offline Meshcat recording of the two elastic runs) into --out. "
            "Headless by default."
        ),
    )
    paper.add_argument(
        "--out", metavar="DIR", default="out/paper", help="output directory (default out/paper)"
    )
    paper.add_argument(
        "--meshcat",
        action="store_true",
        help="also serve the live Meshcat view: paced while it runs, then both runs' recording until Ctrl-C",
    )
    _add_realtime_rate(paper)
    paper.add_argument(
        "--variants",
        action="store_true",
        help="also run the paper's open readings (r, u(0)) and print their table",
    )
    paper.add_argument("--overwrite", action="store_true", help="allow writing into a non-empty --out")
    paper.set_defaults(func=_cmd_paper)

    sweep = sub.add_parser(
        "sweep",
        help="run many scenarios (a grid, a zip, random draws) in parallel on Dask; results.csv, summary",
        description=(
            "Run every scenario of SWEEP.yaml (a base scenario and axes: lists, grids and random draws of "
            "any scenario field; see docs/sweep.md) as Dask tasks, on a LocalCluster of worker processes on "
            "127.0.0.1 or on a cluster by --scheduler. Writes runs/<id>/metrics.json (and log.npz with "
            "--save-logs) as runs finish, then results.csv, summary.md/summary.json and figures into --out. "
            "Ctrl-C stops cleanly; --resume runs only what is missing. Needs the 'sweep' extra."
        ),
    )
    sweep.add_argument(
        "sweep", metavar="SWEEP.yaml", nargs="?", help="the sweep file (examples/sweeps/*.yaml)"
    )
    sweep.add_argument("--out", metavar="DIR", help="output directory (default out/sweep-<name>)")
    sweep.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    sweep.add_argument(
        "--scheduler", metavar="ADDRESS", help="connect to a running Dask scheduler (tcp://host:8786)"
    )
    sweep.add_argument("--resume", action="store_true", help="finish an earlier sweep in --out")
    sweep.add_argument(
        "--random",
        type=int,
        metavar="N",
        help="built-in random suite: N point-to-point tasks, each with tg and etg (or N draws of the file)",
    )
    sweep.add_argument("--seed", type=int, default=0, help="seed of the random draws (default 0)")
    sweep.add_argument("--save-logs", action="store_true", help="also keep every run's log.npz")
    sweep.set_defaults(func=_cmd_sweep)

    diagram = sub.add_parser(
        "diagram",
        help="draw the controller-and-plant diagram (Figs. 1-2) as Drake does, with Graphviz: SVG or PNG",
        description=(
            "Build a scenario's diagram (default: the paper's, ETG) and write Drake's GetGraphvizString "
            "rendered by Graphviz's dot (apt-get install -y graphviz); .dot writes the DOT text itself."
        ),
    )
    diagram.add_argument(
        "scenario", metavar="SCENARIO.yaml", nargs="?", help="the scenario (default: paper's)"
    )
    diagram.add_argument("--generator", choices=GENERATORS, help="override the scenario's generator")
    diagram.add_argument(
        "--out", metavar="FILE", help="FILE.svg, FILE.png or FILE.dot (default out/diagram_<generator>.svg)"
    )
    diagram.add_argument(
        "--depth",
        type=int,
        default=1,
        help="nesting depth drawn (default 1: the plant as one box; 2 opens it; 0: one box for all)",
    )
    diagram.set_defaults(func=_cmd_diagram)

    modes = sub.add_parser(
        "modes",
        help="identify the closed loop's vibration modes (tip pulse, decay fit) against the linearisation",
        description=(
            "Rest under the scenario's generator with the target at the own tip, apply a tip force pulse, "
            "fit the free decay of the tip acceleration per axis (matrix pencil) and compare with the "
            "eigenvalues of the linearised closed loop. Prints a table; writes modes.json and modes.png."
        ),
    )
    modes.add_argument(
        "scenario", metavar="SCENARIO.yaml", nargs="?", help="the scenario file (default: defaults)"
    )
    modes.add_argument("--generator", choices=GENERATORS, help="override the scenario's generator")
    modes.add_argument(
        "--out", metavar="DIR", default="out/modes", help="output directory (default out/modes)"
    )
    modes.add_argument("--overwrite", action="store_true", help="allow writing into a non-empty --out")
    modes.set_defaults(func=_cmd_modes)

    compare = sub.add_parser(
        "compare",
        help="the TG and ETG against time-optimal, jerk-limited and shaped motion on the same elastic plant",
        description=(
            "Retime the TG's own path (from the ideal model) time-optimally (TOPP-RA), jerk-limited "
            "(Ruckig) and input-shaped (ZVD, EI from the identified modes) under the wheel-torque "
            "margins, track each with the joint-level loop on the elastic plant, run TG, ETG and "
            "etg_timewarp as simulate does, and write compare.json, compare.md, pareto.png, "
            "time_series.png and replay.html. Needs the compare extra: pip install 'etg-drake[compare]'."
        ),
    )
    compare.add_argument(
        "scenario", metavar="SCENARIO.yaml", nargs="?", help="the scenario file (default: the paper's)"
    )
    compare.add_argument(
        "--out", metavar="DIR", default="out/compare", help="output directory (default out/compare)"
    )
    compare.add_argument(
        "--only",
        metavar="NAME,...",
        help=(
            "run only these: tg, etg, etg_timewarp, time_optimal, jerk_limited, jerk_sweep, shaped, shaped_ei"
        ),
    )
    compare.add_argument(
        "--modes",
        metavar="F:ZETA,...",
        help="shape with these modes (Hz:damping ratio) instead of identifying them as etg-drake modes does",
    )
    compare.add_argument(
        "--jobs", type=int, default=2, help="closed-loop runs in parallel worker processes (default 2)"
    )
    compare.add_argument("--no-replay", action="store_true", help="do not write replay.html")
    compare.add_argument("--overwrite", action="store_true", help="allow writing into a non-empty --out")
    compare.set_defaults(func=_cmd_compare)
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
