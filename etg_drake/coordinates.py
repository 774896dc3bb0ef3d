"""Names and indices of the paper's generalized coordinates (Eq. 23).

q = [x_c, y_c, θ, φ₁, φ₂, q₁, q₂, q₃, q₄]: platform position and heading,
the two wheel angles, the four arm joints.  n = 9, m = 3 (task space),
h = 3 (Pfaffian constraints of Eq. 25).
"""

from __future__ import annotations

Q_NAMES: tuple[str, ...] = ("x_c", "y_c", "theta", "phi1", "phi2", "q1", "q2", "q3", "q4")
"""Names of the nine generalized coordinates, in the order of Eq. (23)."""

N_Q = 9  # n
N_TASK = 3  # m
N_CONSTRAINTS = 3  # h
N_CONTROLS = N_Q - N_CONSTRAINTS  # n - h = 6: τ = [τ_φ₁, τ_φ₂, τ_q₁ … τ_q₄]

X_C, Y_C, THETA, PHI1, PHI2, Q1, Q2, Q3, Q4 = range(N_Q)
ARM = slice(Q1, Q4 + 1)
"""Slice of the four arm joints q₁…q₄ in q."""

CONTROL_NAMES: tuple[str, ...] = ("phi1", "phi2", "q1", "q2", "q3", "q4")
"""The driven coordinates, in the order of τ (the columns of B)."""

DRIVEN = (PHI1, PHI2, Q1, Q2, Q3, Q4)
"""Indices in q of the coordinates that τ drives."""

GRAVITY = 9.81
"""Gravitational acceleration, m/s², of the simulated plant, the controller's rigid model and the
accelerometer's gravity removal (along −z of the world)."""


def index_of(name: str, field: str = "coordinate") -> int:
    """Index in q of a coordinate given by name; a clear error otherwise."""
    from etg_drake.errors import ConfigError

    try:
        return Q_NAMES.index(name)
    except ValueError:
        raise ConfigError(field, f"unknown coordinate {name!r}; allowed: {', '.join(Q_NAMES)}") from None
