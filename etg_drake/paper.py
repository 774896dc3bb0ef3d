"""The paper's experiment (Sections 5.2–5.3) end to end: TG and ETG on the elastic youBot and welded.

:func:`run_paper` runs both generators on the scenario of Section 5.2, on the
elastic plant and on the same plant with every compliant element welded
(``plant.rigid_arm``: the controller's own model), writes each run's
``metrics.json`` and ``log.npz``, a ``summary.json``/``summary.md`` with the
main table, the elastic/welded table and the paper-vs-measured table, the PNG
figures that correspond to the paper's Figs. 5–9, and ``replay.html``, a
self-contained Meshcat recording of both elastic runs.  :func:`run_variants`
runs the readings of the paper that matter (wheel radius, u(0)) and tabulates them.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from etg_drake.analysis import DEFAULT_TOLERANCE_M, band_rms, rms
from etg_drake.metrics import signal, tip_positions
from etg_drake.params import RobotParams
from etg_drake.plant.params import PlantParams
from etg_drake.scenario import Scenario, experiment_controller, paper_scenario
from etg_drake.simulate import RunOutcome, StopRequest, run, terminal_progress, write_outputs

PAPER_TASK_TIME_S: dict[str, float] = {"tg": 7.13, "etg": 7.34}
PAPER_TAU_LIMIT = 0.2
PAPER_FIGURES: dict[str, Any] = {"task_time_s": PAPER_TASK_TIME_S, "tau_limit": PAPER_TAU_LIMIT}
"""What the paper reports for the simulated task (Section 5.3)."""

ETG_OFFSET_Y = -1.2
"""In the replay the ETG robot is drawn this far (m, world y) beside the TG robot."""

RUNS = ("tg", "etg", "tg_rigid", "etg_rigid")
"""The runs of :func:`run_paper`: both generators on the elastic plant, then on the welded one."""

PAPER_TIME_BAND = 0.02
"""A task time within ±2 % of the paper's counts as reproduced."""


def paper_scenarios(rigid: bool = True) -> dict[str, Scenario]:
    """The runs of the experiment: ``tg``, ``etg`` on the elastic plant and, with ``rigid``,
    ``tg_rigid``, ``etg_rigid`` on it with every compliant element welded (``rigid_arm``)."""
    scenarios = {"tg": paper_scenario("tg"), "etg": paper_scenario("etg")}
    if rigid:
        welded = PlantParams(rigid_arm=True)
        scenarios["tg_rigid"] = paper_scenario("tg", plant=welded)
        scenarios["etg_rigid"] = paper_scenario("etg", plant=welded)
    return scenarios


