/* droprig/spec.h: the scenario specification, every configuration key listed once.
 *
 * Public header (part of droprig/model.h; C11, standard headers only): what a scenario can
 * set, with default, range, unit and doc per key, and the key table through which a program
 * reads, sets and validates keys (dr_spec_keys, dr_spec_find, dr_spec_set, dr_spec_get,
 * dr_spec_validate). Reading a config file into a dr_spec: dr_config_load_spec (model.h).
 *
 * DR_SPEC_FIELDS is the single list of keys. From it are generated: the dr_spec struct,
 * dr_default_spec(), the key table used by the YAML loader and `--set key=value`, the
 * dump printed by `droprig config`, dr_spec_equal() and the SI copy dr_spec_si. Values are
 * SI except where the unit column names a unit that DR_SPEC_UNITS converts (deg, deg/s,
 * deg/s/sqrt(Hz), g): those are user units only; dr_model_build converts them once into
 * dr_model.si (dr_spec_to_si), and the simulation and device code read that copy.
 *
 * Kinds: F double, I int, B bool, E enum (choices separated by '|'), V 3-vector.
 * F(name, key, default, min, max, unit, doc)
 * I(name, key, default, min, max, unit, doc)
 * B(name, key, default, doc)
 * E(name, key, default_index, "a|b|c", doc)
 * V(name, key, d0, d1, d2, min, max, unit, doc)   (min/max apply to each component)
 */
#ifndef DROPRIG_SPEC_H
#define DROPRIG_SPEC_H
#include <stddef.h>
#include <stdio.h>

#include "errors.h"

