release:
  height: nan
