"""Run a scenario's diagram: settle, simulate with progress, detect faults, collect logs, write outputs.

A run always ends with a status — ``ok``, ``not_reached``, ``interrupted``,
``diverged``, ``ill_conditioned`` or ``error`` — and, when an output
directory is given, with a complete ``log.npz`` and ``metrics.json`` for
what was simulated, written atomically (temporary file, then rename).
"""

from __future__ import annotations

import dataclasses
import math
import signal
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator

from etg_drake.coordinates import CONTROL_NAMES, N_Q
from etg_drake.diagram import LOGGED, SOURCES, BuiltDiagram, build_diagram
from etg_drake.scenario import Scenario
from etg_drake.systems._ports import as_drake, vector

FloatArray = NDArray[np.float64]

SETTLE_TIME_S = 0.3
"""Time the robot rests on its contacts (joints locked, no control) before a run starts."""
CHUNK_S = 0.05
"""Simulated time between progress updates and fault checks."""
COND_LIMIT = 1.0e10
"""cond(E) above which a run stops as ``ill_conditioned``."""

STATUSES = ("ok", "not_reached", "interrupted", "diverged", "ill_conditioned", "error")


@dataclasses.dataclass
class RunOutcome:
    """What a run produced."""

    status: str
    detail: str
    """Human-readable reason and time for a status other than ``ok``."""
    end_time_s: float
    wall_time_s: float
    """Wall time of the simulation and of collecting its log (not the build or the settling)."""
    log: dict[str, np.ndarray]
    vcc_infeasible_steps: int
    built: BuiltDiagram
    simulator: Simulator


class StopRequest:
    """A flag set by SIGINT/SIGTERM (or by the caller) and read between simulation chunks."""

    def __init__(self) -> None:
        self.requested = False
        self.signal_name = ""

    def __call__(self, signum: int, frame: FrameType | None) -> None:
        self.requested = True
        self.signal_name = signal.Signals(signum).name


@contextmanager
def stop_on_signals(stop: StopRequest) -> Iterator[StopRequest]:
    """Route SIGINT and SIGTERM to ``stop`` while the block runs (main thread only)."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield stop
        return
    old = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def settled_plant_state(scenario: Scenario) -> FloatArray:
    """The plant state at q₀ after resting on the contacts for :data:`SETTLE_TIME_S` with joints locked."""
    from etg_drake.plant.sdf import ARM_JOINTS, WHEEL_JOINTS
    from etg_drake.plant.youbot import build_plant_diagram

    diagram, yb = build_plant_diagram(scenario.robot, scenario.plant, accelerometer=False)
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    pc = yb.plant.GetMyMutableContextFromRoot(ctx)
    x0 = yb.from_paper(scenario.q0_array, np.zeros(len(scenario.q0)))
    yb.plant.SetPositionsAndVelocities(pc, as_drake(x0))
    yb.rest_springs(pc)  # the arm rests on its gears' static deflection, not dropped onto them
    for name in (*WHEEL_JOINTS, *ARM_JOINTS):
        yb.plant.GetJointByName(name).Lock(pc)
    diagram.get_input_port(0).FixValue(ctx, np.zeros(len(CONTROL_NAMES)))
    sim.AdvanceTo(SETTLE_TIME_S)
    return np.asarray(yb.plant.GetPositionsAndVelocities(pc), dtype=float)


def _prime_holds(built: BuiltDiagram, context: Any) -> None:
    """Start every zero-order hold at what it samples in the initial state (no zeros at the first
    step), in ``built.holds``' order: the held [q; q̇] first, which the rest reads."""
    for hold in built.holds:
        hold_ctx = hold.GetMyMutableContextFromRoot(context)
        hold_ctx.SetDiscreteState(as_drake(vector(hold.get_input_port(), hold_ctx)))


