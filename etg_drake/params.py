"""Parameters as dataclasses, with Table 1 of the paper as the defaults.

Every dataclass here loads from YAML with
:func:`pydrake.common.yaml.yaml_load_typed` through :func:`load_params`,
which also validates the result: a bad value raises
:class:`etg_drake.errors.ConfigError` whose message names the field and
the allowed range.  The readings of the paper behind the defaults are in
``docs/paper-notes.md``.
"""

# No `from __future__ import annotations` here: yaml_load_typed reads the
# dataclass field types at run time and needs them as real types.
import dataclasses
import math
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TypeVar

from etg_drake.coordinates import CONTROL_NAMES, N_CONSTRAINTS, N_TASK, Q_NAMES
from etg_drake.errors import ConfigError

# Arm joint ranges (rad) of the public youBot description, J1…J4.  The paper
# does not list its limits (Eq. 6); we centre each range on the arm pose of
# q₀ (Section 5.2), see docs/paper-notes.md.
_ARM_RANGES = (5.899, 2.705, 5.184, 3.578)
_ARM_Q0 = (0.0, -math.pi / 8, math.pi / 8, 0.0)


def _arm_lower() -> list[float]:
    return [c - 0.5 * w for c, w in zip(_ARM_Q0, _ARM_RANGES, strict=True)]


def _arm_upper() -> list[float]:
    return [c + 0.5 * w for c, w in zip(_ARM_Q0, _ARM_RANGES, strict=True)]


# ---------------------------------------------------------------- checks


class UnderdampedGainsWarning(UserWarning):
    """Λ_V < 2√Λ_P: allowed (a user may want it), but outside the paper's monotonicity condition."""


def check_finite(field: str, value: float) -> None:
    """Raise if ``value`` is NaN or infinite."""
    if not math.isfinite(value):
        raise ConfigError(field, f"must be a finite number, got {value!r}")


def check_positive(field: str, value: float) -> None:
    """Raise unless ``0 < value < ∞``."""
    check_finite(field, value)
    if not value > 0.0:
        raise ConfigError(field, f"must be > 0 (allowed range (0, inf)), got {value!r}")


def check_nonnegative(field: str, value: float) -> None:
    """Raise unless ``0 ≤ value < ∞``."""
    check_finite(field, value)
    if not value >= 0.0:
        raise ConfigError(field, f"must be >= 0 (allowed range [0, inf)), got {value!r}")


def check_in_range(field: str, value: float, lo: float, hi: float) -> None:
    """Raise unless ``lo ≤ value ≤ hi``."""
    check_finite(field, value)
    if not lo <= value <= hi:
        raise ConfigError(field, f"must lie in [{lo}, {hi}], got {value!r}")


def check_vector(field: str, value: Sequence[float], length: int) -> None:
    """Raise unless ``value`` has ``length`` finite entries."""
    if len(value) != length:
        raise ConfigError(field, f"must have exactly {length} entries, got {len(value)}")
    for i, v in enumerate(value):
        check_finite(f"{field}[{i}]", float(v))


# ---------------------------------------------------------------- robot


