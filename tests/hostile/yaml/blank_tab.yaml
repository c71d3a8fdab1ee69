ground:
  friction: "\t"
