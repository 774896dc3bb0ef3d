"""Wheel friction of Eq. (26), read as a force at the wheel rim (paper-notes item 3).

With rim speed v = r φ̇, F_f = μ_c sgnε(v) + μ_v v, and the wheel-joint
torque is r F_f = r μ_c tanh(r φ̇ / v_s) + r² μ_v φ̇.  The arm joints carry
no friction (the paper's arm is kept still).

The rigid model's c(q, q̇) adds the same two parts on the wheel coordinates
(:func:`add_wheel_friction_into`, compiled); the simulated plant applies the viscous part as joint
damping (integrated implicitly by SAP) and the Coulomb part through
:class:`CoulombFrictionSystem`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from etg_drake._jit import kernel
from etg_drake.coordinates import PHI1, PHI2
from etg_drake.params import RobotParams
from etg_drake.plant._typing import arr

FloatArray = NDArray[np.float64]


def rim_coulomb(phidot: Any, r: float, mu_c: float, v_s: float, scale: float) -> Any:
    """r μ_c tanh(r φ̇ / v_s), times ``scale``: the Coulomb part of Eq. (26) at the wheel joint,
    for a float or an array of wheel speeds (the one formula; compiled callers:
    :func:`add_wheel_friction_into`)."""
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


class CoulombFrictionSystem(LeafSystem):
    """Reads the plant state, writes −(Coulomb torque) on the wheel velocities.

    Input ``state`` (the plant's state vector); output ``generalized_force``
    (size n_v), to be connected to the plant's
    ``applied_generalized_force`` input.
    """

    def __init__(
        self,
        num_positions: int,
        num_velocities: int,
        wheel_v_indices: tuple[int, int],
        robot: RobotParams,
        v_s: float,
        scale: float = 1.0,
    ) -> None:
        super().__init__()
        self._nq = num_positions
        self._nv = num_velocities
        self._idx = np.array(wheel_v_indices, dtype=int)
        self._robot = robot
        self._v_s = v_s
        self._scale = scale
        self.DeclareVectorInputPort("state", num_positions + num_velocities)
        self.DeclareVectorOutputPort("generalized_force", num_velocities, self._calc)

    def _calc(self, context: Context, output: BasicVector) -> None:
        x = np.asarray(self.get_input_port(0).Eval(context))
        phidot = x[self._nq + self._idx]
        tau = np.zeros(self._nv)
        tau[self._idx] = -coulomb_torque(phidot, self._robot, self._v_s, self._scale)
        output.SetFromVector(arr(tau))
