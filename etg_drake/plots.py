"""The paper's Figs. 5–9 from two logged runs (TG and ETG), as PNG files.

matplotlib with the Agg canvas on :class:`matplotlib.figure.Figure` objects
directly: no pyplot, so no global figure state and no GUI backend.  Each
PNG is written atomically (:func:`etg_drake.io.write_bytes_atomic`).

The logs are the dicts the simulator writes as ``log.npz`` (see
``docs/analysis.md``).  The tip acceleration is shown with gravity removed
as :func:`etg_drake.metrics.gravity_removed` does it for the metrics.
"""

from __future__ import annotations

import io as _io
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from etg_drake import generators
from etg_drake.io import write_bytes_atomic
from etg_drake.metrics import (
    VIBRATION_BAND_HZ,
    amplitude_spectrum,
    limited_controls,
    safety_margins,
    signal,
    tip_acceleration,
    tip_positions,
)
from etg_drake.params import RobotParams

Log = Mapping[str, Any]

DPI = 100
FIG_SIZE_IN: dict[str, tuple[float, float]] = {
    "fig5_wheel_controls.png": (10.0, 7.0),
    "fig6_paths.png": (9.0, 6.0),
    "fig7_virtual_control.png": (9.0, 4.5),
    "fig8_tip_acceleration.png": (13.0, 6.5),
    "fig9_spectra.png": (13.0, 6.5),
}
"""Size of each figure in inches; at :data:`DPI` this is its size in pixels / 100."""

COLOURS = {name: generators.colour(name) for name in ("tg", "etg")}
"""The two generators' colours in the paper's figures (the registry's)."""
AXES = ("X", "Y", "Z")
SPECTRUM_MAX_HZ = 50.0
SPECTRUM_DECADES = 1e-5
"""Fig. 9's log amplitude axis spans this fraction of the largest amplitude up to it.

Linear axes show only the sub-hertz peak of the platform's own motion; the
10–20 Hz vibration is 1–2 decades below it."""


def _new(name: str) -> Figure:
    fig = Figure(figsize=FIG_SIZE_IN[name], dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, out_dir: Path, name: str) -> Path:
    buf = _io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    return write_bytes_atomic(Path(out_dir) / name, buf.getvalue())


def _no_data(ax: Axes, what: str) -> None:
    ax.text(0.5, 0.5, f"no {what} in this log", ha="center", va="center", transform=ax.transAxes)


def _label(log: Log, default: str) -> str:
    """The log's generator as the registry labels it (``default`` when the log names none)."""
    gen = str(np.asarray(log.get("generator", default)).reshape(-1)[0]) if "generator" in log else default
    return generators.label(gen)


# ---------------------------------------------------------------- Fig. 5


def fig5_wheel_controls(log_tg: Log, log_etg: Log, out_dir: str | Path) -> Path:
    """Fig. 5: τ_φ₁, τ_φ₂ over time, (a) TG and (b) ETG, with the limits and the ε_τ margins dashed.

    Same time axis; each panel has its own torque scale, because the TG's
    torques are about ten times the limits that the ETG keeps to.
    """
    name = "fig5_wheel_controls.png"
    fig = _new(name)
    axs = fig.subplots(2, 1, sharex=True)
    for ax, log, tag, letter in ((axs[0], log_tg, "tg", "a"), (axs[1], log_etg, "etg", "b")):
        t, tau = signal(log, "tau")
        if tau.shape[0] == 0:
            _no_data(ax, "tau")
            continue
        ax.plot(t, tau[:, 0], color="tab:green", lw=1.2, label="τ_φ1")
        ax.plot(t, tau[:, 1], color="tab:purple", lw=1.2, label="τ_φ2")
        index, lo, hi, eps = limited_controls(log)
        m_lo, m_hi = safety_margins(lo, hi, eps)
        wheels = [i for i, j in enumerate(index.tolist()) if j in (0, 1)]
        if wheels:
            i = wheels[0]
            ax.axhline(
                lo[i], color="red", ls="--", lw=1.0, label=f"limits τ_min, τ_max = {lo[i]:g}, {hi[i]:g}"
            )
            ax.axhline(hi[i], color="red", ls="--", lw=1.0)
            ax.axhline(m_lo[i], color="grey", ls="--", lw=0.9, label=f"ε_τ = {eps:g} margins (Eq. 19)")
            ax.axhline(m_hi[i], color="grey", ls="--", lw=0.9)
        ax.set_ylabel("wheel torque [N·m]")
        peak = float(np.max(np.abs(tau[:, :2])))
        ax.set_title(
            f"({letter}) {_label(log, tag)}: peak |τ| = {peak:.3g} N·m (each panel has its own y-scale)"
        )
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axs[1].set_xlabel("t [s]")
    fig.suptitle("Fig. 5: wheel controls τ_φ1, τ_φ2 (dashed: limits in red, ε_τ safety margins in grey)")
    return _save(fig, Path(out_dir), name)


