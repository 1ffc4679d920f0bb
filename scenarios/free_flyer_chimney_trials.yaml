# Monte Carlo version of free_flyer_chimney.yaml (the paper's robustness experiment as a
# number): each trial displaces both holds by up to 2.5 cm in a random direction in the
# robot's plane, the controller not told. Run:
#   climb sim scenarios/free_flyer_chimney_trials.yaml --trials 1000 --seed 1
description: Free-Flyer chimney climb, both holds displaced up to 2.5 cm in random directions (paper Sec. 4.2, as a success rate)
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
trials:
  hold_offsets: {radius: 0.025}
