ground:
  stiffness: .inf
