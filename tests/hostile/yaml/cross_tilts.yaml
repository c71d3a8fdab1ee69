metrics:
  upright_tilt: 130
