"""The tip's vibration: gravity removed from the accelerometer, its RMS, band RMS and peak, and the
deflection and residual vibration of the elastic arm after the task time.

The definitions, and the reasons for them, are in ``docs/analysis.md``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from etg_drake.coordinates import GRAVITY
from etg_drake.metrics.signals import NAN, FloatArray, link4_pitch, signal, tip_positions
from etg_drake.metrics.spectra import band_pass, band_rms, rms
from etg_drake.params import RobotParams

__all__ = [
    "RESIDUAL_WINDOW_S",
    "VIBRATION_BAND_HZ",
    "TipAccelFigures",
    "gravity_in_sensor",
    "gravity_removed",
    "residual_vibration",
    "tip_accel_figures",
    "tip_acceleration",
]

VIBRATION_BAND_HZ = (10.0, 20.0)
"""The band in which the paper sees the arm's vibration (Section 5.3, Fig. 9)."""

RESIDUAL_WINDOW_S = 1.0
"""The residual vibration is measured over this long after the task time, s."""


def gravity_in_sensor(pitch: ArrayLike, g: float = GRAVITY) -> FloatArray:
    """The at-rest accelerometer reading (N, 3) for link-4 pitch β = q₂ + q₃ + q₄: (−g sin β, 0, g cos β).

    The sensor rotates with link 4 (X along the link, Y left, Z up at q₀).
    Platform yaw θ and arm yaw q₁ turn it about the vertical and so leave
    gravity's components unchanged; only the pitch of link 4 matters.
    Checked against the plant's Accelerometer (tests/test_analysis.py).
    """
    beta = np.asarray(pitch, dtype=float).reshape(-1)
    return np.stack([-g * np.sin(beta), np.zeros_like(beta), g * np.cos(beta)], axis=1)


def gravity_removed(
    accel: ArrayLike,
    t: ArrayLike | None = None,
    *,
    pitch: ArrayLike | None = None,
    bias: ArrayLike | None = None,
) -> FloatArray:
    """The accelerometer reading (N, 3) with gravity taken out: ``accel − gravity_in_sensor(β) − bias``.

    * ``pitch`` (link-4 pitch β per sample, rad): the sensor rotates with
      the arm, and the generator reconfigures the arm by tenths of a radian
      on the way (paper-notes 13), which moves up to g·sin β of gravity from
      Z into X; a constant offset cannot remove that.  Without ``pitch``,
      β = 0 (link 4 horizontal, as at q₀): the static +g along Z is
      subtracted.
    * ``bias`` (3,): a sensor offset measured at rest *before* the run (a
      real sensor's calibration); none by default — the simulated sensor
      has none.

    The mean of the first part of the run is *not* used as the static
    reading: both generators accelerate from t = 0 (the TG's controls are
    largest then), so the robot is not at rest in any initial window.  ``t``
    is accepted for symmetry with the other functions and not used.
    What is left is the dynamic acceleration: platform and arm motion plus
    vibration.
    """
    del t
    a = np.asarray(accel, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"accel must have shape (N, 3), got {a.shape}")
    beta = np.zeros(a.shape[0]) if pitch is None else np.asarray(pitch, dtype=float).reshape(-1)
    if beta.size != a.shape[0]:
        raise ValueError(f"pitch has {beta.size} samples but accel has {a.shape[0]}")
    out = a - gravity_in_sensor(beta)
    if bias is not None:
        out = out - np.asarray(bias, dtype=float).reshape(1, 3)
    return np.asarray(out, dtype=float)


def tip_acceleration(log: Mapping[str, Any]) -> tuple[FloatArray, FloatArray]:
    """``(t, a)``: the log's tip acceleration (N, 3) with gravity removed as for the metrics."""
    t, a = signal(log, "accel")
    if a.shape[0] < 2:
        return t, a
    return t, gravity_removed(a, pitch=link4_pitch(log, t))


class TipAccelFigures(NamedTuple):
    """Per-axis figures of the tip acceleration, m/s², [X, Y, Z]."""

    rms: FloatArray
    """RMS of the gravity-removed acceleration."""
    band_rms: FloatArray
    """RMS of its 10–20 Hz band (:func:`band_rms`)."""
    peak: FloatArray
    """Largest absolute gravity-removed acceleration."""


def tip_accel_figures(
    accel_t: ArrayLike,
    accel: ArrayLike,
    *,
    pitch: ArrayLike | None = None,
    band: tuple[float, float] = VIBRATION_BAND_HZ,
) -> TipAccelFigures:
    """RMS, 10–20 Hz band RMS and peak of the tip acceleration per axis, after :func:`gravity_removed`."""
    t = np.asarray(accel_t, dtype=float).reshape(-1)
    a = gravity_removed(accel, pitch=pitch)
    if a.shape[0] < 2:
        nan = np.full(3, np.nan)
        return TipAccelFigures(nan, nan.copy(), nan.copy())
    return TipAccelFigures(
        np.asarray(rms(a, axis=0), dtype=float),
        np.asarray(band_rms(t, a, band[0], band[1]), dtype=float),
        np.max(np.abs(a), axis=0),
    )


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
    out["residual_tip_deflection_rms_m"] = float(rms(swing))
    out["residual_tip_deflection_peak_m"] = float(np.max(swing))
    a_t, accel = tip_acceleration(log)
    aw = (a_t >= t_task - 1e-12) & (a_t <= t_task + RESIDUAL_WINDOW_S + 1e-12)
    if np.count_nonzero(aw) >= 16:
        _, band = band_pass(a_t[aw], accel[aw], *VIBRATION_BAND_HZ)
        out["residual_band_accel_rms"] = np.asarray(rms(band, axis=0)).tolist()
        out["residual_band_accel_peak"] = np.max(np.abs(band), axis=0).tolist()
    return out
