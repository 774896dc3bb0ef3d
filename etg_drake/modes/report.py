"""The output of ``etg-drake modes``: the decay figure (modes.png) and the printed Markdown table."""

from __future__ import annotations

import io as _io
from pathlib import Path

from etg_drake.io import write_bytes_atomic
from etg_drake.modes.experiment import AXES, PULSE_N, PULSE_S, ModesResult


def plot_modes(result: ModesResult, path: Path) -> Path:
    """Decay per axis with the dominant fitted mode, and the predicted modes' frequencies (written
    atomically, :func:`etg_drake.io.write_bytes_atomic`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    rows = result.table()
    for a, ax in enumerate(axes):
        ax.plot(result.t, result.accel[:, a], lw=0.8, label=f"tip acceleration {AXES[a]} (gravity removed)")
        found = [
            f"{r['frequency_hz']:.1f} Hz ζ {r['damping_ratio']:.3f}"
            + (
                ""
                if r["predicted_frequency_hz"] is None
                else f" (pred. {r['predicted_frequency_hz']:.1f} Hz)"
            )
            for r in rows
            if r["axis"] == AXES[a]
        ]
        ax.set_title(f"{AXES[a]}: " + ("; ".join(found) if found else "no mode in 5–50 Hz"), fontsize=9)
        ax.set_ylabel("m/s²")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time after the pulse, s")
    fig.suptitle(
        f"closed-loop free decay after a {PULSE_N:g} N × {PULSE_S * 1e3:g} ms tip pulse ({result.generator})"
    )
    fig.tight_layout()
    buf = _io.BytesIO()
    fig.savefig(buf, format=path.suffix[1:] or "png", dpi=110)
    plt.close(fig)
    return write_bytes_atomic(path, buf.getvalue())


def format_table(result: ModesResult) -> str:
    """The table ``etg-drake modes`` prints (Markdown)."""

    def f(v: float | None, fmt: str) -> str:
        return "—" if v is None else format(v, fmt)

    lines = [
        "| axis | identified f, Hz | ζ | amplitude, m/s² | predicted f, Hz | predicted ζ | f error |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in result.table():
        err = row["frequency_error"]
        lines.append(
            f"| {row['axis']} | {row['frequency_hz']:.2f} | {row['damping_ratio']:.3f} | "
            f"{row['amplitude_m_s2']:.3g} | {f(row['predicted_frequency_hz'], '.2f')} | "
            f"{f(row['predicted_damping_ratio'], '.3f')} | {'—' if err is None else f'{100 * err:+.1f} %'} |"
        )
    lines.append("")
    lines.append(
        "predicted oscillatory modes of the closed loop (f in 1–500 Hz; tip participation X / Y / Z):"
    )
    for p in result.predicted:
        if p.frequency_hz <= 60 and max(p.tip_participation) > 1e-3:
            px, py, pz = p.tip_participation
            lines.append(
                f"  {p.frequency_hz:7.2f} Hz  ζ = {p.damping_ratio:.3f}  tip {px:.3f} / {py:.3f} / {pz:.3f}"
            )
    return "\n".join(lines)
