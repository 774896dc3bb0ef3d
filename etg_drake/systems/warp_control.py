"""VCC of ``generator: etg_timewarp`` (docs/controller.md, "The time-warped generator"): (σ, β)
each step by :func:`~etg_drake.model.warp_control.select_warp`, with σ recovering by Eqs. (21)–(22)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, EventStatus, LeafSystem

from etg_drake.coordinates import CONTROL_NAMES, N_CONTROLS, N_Q
from etg_drake.model.time_warp import N_COEF_ROWS
from etg_drake.model.virtual_control import growth_coefficient, recover, safety_margins
from etg_drake.model.warp_control import select_warp, warp_ceiling
from etg_drake.params import ControllerParams
from etg_drake.systems._ports import SUCCEEDED, as_drake, discrete, set_discrete, set_vector, vector

if TYPE_CHECKING:
    from etg_drake.generators.etg_timewarp import EtgTimewarpConfig

N_WARP = 3
"""The ``warp`` port: [σ, β, σ cap of the look-ahead]."""


class _Limits:
    """The limited controls' indices and ε-margins (Eq. 19), prepared once."""

    def __init__(self, controller: ControllerParams) -> None:
        self.idx = np.array([CONTROL_NAMES.index(n) for n in controller.limited_controls], dtype=np.int64)
        self.lo, self.hi = safety_margins(
            np.array(controller.tau_min), np.array(controller.tau_max), controller.eps_tau
        )


class WarpControl(LeafSystem):
    """VCC of (TW).  Inputs ``coef`` (24, from DP), ``e`` (9) and ``bound`` (2, [σ cap, β_des] from
    the look-ahead); outputs ``u`` (1; u = σ² for constant ζ, σ for the paper's damping), ``warp``
    (3) = [σ, β, σ cap] (what the diagram logs, held by a C++ ``ZeroOrderHold``) and ``state`` =
    [σ of the last step, infeasible-step count, braking-step count].  The step's selection,
    [σ, β, σ cap, feasible, braked], is computed once (output ``selection``) and read by the others.

    Each step: σ_rec by Eqs. (21)–(22) from the last σ (σ plays u's part), capped by the look-ahead, then
    :func:`~etg_drake.model.time_warp.select_warp`.
    """

    def __init__(self, controller: ControllerParams, tw: EtgTimewarpConfig) -> None:
        super().__init__()
        self._c, self._paper, self._brake = controller, tw.paper_damping, tw.brake_rate_max
        self._lim, self._rho_scale, self._x_max = _Limits(controller), tw.rho_scale, tw.sigma_max
        self._blend = tw.sigma_max_distance_m
        self._coef = self.DeclareVectorInputPort("coef", N_COEF_ROWS * N_CONTROLS)
        self._e = self.DeclareVectorInputPort("e", N_Q)
        self._bound = self.DeclareVectorInputPort("bound", 2)
        if controller.u_initial == "largest_feasible":  # σ(0): the largest feasible value
            x_init = tw.sigma_max
        else:
            x_init = controller.u0 if self._paper else math.sqrt(controller.u0)
        self._state = self.DeclareDiscreteState(as_drake([x_init, 0.0, 0.0]))
        self._state_i = int(self._state)
        self.DeclarePeriodicDiscreteUpdateEvent(controller.period, 0.0, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        deps = {self.all_input_ports_ticket(), self.discrete_state_ticket(self._state)}
        self._sel = self.DeclareVectorOutputPort(
            "selection", N_WARP + 2, self._calc_selection, prerequisites_of_calc=deps
        )
        self._warp = self.DeclareVectorOutputPort("warp", N_WARP, self._calc_warp, prerequisites_of_calc=deps)
        self.DeclareVectorOutputPort("u", 1, self._calc_u, prerequisites_of_calc=deps)
        self.DeclareStateOutputPort("state", self._state)

    def _select(self, context: Context) -> tuple[Any, float]:
        c = self._c
        x_prev = float(context.get_discrete_state(self._state_i).GetAtIndex(0))
        e = vector(self._e, context)
        ex, ey, ez = e[:3].tolist()
        dist = math.sqrt(ex * ex + ey * ey + ez * ez)  # ‖k − p_f‖
        rho = self._rho_scale * growth_coefficient(dist, c.rho_min, c.rho_max)
        x_max = warp_ceiling(dist, self._x_max, self._blend)
        # Eq. (21) on the warp speed σ (u for the paper's damping), towards its ceiling
        x_rec = x_max * recover(min(x_prev, x_max) / x_max, rho, c.period)
        cap, beta_des = vector(self._bound, context).tolist()
        lim = self._lim
        vc = select_warp(
            vector(self._coef, context),
            lim.idx,
            lim.lo,
            lim.hi,
            min(x_rec, cap),
            beta_des,
            self._brake,
            x_max,
        )
        return vc, cap

    def _calc_selection(self, context: Context, output: BasicVector) -> None:
        vc, cap = self._select(context)
        set_vector(output, np.array([vc.sigma, vc.beta, cap, float(vc.feasible), float(vc.braked)]))

    def _calc_warp(self, context: Context, output: BasicVector) -> None:
        set_vector(output, vector(self._sel, context)[:N_WARP])

    def _calc_u(self, context: Context, output: BasicVector) -> None:
        x = float(vector(self._warp, context)[0])
        output.SetAtIndex(0, x if self._paper else x * x)

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        sigma, _, _, feasible, braked = vector(self._sel, context).tolist()
        old = discrete(context, self._state)
        set_discrete(state, self._state, [sigma, old[1] + (1.0 - feasible), old[2] + braked])
        return SUCCEEDED
