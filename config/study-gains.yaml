# study-gains.yaml: a retention map over the controller's PID gains, with the battery stage
# on top of the hub (stage.mount: over), where the vehicle needs the device (tumbling
# releases: off ~40 %, on ~85 % at the default gains kp 0.06 m/rad, kd 0.006 m s/rad).
# Device on in every trial (not paired); 4 kp x 3 kd = 12 design points x 150 draws =
# 1800 trials (about 11 s on 2 cores):
#   droprig sweep -c config/study-gains.yaml -o gains.h5
#   droprig report gains.h5 -o gains-report
include: freefall-15m.yaml
sim.after_contact: 0.3
stage.mount: over
controller.mode: roll_pitch
campaign:
  trials: 150
  seed: 11
  paired: false
  store_timeseries: 0
dispersions:
  release.height: choice([15, 25])
  release.roll: plusminus(2, 3)
  release.pitch: plusminus(2, 3)
  release.yaw: uniform(-180, 180)
  release.omega: normal(0, 25)
  battery.mass: normal(0.20, 0.005)
  aero.cd_box: uniform(1.0, 1.2)
  ground.friction: uniform(0.4, 0.8)
design:
  controller.kp: linspace(0.02, 0.2, 4)   # m/rad
  controller.kd: [0, 0.006, 0.02]         # m s/rad
