# scenarios/lemur_climb.yaml with every hold the plan uses displaced by up to 2 cm (a random
# direction, uniform in the ball, out of the wall, seeded) from where the plan and the
# controllers believe it is: the paper's "imperfect knowledge of hold locations".
description: Lemur climbs 1 m of holds/lemur_climb_wall.yaml, its holds up to 2 cm from where the plan has them
plan: lemur_climb.plan.yaml
physics_rate: 2000
controller_rate: 200
torque_limit: 3.0
cfc: {kp: [2000, 2000, 2000, 200, 200, 200], kd: [100, 100, 100, 10, 10, 10], centering: 0.01, friction_margin: 0.8}
joint: {kp: 60, kd: 1.5}
disturbances:
  hold_offsets:
    fl_start: [0.0076, 0.006, -0.0086]
    rl_start: [0.0133, -0.0004, 0.0112]
    fr_start: [0.0024, 0.0069, -0.0066]
    rr_start: [0.0062, 0.0021, 0.0126]
    l01: [0.001, 0.016, -0.0034]
    l02: [0.0099, -0.0073, -0.0122]
    l04: [0.0119, 0.0116, 0.0108]
    l05: [0.0017, -0.0124, 0.0086]
    l06: [0.013, -0.0104, -0.0015]
    l07: [0.0053, -0.005, -0.0055]
    l08: [0.0081, -0.0081, 0.0036]
    l09: [0.0062, 0.0021, -0.0067]
    l10: [0.0075, -0.0164, -0.0019]
    l12: [0.0017, 0.0067, 0.0058]
    l13: [0.0127, 0.0016, -0.0091]
    l14: [0.0016, -0.0083, 0.0035]
    l15: [0.0034, 0.0005, 0.0073]
    l16: [0.0125, 0.0068, 0.0086]
    r02: [0.0118, 0.0014, 0.0075]
    r03: [0.0019, -0.0115, -0.0054]
    r04: [0.0026, 0.0077, -0.0098]
    r05: [0.0129, -0.0032, 0.0027]
    r06: [0.0133, -0.0014, -0.0048]
    r07: [0.0105, -0.0, 0.0012]
    r08: [0.0032, 0.0095, 0.0076]
    r09: [0.0032, -0.0102, -0.0078]
    r10: [0.0009, -0.0119, -0.0155]
    r11: [0.0074, 0.0008, -0.0174]
    r12: [0.0077, 0.0086, 0.0143]
    r13: [0.0024, -0.0066, 0.0155]
    r14: [0.0002, 0.012, -0.0046]
    r15: [0.0045, 0.0136, 0.0103]
    r16: [0.005, 0.0061, -0.0121]
    r17: [0.0067, 0.0028, -0.0124]
