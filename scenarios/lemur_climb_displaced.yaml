# scenarios/lemur_climb.yaml with every hold the plan uses displaced by up to 2 cm (a random
# direction, uniform in the ball, out of the wall, seed 14) from where the plan and the
# controllers believe it is: the paper's "imperfect knowledge of hold locations". Written by
# scripts/displace-holds 14 0.02.
description: Lemur climbs 1 m of holds/lemur_climb_wall.yaml, its holds up to 2 cm from where the plan has them
plan: lemur_climb.plan.yaml
physics_rate: 2000
controller_rate: 200
torque_limit: 3.0
cfc: {kp: [2000, 2000, 2000, 200, 200, 200], kd: [100, 100, 100, 10, 10, 10], centering: 0.01, friction_margin: 0.8}
joint: {kp: 60, kd: 1.5}
disturbances:
  hold_offsets:
    fl_start: [0.0157, 0.0081, 0.0061]
    fr_start: [0.0094, 0.0063, -0.0079]
    l01: [0.0074, -0.0041, 0.0111]
    l02: [0.0057, -0.0096, 0.0122]
    l04: [0.0053, -0.0140, 0.0021]
    l05: [0.0066, -0.0134, 0.0061]
    l06: [0.0036, 0.0053, -0.0128]
    l07: [0.0122, -0.0019, -0.0113]
    l08: [0.0119, 0.0000, -0.0159]
    l09: [0.0010, -0.0163, -0.0008]
    l10: [0.0074, 0.0014, -0.0018]
    l12: [0.0006, -0.0025, 0.0038]
    l13: [0.0162, -0.0010, -0.0105]
    l14: [0.0143, 0.0081, 0.0029]
    l15: [0.0031, -0.0061, 0.0028]
    l16: [0.0125, 0.0051, -0.0012]
    l17: [0.0094, -0.0101, 0.0042]
    r02: [0.0053, 0.0024, 0.0038]
    r03: [0.0137, -0.0053, -0.0046]
    r04: [0.0074, 0.0166, 0.0045]
    r05: [0.0064, -0.0095, -0.0159]
    r06: [0.0097, -0.0021, 0.0018]
    r07: [0.0048, 0.0114, -0.0097]
    r08: [0.0053, -0.0030, -0.0148]
    r09: [0.0141, 0.0067, -0.0111]
    r10: [0.0059, 0.0063, -0.0059]
    r11: [0.0173, 0.0063, 0.0023]
    r12: [0.0020, 0.0114, -0.0002]
    r13: [0.0101, 0.0072, 0.0058]
    r14: [0.0142, -0.0041, -0.0022]
    r15: [0.0172, -0.0025, 0.0031]
    r16: [0.0118, -0.0031, 0.0072]
    rl_start: [0.0045, 0.0008, -0.0152]
    rr_start: [0.0111, -0.0106, -0.0098]
