"""The generator registry: one seam per generator, names that match the diagram, and a generator
added from outside the package (this file) that runs through ``simulate`` and ``compare``."""

from __future__ import annotations

import dataclasses
import json
import re
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

from etg_drake import generators
from etg_drake.errors import ConfigError
from etg_drake.generators.base import GeneratorConfig, GeneratorInputs, GeneratorOutputs, LoopBuilder
from etg_drake.generators.paper_blocks import (
    add_constant_u,
    add_scaling,
    add_trajectory_generator,
    shift_by_tracking,
)
from etg_drake.scenario import load_scenario, paper_scenario
from etg_drake.systems import TrajectoryGenerator, TrajectoryScaling

ROOT = Path(__file__).resolve().parents[1]
HALF = 0.5


# ------------------------------------------------------------------ a toy generator, outside the package


@dataclasses.dataclass
class HalfSpeedConfig(GeneratorConfig):
    """The TG with u fixed at ``u`` (Eq. 17 at a constant u)."""

    name: ClassVar[str] = "tg_half"
    u: float = HALF


@dataclasses.dataclass(frozen=True)
class HalfSpeedBlocks:
    TG: TrajectoryGenerator
    TS: TrajectoryScaling


Config = HalfSpeedConfig


def add(config: HalfSpeedConfig, loop: LoopBuilder, inputs: GeneratorInputs) -> GeneratorOutputs:
    tg = add_trajectory_generator(loop, inputs)
    u = add_constant_u(loop, config.u)
    reference = tg.directions if inputs.tracking is not None else None
    qddot, qddot_r = add_scaling(loop, shift_by_tracking(loop, inputs, tg.directions), u, reference)
    return GeneratorOutputs(u, qddot, loop.collect(HalfSpeedBlocks), {"error": tg.e_logged}, qddot_r)


TOY = generators.GeneratorSpec(
    "tg_half", "TG at u = 1/2", "#e377c2", "online", "the TG with u fixed at 0.5", module=__name__
)


@pytest.fixture
def toy() -> Iterator[generators.GeneratorSpec]:
    generators.register(TOY)
    yield TOY
    generators.unregister(TOY.name)


# ------------------------------------------------------------------ the registry


def test_the_registry_lists_every_generator_once_with_its_kind() -> None:
    assert generators.names("online") == ("tg", "etg", "etg_timewarp", "etg_fast")
    assert set(generators.names("offline")) == {
        "time_optimal",
        "jerk_limited",
        "jerk_sweep",
        "shaped",
        "shaped_ei",
    }
    assert len(set(generators.names())) == len(generators.names())
    colours = [generators.colour(n) for n in generators.names()]
    assert len(set(colours)) == len(colours)
    assert generators.label("etg") == "ETG" and generators.label("jerk_sweep_30ms") == "jerk_sweep_30ms"
    with pytest.raises(KeyError, match="known: tg, etg"):
        generators.spec("warp")
    with pytest.raises(ValueError, match="offline"):
        generators.spec("time_optimal").load()
    with pytest.raises(ValueError, match="module"):
        generators.register(dataclasses.replace(TOY, module=""))


def test_a_bare_name_means_the_defaults_and_a_tagged_config_its_fields() -> None:
    from etg_drake.generators.etg import EtgConfig

    bare = load_scenario(data="generator: etg\n")
    assert bare.generator == "etg" and bare.generator_config == EtgConfig()
    tagged = load_scenario(data="generator: !EtgTimewarpConfig {sigma_max: 3.0}\n")
    assert tagged.generator_name == "etg_timewarp" and tagged.generator_config.sigma_max == 3.0  # type: ignore[attr-defined]
    with pytest.raises(ConfigError, match="online generators") as err:
        load_scenario(data="generator: time_optimal\n")
    assert err.value.field == "generator"


def test_the_command_line_help_lists_the_registry_without_loading_drake() -> None:
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "etg_drake.cli", "simulate", "--help"],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    assert "tg,etg,etg_timewarp,etg_fast" in proc.stdout.replace(" ", "").replace("\n", "")
    assert not re.search(r"\bpydrake\b", proc.stderr), "--help imported pydrake"


