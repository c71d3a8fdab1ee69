release:
  velocity: [1, 2]
