holds:
  - id: a
    position: [0, 0, 0]
    normal: [0, 0, 1]
    friction: 1e308
