release:
  omega: []
