"""The blocks of ``generator: etg_timewarp`` (not in the paper; docs/controller.md, "The time-warped
generator"): the TG's directions split for the time warp, DP, VCC and TS of (TW), and the look-ahead.

    terms ─► WarpDirections (27) ─► WarpParameters ([g; a_V; a_P; b]) ─► WarpControl (σ, β) ─► WarpScaling
                          state ─► LookAhead (σ cap, β_des) ─────────────────┘  │
                                      ▲──────── VCC warp (σ) ───────────────────┘

With the online reference (tracking, ``OnlineReference``) the same blocks read the reference model's
x_r instead of the robot's state, and two more join them: WarpFeedback adds JointTracking's N ν̈_fb
to the unscaled directions (so that VCC limits the torque with the feedback), and TS's
``reference_directions`` (the warped q̈ at x_r without the feedback) drives the reference model.

The math is :mod:`etg_drake.model.time_warp` (directions, DP, TS), :mod:`etg_drake.model.warp_control`
(VCC) and :mod:`etg_drake.model.lookahead`; each block is the thin wrapper of one function.  VCC's
block is :mod:`etg_drake.systems.warp_control`, the look-ahead's :mod:`etg_drake.systems.lookahead`
(both re-exported here).
"""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from etg_drake.coordinates import N_CONTROLS, N_Q
from etg_drake.model.error_block import ErrorTerms
from etg_drake.model.time_warp import (
    N_COEF_ROWS,
    N_DIRECTIONS,
    warp_coefficients_into,
    warp_directions_into,
    warped_acceleration_into,
)
from etg_drake.model.tracking import shifted_directions_into
from etg_drake.systems._ports import storage, value, vector
from etg_drake.systems.lookahead import LookAhead
from etg_drake.systems.rigid_model import RigidModelTerms
from etg_drake.systems.warp_control import N_WARP, WarpControl

__all__ = [
    "N_WARP",
    "LookAhead",
    "WarpControl",
    "WarpDirections",
    "WarpFeedback",
    "WarpParameters",
    "WarpScaling",
]


class WarpDirections(LeafSystem):
    """Input ``terms`` (from the error block); output ``directions`` (27) = [E⁻¹(v₁ + v_II); E⁻¹v_V;
    E⁻¹v_P] of (TW) (:func:`~etg_drake.model.time_warp.warp_directions`)."""

    def __init__(self) -> None:
        super().__init__()
        self._terms = self.DeclareAbstractInputPort("terms", AbstractValue.Make(None))
        self.DeclareVectorOutputPort(
            "directions", N_DIRECTIONS, self._calc, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def _calc(self, context: Context, output: BasicVector) -> None:
        terms: ErrorTerms = value(self._terms, context)
        warp_directions_into(terms, storage(output))


class WarpFeedback(LeafSystem):
    """Inputs ``directions`` (27, WarpDirections' at x_r), ``dynamics`` (N at the robot's state) and
    ``nu_ddot`` (6, JointTracking's ν̈_fb); output ``directions`` (27) = [E⁻¹(v₁ + v_II) − N ν̈_fb;
    E⁻¹v_V; E⁻¹v_P]: the feedback enters the unscaled part, as it enters E⁻¹v₁ for the ETG
    (:func:`~etg_drake.model.tracking.shifted_directions_into`), so that it is part of b in (TW-18)
    and VCC keeps the torque with the feedback inside the margins."""

    def __init__(self) -> None:
        super().__init__()
        self._dirs = self.DeclareVectorInputPort("directions", N_DIRECTIONS)
        self._dyn = self.DeclareAbstractInputPort("dynamics", AbstractValue.Make(None))
        self._fb = self.DeclareVectorInputPort("nu_ddot", N_CONTROLS)
        self.DeclareVectorOutputPort(
            "directions", N_DIRECTIONS, self._calc, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def _calc(self, context: Context, output: BasicVector) -> None:
        dyn: RigidModelTerms = value(self._dyn, context)
        d, out = vector(self._dirs, context), storage(output)
        # [E⁻¹(v₁ + v_II); E⁻¹v_V] as the ETG's [E⁻¹v₁; E⁻¹v₂]: the first half shifted, the second copied
        shifted_directions_into(d[: 2 * N_Q], dyn.n, vector(self._fb, context), out[: 2 * N_Q])
        out[2 * N_Q :] = d[2 * N_Q :]


class WarpParameters(LeafSystem):
    """DP of (TW-18).  Inputs ``directions`` (27), ``dynamics``, ``state`` (18, for q̇); output ``coef``
    (24) = [g; a_V; a_P; b], τ = β g + σ a_V + σ² a_P + b."""

    def __init__(self, paper_damping: bool) -> None:
        super().__init__()
        self._paper = paper_damping
        self._dirs = self.DeclareVectorInputPort("directions", N_DIRECTIONS)
        self._dyn = self.DeclareAbstractInputPort("dynamics", AbstractValue.Make(None))
        self._state = self.DeclareVectorInputPort("state", 2 * N_Q)
        self.DeclareVectorOutputPort(
            "coef",
            N_COEF_ROWS * N_CONTROLS,
            self._calc,
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )

    def _calc(self, context: Context, output: BasicVector) -> None:
        dyn: RigidModelTerms = value(self._dyn, context)
        qdot = vector(self._state, context)[N_Q:]
        warp_coefficients_into(
            dyn.pm, dyn.pc, vector(self._dirs, context), qdot, self._paper, storage(output)
        )


class WarpScaling(LeafSystem):
    """TS of (TW).  Inputs ``directions`` (27), ``state`` (18, for q̇) and ``warp`` (3); outputs
    ``qddot`` (9) = β q̇ − E⁻¹(v₁ + v_II) − σ E⁻¹v_V − σ² E⁻¹v_P, and ``reference_directions`` (18) =
    [−q̈; 0]: what ReferenceModel reads as [E⁻¹v₁; E⁻¹v₂], so that it integrates this q̈ whatever its
    u (q̈_r = −(E⁻¹v₁ + u·0), Eq. 17's form).  On the online reference the instance that drives the
    reference model reads the directions without the feedback (the reference's own warped q̈)."""

    def __init__(self, paper_damping: bool) -> None:
        super().__init__()
        self._paper = paper_damping
        self._dirs = self.DeclareVectorInputPort("directions", N_DIRECTIONS)
        self._state = self.DeclareVectorInputPort("state", 2 * N_Q)
        self._warp = self.DeclareVectorInputPort("warp", N_WARP)
        deps = {self.all_input_ports_ticket()}
        self._qddot = self.DeclareVectorOutputPort("qddot", N_Q, self._calc, prerequisites_of_calc=deps)
        self.DeclareVectorOutputPort(
            "reference_directions", 2 * N_Q, self._calc_reference, prerequisites_of_calc=deps
        )

    def _calc_reference(self, context: Context, output: BasicVector) -> None:
        out = storage(output)
        out[:N_Q] = -vector(self._qddot, context)
        out[N_Q:] = 0.0

    def _calc(self, context: Context, output: BasicVector) -> None:
        sigma, beta, _ = vector(self._warp, context).tolist()
        qdot = vector(self._state, context)[N_Q:]
        warped_acceleration_into(vector(self._dirs, context), qdot, sigma, beta, self._paper, storage(output))
