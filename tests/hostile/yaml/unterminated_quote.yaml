release:
  height: "15
