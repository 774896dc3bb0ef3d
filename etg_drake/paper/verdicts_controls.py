"""The verdicts on the controls (Figs. 5 and 7): the TG's initial torques, the ETG's limits, u(0)
and how u(t) grows."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from etg_drake.metrics import (
    HEADROOM_FAR,
    HEADROOM_NEAR,
)
from etg_drake.paper.tables import PAPER_TAU_LIMIT, _fmt
from etg_drake.paper.verdict_words import (
    EQ21_FOLLOWED,
    Row,
    and_list,
    pick,
)


def large_tg_controls(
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


def limits_held(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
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
        else "differs, because the ETG's wheel torques exceed the limits " + and_list(over),
    )


def small_u0(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    u0 = metrics["etg"]["u_initial"]
    return (
        "Fig. 7: a small initial u(0)",
        "small (no value)",
        f"u(0) = {_fmt(u0)}",
        "reproduced (the paper gives no value)"
        if u0 < 0.5
        else f"differs, because u(0) = {u0:.3f} is not below 0.5",
    )


def u_growth(metrics: Mapping[str, Mapping[str, Any]], claims: Mapping[str, Any], ideal: float) -> Row:
    by = claims["u_by_headroom"]
    far, near = by["far"], by["near"]
    measured = (
        f"mean u̇ {far['u_dot']:.3f} 1/s with > {100 * HEADROOM_FAR:g} % headroom, "
        f"{near['u_dot']:.3f} 1/s with < {100 * HEADROOM_NEAR:g} %"
    )
    if far["u_dot"] > near["u_dot"]:
        verdict = "reproduced"
    elif math.isnan(far["u_dot"] + near["u_dot"]):
        empty = and_list(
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
            f"{pick(f_eq, n_eq, 'faster', 'slower')} far from the margins "
            f"({f_eq:.3f} against {n_eq:.3f} 1/s near them): there u is "
            f"{pick(far['u'], near['u'], 'larger', 'smaller')} ({far['u']:.2f} against {near['u']:.2f}) "
            f"and ρ (Eq. 22) {pick(far['rho'], near['rho'], 'larger', 'smaller')} "
            f"({far['rho']:.1f} against {near['rho']:.1f} s); far from the margins u {follows} Eq. (21) "
            f"({far['u_dot']:.3f} 1/s), and near them the margins set u, which rises "
            f"{pick(near['u_dot'], n_eq, 'faster', 'slower')} than Eq. (21) would ({near['u_dot']:.3f} 1/s)"
        )
    return (
        "Fig. 7: u(t) grows faster when τ is far from the safety zone and slower near it",
        "qualitative",
        measured,
        verdict,
    )
