gear:
  model: " "
