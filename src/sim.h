/* sim.h: the mutable state of one trial and the step function.
 *
 *   dr_model (immutable, shared by threads) + dr_state (one per trial)
 *   dr_step(const dr_model*, dr_state*) advances sim.dt.
 *
 * Precision: Bullet here is single precision, so the physics world is re-centred on the
 * vehicle (state->origin holds the world position of the physics origin, in double) and
 * the ground moves instead. Impacts: while a contact loads or unloads fast (sim.c, want_substeps,
 * thresholds from the contact law), one step is split into sim.contact_substeps sub-steps so
 * that the compliant contact is resolved over many steps and the peak force converges; free
 * flight (no part within three steps of the ground, no carriage near a stop) is integrated in
 * reduced coordinates without Bullet (sim.coast, src/coast.h), or by Bullet with
 * sim.flight_iterations solver iterations; base steps with contact give the slider rows
 * sim.joint_iterations. sim.fine_always: the reference, Bullet with fine sub-steps and full
 * iterations on every step. */
#ifndef DR_SIM_H
#define DR_SIM_H
#include <stdint.h>

#include <droprig/errors.h>

#include "coast.h"
#include "controller.h"
#include "estimator.h"
#include "flight.h"
#include "imu.h"
#include "physics/phys.h"
#include "rig.h"
#include "rng.h"
#include "stage.h"

/* how a run ended (dr_state.status, result field `status`): DR_STATUS_*, droprig/errors.h */

#define DR_MAX_CONTACTS 64
/* sub-steps one loads.force_window may span (checked when the model is built), and room for
 * the sub-steps cut at located touchdowns (sim_policy.c: a part's fast crossing of the surface,
 * a few per part and bounce) */
#define DR_WIN_CAP (DR_WIN_CAP_STEPS + 32)

/* channels of the sliding window (src/loads.h): the part classes, their total, each gear leg,
 * each arm with its motor and prop (N s), and the velocity changes of the system CoM and of
 * the battery (m/s; their window peaks are accelerations) */
enum {
  DR_CH_TOTAL = DR_NCLASS,
  DR_CH_LEG0 = DR_NCLASS + 1,
  DR_CH_ARMSET0 = DR_CH_LEG0 + DR_NARM,
  DR_CH_DV_COM = DR_CH_ARMSET0 + DR_NARM,
  DR_CH_DV_BATTERY,
  DR_CH_PROP0,                     /* each prop disc (N s), for prop strikes that break (rig.prop_fail_force) */
  DR_LOAD_NCH = DR_CH_PROP0 + DR_NARM
};

/* impulses of one physics (sub-)step, for the sliding force window */
typedef struct dr_load_step {
  double h;                        /* s */
  double J[DR_LOAD_NCH][3];        /* N s per class, total, leg, arm set; m/s for the DV channels */
  double M[DR_NARM][3];            /* N m s, arm-root bending impulse-moment per arm */
} dr_load_step;
typedef struct dr_load_window {
  dr_load_step step[DR_WIN_CAP];   /* ring, newest at head - 1 */
  int head, n;
} dr_load_window;

