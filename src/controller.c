/* controller.c: filter, centre latch, map/PID law and modes of the stage controller.
 *
 * Sign derivation (FLU body: x forward, y left, z up; ENU world). The stage hangs below
 * the support point S (pivot or drag's centre of pressure), which carries the support
 * force F = (0, 0, F), F > 0, in body axes near level (~ weight on a pivot, ~ drag near
 * terminal speed). With r = S - CoM = (rx, ry, h), h > 0: tau = r x F = (ry F, -rx F, 0).
 * Moving the battery (m_s of M) by +d along body y moves the CoM by (m_s/M) d toward +y,
 * so ry = -(m_s/M) d and tau_x = -(m_s/M) d F < 0. Roll phi > 0 lifts the left (+y)
 * side and a negative tau_x rolls it back down: move toward the raised side,
 * target_y = +K phi. Moving +d along x gives rx = -(m_s/M) d, tau_y = +(m_s/M) d F > 0,
 * nose further down; pitch theta > 0 is nose down, so target_x = -K theta. (The
 * paper's tau_phi = m_s g y_s is written in its own axes; not used here.) */
#include "controller.h"

#include "dr_assert.h"
#include <math.h>
#include <string.h>

#include "mathx.h"

static double clampd(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* first-order low-pass gain for cutoff f (Hz) over dt (s), exact for a held input */
static double lpf_alpha(double f, double dt) { return 1.0 - exp(-2.0 * DR_PI * f * dt); }

void dr_controller_init(dr_controller *c, const dr_spec_si *si) {
  DR_ASSERT(c && si && si->controller_rate > 0.0);
  (void)si; /* only checked */
  memset(c, 0, sizeof *c);
  c->latched = 1; /* start at centre until the tilt clearly asks for correction */
  c->t_next = 0.0;
  c->t_last = 0.0;
}

/* PID on one channel; e: rad, rate: rad/s; returns the saturated output (m) */
static double pid_channel(const dr_spec_si *si, double *integ, double e, double rate, double dt) {
  double tr = si->stage_travel;
  double i_new = *integ + e * dt;
  double u = si->controller_kp * e + si->controller_ki * i_new + si->controller_kd * rate;
  /* anti-windup: do not integrate further into saturation */
  if (fabs(u) > tr && e * u > 0.0) {
    u = si->controller_kp * e + si->controller_ki * *integ + si->controller_kd * rate;
  } else {
    *integ = i_new;
  }
  return clampd(u, -tr, tr);
}

int dr_controller_update(dr_controller *c, const dr_spec_si *si, double t, double roll, double pitch,
                         const double rates_body[3], double target[2]) {
  DR_ASSERT(c && si && rates_body && target);
  DR_ASSERT(isfinite(roll) && isfinite(pitch));
  double period = 1.0 / si->controller_rate;
  double tol = 1e-6 * period;
  if (t < c->t_next - tol) {
    target[0] = c->cmd[0];
    target[1] = c->cmd[1];
    return 0;
  }
  /* a fixed-rate loop: the filters and the integral advance by the nominal instants elapsed
     (one period unless physics steps longer than a period skipped some), not by the physics
     step's grid; the update runs at the first call at or after its instant */
  double tn = floor(t * si->controller_rate + 1e-6) * period; /* s, the latest nominal instant */
  double dt = c->n_updates > 0 ? tn - c->t_last : period;
  if (dt <= 0.0) dt = period;
  c->t_last = tn;
  c->n_updates++;
  c->t_next = tn + period;

  /* low-pass the angles; the first update starts the filter on the input (no start-up lag) */
  if (!c->started) {
    c->roll_f = roll;
    c->pitch_f = pitch;
    c->started = 1;
  } else {
    double a = lpf_alpha(si->controller_lpf, dt);
    c->roll_f += a * (roll - c->roll_f);
    c->pitch_f += a * (pitch - c->pitch_f);
  }

  int mode = si->controller_mode;
  int use_roll = mode == DR_MODE_ROLL_ONLY || mode == DR_MODE_ROLL_PITCH;
  int use_pitch = mode == DR_MODE_ROLL_PITCH;
  double cr = cos(c->roll_f), cp = cos(c->pitch_f);
  c->tilt_f = use_pitch ? acos(clampd(cr * cp, -1.0, 1.0)) : fabs(c->roll_f);
  /* Schmitt latch: the gap between latch_in and latch_out stops chatter around level */
  if (c->latched && c->tilt_f > si->controller_latch_out) c->latched = 0;
  else if (!c->latched && c->tilt_f < si->controller_latch_in) c->latched = 1;
  int track = use_roll && !c->latched;

  double tr = si->stage_travel;
  double ux = 0.0, uy = 0.0; /* m, raw law output before the mode */
  if (si->controller_law == DR_LAW_MAP) {
    double th = si->controller_theta_max;
    if (track) {
      uy = tr * clampd(c->roll_f / th, -1.0, 1.0);
      if (use_pitch) ux = -tr * clampd(c->pitch_f / th, -1.0, 1.0);
    }
    c->out_f[0] = ux;
    c->out_f[1] = uy;
  } else {
    DR_ASSERT(si->controller_law == DR_LAW_PID);
    if (track) {
      uy = pid_channel(si, &c->integ[0], c->roll_f, rates_body[0], dt);
      if (use_pitch) ux = -pid_channel(si, &c->integ[1], c->pitch_f, rates_body[1], dt);
      else c->integ[1] = 0.0;
    } else {
      c->integ[0] = c->integ[1] = 0.0; /* nothing to integrate while held at centre */
    }
    /* output low-pass: smooth steps for the stage, stays within +-travel (convex mix) */
    double a = lpf_alpha(si->controller_out_lpf, dt);
    c->out_f[0] += a * (ux - c->out_f[0]);
    c->out_f[1] += a * (uy - c->out_f[1]);
    ux = c->out_f[0];
    uy = c->out_f[1];
  }
  if (mode == DR_MODE_OFF || mode == DR_MODE_CENTER) ux = uy = 0.0;
  c->cmd[0] = clampd(ux, -tr, tr);
  c->cmd[1] = clampd(uy, -tr, tr);
  target[0] = c->cmd[0];
  target[1] = c->cmd[1];
  return 1;
}
