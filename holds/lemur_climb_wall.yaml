# A climbing wall for Lemur (robots/lemur.urdf), #14: the plane x = 0 (solid behind it, free space
# x > 0), gravity -z, two columns of holds 0.26 m either side of the middle (jittered by up to
# 2.5 cm across and 1.5 cm up), rows about 9 cm apart from z = 0.2 to 1.95 m: 40 holds.
# Below 0.5 m the holds are sloping ledges (normal [0.196, 0, 0.981], 11.3 deg out of the wall),
# above it flat-topped jugs (normal up). mu = 0.9 (rubber on rock).
# Why these normals: with ledges facing out ([0.8, 0, 0.6], holds/lemur_wall.yaml) Lemur cannot
# lift an upper limb at any chassis pose (the third hold would have to push straight up).
# The start: Lemur's chassis plane 6 cm off the wall at z = 0.5, its fingers on the lowest four.
# `climb plan robots/lemur.urdf holds/lemur_climb_wall.yaml --stance start --goal height=1.5
#  --torque-limit 3` plans the climb of scenarios/lemur_climb.yaml.
gravity: [0.0, 0.0, -9.81]
holds:
  - {id: fl_start, position: [0.0, 0.260, 0.800], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: rl_start, position: [0.0, -0.260, 0.800], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: fr_start, position: [0.0, 0.260, 0.200], normal: [0.19612, 0.0, 0.98058], friction: 0.9}   # ledge
  - {id: rr_start, position: [0.0, -0.260, 0.200], normal: [0.19612, 0.0, 0.98058], friction: 0.9}   # ledge
  - {id: l01, position: [0.0, 0.247, 0.291], normal: [0.19612, 0.0, 0.98058], friction: 0.9}   # ledge
  - {id: l02, position: [0.0, 0.253, 0.383], normal: [0.19612, 0.0, 0.98058], friction: 0.9}   # ledge
  - {id: l03, position: [0.0, 0.266, 0.457], normal: [0.19612, 0.0, 0.98058], friction: 0.9}   # ledge
  - {id: l04, position: [0.0, 0.236, 0.570], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l05, position: [0.0, 0.248, 0.642], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l06, position: [0.0, 0.285, 0.739], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l07, position: [0.0, 0.277, 0.919], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l08, position: [0.0, 0.267, 1.000], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l09, position: [0.0, 0.267, 1.111], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l10, position: [0.0, 0.261, 1.197], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l11, position: [0.0, 0.269, 1.267], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l12, position: [0.0, 0.273, 1.373], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l13, position: [0.0, 0.250, 1.446], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l14, position: [0.0, 0.278, 1.549], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l15, position: [0.0, 0.271, 1.651], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l16, position: [0.0, 0.271, 1.743], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l17, position: [0.0, 0.255, 1.829], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: l18, position: [0.0, 0.257, 1.923], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r01, position: [0.0, -0.279, 0.278], normal: [0.19612, 0.0, 0.98058], friction: 0.9}   # ledge
  - {id: r02, position: [0.0, -0.242, 0.372], normal: [0.19612, 0.0, 0.98058], friction: 0.9}   # ledge
  - {id: r03, position: [0.0, -0.283, 0.468], normal: [0.19612, 0.0, 0.98058], friction: 0.9}   # ledge
  - {id: r04, position: [0.0, -0.266, 0.554], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r05, position: [0.0, -0.260, 0.647], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r06, position: [0.0, -0.253, 0.743], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r07, position: [0.0, -0.264, 0.932], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r08, position: [0.0, -0.269, 1.023], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r09, position: [0.0, -0.278, 1.115], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r10, position: [0.0, -0.269, 1.180], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r11, position: [0.0, -0.278, 1.294], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r12, position: [0.0, -0.280, 1.372], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r13, position: [0.0, -0.271, 1.451], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r14, position: [0.0, -0.277, 1.552], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r15, position: [0.0, -0.249, 1.627], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r16, position: [0.0, -0.278, 1.745], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r17, position: [0.0, -0.239, 1.829], normal: [0, 0, 1], friction: 0.9}   # jug
  - {id: r18, position: [0.0, -0.256, 1.900], normal: [0, 0, 1], friction: 0.9}   # jug
stances:
  - name: start
    base: [0.06, 0.0, 0.5, 1.5707963268, 0.0, 1.5707963268]
    contacts: {fl_finger: fl_start, rl_finger: rl_start, fr_finger: fr_start, rr_finger: rr_start}
environment:
  - name: wall
    half_space: {point: [0.0, 0.0, 0.0], normal: [1.0, 0.0, 0.0]}