@dataclasses.dataclass
class PaperResult:
    outcomes: dict[str, RunOutcome]
    metrics: dict[str, dict[str, Any]]
    summary: dict[str, Any]
    files: list[Path]
    status: str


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
    """The summary as a Markdown table (printed by the CLI and shown in the README)."""
    s = summary
    lines = [
        "| figure | TG | ETG | ETG / TG | paper (TG, ETG) |",
        "|---|---|---|---|---|",
        f"| task time, s (stays below {_fmt(3.7, '.1f')} mm) | {_fmt(s['task_time_s']['tg'])} "
        f"| {_fmt(s['task_time_s']['etg'])} | {_fmt(s['task_time_s']['etg_over_tg'])} | 7.13, 7.34 |",
        f"| first time within tolerance, s | {_fmt(s['task_time_first_reach_s']['tg'])} "
        f"| {_fmt(s['task_time_first_reach_s']['etg'])} | | |",
        f"| peak wheel torque τ_φ₁ / τ_φ₂, N·m (limit ±0.2) | {_fmt(s['wheel_tau_peak']['tg'])} "
        f"| {_fmt(s['wheel_tau_peak']['etg'])} | | TG ≫ 0.2, ETG ≤ 0.2 |",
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
    """The elastic/welded comparison as a Markdown table (in ``summary.md`` and the README)."""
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


# ---------------------------------------------------------------- against the paper

CLAIM_BANDS_HZ = ((1.0, 10.0), (10.0, 20.0), (20.0, 50.0))
"""The frequency bands in which "lower over the whole range" (Fig. 9b) is checked."""

EARLY_PHASE_S = 4.0
"""The TG's "first stage of the movement" (about 4 s, Section 5.3)."""


def _tip_accel(log: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    from etg_drake.plots import tip_acceleration

    return tip_acceleration(log)


def early_late_rms(log: Mapping[str, Any], t_split: float, t_end: float) -> tuple[float, float]:
    """RMS of the gravity-removed tip acceleration's magnitude over [0, t_split) and [t_split, t_end]."""
    t, a = _tip_accel(log)
    mag = np.linalg.norm(a, axis=1)
    early, late = mag[t < t_split], mag[(t >= t_split) & (t <= t_end)]
    return float(rms(early)), float(rms(late)) if late.size else float("nan")


def band_ratios(log_tg: Mapping[str, Any], log_etg: Mapping[str, Any]) -> dict[str, list[float]]:
    """ETG/TG band RMS of the tip acceleration per band of :data:`CLAIM_BANDS_HZ`, per axis X, Y, Z."""
    (t1, a1), (t2, a2) = _tip_accel(log_tg), _tip_accel(log_etg)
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
    from etg_drake.analysis import amplitude_spectrum

    t, a = _tip_accel(log)
    freqs, amp = amplitude_spectrum(t, a, pad_s=float(t[-1] - t[0]))
    inside = (freqs >= f_lo) & (freqs <= f_hi)
    return [float(freqs[inside][np.argmax(amp[inside, i])]) for i in range(3)]


def u_rate_by_headroom(log: Mapping[str, Any]) -> tuple[float, float]:
    """Mean u̇ while u < 1 with the wheel torques far from the safety margins (headroom > 50 %) and
    near them (headroom < 10 %), 1/s; headroom = 1 − max |τ_φ| / margin (Eq. 19's margin)."""
    from etg_drake.analysis import safety_margins
    from etg_drake.metrics import limited_controls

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


def _pct(x: float) -> str:
    return f"{100.0 * x:+.1f} %"


def _num(x: Any) -> float:
    return float(x) if isinstance(x, (int, float)) else math.nan


def _within(x: Any, ref: float, band: float) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x) and abs(x / ref - 1.0) <= band


def paper_comparison(
    logs: Mapping[str, Mapping[str, Any]],
    metrics: Mapping[str, Mapping[str, Any]],
    robot: RobotParams,
    ideal_tg_time_s: float,
) -> list[dict[str, str]]:
    """What Section 5.3 reports beside what the runs show, each with a verdict.

    A verdict is "reproduced", "differs, because …" or "not comparable, because …"; each one is
    decided here from the measured figures (the rule is in the row's text), not written by hand.
    """
    tg, etg = metrics["tg"], metrics["etg"]
    tgr, etgr = metrics.get("tg_rigid", {}), metrics.get("etg_rigid", {})
    paper_t, limit = PAPER_TASK_TIME_S, PAPER_TAU_LIMIT
    tol_mm = 1e3 * float(tg.get("tolerance_m", DEFAULT_TOLERANCE_M))
    rows: list[dict[str, str]] = []

    def add(claim: str, paper: str, measured: str, verdict: str) -> None:
        rows.append({"claim": claim, "paper": paper, "measured": measured, "verdict": verdict})

    # Task times (the paper's are "simulations based on the robot model": our welded plant).
    t_tg, t_tgr = _num(tg["task_time_s"]), _num(tgr.get("task_time_s"))
    measured = f"{_fmt(t_tgr)} s welded, {_fmt(t_tg)} s elastic, {ideal_tg_time_s:.3f} s ideal model"
    if _within(t_tgr, paper_t["tg"], PAPER_TIME_BAND):
        verdict = (
            f"reproduced ({_pct(t_tgr / paper_t['tg'] - 1)} welded), by construction: the {tol_mm:.1f} mm "
            f"tolerance was chosen so that the ideal model's TG (`etg-drake ideal`) takes 7.13 s"
        )
    else:
        verdict = (
            f"differs, because the plant is not the ideal model on which the {tol_mm:.1f} mm tolerance was "
            f"fitted to 7.13 s ({_pct(t_tgr / paper_t['tg'] - 1)} welded)"
        )
    add("TG task time", f"{paper_t['tg']:.2f} s", measured, verdict)

    t_etg, t_etgr = _num(etg["task_time_s"]), _num(etgr.get("task_time_s"))
    first_r = _num(etgr.get("task_time_first_reach_s"))
    out_r = _num(etgr.get("max_error_after_first_reach_m"))
    measured = f"{_fmt(t_etgr)} s welded (first entry {_fmt(first_r)} s), {_fmt(t_etg)} s elastic"
    ratio_r = _ratio(t_etgr, t_tgr)
    if _within(t_etgr, paper_t["etg"], PAPER_TIME_BAND):
        verdict = f"reproduced ({_pct(t_etgr / paper_t['etg'] - 1)} welded)"
    else:
        verdict = (
            f"differs, because our u(t) gives a slower ETG ({_pct(t_etgr / paper_t['etg'] - 1)} welded; "
            f"ETG / TG {_fmt(ratio_r)} against the paper's {paper_t['etg'] / paper_t['tg']:.3f}), and the "
            f"time rule matters: the tip first enters the {tol_mm:.1f} mm ball at {_fmt(first_r)} s, leaves "
            f"it (up to {1e3 * out_r:.1f} mm) and stays from {_fmt(t_etgr)} s; the paper gives neither its "
            "rule nor the inertias that set u(t) (docs/paper-notes.md)"
        )
    add("ETG task time", f"{paper_t['etg']:.2f} s", measured, verdict)

    ratio_e = _ratio(t_etg, t_tg)
    paper_ratio = paper_t["etg"] / paper_t["tg"]
    similar = all(r is not None and 1.0 <= r <= 1.10 for r in (ratio_r, ratio_e))
    add(
        "ETG completes the task in a similar time (ETG / TG)",
        f"{paper_ratio:.3f}",
        f"{_fmt(ratio_r)} welded, {_fmt(ratio_e)} elastic",
        "reproduced (ETG 0–10 % slower on both plants)"
        if similar
        else "differs, because the ETG is not 0–10 % slower than the TG on both plants",
    )

    tau0_tg = float(np.max(np.abs(signal(logs["tg"], "tau", 6)[1][0, :2])))
    add(
        "Fig. 5a: the TG's initial wheel controls are large",
        f"far beyond ±{limit} N·m",
        f"peak wheel τ(0) = {tau0_tg:.3f} N·m = {tau0_tg / limit:.1f}× the limit",
        "reproduced" if tau0_tg > 2 * limit else "differs, because the TG's τ(0) is within 2× the limit",
    )

    excess = [float(m["tau_limit_excess"]) for m in (etg, etgr) if m]
    add(
        "Figs. 5b, 7: the ETG keeps the wheel controls inside their limits",
        f"τ_φ within ±{limit} N·m",
        f"peak {_fmt(max(etg['tau_peak'][:2]))} N·m, excess {_fmt(max(excess))} N·m (both plants)",
        "reproduced" if max(excess) == 0.0 else "differs, because the ETG's wheel torques exceed the limits",
    )

    u0 = etg["u_initial"]
    add(
        "Fig. 7: a small initial u(0)",
        "small (no value)",
        f"u(0) = {_fmt(u0)}",
        "reproduced (the paper gives no value)" if u0 < 0.5 else "differs, because u(0) ≥ 0.5",
    )

    far, near = u_rate_by_headroom(logs["etg"])
    add(
        "Fig. 7: u(t) grows faster when τ is far from the safety zone and slower near it",
        "qualitative",
        f"mean u̇ {far:.3f} 1/s with > 50 % headroom, {near:.3f} 1/s with < 10 %",
        "reproduced"
        if far > near
        else (
            "not comparable, because one of the two headroom classes is empty"
            if math.isnan(far + near)
            else "differs, because far from the margins u follows Eq. (21), u̇ = (1 − u)/ρ, slow while "
            "ρ (Eq. 22) is near ρ_max (the tip far from the target), and on the margin u is the boundary "
            "value, which rises as fast as the torques allow"
        ),
    )

    gap, length = path_gap(logs["tg"], logs["etg"], robot)
    add(
        "Fig. 6: both robots move alike",
        "similar paths",
        f"tip paths at most {100 * gap:.1f} cm apart ({100 * gap / length:.1f} % of the {length:.2f} m path)",
        "reproduced"
        if gap < 0.05 * length
        else "differs, because the tip paths are more than 5 % of their length apart",
    )

    early, late = early_late_rms(logs["tg"], EARLY_PHASE_S, t_tg if math.isfinite(t_tg) else math.inf)
    add(
        f"Fig. 8a: the TG's vibrations are large in the first stage (about {EARLY_PHASE_S:.0f} s), "
        "small after",
        "qualitative",
        f"TG tip acceleration RMS {early:.3f} m/s² before {EARLY_PHASE_S:.0f} s, {late:.3f} m/s² from then "
        f"to the task time ({early / late:.1f}×)",
        "reproduced" if early > 2 * late else "differs, because the early RMS is not twice the late one",
    )

    peak_ratio = np.asarray(etg["tip_accel_peak"]) / np.asarray(tg["tip_accel_peak"])
    e_early, e_late = early_late_rms(logs["etg"], EARLY_PHASE_S, t_etg if math.isfinite(t_etg) else math.inf)
    smaller, even = bool(np.all(peak_ratio < 1.0)), e_early / e_late < early / late
    add(
        "Fig. 8b: the ETG's accelerations are smaller and spread evenly over the motion",
        "qualitative",
        f"peak ETG / TG X / Y / Z {_fmt(peak_ratio.tolist(), '.2f')}; "
        f"early / late RMS {e_early / e_late:.1f}× "
        f"(TG {early / late:.1f}×)",
        "reproduced"
        if smaller and even
        else "differs, because "
        + ("a peak is not smaller" if not smaller else "the ETG's early/late ratio is not below the TG's"),
    )

    band_tg = tg["tip_accel_band_10_20hz"]
    dominant = band_tg[1] > band_tg[0] and band_tg[2] > band_tg[0]
    welded_x = _ratio(band_tg[0], tgr.get("tip_accel_band_10_20hz", [None])[0]) if tgr else None
    add(
        "Fig. 9: the dominant vibrations are in Y and Z, in 10–20 Hz",
        "Y, Z",
        f"TG 10–20 Hz band X / Y / Z {_fmt(band_tg, '.4f')} m/s²; "
        f"elastic / welded on X {_fmt(welded_x, '.2f')}",
        "reproduced"
        if dominant
        else (
            "differs, because on X the band holds the rigid-body start, not vibration "
            f"(welding the gears leaves it at {_fmt(welded_x, '.2f')}×); Y is the largest"
            if band_tg[1] > band_tg[0]
            else "differs, because X's band is the largest"
        ),
    )

    ratios = band_ratios(logs["tg"], logs["etg"])
    worst = max((r, b, "XYZ"[i]) for b, rs in ratios.items() for i, r in enumerate(rs))
    add(
        "Fig. 9b: the ETG lowers the vibration over the whole frequency range on X, Y, Z",
        "all lower",
        "ETG / TG band RMS " + "; ".join(f"{b} {_fmt(rs, '.2f')}" for b, rs in ratios.items()),
        "reproduced"
        if worst[0] < 1.0
        else f"differs, because {worst[2]} in {worst[1]} is not lower ({worst[0]:.2f})",
    )

    band_ratio = _ratio(etg["tip_accel_band_10_20hz"], band_tg)
    add(
        "Fig. 9b: the 10–20 Hz band is significantly damped in Y and Z",
        "qualitative",
        f"ETG / TG 10–20 Hz band Y {band_ratio[1]:.3f}, Z {band_ratio[2]:.3f}",
        "reproduced" if max(band_ratio[1:]) < 0.5 else "differs, because a Y or Z ratio is not below 0.5",
    )

    peaks = spectrum_peaks(logs["tg"], 5.0, 50.0)
    add(
        "Figs. 8–9: the measured amplitudes and spectra of the real youBot",
        "plots only",
        f"simulated elastic gears: the TG's largest 5–50 Hz spectral peak X / Y / Z at "
        f"{_fmt(peaks, '.1f')} Hz",
        "not comparable, because the paper measures the real robot (backlash, Mecanum rollers: neither "
        "modelled here) and prints no values",
    )
    return rows


def comparison_table(rows: Sequence[Mapping[str, str]]) -> str:
    """The paper-vs-measured rows as a Markdown table (in ``summary.md`` and the README)."""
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


# ---------------------------------------------------------------- replay


def write_replay(outcomes: dict[str, RunOutcome], path: Path, meshcat: Any | None = None) -> Path:
    """``replay.html``: both runs animated in one self-contained Meshcat page.

    The runs are replayed from their logs into one plant holding two robots
    (the ETG one :data:`ETG_OFFSET_Y` m beside), with the targets and the
    end-effector paths drawn; the recording is Meshcat's own
    (``StartRecording`` / ``PublishRecording``) and ``StaticHtml()`` makes the
    page viewable offline.
    """
    from pydrake.geometry import Meshcat, Rgba, Sphere
    from pydrake.math import RigidTransform
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder

    from etg_drake.io import write_text_atomic
    from etg_drake.model import end_effector_position
    from etg_drake.plant.meshcat import add_meshcat_visualizer
    from etg_drake.plant.sdf import render_sdf
    from etg_drake.plant.youbot import add_ground
    from etg_drake.replay import look_at, record_logged_runs

    meshcat = meshcat if meshcat is not None else Meshcat()
    meshcat.Delete()
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    names = list(outcomes)
    first = outcomes[names[0]].built.scenario
    models = {}
    for name in names:
        sc = outcomes[name].built.scenario
        parser = Parser(plant, model_name_prefix=name)
        models[name] = parser.AddModelsFromString(render_sdf(sc.robot, sc.plant), "sdf")[0]
    add_ground(plant, first.plant)
    plant.Finalize()
    visualizer = add_meshcat_visualizer(builder, scene_graph, meshcat)
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    offsets = {n: (0.0 if i == 0 else ETG_OFFSET_Y) for i, n in enumerate(names)}
    record_logged_runs(
        visualizer, ctx, plant, models,
        {n: o.log for n, o in outcomes.items()},
        {n: o.built.youbot.state_map for n, o in outcomes.items()},
        offsets,
    )  # fmt: skip
    colours = {"tg": Rgba(0.85, 0.15, 0.1, 1.0), "etg": Rgba(0.1, 0.45, 0.9, 1.0)}
    for n in names:
        sc = outcomes[n].built.scenario
        off = np.array([0.0, offsets[n], 0.0])
        tips = np.array([end_effector_position(q, sc.robot) for q in outcomes[n].log["q"][::20]]) + off
        colour = colours.get(n, Rgba(0.2, 0.7, 0.2, 1.0))
        meshcat.SetLine(f"paths/{n}", tips.T, 3.0, colour)
        meshcat.SetObject(f"targets/{n}", Sphere(0.025), colour)
        meshcat.SetTransform(f"targets/{n}", RigidTransform(sc.target_array + off))
    # a camera behind and to the right of the start, looking over both robots at their targets
    look_at(meshcat, [-0.6, -2.6, 1.6], [1.1, -0.3, 0.2])
    return write_text_atomic(path, meshcat.StaticHtml())


# ---------------------------------------------------------------- the experiment


def run_paper(
    out_dir: Path,
    *,
    meshcat: Any | None = None,
    stop: StopRequest | None = None,
    show_progress: bool = True,
    scenarios: dict[str, Scenario] | None = None,
    figures: bool = True,
    replay: bool = True,
    realtime_rate: float = 0.0,
    rigid: bool = True,
) -> PaperResult:
    """Run TG and ETG on the paper's scenario (elastic, then welded with ``rigid``) and write
    everything into ``out_dir`` (``tg/``, ``etg/``, ``tg_rigid/``, ``etg_rigid/``, summary, figures).

    With ``meshcat`` the runs are shown live (paced at ``realtime_rate``, see
    :func:`etg_drake.simulate.run`) and the replay of both robots is then
    published to that Meshcat.
    """
    from etg_drake.io import write_json_atomic, write_text_atomic

    out_dir.mkdir(parents=True, exist_ok=True)
    stop = stop or StopRequest()
    scenarios = scenarios or paper_scenarios(rigid)
    outcomes: dict[str, RunOutcome] = {}
    metrics: dict[str, dict[str, Any]] = {}
    files: list[Path] = []
    wall0 = time.perf_counter()
    for name, sc in scenarios.items():
        if stop.requested:
            break
        progress = terminal_progress(f"{name:>3}") if show_progress else None
        outcome = run(sc, meshcat=meshcat, stop=stop, progress=progress, realtime_rate=realtime_rate)
        outcomes[name] = outcome
        metrics[name] = write_outputs(outcome, out_dir / name)
        files += [out_dir / name / "metrics.json", out_dir / name / "log.npz"]
    status = "ok"
    if stop.requested or any(o.status == "interrupted" for o in outcomes.values()):
        status = "interrupted"
    elif any(m["status"] != "ok" for m in metrics.values()):
        status = "failed"
    summary: dict[str, Any] = {"status": status}
    if {"tg", "etg"} <= set(metrics) and status != "interrupted":
        summary.update(summarise(metrics))
        if {"tg_rigid", "etg_rigid"} <= set(metrics):
            from etg_drake.ideal_report import run_ideal_report

            ideal = run_ideal_report(scenarios["tg"].robot, scenarios["tg"].controller)
            summary["plants"] = summarise_plants(metrics)
            logs = {name: o.log for name, o in outcomes.items()}
            summary["paper_comparison"] = paper_comparison(
                logs, metrics, scenarios["etg"].robot, ideal.task_time_s
            )
        if figures:
            from etg_drake.plots import write_paper_figures

            files += write_paper_figures(
                outcomes["tg"].log, outcomes["etg"].log, scenarios["etg"].robot, out_dir
            )
        if replay:
            pair = {name: outcomes[name] for name in ("tg", "etg")}
            files.append(write_replay(pair, out_dir / "replay.html", meshcat))
        files.append(write_text_atomic(out_dir / "summary.md", summary_markdown(summary)))
    summary["wall_time_s"] = time.perf_counter() - wall0
    files.append(write_json_atomic(out_dir / "summary.json", summary))
    return PaperResult(outcomes, metrics, summary, files, status)


# ---------------------------------------------------------------- variants


@dataclasses.dataclass
class Variant:
    name: str
    wheel_radius: float
    u_initial: str
    u0: float = 0.05


VARIANTS: Sequence[Variant] = (
    Variant("r = 0.05, u(0) largest feasible (default)", 0.05, "largest_feasible"),
    Variant("r = 0.05, u(0) = 0.05 ramping", 0.05, "fixed"),
    Variant("r = 0.005 (as printed), u(0) largest feasible", 0.005, "largest_feasible"),
    Variant("r = 0.005 (as printed), u(0) = 0.05 ramping", 0.005, "fixed"),
)


def run_variants(
    out_dir: Path,
    *,
    stop: StopRequest | None = None,
    progress: Callable[[str], None] | None = None,
) -> list[dict[str, Any]]:
    """The readings of the paper that change its numbers, each as a TG/ETG pair; one row each."""
    from etg_drake.io import write_json_atomic

    stop = stop or StopRequest()
    rows: list[dict[str, Any]] = []
    tg_cache: dict[float, dict[str, Any]] = {}
    for k, v in enumerate(VARIANTS):
        if stop.requested:
            break
        robot = RobotParams(r=v.wheel_radius)
        ctrl = dataclasses.replace(experiment_controller(), u_initial=v.u_initial, u0=v.u0)
        if progress:
            progress(v.name)
        if v.wheel_radius not in tg_cache:
            tg = run(paper_scenario("tg", robot=robot), stop=stop)
            tg_cache[v.wheel_radius] = write_outputs(tg, out_dir / f"variant{k}" / "tg")
        etg = run(paper_scenario("etg", robot=robot, controller=ctrl), stop=stop)
        m_etg = write_outputs(etg, out_dir / f"variant{k}" / "etg")
        m_tg = tg_cache[v.wheel_radius]
        rows.append(
            {
                "variant": v.name,
                "tg_task_time_s": m_tg["task_time_s"],
                "etg_task_time_s": m_etg["task_time_s"],
                "etg_first_reach_s": m_etg.get("task_time_first_reach_s"),
                "u_initial": m_etg["u_initial"],
                "u_min": m_etg["u_min"],
                "tg_wheel_tau_peak": max(m_tg["tau_peak"][:2]),
                "etg_wheel_tau_peak": max(m_etg["tau_peak"][:2]),
                "band_ratio_yz": _ratio(m_etg["tip_accel_band_10_20hz"], m_tg["tip_accel_band_10_20hz"])[1:],
                "rms_ratio_yz": _ratio(m_etg["tip_accel_rms"], m_tg["tip_accel_rms"])[1:],
                "status": [m_tg["status"], m_etg["status"]],
            }
        )
    write_json_atomic(out_dir / "variants.json", rows)
    return rows


def variants_table(rows: list[dict[str, Any]]) -> str:
    head = [
        "| reading | TG time, s | ETG time, s (first reach) | u(0) / u_min | peak wheel τ TG / ETG, N·m "
        "| ETG/TG 10–20 Hz Y, Z | ETG/TG RMS Y, Z |",
        "|---|---|---|---|---|---|---|",
    ]
    body = [
        f"| {r['variant']} | {_fmt(r['tg_task_time_s'])} | {_fmt(r['etg_task_time_s'])} "
        f"({_fmt(r['etg_first_reach_s'])}) | {_fmt(r['u_initial'])} / {_fmt(r['u_min'])} "
        f"| {_fmt(r['tg_wheel_tau_peak'])} / {_fmt(r['etg_wheel_tau_peak'])} "
        f"| {_fmt(r['band_ratio_yz'], '.3f')} | {_fmt(r['rms_ratio_yz'], '.3f')} |"
        for r in rows
    ]
    return "\n".join(head + body)