#ifdef __cplusplus
extern "C" {
#endif

/* enum values of E fields, in the order of their choice strings */
enum { DR_DRIVE_HOLD = 0, DR_DRIVE_SINE = 1 };
enum { DR_MOUNT_UNDER = 0, DR_MOUNT_OVER = 1 };
enum { DR_FIXTURE_FREE = 0, DR_FIXTURE_PIVOT_ROLL = 1 };
enum { DR_MODE_OFF = 0, DR_MODE_CENTER = 1, DR_MODE_ROLL_ONLY = 2, DR_MODE_ROLL_PITCH = 3 };
enum { DR_LAW_MAP = 0, DR_LAW_PID = 1 };
enum { DR_ON_LANDING_HOLD = 0, DR_ON_LANDING_CENTER = 1, DR_ON_LANDING_OFF = 2 };
enum { DR_GUST_NONE = 0, DR_GUST_DRYDEN = 1 };
enum { DR_AERO_PARTS = 0, DR_AERO_POINT = 1 };
enum { DR_CONTACT_KELVIN_VOIGT = 0, DR_CONTACT_HUNT_CROSSLEY = 1 };
enum { DR_GEAR_RIGID = 0, DR_GEAR_COMPLIANT = 1 };
enum { DR_MODEL_FULL = 0, DR_MODEL_PAPER_REDUCED = 1 }; /* model: src/paper_reduced.h */
enum { DR_FLIGHT_ALLOC_SEPARATE = 0, DR_FLIGHT_ALLOC_JOINT = 1 }; /* flight.alloc: src/alloc.h */
enum { DR_MOTOR_OUT_SOLVE3 = 0, DR_MOTOR_OUT_DROP_YAW = 1 }; /* flight.on_motor_out: src/flight.h */
enum { DR_FAILURE_NONE = 0, DR_FAILURE_ALL_CUT = 1, DR_FAILURE_MOTOR_OUT = 2, DR_FAILURE_FADE = 3 }; /* src/flight.h */

#define DR_SPEC_FIELDS(F, I, B, E, V)                                                              \
  E(model, "model", DR_MODEL_FULL, "full|paper_reduced", "full: Bullet rigid bodies (default); paper_reduced: the paper's eqs. 15-16, torque m_s g y_s as if pivoted, no drag (src/paper_reduced.h)") \
  /* rotors, flight control before a failure, failure scenario (src/rotor.h, src/flight.h) */ \
  F(rotor_kt, "rotor.kt", 3.1e-6, 0.0, 1e-3, "N/(rad/s)^2", "thrust coefficient: T = kt w^2 (config/rig/quad7.yaml)") \
  F(rotor_kq, "rotor.kq", 3.9e-8, 0.0, 1e-4, "N m/(rad/s)^2", "reaction torque coefficient: Q = kq w^2") \
  F(rotor_tau, "rotor.tau", 0.030, 1e-4, 1.0, "s", "first-order motor lag: w' = (w_cmd - w) / tau") \
  F(rotor_w_max, "rotor.w_max", 1610.0, 1.0, 1e5, "rad/s", "top speed on a full 4S pack under load") \
  B(flight_enabled, "flight.enabled", 0, "rotors run under the flight controller until failure.time (false: today's free fall)") \
  F(flight_angle_kp, "flight.angle_kp", 6.0, 0.0, 1e3, "1/s", "angle loop: rate setpoint = kp x angle error (roll, pitch)") \
  F(flight_rate_kp, "flight.rate_kp", 40.0, 0.0, 1e4, "1/s", "rate loop P: angular acceleration command per rate error") \
  F(flight_rate_ki, "flight.rate_ki", 40.0, 0.0, 1e5, "1/s^2", "rate loop I") \
  F(flight_rate_kd, "flight.rate_kd", 0.5, 0.0, 1e2, "-", "rate loop D (on the measured rate)") \
  F(flight_yaw_kp, "flight.yaw_kp", 10.0, 0.0, 1e4, "1/s", "yaw rate loop P (setpoint 0)") \
  F(flight_max_rate, "flight.max_rate", 300.0, 1.0, 5000.0, "deg/s", "angle loop output limit") \
  F(flight_alt_kp, "flight.alt_kp", 4.0, 0.0, 1e3, "1/s^2", "altitude hold P (reference: release height)") \
  F(flight_alt_kd, "flight.alt_kd", 3.0, 0.0, 1e3, "1/s", "altitude hold D (on the vertical speed)") \
  E(flight_alloc, "flight.alloc", DR_FLIGHT_ALLOC_SEPARATE, "separate|joint", "separate: the stage runs its own controller (controller.*); joint: with the device on, the flight controller splits the roll/pitch moment between rotors and stage (src/alloc.h, weighted least squares)") \
  F(flight_alloc_weight_thrust, "flight.alloc_weight_thrust", 1.0, 0.0, 1e9, "1/(N m)^2", "joint allocation: weight on the rotors' moment share (src/alloc.h)") \
  F(flight_alloc_weight_stage, "flight.alloc_weight_stage", 1.0, 0.0, 1e9, "1/m^2", "joint allocation: weight on the stage displacement (src/alloc.h)") \
  F(flight_detect_delay, "flight.detect_delay", 0.0, 0.0, 10.0, "s", "motor failure detection: the controller reallocates this long after a motor stops") \
  F(flight_recovery_tilt, "flight.recovery_tilt", 2.0, 0.0, 180.0, "deg", "result flight.recovery_time: after failure.time, until the tilt stays below this") \
  F(flight_motor_efficiency, "flight.motor_efficiency", 0.75, 0.01, 1.0, "-", "motor + ESC efficiency: electrical power = rotor shaft power Q w / this (result flight.rotor_energy)") \
  F(flight_rotor_drag, "flight.rotor_drag", 1.2e-4, 0.0, 1.0, "N s^2/m", "linear rotor drag: in-plane force -k w v on each spinning rotor (v: hub velocity in the disc plane relative to the air); gives the yaw damping (src/rotor.h)") \
  E(flight_on_motor_out, "flight.on_motor_out", DR_MOTOR_OUT_SOLVE3, "solve3|drop_yaw", "once one motor is known dead: solve3: rows f, tau_x, tau_y solved exactly with the live rotors, then clipped to 0..T_max (yaw is left out by the 3x3 solve, the rate loop is unchanged); drop_yaw: rotor-loss-aware allocation: yaw dropped, f, tau_x, tau_y by box-constrained least squares within 0..T_max (src/flight.h)") \
  E(failure_mode, "failure.mode", DR_FAILURE_NONE, "none|all_cut|motor_out|fade", "none; all_cut: every motor stops; motor_out: failure.motors stop; fade: thrust fades to 0 over failure.fade_time") \
  F(failure_time, "failure.time", 1.0, 0.0, 600.0, "s", "time of the failure after release") \
  I(failure_motors, "failure.motors", 1, 0, 15, "-", "motor_out: bit mask of failed motors (1 = motor 0 front-left, 2 = 1 rear-left, 4 = 2, 8 = 3)") \
  F(failure_fade_time, "failure.fade_time", 3.0, 1e-3, 600.0, "s", "fade: top speed falls linearly to 0 over this time (battery exhaustion)") \
  /* release */                                                                                    \
  F(release_height, "release.height", 15.0, 1e-6, 1e4, "m",                                        \
    "height of the vehicle's lowest point above the ground at release")                           \
  F(release_roll, "release.roll", 0.0, -180.0, 180.0, "deg", "initial roll, about body x")          \
  F(release_pitch, "release.pitch", 0.0, -90.0, 90.0, "deg", "initial pitch, about body y")         \
  F(release_yaw, "release.yaw", 0.0, -180.0, 180.0, "deg", "initial yaw, about world z")            \
  V(release_omega, "release.omega", 0.0, 0.0, 0.0, -7200.0, 7200.0, "deg/s",                       \
    "initial body rates p, q, r (body FLU axes)")                                                  \
  /* +-60 m/s (three times the terminal speed): at 240 m/s with 100 m/s of wind a light, large \
     battery box took kilonewtons of drag into the stage's end stops and the trial blew up to NaN \
     (issue 32's fuzzing); 0.39 of that case runs */                                           \
  V(release_velocity, "release.velocity", 0.0, 0.0, 0.0, -60.0, 60.0, "m/s",                       \
    "initial velocity of the vehicle (world ENU)")                                                 \
  /* simulation */                                                                                 \
  F(sim_dt, "sim.dt", 0.001, 1e-5, 0.01, "s", "base time step")                                    \
  F(sim_gravity, "sim.gravity", 9.81, 0.0, 100.0, "m/s^2", "gravitational acceleration (down)")    \
  F(sim_after_contact, "sim.after_contact", 3.0, 0.0, 60.0, "s",                                   \
    "longest time simulated after first contact (a trial ends earlier once at rest, sim.rest_*)")\
  F(sim_duration, "sim.duration", 30.0, 1e-3, 600.0, "s",                                          \
    "maximum simulated time; with ground.enabled=false the run lasts exactly this long")          \
  F(sim_rest_speed, "sim.rest_speed", 0.01, 0.0, 10.0, "m/s",                                     \
    "at rest: frame speed below this (after first contact)")                                      \
  F(sim_rest_rate, "sim.rest_rate", 1.0, 0.0, 1000.0, "deg/s",                                     \
    "at rest: frame rotation rate below this")                                                    \
  F(sim_rest_time, "sim.rest_time", 0.2, 1e-3, 60.0, "s",                                          \
    "the trial ends once the vehicle has been at rest this long (else at sim.after_contact)")     \
  I(sim_contact_substeps, "sim.contact_substeps", 10, 1, 1000, "-",                                \
    "sub-steps per sim.dt while an impact is resolved (vehicle near the ground and moving)")     \
  I(sim_solver_iterations, "sim.solver_iterations", 20, 1, 1000, "-",                              \
    "sequential-impulse solver iterations per step")                                               \
  I(sim_flight_iterations, "sim.flight_iterations", 10, 1, 1000, "-",                              \
    "solver iterations while no part can reach the ground and no carriage is near an end stop")  \
  I(sim_joint_iterations, "sim.joint_iterations", 10, 0, 1000, "-",                                \
    "solver iterations of the slider rows on base steps with contact (contacts keep sim.solver_iterations); 0: all rows the same") \
  B(sim_coast, "sim.coast", 1,                                                                     \
    "flight without contact in reduced coordinates (frame + carriages on sliders, src/coast.h); false: Bullet steps it") \
  B(sim_stage_lock, "sim.stage_lock", 1,                                                           \
    "base steps in contact with both carriages held still by their motors (force under half the limit, away from the stops): frame and carriages as one rigid body (src/sim.c); false: always three bodies on sliders") \
  F(sim_lock_tolerance, "sim.lock_tolerance", 1e-5, 0.0, 1.0, "m/s",                               \
    "while locked (sim.stage_lock) the contact solver stops once an iteration changes no row's velocity by more than this (0: always sim.solver_iterations)") \
  B(sim_fine_always, "sim.fine_always", 0,                                                         \
    "reference stepping: sim.contact_substeps sub-steps and sim.solver_iterations on every step") \
  B(sim_recenter, "sim.recenter", 1,                                                               \
    "keep the vehicle near the physics-world origin (the ground moves instead): single precision")\
  /* ground */                                                                                     \
  B(ground_enabled, "ground.enabled", 1, "false = vacuum free fall for sim.duration seconds")      \
  F(ground_friction, "ground.friction", 0.6, 0.0, 10.0, "-", "Coulomb friction coefficient")       \
  F(ground_restitution, "ground.restitution", 0.0, 0.0, 1.0, "-",                                  \
    "Bullet restitution (velocity bounce); 0 lets the spring-damper set the rebound")             \
  F(ground_stiffness, "ground.stiffness", 5.0e4, 1.0e2, 1.0e9, "N/m",                              \
    "contact stiffness per part, shared among its contact points by depth (implicit spring)")                      \
  F(ground_damping, "ground.damping", 200.0, 0.0, 1.0e7, "N s/m",                                  \
    "contact damping per part, shared like the stiffness (kelvin_voigt: F = k x + c v)")                            \
  E(ground_model, "ground.model", DR_CONTACT_KELVIN_VOIGT, "kelvin_voigt|hunt_crossley",           \
    "contact damping: constant (force jumps to c v at touch) or proportional to depth")           \
  F(ground_hc_damping, "ground.hc_damping", 1.0e4, 0.0, 1.0e9, "N s/m^2",                          \
    "hunt_crossley: F = k x + lambda x v per part (no jump at touch)")                   \
  /* stage (the two-axis CoM shifting stage) */                                                    \
  E(stage_mount, "stage.mount", DR_MOUNT_UNDER, "under|over",                                      \
    "stage under-slung below the hub (the paper's design) or on top of the hub")                  \
  F(stage_travel, "stage.travel", 0.020, 1e-4, 0.040, "m",                                         \
    "half travel of each axis: end stops at +-travel (hardware 20 mm, paper's simulation 40 mm)") \
  F(stage_offset_x, "stage.offset_x", 0.0, -0.040, 0.040, "m",                                     \
    "commanded carriage offset along body x (hold: position; sine: amplitude)")                   \
  F(stage_offset_y, "stage.offset_y", 0.0, -0.040, 0.040, "m",                                     \
    "commanded carriage offset along body y (hold: position; sine: amplitude)")                   \
  E(stage_drive, "stage.drive", DR_DRIVE_HOLD, "hold|sine",                                        \
    "open-loop stage drive: hold the offsets, or a sine of that amplitude (tests, demos)")        \
  F(stage_sine_period, "stage.sine_period", 1.0, 1e-3, 1e3, "s", "period of the sine drive")       \
  F(stage_force_limit, "stage.force_limit", 4.5, 0.0, 1e3, "N",                                    \
    "carriage drive force limit (NEMA-14 0.02-0.03 N m, eta 0.7-0.9, 6 mm pinion: 2.3-4.5 N)")    \
  F(stage_hold_gain, "stage.hold_gain", 200.0, 1.0, 1e5, "1/s",                                    \
    "carriage follows the stepper rotor: velocity command = rotor rate + gain x lag")             \
  F(stage_pinion_radius, "stage.pinion_radius", 0.006, 1e-4, 0.1, "m",                             \
    "rack pinion radius (paper: r_p = 6 mm, 37.7 mm per revolution)")                             \
  I(stage_microsteps, "stage.microsteps", 16, 1, 256, "-", "A4988 microstepping (paper: 16x)")     \
  I(stage_steps_per_rev, "stage.steps_per_rev", 200, 1, 10000, "-", "full steps per revolution (1.8 deg)") \
  F(stage_max_step_rate, "stage.max_step_rate", 20000.0, 1.0, 1e6, "1/s",                          \
    "largest microstep rate (paper: ~17 kHz for 20 mm in 0.1 s)")                                 \
  F(stage_max_accel, "stage.max_accel", 8.0, 0.01, 1e4, "m/s^2",                                   \
    "step-scheduler acceleration limit: the x carriage moves 0.48 kg, 4.5 N allows 9.4 m/s^2")   \
  F(stage_stop_stiffness, "stage.stop_stiffness", 2.0e5, 1.0e2, 1.0e9, "N/m",                     \
    "end stops: implicit spring beyond +-travel (printed stop with a TPU bumper, estimate)")      \
  F(stage_stop_damping, "stage.stop_damping", 150.0, 0.0, 1.0e6, "N s/m",                          \
    "end stops: damper beyond +-travel (restitution ~0.3 for the x carriage, test_endstop)")     \
  B(stage_rehome_on_landing, "stage.rehome_on_landing", 1,                                       \
    "after touchdown, a carriage found at an end stop it did not expect re-homes the step counter there") \
  B(stage_homing, "stage.homing", 1, "home to the centre before release (else the counter starts at 0 wherever the carriage is)") \
  F(stage_supply_voltage, "stage.supply_voltage", 14.8, 0.0, 100.0, "V", "driver supply (4S pack)")  \
  F(stage_current_move, "stage.current_move", 0.5, 0.0, 10.0, "A",                                 \
    "supply current per axis while stepping (eq. 24: E = sum V I t)")                             \
  F(stage_current_hold, "stage.current_hold", 0.1, 0.0, 10.0, "A",                                 \
    "supply current per axis while holding")                                                      \
  /* fixture */                                                                                     \
  E(fixture_type, "fixture.type", DR_FIXTURE_FREE, "free|pivot_roll",                              \
    "free flight, or the paper's roll test rig: a hinge about body x through the hub centre")     \
  F(fixture_pivot_damping, "fixture.pivot_damping", 0.0005, 0.0, 10.0, "N m s/rad",                \
    "viscous friction of the pivot bearing")                                                      \
  /* aerodynamics */                                                                               \
  B(aero_enabled, "aero.enabled", 1, "quadratic drag on every part (false = vacuum)")              \
  E(aero_model, "aero.model", DR_AERO_PARTS, "parts|point",                                        \
    "per-part drag at each part centre, or one drag force at the system CoM (reference)")        \
  F(aero_rho, "aero.rho", 1.225, 0.0, 10.0, "kg/m^3", "air density (ISA sea level)")               \
  F(aero_point_cda, "aero.point_cda", 0.04, 0.0, 10.0, "m^2", "Cd x A of the point model")         \
  F(aero_cd_box, "aero.cd_box", 1.1, 0.0, 5.0, "-", "Cd of flat faces: hub, stage, carriages, battery") \
  F(aero_cd_arm, "aero.cd_arm", 1.2, 0.0, 5.0, "-", "Cd of the arms")                             \
  F(aero_cd_cylinder, "aero.cd_cylinder", 0.9, 0.0, 5.0, "-", "Cd of motors and gear legs")        \
  F(aero_cd_prop, "aero.cd_prop", 1.2, 0.0, 5.0, "-", "Cd of a stopped propeller, flow normal to the disc") \
  F(aero_prop_area, "aero.prop_area", 0.0027, 0.0, 1.0, "m^2",                                     \
    "blade area of one stopped 7-inch propeller (2 x 89 mm x 15 mm); 0 = no props")               \
  V(aero_wind, "aero.wind", 0.0, 0.0, 0.0, -40.0, 40.0, "m/s", "steady wind (world ENU); +-40 m/s: see release.velocity") \
  E(aero_gust, "aero.gust", DR_GUST_NONE, "none|dryden",                                           \
    "gusts: none, or first-order Dryden-like filtered noise per axis from the trial's seed")     \
  F(aero_gust_sigma, "aero.gust_sigma", 1.0, 0.0, 50.0, "m/s", "gust standard deviation")          \
  F(aero_gust_length, "aero.gust_length", 30.0, 0.1, 1e4, "m", "gust length scale")                \
  /* sensing */                                                                                    \
  F(imu_rate, "imu.rate", 1000.0, 1.0, 1e5, "Hz", "IMU sample rate")                               \
  F(imu_gyro_noise, "imu.gyro_noise", 0.005, 0.0, 10.0, "deg/s/sqrt(Hz)", "gyro noise density")    \
  V(imu_gyro_bias, "imu.gyro_bias", 0.1, -0.1, 0.05, -100.0, 100.0, "deg/s", "gyro bias (body axes)") \
  F(imu_accel_noise, "imu.accel_noise", 0.002, 0.0, 10.0, "m/s^2/sqrt(Hz)", "accelerometer noise density") \
  V(imu_accel_bias, "imu.accel_bias", 0.0, 0.0, 0.0, -10.0, 10.0, "m/s^2", "accelerometer bias (body axes)") \
  F(imu_latency, "imu.latency", 0.002, 0.0, 1.0, "s", "delay from measurement to the estimator")   \
  F(estimator_accel_gain, "estimator.accel_gain", 2.0, 0.0, 100.0, "1/s",                          \
    "complementary-filter gain of the accelerometer tilt correction")                            \
  F(estimator_accel_gate, "estimator.accel_gate", 0.1, 0.0, 10.0, "-",                             \
    "trust the accelerometer only while ||a| - g| < gate g (never in free fall)")                \
  F(estimator_calib_time, "estimator.calib_time", 1.0, 0.0, 60.0, "s",                             \
    "still time before release used for gyro offset calibration")                                \
  /* controller */                                                                                 \
  E(controller_mode, "controller.mode", DR_MODE_OFF, "off|center|roll_only|roll_pitch",            \
    "off: stage locked; center: held at centre; roll_only: y follows roll; roll_pitch: both")     \
  E(controller_law, "controller.law", DR_LAW_PID, "map|pid",                                        \
    "PID (section 6.4; default: its rate term damps) or eq. 3 map (lag makes it pump energy)")   \
  F(controller_rate, "controller.rate", 200.0, 1.0, 1e5, "Hz", "control loop rate")                \
  F(controller_theta_max, "controller.theta_max", 20.0, 0.01, 180.0, "deg",                        \
    "map: tilt that commands full travel")                                                         \
  F(controller_kp, "controller.kp", 0.06, 0.0, 1e3, "m/rad", "PID proportional gain (angle)")       \
  F(controller_ki, "controller.ki", 0.0, 0.0, 1e3, "m/(rad s)", "PID integral gain")               \
  F(controller_kd, "controller.kd", 0.006, 0.0, 1e3, "m s/rad", "PID derivative gain (on the gyro rate)") \
  F(controller_lpf, "controller.lpf", 20.0, 0.01, 1e4, "Hz", "angle low-pass cutoff")              \
  F(controller_out_lpf, "controller.out_lpf", 10.0, 0.01, 1e4, "Hz", "output low-pass cutoff")    \
  F(controller_landing_accel, "controller.landing_accel", 3.0, 0.0, 1000.0, "g",                   \
    "landing detection: the IMU's specific force above this (0 = never) means touchdown")         \
  E(controller_on_landing, "controller.on_landing", DR_ON_LANDING_CENTER, "hold|center|off",        \
    "after touchdown: hold the stage where it is, drive it to centre, or switch the driver off") \
  F(controller_latch_in, "controller.latch_in", 1.0, 0.0, 90.0, "deg",                              \
    "Schmitt centre latch: below this tilt the stage is held at centre")                          \
  F(controller_latch_out, "controller.latch_out", 2.0, 0.0, 90.0, "deg",                            \
    "Schmitt centre latch: above this tilt the stage is released to track")                      \
  /* rig geometry and masses: defaults are config/rig/quad7.yaml */                                \
  F(rig_hub_mass, "rig.hub_mass", 0.20, 1e-4, 100.0, "kg",                                         \
    "hub: plates, flight controller, ESC, wiring")                                                 \
  V(rig_hub_size, "rig.hub_size", 0.100, 0.060, 0.040, 1e-3, 2.0, "m", "hub box, full size x y z") \
  F(rig_arm_length, "rig.arm_length", 0.150, 0.02, 2.0, "m",                                       \
    "hub centre to motor axis (half the motor-to-motor diagonal)")                                 \
  F(rig_arm_root, "rig.arm_root", 0.035, 0.0, 1.0, "m",                                            \
    "hub centre to arm root (where the root bending moment is taken)")                            \
  F(rig_arm_mass, "rig.arm_mass", 0.035, 1e-4, 10.0, "kg", "mass of one arm")                      \
  F(rig_arm_width, "rig.arm_width", 0.014, 1e-3, 0.5, "m", "arm width")                            \
  F(rig_arm_thickness, "rig.arm_thickness", 0.005, 1e-3, 0.5, "m", "arm thickness")                \
  F(rig_motor_mass, "rig.motor_mass", 0.045, 1e-4, 10.0, "kg",                                     \
    "motor with stopped propeller (mass lumped at the motor)")                                    \
  F(rig_motor_radius, "rig.motor_radius", 0.0145, 1e-3, 0.5, "m", "motor bell radius")             \
  F(rig_motor_height, "rig.motor_height", 0.030, 1e-3, 0.5, "m", "motor height above the arm")     \
  F(rig_gear_mass, "rig.gear_mass", 0.015, 1e-4, 10.0, "kg", "mass of one landing-gear leg")       \
  F(rig_gear_length, "rig.gear_length", 0.120, 1e-3, 2.0, "m",                                     \
    "leg length below the hub's bottom plate")                                                     \
  F(rig_gear_radius, "rig.gear_radius", 0.005, 5e-4, 0.5, "m", "leg radius (rounded foot)")        \
  F(rig_gear_spread, "rig.gear_spread", 0.080, 0.0, 2.0, "m",                                      \
    "hub centre to leg axis, legs on the arm diagonals")                                           \
  F(rig_prop_radius, "rig.prop_radius", 0.089, 0.0, 1.0, "m",                                     \
    "prop disc radius (a 7-inch prop: 0.089); the discs collide as part class prop (0: no discs)") \
  F(rig_prop_thickness, "rig.prop_thickness", 0.008, 1e-3, 0.1, "m",                               \
    "prop disc thickness (hub and blade height); the mass is lumped in rig.motor_mass")          \
  F(rig_prop_fail_force, "rig.prop_fail_force", 35.0, 0.0, 1e7, "N",                               \
    "a prop disc whose ground force over the last loads.force_window exceeds this breaks (carries no load from then on; 0: never)") \
  /* landing gear legs (docs/physics.md, "Structure that takes the impact") */                    \
  E(gear_model, "gear.model", DR_GEAR_RIGID, "rigid|compliant",                                    \
    "rigid: the legs are part of the rigid frame; compliant: each leg strokes on its own spring " \
    "(gear.stiffness, in series with the ground's) to a hard stop at gear.stroke, and breaks above gear.fail_force") \
  F(gear_stiffness, "gear.stiffness", 2.0e4, 1.0, 1e9, "N/m", "compliant: one leg's spring along the contact normal") \
  F(gear_damping, "gear.damping", 40.0, 0.0, 1e7, "N s/m", "compliant: one leg's damper, parallel to its spring") \
  F(gear_stroke, "gear.stroke", 0.015, 0.0, 0.5, "m", "compliant: leg travel to its hard stop (then rigid)") \
  F(gear_fail_force, "gear.fail_force", 1200.0, 0.0, 1e7, "N",                                    \
    "compliant: a leg whose force over the last loads.force_window exceeds this breaks (carries no load from then on; 0: never)") \
  F(rig_stage_mass, "rig.stage_mass", 0.020, 1e-4, 10.0, "kg",                                     \
    "stage guide frame (fixed to the airframe)")                                                   \
  V(rig_stage_size, "rig.stage_size", 0.077, 0.077, 0.010, 1e-3, 1.0, "m",                         \
    "stage guide frame, full size (77 x 77 mm footprint)")                                         \
  F(rig_carriage_mass, "rig.carriage_mass", 0.14, 1e-4, 10.0, "kg", "mass of each carriage")       \
  V(rig_carriage_size, "rig.carriage_size", 0.070, 0.070, 0.010, 1e-3, 1.0, "m",                   \
    "carriage plate, full size")                                                                   \
  F(rig_inertia_scale, "rig.inertia_scale", 1.0, 0.1, 10.0, "-",                                   \
    "scales each body's inertia about its own CoM (uncertainty of the part estimate)")            \
  F(battery_mass, "battery.mass", 0.20, 1e-4, 10.0, "kg", "battery: the shifting mass m_s")        \
  V(battery_size, "battery.size", 0.075, 0.035, 0.035, 1e-3, 1.0, "m", "battery box, full size")   \
  /* loads */                                                                                      \
  F(loads_force_window, "loads.force_window", 0.001, 1e-5, 1.0, "s",                               \
    "peak force = largest average force over any window of this width, sliding over the sub-steps")      \
  F(loads_impact_window, "loads.impact_window", 0.2, 1e-3, 600.0, "s",                            \
    "per-part impulses, peak forces and arm moments count from first contact for this long")    \
  F(loads_allowable_arm_moment, "loads.allowable_arm_moment", 8.0, 0.0, 1e6, "N m",                \
    "allowable arm-root bending moment; above it the arm is flagged damaged")                   \
  /* metrics */                                                                                    \
  F(metrics_upright_tilt, "metrics.upright_tilt", 30.0, 0.0, 180.0, "deg",                         \
    "orientation class at impact: tilt below this is upright")                                    \
  F(metrics_inverted_tilt, "metrics.inverted_tilt", 120.0, 0.0, 180.0, "deg",                      \
    "orientation class at impact: tilt above this is inverted (between: side)")                   \
  F(metrics_retention_tilt, "metrics.retention_tilt", 30.0, 0.0, 180.0, "deg",                     \
    "stability retained: tilt stays below this from release to first contact")                    \
  F(metrics_settle_band, "metrics.settle_band", 5.0, 0.0, 180.0, "deg",                            \
    "settling time: from release until the tilt stays inside this band until contact")          \
  /* telemetry */                                                                                  \
  F(telemetry_rate, "telemetry.rate", 10.0, 0.1, 10000.0, "Hz",                                    \
    "sample rate of the attitude/stage time series (paper: ~10 Hz)")

/* text keys, listed once: S(name, key, doc). Paths are resolved against the directory of the
 * file that names them (src/config.c; --set: the working directory) and stored absolute, so a
 * campaign's stored config names the same file from anywhere. "" = not set. */
#define DR_SPEC_TEXT_MAX 512
#define DR_SPEC_TEXTS(S)                                                                           \
  S(rig_vehicle, "rig.vehicle", 1, "vehicle file: the frame as a YAML part list (docs/vehicles.md); \"\" = the parametric rig.* quad") \
  S(rig_urdf, "rig.urdf", 1, "the frame from a URDF file (liburdfdom; docs/vehicles.md); \"\" = none") \
  S(rig_urdf_classes, "rig.urdf_classes", 0, "URDF link name patterns to part classes, [pattern=class, ...] (e.g. [tray*=hub, skid*=gear]), tried before the built-in name rules")
#define DR_SPEC_DECL_S(n, k, path, doc) char n[DR_SPEC_TEXT_MAX];

#define DR_SPEC_DECL_F(n, k, d, lo, hi, u, doc) double n;
#define DR_SPEC_DECL_I(n, k, d, lo, hi, u, doc) int n;
#define DR_SPEC_DECL_B(n, k, d, doc) int n;
#define DR_SPEC_DECL_E(n, k, d, ch, doc) int n;
#define DR_SPEC_DECL_V(n, k, d0, d1, d2, lo, hi, u, doc) double n[3];

/* A complete, validated-on-load scenario: every field has the unit of its key. */
typedef struct dr_spec {
  DR_SPEC_FIELDS(DR_SPEC_DECL_F, DR_SPEC_DECL_I, DR_SPEC_DECL_B, DR_SPEC_DECL_E, DR_SPEC_DECL_V)
  DR_SPEC_TEXTS(DR_SPEC_DECL_S)
} dr_spec;

/* Every unit string of the unit column, once, with its SI conversion:
 * U(unit, si_unit, factor, per_gravity): SI value = value x factor, or value x sim.gravity when
 * per_gravity (the g of controller.landing_accel is the scenario's own gravity, so 1 g is the
 * vehicle's weight at rest). factor names DR_DEG of src/mathx.h (expanded in spec.c only). A unit
 * string missing here is a bug: dr_spec_to_si asserts and test_spec_si fails. */
#define DR_SPEC_UNITS(U)                                   \
  U("deg", "rad", DR_DEG, 0)                               \
  U("deg/s", "rad/s", DR_DEG, 0)                           \
  U("deg/s/sqrt(Hz)", "rad/s/sqrt(Hz)", DR_DEG, 0)         \
  U("g", "m/s^2", 1.0, 1)                                  \
  U("-", "-", 1.0, 0)                                      \
  U("s", "s", 1.0, 0)                                      \
  U("m", "m", 1.0, 0)                                      \
  U("kg", "kg", 1.0, 0)                                    \
  U("A", "A", 1.0, 0)                                      \
  U("V", "V", 1.0, 0)                                      \
  U("N", "N", 1.0, 0)                                      \
  U("N m", "N m", 1.0, 0)                                  \
  U("Hz", "Hz", 1.0, 0)                                    \
  U("1/s", "1/s", 1.0, 0)                                  \
  U("1/s^2", "1/s^2", 1.0, 0)                              \
  U("m/s", "m/s", 1.0, 0)                                  \
  U("m/s^2", "m/s^2", 1.0, 0)                              \
  U("m/s^2/sqrt(Hz)", "m/s^2/sqrt(Hz)", 1.0, 0)            \
  U("m^2", "m^2", 1.0, 0)                                  \
  U("kg/m^3", "kg/m^3", 1.0, 0)                            \
  U("rad/s", "rad/s", 1.0, 0)                              \
  U("N/m", "N/m", 1.0, 0)                                  \
  U("N s/m", "N s/m", 1.0, 0)                              \
  U("N s/m^2", "N s/m^2", 1.0, 0)                          \
  U("N m s/rad", "N m s/rad", 1.0, 0)                      \
  U("N/(rad/s)^2", "N/(rad/s)^2", 1.0, 0)                  \
  U("N m/(rad/s)^2", "N m/(rad/s)^2", 1.0, 0)              \
  U("m/rad", "m/rad", 1.0, 0)                              \
  U("m/(rad s)", "m/(rad s)", 1.0, 0)                      \
  U("m s/rad", "m s/rad", 1.0, 0)                          \
  U("1/(N m)^2", "1/(N m)^2", 1.0, 0)                      \
  U("1/m^2", "1/m^2", 1.0, 0)                              \
  U("N s^2/m", "N s^2/m", 1.0, 0)

/* one row of DR_SPEC_UNITS */
typedef struct dr_spec_unit {
  const char *unit;    /* as in the unit column */
  const char *si_unit; /* unit of the dr_spec_si field */
  double factor;       /* SI value = value x factor (per_gravity: x sim.gravity instead) */
  int per_gravity;
} dr_spec_unit;

/* the scenario in SI units: the fields of dr_spec (same names), every F and V field converted
 * by its unit's DR_SPEC_UNITS row (deg -> rad, deg/s -> rad/s, deg/s/sqrt(Hz) ->
 * rad/s/sqrt(Hz), g -> m/s^2; SI units copied bit for bit), I, B and E fields copied. A distinct
 * type: passing a dr_spec (degrees) where a dr_spec_si is read is a compiler diagnostic
 * (-Wincompatible-pointer-types). */
typedef struct dr_spec_si {
  DR_SPEC_FIELDS(DR_SPEC_DECL_F, DR_SPEC_DECL_I, DR_SPEC_DECL_B, DR_SPEC_DECL_E, DR_SPEC_DECL_V)
  DR_SPEC_TEXTS(DR_SPEC_DECL_S)
} dr_spec_si;

/* the row of a unit string; NULL when it is not in DR_SPEC_UNITS */
const dr_spec_unit *dr_spec_unit_find(const char *unit);
/* the SI copy of s (dr_model_build calls it once; s need not be validated) */
void dr_spec_to_si(const dr_spec *s, dr_spec_si *si);

typedef enum { DR_KIND_F, DR_KIND_I, DR_KIND_B, DR_KIND_E, DR_KIND_V, DR_KIND_S } dr_kind; /* S: text (DR_SPEC_TEXTS) */

/* one row of the generated key table */
typedef struct dr_spec_key {
  const char *key;     /* dotted config key */
  dr_kind kind;
  size_t offset;       /* offset of the field in dr_spec */
  double lo, hi;       /* allowed range (F, I, V) */
  const char *choices; /* E: "a|b|c" */
  const char *unit;
  const char *doc;
  int path;            /* S: the text is a file path (resolved by src/config.c) */
} dr_spec_key;

dr_spec dr_default_spec(void);
const dr_spec_key *dr_spec_keys(int *n);
const dr_spec_key *dr_spec_find(const char *key);
/* the same for the first n characters of key */
const dr_spec_key *dr_spec_find_n(const char *key, size_t n);
/* Levenshtein distance of a and b, a swap of neighbours counting as one edit (up to 63
 * characters each; longer: 1000) */
int dr_edit_distance(const char *a, const char *b);
/* the key nearest to a misspelled one (at most 1 edit per 4 characters, 3 at most), or NULL */
const char *dr_spec_nearest_key(const char *key);
/* parse a scalar text value (YAML scalar or --set text) into field k; DR_OK, else
 * DR_BAD_INPUT with a message naming source, key and value in err */
dr_rc dr_spec_set(dr_spec *s, const dr_spec_key *k, const char *text, const char *source, char *err,
                  size_t errlen);
/* set one component of a vector field */
dr_rc dr_spec_set_component(dr_spec *s, const dr_spec_key *k, int comp, const char *text,
                            const char *source, char *err, size_t errlen);
/* read a field as double (V: component comp) for dispersions and reports (S: 0; put ignores S) */
double dr_spec_get(const dr_spec *s, const dr_spec_key *k, int comp);
void dr_spec_put(dr_spec *s, const dr_spec_key *k, int comp, double v);
/* the IMU (src/imu.h) delivers each sample imu.latency after measuring it, from a ring of
 * DR_IMU_BUF samples; dr_spec_validate refuses a spec whose samples in flight do not fit */
#define DR_IMU_BUF 256
/* largest mass ratio between linked stage bodies (frame - x carriage - y carriage + battery) that
 * dr_spec_validate admits (the slider solver's convergence; issue 32) */
#define DR_STAGE_MASS_RATIO 100
/* worst case of samples in flight for latency (s) and rate (Hz): every sample of one latency
 * window plus the one just taken */
double dr_spec_imu_in_flight(double latency, double rate);
/* DR_OK when imu.latency x imu.rate fits DR_IMU_BUF, else DR_BAD_INPUT with a message (no
 * source) in err */
dr_rc dr_spec_check_imu(const dr_spec *s, char *err, size_t errlen);
/* every range and the cross-field checks (e.g. offsets within travel); DR_OK, or
 * DR_BAD_INPUT with the message in err */
dr_rc dr_spec_validate(const dr_spec *s, const char *source, char *err, size_t errlen);
/* the checks a spec that validates must also pass to be run as a trial (a model can still be built
 * from it, e.g. to compute inertias): today the mass ratio of the stage's linked bodies
 * (DR_STAGE_MASS_RATIO). DR_OK, or DR_BAD_INPUT with a message that says why. */
dr_rc dr_spec_check_runnable(const dr_spec *s, const char *source, char *err, size_t errlen);
int dr_spec_equal(const dr_spec *a, const dr_spec *b, const char **first_diff_key);
/* write every key as YAML (key: value  # unit, doc) */
void dr_spec_dump(const dr_spec *s, FILE *f);
/* name of an enum value, or "?" */
const char *dr_spec_choice_name(const dr_spec_key *k, int value, char *buf, size_t buflen);

#ifdef __cplusplus
}
#endif
#endif
