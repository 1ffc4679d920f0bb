# A ladder for a quadruped (#14's second robot: Go1 from example-robot-data, fetched by
# scripts/fetch-example-robot-data into target/example-robot-data/6.0.0/): rungs every 0.19 m
# along a 30 degree incline through the origin (direction [cos 30, 0, sin 30]), 14 of them; on
# each a foot hold either side of the middle (l at y = +0.13 m, r at y = -0.13 m), the rung's
# top facing up, mu = 0.8 (rubber feet on a painted steel rung).
# The start: the hind feet on the lowest rung, the front feet two rungs up, the chassis
# 0.27 m off the ladder's plane above the middle rung, pitched up the ladder.
# `climb plan target/example-robot-data/6.0.0/robots/go1_description/urdf/go1.urdf
#  holds/go1_ladder.yaml --stance start --goal height=0.8 --out scenarios/go1_ladder.plan.yaml`
# plans scenarios/go1_ladder.yaml's climb.
gravity: [0.0, 0.0, -9.81]
holds:
  - {id: l00, position: [0.0000, 0.1300, 0.0000], normal: [0, 0, 1], friction: 0.8}
  - {id: r00, position: [0.0000, -0.1300, 0.0000], normal: [0, 0, 1], friction: 0.8}
  - {id: l01, position: [0.1645, 0.1300, 0.0950], normal: [0, 0, 1], friction: 0.8}
  - {id: r01, position: [0.1645, -0.1300, 0.0950], normal: [0, 0, 1], friction: 0.8}
  - {id: l02, position: [0.3291, 0.1300, 0.1900], normal: [0, 0, 1], friction: 0.8}
  - {id: r02, position: [0.3291, -0.1300, 0.1900], normal: [0, 0, 1], friction: 0.8}
  - {id: l03, position: [0.4936, 0.1300, 0.2850], normal: [0, 0, 1], friction: 0.8}
  - {id: r03, position: [0.4936, -0.1300, 0.2850], normal: [0, 0, 1], friction: 0.8}
  - {id: l04, position: [0.6582, 0.1300, 0.3800], normal: [0, 0, 1], friction: 0.8}
  - {id: r04, position: [0.6582, -0.1300, 0.3800], normal: [0, 0, 1], friction: 0.8}
  - {id: l05, position: [0.8227, 0.1300, 0.4750], normal: [0, 0, 1], friction: 0.8}
  - {id: r05, position: [0.8227, -0.1300, 0.4750], normal: [0, 0, 1], friction: 0.8}
  - {id: l06, position: [0.9873, 0.1300, 0.5700], normal: [0, 0, 1], friction: 0.8}
  - {id: r06, position: [0.9873, -0.1300, 0.5700], normal: [0, 0, 1], friction: 0.8}
  - {id: l07, position: [1.1518, 0.1300, 0.6650], normal: [0, 0, 1], friction: 0.8}
  - {id: r07, position: [1.1518, -0.1300, 0.6650], normal: [0, 0, 1], friction: 0.8}
  - {id: l08, position: [1.3164, 0.1300, 0.7600], normal: [0, 0, 1], friction: 0.8}
  - {id: r08, position: [1.3164, -0.1300, 0.7600], normal: [0, 0, 1], friction: 0.8}
  - {id: l09, position: [1.4809, 0.1300, 0.8550], normal: [0, 0, 1], friction: 0.8}
  - {id: r09, position: [1.4809, -0.1300, 0.8550], normal: [0, 0, 1], friction: 0.8}
  - {id: l10, position: [1.6454, 0.1300, 0.9500], normal: [0, 0, 1], friction: 0.8}
  - {id: r10, position: [1.6454, -0.1300, 0.9500], normal: [0, 0, 1], friction: 0.8}
  - {id: l11, position: [1.8100, 0.1300, 1.0450], normal: [0, 0, 1], friction: 0.8}
  - {id: r11, position: [1.8100, -0.1300, 1.0450], normal: [0, 0, 1], friction: 0.8}
  - {id: l12, position: [1.9745, 0.1300, 1.1400], normal: [0, 0, 1], friction: 0.8}
  - {id: r12, position: [1.9745, -0.1300, 1.1400], normal: [0, 0, 1], friction: 0.8}
  - {id: l13, position: [2.1391, 0.1300, 1.2350], normal: [0, 0, 1], friction: 0.8}
  - {id: r13, position: [2.1391, -0.1300, 1.2350], normal: [0, 0, 1], friction: 0.8}
stances:
  - name: start
    base: [0.0295, 0.0, 0.3288, 0.0, -0.523599, 0.0]
    contacts: {FL_foot: l02, FR_foot: r02, RL_foot: l00, RR_foot: r00}
