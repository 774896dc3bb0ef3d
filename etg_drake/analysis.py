"""Analysis of logged runs: the task-time rule and other scalar figures.

Pure numpy; used by the examples, the CLI and the tests alike.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

DEFAULT_TOLERANCE_M = 0.0037
"""Default task-completion tolerance on ‖k(q) − p_f‖, m.

The paper reports task times (7.13 s with TG, 7.34 s with ETG) without the
tolerance that defines them (paper-notes 11).  On the ideal model the TG's
task error decays exactly as ë + Λ_V ė + Λ_P e = 0, so its task time depends
only on the tolerance, and 3.7 mm is the value that reproduces 7.13 s for
the paper's q₀ and p_f (see docs/paper-notes.md).  We adopt it so that our
times are comparable with the paper's.
"""


def task_time(t: FloatArray, distance: FloatArray, tolerance: float = DEFAULT_TOLERANCE_M) -> float:
    """First sample time after which ``distance`` stays below ``tolerance`` to the end; NaN if never.

    "Stays below" (not "first reaches") is the rule, because under the ETG's
    scaling the approach may overshoot (paper-notes 15).
    """
    t = np.asarray(t, dtype=float)
    distance = np.asarray(distance, dtype=float)
    above = np.nonzero(distance >= tolerance)[0]
    if above.size == 0:
        return float(t[0])
    last = int(above[-1])
    if last == distance.size - 1:
        return float("nan")
    return float(t[last + 1])
