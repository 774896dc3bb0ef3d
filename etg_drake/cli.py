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


if __name__ == "__main__":
    raise SystemExit(main())
