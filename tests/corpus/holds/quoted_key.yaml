holds:
  - 'id': a
    position: [0.3, 0.3, 0]
    normal: [0, 0, 1]
    friction: 0
stances: [{name: s, contacts: {fl_finger: a}}]
