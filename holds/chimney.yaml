# Stanford Free-Flyer (robots/free_flyer.urdf) chimney climb (CFC paper, sec. 4.2), planar base.
# Walls x = -0.65 and x = +0.65 (hold positions are the WHEEL CENTRES seated in 90 deg V holds,
# normals horizontal into the chimney), 45 deg half-angle = mu 1 (2-edge in-plane cones).
# Gravity: a 2.0 kg hanging weight pulls 19.62 N along -y; written as a uniform
# field on the 12 kg robot: 19.62 / 12 = 1.635000 m/s^2.
# Base [0, 0, 0, 0, 0, pi/2]: front = world +y (up), left arm to -x, right arm to +x;
# wheels 0.15 m below the base centre, elbows bent upward. Torque limits 5 N*m.
# LP figures: start: min_max_torque_ratio 0.373 (max |tau| 1.87 N*m),
# J1 LP feasible, J1 = 1.425; over the paper's +-9 cm sinusoid in y (holds fixed)
# the ratio stays in [0.336, 0.516].
gravity: [0.0, -1.635, 0.0]
holds:
  - id: left_wall
    position: [-0.65, -0.15, 0.0]
    normal: [1.0, 0.0, 0.0]
    friction: 1.0
  - id: right_wall
    position: [0.65, -0.15, 0.0]
    normal: [-1.0, 0.0, 0.0]
    friction: 1.0
stances:
  - name: start
    base: [0.0, 0.0, 0.0, 0.0, 0.0, 1.5707963268]
    contacts: {left_wheel: left_wall, right_wheel: right_wall}
    joints: {left_shoulder: -0.41968283, left_elbow: 1.55690699, right_shoulder: 0.41968283, right_elbow: -1.55690699}
# Obstacles for collision checks: the chimney walls, 0.03 m (the wheel radius) beyond the
# wheel centres, solid outside |x| = 0.68.
environment:
  - name: left_wall
    half_space: {point: [-0.68, 0.0, 0.0], normal: [1.0, 0.0, 0.0]}
  - name: right_wall
    half_space: {point: [0.68, 0.0, 0.0], normal: [-1.0, 0.0, 0.0]}
