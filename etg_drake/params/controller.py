"""The controller's gains (Eq. 11), the task-space choices of Eq. (9), the limits and the virtual
control's parameters (Eqs. 16–22), Table 1's values as the defaults."""

# No `from __future__ import annotations` here: yaml_load_typed reads the
# dataclass field types at run time and needs them as real types.
import dataclasses
import math
import warnings

from etg_drake.coordinates import CONTROL_NAMES, N_CONSTRAINTS, N_TASK, Q_NAMES
from etg_drake.errors import ConfigError
from etg_drake.params.checks import (
    UnderdampedGainsWarning,
    check_finite,
    check_in_range,
    check_nonnegative,
    check_positive,
    check_vector,
)
from etg_drake.params.tracking import TrackingParams

DEFAULT_R_COLUMNS = ["x_c", "y_c", "theta", "q1", "q2", "q3"]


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
