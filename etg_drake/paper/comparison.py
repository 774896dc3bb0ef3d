"""The paper against the runs: what Section 5.3 reports beside what the runs show, with a verdict each.

:func:`paper_comparison` decides every verdict ("reproduced", "differs, because …", "not comparable,
because …") from the measured figures (``metrics.json`` and :mod:`~etg_drake.metrics.claims`);
the rule is in each row's text.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from etg_drake.metrics import (
    DEFAULT_TOLERANCE_M,
    EARLY_PHASE_S,
    band_ratios,
    early_late_rms,
    path_gap,
    signal,
    spectrum_peaks,
    u_rate_by_headroom,
)
from etg_drake.paper.tables import PAPER_TASK_TIME_S, PAPER_TAU_LIMIT, _fmt, _ratio
from etg_drake.params import RobotParams

PAPER_TIME_BAND = 0.02
"""A task time within ±2 % of the paper's counts as reproduced."""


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
