# quad7.yaml: the 7-inch X quadcopter with the under-slung CoM-shifting stage of
# ../shared/reference/com-shifting-paper.txt (section 2). These values are also
# droprig's built-in defaults (a test checks that this file and the defaults agree).
# Masses: paper section 2 -> airframe ~0.60 kg without battery, CoM module ~0.28 kg
# (two stacked carriages ~0.14 kg each), 4S battery ~0.20 kg: total 1.08 kg.
# The airframe's 0.60 kg is split over its parts below (our estimate for a 7" frame):
# hub 0.20 + arms 4 x 0.035 + motors 4 x 0.045 + gear 4 x 0.015 + stage guide 0.02 = 0.60.
rig:
  hub_mass: 0.20          # kg: plates, FC, 4-in-1 ESC, wiring (estimate)
  hub_size: [0.100, 0.060, 0.040]   # m, full box size x y z (estimate)
  arm_length: 0.150       # m, hub centre to motor axis: 0.30 m motor-to-motor diagonal (7" frames: 0.28-0.32)
  arm_root: 0.035         # m, where the arm leaves the hub (root bending moment taken here)
  arm_mass: 0.035         # kg, one carbon arm (estimate)
  arm_width: 0.014        # m
  arm_thickness: 0.005    # m
  motor_mass: 0.045       # kg, 2806-class motor (~0.035) + stopped 7" prop (~0.010)
  motor_radius: 0.0145    # m, bell radius
  motor_height: 0.030     # m
  gear_mass: 0.015        # kg, one landing-gear leg
  gear_length: 0.120      # m below the hub: clears the under-slung stack (65 mm) plus impact deflection
  gear_radius: 0.005      # m, leg radius; the rounded foot touches the ground
  gear_spread: 0.080      # m, hub centre to leg axis, on the arm diagonals
  prop_radius: 0.089      # m, a 7-inch prop (D = 0.178 m, the rotor section below); the disc collides (class prop)
  prop_thickness: 0.008   # m, hub and blade height of a 7x4-class prop (estimate); its ~0.010 kg sits in motor_mass
  prop_fail_force: 35.0   # N, ground force on a disc that breaks the prop (estimate): a 7-inch polycarbonate blade
                          #   (flexural strength ~90 MPa) at its root, ~14 x 2.5 mm (Z = b t^2 / 6 = 15 mm^3), takes
                          #   ~1.35 N m; a strike near the tip (~77 mm from the root) breaks it at ~18 N, two blades ~35 N
  stage_mass: 0.020       # kg, stage guide frame fixed to the airframe
  stage_size: [0.077, 0.077, 0.010] # m, paper: 77 x 77 mm footprint
  carriage_mass: 0.14     # kg each, paper: two stacked carriages ~0.14 kg each
  carriage_size: [0.070, 0.070, 0.010]  # m (estimate)
  inertia_scale: 1.0      # -, each body's inertia about its CoM as computed from the parts (dispersable)
gear:
  # A 7-inch gear: four curved legs printed in PA12 nylon (or TPU-footed carbon tubes), 120 mm
  # long. All values are our estimates, not measurements of a given part:
  model: rigid            # rigid: the legs are part of the frame (as before); compliant: each leg strokes
  stiffness: 2.0e4        # N/m per leg along the contact normal: a curved PA12 leg (E ~ 1.7 GPa, 12 x 6 mm
                          #   section, ~60 mm lever) as a cantilever, k = 3 E I / L^3 ~ 2.6e4; rounded down for the mount
  damping: 40.0           # N s/m per leg: damping ratio ~0.3 of a TPU-footed nylon leg carrying a quarter of the
                          #   vehicle, c = 2 x 0.3 x sqrt(2e4 x 0.27) = 44
  stroke: 0.015           # m, tip travel until the leg meets the under-slung stack / its root stop (hard stop)
  fail_force: 1200.0      # N per leg: PA12 (48 MPa) root section 12 x 6 mm (Z = 72 mm^3) takes 3.5 N m; with the
                          #   curved leg's ~3 mm offset of the ground force that is ~1.2 kN (estimate)
battery:
  mass: 0.20              # kg, paper: 4S pack ~0.20 kg = the shifting mass m_s
  size: [0.075, 0.035, 0.035]  # m, a 4S 1300-1500 mAh pack (~73 x 35 x 36 mm)
stage:
  mount: under            # paper: under-slung below the frame
  travel: 0.020           # m, paper: hardware |x_s|, |y_s| <= 20 mm (its free-fall simulation: 40 mm)
  max_accel: 8.0          # m/s^2: the x carriage carries 0.48 kg (both carriages + battery); 4.5 N / 0.48 kg = 9.4 m/s^2
                          # (the paper's 10-20 m/s^2 assumes only the 0.20 kg battery moves)
  force_limit: 4.5        # N, paper: 2.3-4.5 N carriage force (NEMA-14 0.02-0.03 N m, eta 0.7-0.9, 6 mm pinion)
ground:
  friction: 0.6           # -, dry soil / grass (estimate)
  restitution: 0.0        # Bullet's bounce off: the spring-damper sets the rebound
  stiffness: 5.0e4        # N/m per contact point (physics.md: k = 5e4 -> ~4 kN, ~15 ms for one spring)
  damping: 200.0          # N s/m per contact point: upright drop from 15 m rebounds with e ~ 0.16
rotor:
  # EMAX 1300 KV (2807-class) motor with a 7-inch two-blade prop (7x4 class, D = 0.178 m) on 4S.
  # Thrust and torque from typical static coefficients of 7x4-class props (C_T ~ 0.10, C_P ~ 0.045,
  # the order of the UIUC propeller data base's static values; an estimate, not a measured set
  # for this motor and prop: disperse rotor.kt / rotor.kq for studies that depend on them):
  #   kt = C_T rho D^4 / (4 pi^2) = 0.10 x 1.225 x 0.178^4 / 39.5 = 3.1e-6 N/(rad/s)^2
  #   kq = C_P rho D^5 / (8 pi^3)  = 0.045 x 1.225 x 0.178^5 / 248 = 3.9e-8 N m/(rad/s)^2 (kq/kt = 12.7 mm)
  kt: 3.1e-6              # N/(rad/s)^2: hover of 1.08 kg at 924 rad/s (8830 rpm), 2.65 N per rotor
  kq: 3.9e-8              # N m/(rad/s)^2
  tau: 0.030              # s, motor + 7" prop spin-up time constant (20-50 ms is typical for this size)
  w_max: 1610.0           # rad/s: 1300 KV x 14.8 V = 19,240 rpm unloaded, ~80 % under load = 15,400 rpm;
                          #   8.0 N (820 g) per rotor, thrust/weight 3.0 (estimate)
flight:
  # Rotor properties used by the flight model (estimates, like rotor.* above):
  # linear rotor drag D = -k w v_inplane at each spinning hub (src/rotor.h; Martin & Salaun, ICRA
  # 2010; Faessler, Franchi & Scaramuzza, RA-L 2018, who measure a drag linear in speed of about
  # 0.3-0.5 N s/m per kg of vehicle for small quadrotors): 0.4 x 1.08 kg / (4 rotors x 924 rad/s)
  # = 1.2e-4 N s^2/m. It damps yaw with c = k sum w_i l_i^2 = 0.010 N m s at hover (l = 0.15 m).
  rotor_drag: 1.2e-4      # N s^2/m (estimate: disperse it where a result depends on it)
  # motor + ESC efficiency, shaft power Q w -> electrical power (typical 0.7-0.85 for this class)
  motor_efficiency: 0.75  # - (estimate)
