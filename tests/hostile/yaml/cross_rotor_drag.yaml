flight:
  enabled: true
  rotor_drag: 0.5
