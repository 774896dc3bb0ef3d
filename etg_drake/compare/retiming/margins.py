"""The wheel-torque margins of Eq. (19) every retiming keeps, and the independent check of a retiming.

The time-optimal and the jerk-limited retiming both keep the wheel torques of the controller's
model (Eq. 15, reduced by Nᵀ to the six driven coordinates) inside the safety margins of Eq. (19),
τ_ε,min ≤ τ_w ≤ τ_ε,max (±0.18 N·m for the paper's ±0.2 N·m and ε_τ = 0.1).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from etg_drake.compare.path import GeometricPath, model_torques, pfaffian_residual
from etg_drake.coordinates import CONTROL_NAMES
from etg_drake.model.virtual_control import safety_margins
from etg_drake.params import ControllerParams, RobotParams
from etg_drake.plant.rigid_model import RigidModel

FloatArray = NDArray[np.float64]


@dataclasses.dataclass
class Margins:
    """The limited controls' indices in τ and their margins τ_ε,min, τ_ε,max (Eq. 19)."""

    index: NDArray[np.int64]
    lower: FloatArray
    upper: FloatArray

    @classmethod
    def of(cls, controller: ControllerParams) -> Margins:
        lo, hi = safety_margins(
            np.asarray(controller.tau_min, dtype=float), np.asarray(controller.tau_max, dtype=float),
            controller.eps_tau,
        )  # fmt: skip
        index = np.array([CONTROL_NAMES.index(n) for n in controller.limited_controls], dtype=np.int64)
        return cls(index, lo, hi)

    def usage(self, w: FloatArray) -> FloatArray:
        """Per sample, max over the limited controls of τ / τ_ε,max (τ > 0) or τ / τ_ε,min (τ < 0):
        1 is on the margin.  Margins of one sign only (a bound of 0) count as τ's distance past it."""
        v = np.asarray(w, dtype=float)[:, self.index]
        over = np.where(v >= 0.0, v / np.where(self.upper > 0, self.upper, np.inf),
                        v / np.where(self.lower < 0, self.lower, -np.inf))  # fmt: skip
        return np.asarray(np.max(over, axis=1), dtype=float)


@dataclasses.dataclass
class ProfileCheck:
    """The independent check of a retiming (τ of Eq. 15 from the rigid model, friction included)."""

    n_points: int
    margin_usage_max: float
    """max |τ_w| / margin over the check points (1 is on the margin)."""
    pfaffian_residual_max: float
    """max |A(q) q̇| over the check points, rad/s or m/s (Eq. 25)."""


def check_profile(
    path: GeometricPath,
    model: RigidModel,
    margins: Margins,
    robot: RobotParams,
    s: FloatArray,
    sd: FloatArray,
    sdd: FloatArray,
) -> ProfileCheck:
    """τ and A(q) q̇ of the retimed path at the given samples."""
    w = model_torques(path, model, s, sd, sdd)
    resid = pfaffian_residual(path, s, robot) * np.asarray(sd, dtype=float)
    return ProfileCheck(int(np.size(s)), float(np.max(margins.usage(w))), float(np.max(resid)))
