"""Joint-space tracking of the reference model (not in the paper): a computed-torque PID on ν."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, EventStatus, LeafSystem

from etg_drake.coordinates import N_CONTROLS, N_Q
from etg_drake.model.tracking import (
    feedback_into,
    integrate_feedback_into,
    shifted_directions_into,
    tracking_gains,
)
from etg_drake.params import TrackingParams
from etg_drake.systems._ports import (
    SUCCEEDED,
    discrete_view,
    next_discrete,
    set_vector,
    storage,
    value,
    vector,
)
from etg_drake.systems.rigid_model import RigidModelTerms
from etg_drake.systems.signals import Directions, TrackingFeedback, size


class JointTracking(LeafSystem):
    """Inputs ``reference`` (18, x_r), ``state`` (18, the robot's [q; q̇]), ``dynamics`` (for N(q)) and
    ``directions`` (18, from TG); outputs

    * ``directions`` (18): [E⁻¹v₁ − N ν̈_fb, E⁻¹v₂], what DP and TS read instead of TG's, so that
      the feedback is part of b (Eq. 18) and VCC limits the torque with it;
    * ``nu_ddot`` (6): the feedback acceleration ν̈_fb on (φ₁, φ₂, q₁…q₄);
    * ``feedback`` (18): [ν̈_fb, w, ν_r − ν] (6 each), computed once per step, what the other two
      outputs and the update read (and what the diagram logs, held by a C++ ``ZeroOrderHold``).

    State: [∫(ν_r − ν) dt (6), the low-passed velocity error w (6)], updated every ``period`` from
    ``feedback``.
    """

    def __init__(self, params: TrackingParams, period: float) -> None:
        super().__init__()
        self._gains = tracking_gains(params, period)
        self._h = period
        self._ref = self.DeclareVectorInputPort("reference", 2 * N_Q)
        self._x = self.DeclareVectorInputPort("state", 2 * N_Q)
        self._dyn = self.DeclareAbstractInputPort("dynamics", AbstractValue.Make(None))
        self._dirs = self.DeclareVectorInputPort("directions", size(Directions))
        self._state = self.DeclareDiscreteState(2 * N_CONTROLS)
        self._state_i = int(self._state)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        deps = {self.all_input_ports_ticket(), self.discrete_state_ticket(self._state)}
        self._fb = self.DeclareVectorOutputPort(
            "feedback", size(TrackingFeedback), self._calc_feedback, prerequisites_of_calc=deps
        )
        self._nu_ddot = self.DeclareVectorOutputPort(
            "nu_ddot", N_CONTROLS, self._calc_nu_ddot, prerequisites_of_calc=deps
        )
        self.DeclareVectorOutputPort(
            "directions", size(Directions), self._calc_directions, prerequisites_of_calc=deps
        )

    def _calc_feedback(self, context: Context, output: BasicVector) -> None:
        """:data:`TrackingFeedback` of this step (``feedback_into``)."""
        out = TrackingFeedback(storage(output))
        g = self._gains
        feedback_into(
            vector(self._ref, context),
            vector(self._x, context),
            discrete_view(context, self._state_i),
            g.kp,
            g.kd,
            g.ki,
            g.alpha,
            out.nu_ddot,
            out.w,
            out.position_error,
        )

    def _calc_nu_ddot(self, context: Context, output: BasicVector) -> None:
        set_vector(output, TrackingFeedback(vector(self._fb, context)).nu_ddot)

    def _calc_directions(self, context: Context, output: BasicVector) -> None:
        dyn: RigidModelTerms = value(self._dyn, context)
        fb = TrackingFeedback(vector(self._fb, context))
        shifted_directions_into(vector(self._dirs, context), dyn.n, fb.nu_ddot, storage(output))

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        integrate_feedback_into(
            discrete_view(context, self._state_i),
            vector(self._fb, context),
            self._h,
            next_discrete(state, self._state_i),
        )
        return SUCCEEDED
