# As free_flyer_chimney.yaml, but the right hold is really 2.5 cm off in −x and the
# controller is not told (the paper's robustness experiment).
description: Free-Flyer chimney climb with the right hold 2.5 cm off in −x, the controller not told (paper Sec. 4.2)
robot: ../robots/free_flyer.urdf
holds: ../holds/chimney.yaml
stance: start
duration: 8.0
physics_rate: 1200
controller_rate: 120
trajectory:
  sinusoid: {axis: [0, 1, 0], amplitude: 0.09, period: 8.0}
cfc: {kp: [800, 800, 800, 80, 80, 80], kd: [80, 80, 80, 8, 8, 8], centering: 0.05}
joint: {kp: 40, kd: 0.2}
disturbances:
  hold_offsets: {right_wall: [-0.025, 0, 0]}
