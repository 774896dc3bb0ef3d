"""The one place that builds the controller-and-plant diagram of Figs. 1–2 from a scenario.

    plant state ─► StateProjection ─► [q; q̇] ─► ErrorBlock (Eq. 10) ─► TG (Eq. 12)
                                        └──► RigidModelBlock (M, c, N, B)
    tg:   TG.q̈' ───────────────────────────────────────────► DM (Eq. 15) ─► ZOH ─► τ ─► plant
    etg:  TG ─► DP (Eq. 18) ─► VCC (Eqs. 19–22) ─► TS (Eq. 17) ─► DM ─► ZOH ─► τ ─► plant
    etg_timewarp (not in the paper): e's terms ─► WarpDirections ─► DP ─► VCC (σ, β) ─► TS ─► DM …,
          with a LookAhead (prediction from the state, σ cap and β_des) into VCC; on the online
          reference WarpFeedback adds JointTracking's N ν̈_fb between WarpDirections and DP / TS,
          and a second TS (without the feedback) drives the reference model

What the generator closes on is the reference seam (:func:`add_reference`, one builder per
variant of the scenario's ``reference``, etg_drake/reference.py).  The paper's loop is
``StateFeedback`` (above).  With ``OnlineReference`` (not in the paper; what
``controller.tracking.enabled`` selects) the generator reads a reference model instead of the
plant, and a tracking PID makes the robot follow it:

    ReferenceModel x_r ─► ErrorBlock ─► TG ─► JointTracking (+ N ν̈_fb from x_r − x) ─► DP / TS ─► DM
          ▲───────────────── q̈ of Eq. (17) at x_r (TG's directions, u) ◄──┘

With ``TrajectoryReference`` an offline q(t) replaces the generator:

    TrajectoryReferenceSource [q; q̇](t), [−q̈(t); 0] ─► JointTracking ─► TS (u ≡ 1) ─► DM

The controller blocks are direct-feedthrough functions of the sampled plant
state; the zero-order holds sample the chain every ``controller.period`` and
hold τ (and u) in between, like the youBot's EtherCAT loop.  The plant
therefore applies at step k the τ computed from the state of step k − 1.
"""

from etg_drake.diagram.build import (
    LOGGED,
    PLANT_BOX,
    SOURCES,
    BuiltDiagram,
    DerivedLog,
    build_diagram,
)
from etg_drake.diagram.seam import LoopBlocks, Seam, add_reference

__all__ = [
    "LOGGED",
    "PLANT_BOX",
    "SOURCES",
    "BuiltDiagram",
    "DerivedLog",
    "LoopBlocks",
    "Seam",
    "add_reference",
    "build_diagram",
]
