"""Tests of etg_drake.metrics and etg_drake.io on signals with known answers."""

from __future__ import annotations

import json
import math
import threading
from pathlib import Path

import numpy as np
import pytest
from synthetic_log import Q0, crossing_time, make_synthetic_log

from etg_drake import io as etg_io
from etg_drake.metrics import (
    DEFAULT_TOLERANCE_M,
    METRIC_KEYS,
    amplitude_spectrum,
    band_rms,
    compute_metrics,
    first_reach_time,
    gravity_in_sensor,
    gravity_removed,
    limit_excess,
    rms,
    safety_margins,
    task_time,
    tip_accel_figures,
    u_recovery_by_headroom,
    uniform_samples,
)
from etg_drake.model.kinematics import manipulability
from etg_drake.params import ControllerParams, RobotParams

T2 = np.arange(0.0, 2.0, 1e-3)  # 2000 samples: 0.5 Hz bins, so 5 and 15 Hz fall on bins


def _sine(f: float, a: float, t: np.ndarray = T2, phase: float = 0.3) -> np.ndarray:
    return a * np.sin(2.0 * math.pi * f * t + phase)


# ------------------------------------------------------------------ spectrum


def test_spectrum_peak_of_a_15hz_sine_is_its_amplitude() -> None:
    x = _sine(15.0, 0.7) + 2.0  # an offset too: the mean is removed
    freqs, amp = amplitude_spectrum(T2, x)
    k = int(np.argmax(amp))
    assert freqs[k] == pytest.approx(15.0)
    assert amp[k] == pytest.approx(0.7, rel=0.02)
    assert amp[0] < 1e-6  # mean removed (the window leaves a trace)
    assert freqs[1] - freqs[0] == pytest.approx(0.5)
    assert freqs[-1] == pytest.approx(500.0)


def test_spectrum_between_bins_loses_at_most_the_hann_scalloping() -> None:
    t = np.arange(0.0, 2.3, 1e-3)  # 15 Hz falls half-way between bins: the worst case
    _, amp = amplitude_spectrum(t, _sine(15.0, 1.0, t))
    assert 0.84 < amp.max() < 1.0


def test_padded_spectrum_keeps_a_transient_at_the_start() -> None:
    t = np.arange(0.0, 12.0, 1e-3)
    burst = np.where(t < 0.5, _sine(15.0, 1.0, t, phase=0.0), 0.0)  # vibration in the first 0.5 s only
    f, plain = amplitude_spectrum(t, burst)
    fp, padded = amplitude_spectrum(t, burst, pad_s=12.0)
    band, band_p = (f >= 10) & (f <= 20), (fp >= 10) & (fp <= 20)
    assert plain[band].max() < 1e-3  # the Hann window hides it
    # Padded: the burst keeps ≥ 75 % weight; its peak ≈ A · 0.5 s / 36 s · 0.75 / 0.5 (Hann's mean).
    assert padded[band_p].max() == pytest.approx(1.0 * 0.5 / 36.0 * 0.75 / 0.5, rel=0.1)
    _, whole = amplitude_spectrum(T2, _sine(15.0, 1.0), pad_s=2.0)
    assert whole.max() == pytest.approx(1.0 / 3.0 + math.sqrt(3.0) / (2.0 * math.pi), rel=0.02)  # 0.61 A


def test_spectrum_columns_and_nonuniform_times() -> None:
    rng = np.random.default_rng(0)
    t = np.sort(T2 + rng.uniform(-2e-4, 2e-4, T2.size))
    x = np.stack([_sine(15.0, 0.5, t), _sine(5.0, 2.0, t), np.zeros_like(t)], axis=1)
    freqs, amp = amplitude_spectrum(t, x)
    assert amp.shape == (freqs.size, 3)
    assert freqs[np.argmax(amp[:, 0])] == pytest.approx(15.0, abs=0.5)
    assert amp[:, 0].max() == pytest.approx(0.5, rel=0.02)
    assert amp[:, 1].max() == pytest.approx(2.0, rel=0.02)
    assert amp[:, 2].max() == 0.0


def test_uniform_samples_drops_repeated_times_and_resamples() -> None:
    t = np.array([0.0, 0.001, 0.001, 0.002, 0.0035, 0.004])
    x = np.array([0.0, 1.0, 1.0, 2.0, 3.5, 4.0])
    tu, xu, dt = uniform_samples(t, x)
    assert dt == pytest.approx(1e-3)
    np.testing.assert_allclose(tu, [0.0, 0.001, 0.002, 0.003, 0.004])
    np.testing.assert_allclose(xu, [0.0, 1.0, 2.0, 3.0, 4.0])


