# freefall-15m-on.yaml: freefall-15m.yaml with the CoM device on (both axes, PID, section 6.4)
include: freefall-15m.yaml
controller:
  mode: roll_pitch
