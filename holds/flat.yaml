# Lemur (robots/lemur.urdf) standing on flat ground z = 0 (normals +z), mu = 0.8, gravity -z.
# Base [0, 0, 0.07, 0, 0, 0]: chassis plane 0.07 m up, finger tips at 0.45 m radius on the limb
# diagonals, fingers tilted ~29 deg inward. Joint angles by numerical IK.
# LP figures: stand: min_max_torque_ratio 0.133 (max |tau| 0.40 N*m), J1 LP feasible, J1 = 0.874
gravity: [0.0, 0.0, -9.81]
holds:
  - id: g_fl
    position: [0.3182, 0.3182, 0.0]
    normal: [0.0, 0.0, 1.0]
    friction: 0.8
  - id: g_fr
    position: [0.3182, -0.3182, 0.0]
    normal: [0.0, 0.0, 1.0]
    friction: 0.8
  - id: g_rl
    position: [-0.3182, 0.3182, 0.0]
    normal: [0.0, 0.0, 1.0]
    friction: 0.8
  - id: g_rr
    position: [-0.3182, -0.3182, 0.0]
    normal: [0.0, 0.0, 1.0]
    friction: 0.8
stances:
  - name: stand
    base: [0.0, 0.0, 0.07, 0.0, 0.0, 0.0]
    contacts: {fl_finger: g_fl, fr_finger: g_fr, rl_finger: g_rl, rr_finger: g_rr}
    joints: {fl_shoulder: -0.52243789, fl_elbow: 1.18969062, fl_wrist: 0.50536051, fr_shoulder: 0.52243789, fr_elbow: -1.18969062, fr_wrist: 0.50536051, rl_shoulder: -0.52243789, rl_elbow: 1.18969062, rl_wrist: 0.50536051, rr_shoulder: 0.52243789, rr_elbow: -1.18969062, rr_wrist: 0.50536051}
# Obstacles for collision checks: the ground is solid below z = 0.
environment:
  - name: ground
    half_space: {point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0]}
