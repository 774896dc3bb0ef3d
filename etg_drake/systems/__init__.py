"""The blocks of the paper's Figs. 1–2 as Drake ``LeafSystem``s, one file per block.

Each block is a thin wrapper: it declares named ports (and state, where the
block has memory) and calls one pure function of :mod:`etg_drake.model`.
Every output declares what it depends on (its inputs, and its discrete state
where it has one, never time), so a value computed for a controller update is
reused by the loggers that sample it, instead of being computed again.  A block's math is
in the file of the same name in :mod:`etg_drake.model` (the error block, TG, DP, VCC, TS, DM).
The packed vectors the blocks pass (directions, ab, the tracking feedback) are named by the
``namedview``s of ``signals.py``.

=========================  ===========================  ====================================================
block (paper)              file                         function
=========================  ===========================  ====================================================
state → (q, q̇)             ``state_projection.py``      plant ``StateMap.paper_state_into``
error e, k/HC/AC (Eq. 10)  ``error_block.py``           ``model.error_block.ErrorTermsEvaluator``
TG (Eq. 12)                ``trajectory_generator.py``  ``model.trajectory_generator.directions_into``
M(q), c(q, q̇) (Eq. 13)     ``rigid_model.py``           plant ``RigidModel.controller_terms``
DP (Eq. 18)                ``dynamic_parameters.py``    ``model.dynamic_parameters.affine_controls_into``
VCC (Eqs. 19–22)           ``virtual_control.py``       ``model.virtual_control.virtual_control_step``
TS (Eq. 17)                ``trajectory_scaling.py``    ``model.trajectory_scaling.scaled_acceleration_into``
DM (Eq. 15)                ``dynamic_model.py``         ``model.dynamic_model.controls_into``
reference model x_r        ``reference_model.py``       ``model.tracking.reference_step_into``
tracking PID (ν̈_fb)        ``joint_tracking.py``        ``model.tracking``
offline reference q(t)     ``trajectory_reference.py``  a pydrake ``Trajectory``
etg_timewarp blocks        ``time_warp.py``,            ``model.time_warp``, ``model.warp_control``,
                           ``warp_control.py``,         ``model.lookahead``
                           ``lookahead.py``
=========================  ===========================  ====================================================

The last four are not in the paper: with the ``OnlineReference`` variant of the scenario's
``reference`` (what ``controller.tracking.enabled`` selects) the generator runs on its own
reference model and the robot tracks it (docs/controller.md, "Tracking the reference"); with
``TrajectoryReference`` it tracks an offline q(t) ("The reference seam").  The
``time_warp.py``, ``warp_control.py`` and ``lookahead.py`` blocks (directions, DP, VCC, TS of the
time-warped generator and its look-ahead) are
``generator: etg_timewarp``'s, not the paper's (docs/controller.md, "The time-warped generator").
"""

from etg_drake.systems.dynamic_model import DynamicModel
from etg_drake.systems.dynamic_parameters import DynamicParameters
from etg_drake.systems.error_block import ErrorBlock
from etg_drake.systems.joint_tracking import JointTracking
from etg_drake.systems.reference_model import ReferenceModel
from etg_drake.systems.rigid_model import RigidModelBlock
from etg_drake.systems.state_projection import StateProjection
from etg_drake.systems.trajectory_generator import TrajectoryGenerator
from etg_drake.systems.trajectory_reference import TrajectoryReferenceSource
from etg_drake.systems.trajectory_scaling import TrajectoryScaling
from etg_drake.systems.virtual_control import VirtualControlCalculator

__all__ = [
    "DynamicModel",
    "DynamicParameters",
    "ErrorBlock",
    "JointTracking",
    "ReferenceModel",
    "RigidModelBlock",
    "StateProjection",
    "TrajectoryGenerator",
    "TrajectoryReferenceSource",
    "TrajectoryScaling",
    "VirtualControlCalculator",
]
