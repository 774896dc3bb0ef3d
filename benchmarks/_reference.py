"""The machine's speed right now, printed next to every benchmark figure.

This shared 2-core machine drifts by up to ~1.7× in speed; a tiny pure-Python
loop's time per iteration tells a slow moment from a slower change.
"""

from __future__ import annotations

import timeit


def reference_ns() -> float:
    """ns per iteration of ``for i in range(1000): x = i * 1.5 + 2.0`` (best of 7)."""
    times = timeit.repeat("for i in range(1000): x = i * 1.5 + 2.0", number=1000, repeat=7)
    return min(times) / 1e6 * 1e9
