# Lemur (robots/lemur.urdf) on a vertical wall: the plane x = 0, free space x > 0, gravity -z.
# Holds are wall features (tips exactly on x = 0): jugs with normal [-0.28, 0, 0.96] (facing up,
# 16 deg into the wall) for the upper limbs, ledges with normal [0.8, 0, 0.6] for the lower ones;
# mu = 0.9 (rubber on rock). A flat wall with every normal = +x is never feasible.
# Base [0.07, 0, 0.5, pi/2, 0, pi/2]: chassis plane 0.07 m off the wall, chassis z = world +x,
# front = world +y, left = world +z (fl, rl reach up; fr, rr reach down).
# Joint angles by numerical IK (scripts/design/check_designs.py); torque limits 3 N*m.
# LP figures (scipy linprog / HiGHS, 4-edge pyramids):
#   feasible:    min_max_torque_ratio 0.746 (max |tau| 2.24 N*m), J1 LP feasible, J1 = 4.767
#   overloaded:  min_max_torque_ratio 1.670 (max |tau| 5.01 N*m), J1 LP infeasible at 3 N*m
#   three_limbs: min_max_torque_ratio 1.254 (max |tau| 3.76 N*m), J1 LP infeasible at 3 N*m (rr lifted, holds its own weight)
gravity: [0.0, 0.0, -9.81]
holds:
  - id: fl_jug
    position: [0.0, 0.3, 0.82]
    normal: [-0.28, 0.0, 0.96]
    friction: 0.9
  - id: rl_jug
    position: [0.0, -0.32, 0.8]
    normal: [-0.28, 0.0, 0.96]
    friction: 0.9
  - id: fr_ledge
    position: [0.0, 0.33, 0.17]
    normal: [0.8, 0.0, 0.6]
    friction: 0.9
  - id: rr_ledge
    position: [0.0, -0.3, 0.19]
    normal: [0.8, 0.0, 0.6]
    friction: 0.9
  - id: fl_far
    position: [0.0, 0.512, 0.637]
    normal: [-0.28, 0.0, 0.96]
    friction: 0.9
  - id: rl_far
    position: [0.0, -0.512, 0.637]
    normal: [-0.28, 0.0, 0.96]
    friction: 0.9
  - id: fr_far
    position: [0.0, 0.512, 0.363]
    normal: [0.8, 0.0, 0.6]
    friction: 0.9
  - id: rr_far
    position: [0.0, -0.512, 0.363]
    normal: [0.8, 0.0, 0.6]
    friction: 0.9
stances:
  - name: feasible
    base: [0.07, 0.0, 0.5, 1.5707963268, 0.0, 1.5707963268]
    contacts: {fl_finger: fl_jug, rl_finger: rl_jug, fr_finger: fr_ledge, rr_finger: rr_ledge}
    joints: {fl_shoulder: 0.61691368, fl_elbow: -1.29816161, fl_wrist: 0.50536051, fr_shoulder: -0.44599824, fr_elbow: 1.01044872, fr_wrist: 0.50536051, rl_shoulder: -0.51892122, rl_elbow: 1.29816161, rl_wrist: 0.50536051, rr_shoulder: 0.62065066, rr_elbow: -1.36485147, rr_wrist: 0.50536051}
  - name: overloaded
    base: [0.07, 0.0, 0.5, 1.5707963268, 0.0, 1.5707963268]
    contacts: {fl_finger: fl_far, rl_finger: rl_far, fr_finger: fr_far, rr_finger: rr_far}
    joints: {fl_shoulder: -0.29018456, fl_elbow: -0.76709685, fl_wrist: -0.50536051, fr_shoulder: 0.29018456, fr_elbow: 0.76709685, fr_wrist: -0.50536051, rl_shoulder: 0.29018456, rl_elbow: 0.76709685, rl_wrist: -0.50536051, rr_shoulder: -0.29018456, rr_elbow: -0.76709685, rr_wrist: -0.50536051}
  - name: three_limbs
    base: [0.07, 0.0, 0.5, 1.5707963268, 0.0, 1.5707963268]
    contacts: {fl_finger: fl_jug, rl_finger: rl_jug, fr_finger: fr_ledge}
    joints: {fl_shoulder: 0.61691368, fl_elbow: -1.29816161, fl_wrist: 0.50536051, fr_shoulder: -0.44599824, fr_elbow: 1.01044872, fr_wrist: 0.50536051, rl_shoulder: -0.51892122, rl_elbow: 1.29816161, rl_wrist: 0.50536051, rr_shoulder: 0.0, rr_elbow: 0.0, rr_wrist: -1.20000000}
# Obstacles for collision checks: the wall is solid behind the plane x = 0.
environment:
  - name: wall
    half_space: {point: [0.0, 0.0, 0.0], normal: [1.0, 0.0, 0.0]}
