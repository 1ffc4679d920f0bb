robot: ../../../robots/lemur.urdf
holds: ../../../holds/lemur_wall.yaml
stance: feasible
duration: 1.0
physics_rate: 2000
controller_rate: 200
trajectory:
  waypoints:
    - [0.0, 0, 0, 0, 0, 0, 0]
joint: {kp: 30, kd: 1e308}
