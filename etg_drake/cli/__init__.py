"""The ``etg-drake`` command line.

Heavy imports (pydrake, matplotlib) happen inside the subcommands, so that
``etg-drake --help`` answers at once.

:func:`main` parses (:mod:`~etg_drake.cli.parser`, every subcommand and its options) and runs a
subcommand's handler: :mod:`~etg_drake.cli.runs` (``simulate``, ``paper``, ``sweep``, ``compare``:
runs on the plant written into ``--out``), :mod:`~etg_drake.cli.inspection` (``ideal``, ``diagram``,
``modes``: the ideal model, the diagram drawn, the closed loop's modes); what they share is in
:mod:`~etg_drake.cli.common`.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from etg_drake.cli.common import _BadInput
from etg_drake.cli.parser import build_parser

EXIT_BAD_INPUT = 2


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


__all__ = ["EXIT_BAD_INPUT", "build_parser", "main"]
