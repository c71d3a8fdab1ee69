stage:
  offset_x: 0.03
