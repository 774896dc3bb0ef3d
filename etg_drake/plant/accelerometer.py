"""The tip accelerometer (Section 5.2's LIS2DH) and its logger.

``pydrake.systems.sensors.Accelerometer`` on the tip body, wired by hand
to the plant's body pose, spatial velocity and spatial acceleration
outputs (the Python bindings have no ``AddToDiagram``).  It reports the
proper acceleration of the sensor point, ``a − g``, in the sensor frame S:
at rest it reads +9.81 m/s² along the sensor's up axis.

Sensor frame at the default placement (``PlantParams.sensor_offset`` /
``sensor_rpy`` zero): origin at the arm tip, S_x along link 4 (forward at
q₀), S_y to the left, S_z up when link 4 is horizontal (as at q₀).  We
read the paper's X, Y, Z as these axes.
"""

from __future__ import annotations

import dataclasses

from pydrake.common import RandomDistribution
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import Adder, Gain, LogVectorOutput, RandomSource, VectorLogSink
from pydrake.systems.sensors import Accelerometer

from etg_drake.plant._typing import arr
from etg_drake.plant.params import PlantParams
from etg_drake.plant.sdf import TIP_FRAME


@dataclasses.dataclass
class AccelerometerHandles:
    sensor: Accelerometer
    logger: VectorLogSink
    """Logs the 3-vector reading (plus noise, if any) every ``PlantParams.sensor_log_period``."""
    output: OutputPort
    """The (noisy, if ``sensor_noise_std`` > 0) reading that the logger records."""


def add_tip_accelerometer(
    builder: DiagramBuilder, plant: MultibodyPlant, params: PlantParams
) -> AccelerometerHandles:
    """Add the accelerometer at the frame ``tip`` (plus the placement offset) and a logger."""
    tip = plant.GetFrameByName(TIP_FRAME)
    X_TS = RigidTransform(RollPitchYaw(arr(params.sensor_rpy)), arr(params.sensor_offset))
    X_BS = tip.GetFixedPoseInBodyFrame().multiply(X_TS)
    sensor = Accelerometer(tip.body(), X_BS, plant.gravity_field().gravity_vector())
    builder.AddSystem(sensor)
    sensor.set_name("tip_accelerometer")
    builder.Connect(plant.get_body_poses_output_port(), sensor.get_body_poses_input_port())
    builder.Connect(plant.get_body_spatial_velocities_output_port(), sensor.get_body_velocities_input_port())
    builder.Connect(
        plant.get_body_spatial_accelerations_output_port(), sensor.get_body_accelerations_input_port()
    )
    output = sensor.get_measurement_output_port()
    if params.sensor_noise_std > 0.0:
        noise = RandomSource(RandomDistribution.kGaussian, 3, params.sensor_log_period)
        builder.AddSystem(noise)
        noise.set_name("tip_accelerometer_noise")
        scale = Gain(params.sensor_noise_std, 3)
        builder.AddSystem(scale)
        adder = Adder(2, 3)
        builder.AddSystem(adder)
        adder.set_name("tip_accelerometer_noisy")
        builder.Connect(noise.get_output_port(0), scale.get_input_port())
        builder.Connect(scale.get_output_port(), adder.get_input_port(0))
        builder.Connect(output, adder.get_input_port(1))
        output = adder.get_output_port()
    logger = LogVectorOutput(output, builder, params.sensor_log_period)
    logger.set_name("tip_accelerometer_log")
    return AccelerometerHandles(sensor=sensor, logger=logger, output=output)
