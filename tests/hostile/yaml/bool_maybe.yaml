sim:
  coast: maybe
