/* stage.c: stepper + rack drive of the CoM stage (scheduler, end stops, pole slip, energy). */
#include "stage.h"

#include "dr_assert.h"
#include <math.h>
#include <string.h>

#include "mathx.h"

double dr_stage_usteps_per_m(const dr_spec_si *si) {
  DR_ASSERT(si && si->stage_pinion_radius > 0.0);
  return (double)si->stage_steps_per_rev * (double)si->stage_microsteps /
         (2.0 * DR_PI * si->stage_pinion_radius);
}

long dr_stage_travel_usteps(const dr_spec_si *si) {
  /* the small epsilon keeps an exact multiple from losing a step to rounding */
  return (long)floor(si->stage_travel * dr_stage_usteps_per_m(si) + 1e-9);
}

double dr_stage_move_time(const dr_spec_si *si, double distance_m) {
  double k = dr_stage_usteps_per_m(si);
  double n = fabs(round(distance_m * k));    /* microsteps */
  double amax = si->stage_max_accel * k;      /* microsteps/s^2 */
  double vmax = si->stage_max_step_rate;      /* microsteps/s */
  if (n <= 0.0) return 0.0;
  if (n >= vmax * vmax / amax) return n / vmax + vmax / amax; /* reaches the rate limit */
  return 2.0 * sqrt(n / amax);                                /* triangle */
}

/* Follow the time-optimal profile from (*x, *v) to (goal, 0) for h, with |a| <= amax and
 * |v| <= vmax (units: microsteps, s). Re-planning from the exact state every call keeps
 * the rate continuous, so a target change never breaks the acceleration limit. Returns
 * the time (s) within h during which the profile was active. */
static double profile_follow(double *x, double *v, double goal, double amax, double vmax,
                             double h) {
  double d = goal - *x;
  if (d == 0.0 && *v == 0.0) return 0.0;
  double sd = *v * fabs(*v) / (2.0 * amax); /* signed stopping distance at full braking */
  double e = d - sd;
  double sg = e > 0.0 ? 1.0 : (e < 0.0 ? -1.0 : (*v >= 0.0 ? 1.0 : -1.0));
  /* in the flipped frame the goal lies ahead (dp >= v0 |v0| / 2a): accelerate, cruise, brake */
  double dp = sg * d, v0 = sg * *v;
  double vpk = sqrt(fmax(0.0, amax * dp + 0.5 * v0 * v0));
  int capped = vpk > vmax;
  if (capped) vpk = vmax;
  double a1 = vpk >= v0 ? amax : -amax;
  double t1 = fabs(vpk - v0) / amax;
  double t3 = vpk / amax;
  double tc = 0.0;
  if (capped) {
    double d1 = (vpk * vpk - v0 * v0) / (2.0 * a1), d3 = vpk * vpk / (2.0 * amax);
    tc = fmax(0.0, (dp - d1 - d3) / vmax);
  }
  double tt = h, xf = 0.0, vf = v0, s;
  s = fmin(tt, t1);
  xf += vf * s + 0.5 * a1 * s * s;
  vf += a1 * s;
  tt -= s;
  s = fmin(tt, tc);
  xf += vf * s;
  tt -= s;
  s = fmin(tt, t3);
  xf += vf * s - 0.5 * amax * s * s;
  vf -= amax * s;
  tt -= s;
  if (tt > 0.0) { /* arrived within h: land exactly, no round-off creep */
    *x = goal;
    *v = 0.0;
  } else {
    *x += sg * xf;
    *v = sg * vf;
  }
  return h - tt;
}

void dr_stage_init(dr_stage *s, const dr_spec_si *si, const double start_pos[2]) {
  DR_ASSERT(s && si && start_pos);
  memset(s, 0, sizeof *s);
  double k = dr_stage_usteps_per_m(si);
  long lim = dr_stage_travel_usteps(si);
  for (int i = 0; i < 2; i++) {
    dr_stage_axis *a = &s->axis[i];
    DR_ASSERT(isfinite(start_pos[i]));
    long f = lround(start_pos[i] * k);
    if (f > lim) f = lim;
    if (f < -lim) f = -lim;
    a->field = f;
    /* without homing the counter has no idea where the carriage is */
    a->counter = si->stage_homing ? f : 0;
    a->sched = (double)a->counter;
    a->goal = a->counter;
    a->rotor = (double)f / k;
  }
  s->powered = si->controller_mode != DR_MODE_OFF;
}