# ------------------------------------------------------------------ band RMS and RMS


def test_band_rms_of_sines() -> None:
    a = 0.8
    assert band_rms(T2, _sine(15.0, a), 10.0, 20.0) == pytest.approx(a / math.sqrt(2.0), rel=1e-9)
    assert band_rms(T2, _sine(5.0, a), 10.0, 20.0) < 1e-9
    both = _sine(15.0, a) + _sine(5.0, 3.0)
    assert band_rms(T2, both, 10.0, 20.0) == pytest.approx(a / math.sqrt(2.0), rel=1e-9)


def test_band_rms_is_the_rms_of_the_band_limited_signal_and_parseval_over_all() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(size=T2.size)
    spec = np.fft.rfft(x - x.mean())
    f = np.fft.rfftfreq(T2.size, 1e-3)
    limited = np.fft.irfft(spec * ((f >= 10.0) & (f <= 20.0)), n=T2.size)
    assert band_rms(T2, x, 10.0, 20.0) == pytest.approx(rms(limited), rel=1e-9)
    assert band_rms(T2, x, 0.0, 1e9) == pytest.approx(x.std(), rel=1e-9)
    cols = band_rms(T2, np.stack([x, 2 * x], axis=1), 10.0, 20.0)
    np.testing.assert_allclose(cols, [rms(limited), 2 * rms(limited)], rtol=1e-9)


def test_rms() -> None:
    assert rms([3.0, -3.0, 3.0, -3.0]) == pytest.approx(3.0)
    np.testing.assert_allclose(rms(np.array([[1.0, 2.0], [-1.0, 2.0]])), [1.0, 2.0])
    assert rms(_sine(15.0, 2.0)) == pytest.approx(math.sqrt(2.0), rel=1e-9)


# ------------------------------------------------------------------ task time


def test_task_time_of_an_exponential_decay_is_the_analytic_crossing() -> None:
    d0, tc, tol = 1.2, 0.9, DEFAULT_TOLERANCE_M
    t = np.arange(0.0, 10.0, 1e-3)
    dist = d0 * np.exp(-t / tc)
    expected = crossing_time(d0, tc, tol)  # 0.9 ln(1.2 / 0.0037) = 5.2059 s
    got = task_time(t, dist, tol)
    assert expected <= got <= expected + 1e-3
    assert first_reach_time(t, dist, tol) == got  # monotonic: both readings agree


def test_task_time_stays_below_vs_first_reach_under_overshoot() -> None:
    t = np.arange(0.0, 10.0, 1e-3)
    dist = np.abs(np.exp(-t / 1.5) * np.cos(1.2 * t))  # dips below, comes back above, decays
    tol = 0.05
    first, stay = first_reach_time(t, dist, tol), task_time(t, dist, tol)
    assert first < stay
    assert np.all(dist[t >= stay] < tol)
    assert dist[t < stay][-1] >= tol
    assert math.isnan(task_time(t, np.ones_like(t), tol))
    assert math.isnan(first_reach_time(t, np.ones_like(t), tol))
    assert task_time(t, np.zeros_like(t), tol) == 0.0


# ------------------------------------------------------------------ gravity


def test_gravity_in_sensor_matches_the_plant_accelerometer() -> None:
    """The sign of the pitch model against the simulated sensor (rigid arm, joints locked, at rest)."""
    from pydrake.systems.analysis import Simulator

    from etg_drake.plant.params import PlantParams
    from etg_drake.plant.sdf import ARM_JOINTS
    from etg_drake.plant.youbot import build_plant_diagram

    diagram, yb = build_plant_diagram(params=PlantParams(rigid_arm=True), accelerometer=True)
    ctx = diagram.CreateDefaultContext()
    pc = yb.plant.GetMyMutableContextFromRoot(ctx)
    q = Q0.copy()
    q[2] = 0.4  # platform yaw does not matter
    q[5:9] += [0.3, 0.2, 0.1, 0.0]  # β = q₂ + q₃ + q₄ = 0.3 rad, link 4 tipped down
    yb.plant.SetPositionsAndVelocities(pc, yb.from_paper(q, np.zeros(9)))
    diagram.get_input_port(0).FixValue(ctx, np.zeros(6))
    for name in ARM_JOINTS:
        yb.plant.GetJointByName(name).Lock(pc)
    Simulator(diagram, ctx).AdvanceTo(0.4)
    assert yb.accelerometer is not None
    reading = yb.accelerometer.logger.FindLog(ctx).data()[:, -50:].mean(axis=1)
    np.testing.assert_allclose(reading, gravity_in_sensor([0.3])[0], atol=5e-3)
    assert reading[0] < -2.0  # −g sin β


