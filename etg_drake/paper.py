"""The paper's experiment (Sections 5.2–5.3) end to end: TG and ETG on the compliant youBot.

:func:`run_paper` runs both generators on the scenario of Section 5.2,
writes each run's ``metrics.json`` and ``log.npz``, a ``summary.json`` with
the paper's figures beside ours, the PNG figures that correspond to the
paper's Figs. 5–9, and ``replay.html``, a self-contained Meshcat recording
of both runs.  :func:`run_variants` runs the readings of the paper that
matter (wheel radius, u(0)) and tabulates them.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from etg_drake.params import RobotParams
from etg_drake.scenario import Scenario, experiment_controller, paper_scenario
from etg_drake.simulate import RunOutcome, StopRequest, run, terminal_progress, write_outputs

PAPER_FIGURES = {"task_time_s": {"tg": 7.13, "etg": 7.34}, "tau_limit": 0.2}
"""What the paper reports for the simulated task (Section 5.3)."""

ETG_OFFSET_Y = -1.2
"""In the replay the ETG robot is drawn this far (m, world y) beside the TG robot."""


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
) -> PaperResult:
    """Run TG and ETG on the paper's scenario and write everything into ``out_dir``.

    With ``meshcat`` the runs are shown live (paced at ``realtime_rate``, see
    :func:`etg_drake.simulate.run`) and the replay of both robots is then
    published to that Meshcat.
    """
    from etg_drake.io import write_json_atomic, write_text_atomic

    out_dir.mkdir(parents=True, exist_ok=True)
    stop = stop or StopRequest()
    scenarios = scenarios or {"tg": paper_scenario("tg"), "etg": paper_scenario("etg")}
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
    if len(metrics) == 2 and status != "interrupted":
        summary.update(summarise(metrics))
        if figures:
            from etg_drake.plots import write_paper_figures

            files += write_paper_figures(
                outcomes["tg"].log, outcomes["etg"].log, scenarios["etg"].robot, out_dir
            )
        if replay:
            files.append(write_replay(outcomes, out_dir / "replay.html", meshcat))
        files.append(write_text_atomic(out_dir / "summary.md", summary_table(summary) + "\n"))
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
