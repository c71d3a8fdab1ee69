# racer5-keys.yaml: the keys that size the rest of droprig to the 5-inch racer of racer5.yaml
# (include: rig/racer5-keys.yaml from a scenario). Estimates for the class, like racer5.yaml:
rig:
  vehicle: racer5.yaml          # the frame (relative to this file)
  stage_mass: 0.012             # kg, a printed guide frame for a 30 x 30 stack top
  stage_size: [0.050, 0.050, 0.006]
  carriage_mass: 0.035          # kg each: two small carriages with micro steppers (the 7-inch's are 0.14)
  carriage_size: [0.045, 0.045, 0.006]
battery:
  mass: 0.18                    # kg, a 4S 1300-1500 mAh or 6S 1100 mAh pack (~0.17-0.20 kg)
  size: [0.072, 0.035, 0.030]   # m
stage:
  mount: over                   # a racer's pack rides on the top plate
  travel: 0.012                 # m, what a 50 mm guide allows
  max_accel: 8.0
aero:
  prop_area: 0.0011             # m^2, blade area of a stopped 5-inch tri-blade (3 x 63 mm x 6 mm)
rotor:
  # 5-inch prop (D = 0.127 m), C_T ~ 0.10, C_P ~ 0.045 as for quad7's 7-inch (estimate):
  #   kt = 0.10 x 1.225 x 0.127^4 / (4 pi^2) = 8.1e-7; kq = 0.045 x 1.225 x 0.127^5 / (8 pi^3) = 7.5e-9
  kt: 8.1e-7                    # N/(rad/s)^2: hover of ~0.62 kg at ~1370 rad/s
  kq: 7.5e-9                    # N m/(rad/s)^2
  tau: 0.020                    # s, a 2306 with a 5-inch prop spins up faster than the 7-inch
  w_max: 3400.0                 # rad/s: 2400 KV x 16.8 V, ~80 % under load (thrust/weight ~6)
