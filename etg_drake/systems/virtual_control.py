"""VCC of Fig. 2: the virtual control u(t) (Eqs. 19–22)."""

from __future__ import annotations

import numpy as np
from pydrake.common.containers import namedview
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, EventStatus, LeafSystem

from etg_drake.coordinates import CONTROL_NAMES, N_Q
from etg_drake.model.virtual_control import (
    VirtualControl,
    least_violating,
    safety_margins,
    virtual_control_step,
)
from etg_drake.params import ControllerParams
from etg_drake.systems._ports import SUCCEEDED, as_drake, discrete_view, next_discrete, storage, vector
from etg_drake.systems.signals import AffineControls, size

VccState = namedview("VccState", ["u", "infeasible_steps"])
"""VCC's discrete state: u of the last step and the count of steps with an empty Eq. (20) set."""
Selection = namedview("Selection", ["u", "feasible"])
"""VCC's ``selection`` output: this step's u and 1.0 if Eq. (20)'s intersection was non-empty, else 0.0."""


class VirtualControlCalculator(LeafSystem):
    """Inputs ``ab`` (12 = [a; b] of Eq. 18, from DP) and ``e`` (9, Eq. 10); outputs ``selection``
    (:data:`Selection`, computed once per step), ``u`` (1, its u) and ``state`` (:data:`VccState`).

    State :data:`VccState`, updated every ``period`` from ``selection``.
    The output ``u`` is this step's value, from the last u, this step's a, b and
    ‖k − p_f‖ = ‖e[0:3]‖: u_rec by Eqs. (21)–(22), then Eq. (20).  The initial
    state is u = 1 for ``u_initial = "largest_feasible"`` (so u(0) is the largest
    value satisfying Eq. 20 at t = 0) or u = u0 for ``"fixed"``.
    """

    def __init__(self, controller: ControllerParams) -> None:
        super().__init__()
        self._c = controller
        self._idx = np.array([CONTROL_NAMES.index(n) for n in controller.limited_controls], dtype=np.int64)
        self._lo, self._hi = safety_margins(
            np.array(controller.tau_min), np.array(controller.tau_max), controller.eps_tau
        )
        self._ab = self.DeclareVectorInputPort("ab", size(AffineControls))
        self._rho_min, self._rho_max, self._period = controller.rho_min, controller.rho_max, controller.period
        self._e = self.DeclareVectorInputPort("e", N_Q)
        u_init = 1.0 if controller.u_initial == "largest_feasible" else controller.u0
        self._state = self.DeclareDiscreteState(as_drake([u_init, 0.0]))
        self._state_i = int(self._state)
        self.DeclarePeriodicDiscreteUpdateEvent(controller.period, 0.0, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)  # lets a caller (or a test) step it
        deps = {self.all_input_ports_ticket(), self.xd_ticket()}
        self._selection = self.DeclareVectorOutputPort(
            "selection", len(Selection.get_fields()), self._calc_selection, prerequisites_of_calc=deps
        )
        self.DeclareVectorOutputPort("u", 1, self._calc_u, prerequisites_of_calc=deps)
        self.DeclareStateOutputPort("state", self._state)

    def _select(self, context: Context) -> VirtualControl:
        u_prev = VccState(discrete_view(context, self._state_i)).u
        ab, e = vector(self._ab, context), vector(self._e, context)
        u, found = virtual_control_step(
            ab, e, u_prev, self._idx, self._lo, self._hi, self._rho_min, self._rho_max, self._period
        )
        if found:
            return VirtualControl(u, True)
        # empty intersection of Eq. (20): the least violation
        view = AffineControls(ab)
        return VirtualControl(
            least_violating(view.a[self._idx], view.b[self._idx], self._lo, self._hi), False
        )

    def _calc_selection(self, context: Context, output: BasicVector) -> None:
        vc = self._select(context)
        out = Selection(storage(output))
        out.u, out.feasible = vc.u, 1.0 if vc.feasible else 0.0

    def _calc_u(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, Selection(vector(self._selection, context)).u)

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        sel = Selection(vector(self._selection, context))
        new = VccState(next_discrete(state, self._state_i))  # holds the last state
        new.u = sel.u
        new.infeasible_steps += 1.0 - sel.feasible
        return SUCCEEDED
