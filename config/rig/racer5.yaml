# racer5.yaml: a 5-inch freestyle / racing X quad as a part list (rig.vehicle; docs/vehicles.md).
# Numbers are our estimates for the class, not a measured airframe (disperse them in studies):
#   wheelbase 226 mm motor to motor across the diagonal (5-inch frames: 210-240 mm), so the
#     motor axes sit at r = 0.113 m on the 45 deg diagonals;
#   frame ~0.11 kg carbon (5-inch freestyle frames weigh 90-130 g): arms 4 x 0.012 kg of 5 mm
#     plate, the rest (plates, standoffs) in the hub with the electronics: 30 x 30 FC + 4-in-1
#     ESC stack ~0.018, camera ~0.009, video transmitter ~0.008, wiring, XT60, antenna ~0.025;
#     hub 0.062 + 0.060 = 0.120 kg as one 90 x 40 x 30 mm box;
#   motors: 2306-class (~0.032 kg, 28 mm bell, 19 mm high with the bell) with a stopped
#     5-inch tri-blade prop (~0.0045 kg): 0.037 kg;
#   prop discs 5-inch (r = 0.0635 m), 8 mm thick, massless (their mass sits in the motor);
#   no legs: a racer lands on its bottom plate, arms and battery.
# Arms are the bottom plate's: 5 mm thick at z = -0.0125 (the hub box's bottom), from the
# hub's edge at r = 0.025 m to the motor's rim at r = 0.113 + 0.014 = 0.127 m.
# The device: a racer carries its pack on top (stage.mount = over, on the top plate);
# config/rig/racer5-keys.yaml sets the device, pack and rotor keys of this size.
vehicle: racer5
device:
  mount_over: [0, 0, 0.015]    # m, the hub's top face (top plate)
  mount_under: [0, 0, -0.015]  # m, under the bottom plate
parts:
  - {name: hub, class: hub, shape: box, size: [0.090, 0.040, 0.030], mass: 0.120}
  # arm box centre at r = (0.025 + 0.127) / 2 = 0.076 m: x = y = 0.076 cos 45 = 0.05374
  - {name: arm_0, class: arm, arm: 0, shape: box, size: [0.102, 0.013, 0.005], mass: 0.012, xyz: [0.05374, 0.05374, -0.0125], rpy: [0, 0, 45]}
  - {name: arm_1, class: arm, arm: 1, shape: box, size: [0.102, 0.013, 0.005], mass: 0.012, xyz: [-0.05374, 0.05374, -0.0125], rpy: [0, 0, 135]}
  - {name: arm_2, class: arm, arm: 2, shape: box, size: [0.102, 0.013, 0.005], mass: 0.012, xyz: [-0.05374, -0.05374, -0.0125], rpy: [0, 0, 225]}
  - {name: arm_3, class: arm, arm: 3, shape: box, size: [0.102, 0.013, 0.005], mass: 0.012, xyz: [0.05374, -0.05374, -0.0125], rpy: [0, 0, 315]}
  # motors at r = 0.113 m: x = y = 0.07990; on the arm's top (z -0.010) plus half the 19 mm: z = -0.0005
  - {name: motor_0, class: motor, arm: 0, shape: cylinder, radius: 0.014, length: 0.019, mass: 0.037, xyz: [0.07990, 0.07990, -0.0005]}
  - {name: motor_1, class: motor, arm: 1, shape: cylinder, radius: 0.014, length: 0.019, mass: 0.037, xyz: [-0.07990, 0.07990, -0.0005]}
  - {name: motor_2, class: motor, arm: 2, shape: cylinder, radius: 0.014, length: 0.019, mass: 0.037, xyz: [-0.07990, -0.07990, -0.0005]}
  - {name: motor_3, class: motor, arm: 3, shape: cylinder, radius: 0.014, length: 0.019, mass: 0.037, xyz: [0.07990, -0.07990, -0.0005]}
  - {name: stage, class: stage, device: guide}
  # props: 4 mm above the motor's top (z 0.009) plus half their 8 mm: z = 0.017
  - {name: prop_0, class: prop, arm: 0, shape: cylinder, radius: 0.0635, length: 0.008, mass: 0, xyz: [0.07990, 0.07990, 0.017]}
  - {name: prop_1, class: prop, arm: 1, shape: cylinder, radius: 0.0635, length: 0.008, mass: 0, xyz: [-0.07990, 0.07990, 0.017]}
  - {name: prop_2, class: prop, arm: 2, shape: cylinder, radius: 0.0635, length: 0.008, mass: 0, xyz: [-0.07990, -0.07990, 0.017]}
  - {name: prop_3, class: prop, arm: 3, shape: cylinder, radius: 0.0635, length: 0.008, mass: 0, xyz: [0.07990, -0.07990, 0.017]}
