"""Parameters: Table 1 defaults and the YAML loader's errors."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from etg_drake.errors import ConfigError
from etg_drake.params import ControllerParams, RobotParams, load_params
from etg_drake.scenario import load_scenario


def test_table1_defaults() -> None:
    c = ControllerParams()
    assert c.lambda_p == 1.75
    assert c.lambda_v == pytest.approx(2.1 * math.sqrt(1.75))
    assert c.lambda_ii == 1.0
    assert (c.tau_min, c.tau_max, c.eps_tau, c.rho_min, c.rho_max) == (
        [-0.2, -0.2],
        [0.2, 0.2],
        0.1,
        0.01,
        10,
    )
    r = RobotParams()
    assert r.r == 0.05  # the printed 0.005 read as 0.05 (docs/paper-notes.md)
    assert (r.d, r.z_c, r.x_r, r.z_r) == (0.158, 0.084, 0.167, 0.161)
    assert r.lengths == (0.033, 0.155, 0.135, 0.1708)


def test_yaml_overrides_and_keeps_defaults(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "c.yaml"
    path.write_text("lambda_p: 2.0\nlambda_v: 3.0\nr_columns: [x_c, y_c, phi1, q1, q2, q4]\n")
    c = load_params(ControllerParams, filename=path)
    assert c.lambda_p == 2.0 and c.lambda_ii == 1.0 and c.r_columns[2] == "phi1"
    assert load_params(RobotParams, data="r: 0.005\n").r == 0.005


def test_tracking_loads_from_yaml_and_is_off_by_default() -> None:
    assert not ControllerParams().tracking.enabled  # the paper's loop
    ctrl = load_params(ControllerParams, data="tracking: {enabled: true, arm_frequency_hz: 2.5}\n")
    assert ctrl.tracking.enabled and ctrl.tracking.arm_frequency_hz == 2.5
    assert ctrl.tracking.wheel_frequency_hz == 1.0  # the rest keeps its defaults


@pytest.mark.parametrize(
    ("schema", "data", "field", "words"),
    [
        (ControllerParams, "lambda_q: 1.0\n", "lambda_q", "unknown"),
        (ControllerParams, "lambda_p: [1, 2]\n", "lambda_p", "float"),
        (ControllerParams, "lambda_p: -1.0\n", "controller.lambda_p", "(0, inf)"),
        (ControllerParams, "lambda_p: .nan\n", "controller.lambda_p", "finite"),
        (ControllerParams, "eps_tau: 1.5\n", "controller.eps_tau", "[0.0, 1.0]"),
        (ControllerParams, "tau_min: [-0.2]\n", "controller.tau_min", "exactly 2"),
        (ControllerParams, "tau_min: [0.3, -0.2]\n", "controller.tau_min[0]", "tau_max"),
        (ControllerParams, "rho_min: 20.0\n", "controller.rho_min", "rho_max"),
        (ControllerParams, "r_columns: [x_c, y_c, theta, q1, q2]\n", "controller.r_columns", "exactly 6"),
        (
            ControllerParams,
            "r_columns: [x_c, y_c, theta, q1, q2, q9]\n",
            "controller.r_columns[5]",
            "unknown",
        ),
        (ControllerParams, "limited_controls: [phi1, wheel]\n", "controller.limited_controls[1]", "unknown"),
        (ControllerParams, "u_initial: small\n", "controller.u_initial", "largest_feasible"),
        (
            ControllerParams,
            "tracking: {arm_frequency_hz: 0}\n",
            "controller.tracking.arm_frequency_hz",
            "(0, inf)",
        ),
        (
            ControllerParams,
            "tracking: {wheel_frequency_hz: 200}\n",
            "controller.tracking.wheel_frequency_hz",
            "(0, 79.58]",
        ),
        (
            ControllerParams,
            "tracking: {damping_ratio: -1}\n",
            "controller.tracking.damping_ratio",
            "(0, inf)",
        ),
        (
            ControllerParams,
            "tracking: {arm_integral_time_s: -0.1}\n",
            "controller.tracking.arm_integral_time_s",
            "[0, inf)",
        ),
        (
            ControllerParams,
            "tracking: {velocity_filter_s: .inf}\n",
            "controller.tracking.velocity_filter_s",
            "finite",
        ),
        (ControllerParams, "tracking: {gain: 1}\n", "gain", "unknown"),
        (RobotParams, "m_arm: [1, 2, 3]\n", "robot.m_arm", "exactly 4"),
        (RobotParams, "r: 0\n", "robot.r", "(0, inf)"),
        (RobotParams, "q_arm_lower: [3, -1, -1, -1]\n", "robot.q_arm_lower[0]", "below"),
    ],
)
def test_bad_yaml_names_the_field_and_range(schema, data, field, words) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ConfigError) as info:
        load_params(schema, data=data)
    assert field in str(info.value)
    assert words in str(info.value)


@pytest.mark.parametrize("path", sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.yaml")))
def test_example_scenarios_load_and_validate(path: Path) -> None:
    scenario = load_scenario(path)
    if path.name == "payload_tracking.yaml":
        assert scenario.controller.tracking.enabled and scenario.plant.tip_payload_mass == 0.5
