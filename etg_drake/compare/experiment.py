"""``etg-drake compare``: plan the offline generators, run every generator on the plant, tabulate.

Generators (docs/compare.md):

* ``tg``, ``etg`` — the paper's generators, and ``etg_timewarp`` (issue 14's), run as ``etg-drake
  simulate`` runs them (the scenario's controller: by default the experiment's, with the joint-level
  tracking loop);
* ``time_optimal`` — the TG's path retimed by TOPP-RA under the wheel-torque margins;
* ``jerk_limited`` — the same path, Ruckig on s, jerk limit a_max / T_j with T_j the period of the
  lowest identified mode, ṡ and s̈ limits bisected; ``jerk_sweep`` — the same for several T_j;
* ``shaped`` / ``shaped_ei`` — the time-optimal s(t) convolved with the ZVD / EI shapers of the
  identified modes, slowed by the bisected factor that keeps the shaped torques inside the margins.

The offline ones are tracked by the experiment's joint-level loop: each is handed to the plant as the
scenario's ``reference: TrajectoryReference`` (:mod:`etg_drake.reference`), a cubic Hermite q(t) through
its samples, whose q̈ DM turns into the feed-forward torque (no generator block).
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from etg_drake.compare.path import GeometricPath, PathDynamics, path_dynamics, tg_path, tip_distance
from etg_drake.compare.retiming import (
    Margins,
    Profile,
    ProfileCheck,
    RuckigProfile,
    bisect_scale,
    check_profile,
    jerk_limited,
    sample,
    time_optimal,
)
from etg_drake.compare.shaping import ShapedProfile, Shaper, convolve, ei_shaper, zvd_shaper
from etg_drake.scenario import Scenario

FloatArray = NDArray[np.float64]

GENERATORS = (
    "tg",
    "etg",
    "etg_timewarp",
    "time_optimal",
    "jerk_limited",
    "jerk_sweep",
    "shaped",
    "shaped_ei",
)
"""What ``--only`` may name; ``jerk_sweep`` is the Pareto sweep of the jerk limit."""
ONLINE = ("tg", "etg", "etg_timewarp")
"""Generators closed on the state (of the reference model, with the experiment's tracking loop)."""
OFFLINE = ("time_optimal", "jerk_limited", "shaped", "shaped_ei")
SWEEP_RAMP_S = (0.01, 0.03, 0.3)
"""Jerk ramp times T_j = a_ref / j_max of the sweep, s (with the default's, the lowest mode's period)."""
TRAJECTORY_DT_S = 1.0e-3
"""Sampling of the offline q(t) handed to the tracking loop, s (the controller period)."""
RUN_TAIL_S = 2.0
"""An offline run goes on this long after its planned end, s: the residual window (1 s after the task
time, which comes before the planned end) then ends ≥ 1 s before the record does, away from the
FFT band-pass's wrap-around at the record's ends."""
DYNAMICS_GRID = 4000
"""Intervals of the grid of s on which a(s), b(s), c₀(s) are tabulated for the bisections."""
BAND_ORDER = 4
"""Order of the Butterworth band-pass of :func:`tip_band` (zero phase: applied twice)."""
MODE_MERGE = 0.03
"""Identified modes whose frequencies differ by less than this fraction are one mode."""


# ---------------------------------------------------------------- modes


def shaping_modes(table: Sequence[dict[str, Any]]) -> list[tuple[float, float]]:
    """(f, ζ) of the distinct identified modes (``ModesResult.table()`` rows), the largest-amplitude row
    of each cluster of frequencies within :data:`MODE_MERGE`, sorted by frequency."""
    rows = sorted(table, key=lambda r: -float(r["amplitude_m_s2"]))
    chosen: list[tuple[float, float]] = []
    for r in rows:
        f = float(r["frequency_hz"])
        if all(abs(f / g - 1.0) > MODE_MERGE for g, _ in chosen):
            chosen.append((f, float(r["damping_ratio"])))
    return sorted(chosen)


def parse_modes(text: str) -> list[tuple[float, float]]:
    """``"13.44:0.114,16.75:0.101"`` → [(13.44, 0.114), (16.75, 0.101)]; ValueError when malformed."""
    out = []
    for item in text.split(","):
        f, _, z = item.partition(":")
        freq, zeta = float(f), float(z)
        if not (freq > 0 and 0 <= zeta < 1 and math.isfinite(freq)):
            raise ValueError(f"mode {item!r}: need f > 0 and 0 <= ζ < 1")
        out.append((freq, zeta))
    if not out:
        raise ValueError("no modes given")
    return sorted(out)


# ---------------------------------------------------------------- planning


@dataclasses.dataclass
class SampledTrajectory:
    """q(t), q̇(t) of an offline motion at the times ``t`` (what a worker process receives)."""

    t: FloatArray
    q: FloatArray
    qdot: FloatArray

    def piecewise(self) -> Any:
        """The cubic Hermite q(t) through the samples (a pydrake PiecewisePolynomial, 9 × 1)."""
        from pydrake.trajectories import PiecewisePolynomial

        return PiecewisePolynomial.CubicHermite(self.t, self.q.T, self.qdot.T)


@dataclasses.dataclass
class Planned:
    """One offline motion: its s(t), how it was made, and its check on the model."""

    name: str
    profile: Profile
    planning_time_s: float
    params: dict[str, Any]
    check: ProfileCheck
    planned_task_time_s: float
    """When the planned tip comes within the task tolerance for good, s."""

    @property
    def duration(self) -> float:
        return float(self.profile.duration)


@dataclasses.dataclass
class Plans:
    path: GeometricPath
    dynamics: PathDynamics
    margins: Margins
    plans: dict[str, Planned]
    """By name; the sweep's are ``jerk_sweep_<T_j in ms>ms``."""
    timings_s: dict[str, float]


def trajectory_of(path: GeometricPath, profile: Profile, dt: float = TRAJECTORY_DT_S) -> SampledTrajectory:
    """q(t) = q(s(t)) and q̇ = q'(s) ṡ sampled every ``dt``."""
    t, s, sd, _ = sample(profile, dt)
    return SampledTrajectory(t, path(s), path(s, 1) * sd[:, None])


def _planned(
    name: str,
    profile: Profile,
    started: float,
    params: dict[str, Any],
    sc: Scenario,
    ctx: Plans,
    samples: tuple[FloatArray, FloatArray, FloatArray] | None = None,
) -> Planned:
    elapsed = time.perf_counter() - started
    t, s, sd, sdd = sample(profile, TRAJECTORY_DT_S)
    s_chk, sd_chk, sdd_chk = samples if samples is not None else (s, sd, sdd)
    check = check_profile(ctx.path, ctx.dynamics.model, ctx.margins, sc.robot, s_chk, sd_chk, sdd_chk)
    far = np.nonzero(tip_distance(ctx.path, s, sc.target_array, sc.robot) >= sc.tolerance_m)[0]
    t_task = float(t[min(far[-1] + 1, t.size - 1)]) if far.size else 0.0
    return Planned(name, profile, elapsed, params, check, t_task)


def plan_offline(
    sc: Scenario, modes: Sequence[tuple[float, float]], names: Sequence[str], log: Callable[[str], None]
) -> Plans:
    """Every offline motion ``names`` asks for (the time-optimal one always: the others build on it)."""
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    path = tg_path(sc.q0_array, sc.target_array, sc.robot, sc.controller)
    from etg_drake.plant.rigid_model import RigidModel

    model = RigidModel(sc.robot, sc.plant)
    dyn = path_dynamics(path, model, np.linspace(0.0, path.length, DYNAMICS_GRID + 1))
    timings["path"] = time.perf_counter() - t0
    log(
        f"path: L = {path.length:.2f} (arc length in q), ideal TG {path.ideal_time_s:.2f} s, "
        f"{timings['path']:.1f} s"
    )
    ctx = Plans(path, dyn, Margins.of(sc.controller), {}, timings)
    t0 = time.perf_counter()
    to = time_optimal(path, dyn, ctx.margins)
    ctx.plans["time_optimal"] = _planned(
        "time_optimal", to, t0, {"grid": int(to.sdd.size)}, sc, ctx, samples=to.fine_samples()
    )
    v_ref, a_ref = float(np.max(to.sd)), float(np.max(np.abs(to.sdd)))
    f_low = min(f for f, _ in modes)
    ramps: list[tuple[str, float]] = []
    if "jerk_limited" in names:
        ramps.append(("jerk_limited", 1.0 / f_low))
    if "jerk_sweep" in names:
        ramps += [(f"jerk_sweep_{round(1000 * r)}ms", r) for r in SWEEP_RAMP_S]
    for name, ramp in ramps:
        t0 = time.perf_counter()
        bis = jerk_limited(path, dyn, ctx.margins, v_ref, a_ref, a_ref / ramp)
        p = bis.profile
        assert isinstance(p, RuckigProfile)
        params: dict[str, Any] = {
            "ramp_time_s": ramp,
            "v_max": p.v_max,
            "a_max": p.a_max,
            "j_max": p.j_max,
            "scale": bis.scale,
        }
        ctx.plans[name] = _planned(name, p, t0, params, sc, ctx)
    for name, design in (("shaped", zvd_shaper), ("shaped_ei", ei_shaper)):
        if name not in names:
            continue
        t0 = time.perf_counter()
        shaper: Shaper = convolve([design(f, z) for f, z in modes])
        bis = bisect_scale(lambda k, sh=shaper: ShapedProfile(to, sh, k), dyn, ctx.margins, 1.0)  # type: ignore[misc]
        params = {
            "modes": [[f, z] for f, z in modes],
            "impulses": int(shaper.amplitudes.size),
            "shaper_duration_s": shaper.duration,
            "time_scale": bis.scale,
        }
        ctx.plans[name] = _planned(name, bis.profile, t0, params, sc, ctx)
    for pl in ctx.plans.values():
        log(
            f"{pl.name}: planned {pl.duration:.3f} s (task {pl.planned_task_time_s:.3f} s), model τ/margin "
            f"≤ {pl.check.margin_usage_max:.4f}, |A q̇| ≤ {pl.check.pfaffian_residual_max:.1e}, "
            f"{pl.planning_time_s:.1f} s"
        )
    timings["planning"] = sum(pl.planning_time_s for pl in ctx.plans.values())
    return ctx


# ---------------------------------------------------------------- running


@dataclasses.dataclass
class RunTask:
    name: str
    scenario: Scenario
    trajectory: SampledTrajectory | None
    duration: float
    out_dir: Path


def controller_step_time(built: Any, context: Any, n: int = 200) -> float:
    """Mean wall time of one evaluation of the controller's output τ (DM's port) at the run's last
    state, s.  Each time the whole diagram's discrete state is re-set to its value (the held robot
    state, the reference model's, the integrators'), so that every block of the τ chain — the
    generator on the reference model included — is recomputed; the update events are not counted."""
    xd = context.get_discrete_state().Clone()
    dm = built.blocks["dm"]
    dctx = dm.GetMyContextFromRoot(context)
    port = dm.GetOutputPort("tau")
    port.Eval(dctx)
    t0 = time.perf_counter()
    for _ in range(n):
        context.SetDiscreteState(xd)
        port.Eval(dctx)
    return (time.perf_counter() - t0) / n


def run_task(task: RunTask) -> dict[str, Any]:
    """One closed-loop run: its metrics (with the log's τ rate and the controller's compute per step)."""
    from etg_drake.io import write_json_atomic
    from etg_drake.simulate import run, write_outputs

    sc = dataclasses.replace(task.scenario, duration=task.duration)
    if task.trajectory is not None:
        from etg_drake.reference import TrajectoryReference

        sc = dataclasses.replace(sc, reference=TrajectoryReference(trajectory=task.trajectory.piecewise()))
    outcome = run(sc)
    outcome.log["generator"] = np.asarray(task.name)
    metrics = write_outputs(outcome, task.out_dir)
    metrics["generator"] = task.name
    metrics.update(tau_rate_figures(outcome.log))
    from etg_drake.metrics import RESIDUAL_WINDOW_S

    metrics["residual_band_rms"] = residual_band_rms(
        outcome.log, metrics.get("task_time_s"), RESIDUAL_WINDOW_S
    )
    metrics["controller_step_s"] = controller_step_time(
        outcome.built, outcome.simulator.get_mutable_context()
    )
    write_json_atomic(task.out_dir / "metrics.json", metrics)
    return {"metrics": metrics, "log": outcome.log}


def tip_band(log: dict[str, Any]) -> tuple[FloatArray, FloatArray]:
    """(t, a_band): the 10–20 Hz band (X, Y, Z) of the gravity-removed tip acceleration by a
    4th-order Butterworth band-pass run forwards and backwards (zero phase) over the whole record.

    Not the FFT mask of :func:`etg_drake.analysis.band_pass` (the metrics' band RMS): that one is
    exact for an RMS over a whole record, but its brick-wall response rings like 1/t, so a large
    transient (the TG's start, 1.2 m/s² in the band) leaks seconds away into a 1 s window after the
    task time; the Butterworth's impulse response dies out within ≈ 0.3 s (docs/compare.md)."""
    from scipy.signal import butter, sosfiltfilt

    from etg_drake.analysis import VIBRATION_BAND_HZ, gravity_removed, uniform_samples
    from etg_drake.metrics import link4_pitch, signal

    ta, acc = signal(log, "accel", 3)
    if ta.size < 64:
        return np.zeros(0), np.zeros((0, 3))
    pitch = link4_pitch(log, ta)
    tu, xu, dt = uniform_samples(ta, gravity_removed(acc, ta, pitch=pitch))
    sos = butter(BAND_ORDER, VIBRATION_BAND_HZ, btype="bandpass", fs=1.0 / dt, output="sos")
    return tu, np.asarray(sosfiltfilt(sos, xu, axis=0), dtype=float)


def residual_band_rms(log: dict[str, Any], t_task: Any, window: float) -> list[float] | None:
    """RMS per axis of :func:`tip_band` over [t_task, t_task + window], m/s² (None if not reached or the
    record is too short).  Filtered over the whole record and then windowed, unlike the metrics'
    ``residual_band_accel_rms`` (FFT band inside the window, whose two ends the FFT wraps onto each
    other: harmless when the robot rests at the task time, dominant when it still brakes then, as
    every offline motion does; docs/compare.md)."""
    if not isinstance(t_task, float) or not math.isfinite(t_task):
        return None
    t, band = tip_band(log)
    if t.size == 0 or t[-1] < t_task + window:
        return None
    w = (t >= t_task) & (t <= t_task + window)
    return [float(v) for v in np.sqrt(np.mean(band[w] ** 2, axis=0))]


def tau_rate_figures(log: dict[str, Any]) -> dict[str, Any]:
    """Peak and RMS of the limited wheel torques' rate dτ/dt from the logged τ (per step), N·m/s."""
    from etg_drake.metrics import limited_controls, signal

    t, tau = signal(log, "tau")
    if t.size < 2:
        return {"tau_rate_peak": None, "tau_rate_rms": None}
    index, *_ = limited_controls(log)
    rate = np.diff(tau[:, index], axis=0) / np.diff(t)[:, None]
    return {"tau_rate_peak": float(np.max(np.abs(rate))), "tau_rate_rms": float(np.sqrt(np.mean(rate**2)))}


def _failed(name: str, status: str, detail: str) -> dict[str, Any]:
    return {"metrics": {"status": status, "status_detail": detail, "generator": name}, "log": {}}


def run_all(tasks: Sequence[RunTask], jobs: int, log: Callable[[str], None]) -> dict[str, dict[str, Any]]:
    """Run the tasks on ``jobs`` worker processes (1: in this process); results by name.

    On Ctrl-C the runs under way end as ``interrupted`` when the signal reaches them inside the
    simulation (``simulate.run`` catches it and still writes their logs and metrics); a worker still
    starting up is lost, and every run without a result gets an ``interrupted`` row, so that
    compare.json still says how every generator ended."""
    results: dict[str, dict[str, Any]] = {}
    if jobs <= 1:
        for task in tasks:
            t0 = time.perf_counter()
            results[task.name] = run_task(task)
            log(f"{task.name}: {results[task.name]['metrics']['status']}, {time.perf_counter() - t0:.1f} s")
            if results[task.name]["metrics"]["status"] == "interrupted":
                break
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        t0 = time.perf_counter()
        pool = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"))
        futures = {pool.submit(run_task, task): task.name for task in tasks}
        try:
            for fut in as_completed(futures):
                name = futures[fut]
                try:
                    results[name] = fut.result()
                except Exception as err:  # a crashed worker: the row says so
                    results[name] = _failed(name, "error", f"{type(err).__name__}: {err}")
                log(f"{name}: {results[name]['metrics']['status']} (at {time.perf_counter() - t0:.1f} s)")
        except KeyboardInterrupt:
            log("interrupted: the runs under way stop, the others are not started")
            pool.shutdown(wait=True, cancel_futures=True)
            for fut, name in futures.items():
                if name not in results and fut.done() and not fut.cancelled() and fut.exception() is None:
                    results[name] = fut.result()
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    for task in tasks:
        if task.name not in results:
            results[task.name] = _failed(task.name, "interrupted", "not run: interrupted before it started")
    return results


# ---------------------------------------------------------------- the rows


ROW_KEYS = (
    "generator",
    "status",
    "task_time_s",
    "task_time_ratio",
    "planned_duration_s",
    "planned_task_time_s",
    "tau_peak_wheels",
    "tau_limit_excess",
    "tau_margin_excess",
    "tip_accel_band_10_20hz",
    "residual_vibration",
    "residual_tip_deflection_rms_m",
    "tau_rate_peak",
    "tau_rate_rms",
    "model_margin_usage",
    "controller_step_s",
    "planning_time_s",
    "wall_time_s",
)
"""The columns of compare.json's rows, in order (``params`` and ``status_detail`` follow)."""


def make_row(name: str, metrics: dict[str, Any], plan: Planned | None, t_ref: float | None) -> dict[str, Any]:
    """One row of compare.json from a run's metrics (and its plan, for an offline generator).

    ``residual_vibration`` is ‖``residual_band_rms``‖ (X, Y, Z; :func:`residual_band_rms`): the 10–20 Hz
    band of the tip acceleration over the second after the task time, m/s².  ``task_time_ratio`` is the
    task time over the time-optimal plan's task time ``t_ref`` (the physical limit on this path)."""
    band = metrics.get("residual_band_rms")
    resid = float(np.linalg.norm(band)) if band and all(v is not None for v in band) else None
    tt = metrics.get("task_time_s")
    peak = metrics.get("tau_peak") or [None, None]
    row: dict[str, Any] = {
        "generator": name,
        "status": metrics.get("status"),
        "task_time_s": tt,
        "task_time_ratio": tt / t_ref if isinstance(tt, float) and t_ref else None,
        "planned_duration_s": plan.duration if plan else None,
        "planned_task_time_s": plan.planned_task_time_s if plan else None,
        "tau_peak_wheels": peak[:2],
        "tau_limit_excess": metrics.get("tau_limit_excess"),
        "tau_margin_excess": metrics.get("tau_margin_excess"),
        "tip_accel_band_10_20hz": metrics.get("tip_accel_band_10_20hz"),
        "residual_vibration": resid,
        "residual_tip_deflection_rms_m": metrics.get("residual_tip_deflection_rms_m"),
        "tau_rate_peak": metrics.get("tau_rate_peak"),
        "tau_rate_rms": metrics.get("tau_rate_rms"),
        "model_margin_usage": plan.check.margin_usage_max if plan else None,
        "controller_step_s": metrics.get("controller_step_s"),
        "planning_time_s": plan.planning_time_s if plan else None,
        "wall_time_s": metrics.get("wall_time_s"),
        "params": plan.params if plan else {},
        "status_detail": metrics.get("status_detail", ""),
    }
    return row


def _f(x: Any, spec: str) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    if isinstance(x, list | tuple):
        return " / ".join(_f(v, spec) for v in x)
    return format(x, spec)


NUMERICAL_ZERO = 1e-9
"""A residual vibration below this, m/s², is printed as "< 1e-9": what is left there is rounding in
the simulation (≈ 1e-13 for the TG and ETG), not a figure to compare."""


def _residual(x: Any) -> str:
    return f"< {NUMERICAL_ZERO:.0e}" if isinstance(x, float) and x < NUMERICAL_ZERO else _f(x, ".2e")


def table(rows: Sequence[dict[str, Any]]) -> str:
    """compare.md's table."""
    head = (
        "| generator | status | task time, s | / time-optimal | planned, s | peak wheel τ, N·m | "
        "limit excess, N·m | 10–20 Hz X / Y / Z, m/s² | residual, m/s² | τ rate peak / RMS, N·m/s | "
        "model τ/margin | controller µs/step |"
    )
    lines = [head, "|" + "---|" * 12]
    for r in rows:
        cs = r.get("controller_step_s")
        step = cs * 1e6 if isinstance(cs, float) else None
        lines.append(
            f"| {r.get('generator')} | {r.get('status')} | {_f(r.get('task_time_s'), '.3f')} | "
            f"{_f(r.get('task_time_ratio'), '.3f')} | {_f(r.get('planned_duration_s'), '.3f')} | "
            f"{_f(r.get('tau_peak_wheels'), '.3f')} | {_f(r.get('tau_limit_excess'), '.3f')} | "
            f"{_f(r.get('tip_accel_band_10_20hz'), '.4f')} | {_residual(r.get('residual_vibration'))} | "
            f"{_f(r.get('tau_rate_peak'), '.1f')} / {_f(r.get('tau_rate_rms'), '.2f')} | "
            f"{_f(r.get('model_margin_usage'), '.4f')} | {_f(step, '.0f')} |"
        )
    return "\n".join(lines)


# ---------------------------------------------------------------- the command


@dataclasses.dataclass
class CompareResult:
    rows: list[dict[str, Any]]
    timings_s: dict[str, float]
    files: list[Path]
    status: str


def default_jobs() -> int:
    return max(1, min(2, os.cpu_count() or 1))


def run_compare(
    scenario: Scenario,
    out_dir: Path,
    *,
    only: Sequence[str] = GENERATORS,
    modes: Sequence[tuple[float, float]] | None = None,
    jobs: int = 1,
    replay: bool = True,
    log: Callable[[str], None] = print,
) -> CompareResult:
    """Plan, run and tabulate the generators ``only`` on ``scenario``; write everything into ``out_dir``."""
    from etg_drake.io import write_json_atomic, write_text_atomic

    out_dir.mkdir(parents=True, exist_ok=True)
    wall0 = time.perf_counter()
    timings: dict[str, float] = {}
    try:  # the modes and the plans: a Ctrl-C here still leaves a compare.json saying so
        if modes is None:
            from etg_drake.modes import identify_modes

            t0 = time.perf_counter()
            result = identify_modes(dataclasses.replace(scenario, generator="tg"))
            modes = shaping_modes(result.table())
            timings["modes"] = time.perf_counter() - t0
            write_json_atomic(out_dir / "modes.json", result.to_json())
            log(f"modes: {', '.join(f'{f:.2f} Hz ζ {z:.3f}' for f, z in modes)} ({timings['modes']:.1f} s)")
        offline = [n for n in only if n in OFFLINE or n == "jerk_sweep"]
        plans = plan_offline(scenario, modes, offline, log) if offline else None
        if plans is not None:
            timings.update({f"plan_{k}": v for k, v in plans.timings_s.items()})
    except KeyboardInterrupt:
        rows = [
            {"generator": n, "status": "interrupted", "status_detail": "interrupted while planning"}
            for n in only
        ]
        files = [write_json_atomic(out_dir / "compare.json", rows)]
        files.append(write_json_atomic(out_dir / "timings.json", {"status": "interrupted", **timings}))
        return CompareResult(rows, timings, files, "interrupted")
    tasks: list[RunTask] = []
    for name in ONLINE:
        if name in only:
            sc = dataclasses.replace(scenario, generator=name)
            tasks.append(RunTask(name, sc, None, scenario.duration, out_dir / name))
    if plans is not None:
        for name, plan in plans.plans.items():
            wanted = name in only or (name.startswith("jerk_sweep_") and "jerk_sweep" in only)
            if not wanted:
                continue
            sc = dataclasses.replace(scenario, generator="tg")
            traj = trajectory_of(plans.path, plan.profile)
            tasks.append(RunTask(name, sc, traj, plan.duration + RUN_TAIL_S, out_dir / name))
    t0 = time.perf_counter()
    results = run_all(tasks, jobs, log)
    timings["runs"] = time.perf_counter() - t0
    t_ref = plans.plans["time_optimal"].planned_task_time_s if plans is not None else None
    rows = [
        make_row(t.name, results[t.name]["metrics"], plans.plans.get(t.name) if plans else None, t_ref)
        for t in tasks
    ]
    files = [write_json_atomic(out_dir / "compare.json", rows)]
    files.append(write_text_atomic(out_dir / "compare.md", table(rows) + "\n"))
    t0 = time.perf_counter()
    from etg_drake.compare.figures import pareto_figure, time_series_figure

    logs = {t.name: results[t.name]["log"] for t in tasks if results[t.name]["log"]}
    files.append(pareto_figure(rows, out_dir / "pareto.png"))
    tasks_t = {r["generator"]: r["task_time_s"] for r in rows}
    files.append(time_series_figure(logs, tasks_t, out_dir / "time_series.png"))
    if replay and logs:
        from etg_drake.compare.figures import write_side_by_side_replay

        main = {n: lg for n, lg in logs.items() if not n.startswith("jerk_sweep_")}
        files.append(write_side_by_side_replay(main, scenario, out_dir / "replay.html"))
    timings["outputs"] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - wall0
    status = "ok" if all(r["status"] == "ok" for r in rows) else "failed"
    if any(r["status"] == "interrupted" for r in rows):
        status = "interrupted"
    files.append(write_json_atomic(out_dir / "timings.json", {"status": status, "jobs": jobs, **timings}))
    return CompareResult(rows, timings, files, status)