struct dr_state;
typedef struct dr_state {
  dr_phys *phys;
  int phys_borrowed;               /* phys belongs to the caller (dr_state_init_reuse) */
  int joint_x, joint_y;            /* stage sliders */
  double t;                        /* s since release */
  long nstep;                      /* coarse steps done */
  long nsub;                       /* physics steps done (fine sub-steps counted singly) */
  long nfine;                      /* fine sub-steps done */
  double origin[3];                /* m, world position of the physics origin */
  /* kinematics after the last step, world ENU (origin added) */
  double pos[DR_NBODY][3];         /* m, body CoM */
  double quat[DR_NBODY][4];        /* body-to-world */
  double vel[DR_NBODY][3];         /* m/s */
  double omega[DR_NBODY][3];       /* rad/s, world axes */
  double R[9];                     /* frame body-to-world */
  double com[3], com_vel[3];       /* m, m/s, system CoM */
  double roll, pitch, tilt;        /* rad, frame attitude (yaw: dr_state_yaw) */
  double stage_pos[2];             /* m, carriage positions x, y (slider coordinates) */
  double stage_target[2];          /* m, commanded positions */
  double stage_rate[2];            /* m/s, carriage rates along their sliders over the last step */
  double ground_z;                 /* m, world height of the ground (0) */
  /* the device: sensing, estimation, control, stage drive (controller.mode != off) */
  int device;                      /* 1 when the controller drives the stage */
  dr_imu imu;
  dr_estimator est;
  dr_controller ctl;
  dr_stage stage;
  double accel_prev[3];            /* m/s^2, frame acceleration over the last step (world) */
  double est_roll, est_pitch;      /* rad, the estimator's attitude */
  double stage_work;               /* J, mechanical work of the carriage drives (flight) */
  double stage_energy;             /* J, electrical energy of the drives (flight) */
  long stage_missed;               /* microsteps lost to pole slip (flight) */
  int landed;                      /* the firmware detected touchdown (controller.landing_accel) */
  double t_landed;                 /* s, time of the IMU sample that showed it */
  long stage_lost;                 /* microsteps the counter was off when a carriage met an unexpected stop */
  int at_stop[2];                  /* carriage at an end stop after the last step */
  double stage_peak_force;         /* N */
  double stage_max_offset;         /* m */
  /* fixture and metrics */
  int joint_pivot;                 /* hinge of the pivot fixture, -1 = free */
  int pivot_locked;                /* the pivot hinge is held (static torque measurement) */
  double pivot_torque;             /* N m, gravity torque about the hinge, from its reaction (NAN: free) */
  double cda_release;              /* m^2, Cd A along the fall at release */
  double last_out_of_band;         /* s, last time before contact with tilt > metrics.settle_band */
  dr_flight flight;                /* rotors and flight control (flight.*, failure.*; src/flight.h) */
  /* air */
  double gust[3];                  /* m/s, gust velocity (world) */
  dr_rng gust_rng;                 /* the trial's gust stream */
  /* contact and loads */
  int contact_seen;                /* first contact happened */
  double t_first;                  /* s, time of first contact */
  int first_class;                 /* part class of the first contact, DR_NCLASS = none */
  double v_impact[3];              /* m/s, system CoM velocity just before first contact */
  double tilt_impact, roll_impact, pitch_impact; /* rad */
  int in_contact;                  /* last physics step had ground impulse */
  double compression_time;         /* s, first contact until the CoM stops descending; NAN until then */
  double J_class[DR_NCLASS][3];    /* N s, summed impulse per part class */
  double J_total[3];               /* N s */
  dr_load_window win;              /* the last loads.force_window of impulses, for sliding peaks */
  double peak_force[DR_LOAD_NCH];  /* N per channel (DV channels: m/s^2) */
  double J_chan[DR_LOAD_NCH][3];   /* N s, summed impulse per channel in loads.impact_window */
  double vel_load[2][3];           /* m/s, system CoM and battery velocity after the last step (loads) */
  /* landing gear legs (gear.model compliant, src/loads.h) */
  dr_phys_part_law gear_law[DR_NARM]; /* each leg's law as given to the physics */
  int gear_broken;                 /* bit i: leg i broke */
  int gear_failed;                 /* legs broken */
  double gear_fail_time;           /* s since release, first break (NaN: none) */
  int gear_bottomed;               /* bit i: leg i reached its hard stop */
  double gear_max_stroke;          /* m, largest leg compression */
  dr_phys_part_law prop_law[DR_NARM]; /* each prop disc's law as given to the physics (rigid; broken) */
  int prop_broken;                 /* bit i: prop i broke */
  int prop_failed;                 /* props broken */
  double prop_fail_time;           /* s since release, first break (NaN: none) */
  double peak_moment[DR_NARM];     /* N m */
  double rest_Jz, rest_T;          /* N s, s: vertical impulse and time of the current rest streak */
  double rest_since;               /* s, start of the current rest streak (-1: moving) */
  int rested;                      /* the vehicle came to rest (the run ended there) */
  double max_tilt, max_roll, max_pitch; /* rad, before first contact */
  double max_penetration;          /* m */
  /* energy audit after first contact (nothing may create mechanical energy) */
  int audit_on;                    /* the audit has its first state (the one the first contact's step started from) */
  double energy_contact;           /* J, mechanical energy just before first contact */
  double energy_max_after;         /* J, largest mechanical energy from the instant of first contact on */
  double drive_work_after;         /* J, positive work of the carriage drives after first contact */
  double energy_gain_max;          /* J, largest rise of (mechanical + spring energy - drive work) over any interval after first contact */
  double energy_g_min;             /* J, running minimum of that audit quantity */
  int warn_nan, warn_penetration;
  int warn_contact_overflow;       /* physics steps with more ground contacts than DR_MAX_CONTACTS (the rest dropped) */
  int done;                        /* the run has ended */
  int status;                      /* DR_STATUS_* */
  double step_J[DR_NCLASS + 1][3]; /* N s, impulse per class in the last physics step (last = total) */
  void (*on_substep)(void *user, const struct dr_model *m, const struct dr_state *s, double h);
  void *substep_user;              /* observer hook for contact histories (NULL = none) */
  /* event-driven stepping (sim.c, want_substeps) */
  double ground_force;             /* N, vertical ground force over the last physics step */
  double force_decided;            /* N, ground_force when the last step was scheduled */
  int iterations;                  /* solver iterations set in the physics world */
  int joint_iterations;            /* solver iterations of the joint rows (0: the world's) */
  dr_phys_body_def *bare_defs;     /* during dr_state_init only: receives the body definitions (bench) */
  /* flight in reduced coordinates (sim.coast, src/coast.h): Bullet is not stepped meanwhile */
  int coasting;                    /* the last step coasted */
  double box_c[DR_NBODY][3], box_h[DR_NBODY][3]; /* m, each body's bounding box in its frame (centre, half extents) */
  long ncoast;                     /* steps coasted */
  double coast_since;              /* s, time the current coasting began */
  dr_coast coast;
  double coast_F[DR_NBODY][3];     /* N, external forces gathered for the coasting step (gravity excluded) */
  double coast_T[DR_NBODY][3];     /* N m, external torques about the bodies' CoMs */
  double drive_target[2];          /* m/s, slider motor targets as last set */
  double drive_fmax[2];            /* N, slider motor force limits as last set */
  int n_contacts;                  /* contacts after the last physics step */
  dr_phys_contact contacts[DR_MAX_CONTACTS];
} dr_state;