@dataclasses.dataclass
class RobotParams:
    """Geometry, masses and friction of the mobile manipulator (Section 5.1, Table 1).

    Lengths in m, masses in kg, angles in rad.
    """

    r: float = 0.05
    """Wheel radius.  Table 1 prints 0.005; we read 0.05 (docs/paper-notes.md, item 1)."""
    d: float = 0.158
    """Half the distance between the two driving wheels (d = d₂)."""
    d1: float = 0.228
    """Half the length of the youBot platform (used only for its box shape)."""
    z_c: float = 0.084
    """Height of the platform frame (top of the platform) above the ground."""
    x_r: float = 0.167
    y_r: float = 0.0
    z_r: float = 0.161
    """Arm base [x_r, y_r, z_r] in the platform frame."""
    l1: float = 0.033
    l2: float = 0.155
    l3: float = 0.135
    l4: float = 0.1708
    m_p: float = 19.803
    """Mass of the platform body."""
    m_w: float = 1.4
    """Mass of one driving wheel."""
    m_arm: list[float] = dataclasses.field(default_factory=lambda: [1.39, 1.318, 0.821, 1.675])
    """Masses of arm links 1…4."""
    mu_c: float = 0.2
    """Coulomb coefficient of Eq. (26): a force at the wheel rim, N (paper-notes item 3)."""
    mu_v: float = 0.045
    """Viscous coefficient of Eq. (26), N·s/m at the wheel rim."""
    q_arm_lower: list[float] = dataclasses.field(default_factory=_arm_lower)
    q_arm_upper: list[float] = dataclasses.field(default_factory=_arm_upper)
    """Joint limits of q₁…q₄ (Eq. 6)."""

    @property
    def lengths(self) -> tuple[float, float, float, float]:
        return (self.l1, self.l2, self.l3, self.l4)

    def validate(self, prefix: str = "robot") -> None:
        for name in ("r", "d", "d1", "z_c", "l1", "l2", "l3", "l4", "m_p", "m_w"):
            check_positive(f"{prefix}.{name}", getattr(self, name))
        for name in ("x_r", "y_r", "z_r"):
            check_finite(f"{prefix}.{name}", getattr(self, name))
        for name in ("mu_c", "mu_v"):
            check_nonnegative(f"{prefix}.{name}", getattr(self, name))
        check_vector(f"{prefix}.m_arm", self.m_arm, 4)
        for i, m in enumerate(self.m_arm):
            check_positive(f"{prefix}.m_arm[{i}]", m)
        check_vector(f"{prefix}.q_arm_lower", self.q_arm_lower, 4)
        check_vector(f"{prefix}.q_arm_upper", self.q_arm_upper, 4)
        for i, (lo, hi) in enumerate(zip(self.q_arm_lower, self.q_arm_upper, strict=True)):
            if not lo < hi:
                raise ConfigError(
                    f"{prefix}.q_arm_lower[{i}]",
                    f"must be below q_arm_upper[{i}] = {hi}, got {lo}",
                )


# ---------------------------------------------------------------- controller

DEFAULT_R_COLUMNS = ["x_c", "y_c", "theta", "q1", "q2", "q3"]


@dataclasses.dataclass
class TrackingParams:
    """Joint-space tracking of the generator's reference model (not in the paper; off by default).

    When ``enabled``, the generator (TG, or DP/VCC/TS) runs on a reference model
    x_r = [q_r; q̇_r] that integrates its own output, and a computed-torque PID
    on the driven coordinates ν = (φ₁, φ₂, q₁…q₄) makes the robot follow it
    (docs/controller.md, "Tracking the reference").  The paper's loop closes the
    generator on the measured state instead, which holds the arm only with the
    stiffness M Λ_P of Eq. (11): an arm heavier or lighter than the model sags
    until the loop diverges.  Gains are given as the closed-loop natural
    frequency f and damping ratio ζ of each driven coordinate:
    K_P = (2πf)², K_D = 2ζ(2πf), K_I = K_P / T_I (in acceleration units; DM
    multiplies by the model's inertia).
    """

    enabled: bool = False
    """Run the generator on its reference model and track it (True), or close it on the measured state
    as the paper does (False)."""
    wheel_frequency_hz: float = 1.0
    """f of the two wheel angles φ₁, φ₂, Hz."""
    arm_frequency_hz: float = 3.0
    """f of the arm joints q₁…q₄, Hz."""
    damping_ratio: float = 0.7
    """ζ of every driven coordinate."""
    wheel_integral_time_s: float = 0.0
    """T_I of the wheel angles, s; 0 switches their integral action off."""
    arm_integral_time_s: float = 0.5
    """T_I of the arm joints, s (removes the steady offset of an unmodelled gravity torque); 0 = off."""
    velocity_filter_s: float = 0.01
    """Time constant of the first-order low-pass on the velocity error, s; 0 = unfiltered.  The
    arm joints react on the light mount bodies of the compliant arm mount, so an unfiltered
    velocity gain excites them at the controller's 1 kHz (docs/controller.md)."""

    def validate(self, prefix: str = "controller.tracking", period: float = 1.0e-3) -> None:
        # ω h below 0.5 keeps the discrete loop (one period of delay) close to the continuous design
        f_max = 0.5 / (2.0 * math.pi * period)
        for name in ("wheel_frequency_hz", "arm_frequency_hz"):
            check_positive(f"{prefix}.{name}", getattr(self, name))
            if getattr(self, name) > f_max:
                raise ConfigError(
                    f"{prefix}.{name}",
                    f"must lie in (0, {f_max:.4g}] Hz for the controller period {period:g} s "
                    f"(2π f · period <= 0.5), got {getattr(self, name)!r}",
                )
        check_positive(f"{prefix}.damping_ratio", self.damping_ratio)
        check_nonnegative(f"{prefix}.wheel_integral_time_s", self.wheel_integral_time_s)
        check_nonnegative(f"{prefix}.arm_integral_time_s", self.arm_integral_time_s)
        check_nonnegative(f"{prefix}.velocity_filter_s", self.velocity_filter_s)


