/* controller.h: the stage controller (paper sections 2-3 and 6.4), run at controller.rate.
 *
 * Pipeline per update: estimated roll/pitch -> first-order low-pass (controller.lpf) ->
 * Schmitt centre latch on the filtered tilt (held at centre from below
 * controller.latch_in until above controller.latch_out; tilt = |roll| in roll_only,
 * acos(cos roll cos pitch) in roll_pitch; starts latched) -> law -> mode -> target.
 *   map (eq. 3): offset = travel clamp(angle / theta_max, -1, 1).
 *   pid (6.4):   u = kp angle + ki integral(angle) + kd rate (bias-corrected gyro rate of
 *                the same axis), saturated at +-travel (integration paused while it would
 *                push further into saturation; integral reset while latched), then a
 *                first-order output low-pass (controller.out_lpf).
 * Modes: off and center command the centre (off also leaves the stage unpowered, see
 * stage.h); roll_only: y follows roll, x centre; roll_pitch: both.
 *
 * Signs (FLU body, ENU world; the stage hangs below the centre of support: a pivot, or
 * drag's centre of pressure): target_y = +K roll, target_x = -K pitch. See controller.c.
 * Angles are the estimator's Z-Y-X roll and pitch. */
#ifndef DR_CONTROLLER_H
#define DR_CONTROLLER_H
#include "spec.h"

typedef struct dr_controller {
  long n_updates;   /* commands produced */
  double t_next;    /* s, time of the next update (multiples of 1/controller.rate) */
  double t_last;    /* s, nominal instant (a multiple of 1/controller.rate) of the last update */
  int started;      /* the angle filters hold a value */
  double roll_f;    /* rad, low-passed roll */
  double pitch_f;   /* rad, low-passed pitch */
  double tilt_f;    /* rad, tilt seen by the latch */
  int latched;      /* 1 while the centre latch holds the stage at centre */
  double integ[2];  /* rad s, PID angle integrals: [0] roll, [1] pitch */
  double out_f[2];  /* m, PID output low-pass state: [0] x, [1] y */
  double cmd[2];    /* m, last command: [0] body x carriage, [1] body y carriage */
} dr_controller;

/* si: the model's SI spec (dr_model.si, src/spec.h): angles in rad, rates in rad/s */
void dr_controller_init(dr_controller *c, const dr_spec_si *si);
/* call every physics step at time t (s) with the estimated roll, pitch (rad) and the
 * bias-corrected body rates (rad/s). Writes the current command to target (m: [0] body x
 * carriage, [1] body y carriage) on every call; returns 1 when a new command was
 * computed (at controller.rate, first at t = 0), else 0 (target = the last command). */
int dr_controller_update(dr_controller *c, const dr_spec_si *si, double t, double roll, double pitch,
                         const double rates_body[3], double target[2]);

#endif