/* seed and index select the trial's random streams (gusts, sensor noise) */
int dr_state_init(const dr_model *m, dr_state *s, uint64_t seed, uint64_t index, char *err, size_t errlen);
/* as dr_state_init; pivot_locked holds the pivot fixture's hinge still */
int dr_state_init_ex(const dr_model *m, dr_state *s, uint64_t seed, uint64_t index, int pivot_locked,
                     char *err, size_t errlen);
/* as dr_state_init, in the caller's world (dr_phys_create'd once, e.g. per thread), which
 * dr_phys_reset empties and sets up for this trial: bit-identical to a new world, without
 * building one per trial. dr_state_free leaves the world to its owner. */
int dr_state_init_reuse(const dr_model *m, dr_state *s, uint64_t seed, uint64_t index, dr_phys *world, char *err,
                        size_t errlen);
void dr_state_free(dr_state *s);
/* apply an external force (N, at body b's CoM) and torque (N m), world, for the next physics step */
void dr_state_apply_force(dr_state *s, int b, const double F[3], const double T[3]);
/* advance one sim.dt; returns 1 when the run has ended (s->done), else 0 */
int dr_step(const dr_model *m, dr_state *s);
/* rad, the frame's yaw (Z-Y-X), from s->R */
double dr_state_yaw(const dr_state *s);
/* height of the vehicle's lowest point above the ground (m), from the part geometry */
double dr_state_clearance(const dr_model *m, const dr_state *s);
/* total angular momentum about the system CoM (world axes) */
void dr_state_angular_momentum(const dr_model *m, const dr_state *s, double L[3]);
/* J, mechanical energy of all bodies: kinetic (translation + rotation) + gravity potential
 * (world z, ground at 0); the contact springs' stored energy is not included */
double dr_state_energy(const dr_model *m, const dr_state *s);
/* droprig bench's reference: the trial's bodies at release (frame compound, both carriages on
 * plain Bullet sliders), the ground plane, fixed sim.dt steps for t_total seconds on bare Bullet
 * (dr_phys_bench_bare: no drag, drive, contact law); returns the stepping's thread CPU time (s), -1 on error */
double dr_state_bench_bare(const dr_model *m, double t_total, char *err, size_t errlen);
/* droprig bench (src/sim_bench.c): seconds (wall) to replay the physics step lengths h[0..n) of
 * a recorded trial on the rig's bare world (same bodies, joints and ground, dr_phys_step only;
 * drive: also hold both stage sliders with their motors, as every droprig step does); -1 on error */
double dr_state_bench_replay(const dr_model *m, const double *h, int n, int drive, char *err, size_t errlen);
/* one trial stepped with Bullet's own time measured inside it: *total and *bullet (s, wall),
 * *steps physics steps, *coasted of them by the reduced flight integrator (no Bullet step),
 * *locked of the Bullet steps with the stage locked (sim.stage_lock; redone steps not counted);
 * 0, or -1 with err */
int dr_state_bench_in_trial(const dr_model *m, double *total, double *bullet, long *steps, long *coasted, long *locked,
                            char *err, size_t errlen);
/* one trial with the solver's convergence diagnostic on (phys.h dr_phys_set_diagnostics):
 * counts[locked][kind][bin] and steps[locked] as dr_phys_convergence gives them; 0, or -1 with err */
int dr_state_bench_convergence(const dr_model *m, long counts[2][3][DR_PHYS_CONV_BINS], long steps[2], char *err,
                               size_t errlen);
/* time at which the run ends, given the state so far */
double dr_state_end_time(const dr_model *m, const dr_state *s);

#endif