void dr_stage_update(dr_stage *s, const dr_spec_si *si, double h, const double target[2],
                     const double actual[2], double rotor_pos[2], double rotor_vel[2]) {
  DR_ASSERT(s && si && target && actual && rotor_pos && rotor_vel);
  DR_ASSERT(h > 0.0);
  double k = dr_stage_usteps_per_m(si);
  long lim = dr_stage_travel_usteps(si);
  double slip_lag = 2.0 * si->stage_microsteps; /* microsteps: half an electrical cycle */
  long slip_jump = 4L * si->stage_microsteps;   /* microsteps: one electrical cycle */
  double amax = si->stage_max_accel * k, vmax = si->stage_max_step_rate;
  for (int i = 0; i < 2; i++) {
    dr_stage_axis *a = &s->axis[i];
    DR_ASSERT(isfinite(target[i]) && isfinite(actual[i]));
    if (!s->powered) { /* locked at its position, driver off: no pulses, no current */
      a->moving = 0;
      a->rate = 0.0;
      a->sched = (double)a->counter;
      rotor_pos[i] = a->rotor;
      rotor_vel[i] = 0.0;
      continue;
    }
    /* pole slip: the field that drove the last physics step against where the load got.
     * Beyond half an electrical cycle the torque reverses and the rotor drops back whole
     * cycles toward the load; the counter never learns. */
    double lag = (double)a->field - actual[i] * k;
    if (fabs(lag) > slip_lag) {
      long n = (long)ceil((fabs(lag) - slip_lag) / (double)slip_jump);
      a->field += (lag > 0.0 ? -1 : 1) * n * slip_jump;
      a->missed += n * slip_jump;
      a->slips += (int)n;
    }
    long goal = lround(target[i] * k);
    if (goal > lim) goal = lim;
    if (goal < -lim) goal = -lim;
    a->goal = goal;
    double x = a->sched, v = a->rate;
    double active = profile_follow(&x, &v, (double)goal, amax, vmax, h);
    long dn = lround(x) - a->counter;
    /* limit switches act on the carriage, i.e. on the field frame */
    if ((dn > 0 && a->field + dn > lim) || (dn < 0 && a->field + dn < -lim)) {
      long room = dn > 0 ? lim - a->field : -lim - a->field;
      dn = (dn > 0) ? (room > 0 ? room : 0) : (room < 0 ? room : 0);
      x = (double)(a->counter + dn);
      v = 0.0; /* hard stop at the switch */
      if (dn == 0) active = 0.0;
    }
    /* the rotor follows the profile between the microstep pulses (its magnetic spring and the
       carriage's inertia filter the 12 um staircase, pulses come every 50 us at full rate): the
       carriage is driven along the continuous profile, in the field frame; the pulses, the
       counter and the field stay whole microsteps. Driving the staircase sampled at the physics
       step made the carriage's velocity the step's pulse count / h, and the frame's reaction (up
       to 1 g of specific force within a millisecond) depended on sim.dt (docs/physics.md 11). */
    double off = (double)(a->field - a->counter); /* microsteps, field frame minus counter frame */
    rotor_pos[i] = (a->sched + off) / k;
    rotor_vel[i] = (x - a->sched) / (k * h);
    a->sched = x;
    a->rate = v;
    a->counter += dn;
    a->field += dn;
    a->rotor = (double)a->field / k;
    a->moving = active > 0.0;
    a->t_moving += active;
    a->energy += si->stage_supply_voltage *
                 (si->stage_current_move * active + si->stage_current_hold * (h - active));
  }
}

double dr_stage_energy(const dr_stage *s) {
  DR_ASSERT(s);
  return s->axis[0].energy + s->axis[1].energy;
}
