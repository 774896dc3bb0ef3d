"""Retiming the TG's path: time-optimal (TOPP-RA) and jerk-limited (Ruckig on s).

The parts: :mod:`~etg_drake.compare.retiming.profile` (a retiming s(t) and its sampling),
:mod:`~etg_drake.compare.retiming.margins` (the wheel-torque margins of Eq. 19 and the fine-grid
check), :mod:`~etg_drake.compare.retiming.topp` (time-optimal, TOPP-RA with the friction bounded),
:mod:`~etg_drake.compare.retiming.jerk` (jerk-limited, Ruckig on s scaled by bisection); their
public names are imported from here.
"""

from etg_drake.compare.retiming.jerk import Bisection, RuckigProfile, bisect_scale, jerk_limited
from etg_drake.compare.retiming.margins import Margins, ProfileCheck, check_profile
from etg_drake.compare.retiming.profile import Profile, sample
from etg_drake.compare.retiming.topp import CHECK_REFINE, TOPP_GRID, PiecewiseProfile, time_optimal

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
