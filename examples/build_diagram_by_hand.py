"""Build the ETG diagram of Fig. 2 by hand from the package's blocks, run it, and print a few figures.

`etg_drake.diagram.build_diagram` does the same in one call (with loggers, the tracking loop and
every generator of the registry); this script adds the paper's loop box by box, with the functions
the ETG's own module composes (`etg_drake.generators.paper_blocks`), so that a block can be swapped
(here: a larger safety margin ε_τ for VCC).

    python examples/build_diagram_by_hand.py [--duration 9]
"""

from __future__ import annotations

import argparse

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from etg_drake.generators.base import GeneratorInputs, LoopBuilder
from etg_drake.generators.paper_blocks import (
    add_error,
    add_scaling,
    add_trajectory_generator,
    add_virtual_control,
)
from etg_drake.params import ControllerParams, RobotParams
from etg_drake.plant.params import PlantParams
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.plant.youbot import add_tau_input, add_youbot_plant
from etg_drake.scenario import paper_scenario
from etg_drake.simulate import settled_plant_state
from etg_drake.systems import DynamicModel, RigidModelBlock, StateProjection


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=9.0, help="simulated seconds")
    duration = parser.parse_args().duration
    robot, plant_params = RobotParams(), PlantParams()
    controller = ControllerParams(eps_tau=0.3)  # wider safety margins than Table 1's 0.1
    target = np.array([2.0, 1.0, 0.3])

    builder = DiagramBuilder()
    youbot = add_youbot_plant(builder, robot, plant_params)  # the compliant youBot + accelerometer
    loop = LoopBuilder(builder, target, robot, controller, RigidModel(robot, plant_params))
    # plant state -> (q, q̇), against the last step's [q; q̇] (held), which keeps the heading θ continuous
    projection = loop.add("state_projection", StateProjection(youbot.state_map))
    builder.Connect(youbot.plant.get_state_output_port(), projection.GetInputPort("plant_state"))
    state = projection.GetOutputPort("state")
    loop.connect(loop.hold("state_hold", state), projection, "held")
    # M, c, N, B of the controller's rigid model at the measured state
    dynamics = loop.add("rigid_model", RigidModelBlock(loop.rigid))
    loop.connect(state, dynamics, "state")
    inputs = GeneratorInputs(state, True, dynamics.GetOutputPort("dynamics"))

    err, _ = add_error(loop, inputs)  # e of Eq. (10)
    tg = add_trajectory_generator(loop, err)  # Eq. (12): the directions E⁻¹v₁, E⁻¹v₂
    directions = tg.GetOutputPort("directions")
    _, vcc = add_virtual_control(loop, inputs, directions, err.GetOutputPort("e"))  # Eqs. (18)-(22)
    ts = add_scaling(loop, directions, vcc.GetOutputPort("u"))  # Eq. (17)
    dm = loop.add("DM", DynamicModel())  # τ of Eq. (15)
    loop.connect(ts.GetOutputPort("qddot"), dm, "qddot")
    loop.connect(dynamics.GetOutputPort("dynamics"), dm, "dynamics")
    # τ is held for one controller period and mapped to the plant's actuation order
    tau = loop.hold("tau_hold", dm.GetOutputPort("tau"))
    builder.Connect(tau, add_tau_input(builder, youbot))
    tau_log = LogVectorOutput(tau, builder, controller.period)
    u_log = LogVectorOutput(vcc.GetOutputPort("u"), builder, controller.period)
    diagram = builder.Build()

    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = youbot.plant.GetMyMutableContextFromRoot(context)
    youbot.plant.SetPositionsAndVelocities(plant_context, settled_plant_state(paper_scenario("etg")))
    simulator.AdvanceTo(duration)

    tau_data = tau_log.FindLog(context).data()
    u = u_log.FindLog(context).data()[0]
    q, _ = youbot.to_paper(youbot.plant.GetPositionsAndVelocities(plant_context))
    print(f"ε_τ = {controller.eps_tau}: margins ±{0.2 * (1 - controller.eps_tau):.3f} N·m")
    print(f"peak wheel torques {np.abs(tau_data[:2]).max(axis=1).round(4)} N·m, u(0) = {u[1]:.3f}")
    print(f"platform at t = {duration:g} s: x_c = {q[0]:.3f} m, y_c = {q[1]:.3f} m, θ = {q[2]:.3f} rad")


if __name__ == "__main__":
    main()
