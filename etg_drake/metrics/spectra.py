"""Analysis of logged runs: the task-time rule, spectra, band RMS, gravity removal, safety margins.

Pure numpy; used by :mod:`etg_drake.metrics`, :mod:`etg_drake.plots`, the
examples, the CLI and the tests alike.  The definitions, and the reasons
for them, are in ``docs/analysis.md``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from etg_drake.coordinates import GRAVITY
from etg_drake.model.virtual_control import safety_margins

__all__ = [
    "DEFAULT_TOLERANCE_M",
    "TipAccelFigures",
    "amplitude_spectrum",
    "band_pass",
    "band_rms",
    "first_reach_time",
    "gravity_in_sensor",
    "gravity_removed",
    "limit_excess",
    "rms",
    "safety_margins",
    "task_time",
    "tip_accel_figures",
    "uniform_samples",
]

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

"""Gravity used by the plant and by :func:`gravity_in_sensor`, m/s²."""

VIBRATION_BAND_HZ = (10.0, 20.0)
"""The band in which the paper sees the arm's vibration (Section 5.3, Fig. 9)."""

LIMIT_EXCESS_ATOL = 1e-12
"""Excesses below this (N·m) are floating-point rounding of a control held on its bound, reported as 0."""


# ---------------------------------------------------------------- task time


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


def first_reach_time(t: FloatArray, distance: FloatArray, tolerance: float = DEFAULT_TOLERANCE_M) -> float:
    """First sample time at which ``distance`` is below ``tolerance``; NaN if never.

    The other reading of the paper's task time (paper-notes 15), reported
    alongside :func:`task_time` so the two can be compared.
    """
    t = np.asarray(t, dtype=float)
    below = np.nonzero(np.asarray(distance, dtype=float) < tolerance)[0]
    return float(t[below[0]]) if below.size else float("nan")


# ---------------------------------------------------------------- sampling


def uniform_samples(t: ArrayLike, x: ArrayLike, rtol: float = 1e-3) -> tuple[FloatArray, FloatArray, float]:
    """``(t_u, x_u, dt)``: the signal on a uniform time grid.

    Samples are sorted by time and repeated time stamps dropped (the last
    value is kept).  If the spacing then varies by more than ``rtol`` of the
    median step, ``x`` is linearly interpolated onto a grid of that median
    step; otherwise it is returned as is.  ``x`` has shape (N,) or (N, k).
    """
    tt = np.asarray(t, dtype=float).reshape(-1)
    xx = np.asarray(x, dtype=float)
    if xx.shape[0] != tt.size:
        raise ValueError(f"t has {tt.size} samples but x has {xx.shape[0]}")
    if tt.size < 2:
        raise ValueError("need at least two samples")
    order = np.argsort(tt, kind="stable")
    tt, xx = tt[order], xx[order]
    keep = np.append(np.diff(tt) > 0.0, True)  # last of each run of equal times
    tt, xx = tt[keep], xx[keep]
    if tt.size < 2:
        raise ValueError("need at least two distinct sample times")
    steps = np.diff(tt)
    dt = float(np.median(steps))
    if np.max(np.abs(steps - dt)) <= rtol * dt:
        return tt, xx, dt
    n = int(np.floor((tt[-1] - tt[0]) / dt + 1e-9)) + 1
    grid = tt[0] + dt * np.arange(n)
    if xx.ndim == 1:
        return grid, np.interp(grid, tt, xx), dt
    cols = [np.interp(grid, tt, xx[:, j]) for j in range(xx.shape[1])]
    return grid, np.stack(cols, axis=1), dt


# ---------------------------------------------------------------- spectra


def amplitude_spectrum(t: ArrayLike, x: ArrayLike, *, pad_s: float = 0.0) -> tuple[FloatArray, FloatArray]:
    """Single-sided amplitude spectrum ``(freqs, amplitude)`` of ``x(t)``; ``x`` of shape (N,) or (N, k).

    Steps: resample to uniform spacing if needed (:func:`uniform_samples`),
    optionally extend the record by ``pad_s`` seconds of zeros on each side,
    remove the mean, multiply by a Hann window w (over the whole, padded
    record), take the real FFT X, and scale by the window's coherent gain:
    A_k = 2 |X_k| / Σw (not doubled at 0 Hz and at Nyquist).

    Without padding, a sine of amplitude A whose frequency falls on a bin
    shows a peak of exactly A; between bins the Hann window's scalloping loss
    lowers it by at most 15 % (1.42 dB).  The window also all but hides
    whatever happens at the very start and end of the record — where the
    TG's vibration is.  ``pad_s`` (for a gravity-removed reading, which is
    zero while the robot rests before and after the run) moves the record
    into the window's middle: with ``pad_s`` equal to the record's length, a
    transient at t = 0 keeps 75 % of the weight, and a sine lasting the
    whole record reads 0.61 A.  Frequencies in Hz, amplitude in the units
    of ``x``.
    """
    _, xu, dt = uniform_samples(t, x)
    if pad_s > 0.0:
        n_pad = round(pad_s / dt)
        pad = np.zeros((n_pad, *xu.shape[1:]))
        xu = np.concatenate([pad, xu, pad], axis=0)
    n = xu.shape[0]
    xu = xu - xu.mean(axis=0)
    window = np.hanning(n)
    if xu.ndim == 2:
        window = window[:, None]
    spectrum = np.abs(np.fft.rfft(xu * window, axis=0))
    amplitude = 2.0 * spectrum / float(np.sum(np.hanning(n)))
    amplitude[0] /= 2.0
    if n % 2 == 0:
        amplitude[-1] /= 2.0
    return np.asarray(np.fft.rfftfreq(n, dt), dtype=float), amplitude


