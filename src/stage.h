/* stage.h: the two-axis CoM stage drive, one stepper + rack-and-pinion per axis.
 *
 * Per axis a NEMA-14 (stage.steps_per_rev full steps) on an A4988 (stage.microsteps)
 * turns a pinion of radius stage.pinion_radius: k = steps_per_rev microsteps /
 * (2 pi r) microsteps per metre (84.9 per mm with the defaults).
 *
 * Step scheduler: each update re-plans the time-optimal profile from the current
 * (position, rate) to the goal at rest, |accel| <= stage.max_accel and
 * |rate| <= stage.max_step_rate, and follows it exactly for h; pulses are issued
 * whenever the profile crosses a whole microstep. The goal is the target rounded to
 * whole microsteps and clamped to +-floor(travel k) (software limits, counter frame);
 * the limit switches at the ends also stop pulses that would take the field beyond
 * +-floor(travel k) (the carriage frame, which differs from the counter after
 * slips or without homing).
 *
 * Two positions per axis: the counter (pulses issued, what the controller believes)
 * and the field (where the magnetic field holds the rotor, in the carriage frame;
 * 0 = centre). They start apart without homing and drift apart by pole slips: when
 * the load lags the field by more than 2 full steps the rotor falls back 4 full steps
 * (one electrical cycle) toward the load and those microsteps are lost to the counter.
 *
 * Energy (paper eq. 24): E = sum V I t per axis, I = stage.current_move while the
 * profile is active, stage.current_hold otherwise; an unpowered stage (controller.mode
 * off) neither steps nor draws current. */
#ifndef DR_STAGE_H
#define DR_STAGE_H
#include "spec.h"

typedef struct dr_stage_axis {
  long counter;    /* microsteps, pulses issued (the controller's belief), 0 = centre */
  long field;      /* microsteps, field (rotor) position in the carriage frame, 0 = centre */
  double rotor;    /* m, field position after the last update (= field / k) */
  double sched;    /* microsteps, continuous profile position (counter frame) */
  double rate;     /* microsteps/s, profile rate at the end of the last update (signed) */
  long goal;       /* microsteps, scheduler goal (counter frame, within the software limits) */
  long missed;     /* microsteps slipped, sum of |jumps| (unknown to the counter); the net
                      drift is counter - field (plus any start offset without homing) */
  int slips;       /* pole-slip events */
  double energy;   /* J, supply energy drawn by this axis */
  double t_moving; /* s, total time the profile was active */
  int moving;      /* 1 when the profile was active during the last update */
} dr_stage_axis;

typedef struct dr_stage {
  dr_stage_axis axis[2]; /* [0] body x carriage, [1] body y carriage */
  int powered;           /* 1 = driver enabled; init: controller.mode != off (the caller may
                            set 1 for open-loop drives) */
} dr_stage;

/* si: the model's SI spec (dr_model.si, src/spec.h): angles in rad, rates in rad/s */
/* microsteps per metre of carriage travel */
double dr_stage_usteps_per_m(const dr_spec_si *si);
/* software/end-stop limit in whole microsteps: floor(travel k) */
long dr_stage_travel_usteps(const dr_spec_si *si);
/* analytic time (s) of a rest-to-rest move of distance_m (m, any sign) under the
 * acceleration and rate limits (trapezoid, or triangle for short moves); the distance
 * is rounded to whole microsteps as the scheduler does */
double dr_stage_move_time(const dr_spec_si *si, double distance_m);

/* start_pos: m, actual carriage positions. homing true: counter = field = start_pos
 * quantised (the caller homes: counter 0 = centre, carriage placed at centre); homing
 * false: counter 0 wherever the carriage is (field = start_pos quantised) */
void dr_stage_init(dr_stage *s, const dr_spec_si *si, const double start_pos[2]);

/* advance the drive by h (s), before the physics step of h.
 *   target:    m, commanded carriage positions (counter frame)
 *   actual:    m, measured carriage positions now (slider coordinates)
 *   rotor_pos: out, m, rotor position now: the continuous profile in the field frame (after
 *              any pole slip), within a microstep of the field
 *   rotor_vel: out, m/s, the profile's mean velocity over the coming h (the rotor follows the
 *              profile between pulses; the pulses issued stay whole microsteps)
 * The caller drives each slider with velocity rotor_vel + stage.hold_gain (rotor_pos -
 * actual) and max force stage.force_limit; then a carriage that keeps up ends the step
 * on the new field position. No allocation. */
void dr_stage_update(dr_stage *s, const dr_spec_si *si, double h, const double target[2],
                     const double actual[2], double rotor_pos[2], double rotor_vel[2]);

/* J, energy of both axes so far */
double dr_stage_energy(const dr_stage *s);

#endif
