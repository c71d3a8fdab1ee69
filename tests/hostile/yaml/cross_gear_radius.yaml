rig:
  gear_radius: 0.3
