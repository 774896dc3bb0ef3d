"""etg_timewarp on the paper's scenario (12 s): the figures of docs/timewarp.md, within bands.

On the elastic arm with the experiment's controller (the tracking loop), through the code path of
``benchmarks/timewarp_paper.py``, which writes docs/timewarp.md's table; the ``etg (paper)`` row's
figures are the table's (its run is the paper command's ETG, checked by tests/test_paper.py).
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "timewarp_paper.py"
ETG_TASK_TIME_S = 7.553
"""The paper ETG's task time (docs/timewarp.md, the ``etg (paper)`` row of the paper-scenario table)."""
ETG_BAND = (0.0022, 0.0074, 0.0018)
"""The paper ETG's 10–20 Hz band X / Y / Z, m/s² (the same row)."""


def _bench() -> Any:
    spec = importlib.util.spec_from_file_location("timewarp_paper", BENCH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def warp(compare_run) -> dict[str, Any]:  # type: ignore[no-untyped-def]
    """The paper scenario's ``etg_timewarp`` run, 12 s on the elastic arm with the experiment's
    controller: the one ``etg-drake compare`` makes (tests/conftest.py), the same scenario as
    ``run_variant("etg_timewarp", {}, 12.0)``, with ``warp_figures`` added as ``run_variant`` does."""
    out, _, _ = compare_run
    m: dict[str, Any] = json.loads((out / "etg_timewarp" / "metrics.json").read_text())
    with np.load(out / "etg_timewarp" / "log.npz") as log:
        m.update(_bench().warp_figures({k: log[k] for k in log.files}))
    return m


def test_the_run_is_run_variants_scenario(compare_run) -> None:  # type: ignore[no-untyped-def]
    """compare's etg_timewarp scenario is the one run_variant builds (so the fixture is its run)."""
    import dataclasses

    from etg_drake.generators.etg_timewarp import EtgTimewarpConfig
    from etg_drake.scenario import paper_scenario

    ours = paper_scenario(EtgTimewarpConfig(), duration=12.0)  # run_variant's, with no field changed
    theirs = dataclasses.replace(paper_scenario("etg"), generator="etg_timewarp", duration=12.0)  # compare's
    assert ours.generator_config == theirs.generator_config  # the bare name means the config's defaults
    assert dataclasses.replace(ours, generator=theirs.generator) == theirs


def test_the_docs_row_is_the_table_of_this_run(warp: dict[str, Any]) -> None:
    row = _bench().table({"etg_timewarp": warp}).splitlines()[-1]
    docs = (BENCH.parents[1] / "docs" / "timewarp.md").read_text()
    assert row in docs.splitlines(), row


def test_limits_held_and_every_step_feasible(warp: dict[str, Any]) -> None:
    assert warp["status"] == "ok"
    assert warp["tau_limit_excess"] == 0.0 and warp["tau_margin_excess"] <= 1e-9
    assert warp["vcc_infeasible_steps"] == 0
    assert warp["u_initial"] == pytest.approx(0.078, abs=0.002)  # u = σ², as the ETG's u(0)


def test_the_tip_does_not_leave_the_ball_after_its_first_entry(warp: dict[str, Any]) -> None:
    assert warp["task_time_s"] == pytest.approx(warp["task_time_first_reach_s"], abs=1e-9)
    assert warp["max_error_after_first_reach_m"] < warp["tolerance_m"]


def test_task_time_within_ten_percent_of_the_paper_etg(warp: dict[str, Any]) -> None:
    assert warp["task_time_s"] == pytest.approx(7.934, abs=0.1)  # docs/timewarp.md's table
    assert warp["task_time_s"] <= 1.1 * ETG_TASK_TIME_S


def test_vibration_no_worse_than_the_paper_etg(warp: dict[str, Any]) -> None:
    """The 10–20 Hz band within 5 % of the paper ETG's on each axis (docs/timewarp.md's table:
    0.0022 / 0.0073 / 0.0018 against 0.0022 / 0.0074 / 0.0018), and the residual band (the second
    after the task time) below 1 mm/s² (there: 0.00019 / 0.00001 / 0.00012 m/s²)."""
    for ours, etg in zip(warp["tip_accel_band_10_20hz"], ETG_BAND, strict=True):
        assert ours <= 1.05 * etg
    assert max(warp["residual_band_accel_rms"]) < 1e-3


def test_the_table_is_written_from_the_metrics(warp: dict[str, Any]) -> None:
    row = _bench().table({"etg_timewarp": warp}).splitlines()[-1]
    assert row.startswith("| etg_timewarp | 7.9") and "(no)" in row
