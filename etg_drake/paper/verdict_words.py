"""The words the verdicts of :mod:`etg_drake.paper.comparison` are built from: the bands that decide
a verdict, and the small functions that choose a word by a figure (a sign, a band, a list)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from etg_drake.metrics import (
    DEFAULT_TOLERANCE_M,
)
from etg_drake.paper.tables import tolerance_text

PAPER_TIME_BAND = 0.02
"""A welded run's task time within ±2 % of the paper's counts as reproduced (docs/analysis.md: why 2 %)."""


UNCHANGED_BAND = 0.05
"""Welding the gears "leaves" a band RMS when it changes it by at most this fraction (the ±5 % to which
the README's RMS figures are held); it "drops" or "raises" it otherwise."""


GEAR_VIBRATION_DROP = 2.0
"""A band is "the gears' vibration" when welding the gears at least halves it (as "significantly
damped" is read: at least halved)."""


EQ21_FOLLOWED = 0.1
"""u "follows Eq. (21)" in a class of samples when its mean u̇ is within 10 % of Eq. (21)'s (1 − u)/ρ."""


AXES = "XYZ"


Row = tuple[str, str, str, str]
"""A row of :func:`comparison_rows`: (claim, the paper's figure, the figure measured here, verdict)."""


def pct(x: float) -> str:
    return f"{100.0 * x:+.1f} %"


def num(x: Any) -> float:
    return float(x) if isinstance(x, (int, float)) else math.nan


def within(x: float, ref: float, band: float) -> bool:
    return math.isfinite(x) and abs(x / ref - 1.0) <= band


def reproduced_in_band(welded_s: float, paper_s: float) -> str:
    """The time verdict with the deviation beside the band, so that the reader sees how close it is."""
    return f"reproduced within the ±{100 * PAPER_TIME_BAND:g} % band ({pct(welded_s / paper_s - 1)} welded)"


def pick(x: float, ref: float, above: str, below: str) -> str:
    """``above`` when x > ref, else ``below``: the word a comparison of two figures calls for."""
    return above if x > ref else below


def and_list(words: Sequence[str]) -> str:
    return ", ".join(words[:-1]) + " and " + words[-1] if len(words) > 1 else "".join(words)


def welding_changes(elastic_over_welded: float) -> str:
    """What welding the gears does to a band RMS, from the elastic / welded ratio."""
    r = elastic_over_welded
    if abs(r - 1.0) <= UNCHANGED_BAND:
        return f"leaves it at {r:.2f}×"
    return f"drops it {r:.2f}×" if r > 1.0 else f"raises it {1.0 / r:.2f}×"


def tolerance(metrics: Mapping[str, Mapping[str, Any]]) -> tuple[float, str]:
    tol = float(metrics["tg"].get("tolerance_m", DEFAULT_TOLERANCE_M))
    return tol, tolerance_text(tol)
