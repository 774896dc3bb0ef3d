"""The paper's tables: the paper's figures, the summary of the runs and their Markdown tables.

:func:`summarise` puts TG and ETG side by side with the paper's figures (:data:`PAPER_FIGURES`),
:func:`summarise_plants` the elastic and the welded runs; :func:`summary_table`,
:func:`plants_table` and :func:`comparison_table` (the rows of
:func:`~etg_drake.paper.comparison.paper_comparison`) write them as Markdown, and
:func:`summary_markdown` joins them into ``summary.md``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

PAPER_TASK_TIME_S: dict[str, float] = {"tg": 7.13, "etg": 7.34}
PAPER_TAU_LIMIT = 0.2
PAPER_FIGURES: dict[str, Any] = {"task_time_s": PAPER_TASK_TIME_S, "tau_limit": PAPER_TAU_LIMIT}
"""What the paper reports for the simulated task (Section 5.3)."""


def tolerance_text(tolerance_m: float) -> str:
    """A task tolerance as the tables print it, in mm: 0.0037 → "3.7 mm"."""
    return f"{1e3 * tolerance_m:g} mm"


def _ratio(a: Any, b: Any) -> Any:
    if isinstance(a, list):
        return [_ratio(x, y) for x, y in zip(a, b, strict=True)]
    if a is None or b is None or not b:
        return None
    return float(a) / float(b)


def summarise(metrics: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """Both runs side by side with the paper's figures and the ETG/TG ratio of each."""
    tg, etg = metrics["tg"], metrics["etg"]
    keys = ("task_time_s", "task_time_first_reach_s", "tip_accel_rms", "tip_accel_band_10_20hz")
    rows: dict[str, Any] = {}
    for k in keys:
        rows[k] = {"tg": tg.get(k), "etg": etg.get(k), "etg_over_tg": _ratio(etg.get(k), tg.get(k))}
    rows["task_time_s"]["paper"] = PAPER_FIGURES["task_time_s"]
    rows["task_time_s"]["tolerance_m"] = {"tg": tg["tolerance_m"], "etg": etg["tolerance_m"]}
    rows["wheel_tau_peak"] = {
        "tg": tg["tau_peak"][:2],
        "etg": etg["tau_peak"][:2],
        "limit": PAPER_FIGURES["tau_limit"],
        "tg_over_limit": max(tg["tau_peak"][:2]) / PAPER_FIGURES["tau_limit"],
    }
    rows["tau_limit_excess"] = {"tg": tg["tau_limit_excess"], "etg": etg["tau_limit_excess"]}
    rows["u_initial"] = {"tg": tg["u_initial"], "etg": etg["u_initial"]}
    rows["u_min"] = {"tg": tg["u_min"], "etg": etg["u_min"]}
    rows["run_status"] = {"tg": tg["status"], "etg": etg["status"]}
    return rows


def _fmt(x: Any, spec: str = ".3f") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, list):
        return " / ".join(_fmt(v, spec) for v in x)
    return format(x, spec)


def summary_table(summary: dict[str, Any]) -> str:
    """The summary as a Markdown table (printed by the CLI; the README and docs/paper.md show it)."""
    s = summary
    tol = {run: tolerance_text(t) for run, t in s["task_time_s"]["tolerance_m"].items()}
    below = tol["tg"] if tol["tg"] == tol["etg"] else f"{tol['tg']} (TG), {tol['etg']} (ETG)"
    paper_t, limit = s["task_time_s"]["paper"], s["wheel_tau_peak"]["limit"]
    lines = [
        "| figure | TG | ETG | ETG / TG | paper (TG, ETG) |",
        "|---|---|---|---|---|",
        f"| task time, s (stays below {below}) | {_fmt(s['task_time_s']['tg'])} "
        f"| {_fmt(s['task_time_s']['etg'])} | {_fmt(s['task_time_s']['etg_over_tg'])} "
        f"| {paper_t['tg']:.2f}, {paper_t['etg']:.2f} |",
        f"| first time within tolerance, s | {_fmt(s['task_time_first_reach_s']['tg'])} "
        f"| {_fmt(s['task_time_first_reach_s']['etg'])} | | |",
        f"| peak wheel torque τ_φ₁ / τ_φ₂, N·m (limit ±{limit:g}) | {_fmt(s['wheel_tau_peak']['tg'])} "
        f"| {_fmt(s['wheel_tau_peak']['etg'])} | | TG ≫ {limit:g}, ETG ≤ {limit:g} |",
        f"| largest excess over the limits, N·m | {_fmt(s['tau_limit_excess']['tg'])} "
        f"| {_fmt(s['tau_limit_excess']['etg'])} | | |",
        f"| u(0) / u_min | {_fmt(s['u_initial']['tg'])} / {_fmt(s['u_min']['tg'])} "
        f"| {_fmt(s['u_initial']['etg'])} / {_fmt(s['u_min']['etg'])} | | small u(0) |",
        f"| tip acceleration RMS X / Y / Z, m/s² | {_fmt(s['tip_accel_rms']['tg'])} "
        f"| {_fmt(s['tip_accel_rms']['etg'])} "
        f"| {_fmt(s['tip_accel_rms']['etg_over_tg'], '.2f')} | ETG lower |",
        f"| 10–20 Hz band RMS X / Y / Z, m/s² | {_fmt(s['tip_accel_band_10_20hz']['tg'], '.4f')} "
        f"| {_fmt(s['tip_accel_band_10_20hz']['etg'], '.4f')} "
        f"| {_fmt(s['tip_accel_band_10_20hz']['etg_over_tg'], '.3f')} | ETG lower (Y, Z) |",
    ]
    return "\n".join(lines)


