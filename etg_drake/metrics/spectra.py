"""Spectra of sampled signals: uniform resampling, the amplitude spectrum, band RMS and band pass, RMS.

Pure numpy.  The definitions, and the reasons for them, are in ``docs/analysis.md``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["amplitude_spectrum", "band_pass", "band_rms", "rms", "uniform_samples"]

FloatArray = NDArray[np.float64]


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
    tu, spec, mask = _band_spectrum(t, x, f_lo, f_hi, "band_rms")
    n = tu.size
    weight = np.full(mask.size, 2.0)
    weight[0] = 1.0
    if n % 2 == 0:
        weight[-1] = 1.0
    w = weight * mask
    if spec.ndim == 2:
        w = w[:, None]
    value = np.sqrt(np.sum(w * np.abs(spec) ** 2, axis=0)) / n
    return float(value) if spec.ndim == 1 else np.asarray(value, dtype=float)


def band_pass(t: ArrayLike, x: ArrayLike, f_lo: float, f_hi: float) -> tuple[FloatArray, FloatArray]:
    """``(t_u, x_band)``: the part of ``x(t)`` in [f_lo, f_hi] Hz on the uniform grid, by the same FFT
    band mask as :func:`band_rms` (so ``rms(x_band)`` equals ``band_rms``)."""
    tu, spec, mask = _band_spectrum(t, x, f_lo, f_hi, "band_pass")
    spec = spec * (mask[:, None] if spec.ndim == 2 else mask)
    return tu, np.asarray(np.fft.irfft(spec, n=tu.size, axis=0), dtype=float)


def _band_spectrum(
    t: ArrayLike, x: ArrayLike, f_lo: float, f_hi: float, caller: str
) -> tuple[FloatArray, NDArray[np.complex128], NDArray[np.bool_]]:
    """``(t_u, X, mask)``: the real FFT X of the mean-removed ``x`` on the uniform grid t_u
    (:func:`uniform_samples`), and which of its bins lie in [f_lo, f_hi] Hz (both ends included)."""
    if not f_hi >= f_lo:
        raise ValueError(f"{caller}: f_hi ({f_hi}) must be >= f_lo ({f_lo})")
    tu, xu, dt = uniform_samples(t, x)
    n = xu.shape[0]
    spec = np.fft.rfft(xu - xu.mean(axis=0), axis=0)
    freqs = np.fft.rfftfreq(n, dt)
    slack = 1e-6 * float(freqs[1]) if freqs.size > 1 else 0.0  # band edges on a bin count despite rounding
    mask = (freqs >= f_lo - slack) & (freqs <= f_hi + slack)
    return tu, spec, mask


def rms(x: ArrayLike, axis: int = 0) -> FloatArray | float:
    """Root mean square √(mean x²) along ``axis`` (the mean is *not* removed); float for 1-D input."""
    xx = np.asarray(x, dtype=float)
    value = np.sqrt(np.mean(xx**2, axis=axis))
    return float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=float)
