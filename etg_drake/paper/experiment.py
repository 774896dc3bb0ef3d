"""The paper's experiment: the four runs of Section 5.2 and everything they write (:func:`run_paper`).

TG and ETG on the elastic plant (``tg``, ``etg``) and on it with every compliant element welded
(``tg_rigid``, ``etg_rigid``); each run's ``metrics.json`` and ``log.npz``, then the summary and its
tables (:mod:`~etg_drake.paper.tables`, :mod:`~etg_drake.paper.comparison`), the figures of Figs. 5–9
and the replay (:mod:`~etg_drake.paper.replay`).
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Any

from etg_drake.paper.comparison import paper_comparison
from etg_drake.paper.replay import write_replay
from etg_drake.paper.tables import summarise, summarise_plants, summary_markdown
from etg_drake.plant.params import PlantParams
from etg_drake.scenario import Scenario, paper_scenario
from etg_drake.simulate import RunOutcome, StopRequest, run, terminal_progress, write_outputs

RUNS = ("tg", "etg", "tg_rigid", "etg_rigid")
"""The runs of :func:`run_paper`: both generators on the elastic plant, then on the welded one."""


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

            tg = scenarios["tg"]
            ideal = run_ideal_report(tg.robot, tg.controller, tolerance=tg.tolerance_m)
            summary["plants"] = summarise_plants(metrics)
            logs = {name: o.log for name, o in outcomes.items()}
            etg = scenarios["etg"]
            summary["paper_comparison"] = paper_comparison(
                logs, metrics, etg.robot, ideal.task_time_s, etg.controller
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
