"""The jerk-limited retiming: Ruckig on s, its (ṡ, s̈) limits scaled by bisection to the margins.

:func:`bisect_scale` takes any family of profiles (the shaped ones of
:mod:`~etg_drake.compare.shaping` too).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from etg_drake.compare import require
from etg_drake.compare.path import GeometricPath, PathDynamics
from etg_drake.compare.retiming.margins import Margins
from etg_drake.compare.retiming.profile import Profile, sample

FloatArray = NDArray[np.float64]


@dataclasses.dataclass
class RuckigProfile:
    """Ruckig's time-optimal jerk-limited motion of s from 0 to L at rest (limits on ṡ, s̈, s⃛)."""

    length: float
    v_max: float
    a_max: float
    j_max: float
    trajectory: object = dataclasses.field(repr=False, default=None)

    def __post_init__(self) -> None:
        rk = require("ruckig")
        inp = rk.InputParameter(1)
        inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [0.0], [0.0]
        inp.target_position, inp.target_velocity, inp.target_acceleration = [self.length], [0.0], [0.0]
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [self.v_max], [self.a_max], [self.j_max]
        traj = rk.Trajectory(1)
        result = rk.Ruckig(1).calculate(inp, traj)
        if result not in (rk.Result.Working, rk.Result.Finished):
            raise RuntimeError(f"Ruckig failed: {result}")
        self.trajectory = traj

    @property
    def duration(self) -> float:
        return float(self.trajectory.duration)  # type: ignore[attr-defined]

    def evaluate(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        tt = np.clip(np.asarray(t, dtype=float).reshape(-1), 0.0, self.duration)
        out = np.array([self.trajectory.at_time(float(x)) for x in tt])  # type: ignore[attr-defined]
        return out[:, 0, 0], out[:, 1, 0], out[:, 2, 0]


@dataclasses.dataclass
class Bisection:
    """The result of a bisection on the scale λ of a family of profiles."""

    scale: float
    profile: Profile
    margin_usage: float
    """max |τ_w| / margin of the chosen profile on the bisection's samples."""
    iterations: int


def bisect_scale(
    make: Callable[[float], Profile],
    dynamics: PathDynamics,
    margins: Margins,
    hi: float,
    dt: float = 2.0e-3,
    tol: float = 1.0e-3,
) -> Bisection:
    """The largest λ ∈ (0, ``hi``] (relative ``tol``) for which ``make(λ)`` keeps the model's wheel
    torques (the coefficients' w, friction included) inside the margins on samples ``dt`` apart."""

    def usage(lam: float) -> tuple[float, Profile]:
        prof = make(lam)
        _, s, sd, sdd = sample(prof, dt)
        return float(np.max(margins.usage(dynamics.torques(s, sd, sdd)))), prof

    u_hi, p_hi = usage(hi)
    if u_hi <= 1.0:
        return Bisection(hi, p_hi, u_hi, 1)
    lo, hi_ = 0.0, hi
    best: tuple[float, float, Profile] | None = None
    n = 1
    while hi_ - lo > tol * hi_:
        mid = 0.5 * (lo + hi_)
        u, prof = usage(mid)
        n += 1
        if u <= 1.0:
            lo, best = mid, (mid, u, prof)
        else:
            hi_ = mid
    if best is None:
        u, prof = usage(lo if lo > 0 else tol * hi)
        best = (lo, u, prof)
    return Bisection(best[0], best[2], best[1], n)


def jerk_limited(
    path: GeometricPath,
    dynamics: PathDynamics,
    margins: Margins,
    v_ref: float,
    a_ref: float,
    j_max: float,
    hi: float = 2.0,
) -> Bisection:
    """Ruckig on s with the jerk limit ``j_max`` and (ṡ, s̈) limits λ (v_ref, a_ref), λ the largest
    (bisection) for which the model's wheel torques stay inside the margins."""
    return bisect_scale(
        lambda lam: RuckigProfile(path.length, lam * v_ref, lam * a_ref, j_max), dynamics, margins, hi
    )
