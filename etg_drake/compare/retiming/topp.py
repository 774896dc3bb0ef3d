"""Retiming the TG's path: time-optimal (TOPP-RA) and jerk-limited (Ruckig on s).

Both keep the wheel torques of the controller's model (Eq. 15, reduced by Nᵀ to the six driven
coordinates) inside the safety margins of Eq. (19), τ_ε,min ≤ τ_w ≤ τ_ε,max (±0.18 N·m for the
paper's ±0.2 N·m and ε_τ = 0.1).

**Friction** (Eq. 26) is the one part of w that is not of TOPP-RA's form a s̈ + b ṡ² + c.  For
ṡ ≥ 0 its Coulomb part r μ_c tanh(r φ' ṡ / v_s) lies between 0 and r μ_c sgn(φ'), and its viscous
part r² μ_v φ' ṡ between 0 and r² μ_v φ' ṡ̄(s) for any ṡ ≤ ṡ̄(s).  :func:`time_optimal` therefore
imposes the margins twice, once with the friction at 0 and once at its upper end
(``custom_term``: r μ_c sgn(φ') + r² μ_v φ' ṡ̄(s), with ṡ̄ the profile of a first solve without
the viscous part); w is affine in the friction, so every friction in between is inside the margins
too.  Tighter constraints only lower the time-optimal ṡ(s) (it is the largest admissible one), so
ṡ ≤ ṡ̄ holds and the bound is conservative.  :func:`check_profile` then re-evaluates τ of Eq. (15)
with the model's own friction on a grid ≥ 10× finer than the solver's.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from etg_drake.compare import require
from etg_drake.compare.path import GeometricPath, PathDynamics, model_torques, pfaffian_residual
from etg_drake.coordinates import CONTROL_NAMES, PHI1, PHI2
from etg_drake.model.virtual_control import safety_margins
from etg_drake.params import ControllerParams, RobotParams
from etg_drake.plant.rigid_model import RigidModel

FloatArray = NDArray[np.float64]

TOPP_GRID = 1000
"""Grid intervals of TOPP-RA along s."""
CHECK_REFINE = 10
"""The fine-grid check evaluates this many points per solver interval (≥ 10× finer)."""


class Profile(Protocol):
    """A retiming s(t) of a path, t ∈ [0, duration], s from 0 to L, at rest at both ends."""

    @property
    def duration(self) -> float: ...

    def evaluate(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(s, ṡ, s̈) at times ``t`` (clipped to [0, duration])."""
        ...


@dataclasses.dataclass
class Margins:
    """The limited controls' indices in τ and their margins τ_ε,min, τ_ε,max (Eq. 19)."""

    index: NDArray[np.int64]
    lower: FloatArray
    upper: FloatArray

    @classmethod
    def of(cls, controller: ControllerParams) -> Margins:
        lo, hi = safety_margins(
            np.asarray(controller.tau_min, dtype=float), np.asarray(controller.tau_max, dtype=float),
            controller.eps_tau,
        )  # fmt: skip
        index = np.array([CONTROL_NAMES.index(n) for n in controller.limited_controls], dtype=np.int64)
        return cls(index, lo, hi)

    def usage(self, w: FloatArray) -> FloatArray:
        """Per sample, max over the limited controls of τ / τ_ε,max (τ > 0) or τ / τ_ε,min (τ < 0):
        1 is on the margin.  Margins of one sign only (a bound of 0) count as τ's distance past it."""
        v = np.asarray(w, dtype=float)[:, self.index]
        over = np.where(v >= 0.0, v / np.where(self.upper > 0, self.upper, np.inf),
                        v / np.where(self.lower < 0, self.lower, -np.inf))  # fmt: skip
        return np.asarray(np.max(over, axis=1), dtype=float)


# ---------------------------------------------------------------- time-optimal


