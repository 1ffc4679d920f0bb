robot: ../../../robots/lemur.urdf
holds: ../../../holds/lemur_wall.yaml
stance: feasible
duration: 1.0
physics_rate: 2000
controller_rate: 200
adapt_chassis: true
trajectory:
  waypoints:
    - [0.0, 0, 0, 0, 0, 0, 0]
