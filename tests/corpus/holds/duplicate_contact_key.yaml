holds:
  - {id: a, position: [0, 0, 0], normal: [0, 0, 1], friction: 0.8}
stances:
  - name: s
    contacts: {fl_finger: a, fl_finger: a}
