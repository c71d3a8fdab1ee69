ground:
  friction: " "
