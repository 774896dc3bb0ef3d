"""Retiming the TG's path: time-optimal (TOPP-RA) and jerk-limited (Ruckig on s).

The parts are in :mod:`~etg_drake.compare.retiming.topp`; this package names them where they
have always been imported from (``etg_drake.compare.retiming``).
"""

from etg_drake.compare.retiming.topp import (
    CHECK_REFINE,
    TOPP_GRID,
    Bisection,
    Margins,
    PiecewiseProfile,
    Profile,
    ProfileCheck,
    RuckigProfile,
    bisect_scale,
    check_profile,
    jerk_limited,
    sample,
    time_optimal,
)

__all__ = [
    "CHECK_REFINE",
    "TOPP_GRID",
    "Bisection",
    "Margins",
    "PiecewiseProfile",
    "Profile",
    "ProfileCheck",
    "RuckigProfile",
    "bisect_scale",
    "check_profile",
    "jerk_limited",
    "sample",
    "time_optimal",
]