def collect_log(built: BuiltDiagram, context: Any) -> dict[str, np.ndarray]:
    """Every logged signal S as ``S`` (N, dim) and ``S_t`` (N,), plus the scenario's metadata."""
    sampled: dict[str, np.ndarray] = {}
    for name, logger in built.loggers.items():
        log = logger.FindLog(context)
        sampled[name] = np.asarray(log.data(), dtype=float).T.copy()
        sampled[f"{name}_t"] = np.asarray(log.sample_times(), dtype=float).copy()
    for name, derived in built.derived.items():
        sampled[name] = derived.rows(sampled[derived.source])
        sampled[f"{name}_t"] = sampled[f"{derived.source}_t"].copy()
    out = {
        name + suffix: sampled[name + suffix]
        for name in dict.fromkeys((*LOGGED, *built.loggers, *built.derived))  # LOGGED's order first
        if name in sampled and name not in SOURCES
        for suffix in ("", "_t")
    }
    ctrl = built.scenario.controller
    out["target"] = built.scenario.target_array
    out["limited_index"] = np.array([CONTROL_NAMES.index(n) for n in ctrl.limited_controls], dtype=int)
    out["tau_min"] = np.asarray(ctrl.tau_min, dtype=float)
    out["tau_max"] = np.asarray(ctrl.tau_max, dtype=float)
    out["eps_tau"] = np.asarray(ctrl.eps_tau, dtype=float)
    out["generator"] = np.asarray(built.scenario.generator_name)
    return out


def _cond_e(built: BuiltDiagram, context: Any) -> float:
    from etg_drake.model.trajectory_generator import generator_terms

    if built.generator_state is None:  # an offline reference: no generator, no E
        return 1.0
    port = built.generator_state
    system: Any = port.get_system()
    x = vector(port, system.GetMyContextFromRoot(context))
    q, qdot = x[:N_Q], x[N_Q:]
    sc = built.scenario
    return float(np.linalg.cond(generator_terms(q, qdot, sc.target_array, sc.robot, sc.controller).E))


def run(
    scenario: Scenario,
    *,
    meshcat: Meshcat | None = None,
    stop: StopRequest | None = None,
    progress: Callable[[float, float], None] | None = None,
    before_start: Callable[[BuiltDiagram, Simulator], None] | None = None,
    realtime_rate: float = 0.0,
) -> RunOutcome:
    """Simulate the scenario's closed loop; never raises for faults inside the simulation.

    ``realtime_rate`` R > 0 paces the simulation (Drake's
    ``Simulator.set_target_realtime_rate``): it takes at least T / R seconds
    of wall time for T of simulated time; 0 (the default) runs as fast as it can.
    """
    scenario.validate()
    stop = stop or StopRequest()
    built = build_diagram(scenario, meshcat)
    sim = Simulator(built.diagram)
    ctx = sim.get_mutable_context()
    plant_ctx = built.youbot.plant.GetMyMutableContextFromRoot(ctx)
    x_settled = settled_plant_state(scenario)
    built.youbot.plant.SetPositionsAndVelocities(plant_ctx, as_drake(x_settled))
    built.start_reference(ctx, np.concatenate(built.youbot.to_paper(x_settled)))
    if before_start is not None:
        before_start(built, sim)  # it may set another initial state: the holds are primed from it
    _prime_holds(built, ctx)
    sim.set_target_realtime_rate(realtime_rate)
    sim.Initialize()
    status, detail = "ok", ""
    wall0 = time.perf_counter()
    t = 0.0
    while t < scenario.duration - 1e-12:
        if stop.requested:
            status, detail = "interrupted", f"stopped by {stop.signal_name or 'request'} at t = {t:.3f} s"
            break
        t_next = min(scenario.duration, t + CHUNK_S)
        try:
            sim.AdvanceTo(t_next)
        except KeyboardInterrupt:
            status, detail = "interrupted", f"stopped by SIGINT at t = {ctx.get_time():.3f} s"
            break
        except (RuntimeError, ValueError, ArithmeticError, np.linalg.LinAlgError) as err:
            status, detail = "diverged", f"simulation failed at t = {ctx.get_time():.3f} s: {err}"
            break
        t = t_next
        x = np.asarray(built.youbot.plant.GetPositionsAndVelocities(plant_ctx))
        if not np.all(np.isfinite(x)) or np.max(np.abs(x)) > 1e6:
            status, detail = "diverged", f"plant state non-finite or beyond 1e6 at t = {t:.3f} s"
            break
        cond = _cond_e(built, ctx)
        if not math.isfinite(cond) or cond > COND_LIMIT:
            status, detail = "ill_conditioned", f"cond(E) = {cond:.3g} > {COND_LIMIT:.0e} at t = {t:.3f} s"
            break
        if progress is not None:
            progress(t, scenario.duration)
    log = collect_log(built, ctx)
    wall = time.perf_counter() - wall0  # the simulation and its log, what a run pays per step
    return RunOutcome(status, detail, ctx.get_time(), wall, log, built.infeasible_steps(ctx), built, sim)