# ---------------------------------------------------------------- Fig. 6


def fig6_paths(log_tg: Log, log_etg: Log, robot: RobotParams, out_dir: str | Path) -> Path:
    """Fig. 6: platform (x_c, y_c) and end-effector k(q) paths in the XY plane, start and target marked."""
    name = "fig6_paths.png"
    fig = _new(name)
    ax = fig.subplots()
    target = None
    for log, tag in ((log_tg, "tg"), (log_etg, "etg")):
        _, q = signal(log, "q")
        if q.shape[0] == 0:
            continue
        k = tip_positions(q, robot)
        c = COLOURS[tag]
        lw = 4.0 if tag == "tg" else 1.5  # TG wide underneath, so that identical paths show both
        ax.plot(q[:, 0], q[:, 1], color=c, lw=lw, alpha=0.8, label=f"{_label(log, tag)} platform (x_c, y_c)")
        ax.plot(
            k[:, 0],
            k[:, 1],
            color=c,
            lw=lw,
            alpha=0.8,
            ls="--",
            label=f"{_label(log, tag)} end effector k(q)",
        )
        ax.plot(q[0, 0], q[0, 1], "s", color=c, mfc="none", ms=8)
        ax.plot(k[0, 0], k[0, 1], "o", color=c, mfc="none", ms=8)
        if "target" in log:
            target = np.asarray(log["target"], dtype=float).reshape(3)
    ax.plot([], [], "ks", mfc="none", label="start (platform)")
    ax.plot([], [], "ko", mfc="none", label="start (end effector)")
    if target is not None:
        ax.plot(target[0], target[1], "r*", ms=14, label=f"target p_f = ({target[0]:g}, {target[1]:g})")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title("Fig. 6: paths of the platform and the end effector in the XY plane")
    return _save(fig, Path(out_dir), name)


# ---------------------------------------------------------------- Fig. 7


