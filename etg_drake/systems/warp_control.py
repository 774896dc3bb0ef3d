"""VCC of ``generator: etg_timewarp`` (docs/controller.md, "The time-warped generator"): (σ, β)
each step by :func:`~etg_drake.model.warp_control.select_warp`, with σ recovering by Eqs. (21)–(22)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from etg_drake.coordinates import CONTROL_NAMES, N_CONTROLS, N_Q
from etg_drake.model.time_warp import N_COEF_ROWS
from etg_drake.model.virtual_control import growth_coefficient, recover, safety_margins
from etg_drake.model.warp_control import select_warp, warp_ceiling
from etg_drake.params import ControllerParams
from etg_drake.systems._ports import storage, vector

if TYPE_CHECKING:
    from etg_drake.generators.etg_timewarp import EtgTimewarpConfig

N_WARP = 3
"""The ``warp`` signal: [σ, β, σ cap of the look-ahead]."""
CONTROL_SPLIT = [N_WARP, 1, 2]
"""WarpControl's ``control`` = [warp (3); u (1); the counts of infeasible and of braking steps (2)]."""


class _Limits:
    """The limited controls' indices and ε-margins (Eq. 19), prepared once."""

    def __init__(self, controller: ControllerParams) -> None:
        self.idx = np.array([CONTROL_NAMES.index(n) for n in controller.limited_controls], dtype=np.int64)
        self.lo, self.hi = safety_margins(
            np.array(controller.tau_min), np.array(controller.tau_max), controller.eps_tau
        )


class WarpControl(LeafSystem):
    """VCC of (TW).  Inputs ``coef`` (24, from DP), ``e`` (9), ``bound`` (2, [σ cap, β_des] from the
    look-ahead) and ``last`` (6, the last step's ``control``); output ``control`` (6, computed once
    per step) = [σ, β, σ cap (the ``warp`` the diagram logs, held); u (u = σ² for constant ζ, σ for
    the paper's damping); the counts of infeasible and of braking steps, this one included]
    (:data:`CONTROL_SPLIT`).

    Each step: σ_rec by Eqs. (21)–(22) from the last σ (σ plays u's part), capped by the look-ahead, then
    :func:`~etg_drake.model.time_warp.select_warp`.  The diagram closes ``last`` through a C++
    one-period delay of ``control`` (``warp_control_memory``) that starts at :meth:`initial_state`.
    """

    SPLIT = CONTROL_SPLIT
    """The parts of ``control`` (what the diagram splits it into)."""

    def __init__(self, controller: ControllerParams, tw: EtgTimewarpConfig) -> None:
        super().__init__()
        self._c, self._paper, self._brake = controller, tw.paper_damping, tw.brake_rate_max
        self._lim, self._rho_scale, self._x_max = _Limits(controller), tw.rho_scale, tw.sigma_max
        self._blend = tw.sigma_max_distance_m
        if controller.u_initial == "largest_feasible":  # σ(0): the largest feasible value
            self._x_init = tw.sigma_max
        else:
            self._x_init = controller.u0 if self._paper else math.sqrt(controller.u0)
        self._coef = self.DeclareVectorInputPort("coef", N_COEF_ROWS * N_CONTROLS)
        self._e = self.DeclareVectorInputPort("e", N_Q)
        self._bound = self.DeclareVectorInputPort("bound", 2)
        n = sum(CONTROL_SPLIT)
        self._last = self.DeclareVectorInputPort("last", n)
        self.DeclareVectorOutputPort(
            "control", n, self._calc, prerequisites_of_calc={self.all_input_ports_ticket()}
        )

    def initial_state(self) -> np.ndarray:
        """The memory before the first step: σ(0)'s start (its largest value, or from u0), no counts."""
        out = np.zeros(sum(CONTROL_SPLIT))
        out[0] = self._x_init
        return out

    def _calc(self, context: Context, output: BasicVector) -> None:
        c = self._c
        last = vector(self._last, context)
        x_prev = float(last[0])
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
        out = storage(output)
        out[0], out[1], out[2] = vc.sigma, vc.beta, cap
        out[3] = vc.sigma if self._paper else vc.sigma * vc.sigma
        out[4] = last[4] + (0.0 if vc.feasible else 1.0)
        out[5] = last[5] + (1.0 if vc.braked else 0.0)
