rig:
  carriage_mass: 0.0001
