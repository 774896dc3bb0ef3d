"""Joint-space tracking of the reference model (not in the paper): a computed-torque PID on ν."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, EventStatus, LeafSystem

from etg_drake.coordinates import N_CONTROLS, N_Q
from etg_drake.model.tracking import feedback_into, shifted_directions_into, tracking_gains
from etg_drake.params import TrackingParams
from etg_drake.systems._ports import discrete, discrete_view, set_discrete, storage, value, vector
from etg_drake.systems.rigid_dynamics import DynamicsTerms


class JointTracking(LeafSystem):
    """Inputs ``reference`` (18, x_r), ``state`` (18, the robot's [q; q̇]), ``dynamics`` (for N(q)) and
    ``directions`` (18, from TG); outputs

    * ``directions`` (18): [E⁻¹v₁ − N ν̈_fb, E⁻¹v₂], what DP and TS read instead of TG's, so that
      the feedback is part of b (Eq. 18) and VCC limits the torque with it;
    * ``nu_ddot`` (6): the feedback acceleration ν̈_fb on (φ₁, φ₂, q₁…q₄).

    State: [∫(ν_r − ν) dt (6), the low-passed velocity error w (6)], updated every ``period``.
    """

    def __init__(self, params: TrackingParams, period: float) -> None:
        super().__init__()
        self._gains = tracking_gains(params, period)
        self._h = period
        self._ref = self.DeclareVectorInputPort("reference", 2 * N_Q)
        self._x = self.DeclareVectorInputPort("state", 2 * N_Q)
        self._dyn = self.DeclareAbstractInputPort("dynamics", AbstractValue.Make(None))
        self._dirs = self.DeclareVectorInputPort("directions", 2 * N_Q)
        self._state = self.DeclareDiscreteState(2 * N_CONTROLS)
        self._state_i = int(self._state)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        deps = {self.all_input_ports_ticket(), self.xd_ticket()}
        self._fb = self.DeclareVectorOutputPort(
            "nu_ddot", N_CONTROLS, self._calc_fb, prerequisites_of_calc=deps
        )
        self.DeclareVectorOutputPort("directions", 2 * N_Q, self._calc_directions, prerequisites_of_calc=deps)

    def _feedback(self, context: Context, nu_ddot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """ν̈_fb for this step into ``nu_ddot`` (``feedback_into``); returns (w, ν_r − ν)."""
        w, ep = np.empty(N_CONTROLS), np.empty(N_CONTROLS)
        g = self._gains
        feedback_into.impl(
            vector(self._ref, context),
            vector(self._x, context),
            discrete_view(context, self._state_i),
            g.kp,
            g.kd,
            g.ki,
            g.alpha,
            nu_ddot,
            w,
            ep,
        )
        return w, ep

    def _calc_fb(self, context: Context, output: BasicVector) -> None:
        self._feedback(context, storage(output))

    def _calc_directions(self, context: Context, output: BasicVector) -> None:
        dyn: DynamicsTerms = value(self._dyn, context)
        fb = vector(self._fb, context)
        shifted_directions_into.impl(vector(self._dirs, context), dyn.n, fb, storage(output))

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        w, ep = self._feedback(context, np.empty(N_CONTROLS))
        integral = discrete(context, self._state)[:N_CONTROLS] + self._h * ep
        set_discrete(state, self._state, np.concatenate([integral, w]))
        return EventStatus.Succeeded()
