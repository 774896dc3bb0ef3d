"""A sweep's results: ``results.csv`` (a row per run), ``summary.json``/``summary.md`` per generator, figures.

Everything is read back from the runs' own files (``runs/<id>/metrics.json``
and ``task.json``) against the run list of ``sweep.json``, so the tables of
a resumed or interrupted sweep are the same as those of one uninterrupted
run.  CSV rather than parquet: pyarrow would add ≈ 100 MB for tables of a
few thousand rows of scalars that the standard library writes and every tool
reads (docs/sweep.md).
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from etg_drake.generators import colour
from etg_drake.io import write_bytes_atomic, write_json_atomic, write_text_atomic
from etg_drake.scenario import generator_name_in
from etg_drake.sweep.spec import RunSpec

DIVERGED = ("diverged", "ill_conditioned")
FAILED = ("error", "worker_lost", "interrupted", "missing")
PERCENTILES = (5, 50, 95)
SKIPPED_METRICS = ("vibration_band_hz", "tau_limited_index", "status_detail")
"""Metrics left out of the CSV's flattened columns (constant per sweep; the detail goes last)."""


def _flatten(prefix: str, value: Any, row: dict[str, Any]) -> None:
    if isinstance(value, list):
        for i, v in enumerate(value):
            _flatten(f"{prefix}[{i}]", v, row)
    else:
        row[prefix] = value


def _task_geometry(scenario: dict[str, Any]) -> dict[str, float]:
    """Distance from the start to the target in the plane, and the target's bearing seen from the robot."""
    q0, target = scenario["q0"], scenario["target"]
    dx, dy = target[0] - q0[0], target[1] - q0[1]
    bearing = math.atan2(dy, dx) - q0[2]
    return {
        "task_radius_m": math.hypot(dx, dy),
        "task_bearing_rad": math.atan2(math.sin(bearing), math.cos(bearing)),
    }


def _read_json(path: Path) -> dict[str, Any] | None:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def collect_rows(out: Path, runs: Sequence[RunSpec]) -> list[dict[str, Any]]:
    """One flat row per run: id, label, the axes' values, task geometry, metrics, worker and task time."""
    rows = []
    for run in runs:
        row: dict[str, Any] = {"id": run.id, "label": run.label}
        for field, value in run.values.items():
            _flatten(field, value, row)
        row.update(_task_geometry(json.loads(run.scenario_json)))
        metrics = _read_json(out / "runs" / run.id / "metrics.json") or {
            "status": "missing",
            "status_detail": "no metrics.json (not run yet, or stopped before it finished)",
        }
        row["status"] = metrics.get("status", "missing")
        for key, value in metrics.items():
            if key not in SKIPPED_METRICS and key != "status":
                _flatten(key, value, row)
        task = _read_json(out / "runs" / run.id / "task.json") or {}
        row["task_wall_s"] = task.get("task_wall_s")
        row["worker"] = task.get("worker", "")
        row["status_detail"] = metrics.get("status_detail", "")
        if not row.get("generator"):
            row["generator"] = generator_name_in(json.loads(run.scenario_json))
        rows.append(row)
    return rows


def csv_text(rows: Sequence[dict[str, Any]]) -> str:
    """The rows as CSV, columns in first-seen order; None and NaN as empty cells."""
    columns: dict[str, None] = {}
    for row in rows:
        columns.update(dict.fromkeys(row))
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if v is None else v) for k, v in row.items()})
    return buf.getvalue()


def _numbers(rows: Sequence[dict[str, Any]], key: str) -> np.ndarray:
    vals = [r.get(key) for r in rows]
    return np.array(
        [float(v) for v in vals if isinstance(v, int | float) and not isinstance(v, bool)], dtype=float
    )


def _pairs(rows: Sequence[dict[str, Any]], x: str, y: str) -> tuple[np.ndarray, np.ndarray]:
    """The (x, y) values of the rows where both are numbers."""
    both = [r for r in rows if _numbers([r], x).size and _numbers([r], y).size]
    return _numbers(both, x), _numbers(both, y)


def _percentiles(values: np.ndarray) -> dict[str, float | None]:
    values = values[np.isfinite(values)]
    if values.size == 0:
        return {f"p{p}": None for p in PERCENTILES}
    return {f"p{p}": float(np.percentile(values, p)) for p in PERCENTILES}


