release:
  height: 15m
