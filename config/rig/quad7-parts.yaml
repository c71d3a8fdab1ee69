# quad7-parts.yaml: the paper's 7-inch X quadcopter (config/rig/quad7.yaml) as a part list.
# Loaded with rig.vehicle: rig/quad7-parts.yaml (relative to the scenario file), it gives the
# same dr_model as the built-in parametric rig, bit for bit (tests/test_vehicle.c). The numbers
# are those of quad7.yaml (its comments give their sources); positions on the arm diagonals
# are printed to 17 digits so that they read back to the doubles rig.c computes:
#   arm i (0 front-left, 1 rear-left, 2 rear-right, 3 front-right) at a = 45 + 90 i deg;
#   arm box from rig.arm_root 0.035 m to rig.arm_length + rig.motor_radius = 0.1645 m along a
#     (length 0.1645 - 0.035 = 0.1295, centre radius 0.09975, root at r = 0.035);
#   motor at r = 0.150, z = arm_thickness / 2 + motor_height / 2 = 0.0175;
#   leg at r = rig.gear_spread 0.080, z = -hub half height - gear_length / 2 = -0.080;
#   prop disc at r = 0.150, z = 0.0025 + 0.030 + 0.005 = 0.0375 (massless: the motor's
#     0.045 kg includes the prop).
# The device (stage guide, carriages, battery) comes from rig.stage_*, rig.carriage_* and
# battery.*; its guide goes where the list says (device: guide), under the hub's bottom face
# (stage.mount = under) or on its top face (over).
vehicle: quad7
device:
  mount_under: [0, 0, -0.020]   # m, the hub's bottom face (hub 40 mm high)
  mount_over: [0, 0, 0.020]     # m, its top face
parts:
  - {name: hub, class: hub, shape: box, size: [0.100, 0.060, 0.040], mass: 0.20, xyz: [0, 0, 0]}
  - {name: arm_0, class: arm, arm: 0, shape: box, size: [0.1295, 0.014, 0.005], mass: 0.035,
     xyz: [0.07053390142335812, 0.07053390142335811, 0.0], rpy: [0, 0, 45], root: [0.024748737341529166, 0.024748737341529162, 0.0]}
  - {name: arm_1, class: arm, arm: 1, shape: box, size: [0.1295, 0.014, 0.005], mass: 0.035,
     xyz: [-0.07053390142335811, 0.07053390142335812, 0.0], rpy: [0, 0, 135], root: [-0.024748737341529162, 0.024748737341529166, 0.0]}
  - {name: arm_2, class: arm, arm: 2, shape: box, size: [0.1295, 0.014, 0.005], mass: 0.035,
     xyz: [-0.07053390142335814, -0.07053390142335811, 0.0], rpy: [0, 0, 225], root: [-0.024748737341529173, -0.024748737341529162, 0.0]}
  - {name: arm_3, class: arm, arm: 3, shape: box, size: [0.1295, 0.014, 0.005], mass: 0.035,
     xyz: [0.07053390142335811, -0.07053390142335814, 0.0], rpy: [0, 0, 315], root: [0.02474873734152916, -0.024748737341529173, 0.0]}
  - {name: motor_0, class: motor, arm: 0, shape: cylinder, radius: 0.0145, length: 0.030, mass: 0.045,
     xyz: [0.10606601717798213, 0.10606601717798211, 0.017499999999999998]}
  - {name: motor_1, class: motor, arm: 1, shape: cylinder, radius: 0.0145, length: 0.030, mass: 0.045,
     xyz: [-0.10606601717798211, 0.10606601717798213, 0.017499999999999998]}
  - {name: motor_2, class: motor, arm: 2, shape: cylinder, radius: 0.0145, length: 0.030, mass: 0.045,
     xyz: [-0.10606601717798216, -0.10606601717798211, 0.017499999999999998]}
  - {name: motor_3, class: motor, arm: 3, shape: cylinder, radius: 0.0145, length: 0.030, mass: 0.045,
     xyz: [0.1060660171779821, -0.10606601717798216, 0.017499999999999998]}
  - {name: gear_0, class: gear, leg: 0, shape: capsule, radius: 0.005, length: 0.120, mass: 0.015,
     xyz: [0.05656854249492381, 0.056568542494923796, -0.08]}
  - {name: gear_1, class: gear, leg: 1, shape: capsule, radius: 0.005, length: 0.120, mass: 0.015,
     xyz: [-0.056568542494923796, 0.05656854249492381, -0.08]}
  - {name: gear_2, class: gear, leg: 2, shape: capsule, radius: 0.005, length: 0.120, mass: 0.015,
     xyz: [-0.05656854249492382, -0.056568542494923796, -0.08]}
  - {name: gear_3, class: gear, leg: 3, shape: capsule, radius: 0.005, length: 0.120, mass: 0.015,
     xyz: [0.05656854249492379, -0.05656854249492382, -0.08]}
  - {name: stage, class: stage, device: guide}   # rig.stage_size, rig.stage_mass
  - {name: prop_0, class: prop, arm: 0, shape: cylinder, radius: 0.089, length: 0.008, mass: 0,
     xyz: [0.10606601717798213, 0.10606601717798211, 0.0375]}
  - {name: prop_1, class: prop, arm: 1, shape: cylinder, radius: 0.089, length: 0.008, mass: 0,
     xyz: [-0.10606601717798211, 0.10606601717798213, 0.0375]}
  - {name: prop_2, class: prop, arm: 2, shape: cylinder, radius: 0.089, length: 0.008, mass: 0,
     xyz: [-0.10606601717798216, -0.10606601717798211, 0.0375]}
  - {name: prop_3, class: prop, arm: 3, shape: cylinder, radius: 0.089, length: 0.008, mass: 0,
     xyz: [0.1060660171779821, -0.10606601717798216, 0.0375]}