def test_no_module_outside_the_registry_dispatches_on_a_generator_name() -> None:
    pattern = re.compile(r"""generator(_name)?\s*[!=]=\s*["']""")
    hits = [
        f"{p.relative_to(ROOT)}:{i}"
        for p in sorted((ROOT / "etg_drake").rglob("*.py"))
        if "generators" not in p.parts
        for i, line in enumerate(p.read_text().splitlines(), 1)
        if pattern.search(line)
    ]
    assert hits == []


@pytest.mark.parametrize("generator", ["tg", "etg", "etg_timewarp", "etg_fast"])
@pytest.mark.parametrize("tracking", [False, True])
def test_every_block_has_one_name_in_the_diagram_and_in_the_typed_blocks(
    generator: str, tracking: bool
) -> None:
    from etg_drake.diagram import build_diagram
    from etg_drake.params import ControllerParams, TrackingParams

    sc = paper_scenario(generator, controller=ControllerParams(tracking=TrackingParams(enabled=tracking)))
    built = build_diagram(sc)
    for group in (built.blocks, built.blocks.generator):
        for field in dataclasses.fields(group):
            block = getattr(group, field.name)
            if block is not None and field.name != "generator":
                assert block.get_name() == field.name
    names = [s.get_name() for s in built.diagram.GetSystems()]
    assert len(names) == len(set(names))
    assert {b.get_name() for b in built.blocks.all()} <= set(names)


# ------------------------------------------------------------------ the toy through simulate and compare


@pytest.mark.parametrize("tracking", [False, True])
def test_a_generator_registered_outside_the_package_runs_through_simulate(
    toy: generators.GeneratorSpec, tracking: bool
) -> None:
    from etg_drake.simulate import outcome_metrics, run

    enabled = str(tracking).lower()
    text = f"generator: tg_half\nduration: 0.3\ncontroller: {{tracking: {{enabled: {enabled}}}}}\n"
    sc = load_scenario(data=text)
    assert isinstance(sc.generator_config, HalfSpeedConfig)
    outcome = run(sc)
    assert outcome.status == "ok", outcome.detail
    np.testing.assert_array_equal(outcome.log["u"], HALF)
    assert str(outcome.log["generator"]) == "tg_half"
    assert outcome_metrics(outcome)["generator"] == "tg_half"
    assert isinstance(outcome.built.blocks.generator, HalfSpeedBlocks)
    assert ("reference" in outcome.log) == tracking
    # u = 1/2 halves the TG's first-order terms: the tip starts slower than under the TG itself
    tg = run(dataclasses.replace(sc, generator="tg"))
    speed = [float(np.linalg.norm(o.log["qdot"][-1, :2])) for o in (outcome, tg)]
    assert 0.0 < speed[0] < speed[1]


def test_a_generator_registered_outside_the_package_runs_through_compare(
    toy: generators.GeneratorSpec, tmp_path: Path
) -> None:
    from etg_drake.compare.experiment import run_compare

    sc = paper_scenario("etg", duration=0.3)
    result = run_compare(
        sc, tmp_path, only=["tg_half"], modes=[(13.44, 0.1)], jobs=2, replay=False, log=lambda s: None
    )
    assert [r["generator"] for r in result.rows] == ["tg_half"]
    row = json.loads((tmp_path / "compare.json").read_text())[0]
    assert row["generator"] == "tg_half" and row["status"] == "not_reached"
    metrics = json.loads((tmp_path / "tg_half" / "metrics.json").read_text())
    assert metrics["generator"] == "tg_half" and metrics["u_min"] == HALF


