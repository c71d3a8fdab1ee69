# gear-envelope.yaml: where the landing gear stops protecting the arms. Release height
# 2-40 m and roll 0-60 deg (the tilt at impact), rigid and compliant gear (gear.*, values
# estimated in rig/quad7.yaml), device off. In vacuum (aero off) the release attitude is the
# attitude at impact: with drag the vehicle turns upright in the fall and the tilt at impact
# of a 60-deg release from 20 m is under 20 deg, which would leave the tilt axis empty.
# 480 trials:
#   droprig campaign -c config/gear-envelope.yaml -o gear-envelope.h5
#   droprig report gear-envelope.h5 -o gear-envelope-report
#     (section "Where the gear stops protecting the arms": gear share and largest arm load
#      against height and tilt for both gear models, the heights where the gear bottoms and fails)
include: rig/quad7.yaml
aero:
  enabled: false
controller:
  mode: off
sim:
  after_contact: 4.0      # s: the loads count over loads.impact_window (0.2 s); 4 s lets the vehicle come to
                          # rest (tip-over needs it; with 0.5 s none of the 480 trials rested,
                          # with 4 s 472 do)
campaign:
  trials: 480
  seed: 10
  store_timeseries: 0
dispersions:
  gear.model: choice([rigid, compliant])
  release.height: uniform(2, 40)
  release.roll: uniform(0, 60)
  release.yaw: uniform(-180, 180)
