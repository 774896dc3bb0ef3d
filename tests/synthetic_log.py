"""Synthetic run logs in the simulator's ``log.npz`` format, with answers known in closed form.

The platform drives straight along x (θ = 0) with the arm fixed at q₀, so
the tip moves along x too and ‖k(q) − p_f‖ = D e^(−t/T) exactly (p_f is
D ahead of k(q₀) along x).  The wheels roll without slip, φ₁ = φ₂ = x_c/r,
so A(q) q̇ = 0 unless ``lateral_speed`` injects a sideways velocity.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from etg_drake.model.kinematics import end_effector_position
from etg_drake.params import RobotParams

Q0 = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -math.pi / 8, math.pi / 8, 0.0])

Signal = Callable[[np.ndarray], np.ndarray]


def make_synthetic_log(
    *,
    generator: str = "etg",
    duration: float = 8.0,
    dt: float = 1e-3,
    accel_dt: float = 1e-3,
    robot: RobotParams | None = None,
    distance0: float = 1.0,
    decay_s: float = 1.0,
    arm: Sequence[float] | None = None,
    tau: Signal | None = None,
    u: Signal | None = None,
    accel_sines: Sequence[tuple[int, float, float]] = (),
    accel_extra: Signal | None = None,
    lateral_speed: float = 0.0,
    limited_index: Sequence[int] = (0, 1),
    tau_min: Sequence[float] = (-0.2, -0.2),
    tau_max: Sequence[float] = (0.2, 0.2),
    eps_tau: float = 0.1,
) -> dict[str, np.ndarray]:
    """A log dict: S (N, dim) and S_t (N,) for q, qdot, tau, u, error, accel; plus the metadata arrays.

    * ``tau(t) -> (N, 6)``: the controls; default 0.1·e^(−t) on both wheels, 0 on the arm.
    * ``u(t) -> (N,)``: default ≡ 1 for "tg", 1 − 0.95 e^(−t/2) for "etg".
    * ``accel_sines``: (axis, frequency Hz, amplitude m/s²) added to the at-rest reading
      (0, 0, 9.81) of a horizontal link 4; ``accel_extra(t) -> (N, 3)`` is added too.
    * ``arm``: q₁…q₄ (default q₀'s), held fixed.
    """
    robot = robot or RobotParams()
    t = np.arange(0.0, duration + 0.5 * dt, dt)
    n = t.size
    q0 = Q0.copy()
    if arm is not None:
        q0[5:9] = np.asarray(arm, dtype=float)
    k0 = end_effector_position(q0, robot)
    target = k0 + np.array([distance0, 0.0, 0.0])
    # x_c(t) = D (1 − e^(−t/T)): the tip's distance to p_f is D e^(−t/T).
    decay = np.exp(-t / decay_s)
    x = distance0 * (1.0 - decay)
    xdot = distance0 / decay_s * decay
    q = np.tile(q0, (n, 1))
    qdot = np.zeros((n, 9))
    q[:, 0] = x
    qdot[:, 0] = xdot
    q[:, 3] = q[:, 4] = x / robot.r
    qdot[:, 3] = qdot[:, 4] = xdot / robot.r
    qdot[:, 1] = lateral_speed
    q[:, 1] = lateral_speed * t
    if tau is None:
        tau_v = np.zeros((n, 6))
        tau_v[:, 0] = tau_v[:, 1] = 0.1 * np.exp(-t)
    else:
        tau_v = np.asarray(tau(t), dtype=float).reshape(n, 6)
    if u is None:
        u_v = np.ones(n) if generator == "tg" else 1.0 - 0.95 * np.exp(-t / 2.0)
    else:
        u_v = np.asarray(u(t), dtype=float).reshape(n)
    ta = np.arange(0.0, duration + 0.5 * accel_dt, accel_dt)
    acc = np.zeros((ta.size, 3))
    acc[:, 2] = 9.81 * math.cos(float(q0[6] + q0[7] + q0[8]))
    acc[:, 0] = -9.81 * math.sin(float(q0[6] + q0[7] + q0[8]))
    for axis, freq, amp in accel_sines:
        acc[:, axis] += amp * np.sin(2.0 * math.pi * freq * ta)
    if accel_extra is not None:
        acc += np.asarray(accel_extra(ta), dtype=float).reshape(ta.size, 3)
    err = np.zeros((n, 9))
    err[:, 0] = distance0 * decay
    log: dict[str, np.ndarray] = {
        "q": q,
        "q_t": t.copy(),
        "qdot": qdot,
        "qdot_t": t.copy(),
        "tau": tau_v,
        "tau_t": t.copy(),
        "u": u_v.reshape(n, 1),
        "u_t": t.copy(),
        "error": err,
        "error_t": t.copy(),
        "accel": acc,
        "accel_t": ta,
        "target": target,
        "limited_index": np.asarray(limited_index, dtype=int),
        "tau_min": np.asarray(tau_min, dtype=float),
        "tau_max": np.asarray(tau_max, dtype=float),
        "eps_tau": np.asarray(eps_tau, dtype=float),
        "generator": np.asarray(generator),
    }
    return log


def crossing_time(distance0: float, decay_s: float, tolerance: float) -> float:
    """When D e^(−t/T) falls to ``tolerance``: T ln(D / tolerance)."""
    return decay_s * math.log(distance0 / tolerance)
