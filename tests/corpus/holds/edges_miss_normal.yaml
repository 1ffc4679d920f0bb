holds:
  - id: a
    position: [0, 0, 0]
    normal: [0, 0, 1]
    cone: [[1, 0, 1], [1, 0.5, 1], [1, -0.5, 1]]
