sim:
  solver_iterations: 0x10
