# freefall-25m-on.yaml: freefall-25m.yaml with the CoM device on (both axes, PID, section 6.4)
include: freefall-25m.yaml
controller:
  mode: roll_pitch
