"""The simulated youBot (Section 5.1) and the controller's rigid model (Eq. 13, Eq. 15).

* :mod:`~etg_drake.plant.params` — :class:`PlantParams` (time step, compliance, contact, sensor);
* :mod:`~etg_drake.plant.sdf` — the SDFormat text from RobotParams + PlantParams;
* :mod:`~etg_drake.plant.youbot` — the discrete SAP plant with contact, state and control maps;
* :mod:`~etg_drake.plant.friction` — Eq. (26) read as a rim force, smoothed;
* :mod:`~etg_drake.plant.accelerometer` — the tip accelerometer and its log;
* :mod:`~etg_drake.plant.rigid_model` — :class:`RigidModel`: M(q), c(q, q̇), B, Eq. (15);
* :mod:`~etg_drake.plant.meshcat` — Meshcat visualization.
"""

from etg_drake.plant.params import CompliantJointParams, PlantParams

__all__ = ["CompliantJointParams", "PlantParams"]
