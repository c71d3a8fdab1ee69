release:
  velocity: [[1, 2, 3]]
