release:
  height: 0
