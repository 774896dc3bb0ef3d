"""The offline math of ``etg-drake compare``: shapers, TOPP-RA with its fine-grid check, Ruckig on s."""

from __future__ import annotations

import builtins
import math

import numpy as np
import pytest

from etg_drake.compare import MissingExtraError, require
from etg_drake.compare.path import path_dynamics, tg_path
from etg_drake.compare.retiming import (
    CHECK_REFINE,
    TOPP_GRID,
    Margins,
    RuckigProfile,
    check_profile,
    jerk_limited,
    sample,
    time_optimal,
)
from etg_drake.compare.shaping import (
    EI_TOLERANCE,
    ShapedProfile,
    convolve,
    ei_shaper,
    residual_vibration,
    zvd_shaper,
)
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.scenario import paper_scenario

MODES = ((13.44, 0.114), (16.75, 0.101), (44.6, 0.10))
"""The closed-loop modes `etg-drake modes` identifies on the paper's scenario (docs/plant.md)."""


def _decay_residual(amps: np.ndarray, times: np.ndarray, f: float, zeta: float) -> float:
    """Amplitude of the free vibration of a damped mode after the impulses, by superposing the
    impulse responses directly (not through the shaper's formula), relative to one unit impulse."""
    w = 2 * math.pi * f
    wd = w * math.sqrt(1 - zeta**2)
    t_end = times[-1]
    # x(t) = Σ A e^{−ζw(t−tᵢ)} sin(wd (t − tᵢ)) / wd for t ≥ t_end = e^{−ζw t}(α sin wd t + β cos wd t)/wd
    alpha = np.sum(amps * np.exp(zeta * w * times) * np.cos(wd * times))
    beta = -np.sum(amps * np.exp(zeta * w * times) * np.sin(wd * times))
    return float(math.exp(-zeta * w * t_end) * math.hypot(alpha, beta))


@pytest.mark.parametrize(("f", "zeta"), MODES)
def test_zvd_cancels_the_identified_mode(f: float, zeta: float) -> None:
    sh = zvd_shaper(f, zeta)
    assert sh.amplitudes.sum() == pytest.approx(1.0)
    assert np.all(sh.amplitudes > 0)
    assert _decay_residual(sh.amplitudes, sh.times, f, zeta) < 0.01
    assert residual_vibration(sh, f, zeta) < 0.01
    assert residual_vibration(sh, f, zeta) == pytest.approx(_decay_residual(sh.amplitudes, sh.times, f, zeta))
    # unshaped: residual 1 by definition; a mode 20 % off is no longer cancelled by ZVD
    assert residual_vibration(sh, 0.8 * f, zeta) > EI_TOLERANCE


@pytest.mark.parametrize(("f", "zeta"), MODES)
def test_ei_stays_inside_its_tolerance_over_20_percent(f: float, zeta: float) -> None:
    sh = ei_shaper(f, zeta)
    assert sh.amplitudes.sum() == pytest.approx(1.0)
    assert residual_vibration(sh, f, zeta) == pytest.approx(EI_TOLERANCE, rel=1e-9)  # its design point
    for ratio in np.linspace(0.8, 1.2, 41):
        assert _decay_residual(sh.amplitudes, sh.times, ratio * f, zeta) <= EI_TOLERANCE * 1.02
    zvd = zvd_shaper(f, zeta)
    for ratio in (0.8, 1.2):  # EI is the more robust of the two at ±20 %
        assert residual_vibration(sh, ratio * f, zeta) < residual_vibration(zvd, ratio * f, zeta)


def test_ei_undamped_is_the_classic_shaper() -> None:
    sh = ei_shaper(10.0, 0.0, 0.05)
    np.testing.assert_allclose(sh.amplitudes, [0.2625, 0.475, 0.2625])
    np.testing.assert_allclose(sh.times, [0.0, 0.05, 0.1])


def test_convolved_shapers_cancel_each_mode() -> None:
    sh = convolve([zvd_shaper(f, z) for f, z in MODES])
    assert sh.amplitudes.size == 27
    assert sh.amplitudes.sum() == pytest.approx(1.0)
    assert np.all(np.diff(sh.times) >= 0)
    for f, z in MODES:
        assert residual_vibration(sh, f, z) < 1e-9


