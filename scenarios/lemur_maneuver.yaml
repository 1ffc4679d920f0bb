# Lemur on the vertical wall (holds/lemur_wall.yaml, stance `feasible`): raise the chassis
# 4 cm while translating 4 cm left (world +y: the robot's front, toward the fr limb), the paper's
# Fig. 7-8 manoeuvre, with the paper's 3 N·m limits and its 200 Hz controller.
description: Lemur raises its chassis while translating left on a vertical wall (paper Fig. 8)
robot: ../robots/lemur.urdf
holds: ../holds/lemur_wall.yaml
stance: feasible
duration: 3.5
physics_rate: 2000
controller_rate: 200
torque_limit: 3.0
trajectory:
  waypoints:            # [t, dx, dy, dz, droll, dpitch, dyaw]: chassis offset (world)
    - [0.0, 0, 0, 0, 0, 0, 0]
    - [0.5, 0, 0, 0, 0, 0, 0]
    - [3.0, 0, 0.04, 0.04, 0, 0, 0]
cfc: {kp: [3000, 3000, 3000, 300, 300, 300], kd: [120, 120, 120, 12, 12, 12], centering: 0.0, friction_margin: 0.85}
joint: {kp: 30, kd: 0.1}
