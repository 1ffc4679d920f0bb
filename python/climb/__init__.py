"""climb: multi-limb climbing robots from Python.

Load a robot from its URDF, describe holds with friction cones, and ask whether the robot can
hold a stance: contact forces inside the cones, joint torques inside their limits, limbs free
of collision — with the forces, torques, margins and, when it cannot, why. The numbers are the
Rust library's (the package is built from the same code as the `climb` command) and arrays are
numpy's::

    import climb
    robot = climb.Model.from_urdf("robots/lemur.urdf")
    wall = climb.HoldSet.from_yaml("holds/lemur_wall.yaml")
    result = climb.check(robot, wall, stance="feasible")
    print(result.feasible, result.min_max_torque_ratio, result.friction_margin)

Errors are `ClimbError` (and its kinds `UrdfError`, `YamlError`, `UnreachableError`,
`InvalidInputError`) with the command line's one-line messages; wrong shapes are `ValueError`.
"""

from ._climb import (
    CfcController,
    CheckResult,
    ClimbError,
    Controller,
    ForceProgram,
    HoldSet,
    InvalidInputError,
    JointController,
    Model,
    Scenario,
    UnreachableError,
    UrdfError,
    YamlError,
    check,
    collide,
    kinematics,
    plan,
    simulate,
    sweep,
    trials,
)

__all__ = [
    "CfcController",
    "CheckResult",
    "ClimbError",
    "Controller",
    "ForceProgram",
    "HoldSet",
    "InvalidInputError",
    "JointController",
    "Model",
    "Scenario",
    "UnreachableError",
    "UrdfError",
    "YamlError",
    "check",
    "collide",
    "kinematics",
    "plan",
    "simulate",
    "sweep",
    "trials",
]
