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
import traceback
from collections.abc import Sequence

from etg_drake.cli.common import EXIT_BAD_INPUT, EXIT_ERROR, EXIT_NOT_DONE, EXIT_OK, _BadInput
from etg_drake.cli.parser import build_parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``etg-drake ARGV``; return the exit status (:data:`EXIT_OK`, :data:`EXIT_NOT_DONE`,
    :data:`EXIT_BAD_INPUT`, :data:`EXIT_ERROR`)."""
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
    except Exception:  # a fault of etg-drake itself, outside a run (a run records its own as "error")
        traceback.print_exc()
        print("etg-drake: internal error (a bug in etg-drake; the traceback is above)", file=sys.stderr)
        return EXIT_ERROR


__all__ = ["EXIT_BAD_INPUT", "EXIT_ERROR", "EXIT_NOT_DONE", "EXIT_OK", "build_parser", "main"]
