"""The paper against the runs: what Section 5.3 reports beside what the runs show, with a verdict each.

:func:`measured_claims` measures, on the logs, the figures the claims need beyond ``metrics.json``
(:mod:`~etg_drake.metrics.claims`); :func:`comparison_rows` decides every verdict ("reproduced",
"differs, because …", "not comparable, because …") from those figures and ``metrics.json``, and
builds each "because" from them too: every direction, sign, event and comparison it states is
chosen by the figure it quotes.  :func:`paper_comparison` does both.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from etg_drake.metrics import (
    DEFAULT_TOLERANCE_M,
    EARLY_PHASE_S,
    HEADROOM_FAR,
    HEADROOM_NEAR,
    band_ratios,
    early_late_rms,
    path_gap,
    signal,
    spectrum_peaks,
    u_recovery_by_headroom,
)
from etg_drake.paper.tables import PAPER_TASK_TIME_S, PAPER_TAU_LIMIT, _fmt, _ratio, tolerance_text
from etg_drake.params import ControllerParams, RobotParams

PAPER_TIME_BAND = 0.02
"""A welded run's task time within ±2 % of the paper's counts as reproduced (docs/analysis.md: why 2 %)."""

UNCHANGED_BAND = 0.05
"""Welding the gears "leaves" a band RMS when it changes it by at most this fraction (the ±5 % to which
the README's RMS figures are held); it "drops" or "raises" it otherwise."""

GEAR_VIBRATION_DROP = 2.0
"""A band is "the gears' vibration" when welding the gears at least halves it (as "significantly
damped" is read: at least halved)."""

EQ21_FOLLOWED = 0.1
"""u "follows Eq. (21)" in a class of samples when its mean u̇ is within 10 % of Eq. (21)'s (1 − u)/ρ."""

AXES = "XYZ"

Row = tuple[str, str, str, str]
"""A row of :func:`comparison_rows`: (claim, the paper's figure, the figure measured here, verdict)."""


def _pct(x: float) -> str:
    return f"{100.0 * x:+.1f} %"


def _num(x: Any) -> float:
    return float(x) if isinstance(x, (int, float)) else math.nan


def _within(x: float, ref: float, band: float) -> bool:
    return math.isfinite(x) and abs(x / ref - 1.0) <= band


def _reproduced_in_band(welded_s: float, paper_s: float) -> str:
    """The time verdict with the deviation beside the band, so that the reader sees how close it is."""
    return f"reproduced within the ±{100 * PAPER_TIME_BAND:g} % band ({_pct(welded_s / paper_s - 1)} welded)"


def _pick(x: float, ref: float, above: str, below: str) -> str:
    """``above`` when x > ref, else ``below``: the word a comparison of two figures calls for."""
    return above if x > ref else below


def _and(words: Sequence[str]) -> str:
    return ", ".join(words[:-1]) + " and " + words[-1] if len(words) > 1 else "".join(words)


def _welding_changes(elastic_over_welded: float) -> str:
    """What welding the gears does to a band RMS, from the elastic / welded ratio."""
    r = elastic_over_welded
    if abs(r - 1.0) <= UNCHANGED_BAND:
        return f"leaves it at {r:.2f}×"
    return f"drops it {r:.2f}×" if r > 1.0 else f"raises it {1.0 / r:.2f}×"


def measured_claims(
    logs: Mapping[str, Mapping[str, Any]],
    metrics: Mapping[str, Mapping[str, Any]],
    robot: RobotParams,
    controller: ControllerParams,
) -> dict[str, Any]:
    """The figures the verdicts read beyond ``metrics.json``, measured on the elastic runs' logs
    (``controller``: the ETG's, whose ρ range Eq. 22 needs)."""
    t_tg, t_etg = _num(metrics["tg"]["task_time_s"]), _num(metrics["etg"]["task_time_s"])
    gap, length = path_gap(logs["tg"], logs["etg"], robot)
    return {
        "tg_wheel_tau0": float(np.max(np.abs(signal(logs["tg"], "tau", 6)[1][0, :2]))),
        "u_by_headroom": u_recovery_by_headroom(logs["etg"], robot, controller),
        "path_gap_m": gap,
        "path_length_m": length,
        "early_late_rms": {
            name: list(early_late_rms(logs[name], EARLY_PHASE_S, t if math.isfinite(t) else math.inf))
            for name, t in (("tg", t_tg), ("etg", t_etg))
        },
        "band_ratios": band_ratios(logs["tg"], logs["etg"]),
        "tg_spectrum_peaks_hz": spectrum_peaks(logs["tg"], 5.0, 50.0),
    }


def paper_comparison(
    logs: Mapping[str, Mapping[str, Any]],
    metrics: Mapping[str, Mapping[str, Any]],
    robot: RobotParams,
    ideal_tg_time_s: float,
    controller: ControllerParams,
) -> list[dict[str, str]]:
    """What Section 5.3 reports beside what the runs show, each with a verdict
    (:func:`comparison_rows` of :func:`measured_claims`)."""
    return comparison_rows(metrics, measured_claims(logs, metrics, robot, controller), ideal_tg_time_s)


def comparison_rows(
    metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal_tg_time_s: float
) -> list[dict[str, str]]:
    """The rows of :func:`paper_comparison` from ``metrics.json`` of the four runs (``tg``, ``etg``,
    ``tg_rigid``, ``etg_rigid``), the :func:`measured_claims` and the ideal model's TG time.

    A verdict is "reproduced", "differs, because …" or "not comparable, because …"; the rule for
    each is in docs/analysis.md, and every clause of a "because" is chosen by the figure it states.
    """
    keys = ("claim", "paper", "measured", "verdict")
    return [dict(zip(keys, row(metrics, claims, ideal_tg_time_s), strict=True)) for row in _ROWS]


def _tolerance(metrics: Mapping[str, Mapping[str, Any]]) -> tuple[float, str]:
    tol = float(metrics["tg"].get("tolerance_m", DEFAULT_TOLERANCE_M))
    return tol, tolerance_text(tol)


def _tg_time(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    # the paper's times are "simulations based on the robot model": our welded plant
    tol, tol_mm = _tolerance(metrics)
    paper = PAPER_TASK_TIME_S["tg"]
    t_tg, t_tgr = _num(metrics["tg"]["task_time_s"]), _num(metrics.get("tg_rigid", {}).get("task_time_s"))
    measured = f"{_fmt(t_tgr)} s welded, {_fmt(t_tg)} s elastic, {ideal:.3f} s ideal model"
    ideal_is_paper = round(ideal, 2) == paper  # the paper prints two decimals
    fitted = tol == DEFAULT_TOLERANCE_M  # the tolerance fitted to the paper's TG time (paper-notes 11)
    if not math.isfinite(t_tgr):
        verdict = f"differs, because the welded TG's tip does not stay within the {tol_mm} ball"
    elif _within(t_tgr, paper, PAPER_TIME_BAND):
        verdict = _reproduced_in_band(t_tgr, paper)
        if ideal_is_paper:
            how = "was chosen so that the ideal model's TG" if fitted else "makes the ideal model's TG"
            verb = "takes" if fitted else "take"
            verdict += f", by construction: the {tol_mm} tolerance {how} (`etg-drake ideal`) {verb} {paper} s"
        else:
            verdict += f"; the ideal model's TG takes {ideal:.3f} s with the {tol_mm} tolerance"
    elif ideal_is_paper:
        how = "was fitted to" if fitted else "gives"
        verdict = (
            f"differs, because the plant is not the ideal model, on which the {tol_mm} tolerance {how} "
            f"{paper} s: the welded TG is {_pick(t_tgr, paper, 'slower', 'faster')} "
            f"({_pct(t_tgr / paper - 1)})"
        )
    else:
        verdict = (
            f"differs, because with the {tol_mm} tolerance already the ideal model's TG takes {ideal:.3f} s "
            f"({_pct(ideal / paper - 1)}), {_pick(ideal, paper, 'slower', 'faster')} than the paper's"
        )
    return "TG task time", f"{paper:.2f} s", measured, verdict


def _etg_time(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    _, tol_mm = _tolerance(metrics)
    paper, paper_ratio = PAPER_TASK_TIME_S["etg"], PAPER_TASK_TIME_S["etg"] / PAPER_TASK_TIME_S["tg"]
    etgr = metrics.get("etg_rigid", {})
    t_etg, t_etgr = _num(metrics["etg"]["task_time_s"]), _num(etgr.get("task_time_s"))
    t_tgr = _num(metrics.get("tg_rigid", {}).get("task_time_s"))
    first, out = _num(etgr.get("task_time_first_reach_s")), _num(etgr.get("max_error_after_first_reach_m"))
    measured = f"{_fmt(t_etgr)} s welded (first entry {_fmt(first)} s), {_fmt(t_etg)} s elastic"
    if not math.isfinite(t_etgr):
        verdict = f"differs, because the welded ETG's tip does not stay within the {tol_mm} ball"
    elif _within(t_etgr, paper, PAPER_TIME_BAND):
        verdict = _reproduced_in_band(t_etgr, paper)
    else:
        ratio = t_etgr / t_tgr
        pace = _pick(t_etgr, paper, "slower", "faster")
        side = _pick(ratio, paper_ratio, "above", "below")
        compared = f"ETG / TG {ratio:.3f}, {side} the paper's {paper_ratio:.3f}"
        off = f"{_pct(t_etgr / paper - 1)} welded"
        if not math.isfinite(ratio):  # no welded TG time: nothing to split the difference by
            verdict = f"differs, because our ETG is {pace} than the paper's ({off})"
        elif pace == _pick(ratio, paper_ratio, "slower", "faster"):  # the ETG's own part goes the same way
            verdict = f"differs, because our u(t) gives a {pace} ETG ({off}; {compared})"
        else:  # the TG is off the same way and more: the plant's part, not u(t)'s
            verdict = (
                f"differs, because our welded TG is already {pace} than the paper's "
                f"({_pct(t_tgr / PAPER_TASK_TIME_S['tg'] - 1)}; the ETG {off}; {compared})"
            )
        if t_etgr > first:  # the tip left the ball after its first entry
            verdict += (
                f", and the time rule matters: the tip first enters the {tol_mm} ball at {_fmt(first)} s, "
                f"leaves it (up to {1e3 * out:.1f} mm) and stays from {_fmt(t_etgr)} s; the paper gives "
                "neither its rule nor the inertias that set u(t) (docs/paper-notes.md)"
            )
        else:
            verdict += (
                f"; the time rule does not matter: the tip enters the {tol_mm} ball at {_fmt(first)} s and "
                "stays; the paper does not give the inertias that set u(t) (docs/paper-notes.md)"
            )
    return "ETG task time", f"{paper:.2f} s", measured, verdict


def _similar_time(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    paper_ratio = PAPER_TASK_TIME_S["etg"] / PAPER_TASK_TIME_S["tg"]
    ratios = {
        "welded": _ratio(
            metrics.get("etg_rigid", {}).get("task_time_s"), metrics.get("tg_rigid", {}).get("task_time_s")
        ),
        "elastic": _ratio(metrics["etg"]["task_time_s"], metrics["tg"]["task_time_s"]),
    }
    off = []
    for plant, r in ratios.items():
        if r is None or not math.isfinite(r):
            off.append(f"on the {plant} plant a run does not stay within the ball")
        elif r < 1.0:
            off.append(f"on the {plant} plant the ETG is faster than the TG ({r:.3f})")
        elif r > 1.10:
            off.append(f"on the {plant} plant the ETG is {_pct(r - 1)} slower than the TG")
    return (
        "ETG completes the task in a similar time (ETG / TG)",
        f"{paper_ratio:.3f}",
        f"{_fmt(ratios['welded'])} welded, {_fmt(ratios['elastic'])} elastic",
        "reproduced (ETG 0–10 % slower on both plants)" if not off else "differs, because " + "; ".join(off),
    )


def _large_tg_controls(
    metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float
) -> Row:
    tau0, limit = float(claims["tg_wheel_tau0"]), PAPER_TAU_LIMIT
    return (
        "Fig. 5a: the TG's initial wheel controls are large",
        f"far beyond ±{limit} N·m",
        f"peak wheel τ(0) = {tau0:.3f} N·m = {tau0 / limit:.1f}× the limit",
        "reproduced"
        if tau0 > 2 * limit
        else f"differs, because the TG's τ(0) is {tau0 / limit:.1f}× the limit, not above 2×",
    )


def _limits_held(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    runs = {
        plant: metrics[name]
        for plant, name in (("elastic", "etg"), ("welded", "etg_rigid"))
        if metrics.get(name)
    }
    excess = {plant: float(m["tau_limit_excess"]) for plant, m in runs.items()}
    over = [f"by {x:.3f} N·m on the {plant} plant" for plant, x in excess.items() if x > 0.0]
    return (
        "Figs. 5b, 7: the ETG keeps the wheel controls inside their limits",
        f"τ_φ within ±{PAPER_TAU_LIMIT} N·m",
        f"peak {_fmt(max(metrics['etg']['tau_peak'][:2]))} N·m, excess {_fmt(max(excess.values()))} N·m "
        f"({'both plants' if len(excess) == 2 else 'elastic plant'})",
        "reproduced"
        if not over
        else "differs, because the ETG's wheel torques exceed the limits " + _and(over),
    )


def _small_u0(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    u0 = metrics["etg"]["u_initial"]
    return (
        "Fig. 7: a small initial u(0)",
        "small (no value)",
        f"u(0) = {_fmt(u0)}",
        "reproduced (the paper gives no value)"
        if u0 < 0.5
        else f"differs, because u(0) = {u0:.3f} is not below 0.5",
    )


def _u_growth(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    by = claims["u_by_headroom"]
    far, near = by["far"], by["near"]
    measured = (
        f"mean u̇ {far['u_dot']:.3f} 1/s with > {100 * HEADROOM_FAR:g} % headroom, "
        f"{near['u_dot']:.3f} 1/s with < {100 * HEADROOM_NEAR:g} %"
    )
    if far["u_dot"] > near["u_dot"]:
        verdict = "reproduced"
    elif math.isnan(far["u_dot"] + near["u_dot"]):
        empty = _and(
            [
                f"{w} {100 * h:g} % headroom"
                for w, h, c in (("more than", HEADROOM_FAR, far), ("less than", HEADROOM_NEAR, near))
                if not c["samples"]
            ]
        )
        verdict = f"not comparable, because no sample while u < 1 has {empty}"
    else:
        f_eq, n_eq = far["eq21_u_dot"], near["eq21_u_dot"]
        follows = "follows" if abs(far["u_dot"] / f_eq - 1.0) <= EQ21_FOLLOWED else "does not follow"
        verdict = (
            "differs, because by Eq. (21), u̇ = (1 − u)/ρ, u would rise "
            f"{_pick(f_eq, n_eq, 'faster', 'slower')} far from the margins "
            f"({f_eq:.3f} against {n_eq:.3f} 1/s near them): there u is "
            f"{_pick(far['u'], near['u'], 'larger', 'smaller')} ({far['u']:.2f} against {near['u']:.2f}) "
            f"and ρ (Eq. 22) {_pick(far['rho'], near['rho'], 'larger', 'smaller')} "
            f"({far['rho']:.1f} against {near['rho']:.1f} s); far from the margins u {follows} Eq. (21) "
            f"({far['u_dot']:.3f} 1/s), and near them the margins set u, which rises "
            f"{_pick(near['u_dot'], n_eq, 'faster', 'slower')} than Eq. (21) would ({near['u_dot']:.3f} 1/s)"
        )
    return (
        "Fig. 7: u(t) grows faster when τ is far from the safety zone and slower near it",
        "qualitative",
        measured,
        verdict,
    )


def _similar_paths(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    gap, length = float(claims["path_gap_m"]), float(claims["path_length_m"])
    share = 100 * gap / length
    return (
        "Fig. 6: both robots move alike",
        "similar paths",
        f"tip paths at most {100 * gap:.1f} cm apart ({share:.1f} % of the {length:.2f} m path)",
        "reproduced"
        if gap < 0.05 * length
        else f"differs, because the tip paths are {share:.1f} % of their length apart, not less than 5 %",
    )


def _early_vibration(
    metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float
) -> Row:
    early, late = claims["early_late_rms"]["tg"]
    return (
        f"Fig. 8a: the TG's vibrations are large in the first stage (about {EARLY_PHASE_S:.0f} s), "
        "small after",
        "qualitative",
        f"TG tip acceleration RMS {early:.3f} m/s² before {EARLY_PHASE_S:.0f} s, {late:.3f} m/s² from then "
        f"to the task time ({early / late:.1f}×)",
        "reproduced"
        if early > 2 * late
        else f"differs, because the early RMS is {early / late:.1f}× the late one, not above 2×",
    )


def _even_etg(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    peak_ratio = np.asarray(metrics["etg"]["tip_accel_peak"]) / np.asarray(metrics["tg"]["tip_accel_peak"])
    early, late = claims["early_late_rms"]["tg"]
    e_early, e_late = claims["early_late_rms"]["etg"]
    not_smaller = [f"{AXES[i]} ({r:.2f})" for i, r in enumerate(peak_ratio) if not r < 1.0]
    reasons = []
    if not_smaller:
        reasons.append(f"the ETG's peak is not below the TG's on {_and(not_smaller)}")
    if not e_early / e_late < early / late:
        reasons.append(f"the ETG's early / late ratio ({e_early / e_late:.1f}×) is not below the TG's")
    return (
        "Fig. 8b: the ETG's accelerations are smaller and spread evenly over the motion",
        "qualitative",
        f"peak ETG / TG X / Y / Z {_fmt(peak_ratio.tolist(), '.2f')}; "
        f"early / late RMS {e_early / e_late:.1f}× (TG {early / late:.1f}×)",
        "reproduced" if not reasons else "differs, because " + " and ".join(reasons),
    )


def _dominant_axes(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    band = list(metrics["tg"]["tip_accel_band_10_20hz"])
    welded = metrics.get("tg_rigid", {}).get("tip_accel_band_10_20hz")
    welded_x = _ratio(band[0], welded[0]) if welded else None
    below_x = [f"{AXES[i]}'s" for i in (1, 2) if not band[i] > band[0]]
    if not below_x:
        verdict = "reproduced"
    else:
        verdict = f"differs, because X's band is not below {_and(below_x)}"
        if welded_x is not None:
            changes = _welding_changes(welded_x)
            verdict += (
                f"; on X the band is the gears' vibration too (welding them {changes})"
                if welded_x >= GEAR_VIBRATION_DROP
                else f"; on X the band holds the rigid-body start, not vibration "
                f"(welding the gears {changes})"
            )
        verdict += f"; {AXES[int(np.argmax(band))]}'s is the largest"
    return (
        "Fig. 9: the dominant vibrations are in Y and Z, in 10–20 Hz",
        "Y, Z",
        f"TG 10–20 Hz band X / Y / Z {_fmt(band, '.4f')} m/s²; elastic / welded on X {_fmt(welded_x, '.2f')}",
        verdict,
    )


def _lower_everywhere(
    metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float
) -> Row:
    ratios = claims["band_ratios"]
    worst = max((r, b, AXES[i]) for b, rs in ratios.items() for i, r in enumerate(rs))
    return (
        "Fig. 9b: the ETG lowers the vibration over the whole frequency range on X, Y, Z",
        "all lower",
        "ETG / TG band RMS " + "; ".join(f"{b} {_fmt(rs, '.2f')}" for b, rs in ratios.items()),
        "reproduced"
        if worst[0] < 1.0
        else f"differs, because {worst[2]} in {worst[1]} is not lower ({worst[0]:.2f})",
    )


def _band_damped(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    ratio = _ratio(metrics["etg"]["tip_accel_band_10_20hz"], metrics["tg"]["tip_accel_band_10_20hz"])
    high = [f"{AXES[i]} ({ratio[i]:.3f})" for i in (1, 2) if not ratio[i] < 0.5]
    return (
        "Fig. 9b: the 10–20 Hz band is significantly damped in Y and Z",
        "qualitative",
        f"ETG / TG 10–20 Hz band Y {ratio[1]:.3f}, Z {ratio[2]:.3f}",
        "reproduced" if not high else f"differs, because the ratio on {_and(high)} is not below 0.5",
    )


def _real_robot(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    return (
        "Figs. 8–9: the measured amplitudes and spectra of the real youBot",
        "plots only",
        "simulated elastic gears: the TG's largest 5–50 Hz spectral peak X / Y / Z at "
        f"{_fmt(claims['tg_spectrum_peaks_hz'], '.1f')} Hz",
        "not comparable, because the paper measures the real robot (backlash, Mecanum rollers: neither "
        "modelled here) and prints no values",
    )


_ROWS: tuple[Callable[[Mapping[str, Mapping[str, Any]], Mapping[str, Any], float], Row], ...] = (
    _tg_time,
    _etg_time,
    _similar_time,
    _large_tg_controls,
    _limits_held,
    _small_u0,
    _u_growth,
    _similar_paths,
    _early_vibration,
    _even_etg,
    _dominant_axes,
    _lower_everywhere,
    _band_damped,
    _real_robot,
)
"""The rows of :func:`comparison_rows`, in the order of Section 5.3."""
