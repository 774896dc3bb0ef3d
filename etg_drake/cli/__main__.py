"""``python -m etg_drake.cli``: the ``etg-drake`` command."""

from etg_drake.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
