"""Reading a logged run (``log.npz``, the dict the simulator writes; format in ``docs/analysis.md``).

Signals with their sample times, the generator's name, the limited controls and their limits, the
tip k(q) and the link-4 pitch of the logged q.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from etg_drake.coordinates import N_CONTROLS, Q2, Q4
from etg_drake.model.kinematics import end_effector_position
from etg_drake.params import RobotParams

__all__ = ["generator_name", "limited_controls", "link4_pitch", "signal", "tip_positions"]

FloatArray = NDArray[np.float64]

NAN = float("nan")


def signal(log: Mapping[str, Any], name: str, dim: int | None = None) -> tuple[FloatArray, FloatArray]:
    """``(t, values)`` of logged signal ``name``: shapes (N,) and (N, dim); empty if absent.

    A 1-D ``values`` is read as N samples of a scalar signal.
    """
    if name not in log or f"{name}_t" not in log:
        width = dim if dim is not None else 0
        return np.zeros(0), np.zeros((0, width))
    t = np.asarray(log[f"{name}_t"], dtype=float).reshape(-1)
    x = np.asarray(log[name], dtype=float)
    if x.ndim == 1:
        x = x.reshape(-1, 1)
    if x.shape[0] != t.size:
        raise ValueError(f"log: {name} has {x.shape[0]} samples but {name}_t has {t.size}")
    if dim is not None and x.shape[1] != dim:
        raise ValueError(f"log: {name} must have {dim} columns, got {x.shape[1]}")
    return t, x


def generator_name(log: Mapping[str, Any]) -> str:
    """The log's ``generator`` ("tg"/"etg"), or "" if absent."""
    if "generator" not in log:
        return ""
    return str(np.asarray(log["generator"]).reshape(-1)[0]) if np.size(log["generator"]) else ""


def limited_controls(log: Mapping[str, Any]) -> tuple[NDArray[np.int64], FloatArray, FloatArray, float]:
    """``(index, tau_min, tau_max, eps_tau)`` of the limited controls; defaults [0, 1], ±0.2 N·m, 0.1."""
    index = np.asarray(log.get("limited_index", [0, 1]), dtype=np.int64).reshape(-1)
    tau_min = np.asarray(log.get("tau_min", [-0.2] * index.size), dtype=float).reshape(-1)
    tau_max = np.asarray(log.get("tau_max", [0.2] * index.size), dtype=float).reshape(-1)
    eps = float(np.asarray(log.get("eps_tau", 0.1), dtype=float).reshape(-1)[0])
    if not (index.size == tau_min.size == tau_max.size):
        raise ValueError(
            f"log: limited_index ({index.size}), tau_min ({tau_min.size}) and tau_max ({tau_max.size}) differ"
        )
    if np.any(index < 0) or np.any(index >= N_CONTROLS):
        raise ValueError(f"log: limited_index must lie in [0, {N_CONTROLS}), got {index.tolist()}")
    return index, tau_min, tau_max, eps


def tip_positions(q: FloatArray, robot: RobotParams) -> FloatArray:
    """k(q) (Eq. 24) for every row of ``q`` (N, 9) → (N, 3)."""
    if q.shape[0] == 0:
        return np.zeros((0, 3))
    return np.stack([end_effector_position(row, robot) for row in q])


def link4_pitch(log: Mapping[str, Any], at_t: FloatArray) -> FloatArray | None:
    """Link-4 pitch β = q₂ + q₃ + q₄ of the logged q, linearly interpolated to ``at_t``; None if no q."""
    q_t, q = signal(log, "q")
    if q.shape[0] == 0 or q.shape[1] <= Q4:
        return None
    beta = q[:, Q2 : Q4 + 1].sum(axis=1)
    if q.shape[0] == 1:
        return np.full(at_t.size, beta[0])
    return np.asarray(np.interp(at_t, q_t, beta), dtype=float)