def fig7_virtual_control(log_etg: Log, out_dir: str | Path, log_tg: Log | None = None) -> Path:
    """Fig. 7: the ETG's virtual control u(t) (the TG's u ≡ 1 as a reference if given)."""
    name = "fig7_virtual_control.png"
    fig = _new(name)
    ax = fig.subplots()
    t, u = signal(log_etg, "u")
    if u.shape[0] == 0:
        _no_data(ax, "u")
    else:
        ax.plot(t, u[:, 0], color=COLOURS["etg"], lw=1.5, label=f"u(t), {_label(log_etg, 'etg')}")
    if log_tg is not None:
        t0, u0 = signal(log_tg, "u")
        if u0.shape[0]:
            ax.plot(t0, u0[:, 0], color=COLOURS["tg"], ls="--", lw=1.0, label="u ≡ 1, TG")
    ax.set_ylim(0.0, 1.05)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("virtual control u [–]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title("Fig. 7: virtual control u(t) of the extended trajectory generator")
    return _save(fig, Path(out_dir), name)


# ---------------------------------------------------------------- Figs. 8, 9


def _shared_limits(values: list[np.ndarray], pad: float = 0.05, floor: float = 1e-9) -> tuple[float, float]:
    finite = [v[np.isfinite(v)] for v in values if v.size]
    if not finite or not any(f.size for f in finite):
        return -1.0, 1.0
    lo = min(float(np.min(f)) for f in finite if f.size)
    hi = max(float(np.max(f)) for f in finite if f.size)
    span = max(hi - lo, floor)
    return lo - pad * span, hi + pad * span


def fig8_tip_acceleration(log_tg: Log, log_etg: Log, out_dir: str | Path) -> Path:
    """Fig. 8: tip acceleration X, Y, Z over time, gravity removed; TG row, ETG row, same y-scale per axis."""
    name = "fig8_tip_acceleration.png"
    fig = _new(name)
    axs = fig.subplots(2, 3, sharex=True)
    data = [tip_acceleration(log_tg), tip_acceleration(log_etg)]
    for j, axis in enumerate(AXES):
        lim = _shared_limits([a[:, j] for _, a in data if a.shape[0]])
        for i, ((t, a), tag, log) in enumerate(zip(data, ("tg", "etg"), (log_tg, log_etg), strict=True)):
            ax = axs[i, j]
            if a.shape[0] == 0:
                _no_data(ax, "accel")
                continue
            ax.plot(t, a[:, j], color=COLOURS[tag], lw=0.6)
            ax.set_ylim(*lim)
            ax.grid(True, alpha=0.3)
            ax.set_title(f"({'ab'[i]}) {_label(log, tag)}, {axis} axis", fontsize=10)
            if j == 0:
                ax.set_ylabel("acceleration [m/s²]")
            if i == 1:
                ax.set_xlabel("t [s]")
    fig.suptitle("Fig. 8: tip acceleration in the sensor frame, gravity removed (same scale per axis)")
    return _save(fig, Path(out_dir), name)


def fig9_spectra(log_tg: Log, log_etg: Log, out_dir: str | Path) -> Path:
    """Fig. 9: amplitude spectra of the tip acceleration X, Y, Z, 0–50 Hz, 10–20 Hz band shaded.

    Log amplitude axis (:data:`SPECTRUM_DECADES`), the same per axis for both generators.
    """
    name = "fig9_spectra.png"
    fig = _new(name)
    axs = fig.subplots(2, 3, sharex=True)
    spectra: list[tuple[np.ndarray, np.ndarray] | None] = []
    for log in (log_tg, log_etg):
        t, a = tip_acceleration(log)
        pad = float(t[-1] - t[0]) if a.shape[0] >= 2 else 0.0  # see amplitude_spectrum: keeps t ≈ 0 visible
        spectra.append(amplitude_spectrum(t, a, pad_s=pad) if a.shape[0] >= 2 else None)
    for j, axis in enumerate(AXES):
        shown = [amp[f <= SPECTRUM_MAX_HZ, j] for f, amp in (s for s in spectra if s is not None)]
        top = max((float(np.max(v)) for v in shown if v.size), default=1.0)
        top = max(top, 1e-12)
        for i, (spec, tag, log) in enumerate(zip(spectra, ("tg", "etg"), (log_tg, log_etg), strict=True)):
            ax = axs[i, j]
            ax.axvspan(*VIBRATION_BAND_HZ, color="grey", alpha=0.2, label="10–20 Hz band")
            if spec is None:
                _no_data(ax, "accel")
                continue
            f, amp = spec
            keep = f <= SPECTRUM_MAX_HZ
            ax.semilogy(f[keep], np.maximum(amp[keep, j], SPECTRUM_DECADES * top), color=COLOURS[tag], lw=0.8)
            ax.set_xlim(0.0, SPECTRUM_MAX_HZ)
            ax.set_ylim(SPECTRUM_DECADES * top, 2.0 * top)
            ax.grid(True, alpha=0.3)
            ax.set_title(f"({'ab'[i]}) {_label(log, tag)}, {axis} axis", fontsize=10)
            if j == 0:
                ax.set_ylabel("amplitude [m/s²]")
            if i == 1:
                ax.set_xlabel("frequency [Hz]")
            if i == 0 and j == 2:
                ax.legend(loc="upper right", fontsize=8)
    fig.suptitle(
        "Fig. 9: amplitude spectra of the tip acceleration (Hann window over the run zero-padded by its"
        " length on both sides; log scale, the same per axis)"
    )
    return _save(fig, Path(out_dir), name)


def write_paper_figures(log_tg: Log, log_etg: Log, robot: RobotParams, out_dir: str | Path) -> list[Path]:
    """Write Figs. 5–9 as PNGs into ``out_dir`` (created if needed); return their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [
        fig5_wheel_controls(log_tg, log_etg, out),
        fig6_paths(log_tg, log_etg, robot, out),
        fig7_virtual_control(log_etg, out, log_tg),
        fig8_tip_acceleration(log_tg, log_etg, out),
        fig9_spectra(log_tg, log_etg, out),
    ]
