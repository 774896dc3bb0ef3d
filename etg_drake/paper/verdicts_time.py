"""The verdicts on the task times (Section 5.3): the TG's, the ETG's, and the ETG / TG ratio."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from etg_drake.metrics import (
    DEFAULT_TOLERANCE_M,
)
from etg_drake.paper.tables import PAPER_TASK_TIME_S, _fmt, _ratio
from etg_drake.paper.verdict_words import (
    PAPER_TIME_BAND,
    Row,
    num,
    pct,
    pick,
    reproduced_in_band,
    tolerance,
    within,
)


def tg_time(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    # the paper's times are "simulations based on the robot model": our welded plant
    tol, tol_mm = tolerance(metrics)
    paper = PAPER_TASK_TIME_S["tg"]
    t_tg, t_tgr = num(metrics["tg"]["task_time_s"]), num(metrics.get("tg_rigid", {}).get("task_time_s"))
    measured = f"{_fmt(t_tgr)} s welded, {_fmt(t_tg)} s elastic, {ideal:.3f} s ideal model"
    ideal_is_paper = round(ideal, 2) == paper  # the paper prints two decimals
    fitted = tol == DEFAULT_TOLERANCE_M  # the tolerance fitted to the paper's TG time (paper-notes 11)
    if not math.isfinite(t_tgr):
        verdict = f"differs, because the welded TG's tip does not stay within the {tol_mm} ball"
    elif within(t_tgr, paper, PAPER_TIME_BAND):
        verdict = reproduced_in_band(t_tgr, paper)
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
            f"{paper} s: the welded TG is {pick(t_tgr, paper, 'slower', 'faster')} "
            f"({pct(t_tgr / paper - 1)})"
        )
    else:
        verdict = (
            f"differs, because with the {tol_mm} tolerance already the ideal model's TG takes {ideal:.3f} s "
            f"({pct(ideal / paper - 1)}), {pick(ideal, paper, 'slower', 'faster')} than the paper's"
        )
    return "TG task time", f"{paper:.2f} s", measured, verdict


def etg_time(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    _, tol_mm = tolerance(metrics)
    paper, paper_ratio = PAPER_TASK_TIME_S["etg"], PAPER_TASK_TIME_S["etg"] / PAPER_TASK_TIME_S["tg"]
    etgr = metrics.get("etg_rigid", {})
    t_etg, t_etgr = num(metrics["etg"]["task_time_s"]), num(etgr.get("task_time_s"))
    t_tgr = num(metrics.get("tg_rigid", {}).get("task_time_s"))
    first, out = num(etgr.get("task_time_first_reach_s")), num(etgr.get("max_error_after_first_reach_m"))
    measured = f"{_fmt(t_etgr)} s welded (first entry {_fmt(first)} s), {_fmt(t_etg)} s elastic"
    if not math.isfinite(t_etgr):
        verdict = f"differs, because the welded ETG's tip does not stay within the {tol_mm} ball"
    elif within(t_etgr, paper, PAPER_TIME_BAND):
        verdict = reproduced_in_band(t_etgr, paper)
    else:
        ratio = t_etgr / t_tgr
        pace = pick(t_etgr, paper, "slower", "faster")
        side = pick(ratio, paper_ratio, "above", "below")
        compared = f"ETG / TG {ratio:.3f}, {side} the paper's {paper_ratio:.3f}"
        off = f"{pct(t_etgr / paper - 1)} welded"
        if not math.isfinite(ratio):  # no welded TG time: nothing to split the difference by
            verdict = f"differs, because our ETG is {pace} than the paper's ({off})"
        elif pace == pick(ratio, paper_ratio, "slower", "faster"):  # the ETG's own part goes the same way
            verdict = f"differs, because our u(t) gives a {pace} ETG ({off}; {compared})"
        else:  # the TG is off the same way and more: the plant's part, not u(t)'s
            verdict = (
                f"differs, because our welded TG is already {pace} than the paper's "
                f"({pct(t_tgr / PAPER_TASK_TIME_S['tg'] - 1)}; the ETG {off}; {compared})"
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


def similar_time(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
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
            off.append(f"on the {plant} plant the ETG is {pct(r - 1)} slower than the TG")
    return (
        "ETG completes the task in a similar time (ETG / TG)",
        f"{paper_ratio:.3f}",
        f"{_fmt(ratios['welded'])} welded, {_fmt(ratios['elastic'])} elastic",
        "reproduced (ETG 0–10 % slower on both plants)" if not off else "differs, because " + "; ".join(off),
    )
