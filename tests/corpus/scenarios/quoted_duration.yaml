robot: ../../../robots/lemur.urdf
holds: ../../../holds/lemur_wall.yaml
stance: feasible
'duration': -1
physics_rate: 2000
controller_rate: 200
trajectory:
  waypoints:
    - [0.0, 0, 0, 0, 0, 0, 0]
    - [1.0, 0, 0.01, 0.01, 0, 0, 0]