# ---------------------------------------------------------------- elastic and welded

PLANT_COLUMNS = (
    ("tg", "TG elastic"),
    ("etg", "ETG elastic"),
    ("tg_rigid", "TG welded"),
    ("etg_rigid", "ETG welded"),
)

PLANT_KEYS = (
    "status",
    "task_time_s",
    "task_time_first_reach_s",
    "max_error_after_first_reach_m",
    "task_time_true_tip_s",
    "final_position_error_m",
    "final_position_error_true_tip_m",
    "tip_deflection_static_m",
    "residual_tip_deflection_rms_m",
    "tau_limit_excess",
    "u_initial",
    "tip_accel_rms",
    "tip_accel_band_10_20hz",
)


def summarise_plants(metrics: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """Every run's figures of :data:`PLANT_KEYS`, plus the wheel-torque peak and ETG/TG ratios per plant."""
    runs = {
        name: {k: m.get(k) for k in PLANT_KEYS} | {"wheel_tau_peak": m["tau_peak"][:2]}
        for name, m in metrics.items()
    }
    ratios = {}
    for plant, (tg, etg) in (("elastic", ("tg", "etg")), ("rigid", ("tg_rigid", "etg_rigid"))):
        if tg in metrics and etg in metrics:
            ratios[plant] = {
                k: _ratio(metrics[etg].get(k), metrics[tg].get(k))
                for k in ("task_time_s", "tip_accel_rms", "tip_accel_band_10_20hz")
            }
    return {"runs": runs, "etg_over_tg": ratios}


def plants_table(plants: Mapping[str, Any]) -> str:
    """The elastic/welded comparison as a Markdown table (in ``summary.md`` and docs/paper.md)."""
    cols = [(name, label) for name, label in PLANT_COLUMNS if name in plants["runs"]]
    runs = plants["runs"]

    def row(label: str, key: str, spec: str = ".3f", scale: float = 1.0) -> str:
        cells = []
        for name, _ in cols:
            v = runs[name].get(key)
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                v = v * scale
            cells.append(_fmt(v, spec) if key != "status" else str(v))
        return f"| {label} | " + " | ".join(cells) + " |"

    ratio = plants["etg_over_tg"]
    lines = [
        "| figure | " + " | ".join(label for _, label in cols) + " |",
        "|---" * (len(cols) + 1) + "|",
        row("run status", "status"),
        row("task time on k(q) (encoder side), s", "task_time_s"),
        row("first time within tolerance on k(q), s", "task_time_first_reach_s"),
        row("largest error on k(q) after that first entry, mm", "max_error_after_first_reach_m", ".2f", 1e3),
        row("task time on the true (link-side) tip, s", "task_time_true_tip_s"),
        row("final error on k(q), mm", "final_position_error_m", ".2f", 1e3),
        row("final error of the true tip, mm", "final_position_error_true_tip_m", ".2f", 1e3),
        row("gears' static sag at the tip after the task, mm", "tip_deflection_static_m", ".2f", 1e3),
        row(
            "residual tip vibration RMS over the next second, µm", "residual_tip_deflection_rms_m", ".1f", 1e6
        ),
        row("peak wheel torque τ_φ₁ / τ_φ₂, N·m", "wheel_tau_peak"),
        row("largest excess over the limits, N·m", "tau_limit_excess"),
        row("u(0)", "u_initial"),
        row("tip acceleration RMS X / Y / Z, m/s²", "tip_accel_rms"),
        row("10–20 Hz band RMS X / Y / Z, m/s²", "tip_accel_band_10_20hz", ".4f"),
    ]
    for plant, label in (("elastic", "elastic"), ("rigid", "welded")):
        if plant in ratio:
            r = ratio[plant]
            lines.append(
                f"| ETG / TG on the {label} plant: task time; 10–20 Hz band X / Y / Z "
                f"| {_fmt(r['task_time_s'])}; {_fmt(r['tip_accel_band_10_20hz'])} |" + " |" * (len(cols) - 1)
            )
    return "\n".join(lines)


def comparison_table(rows: Sequence[Mapping[str, str]]) -> str:
    """The paper-vs-measured rows as a Markdown table (in ``summary.md`` and docs/paper.md)."""
    head = ["| the paper (Section 5.3) | paper | measured here | verdict |", "|---|---|---|---|"]
    return "\n".join(
        head + [f"| {r['claim']} | {r['paper']} | {r['measured']} | {r['verdict']} |" for r in rows]
    )


def summary_markdown(summary: Mapping[str, Any]) -> str:
    """``summary.md``: the main table, then (when run) the elastic/welded and the paper-vs-measured tables."""
    parts = [summary_table(dict(summary))]
    if "plants" in summary:
        parts += [
            "**Elastic and welded** (`plant: {rigid_arm: true}` welds the gears):",
            plants_table(summary["plants"]),
        ]
    if "paper_comparison" in summary:
        parts += ["**Against the paper:**", comparison_table(summary["paper_comparison"])]
    return "\n\n".join(parts) + "\n"
