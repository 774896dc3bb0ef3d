"""The matrix-pencil fit of a free decay: damped sinusoids of a uniformly sampled signal (numpy).

Hua & Sarkar (1990); :func:`fit_axis` applies it to one axis of the tip acceleration,
:func:`dominant_mode` picks the largest mode in the band the modes are looked for in.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

BAND_HZ = (5.0, 50.0)
"""Modes are looked for in this band (the paper's Fig. 9 shows 0–50 Hz)."""


@dataclasses.dataclass(frozen=True)
class Mode:
    """One damped sinusoid A e^{−ζωt} cos(ω_d t + φ): natural frequency f (Hz), ζ, amplitude A."""

    frequency_hz: float
    damping_ratio: float
    amplitude: float


def matrix_pencil(y: ArrayLike, dt: float, order: int = 8, pencil: int | None = None) -> list[Mode]:
    """Damped sinusoids of a uniformly sampled real signal y_k = Σ Aᵢ e^{sᵢ k dt} (matrix pencil).

    Hua & Sarkar (1990): with the Hankel matrix Y (N−L)×(L+1) of y, its truncated SVD keeps
    ``order`` components; the poles z = e^{s dt} are the eigenvalues of V₁⁺ V₂ (V without its
    last / first row), the amplitudes the least-squares fit of y on zᵏ.  Complex pairs are
    merged into one :class:`Mode` (amplitude of the real sinusoid, 2|A|), real poles dropped.
    Sorted by amplitude, largest first.
    """
    x = np.asarray(y, dtype=float).reshape(-1)
    n = x.size
    lp = pencil if pencil is not None else n // 3
    if not 2 <= order <= lp < n - order:
        raise ValueError(
            f"matrix_pencil: need 2 <= order ({order}) <= pencil ({lp}) < N - order ({n - order})"
        )
    hankel = np.lib.stride_tricks.sliding_window_view(x, lp + 1)  # (N − L, L + 1)
    _, _, vt = np.linalg.svd(hankel, full_matrices=False)
    v = vt[:order].T  # (L + 1, order)
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:])
    powers = z[None, :] ** np.arange(n)[:, None]
    amp = np.linalg.lstsq(powers, x.astype(complex), rcond=None)[0]
    modes = []
    for zi, ai in zip(z, amp, strict=True):
        if zi.imag <= 1e-9:  # keep one of each conjugate pair; drop real poles
            continue
        s = np.log(zi) / dt
        omega_n = abs(s)
        modes.append(Mode(float(omega_n / (2 * math.pi)), float(-s.real / omega_n), float(2 * abs(ai))))
    return sorted(modes, key=lambda m: -m.amplitude)


def dominant_mode(modes: Sequence[Mode], band: tuple[float, float] = BAND_HZ) -> Mode | None:
    """The largest-amplitude mode with a frequency inside ``band`` and a positive ζ, or None."""
    inside = [m for m in modes if band[0] <= m.frequency_hz <= band[1] and m.damping_ratio > 0]
    return max(inside, key=lambda m: m.amplitude) if inside else None


def fit_axis(t: FloatArray, y: FloatArray, order: int = 16) -> list[Mode]:
    """Matrix-pencil modes of one axis' decay, decimated to 500 Hz (the fit needs ≤ 50 Hz)."""
    dt = float(np.median(np.diff(t)))
    step = max(1, round(0.002 / dt))
    ys = y[::step]
    return matrix_pencil(ys, dt * step, order=order)
