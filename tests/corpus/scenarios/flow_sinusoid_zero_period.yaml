robot: ../../../robots/lemur.urdf
holds: ../../../holds/lemur_wall.yaml
stance: feasible
duration: 1.0
physics_rate: 2000
controller_rate: 200
trajectory: {sinusoid: {axis: [0, 1, 0], amplitude: 0.01, period: 0}}
