holds:
  - id: a
    position: [0, 0, 0]
    normal: [0, 0, 1]
    cone: [[0, 0, 1], [1, 0, -0.1]]
