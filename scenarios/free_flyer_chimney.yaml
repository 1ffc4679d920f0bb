# Stanford's Free-Flyer in a chimney (holds/chimney.yaml): two vertical walls, horizontal
# hold normals, 45° friction half-angle; the chassis tracks a 9 cm-amplitude sinusoid in y
# (the paper's Fig. 10) with its 120 Hz controller. The hanging weight is the hold set's
# in-plane gravity.
description: Free-Flyer chimney climb, 9 cm sinusoid in y (paper Fig. 10)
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
