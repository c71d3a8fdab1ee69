/* droprig/trial.h: one drop, from model to result, and the result's field list.
 *
 * Public header (C11, standard headers only). A trial is a pure function of (model, campaign
 * seed, trial index): its random streams come from (seed, index), so any trial replays alone
 * and bit for bit, and the thread that runs it never changes a bit. Usage:
 *   dr_result r;  dr_trial_run(&model, seed, index, &r, NULL, err, sizeof err);
 *   dr_result_write_json(&r, stdout, NULL);
 *
 * The result: DR_RESULT_FIELDS drives the dr_result struct, the JSON of `droprig trial --json`
 * (dotted paths nest: "loads.hub.impulse" -> {"loads": {"hub": {"impulse": ...}}}), the
 * HDF5 /trials columns (dots become underscores) and the report's table columns.
 * Kinds: D double, I int, N enum int printed as a name (names table), A double array.
 * D(name, path, unit, doc)  I(name, path, unit, doc)  N(name, path, names, count, doc)
 * A(name, path, count, unit, doc) */
#ifndef DROPRIG_TRIAL_H
#define DROPRIG_TRIAL_H
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "errors.h"
#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { DR_ORIENT_NONE = 0, DR_ORIENT_UPRIGHT = 1, DR_ORIENT_SIDE = 2, DR_ORIENT_INVERTED = 3 };
extern const char *const dr_status_names[4];
extern const char *const dr_orient_names[4];
extern const char *const dr_contact_part_names[DR_NCLASS + 1]; /* classes, then "none" */

