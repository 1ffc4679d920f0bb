holds:
  - {id: a, position: [0.3, 0.3, 0], normal: [0, 0, 1], friction: 0.8}
stances:
  - name: "left, then right"
    contacts: {fl_finger: nowhere}
