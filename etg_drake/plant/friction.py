"""Wheel friction of Eq. (26), read as a force at the wheel rim (paper-notes item 3).

With rim speed v = r φ̇, F_f = μ_c sgnε(v) + μ_v v, and the wheel-joint
torque is r F_f = r μ_c tanh(r φ̇ / v_s) + r² μ_v φ̇.  The arm joints carry
no friction (the paper's arm is kept still).

The rigid model's c(q, q̇) adds :func:`wheel_friction_torque` on the wheel
coordinates; the simulated plant applies the viscous part as joint
damping (integrated implicitly by SAP) and the Coulomb part through
:class:`CoulombFrictionSystem`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from etg_drake.params import RobotParams
from etg_drake.plant._typing import arr

FloatArray = NDArray[np.float64]


def coulomb_torque(phidot: FloatArray, robot: RobotParams, v_s: float, scale: float = 1.0) -> FloatArray:
    """Smoothed Coulomb part r μ_c tanh(r φ̇ / v_s) of the wheel friction torque (resisting φ̇)."""
    phidot = np.asarray(phidot, dtype=float)
    return scale * robot.r * robot.mu_c * np.tanh(robot.r * phidot / v_s)


def viscous_torque(phidot: FloatArray, robot: RobotParams, scale: float = 1.0) -> FloatArray:
    """Viscous part r² μ_v φ̇ of the wheel friction torque."""
    return scale * robot.r**2 * robot.mu_v * np.asarray(phidot, dtype=float)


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