def test_missing_extra_names_it(monkeypatch: pytest.MonkeyPatch) -> None:
    real_import = builtins.__import__

    def fake(name: str, *args: object, **kwargs: object) -> object:
        if name == "not_installed_toppra":
            raise ImportError(name)
        return real_import(name, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(builtins, "__import__", fake)
    with pytest.raises(MissingExtraError, match=r"etg-drake\[compare\]"):
        require("not_installed_toppra")


# ---------------------------------------------------------------- on the paper's path


@pytest.fixture(scope="module")
def paper_path():  # type: ignore[no-untyped-def]
    sc = paper_scenario("tg")
    path = tg_path(sc.q0_array, sc.target_array, sc.robot, sc.controller)
    model = RigidModel(sc.robot, sc.plant)
    dyn = path_dynamics(path, model, np.linspace(0.0, path.length, 4001))
    margins = Margins.of(sc.controller)
    return sc, path, model, dyn, margins, time_optimal(path, dyn, margins)


def test_the_path_is_admissible(paper_path) -> None:  # type: ignore[no-untyped-def]
    from etg_drake.compare.path import pfaffian_residual, tip_distance

    sc, path, *_ = paper_path
    s = np.linspace(0.0, path.length, 5001)
    assert np.max(pfaffian_residual(path, s, sc.robot)) < 1e-5  # per unit ṡ, ‖q'‖ = 1
    np.testing.assert_allclose(np.linalg.norm(path(s, 1), axis=1), 1.0, atol=1e-4)
    d = tip_distance(path, np.array([0.0, path.length]), sc.target_array, sc.robot)
    assert d[1] <= 1e-4 < d[0]


def test_time_optimal_passes_the_fine_grid_check(paper_path) -> None:  # type: ignore[no-untyped-def]
    sc, path, model, _, margins, to = paper_path
    s, sd, sdd = to.fine_samples(CHECK_REFINE)
    assert s.size >= 10 * TOPP_GRID
    check = check_profile(path, model, margins, sc.robot, s, sd, sdd)
    assert check.margin_usage_max <= 1.01
    assert check.margin_usage_max > 0.98  # and it is time-optimal: it uses the margins
    assert check.pfaffian_residual_max < 1e-4
    assert to.sd[0] == 0.0 and to.sd[-1] == pytest.approx(0.0, abs=1e-6)
    # consistent with the TG: faster than the ideal TG's own time on the same path
    assert 2.0 < to.duration < path.ideal_time_s


def test_jerk_limited_respects_its_own_limits(paper_path) -> None:  # type: ignore[no-untyped-def]
    sc, path, model, dyn, margins, to = paper_path
    v_ref, a_ref = float(np.max(to.sd)), float(np.max(np.abs(to.sdd)))
    jl = jerk_limited(path, dyn, margins, v_ref, a_ref, a_ref / 0.1)
    prof = jl.profile
    assert isinstance(prof, RuckigProfile)
    t, s, sd, sdd = sample(prof, 1e-3)
    assert s[0] == 0.0 and s[-1] == pytest.approx(path.length)
    assert np.max(sd) <= prof.v_max * (1 + 1e-9)
    assert np.max(np.abs(sdd)) <= prof.a_max * (1 + 1e-9)
    assert np.max(np.abs(np.diff(sdd) / np.diff(t))) <= prof.j_max * (1 + 1e-6)
    check = check_profile(path, model, margins, sc.robot, s, sd, sdd)
    assert check.margin_usage_max <= 1.01
    assert prof.duration > to.duration  # nothing on this path beats the time-optimal profile


def test_shaped_profile_stays_on_the_path_and_in_the_margins(paper_path) -> None:  # type: ignore[no-untyped-def]
    from etg_drake.compare.retiming import bisect_scale

    sc, path, model, dyn, margins, to = paper_path
    shaper = convolve([zvd_shaper(f, z) for f, z in MODES])
    bis = bisect_scale(lambda k: ShapedProfile(to, shaper, k), dyn, margins, 1.0)
    prof = bis.profile
    _, s, sd, sdd = sample(prof, 1e-3)
    assert s[0] == 0.0 and s[-1] == pytest.approx(path.length)
    assert np.all(sd >= 0.0) and sd[-1] == pytest.approx(0.0, abs=1e-6)
    assert check_profile(path, model, margins, sc.robot, s, sd, sdd).margin_usage_max <= 1.01
    assert prof.duration == pytest.approx(to.duration / bis.scale + shaper.duration)
