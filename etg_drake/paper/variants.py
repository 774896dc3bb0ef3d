"""The paper's open readings (``etg-drake paper --variants``): wheel radius and u(0), each a TG/ETG pair."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from etg_drake.paper.tables import _fmt, _ratio
from etg_drake.params import RobotParams
from etg_drake.scenario import experiment_controller, paper_scenario
from etg_drake.simulate import StopRequest, run, write_outputs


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
