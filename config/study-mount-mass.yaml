# study-mount-mass.yaml: the device's gain as a function of where the battery sits (under
# the hub or on top) and how heavy it is. Tumbling releases as in tumble.yaml (body rates
# sigma 25 deg/s), paired: every draw is dropped with the device off, then on.
# 2 mounts x 4 masses = 8 design points x 150 paired draws = 2400 trials:
#   droprig sweep -c config/study-mount-mass.yaml -o mount-mass.h5
#   droprig report mount-mass.h5 -o mount-mass-report      (section 9: maps, best point)
include: freefall-15m.yaml
# sim.after_contact 6 s: tip-over needs the vehicle at rest (sim.rest_*); after a 15-25 m
# tumbling drop it bounces and rolls for 0.7-5 s (median 1.5 s), so 0.3 s left every trial
# undetermined (0 of 2400 rested); with 6 s 2318 of 2400 rest (p90 4.7 s)
sim.after_contact: 6.0
campaign:
  trials: 150
  seed: 7
  paired: true
  device_mode: roll_pitch
  store_timeseries: 0
dispersions:
  release.height: choice([15, 25])
  release.roll: plusminus(2, 3)
  release.pitch: plusminus(2, 3)
  release.yaw: uniform(-180, 180)
  release.omega: normal(0, 25)       # deg/s, each body rate
  aero.cd_box: uniform(1.0, 1.2)
  ground.friction: uniform(0.4, 0.8)
design:
  stage.mount: [under, over]
  battery.mass: [0.1, 0.2, 0.3, 0.4]  # kg; the paper's battery is 0.20 kg
