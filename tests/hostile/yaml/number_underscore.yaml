ground:
  stiffness: 5_000