@dataclasses.dataclass
class PiecewiseProfile:
    """s(t) with a constant s̈ on each interval of a grid in s (TOPP-RA's output)."""

    s: FloatArray
    """Grid, (G + 1,)."""
    sd: FloatArray
    """ṡ at the grid points, (G + 1,)."""
    sdd: FloatArray
    """s̈ on each interval, (G,)."""
    t: FloatArray = dataclasses.field(init=False)
    """Time at the grid points, (G + 1,)."""

    def __post_init__(self) -> None:
        ds = np.diff(self.s)
        dt = 2.0 * ds / np.maximum(self.sd[:-1] + self.sd[1:], 1e-300)
        self.t = np.concatenate([[0.0], np.cumsum(dt)])

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def evaluate(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        tt = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        i = np.clip(np.searchsorted(self.t, tt, side="right") - 1, 0, self.sdd.size - 1)
        tau = tt - self.t[i]
        u = self.sdd[i]
        sd = np.maximum(self.sd[i] + u * tau, 0.0)
        s = np.minimum(self.s[i] + self.sd[i] * tau + 0.5 * u * tau**2, self.s[-1])
        return s, sd, u.copy()

    def fine_samples(self, refine: int = CHECK_REFINE) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(s, ṡ, s̈) at ``refine`` + 1 points per interval, evenly in time, both ends included."""
        frac = np.linspace(0.0, 1.0, refine + 1)
        dt = np.diff(self.t)
        tau = (dt[:, None] * frac[None, :]).reshape(-1)
        i = np.repeat(np.arange(self.sdd.size), refine + 1)
        u = self.sdd[i]
        sd = np.maximum(self.sd[i] + u * tau, 0.0)
        s = np.minimum(self.s[i] + self.sd[i] * tau + 0.5 * u * tau**2, self.s[-1])
        return s, sd, u


def _toppra_solve(
    path: GeometricPath,
    dynamics: PathDynamics,
    margins: Margins,
    grid: FloatArray,
    viscous_speed: Callable[[float], float] | None,
) -> PiecewiseProfile:
    """One TOPP-RA solve with the margins imposed at zero friction and at the friction's upper end."""
    ta = require("toppra")
    toppra_path = ta.SplineInterpolator(path.s_knots, path.q_knots, bc_type="natural")
    k = margins.index.size
    sel = np.zeros((k, dynamics.a.shape[1]))
    sel[np.arange(k), margins.index] = 1.0
    f_mat = np.vstack([sel, -sel])
    g_vec = np.concatenate([margins.upper, -margins.lower])
    model = dynamics.model

    def inv_dyn(q: FloatArray, qd: FloatArray, qdd: FloatArray) -> FloatArray:
        """w = Nᵀ(M q̈ + C(q, q̇) q̇ − τ_g) (Eq. 15 without the friction): quadratic in q̇."""
        m, c, n, _, _ = model.controller_terms(q, qd)
        return np.asarray(n.T @ (m @ qdd + c - model.friction(qd)), dtype=float)

    def friction_top(p: object, s: float) -> FloatArray:
        out = np.zeros(dynamics.a.shape[1])
        dphi = np.asarray(path(s, 1), dtype=float)[[PHI1, PHI2]]
        r, mu_c, mu_v = dynamics.robot.r, dynamics.robot.mu_c, dynamics.robot.mu_v
        out[:2] = r * mu_c * np.sign(dphi)
        if viscous_speed is not None:
            out[:2] += r * r * mu_v * dphi * viscous_speed(s)
        return out

    constraints = [
        ta.constraint.SecondOrderConstraint(
            inv_dyn, lambda _q: f_mat, lambda _q: g_vec, path.q_knots.shape[1]
        ),
        ta.constraint.SecondOrderConstraint(
            inv_dyn, lambda _q: f_mat, lambda _q: g_vec, path.q_knots.shape[1], custom_term=friction_top
        ),
    ]
    algo = ta.algorithm.TOPPRA(constraints, toppra_path, gridpoints=grid, solver_wrapper="seidel")
    sdd, sd, _ = algo.compute_parameterization(0.0, 0.0)
    if sd is None:
        raise RuntimeError("TOPP-RA found no admissible parametrisation of the path (uncontrollable)")
    return PiecewiseProfile(np.asarray(grid, dtype=float), np.maximum(np.asarray(sd, dtype=float), 0.0),
                            np.asarray(sdd, dtype=float))  # fmt: skip


def time_optimal(
    path: GeometricPath, dynamics: PathDynamics, margins: Margins, n_grid: int = TOPP_GRID
) -> PiecewiseProfile:
    """The time-optimal retiming of ``path`` under the wheel-torque margins (TOPP-RA, two passes:
    the second bounds the viscous friction with the first's ṡ, see the module docstring)."""
    grid = np.linspace(0.0, path.length, n_grid + 1)
    first = _toppra_solve(path, dynamics, margins, grid, None)

    def bound(s: float) -> float:
        return float(np.interp(s, first.s, first.sd))

    return _toppra_solve(path, dynamics, margins, grid, bound)


@dataclasses.dataclass
class ProfileCheck:
    """The independent check of a retiming (τ of Eq. 15 from the rigid model, friction included)."""

    n_points: int
    margin_usage_max: float
    """max |τ_w| / margin over the check points (1 is on the margin)."""
    pfaffian_residual_max: float
    """max |A(q) q̇| over the check points, rad/s or m/s (Eq. 25)."""


def check_profile(
    path: GeometricPath,
    model: RigidModel,
    margins: Margins,
    robot: RobotParams,
    s: FloatArray,
    sd: FloatArray,
    sdd: FloatArray,
) -> ProfileCheck:
    """τ and A(q) q̇ of the retimed path at the given samples."""
    w = model_torques(path, model, s, sd, sdd)
    resid = pfaffian_residual(path, s, robot) * np.asarray(sd, dtype=float)
    return ProfileCheck(int(np.size(s)), float(np.max(margins.usage(w))), float(np.max(resid)))


# ---------------------------------------------------------------- jerk-limited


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


def sample(profile: Profile, dt: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(t, s, ṡ, s̈) at a step ``dt`` from 0 to the profile's duration (its end included)."""
    n = max(2, math.ceil(profile.duration / dt) + 1)
    t = np.linspace(0.0, profile.duration, n)
    return (t, *profile.evaluate(t))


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
