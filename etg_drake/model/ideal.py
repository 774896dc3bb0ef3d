"""The ideal-model run: Eq. (12) (or Eq. 17 with a constant u) integrated directly, no dynamics.

This is the reference the controller diagram is tested against: with no
model error the generated trajectory is what the robot would follow.
Fixed-step classical Runge–Kutta (RK4) on x = (q, q̇).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from etg_drake.coordinates import ARM, N_Q
from etg_drake.model.constraints import pfaffian
from etg_drake.model.kinematics import end_effector_position, manipulability
from etg_drake.model.trajectory_generator import generator_terms, tg_acceleration
from etg_drake.params import ControllerParams, RobotParams

FloatArray = NDArray[np.float64]


@dataclass
class IdealRun:
    """Samples of an ideal-model run at times ``t``."""

    t: FloatArray
    q: FloatArray
    """(N, 9)"""
    qdot: FloatArray
    """(N, 9)"""
    tip: FloatArray
    """k(q), (N, 3)"""
    nonholonomic_residual: FloatArray
    """max_i |(A(q) q̇)_i|, (N,)"""
    manipulability: FloatArray
    """√det(J_a J_aᵀ), (N,)"""
    cond_e: FloatArray
    """cond(E(q)) (2-norm), (N,) — only when asked for, else empty."""


def simulate_ideal(
    q0: FloatArray,
    target: FloatArray,
    robot: RobotParams,
    controller: ControllerParams,
    duration: float,
    dt: float = 1.0e-3,
    qdot0: FloatArray | None = None,
    u: float = 1.0,
    record_every: int = 10,
    with_condition: bool = False,
    acceleration: Callable[[FloatArray, FloatArray], FloatArray] | None = None,
) -> IdealRun:
    """Integrate q̈ = −E⁻¹(v₁ + u v₂) from (q₀, q̇₀) for ``duration`` s with RK4 steps of ``dt``
    (or q̈ = ``acceleration(q, q̇)``, another generator's, e.g. the time warp's)."""
    q = np.array(q0, dtype=float)
    v = np.zeros(N_Q) if qdot0 is None else np.array(qdot0, dtype=float)
    target = np.asarray(target, dtype=float)
    n_steps = round(duration / dt)

    def acc(qq: FloatArray, vv: FloatArray) -> FloatArray:
        if acceleration is not None:
            return acceleration(qq, vv)
        return tg_acceleration(qq, vv, target, robot, controller, u)

    rows: list[tuple[float, FloatArray, FloatArray]] = []
    for step in range(n_steps + 1):
        if step % record_every == 0 or step == n_steps:
            rows.append((step * dt, q.copy(), v.copy()))
        if step == n_steps:
            break
        k1v = acc(q, v)
        k2v = acc(q + 0.5 * dt * v, v + 0.5 * dt * k1v)
        k2q = v + 0.5 * dt * k1v
        k3v = acc(q + 0.5 * dt * k2q, v + 0.5 * dt * k2v)
        k3q = v + 0.5 * dt * k2v
        k4v = acc(q + dt * k3q, v + dt * k3v)
        k4q = v + dt * k3v
        q = q + dt / 6.0 * (v + 2.0 * k2q + 2.0 * k3q + k4q)
        v = v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
    t = np.array([r[0] for r in rows])
    qs = np.array([r[1] for r in rows])
    vs = np.array([r[2] for r in rows])
    tip = np.array([end_effector_position(x, robot) for x in qs])
    resid = np.array([np.max(np.abs(pfaffian(x, robot) @ y)) for x, y in zip(qs, vs, strict=True)])
    mani = np.array([manipulability(x[ARM], robot) for x in qs])
    cond = (
        np.array(
            [
                np.linalg.cond(generator_terms(x, y, target, robot, controller).E)
                for x, y in zip(qs, vs, strict=True)
            ]
        )
        if with_condition
        else np.empty(0)
    )
    return IdealRun(t, qs, vs, tip, resid, mani, cond)


def closed_form_error_profile(t: FloatArray, lambda_p: float, lambda_v: float) -> FloatArray:
    """f(t) with e(t) = f(t) e(0) for ë + Λ_V ė + Λ_P e = 0, ė(0) = 0 (Eq. 11, first row).

    Overdamped for Λ_V > 2√Λ_P (the paper's 2.1√Λ_P), critically damped at equality.
    """
    t = np.asarray(t, dtype=float)
    disc = lambda_v**2 - 4.0 * lambda_p
    if disc > 1e-12:
        s = np.sqrt(disc)
        l1, l2 = (-lambda_v + s) / 2.0, (-lambda_v - s) / 2.0
        return np.asarray((l2 * np.exp(l1 * t) - l1 * np.exp(l2 * t)) / (l2 - l1))
    if disc < -1e-12:
        wd = np.sqrt(-disc) / 2.0
        a = lambda_v / 2.0
        return np.asarray(np.exp(-a * t) * (np.cos(wd * t) + a / wd * np.sin(wd * t)))
    a = lambda_v / 2.0
    return np.asarray(np.exp(-a * t) * (1.0 + a * t))
