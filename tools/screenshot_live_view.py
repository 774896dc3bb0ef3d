"""Screenshot a live Meshcat page at its recording's end, controls open (docs/figures/live_view.png).

    etg-drake simulate examples/paper_scenario.yaml --meshcat    # then, while it keeps serving:
    python tools/screenshot_live_view.py http://127.0.0.1:7000 docs/figures/live_view.png

Needs Debian's chromium.  Development only, like the other tools.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # the tests' browser tooling

import browser

from etg_drake.live import SHOW_END_JS


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url", help="the live Meshcat URL the command printed")
    parser.add_argument("png", help="the screenshot to write")
    parser.add_argument("--width", type=int, default=1280)
    parser.add_argument("--height", type=int, default=720)
    args = parser.parse_args()
    seen: list[object] = []

    def shown(value: object) -> bool:  # a recording, and a frame or two drawn since its end was shown
        seen.append(value)
        return isinstance(value, int | float) and value > 0 and len(seen) >= 3

    duration = browser.page_value(
        args.url, SHOW_END_JS, until=shown, png_path=args.png, width=args.width, height=args.height
    )
    print(f"wrote {args.png}: the recording's last frame, t = {duration} s")


if __name__ == "__main__":
    main()
