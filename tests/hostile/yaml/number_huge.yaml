release:
  height: 1e999
