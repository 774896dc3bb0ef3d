"""The figures the paper's claims (Section 5.3, Figs. 6–9) are checked on, beyond ``metrics.json``.

The TG's early against late vibration (Fig. 8a), the ETG/TG band ratios (Fig. 9b), the gap between
the two tip paths (Fig. 6), the largest spectral lines (Fig. 9) and u̇ far from and near the safety
margins (Fig. 7); :mod:`~etg_drake.paper.comparison` turns them into verdicts.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from etg_drake.metrics.limits import safety_margins
from etg_drake.metrics.signals import limited_controls, signal, tip_positions
from etg_drake.metrics.spectra import amplitude_spectrum, band_rms, rms
from etg_drake.metrics.vibration import tip_acceleration
from etg_drake.params import RobotParams

CLAIM_BANDS_HZ = ((1.0, 10.0), (10.0, 20.0), (20.0, 50.0))
"""The frequency bands in which "lower over the whole range" (Fig. 9b) is checked."""

EARLY_PHASE_S = 4.0
"""The TG's "first stage of the movement" (about 4 s, Section 5.3)."""


def early_late_rms(log: Mapping[str, Any], t_split: float, t_end: float) -> tuple[float, float]:
    """RMS of the gravity-removed tip acceleration's magnitude over [0, t_split) and [t_split, t_end]."""
    t, a = tip_acceleration(log)
    mag = np.linalg.norm(a, axis=1)
    early, late = mag[t < t_split], mag[(t >= t_split) & (t <= t_end)]
    return float(rms(early)), float(rms(late)) if late.size else float("nan")


def band_ratios(log_tg: Mapping[str, Any], log_etg: Mapping[str, Any]) -> dict[str, list[float]]:
    """ETG/TG band RMS of the tip acceleration per band of :data:`CLAIM_BANDS_HZ`, per axis X, Y, Z."""
    (t1, a1), (t2, a2) = tip_acceleration(log_tg), tip_acceleration(log_etg)
    out = {}
    for lo, hi in CLAIM_BANDS_HZ:
        tg, etg = np.asarray(band_rms(t1, a1, lo, hi)), np.asarray(band_rms(t2, a2, lo, hi))
        out[f"{lo:g}-{hi:g} Hz"] = (etg / tg).tolist()
    return out


def path_gap(log_a: Mapping[str, Any], log_b: Mapping[str, Any], robot: RobotParams) -> tuple[float, float]:
    """(largest distance from a point of a's tip path to b's tip path, length of a's path), m."""
    pa = tip_positions(signal(log_a, "q", 9)[1][::10], robot)
    pb = tip_positions(signal(log_b, "q", 9)[1][::10], robot)
    gap = float(np.max(np.min(np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2), axis=1)))
    return gap, float(np.sum(np.linalg.norm(np.diff(pa, axis=0), axis=1)))


def spectrum_peaks(log: Mapping[str, Any], f_lo: float, f_hi: float) -> list[float]:
    """Frequency of the largest amplitude-spectrum line (Fig. 9) in [f_lo, f_hi] Hz per axis X, Y, Z."""
    t, a = tip_acceleration(log)
    freqs, amp = amplitude_spectrum(t, a, pad_s=float(t[-1] - t[0]))
    inside = (freqs >= f_lo) & (freqs <= f_hi)
    return [float(freqs[inside][np.argmax(amp[inside, i])]) for i in range(3)]


def u_rate_by_headroom(log: Mapping[str, Any]) -> tuple[float, float]:
    """Mean u̇ while u < 1 with the wheel torques far from the safety margins (headroom > 50 %) and
    near them (headroom < 10 %), 1/s; headroom = 1 − max |τ_φ| / margin (Eq. 19's margin)."""
    t, u = signal(log, "u", 1)
    _, tau = signal(log, "tau", 6)
    index, lo, hi, eps = limited_controls(log)
    m_lo, m_hi = safety_margins(lo, hi, eps)
    n = min(t.size, tau.shape[0])
    use = np.abs(tau[:n, index]) / np.where(tau[:n, index] >= 0, m_hi, -m_lo)
    headroom = 1.0 - np.max(use, axis=1)
    rate = np.gradient(u[:n, 0], t[:n])
    scaling = u[:n, 0] < 1.0 - 1e-9
    far, near = scaling & (headroom > 0.5), scaling & (headroom < 0.1)
    mean = lambda m: float(np.mean(rate[m])) if np.any(m) else float("nan")  # noqa: E731
    return mean(far), mean(near)
