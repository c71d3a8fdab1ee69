gear:
  model: Rigid