#define DR_RESULT_FIELDS(D, I, N, A)                                                                \
  N(status, "status", dr_status_names, 4, "ok, nan (numerical blow-up), no_contact, error")         \
  D(fall_time, "fall_time", "s", "release to first contact")                                        \
  D(impact_speed, "impact_speed", "m/s", "speed of the system CoM just before first contact")       \
  D(tilt_at_impact, "tilt_at_impact", "deg", "angle between body z and world z at first contact")   \
  D(max_tilt, "max_tilt", "deg", "largest tilt from release to first contact")                      \
  D(max_roll, "max_roll", "deg", "largest |roll| from release to first contact")                    \
  D(max_pitch, "max_pitch", "deg", "largest |pitch| from release to first contact")                 \
  D(final_tilt, "final_tilt", "deg", "tilt at rest (NaN: did not rest, see rested; ground.enabled=false: at the end)")   \
  D(final_tilt_end, "final_tilt_end", "deg", "tilt when the run ended, at rest or not")              \
  I(rested, "rested", "-", "1 if the vehicle came to rest (sim.rest_*) before sim.after_contact")     \
  I(tipped_over, "tipped_over", "-",                                                                 \
    "1: upright at first contact, tilt above metrics.upright_tilt at rest; 0: not; -1: did not rest") \
  N(first_contact_part, "first_contact_part", dr_contact_part_names, DR_NCLASS + 1,                 \
    "part class that touched the ground first")                                                     \
  N(orientation_at_impact, "orientation_at_impact", dr_orient_names, 4,                             \
    "upright / side / inverted at first contact (metrics.upright_tilt, metrics.inverted_tilt)")    \
  I(retained, "retained", "-",                                                                      \
    "1 if the tilt stayed below metrics.retention_tilt from release to first contact")            \
  D(settling_time, "settling_time", "s",                                                            \
    "release until the tilt stays inside metrics.settle_band until contact (NaN: never)")         \
  D(stage_energy, "stage.energy", "J", "electrical energy of both axes in flight, eq. 24 (sum V I t)")        \
  D(stage_work, "stage.work", "J", "mechanical work of the carriage drives in flight (sum |F dx|)")         \
  D(stage_peak_force, "stage.peak_force", "N", "largest carriage drive force in flight (end stops excluded)")                     \
  I(stage_missed_steps, "stage.missed_steps", "-", "microsteps lost to pole slip in flight (force limit)")   \
  I(landing_detected, "landing_detected", "-", "1 if the firmware saw touchdown (controller.landing_accel)") \
  D(landing_time, "landing_time", "s", "release to the IMU sample that showed touchdown (NaN: none)") \
  I(stage_lost_steps, "stage.lost_steps", "-",                                                      \
    "microsteps the counter was off when a carriage met an end stop it did not expect (whole run)") \
  D(stage_max_offset, "stage.max_offset", "m", "largest carriage offset from centre in flight, either axis")  \
  D(pivot_torque, "pivot_torque", "N m",                                                            \
    "pivot fixture: static gravity torque about the hinge (hinge held 0.3 s, minus its reaction)") \
  D(aero_cda, "aero_cda", "m^2", "Cd x A of the vehicle at release, along the fall")                \
  D(total_mass, "total_mass", "kg", "mass of all bodies")                                           \
  A(com, "com", 3, "m", "system CoM relative to the hub centre, body axes, stage centred")          \
  A(inertia, "inertia", 9, "kg m^2", "system inertia about its CoM, body axes, stage centred")      \
  DR_PART_CLASSES(DR_RES_CLASS_LOADS_, D)                                                            \
  A(loads_arm_root_moment_max, "loads.arm_root_moment_max", 4, "N m",                               \
    "peak bending moment at each arm root from contacts on that arm, its motor and its prop")               \
  I(loads_arms_damaged, "loads.arms_damaged", "-", "arms over loads.allowable_arm_moment")          \
  D(loads_gear_share, "loads.gear_share", "-", "gear impulse / sum of the class impulses")          \
  A(loads_total_impulse, "loads.total_impulse", 3, "N s", "summed ground impulse on the vehicle over the whole run")   \
  D(loads_peak_total_force, "loads.peak_total_force", "N", "peak of the total ground force")        \
  A(loads_gear_leg_impulse, "loads.gear_leg.impulse", 4, "N s", "ground impulse on each landing-gear leg in loads.impact_window") \
  A(loads_gear_leg_peak_force, "loads.gear_leg.peak_force", 4, "N", "peak force on each landing-gear leg (loads.force_window)") \
  A(loads_per_arm_peak_force, "loads.per_arm.peak_force", 4, "N",                                  \
    "peak force on each arm with its motor and prop (loads.force_window; loads.arm.peak_force: the four arms alone)") \
  D(compression_time, "compression_time", "s", "first contact until the system CoM stops descending") \
  D(rest_force, "rest_force", "N", "mean vertical ground force while at rest (sim.rest_time; NaN: no rest)") \
  D(sim_time, "sim_time", "s", "simulated time")                                                    \
  I(steps, "steps", "-", "physics steps taken (fine sub-steps counted singly)")                     \
  I(fine_steps, "fine_steps", "-", "of which fine sub-steps near the ground")                       \
  I(warn_nan, "warnings.nan", "-", "non-finite state detected (the run stops)")                     \
  I(warn_penetration, "warnings.penetration", "-", "steps with a contact deeper than 5 cm")         \
  I(warn_contact_overflow, "warnings.contact_overflow", "-",                                        \
    "physics steps with more ground contacts than DR_MAX_CONTACTS (64, sim.h); the rest were dropped") \
  D(max_penetration, "max_penetration", "m", "deepest contact penetration")                         \
  D(energy_at_contact, "energy_at_contact", "J",                                                    \
    "mechanical energy of all bodies (kinetic + potential, ground at 0) just before first contact")  \
  D(energy_max_after_contact, "energy_max_after_contact", "J",                                      \
    "largest mechanical energy of all bodies after first contact")                                 \
  D(stage_work_after_contact, "stage.work_after_contact", "J",                                      \
    "positive work of the carriage drives after first contact (the only source allowed to add energy)") \
  D(energy_gain_max, "energy_gain_max", "J",                                                        \
    "largest rise of mechanical + contact/stop spring energy - drive work over any interval after first contact (0 = nothing created)") \
  I(gear_failed, "gear_failed", "-", "landing-gear legs that broke (gear.model compliant, gear.fail_force)") \
  I(gear_failed_legs, "gear_failed_legs", "-", "bit mask of the broken legs (1 = leg 0 front-left, 2 = 1 rear-left, 4 = 2, 8 = 3)") \
  D(gear_fail_time, "gear_fail_time", "s", "release to the first leg break (NaN: none)")          \
  I(gear_bottomed, "gear_bottomed", "-", "legs that reached their hard stop (gear.stroke; compliant)") \
  D(gear_max_stroke, "gear_max_stroke", "m", "largest leg compression (compliant; 0: rigid)")      \
  D(peak_accel_g, "peak_accel_g", "g",                                                              \
    "largest system CoM acceleration over any loads.force_window in loads.impact_window (velocity change / width / sim.gravity)") \
  D(peak_accel_g_battery, "peak_accel_g_battery", "g", "the same for the battery's centre (what the cells and a flight controller feel)") \
  D(flight_recovery_time, "flight.recovery_time", "s",                                             \
    "failure.time until the tilt stays below flight.recovery_tilt until contact or the end (0: never above; NaN: not recovered, or no flight)") \
  D(flight_max_tilt_after_failure, "flight.max_tilt_after_failure", "deg", "largest tilt from failure.time to first contact or the end") \
  D(flight_rotor_energy, "flight.rotor_energy", "J",                                               \
    "rotor electrical energy from failure.time to first contact or the end: sum Q w dt / flight.motor_efficiency") \
  D(flight_stage_energy, "flight.stage_energy", "J", "stage drive energy (eq. 24, sum V I t) over the same time") \
  D(flight_time_after_failure, "flight.time_after_failure", "s", "time over which the flight.* energies are counted") \
  I(prop_failed, "prop_failed", "-", "prop discs that broke (rig.prop_fail_force)")                 \
  I(prop_failed_props, "prop_failed_props", "-", "bit mask of the broken props (1 = prop 0, 2 = 1, 4 = 2, 8 = 3)") \
  D(prop_fail_time, "prop_fail_time", "s", "release to the first prop break (NaN: none)")