def test_gravity_removed_with_and_without_the_arm_pitch() -> None:
    t = np.arange(0.0, 4.0, 1e-3)
    pitch = np.where(t < 1.0, 0.0, 0.2 * np.minimum(t - 1.0, 1.0))  # the arm tips 0.2 rad from t = 1 s
    motion = np.stack(
        [0.5 * np.exp(-t), 0.3 * np.exp(-t), np.zeros_like(t)], axis=1
    )  # accelerating from t = 0
    vib = np.stack([_sine(15.0, 0.3, t), _sine(12.0, 0.2, t), _sine(17.0, 0.4, t)], axis=1)
    accel = gravity_in_sensor(pitch) + motion + vib
    clean = gravity_removed(accel, t, pitch=pitch)
    np.testing.assert_allclose(clean, motion + vib, atol=1e-12)
    static = gravity_removed(accel)  # β = 0: only the +g on Z; the pitch's gravity shift remains in X
    left = static - motion - vib
    np.testing.assert_allclose(left[t > 2.0, 0], -9.81 * math.sin(0.2), rtol=1e-12)
    np.testing.assert_allclose(left[t > 2.0, 2], 9.81 * (math.cos(0.2) - 1.0), rtol=1e-12)
    np.testing.assert_allclose(static[t < 1.0], clean[t < 1.0], atol=1e-12)
    bias = np.array([0.01, -0.02, 0.03])
    np.testing.assert_allclose(gravity_removed(accel + bias, pitch=pitch, bias=bias), clean, atol=1e-12)
    figs = tip_accel_figures(t, accel - motion, pitch=pitch)
    np.testing.assert_allclose(figs.rms, [0.3, 0.2, 0.4] / np.sqrt(2.0), rtol=0.01)
    np.testing.assert_allclose(figs.band_rms, [0.3, 0.2, 0.4] / np.sqrt(2.0), rtol=1e-3)
    np.testing.assert_allclose(figs.peak, np.max(np.abs(vib), axis=0))


# ------------------------------------------------------------------ limits


def test_safety_margins_eq19_and_limit_excess() -> None:
    lo, hi = safety_margins(np.array([-0.2, -1.0]), np.array([0.2, 3.0]), 0.1)
    np.testing.assert_allclose(lo, [-0.18, -0.8])
    np.testing.assert_allclose(hi, [0.18, 2.8])
    values = np.array([[0.1, 0.0], [0.25, -0.9], [-0.21, 3.5]])
    assert limit_excess(values, [-0.2, -1.0], [0.2, 3.0]) == pytest.approx(0.5)
    assert limit_excess(values[:, :1], [-0.2], [0.2]) == pytest.approx(0.05)
    assert limit_excess(values[:1], [-0.2, -1.0], [0.2, 3.0]) == 0.0
    on_margin = 0.18 + 1e-16  # a control put exactly on its margin by a u·a + b that rounds past it
    assert limit_excess(np.array([[on_margin]]), [-0.18], [0.18]) == 0.0


