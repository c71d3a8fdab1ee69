# pivot-roll.yaml: the paper's roll test rig (sections 4-5, Table 1): the frame on a hinge
# about body x through the hub centre, gravity on, no ground. A 60 deg/s roll kick is the
# disturbance. Payload (Table 1): --set battery.mass=0.05 / 0.1 / 0.2. Device off: --set
# controller.mode=off. Static torque of a held offset: --set stage.offset_y=0.02 with
# controller.mode=off (reported as pivot_torque; eq. 1: m_s g d = 0.0392 N m for 0.2 kg at 20 mm).
include: rig/quad7.yaml
fixture:
  type: pivot_roll
  pivot_damping: 0.0005   # N m s/rad, a ball-bearing pivot (estimate)
ground:
  enabled: false
release:
  omega: [60, 0, 0]       # deg/s roll kick
battery:
  mass: 0.20              # kg, Table 1: 50, 100, 200 g
controller:
  mode: roll_only         # y follows roll
sim:
  duration: 5.0
