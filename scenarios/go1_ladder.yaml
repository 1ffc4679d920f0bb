# #14's second robot: Go1 (example-robot-data; `python3 scripts/fetch-example-robot-data`
# first, which the test command runs) climbs 0.5 m up holds/go1_ladder.yaml, a 30 degree
# ladder, planned by `climb plan` (19 limb moves) with the robot's own torque limits
# (23.7 N·m hips and thighs, 35.55 N·m knees) and its feet as the spheres its URDF gives
# them, run by CFC and by joint-angle control of the same plan. Regenerate the plan with
#   climb plan target/example-robot-data/6.0.0/robots/go1_description/urdf/go1.urdf \
#     holds/go1_ladder.yaml --stance start --goal height=0.8 --out scenarios/go1_ladder.plan.yaml
description: Go1 climbs 0.5 m of holds/go1_ladder.yaml, planned by climb plan
plan: go1_ladder.plan.yaml           # names the robot and the holds
physics_rate: 2000
controller_rate: 200
cfc: {kp: [2000, 2000, 2000, 200, 200, 200], kd: [100, 100, 100, 10, 10, 10], centering: 0.01, friction_margin: 0.8}
joint: {kp: 150, kd: 3}
trials:                              # `climb sim scenarios/go1_ladder.yaml --trials N`: every
  hold_offsets: {radius: 0.02}       # hold the plan uses up to 2 cm from where it is believed