@dataclasses.dataclass
class ControllerParams:
    """Gains of the trajectory generator (Eq. 11) and of the extended generator (Section 4).

    Λ_P, Λ_V and Λ_II are diagonal with equal entries (Table 1), so they are
    given as scalars.
    """

    lambda_p: float = 1.75
    """Λ_P of Eq. (11)."""
    lambda_v: float = 2.1 * math.sqrt(1.75)
    """Λ_V of Eq. (11); ≥ 2√Λ_P for a monotonic approach."""
    lambda_ii: float = 1.0
    """Λ_II of Eq. (11) (written Λ_H and Λ_U in the paper)."""
    penalty_weights: list[float] = dataclasses.field(default_factory=lambda: [0.05, 1.0e-3, 1.0e-3, 1.0e-3])
    """Weights w_j of the joint-limit penalties κ(C) = w_j / C of Eq. (8) on q₁…q₄; zeros switch them off.

    q₁'s is larger: H_μ does not depend on q₁, so its penalty alone gives E(q) curvature in the
    platform-turning direction near the goal (docs/paper-notes.md, items 9 and 14)."""
    r_columns: list[str] = dataclasses.field(default_factory=lambda: list(DEFAULT_R_COLUMNS))
    """The m + h = 6 columns of 𝒥 = [J; A] that form 𝒥_R in Eq. (9)."""
    period: float = 1.0e-3
    """Controller period in s (the youBot's EtherCAT loop)."""
    limited_controls: list[str] = dataclasses.field(default_factory=lambda: ["phi1", "phi2"])
    """Which of τ = [τ_φ₁, τ_φ₂, τ_q₁…τ_q₄] are limited (Eq. 16)."""
    tau_min: list[float] = dataclasses.field(default_factory=lambda: [-0.2, -0.2])
    tau_max: list[float] = dataclasses.field(default_factory=lambda: [0.2, 0.2])
    """Limits of the limited controls, N·m (Table 1)."""
    eps_tau: float = 0.1
    """Safety margin ε_τ of Eq. (19)."""
    rho_min: float = 0.01
    rho_max: float = 10.0
    """Range of the growth-rate coefficient ρ(t) of Eq. (22), s."""
    u_initial: str = "largest_feasible"
    """How u(0) is chosen: "largest_feasible" (Eq. 20 at t = 0) or "fixed" (u(0) = u0)."""
    u0: float = 0.05
    """u(0) when ``u_initial`` is "fixed"."""
    tracking: TrackingParams = dataclasses.field(default_factory=TrackingParams)
    """Joint-space tracking of the generator's reference model (off by default: the paper's loop)."""

    def validate(self, prefix: str = "controller") -> None:
        check_positive(f"{prefix}.lambda_p", self.lambda_p)
        check_positive(f"{prefix}.lambda_v", self.lambda_v)
        check_positive(f"{prefix}.lambda_ii", self.lambda_ii)
        if self.lambda_v < 2.0 * math.sqrt(self.lambda_p) * (1.0 - 1e-12):
            warnings.warn(
                f"{prefix}.lambda_v = {self.lambda_v:.4g} is below 2*sqrt(lambda_p) = "
                f"{2.0 * math.sqrt(self.lambda_p):.4g}: the task error of Eq. (11) then oscillates, and the "
                "paper's guarantee of a monotonic, limit-respecting approach does not hold",
                UnderdampedGainsWarning,
                stacklevel=2,
            )
        check_vector(f"{prefix}.penalty_weights", self.penalty_weights, 4)
        for i, w in enumerate(self.penalty_weights):
            check_nonnegative(f"{prefix}.penalty_weights[{i}]", w)
        check_positive(f"{prefix}.period", self.period)
        n_r = N_TASK + N_CONSTRAINTS
        if len(self.r_columns) != n_r:
            raise ConfigError(
                f"{prefix}.r_columns",
                f"must name exactly {n_r} of {', '.join(Q_NAMES)}, got {len(self.r_columns)}",
            )
        for i, name in enumerate(self.r_columns):
            if name not in Q_NAMES:
                raise ConfigError(
                    f"{prefix}.r_columns[{i}]", f"unknown coordinate {name!r}; allowed: {', '.join(Q_NAMES)}"
                )
        if len(set(self.r_columns)) != n_r:
            raise ConfigError(f"{prefix}.r_columns", f"names must be distinct, got {self.r_columns}")
        k = len(self.limited_controls)
        for i, name in enumerate(self.limited_controls):
            if name not in CONTROL_NAMES:
                raise ConfigError(
                    f"{prefix}.limited_controls[{i}]",
                    f"unknown control {name!r}; allowed: {', '.join(CONTROL_NAMES)}",
                )
        if len(set(self.limited_controls)) != k:
            raise ConfigError(
                f"{prefix}.limited_controls", f"names must be distinct, got {self.limited_controls}"
            )
        check_vector(f"{prefix}.tau_min", self.tau_min, k)
        check_vector(f"{prefix}.tau_max", self.tau_max, k)
        for i, (lo, hi) in enumerate(zip(self.tau_min, self.tau_max, strict=True)):
            if not lo < hi:
                raise ConfigError(f"{prefix}.tau_min[{i}]", f"must be below tau_max[{i}] = {hi}, got {lo}")
        check_in_range(f"{prefix}.eps_tau", self.eps_tau, 0.0, 1.0)
        check_positive(f"{prefix}.rho_min", self.rho_min)
        check_finite(f"{prefix}.rho_max", self.rho_max)
        if self.rho_min > self.rho_max:
            raise ConfigError(f"{prefix}.rho_min", f"must be <= rho_max = {self.rho_max}, got {self.rho_min}")
        self.tracking.validate(f"{prefix}.tracking", self.period)
        if self.u_initial not in ("largest_feasible", "fixed"):
            raise ConfigError(
                f"{prefix}.u_initial", f"must be 'largest_feasible' or 'fixed', got {self.u_initial!r}"
            )
        check_in_range(f"{prefix}.u0", self.u0, 1e-9, 1.0)


# ---------------------------------------------------------------- loading

T = TypeVar("T")


def load_params(schema: type[T], filename: str | Path | None = None, data: str | None = None) -> T:
    """Load a parameter dataclass from a YAML file or string and validate it.

    Keys left out keep their defaults (Table 1).  Unknown keys, values of the
    wrong type, wrong vector lengths and out-of-range values raise
    :class:`ConfigError` naming the field.
    """
    from pydrake.common.yaml import yaml_load_typed

    if (filename is None) == (data is None):
        raise TypeError("load_params: give exactly one of filename or data")
    kwargs: dict[str, Any] = {"schema": schema}
    if filename is not None:
        kwargs["filename"] = str(filename)
    else:
        kwargs["data"] = data
    where = str(filename) if filename is not None else "<yaml>"
    try:
        result = yaml_load_typed(**kwargs)
    except RuntimeError as err:  # yaml_load_typed reports schema errors this way
        raise ConfigError(where, str(err)) from None
    validate = getattr(result, "validate", None)
    if validate is not None:
        validate()
    assert isinstance(result, schema)
    return result
