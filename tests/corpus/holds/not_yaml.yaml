holds: [
  - id: a
