"""Integrate the trajectory generator (Eq. 12) on the ideal model — no dynamics, no Drake systems.

From q₀ = [0, 0, 0, 0, 0, 0, −π/8, π/8, 0], q̇₀ = 0 to p_f = [2.0, 1.0, 0.3]
(Section 5.2), print k(q₀), the task time, the final error, the largest
|A(q) q̇| and the manipulability at start and end.

    python examples/ideal_model.py
"""

from __future__ import annotations

from etg_drake.ideal_report import run_ideal_report
from etg_drake.params import ControllerParams, RobotParams


def main() -> None:
    robot = RobotParams()  # Table 1, with r = 0.05 (docs/paper-notes.md)
    controller = ControllerParams()  # Λ_P = 1.75, Λ_V = 2.1 √Λ_P, Λ_II = 1
    report = run_ideal_report(robot, controller, duration=12.0)
    for line in report.lines():
        print(line)


if __name__ == "__main__":
    main()