/* per part class (rig.h's list): loads.<name>.impulse and loads.<name>.peak_force */
#define DR_RES_CLASS_LOADS_(D, ID, nm, drag, r, g, b, label)                                        \
  D(loads_##nm##_impulse, "loads." #nm ".impulse", "N s", "ground impulse on the " label " in loads.impact_window") \
  D(loads_##nm##_peak_force, "loads." #nm ".peak_force", "N", "peak force on the " label " (loads.force_window)")

#define DR_RES_DECL_D(n, p, u, doc) double n;
#define DR_RES_DECL_I(n, p, u, doc) int n;
#define DR_RES_DECL_N(n, p, names, cnt, doc) int n;
#define DR_RES_DECL_A(n, p, cnt, u, doc) double n[cnt];
typedef struct dr_result {
  DR_RESULT_FIELDS(DR_RES_DECL_D, DR_RES_DECL_I, DR_RES_DECL_N, DR_RES_DECL_A)
} dr_result;

typedef enum { DR_RES_D, DR_RES_I, DR_RES_N, DR_RES_A } dr_res_kind;
typedef struct dr_result_field {
  const char *path;              /* dotted JSON path */
  dr_res_kind kind;
  int count;                     /* array length (A), 1 otherwise */
  size_t offset;                 /* in dr_result */
  const char *const *names;      /* N: value names */
  int nnames;
  const char *unit;
  const char *doc;
} dr_result_field;

const dr_result_field *dr_result_fields(int *n);
void dr_result_init(dr_result *r);
/* value of field f, component c, as double (N and I as their integer value) */
double dr_result_get(const dr_result *r, const dr_result_field *f, int c);
void dr_result_set(dr_result *r, const dr_result_field *f, int c, double v);
/* one JSON object (nested by path); extra fields from a caller can be added through `extra`
 * (already formatted `"key": value` pairs, comma separated, or NULL) */
void dr_result_write_json(const dr_result *r, FILE *f, const char *extra_json);

/* the mutable state of one running trial (src/sim.h, internal): an observer gets it to look
 * at, a program that includes only the public headers passes it on untouched */
typedef struct dr_state dr_state;
/* the physics world a workspace keeps (src/physics/phys.h, internal) */
typedef struct dr_phys dr_phys;

/* optional hooks a running trial calls (NULL members are skipped; obs NULL: none) */
typedef struct dr_observer {
  void *user;
  /* called once after initialisation (t = 0) and after every sim.dt */
  void (*on_step)(void *user, const dr_model *m, const dr_state *s);
  /* optional: called after every physics (sub-)step of length h, for contact histories */
  void (*on_substep)(void *user, const dr_model *m, const dr_state *s, double h);
} dr_observer;

/* runs the trial to its end; returns DR_OK, or DR_FAIL with err for set-up failures (the
 * physics world could not be created: bad input was refused by dr_spec_validate and
 * dr_model_build). Numerical trouble is not an error: it ends the run with result->status =
 * nan (DR_STATUS_*, data, not a dr_rc). */
dr_rc dr_trial_run(const dr_model *m, uint64_t seed, uint64_t index, dr_result *r,
                   const dr_observer *obs, char *err, size_t errlen);

/* what one thread keeps from trial to trial: the physics world, built by its first trial and
 * reset for each next one (dr_state_init_reuse; results bit-identical to a new world's). A
 * workspace is one thread's: never shared by trials that run at the same time. */
typedef struct dr_workspace {
  dr_phys *phys; /* NULL until the first trial */
} dr_workspace;
/* as dr_trial_run, in ws's world (ws NULL: a new world, as dr_trial_run) */
dr_rc dr_trial_run_ws(const dr_model *m, uint64_t seed, uint64_t index, dr_result *r, const dr_observer *obs,
                      dr_workspace *ws, char *err, size_t errlen);
/* frees what ws holds (ws itself is the caller's) */
void dr_workspace_free(dr_workspace *ws);

#ifdef __cplusplus
}
#endif
#endif
