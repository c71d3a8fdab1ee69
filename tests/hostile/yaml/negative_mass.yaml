battery:
  mass: -0.2