def test_u_recovery_by_headroom_sorts_eq21_s_rise_by_the_margins() -> None:
    """u rising by Eq. (21) exactly, the wheels on their margin for 2 s, then far from it: the far class
    follows Eq. (21) and its ρ is Eq. (22)'s at the tip's distance D e^(−t/T); the near class is held."""
    ctrl, robot = ControllerParams(), RobotParams()
    t = np.arange(0.0, 6.0 + 5e-4, 1e-3)
    rho = ctrl.rho_max - (ctrl.rho_max - ctrl.rho_min) * np.exp(-1.0 * np.exp(-t / 2.0))  # D = 1 m, T = 2 s
    u = np.where(t < 2.0, 0.1 + 0.01 * t, 0.0)  # held on the margin: +0.01 1/s
    for i in range(1, t.size):  # then Eq. (21), u̇ = (1 − u)/ρ, integrated exactly over each step
        if t[i] >= 2.0:
            u[i] = 1.0 - (1.0 - u[i - 1]) * math.exp(-(t[i] - t[i - 1]) / rho[i])

    def tau(t: np.ndarray) -> np.ndarray:
        out = np.zeros((t.size, 6))
        out[:, 0] = np.where(t < 2.0, 0.175, 0.05)  # headroom 1 − 0.175/0.18 = 3 %, then 72 %
        return out

    log = make_synthetic_log(duration=6.0, distance0=1.0, decay_s=2.0, tau=tau, u=lambda _: u)
    by = u_recovery_by_headroom(log, robot, ctrl)
    far, near = by["far"], by["near"]
    assert near["samples"] == 2000 and far["samples"] == t.size - 2000  # u < 1 to the end
    assert near["u_dot"] == pytest.approx(0.01, rel=0.01)  # its last sample differences across 2 s
    assert near["u"] == pytest.approx(0.11, rel=1e-3)
    assert far["u_dot"] == pytest.approx(far["eq21_u_dot"], rel=2e-3)  # the far class follows Eq. (21)
    assert far["rho"] == pytest.approx(float(np.mean(rho[t >= 2.0])), rel=1e-3)
    assert near["rho"] == pytest.approx(float(np.mean(rho[t < 2.0])), rel=1e-3)
    assert near["eq21_u_dot"] > 3 * near["u_dot"]  # what Eq. (21) would do, were u not held


# ------------------------------------------------------------------ metrics


def _tau_with_excursions(t: np.ndarray) -> np.ndarray:
    tau = np.zeros((t.size, 6))
    tau[:, 0] = 0.1
    tau[np.argmin(np.abs(t - 1.0)), 0] = 0.26  # 0.06 past τ_max, 0.08 past τ_ε,max = 0.18
    tau[:, 1] = -0.1
    tau[np.argmin(np.abs(t - 2.0)), 1] = -0.25  # 0.05 past τ_min, 0.07 past τ_ε,min
    tau[:, 3] = -5.0  # an arm control: not limited, counts only in the peaks
    return tau


def test_metrics_keys_and_values_on_a_synthetic_log() -> None:
    robot = RobotParams()
    log = make_synthetic_log(
        generator="etg",
        duration=8.0,
        distance0=1.0,
        decay_s=1.0,
        tau=_tau_with_excursions,
        accel_sines=[(1, 15.0, 0.4), (2, 5.0, 1.0)],
    )
    m = compute_metrics(log, robot, status="ok", wall_time_s=1.5, vcc_infeasible_steps=3)
    assert list(m)[: len(METRIC_KEYS)] == list(METRIC_KEYS)
    json.dumps(m, allow_nan=False)  # plain JSON
    assert m["status"] == "ok" and m["generator"] == "etg"
    expected_tt = crossing_time(1.0, 1.0, DEFAULT_TOLERANCE_M)  # 5.60 s
    assert expected_tt <= m["task_time_s"] <= expected_tt + 1e-3
    assert m["reached"] is True
    assert m["final_position_error_m"] == pytest.approx(math.exp(-8.0), rel=1e-6)
    assert m["tau_peak"] == pytest.approx([0.26, 0.25, 0.0, 5.0, 0.0, 0.0])
    assert m["tau_limit_excess"] == pytest.approx(0.06)
    assert m["tau_margin_excess"] == pytest.approx(0.08)
    assert m["u_initial"] == pytest.approx(0.05)
    assert m["u_min"] == pytest.approx(0.05)
    assert m["vcc_infeasible_steps"] == 3
    assert m["nonholonomic_residual_max"] < 1e-12
    assert m["manipulability_initial"] == pytest.approx(manipulability(Q0[5:9], robot))
    assert m["manipulability_final"] == pytest.approx(m["manipulability_initial"])
    margin = min(np.min(Q0[5:9] - robot.q_arm_lower), np.min(np.array(robot.q_arm_upper) - Q0[5:9]))
    assert m["joint_limit_margin_min_rad"] == pytest.approx(margin)
    assert m["tip_accel_rms"] == pytest.approx([0.0, 0.4 / math.sqrt(2), 1.0 / math.sqrt(2)], abs=2e-3)
    assert m["tip_accel_band_10_20hz"] == pytest.approx([0.0, 0.4 / math.sqrt(2), 0.0], abs=2e-3)
    assert m["sim_time_s"] == pytest.approx(8.0)
    assert m["wall_time_s"] == 1.5
    assert m["task_time_first_reach_s"] == m["task_time_s"]