def outcome_metrics(outcome: RunOutcome) -> dict[str, Any]:
    """metrics.json content for a run (see :func:`etg_drake.metrics.compute_metrics`)."""
    from etg_drake.metrics import compute_metrics

    sc = outcome.built.scenario
    metrics = compute_metrics(
        outcome.log,
        sc.robot,
        tolerance_m=sc.tolerance_m,
        status=outcome.status,
        sim_time_s=outcome.end_time_s,
        wall_time_s=outcome.wall_time_s,
        vcc_infeasible_steps=outcome.vcc_infeasible_steps,
    )
    if metrics["status"] == "ok" and not metrics["reached"]:
        metrics["status"] = "not_reached"
        outcome.status = "not_reached"
        outcome.detail = (
            f"‖k(q) − p_f‖ = {metrics['final_position_error_m']:.4g} m at t = {outcome.end_time_s:.3f} s"
        )
    metrics["status_detail"] = outcome.detail
    metrics["generator"] = sc.generator_name
    return metrics


def write_outputs(outcome: RunOutcome, out_dir: Path, *, save_log: bool = True) -> dict[str, Any]:
    """Write ``log.npz`` (if ``save_log``), then ``metrics.json`` (each atomically); return the metrics.

    The log is written first, so that it survives a failure while computing
    the metrics; such a failure still writes a metrics file saying so.
    """
    from etg_drake.io import save_npz_atomic, write_json_atomic

    out_dir.mkdir(parents=True, exist_ok=True)
    if save_log:
        save_npz_atomic(out_dir / "log.npz", outcome.log)
    try:
        metrics = outcome_metrics(outcome)
    except Exception as err:  # the run's record must not be lost
        metrics = {
            "status": "error",
            "status_detail": f"computing the metrics failed: {type(err).__name__}: {err}; run status was "
            f"{outcome.status} {outcome.detail}".strip(),
            "generator": outcome.built.scenario.generator_name,
            "sim_time_s": outcome.end_time_s,
            "wall_time_s": outcome.wall_time_s,
        }
    write_json_atomic(out_dir / "metrics.json", metrics)
    return metrics


def terminal_progress(label: str) -> Callable[[float, float], None]:
    """A one-line progress bar on stderr."""
    start = time.perf_counter()
    tty = sys.stderr.isatty()
    last = [-1]

    def show(t: float, total: float) -> None:
        frac = t / total
        tenth = int(frac * 10)
        if not tty and tenth == last[0]:
            return
        last[0] = tenth
        bar = "#" * int(frac * 30)
        msg = f"{label} [{bar:<30}] {t:5.2f}/{total:.2f} s sim, {time.perf_counter() - start:5.1f} s wall"
        print(("\r" + msg) if tty else msg, end="" if tty else "\n", file=sys.stderr, flush=True)
        if tty and t >= total - 1e-9:
            print(file=sys.stderr)

    return show


__all__ = [
    "RunOutcome",
    "StopRequest",
    "run",
    "settled_plant_state",
    "stop_on_signals",
    "write_outputs",
]
