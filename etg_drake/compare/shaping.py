"""Input shaping of s(t): ZVD and EI shapers designed from the identified modes.

A shaper is a sequence of impulses (Aᵢ, tᵢ), Σ Aᵢ = 1, Aᵢ > 0; the shaped command is the
convolution s_sh(t) = Σ Aᵢ s(t − tᵢ).  Shaping the scalar path parameter keeps the robot on the same
path q(s): only its timing changes (Singer & Seering 1990; Singhose et al. 1994).

For a mode of natural frequency ω and damping ratio ζ (ω_d = ω √(1 − ζ²)), the residual vibration of
a shaper — the amplitude left after the last impulse relative to that of a single unit impulse — is

    V(ω, ζ) = e^{−ζω t_n} |Σ Aᵢ e^{(ζω + iω_d) tᵢ}|.

* **ZVD** (zero vibration and derivative): A = [1, 2K, K²] / (1 + K)², t = [0, T_d/2, T_d] with
  K = e^{−ζπ/√(1−ζ²)}, T_d = 2π/ω_d: V = 0 and ∂V/∂ω = 0 at the design point.
* **EI** (extra insensitive, tolerance V_tol): three impulses at 0, T_d/2, T_d whose amplitudes make
  V = V_tol at the design frequency with zero slope there (a local maximum), so that V dips to zero on
  either side and stays ≤ V_tol over a wider band than ZVD's.  At ζ = 0 this is the classic
  [(1 + V)/4, (1 − V)/2, (1 + V)/4]; for ζ > 0 the three conditions are linear in A (see
  :func:`ei_shaper`).

Several modes are shaped by convolving their shapers (:func:`convolve`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

EI_TOLERANCE = 0.05
"""V_tol of the EI shaper: 5 % residual vibration allowed at the design point."""


@dataclasses.dataclass(frozen=True)
class Shaper:
    """Impulses of amplitudes ``amplitudes`` (sum 1) at ``times`` (s, the first 0)."""

    amplitudes: FloatArray
    times: FloatArray

    @property
    def duration(self) -> float:
        return float(self.times[-1])


def _damped(frequency_hz: float, damping_ratio: float) -> tuple[float, float, float]:
    if not frequency_hz > 0.0 or not 0.0 <= damping_ratio < 1.0:
        raise ValueError(f"shaper: need f > 0 and 0 <= ζ < 1, got f = {frequency_hz}, ζ = {damping_ratio}")
    omega = 2.0 * math.pi * frequency_hz
    omega_d = omega * math.sqrt(1.0 - damping_ratio**2)
    return omega, omega_d, 2.0 * math.pi / omega_d


def zvd_shaper(frequency_hz: float, damping_ratio: float) -> Shaper:
    """The ZVD shaper of a mode (module docstring)."""
    _, _, t_d = _damped(frequency_hz, damping_ratio)
    k = math.exp(-damping_ratio * math.pi / math.sqrt(1.0 - damping_ratio**2))
    amps = np.array([1.0, 2.0 * k, k * k]) / (1.0 + k) ** 2
    return Shaper(amps, np.array([0.0, 0.5 * t_d, t_d]))


def ei_shaper(frequency_hz: float, damping_ratio: float, tolerance: float = EI_TOLERANCE) -> Shaper:
    """The EI shaper of a mode: impulses at 0, T_d/2, T_d; amplitudes from Σ A = 1 and, with
    Z(ω) = Σ Aᵢ e^{(ζω + iω_d)tᵢ} (real at these times), V(ω₀) = e^{−ζω₀T_d} Z = V_tol and
    ∂V/∂ω(ω₀) = 0 ⇔ Re ∂Z/∂ω = ζ T_d Z.  At ζ = 0 the slope condition holds for any A, and A₁ = A₃
    (the symmetric, classic EI) replaces it."""
    omega, omega_d, t_d = _damped(frequency_hz, damping_ratio)
    zeta = damping_ratio
    times = np.array([0.0, 0.5 * t_d, t_d])
    e = np.exp((zeta * omega + 1j * omega_d) * times)
    slope = (zeta + 1j * math.sqrt(1.0 - zeta**2)) * times * e  # ∂/∂ω of e^{(ζω + iω_d)t}
    rows = [np.ones(3), e.real, (slope - zeta * t_d * e).real]
    rhs = [1.0, tolerance * math.exp(zeta * omega * t_d), 0.0]
    if zeta < 1.0e-6:
        rows[2], rhs[2] = np.array([1.0, 0.0, -1.0]), 0.0
    amps = np.linalg.solve(np.array(rows), np.array(rhs))
    if np.any(amps <= 0.0):
        raise ValueError(f"EI shaper: no positive amplitudes for ζ = {zeta}, V_tol = {tolerance}: {amps}")
    return Shaper(amps, times)


def residual_vibration(shaper: Shaper, frequency_hz: float, damping_ratio: float) -> float:
    """V(ω, ζ) of the module docstring: the residual of a mode (f, ζ) after the shaper, relative to
    an unshaped impulse (1 = no reduction)."""
    omega, omega_d, _ = _damped(frequency_hz, damping_ratio)
    z = np.sum(shaper.amplitudes * np.exp((damping_ratio * omega + 1j * omega_d) * shaper.times))
    return float(math.exp(-damping_ratio * omega * shaper.duration) * abs(z))


def convolve(shapers: Sequence[Shaper]) -> Shaper:
    """The shaper whose impulses are every product of one impulse of each (times added)."""
    amps, times = np.ones(1), np.zeros(1)
    for sh in shapers:
        amps = (amps[:, None] * sh.amplitudes[None, :]).reshape(-1)
        times = (times[:, None] + sh.times[None, :]).reshape(-1)
    order = np.argsort(times, kind="stable")
    return Shaper(amps[order], times[order])


@dataclasses.dataclass
class ShapedProfile:
    """s_sh(t) = Σ Aᵢ s_b(κ (t − tᵢ)): a base retiming slowed by κ ∈ (0, 1] and then shaped."""

    base: object
    """The base profile (a :class:`~etg_drake.compare.retiming.Profile`)."""
    shaper: Shaper
    time_scale: float = 1.0
    """κ: the base runs at κ times its own speed (ṡ by κ, s̈ by κ²)."""

    @property
    def duration(self) -> float:
        return float(self.base.duration / self.time_scale + self.shaper.duration)  # type: ignore[attr-defined]

    def evaluate(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        tt = np.asarray(t, dtype=float).reshape(-1)
        k = self.time_scale
        s, sd, sdd = np.zeros(tt.size), np.zeros(tt.size), np.zeros(tt.size)
        base_end = self.base.duration  # type: ignore[attr-defined]
        for a, ti in zip(self.shaper.amplitudes, self.shaper.times, strict=True):
            tau = np.clip(k * (tt - ti), 0.0, base_end)
            bs, bsd, bsdd = self.base.evaluate(tau)  # type: ignore[attr-defined]
            active = (tt >= ti) & (k * (tt - ti) <= base_end)
            s += a * bs
            sd += a * k * np.where(active, bsd, 0.0)
            sdd += a * k * k * np.where(active, bsdd, 0.0)
        return s, sd, sdd
