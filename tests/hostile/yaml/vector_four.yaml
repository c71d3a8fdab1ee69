release:
  velocity: [1, 2, 3, 4]