def test_a_sweep_varies_a_generator_configs_field_and_keeps_its_tag() -> None:
    from etg_drake.scenario import generator_name_in, scenario_from_tree
    from etg_drake.sweep import expand_runs, load_sweep

    spec = load_sweep(
        data="base: {generator: !EtgTimewarpConfig {brake_time_s: 0.5}, duration: 1.0}\n"
        "axes:\n  - field: generator.sigma_max\n    values: [1.5, 2.5]\n"
    )
    runs = expand_runs(spec)
    scenarios = [scenario_from_tree(json.loads(r.scenario_json)) for r in runs]
    assert [s.generator_config.sigma_max for s in scenarios] == [1.5, 2.5]  # type: ignore[attr-defined]
    assert {s.generator_config.brake_time_s for s in scenarios} == {0.5}  # type: ignore[attr-defined]
    assert {generator_name_in(json.loads(r.scenario_json)) for r in runs} == {"etg_timewarp"}
    with pytest.raises(ConfigError, match="sigma_max"):
        expand_runs(
            load_sweep(
                data="base: {generator: !EtgTimewarpConfig {}}\naxes:\n  - field: generator.sigma_max\n"
                "    values: [5.0]\n"
            )
        )


# ------------------------------------------------------------------ the loop builder's C++ plumbing


def _loop() -> LoopBuilder:
    from pydrake.systems.framework import DiagramBuilder

    from etg_drake.params import ControllerParams, RobotParams
    from etg_drake.plant.rigid_model import RigidModel

    return LoopBuilder(DiagramBuilder(), np.zeros(3), RobotParams(), ControllerParams(), RigidModel())


def test_a_memory_hands_back_the_last_step_s_value_from_its_initial_one() -> None:
    """x ← input at each period, y = x: before the first update the initial value, then the input
    of the step before (what a block's discrete state was)."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

    loop = _loop()
    src = loop.add("src", ConstantVectorSource(np.array([3.0, 4.0])))
    memory = loop.memory("memory", src.get_output_port(), [1.0, 2.0])
    period = loop.controller.period
    log = LogVectorOutput(memory, loop.builder, period)
    diagram = loop.builder.Build()
    sim = Simulator(diagram)
    np.testing.assert_array_equal(
        memory.Eval(loop.systems["memory"].GetMyContextFromRoot(sim.get_context())), [1, 2]
    )
    sim.AdvanceTo(3 * period)
    data = log.FindLog(sim.get_context()).data()
    np.testing.assert_array_equal(data[:, 0], [1.0, 2.0])  # the t = 0 sample: the initial value
    np.testing.assert_array_equal(data[:, -1], [3.0, 4.0])
    assert not loop.systems["memory"].HasDirectFeedthrough(0, 0)


def test_the_loop_builder_refuses_plumbing_that_does_not_fit() -> None:
    from pydrake.systems.primitives import ConstantVectorSource

    loop = _loop()
    src = loop.add("src", ConstantVectorSource(np.zeros(5))).get_output_port()
    with pytest.raises(ValueError, match="do not add up to the 5 entries"):
        loop.split("split", src, [2, 2])
    with pytest.raises(ValueError, match="initial value has shape"):
        loop.memory("memory", src, [0.0, 0.0])


def test_the_tracking_loop_shifts_once_and_a_generator_must_let_it() -> None:
    """A second shift is an error; a generator that never shifts its directions on a tracked
    reference leaves the tracking loop open, which the seam reports by the generator's name."""
    from pydrake.systems.primitives import ConstantVectorSource

    from etg_drake.generators.base import TrackingLoop
    from etg_drake.params import TrackingParams
    from etg_drake.systems.rigid_model import N_MEASURED

    loop = _loop()
    port = lambda n: loop.add(f"src{n}", ConstantVectorSource(np.zeros(n))).get_output_port()  # noqa: E731
    tracking = TrackingLoop(port(18), port(N_MEASURED), TrackingParams())
    tracking.shift(loop, port(27))
    with pytest.raises(ValueError, match="called twice"):
        tracking.shift(loop, port(19))


def test_a_generator_that_leaves_the_tracking_loop_open_is_named(
    toy: generators.GeneratorSpec, monkeypatch: pytest.MonkeyPatch
) -> None:
    from etg_drake.diagram import build_diagram

    monkeypatch.setattr(
        sys.modules[__name__], "shift_by_tracking", lambda loop, inputs, directions: directions
    )
    with pytest.raises(ValueError, match="'tg_half' did not close the tracking loop"):
        build_diagram(paper_scenario("tg_half"))