def summarize(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Per generator: counts, fractions reached / with limit excess / diverged / failed, percentiles."""
    out: dict[str, Any] = {"n_runs": len(rows), "statuses": {}, "generators": {}}
    for row in rows:
        out["statuses"][row["status"]] = out["statuses"].get(row["status"], 0) + 1
    for gen in sorted({str(r["generator"]) for r in rows}):
        group = [r for r in rows if str(r["generator"]) == gen]
        n = len(group)
        reached = [r for r in group if r.get("reached") is True]
        excess = _numbers(group, "tau_limit_excess")
        g: dict[str, Any] = {
            "n": n,
            "fraction_reached": len(reached) / n,
            "fraction_limit_excess": float(np.sum(excess > 0.0)) / n,
            "fraction_diverged": sum(r["status"] in DIVERGED for r in group) / n,
            "fraction_failed": sum(r["status"] in FAILED for r in group) / n,
            "task_time_s": _percentiles(_numbers(reached, "task_time_s")),
            "peak_limit_excess": float(np.max(excess)) if excess.size else None,
            "task_wall_s": _percentiles(_numbers(group, "task_wall_s")),
        }
        for axis, name in enumerate("XYZ"):
            g[f"tip_accel_rms_{name}"] = _percentiles(_numbers(group, f"tip_accel_rms[{axis}]"))
            g[f"tip_accel_band_10_20hz_{name}"] = _percentiles(
                _numbers(group, f"tip_accel_band_10_20hz[{axis}]")
            )
        out["generators"][gen] = g
    return out


def _fmt(x: Any, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:.{digits}f}" if isinstance(x, float) else str(x)


def _pct(p: dict[str, Any], digits: int = 3) -> str:
    return " / ".join(_fmt(p[f"p{q}"], digits) for q in PERCENTILES)


def summary_markdown(
    summary: dict[str, Any], rows: Sequence[dict[str, Any]], axis_columns: Sequence[str]
) -> str:
    """summary.md: the per-generator table, and for up to 60 runs one line per run."""
    statuses = ", ".join(f"{k} {v}" for k, v in sorted(summary["statuses"].items()))
    lines = [
        f"# Sweep: {summary['n_runs']} runs ({statuses})",
        "",
        "Percentiles are p5 / p50 / p95; task time over the runs that reached the target.",
        "",
        "| generator | runs | reached | limit excess | diverged | failed | task time, s | peak excess, N·m "
        "| tip RMS X / Y, m/s² (p50) | 10–20 Hz X / Y, m/s² (p50) | task wall, s |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for gen, g in summary["generators"].items():
        lines.append(
            f"| {gen} | {g['n']} | {g['fraction_reached']:.3f} | {g['fraction_limit_excess']:.3f} | "
            f"{g['fraction_diverged']:.3f} | {g['fraction_failed']:.3f} | {_pct(g['task_time_s'])} | "
            f"{_fmt(g['peak_limit_excess'])} | {_fmt(g['tip_accel_rms_X']['p50'])} / "
            f"{_fmt(g['tip_accel_rms_Y']['p50'])} | {_fmt(g['tip_accel_band_10_20hz_X']['p50'], 4)} / "
            f"{_fmt(g['tip_accel_band_10_20hz_Y']['p50'], 4)} | {_pct(g['task_wall_s'], 1)} |"
        )
    if len(rows) <= 60:
        cols = list(axis_columns)
        lines += [
            "",
            "| id | label | " + " | ".join(cols) + " | status | task time, s | final error, m "
            "| peak wheel τ, N·m | limit / margin excess | tip RMS X/Y/Z | 10–20 Hz X/Y/Z |",
            "|" + "---|" * (len(cols) + 9),
        ]
        for r in rows:
            axes = " | ".join(_fmt(r.get(c), 4) for c in cols)
            lines.append(
                f"| {r['id']} | {r['label'] or '—'} | {axes}{' | ' if cols else ''}{r['status']} | "
                f"{_fmt(r.get('task_time_s'))} | {_fmt(r.get('final_position_error_m'), 4)} | "
                f"{_fmt(r.get('tau_peak[0]'))} / {_fmt(r.get('tau_peak[1]'))} | "
                f"{_fmt(r.get('tau_limit_excess'))} / {_fmt(r.get('tau_margin_excess'))} | "
                + " / ".join(_fmt(r.get(f"tip_accel_rms[{i}]")) for i in range(3))
                + " | "
                + " / ".join(_fmt(r.get(f"tip_accel_band_10_20hz[{i}]"), 4) for i in range(3))
                + " |"
            )
    return "\n".join(lines) + "\n"


def axis_columns(runs: Sequence[RunSpec]) -> list[str]:
    """The CSV columns that hold the axes' and draws' values (flattened vectors included)."""
    columns: dict[str, None] = {}
    for run in runs:
        row: dict[str, Any] = {}
        for field, value in run.values.items():
            _flatten(field, value, row)
        columns.update(dict.fromkeys(row))
    return list(columns)


def _save_png(fig: Any, path: Path) -> Path:
    """``fig`` as PNG at ``path``, written atomically (:func:`etg_drake.io.write_bytes_atomic`)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return write_bytes_atomic(path, buf.getvalue())


def write_figures(out: Path, rows: Sequence[dict[str, Any]], axes: Sequence[str]) -> list[Path]:
    """``task_time.png`` (distribution per generator), ``axes_outcome.png`` (each numeric axis vs outcome)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    gens = sorted({str(r["generator"]) for r in rows})
    paths = []
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    times = {
        g: _numbers([r for r in rows if r["generator"] == g and r.get("reached") is True], "task_time_s")
        for g in gens
    }
    finite = np.concatenate([t for t in times.values()]) if times else np.zeros(0)
    bins = list(np.linspace(finite.min(), finite.max() + 1e-9, 21)) if finite.size else 10
    for g in gens:
        n = sum(r["generator"] == g for r in rows)
        ax.hist(times[g], bins=bins, alpha=0.6, color=colour(g), label=f"{g}: {times[g].size}/{n} reached")
    ax.set_xlabel("task time [s]")
    ax.set_ylabel("runs")
    ax.set_title("Task time of the runs that reached the target")
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(_save_png(fig, out / "task_time.png"))
    plt.close(fig)

    numeric = [c for c in axes if _numbers(rows, c).size == len(rows) and np.ptp(_numbers(rows, c)) > 0]
    extra = [c for c in ("task_radius_m", "task_bearing_rad") if np.ptp(_numbers(rows, c)) > 0]
    cols = (numeric + [c for c in extra if c not in numeric])[:6]
    if cols:
        fig, axs = plt.subplots(
            2, len(cols), figsize=(3.4 * len(cols), 5.6), squeeze=False, sharex="col", sharey="row"
        )
        for k, col in enumerate(cols):
            for g in gens:
                group = [r for r in rows if r["generator"] == g]
                ok = [r for r in group if r.get("reached") is True]
                bad = [r for r in group if r.get("reached") is not True]
                color = colour(g)
                axs[0, k].plot(*_pairs(ok, col, "task_time_s"), "o", ms=4, alpha=0.7, color=color, label=g)
                axs[1, k].plot(*_pairs(ok, col, "final_position_error_m"), "o", ms=4, alpha=0.7, color=color)
                axs[1, k].plot(*_pairs(bad, col, "final_position_error_m"), "x", ms=6, color=color)
            axs[1, k].set_yscale("log")
            axs[1, k].set_xlabel(col)
        axs[0, 0].set_ylabel("task time [s] (runs that reached)")
        axs[1, 0].set_ylabel("final error [m] (x: not reached)")
        axs[0, 0].legend(fontsize=8)
        fig.tight_layout()
        paths.append(_save_png(fig, out / "axes_outcome.png"))
        plt.close(fig)
    return paths


def write_results(out: Path, runs: Sequence[RunSpec]) -> dict[str, Any]:
    """Write results.csv, summary.json, summary.md and the figures of the runs found in ``out``."""
    rows = collect_rows(out, runs)
    axes = axis_columns(runs)
    write_text_atomic(out / "results.csv", csv_text(rows))
    summary = summarize(rows)
    write_json_atomic(out / "summary.json", summary)
    write_text_atomic(out / "summary.md", summary_markdown(summary, rows, axes))
    if rows:
        write_figures(out, rows, axes)
    return summary


__all__ = ["collect_rows", "csv_text", "summarize", "summary_markdown", "write_figures", "write_results"]
