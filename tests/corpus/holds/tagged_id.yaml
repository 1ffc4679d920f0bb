holds:
  - id: !!str a
    position: [0.3, 0.3, 0]
    normal: [0, 0, 1]
    friction: 0
