"""Build the ETG diagram of Fig. 2 by hand from the public blocks, run it, and print a few figures.

`etg_drake.diagram.build_diagram` does the same in one call; this script spells out every
connection so that a block can be swapped (here: a larger safety margin ε_τ for VCC).

    python examples/build_diagram_by_hand.py [--duration 9]
"""

from __future__ import annotations

import argparse

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain, ZeroOrderHold

from etg_drake.params import ControllerParams, RobotParams
from etg_drake.plant.params import PlantParams
from etg_drake.plant.rigid_model import RigidModel
from etg_drake.plant.youbot import actuation_gain_matrix, add_youbot_plant
from etg_drake.scenario import paper_scenario
from etg_drake.simulate import settled_plant_state
from etg_drake.systems import (
    DynamicModel,
    DynamicParameters,
    ErrorBlock,
    RigidModelBlock,
    StateProjection,
    TrajectoryGenerator,
    TrajectoryScaling,
    VirtualControlCalculator,
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=9.0, help="simulated seconds")
    duration = parser.parse_args().duration
    robot, plant_params = RobotParams(), PlantParams()
    controller = ControllerParams(eps_tau=0.3)  # wider safety margins than Table 1's 0.1
    target = np.array([2.0, 1.0, 0.3])
    period = controller.period

    builder = DiagramBuilder()
    youbot = add_youbot_plant(builder, robot, plant_params)  # the compliant youBot + accelerometer
    blocks = {
        "projection": StateProjection(youbot.state_map),  # plant state -> (q, q̇)
        "error": ErrorBlock(target, robot, controller),  # e of Eq. (10)
        "TG": TrajectoryGenerator(),  # Eq. (12), from the error block's terms
        "dynamics": RigidModelBlock(RigidModel(robot, plant_params)),  # M, c, N, B
        "DP": DynamicParameters(),  # a, b of Eq. (18)
        "VCC": VirtualControlCalculator(controller),  # u of Eqs. (19)-(22)
        "TS": TrajectoryScaling(),  # Eq. (17)
        "DM": DynamicModel(),  # τ of Eq. (15)
    }
    for name, system in blocks.items():
        builder.AddSystem(system)
        system.set_name(name)
    b = blocks
    builder.Connect(youbot.plant.get_state_output_port(), b["projection"].GetInputPort("plant_state"))
    # the last step's [q; q̇], held, against which the projection keeps the heading θ continuous
    state_hold = builder.AddSystem(ZeroOrderHold(period, 18))
    builder.Connect(b["projection"].GetOutputPort("state"), state_hold.get_input_port())
    builder.Connect(state_hold.get_output_port(), b["projection"].GetInputPort("held"))
    # [q; q̇] feeds the error block and the rigid dynamics (M, c, N at the measured state)
    builder.Connect(b["projection"].GetOutputPort("state"), b["error"].GetInputPort("state"))
    builder.Connect(b["projection"].GetOutputPort("state"), b["dynamics"].GetInputPort("state"))
    builder.Connect(b["error"].GetOutputPort("terms"), b["TG"].GetInputPort("terms"))
    builder.Connect(b["TG"].GetOutputPort("directions"), b["DP"].GetInputPort("directions"))
    builder.Connect(b["dynamics"].GetOutputPort("dynamics"), b["DP"].GetInputPort("dynamics"))
    builder.Connect(b["DP"].GetOutputPort("ab"), b["VCC"].GetInputPort("ab"))  # [a; b] of Eq. (18)
    builder.Connect(b["error"].GetOutputPort("e"), b["VCC"].GetInputPort("e"))
    builder.Connect(b["TG"].GetOutputPort("directions"), b["TS"].GetInputPort("directions"))
    builder.Connect(b["VCC"].GetOutputPort("u"), b["TS"].GetInputPort("u"))
    builder.Connect(b["TS"].GetOutputPort("qddot"), b["DM"].GetInputPort("qddot"))
    builder.Connect(b["dynamics"].GetOutputPort("dynamics"), b["DM"].GetInputPort("dynamics"))
    # τ is held for one controller period and mapped to the plant's actuation order
    hold = builder.AddSystem(ZeroOrderHold(period, 6))
    to_plant = builder.AddSystem(MatrixGain(actuation_gain_matrix(youbot)))
    builder.Connect(b["DM"].GetOutputPort("tau"), hold.get_input_port())
    builder.Connect(hold.get_output_port(), to_plant.get_input_port())
    builder.Connect(to_plant.get_output_port(), youbot.plant.get_actuation_input_port())
    tau_log = LogVectorOutput(hold.get_output_port(), builder, period)
    u_log = LogVectorOutput(b["VCC"].GetOutputPort("u"), builder, period)
    diagram = builder.Build()

    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = youbot.plant.GetMyMutableContextFromRoot(context)
    youbot.plant.SetPositionsAndVelocities(plant_context, settled_plant_state(paper_scenario("etg")))
    simulator.AdvanceTo(duration)

    tau = tau_log.FindLog(context).data()
    u = u_log.FindLog(context).data()[0]
    q, _ = youbot.to_paper(youbot.plant.GetPositionsAndVelocities(plant_context))
    print(f"ε_τ = {controller.eps_tau}: margins ±{0.2 * (1 - controller.eps_tau):.3f} N·m")
    print(f"peak wheel torques {np.abs(tau[:2]).max(axis=1).round(4)} N·m, u(0) = {u[1]:.3f}")
    print(f"platform at t = {duration:g} s: x_c = {q[0]:.3f} m, y_c = {q[1]:.3f} m, θ = {q[2]:.3f} rad")


if __name__ == "__main__":
    main()