def band_rms(t: ArrayLike, x: ArrayLike, f_lo: float, f_hi: float) -> FloatArray | float:
    """RMS of the part of ``x(t)`` with frequencies in [f_lo, f_hi] Hz (both ends included).

    Computed with an FFT band mask and Parseval's theorem on the mean-removed,
    *unwindowed* (rectangular) signal: with X the real FFT of N samples,
    rms² = Σ_{f_k in band} c_k |X_k|² / N², c_k = 2 except at 0 Hz and
    Nyquist where it is 1.  This is exactly the RMS of the band-limited
    signal ``irfft(X · mask)`` (a window would bias it), and over the whole
    band it equals the signal's standard deviation.  A sine of amplitude A
    inside the band gives A/√2.  Returns a float for (N,) input and an
    array of k values for (N, k).
    """
    if not f_hi >= f_lo:
        raise ValueError(f"band_rms: f_hi ({f_hi}) must be >= f_lo ({f_lo})")
    _, xu, dt = uniform_samples(t, x)
    n = xu.shape[0]
    xu = xu - xu.mean(axis=0)
    spec = np.fft.rfft(xu, axis=0)
    freqs = np.fft.rfftfreq(n, dt)
    weight = np.full(freqs.size, 2.0)
    weight[0] = 1.0
    if n % 2 == 0:
        weight[-1] = 1.0
    slack = 1e-6 * float(freqs[1]) if freqs.size > 1 else 0.0  # band edges on a bin count despite rounding
    mask = (freqs >= f_lo - slack) & (freqs <= f_hi + slack)
    w = weight * mask
    if xu.ndim == 2:
        w = w[:, None]
    value = np.sqrt(np.sum(w * np.abs(spec) ** 2, axis=0)) / n
    return float(value) if xu.ndim == 1 else np.asarray(value, dtype=float)


def band_pass(t: ArrayLike, x: ArrayLike, f_lo: float, f_hi: float) -> tuple[FloatArray, FloatArray]:
    """``(t_u, x_band)``: the part of ``x(t)`` in [f_lo, f_hi] Hz on the uniform grid, by the same FFT
    band mask as :func:`band_rms` (so ``rms(x_band)`` equals ``band_rms``)."""
    if not f_hi >= f_lo:
        raise ValueError(f"band_pass: f_hi ({f_hi}) must be >= f_lo ({f_lo})")
    tu, xu, dt = uniform_samples(t, x)
    n = xu.shape[0]
    spec = np.fft.rfft(xu - xu.mean(axis=0), axis=0)
    freqs = np.fft.rfftfreq(n, dt)
    slack = 1e-6 * float(freqs[1]) if freqs.size > 1 else 0.0
    mask = (freqs >= f_lo - slack) & (freqs <= f_hi + slack)
    spec = spec * (mask[:, None] if xu.ndim == 2 else mask)
    return tu, np.asarray(np.fft.irfft(spec, n=n, axis=0), dtype=float)


def rms(x: ArrayLike, axis: int = 0) -> FloatArray | float:
    """Root mean square √(mean x²) along ``axis`` (the mean is *not* removed); float for 1-D input."""
    xx = np.asarray(x, dtype=float)
    value = np.sqrt(np.mean(xx**2, axis=axis))
    return float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=float)


# ---------------------------------------------------------------- accelerometer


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


# ---------------------------------------------------------------- control limits
# safety_margins (Eq. 19) is the controller's own, from etg_drake.model.virtual_control,
# re-exported here so that the analysis measures against exactly the margins the VCC enforces.


def limit_excess(values: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> float:
    """Largest amount by which any column of ``values`` (N, k) left its [lower, upper]; 0 if never.

    ``max over samples and columns of max(lower − v, v − upper, 0)``; values
    below :data:`LIMIT_EXCESS_ATOL` count as 0 (the VCC puts a control
    exactly on its margin, and a_i u + b_i can land 1e-16 past it).
    """
    v = np.asarray(values, dtype=float)
    if v.ndim == 1:
        v = v[:, None]
    if v.size == 0:
        return 0.0
    lo = np.asarray(lower, dtype=float).reshape(1, -1)
    hi = np.asarray(upper, dtype=float).reshape(1, -1)
    excess = float(np.max(np.maximum(np.maximum(lo - v, v - hi), 0.0)))
    return excess if excess > LIMIT_EXCESS_ATOL else 0.0
