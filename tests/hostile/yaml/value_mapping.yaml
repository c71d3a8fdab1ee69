release:
  height:
    value: 15
