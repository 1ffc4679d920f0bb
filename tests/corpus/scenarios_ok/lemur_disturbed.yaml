# Lemur holding still on the wall while it is pushed, its sensors are noisy and the friction
# is 10% lower than it believes: CFC holds on.
robot: ../../../robots/lemur.urdf
holds: ../../../holds/lemur_wall.yaml
stance: feasible
duration: 1.0
physics_rate: 2000
controller_rate: 200
torque_limit: 3.0
trajectory:
  waypoints:
    - [0.0, 0, 0, 0, 0, 0, 0]
cfc: {kp: [3000, 3000, 3000, 300, 300, 300], kd: [120, 120, 120, 12, 12, 12], centering: 0.0, friction_margin: 0.85}
disturbances:
  friction_scale: 0.9
  sensor_noise: {q: 0.0002, base: 0.0001, seed: 7}
  push: {time: 0.3, duration: 0.1, force: [2.0, 0.0, 5.0]}