def test_metrics_limit_excess_zero_inside_and_residual_and_not_reached() -> None:
    log = make_synthetic_log(generator="tg", duration=3.0, lateral_speed=0.01)
    log["limited_index"] = np.array([0])
    log["tau_min"], log["tau_max"] = np.array([-0.2]), np.array([0.2])
    m = compute_metrics(log, RobotParams())
    assert m["tau_limit_excess"] == 0.0 and m["tau_margin_excess"] == 0.0
    assert m["u_initial"] == 1.0 and m["u_min"] == 1.0 and m["generator"] == "tg"
    assert m["nonholonomic_residual_max"] == pytest.approx(0.01)  # the ẏ_c row
    assert m["reached"] is False and m["task_time_s"] is None  # NaN → null
    assert m["final_position_error_m"] > DEFAULT_TOLERANCE_M


def test_metrics_of_a_log_without_signals_is_null_not_an_error() -> None:
    m = compute_metrics(
        {"target": np.zeros(3), "generator": np.asarray("tg")}, RobotParams(), status="diverged"
    )
    assert m["status"] == "diverged" and m["reached"] is False
    assert m["tip_accel_rms"] == [None, None, None] and m["task_time_s"] is None
    json.dumps(m, allow_nan=False)


# ------------------------------------------------------------------ atomic writers


def _leftovers(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir() if p.name.endswith(etg_io.TEMP_SUFFIX))


def test_write_json_atomic_roundtrip_nan_to_null_and_no_temp_files(tmp_path: Path) -> None:
    path = tmp_path / "sub" / "metrics.json"
    obj = {"a": np.float64(1.5), "b": [np.nan, np.inf, 2], "c": np.arange(3), "d": np.bool_(True), "e": "x"}
    etg_io.write_json_atomic(path, obj)
    assert json.loads(path.read_text()) == {
        "a": 1.5,
        "b": [None, None, 2],
        "c": [0, 1, 2],
        "d": True,
        "e": "x",
    }
    assert _leftovers(path.parent) == []


def test_save_npz_atomic_roundtrip(tmp_path: Path) -> None:
    log = make_synthetic_log(duration=0.5)
    path = etg_io.save_npz_atomic(tmp_path / "log.npz", log)
    back = etg_io.load_npz(path)
    assert set(back) == set(log)
    for k in log:
        np.testing.assert_array_equal(back[k], log[k])
    assert str(back["generator"]) == "etg"
    assert _leftovers(tmp_path) == []


def test_failed_writes_keep_the_old_file_and_leave_no_temp(tmp_path: Path, monkeypatch) -> None:
    path = tmp_path / "metrics.json"
    etg_io.write_json_atomic(path, {"old": 1})
    with pytest.raises(TypeError):
        etg_io.write_json_atomic(path, {"bad": object()})
    npz = tmp_path / "log.npz"
    etg_io.save_npz_atomic(npz, {"x": np.arange(3)})
    with pytest.raises(TypeError):
        etg_io.save_npz_atomic(npz, {"x": np.array([object()], dtype=object)})

    def boom(*_args: object) -> None:
        raise OSError("disk full (simulated)")

    monkeypatch.setattr(etg_io.os, "replace", boom)
    with pytest.raises(OSError, match="simulated"):
        etg_io.write_json_atomic(path, {"new": 2})
    with pytest.raises(OSError, match="simulated"):
        etg_io.save_npz_atomic(npz, {"x": np.arange(10)})
    monkeypatch.undo()
    assert json.loads(path.read_text()) == {"old": 1}
    np.testing.assert_array_equal(etg_io.load_npz(npz)["x"], np.arange(3))
    assert _leftovers(tmp_path) == []


def test_a_concurrent_reader_never_sees_a_truncated_file(tmp_path: Path) -> None:
    path = tmp_path / "metrics.json"
    etg_io.write_json_atomic(path, {"i": -1, "pad": [0.0] * 20_000})
    done = threading.Event()
    errors: list[str] = []
    reads = 0

    def reader() -> None:
        nonlocal reads
        while not done.is_set():
            try:
                data = json.loads(path.read_text())
                assert len(data["pad"]) == 20_000
                reads += 1
            except (ValueError, AssertionError) as err:
                errors.append(repr(err))

    thread = threading.Thread(target=reader)
    thread.start()
    for i in range(20):
        etg_io.write_json_atomic(path, {"i": i, "pad": [float(i)] * 20_000})
    done.set()
    thread.join()
    assert errors == []
    assert reads > 0
    assert json.loads(path.read_text())["i"] == 19
    assert _leftovers(tmp_path) == []
