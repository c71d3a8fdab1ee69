release:
  omega: [1, " ", 2]
