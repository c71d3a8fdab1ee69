sim:
  solver_iterations: 99999999999999999999
