"""The numbers of one logged run (``log.npz``): task time, control limits, vibration, constraints.

:func:`compute_metrics` turns a log — the dict the simulator writes, see
``docs/analysis.md`` for the format — into the plain, JSON-serialisable
dict stored as ``metrics.json``.  Every figure is defined in
``docs/analysis.md``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from etg_drake.coordinates import ARM, DRIVEN, N_CONTROLS, Q2, Q4
from etg_drake.io import to_jsonable
from etg_drake.metrics.spectra import (
    DEFAULT_TOLERANCE_M,
    VIBRATION_BAND_HZ,
    band_pass,
    first_reach_time,
    gravity_removed,
    limit_excess,
    safety_margins,
    task_time,
    tip_accel_figures,
)
from etg_drake.model.constraints import pfaffian
from etg_drake.model.kinematics import end_effector_position, manipulability
from etg_drake.model.objective import joint_limit_distances
from etg_drake.params import RobotParams

FloatArray = NDArray[np.float64]

METRIC_KEYS: tuple[str, ...] = (
    "status",
    "generator",
    "reached",
    "tolerance_m",
    "task_time_s",
    "final_position_error_m",
    "tau_peak",
    "tau_limit_excess",
    "tau_margin_excess",
    "u_initial",
    "u_min",
    "vcc_infeasible_steps",
    "nonholonomic_residual_max",
    "joint_limit_margin_min_rad",
    "manipulability_initial",
    "manipulability_final",
    "tip_accel_rms",
    "tip_accel_band_10_20hz",
    "sim_time_s",
    "wall_time_s",
)
"""The keys every metrics dict has (more may follow them)."""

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


def compute_metrics(
    log: Mapping[str, Any],
    robot: RobotParams,
    tolerance_m: float = DEFAULT_TOLERANCE_M,
    status: str = "ok",
    sim_time_s: float | None = None,
    wall_time_s: float | None = None,
    vcc_infeasible_steps: int = 0,
) -> dict[str, Any]:
    """The metrics of a run, as a JSON-serialisable dict (NaN → None); keys :data:`METRIC_KEYS` first.

    ``sim_time_s`` defaults to the last logged time of q.  Missing signals
    give None for the figures that need them (a run that failed early
    still gets a metrics file).  Extra keys: ``task_time_first_reach_s``,
    ``max_error_after_first_reach_m`` (the largest ‖k(q) − p_f‖ after the first entry: how far the
    tip leaves the tolerance ball again),
    ``tip_accel_peak``, ``nonholonomic_residual_max_rows``,
    ``tau_limited_index``, ``eps_tau``, ``gravity_removal``,
    ``n_samples``, ``accel_rate_hz``; with tracking (a ``reference`` signal in the log)
    ``tracking_error_max`` (max |ν_r − ν| per driven coordinate φ₁, φ₂, q₁…q₄, rad) and
    ``reference_final_position_error_m`` (‖k(q_r) − p_f‖ at the end: where the generator thinks
    the tip is); with the link-side tip logged, the task figures on it (:func:`true_tip_task`).
    """
    q_t, q = signal(log, "q", 9)
    _, qdot = signal(log, "qdot", 9)
    _, tau = signal(log, "tau", N_CONTROLS)
    _, u = signal(log, "u", 1)
    a_t, accel = signal(log, "accel", 3)
    target = np.asarray(log.get("target", [NAN] * 3), dtype=float).reshape(3)
    index, tau_min, tau_max, eps = limited_controls(log)

    # Task: k(q) against p_f.
    if q.shape[0]:
        distance = np.linalg.norm(tip_positions(q, robot) - target[None, :], axis=1)
        t_task = task_time(q_t, distance, tolerance_m)
        t_first = first_reach_time(q_t, distance, tolerance_m)
        excursion = float(np.max(distance[q_t >= t_first])) if math.isfinite(t_first) else NAN
        final_err = float(distance[-1])
        margin_min = float(np.min([np.min(joint_limit_distances(row, robot)) for row in q]))
        manip0 = manipulability(q[0, ARM], robot)
        manip1 = manipulability(q[-1, ARM], robot)
    else:
        t_task = t_first = excursion = final_err = margin_min = manip0 = manip1 = NAN
    reached = bool(math.isfinite(final_err) and final_err < tolerance_m and math.isfinite(t_task))
    true_tip = true_tip_task(log, target, tolerance_m)

    # Controls: peaks, and excess over the limits and over the ε margins (Eq. 19).
    if tau.shape[0]:
        tau_peak = np.max(np.abs(tau), axis=0).tolist()
        limited = tau[:, index]
        excess = limit_excess(limited, tau_min, tau_max)
        m_lo, m_hi = safety_margins(tau_min, tau_max, eps)
        margin_excess = limit_excess(limited, m_lo, m_hi)
    else:
        tau_peak = [NAN] * N_CONTROLS
        excess = margin_excess = NAN

    # Virtual control.
    u_initial = float(u[0, 0]) if u.shape[0] else NAN
    u_min = float(np.min(u)) if u.shape[0] else NAN

    # Nonholonomic constraints (Eq. 25) on the logged state: max |A(q) q̇|.
    if q.shape[0] and qdot.shape[0] == q.shape[0]:
        residual = np.abs(np.stack([pfaffian(qi, robot) @ vi for qi, vi in zip(q, qdot, strict=True)]))
        rows = np.max(residual, axis=0)
        nh_max = float(np.max(rows))
        nh_rows = rows.tolist()
    else:
        nh_max, nh_rows = NAN, [NAN] * 3

    # Tip acceleration: gravity removed with the logged arm pitch (docs/analysis.md).
    if accel.shape[0] >= 2:
        pitch = link4_pitch(log, a_t)
        figs = tip_accel_figures(a_t, accel, pitch=pitch)
        acc_rms, acc_band, acc_peak = figs.rms.tolist(), figs.band_rms.tolist(), figs.peak.tolist()
        removal = "link4_pitch" if pitch is not None else "static_z"
        rate = float(1.0 / np.median(np.diff(a_t)))
    else:
        acc_rms = acc_band = acc_peak = [NAN] * 3
        removal, rate = "none", NAN

    if sim_time_s is None:
        sim_time_s = float(q_t[-1]) if q_t.size else NAN

    # Tracking (not in the paper): how far the robot was from the generator's reference model.
    tracking: dict[str, Any] = {}
    if "reference" in log:
        _, ref = signal(log, "reference", 18)
        k = min(ref.shape[0], q.shape[0])
        if k:
            driven = np.array(DRIVEN)
            tracking["tracking_error_max"] = np.max(np.abs(ref[:k, driven] - q[:k, driven]), axis=0).tolist()
            tracking["reference_final_position_error_m"] = float(
                np.linalg.norm(end_effector_position(ref[k - 1, :9], robot) - target)
            )

    residual = residual_vibration(log, robot, t_task)

    metrics: dict[str, Any] = {
        "status": str(status),
        "generator": generator_name(log),
        "reached": reached,
        "tolerance_m": float(tolerance_m),
        "task_time_s": t_task,
        "final_position_error_m": final_err,
        "tau_peak": tau_peak,
        "tau_limit_excess": excess,
        "tau_margin_excess": margin_excess,
        "u_initial": u_initial,
        "u_min": u_min,
        "vcc_infeasible_steps": int(vcc_infeasible_steps),
        "nonholonomic_residual_max": nh_max,
        "joint_limit_margin_min_rad": margin_min,
        "manipulability_initial": manip0,
        "manipulability_final": manip1,
        "tip_accel_rms": acc_rms,
        "tip_accel_band_10_20hz": acc_band,
        "sim_time_s": float(sim_time_s),
        "wall_time_s": None if wall_time_s is None else float(wall_time_s),
        # Extras.
        "task_time_first_reach_s": t_first,
        "max_error_after_first_reach_m": excursion,
        "tip_accel_peak": acc_peak,
        "vibration_band_hz": list(VIBRATION_BAND_HZ),
        "nonholonomic_residual_max_rows": nh_rows,
        "tau_limited_index": index.tolist(),
        "eps_tau": eps,
        "gravity_removal": removal,
        "n_samples": int(q.shape[0]),
        "accel_rate_hz": rate,
        **tracking,
        **true_tip,
        **residual,
    }
    out = to_jsonable(metrics)
    assert isinstance(out, dict)
    return out


def true_tip_task(log: Mapping[str, Any], target: FloatArray, tolerance_m: float) -> dict[str, Any]:
    """The task rules of :func:`compute_metrics` on the link-side tip (``tip_true``) instead of k(q).

    ``task_time_true_tip_s``, ``task_time_first_reach_true_tip_s`` and
    ``final_position_error_true_tip_m``: where the tip really is, gear sag included (the encoders
    see only k(q) of the motor angles); {} without the signal.  On the welded plant the two tips agree.
    """
    p_t, tip = signal(log, "tip_true", 3)
    if p_t.size == 0:
        return {}
    distance = np.linalg.norm(tip - target[None, :], axis=1)
    return {
        "task_time_true_tip_s": task_time(p_t, distance, tolerance_m),
        "task_time_first_reach_true_tip_s": first_reach_time(p_t, distance, tolerance_m),
        "final_position_error_true_tip_m": float(distance[-1]),
    }


RESIDUAL_WINDOW_S = 1.0
"""The residual vibration is measured over this long after the task time, s."""


def residual_vibration(log: Mapping[str, Any], robot: RobotParams, t_task: float) -> dict[str, Any]:
    """Deflection and residual-vibration figures of the elastic arm; {} without the signals.

    * ``deflection_max_rad`` (4): max |δ| per arm joint's gear over the run;
    * ``tip_deflection_max_m``: max ‖true tip − k(q)‖ over the run (encoder-side vs link-side tip);
    * over [t_task, t_task + 1 s] (None if the task time was not reached or the log ends before):
      ``tip_deflection_static_m`` (‖mean‖ of tip − k(q): the gears' sag), ``residual_tip_deflection_rms_m``
      and ``residual_tip_deflection_peak_m`` (of ‖d − mean d‖), ``residual_band_accel_rms`` and
      ``residual_band_accel_peak`` (3: the 10–20 Hz band of the gravity-removed tip acceleration).
    """
    if "deflection" not in log or "tip_true" not in log:
        return {}
    _, delta = signal(log, "deflection", 4)
    p_t, tip = signal(log, "tip_true", 3)
    q_t, q = signal(log, "q", 9)
    out: dict[str, Any] = {
        "deflection_max_rad": np.max(np.abs(delta), axis=0).tolist() if delta.shape[0] else [NAN] * 4,
        "tip_deflection_max_m": NAN,
        "tip_deflection_static_m": NAN,
        "residual_tip_deflection_rms_m": NAN,
        "residual_tip_deflection_peak_m": NAN,
        "residual_band_accel_rms": [NAN] * 3,
        "residual_band_accel_peak": [NAN] * 3,
        "residual_window_s": RESIDUAL_WINDOW_S,
    }
    n = min(p_t.size, q_t.size)
    if n == 0:
        return out
    dev = tip[:n] - tip_positions(q[:n], robot)  # both logged at the controller period, same times
    out["tip_deflection_max_m"] = float(np.max(np.linalg.norm(dev, axis=1)))
    if not math.isfinite(t_task) or p_t[n - 1] < t_task + RESIDUAL_WINDOW_S - 1e-9:
        return out
    win = (p_t[:n] >= t_task - 1e-12) & (p_t[:n] <= t_task + RESIDUAL_WINDOW_S + 1e-12)
    mean = dev[win].mean(axis=0)
    swing = np.linalg.norm(dev[win] - mean, axis=1)
    out["tip_deflection_static_m"] = float(np.linalg.norm(mean))
    out["residual_tip_deflection_rms_m"] = float(np.sqrt(np.mean(swing**2)))
    out["residual_tip_deflection_peak_m"] = float(np.max(swing))
    a_t, accel = signal(log, "accel", 3)
    aw = (a_t >= t_task - 1e-12) & (a_t <= t_task + RESIDUAL_WINDOW_S + 1e-12)
    if np.count_nonzero(aw) >= 16:
        pitch = link4_pitch(log, a_t[aw])
        _, band = band_pass(a_t[aw], gravity_removed(accel[aw], a_t[aw], pitch=pitch), *VIBRATION_BAND_HZ)
        out["residual_band_accel_rms"] = np.sqrt(np.mean(band**2, axis=0)).tolist()
        out["residual_band_accel_peak"] = np.max(np.abs(band), axis=0).tolist()
    return out


__all__ = [
    "METRIC_KEYS",
    "compute_metrics",
    "generator_name",
    "limited_controls",
    "link4_pitch",
    "residual_vibration",
    "signal",
    "tip_positions",
    "true_tip_task",
]
