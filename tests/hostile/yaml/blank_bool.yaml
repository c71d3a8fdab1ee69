ground:
  enabled: " "
