release:
  heigth: 15
