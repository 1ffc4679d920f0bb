# Lemur climbs 1 m up holds/lemur_climb_wall.yaml (#14): the plan of `climb plan` (38 limb
# moves, chassis shifts between them), run by CFC with its steps (unload and break-away, swing,
# touch-down, load, retries beside a hold not found) and by joint-angle control of the same
# plan. Regenerate the plan with
#   climb plan robots/lemur.urdf holds/lemur_climb_wall.yaml --stance start --goal height=1.5 \
#     --torque-limit 3 --out scenarios/lemur_climb.plan.yaml
# (the defaults: a 2 cm lift, each approach's last 1.5 cm straight down the hold's normal, so
# that a hold higher than believed is met from above).
description: Lemur climbs 1 m of holds/lemur_climb_wall.yaml, planned by climb plan
plan: lemur_climb.plan.yaml          # names the robot and the holds
physics_rate: 2000
controller_rate: 200
torque_limit: 3.0
cfc: {kp: [2000, 2000, 2000, 200, 200, 200], kd: [100, 100, 100, 10, 10, 10], centering: 0.01, friction_margin: 0.8}
joint: {kp: 60, kd: 1.5}
trials:                              # `climb sim scenarios/lemur_climb.yaml --trials N`: every hold
  hold_offsets: {radius: 0.02}       # the plan uses up to 2 cm from where it is believed
