"""Wheel friction of Eq. (26), read as a force at the wheel rim (paper-notes item 3).

With rim speed v = r φ̇, F_f = μ_c sgnε(v) + μ_v v, and the wheel-joint
torque is r F_f = r μ_c tanh(r φ̇ / v_s) + r² μ_v φ̇.  The arm joints carry
no friction (the paper's arm is kept still).

The rigid model's c(q, q̇) adds the same two parts on the wheel coordinates
(:func:`add_wheel_friction_into`, compiled); the simulated plant applies the viscous part as joint
damping (integrated implicitly by SAP) and the Coulomb part through
:func:`coulomb_friction_system`, a C++ ``SymbolicVectorSystem`` whose expressions are
:func:`rim_coulomb` evaluated on symbolic wheel speeds (no Python callback per step).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydrake.symbolic import Expression, MakeVectorVariable
from pydrake.systems.primitives import SymbolicVectorSystem

from etg_drake._jit import kernel
from etg_drake.coordinates import PHI1, PHI2
from etg_drake.params import RobotParams

FloatArray = NDArray[np.float64]


def rim_coulomb(phidot: Any, r: float, mu_c: float, v_s: float, scale: float) -> Any:
    """r μ_c tanh(r φ̇ / v_s), times ``scale``: the Coulomb part of Eq. (26) at the wheel joint,
    for a float, an array or a symbolic ``Variable`` of wheel speeds (the one formula; compiled
    callers: :func:`add_wheel_friction_into`; the plant's C++ block: :func:`coulomb_friction_system`)."""
    return scale * r * mu_c * np.tanh(r * phidot / v_s)


def rim_viscous(phidot: Any, r: float, mu_v: float, scale: float) -> Any:
    """r² μ_v φ̇, times ``scale``: the viscous part of Eq. (26) at the wheel joint (float or array)."""
    return scale * r**2 * mu_v * phidot


_rim_coulomb = kernel(rim_coulomb)
_rim_viscous = kernel(rim_viscous)


@kernel
def add_wheel_friction_into(
    qdot: FloatArray, r: float, mu_c: float, mu_v: float, v_s: float, c: FloatArray
) -> None:
    """c[φ₁], c[φ₂] += r F_f(r φ̇) of Eq. (26) (:func:`rim_coulomb` + :func:`rim_viscous`) for the
    paper-order velocities ``qdot``: the friction part of the rigid model's c.  Compiled by numba."""
    for i in (PHI1, PHI2):
        c[i] += _rim_coulomb(qdot[i], r, mu_c, v_s, 1.0) + _rim_viscous(qdot[i], r, mu_v, 1.0)


@kernel
def coulomb_driven_into(qdot: FloatArray, r: float, mu_c: float, v_s: float, out: FloatArray) -> None:
    """The Coulomb part :func:`rim_coulomb` of the wheel friction per driven coordinate (φ₁, φ₂, then the
    arm's four: 0) for the paper-order velocities ``qdot``, into ``out``.  Compiled by numba."""
    for j in range(out.shape[0]):
        out[j] = 0.0
    out[0] = _rim_coulomb(qdot[PHI1], r, mu_c, v_s, 1.0)
    out[1] = _rim_coulomb(qdot[PHI2], r, mu_c, v_s, 1.0)


def coulomb_torque(phidot: FloatArray, robot: RobotParams, v_s: float, scale: float = 1.0) -> FloatArray:
    """Smoothed Coulomb part r μ_c tanh(r φ̇ / v_s) of the wheel friction torque (resisting φ̇)."""
    return np.asarray(rim_coulomb(np.asarray(phidot, dtype=float), robot.r, robot.mu_c, v_s, scale))


def viscous_torque(phidot: FloatArray, robot: RobotParams, scale: float = 1.0) -> FloatArray:
    """Viscous part r² μ_v φ̇ of the wheel friction torque."""
    return np.asarray(rim_viscous(np.asarray(phidot, dtype=float), robot.r, robot.mu_v, scale))


def wheel_friction_torque(
    phidot: FloatArray, robot: RobotParams, v_s: float, scale: float = 1.0
) -> FloatArray:
    """r F_f(r φ̇) of Eq. (26) for the wheel speeds φ̇ (its sign is that of φ̇: it enters c)."""
    return coulomb_torque(phidot, robot, v_s, scale) + viscous_torque(phidot, robot, scale)


def coulomb_friction_system(
    num_positions: int,
    num_velocities: int,
    wheel_v_indices: tuple[int, ...],
    robot: RobotParams,
    v_s: float,
    scale: float = 1.0,
) -> SymbolicVectorSystem:
    """A C++ block that reads the plant state and writes −(Coulomb torque) on the wheel velocities.

    Its one input (size n_q + n_v) takes the plant's state; its one output (size n_v) feeds the
    plant's ``applied_generalized_force`` input: −:func:`rim_coulomb` (φ̇) at the two wheel
    velocities, zero elsewhere.  The output expressions are :func:`rim_coulomb` called on the
    symbolic wheel speeds, so the block evaluates the same formula (to rounding: C++ ``tanh``
    against numpy's), in C++, with no Python callback per step."""
    x = MakeVectorVariable(num_positions + num_velocities, "x")
    out = [Expression(0.0) for _ in range(num_velocities)]
    # numpy's tanh on a symbolic argument calls Expression.tanh, then reads the FPU's flags, which
    # pydrake's symbolic code leaves "invalid" set: a spurious warning, nothing is evaluated here.
    with np.errstate(invalid="ignore"):
        for i in wheel_v_indices:
            out[i] = -rim_coulomb(x[num_positions + i], robot.r, robot.mu_c, v_s, scale)
    return SymbolicVectorSystem(input=x, output=np.array(out, dtype=object))
