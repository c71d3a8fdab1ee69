/* test_device_physics.c: the CoM device in the full physics. In vacuum it cannot change the
 * attitude beyond the reaction rotation mu h d / I (no gravity torque about the CoM); on the
 * pivot rig (a support off the CoM) it does reduce the roll after a disturbance; the
 * stepper stage makes a 20 mm move in the time of its acceleration-limited step profile. The
 * drag-on effect is reported. */
#include <math.h>
#include <string.h>

#include "dr_test.h"
#include "mathx.h"
#include "trial_util.h"

#define MAXS 20000
typedef struct rec {
  int n;
  double t[MAXS], tilt[MAXS], roll[MAXS], sy[MAXS];
} rec;

static void on_step(void *u, const dr_model *m, const dr_state *s) {
  (void)m;
  rec *r = u;
  if (r->n >= MAXS) return;
  r->t[r->n] = s->t;
  r->tilt[r->n] = s->tilt;
  r->roll[r->n] = s->roll;
  r->sy[r->n] = s->stage_pos[1];
  r->n++;
}

static rec *record(const char *const *sets, int n, dr_result *res, dr_model **mout) {
  rec *r = calloc(1, sizeof *r);
  dr_model *m = tu_model(sets, n);
  dr_observer o = {r, on_step, NULL};
  char err[256];
  if (dr_trial_run(m, 7, 3, res, &o, err, sizeof err) != 0) exit(3);
  if (mout) *mout = m;
  else free(m);
  return r;
}

static void vacuum_device_changes_nothing_beyond_reaction(void) {
  /* 10 deg roll, 5 deg pitch: the controller drives the stage to ~10 mm / -5 mm and keeps trying */
  const char *off[] = {"ground.enabled=false", "sim.duration=4", "release.roll=10", "release.pitch=5",
                       "controller.mode=off", "stage.travel=0.04"};
  const char *on[] = {"ground.enabled=false", "sim.duration=4", "release.roll=10", "release.pitch=5",
                      "controller.mode=roll_pitch", "stage.travel=0.04"};
  dr_result ro, rn;
  dr_model *m;
  rec *a = record(off, 6, &ro, NULL), *b = record(on, 6, &rn, &m);
  double worst = 0, max_sy = 0;
  for (int i = 0; i < a->n && i < b->n; i++) {
    worst = fmax(worst, fabs(a->tilt[i] - b->tilt[i]));
    max_sy = fmax(max_sy, fabs(b->sy[i]));
  }
  /* reaction bound: roll from y moves, mu h / I with the y carriage + battery against the rest,
     at the largest offset the stage reached (x moves add at most the same again) */
  double ms = m->body[2].mass, mf = m->body[0].mass + m->body[1].mass;
  double zs = m->body[2].com[2], zf = (m->body[0].mass * m->body[0].com[2] + m->body[1].mass * m->body[1].com[2]) / mf;
  /* per metre of stage travel; the x axis (both carriages against the frame) is of the same size */
  double k = ms * mf / (ms + mf) * (zf - zs) / m->inertia[0];
  double bound = k * max_sy * 1.5; /* y excursion, plus the smaller pitch-axis (x) excursion */
  fprintf(stderr, "   stage moved up to %.1f mm; tilt on vs off differs by at most %.3f deg (reaction bound %.3f deg);"
                  " final tilt off %.3f on %.3f deg\n",
          1000 * max_sy, worst / DR_DEG, bound / DR_DEG, ro.final_tilt, rn.final_tilt);
  ENSURE(max_sy > 0.005);            /* the device really acted */
  ENSURE(worst < bound);          /* and only the reaction rotation came of it */
  ENSURE(fabs(rn.final_tilt - ro.final_tilt) < bound / DR_DEG);
  ENSURE(rn.max_tilt >= 9.0); /* no fake self-righting torque */
  free(a);
  free(b);
  free(m);
}

static void pivot_device_reduces_roll_after_disturbance(void) {
  const char *off[] = {"fixture.type=pivot_roll", "ground.enabled=false", "sim.duration=3", "release.omega=[60, 0, 0]",
                       "controller.mode=off"};
  const char *on[] = {"fixture.type=pivot_roll", "ground.enabled=false", "sim.duration=3", "release.omega=[60, 0, 0]",
                      "controller.mode=roll_only"};
  dr_result ro, rn;
  rec *a = record(off, 5, &ro, NULL), *b = record(on, 5, &rn, NULL);
  double late_off = 0, late_on = 0;
  for (int i = 0; i < a->n; i++)
    if (a->t[i] > 2.0) late_off = fmax(late_off, fabs(a->roll[i]));
  for (int i = 0; i < b->n; i++)
    if (b->t[i] > 2.0) late_on = fmax(late_on, fabs(b->roll[i]));
  fprintf(stderr, "   pivot, 60 deg/s kick (PID): max roll off %.2f deg, on %.2f deg (%+.0f%%); after 2 s off %.2f on %.2f deg;"
                  " stage up to %.1f mm, energy %.2f J\n",
          ro.max_roll, rn.max_roll, 100 * (rn.max_roll / ro.max_roll - 1), late_off / DR_DEG, late_on / DR_DEG,
          1000 * rn.stage_max_offset, rn.stage_energy);
  ENSURE(rn.max_roll < 0.8 * ro.max_roll);
  ENSURE(late_on < 0.7 * late_off); /* the rate term damps the swing */
  ENSURE(ro.stage_energy == 0);
  ENSURE(rn.stage_energy > 0);
  free(a);
  free(b);
}

/* time the acceleration-limited (trapezoidal) step profile takes from rest at 0 to rest at D,
 * to pass x1 and then x2 (0 < x1 < x2 < D), with |a| <= a and |v| <= v (m, m/s, m/s^2) */
static double profile_time_between(double D, double a, double v, double x1, double x2) {
  double d1 = v * v / (2 * a); /* distance to reach the rate limit */
  double T, up = d1;
  if (D >= 2 * d1) T = D / v + v / a; /* accelerate, cruise, brake */
  else {
    T = 2 * sqrt(D / a); /* triangle */
    up = D / 2;
  }
  /* the crossings used here lie on the ramps: x1 on the way up, D - x2 on the way down */
  if (x1 > up || D - x2 > up) return NAN;
  return (T - sqrt(2 * (D - x2) / a)) - sqrt(2 * x1 / a);
}

static void stage_moves_20mm_in_time(void) {
  /* a 25 deg roll saturates the map law: the y carriage is sent to +20 mm (the end of travel) */
  const char *sets[] = {"ground.enabled=false", "sim.duration=0.5", "release.roll=25", "controller.mode=roll_only",
                        "controller.law=map", "imu.latency=0", "controller.lpf=1000"};
  dr_result r;
  dr_model *m;
  rec *a = record(sets, TU_N(sets), &r, &m);
  const double x1 = 0.0002, x2 = 0.0198;
  double t_start = -1, t_end = -1;
  for (int i = 0; i < a->n; i++) {
    if (t_start < 0 && a->sy[i] > x1) t_start = a->t[i];
    if (t_end < 0 && a->sy[i] > x2) t_end = a->t[i];
  }
  /* the stepper's profile in SI: microsteps per metre from the drive, the goal the last whole
     microstep inside stage.travel, stage.max_accel and stage.max_step_rate */
  const dr_spec_si *si = &m->si;
  double k = si->stage_steps_per_rev * si->stage_microsteps / (2 * DR_PI * si->stage_pinion_radius);
  double D = floor(si->stage_travel * k + 1e-9) / k;
  double expect = profile_time_between(D, si->stage_max_accel, si->stage_max_step_rate / k, x1, x2);
  fprintf(stderr, "   20 mm move: starts %.4f s, reaches 19.8 mm at %.4f s: %.4f s (step profile %.4f s, %+.2f ms; "
                  "whole move %.4f s); missed steps %d\n", t_start, t_end, t_end - t_start, expect,
          1e3 * (t_end - t_start - expect), D / (si->stage_max_step_rate / k) + si->stage_max_step_rate / k / si->stage_max_accel,
          r.stage_missed_steps);
  ENSURE(t_end > 0 && t_start >= 0);
  /* the two crossings are read on the physics step grid (one step each) */
  ENSURE(isfinite(expect));
  ENSURE_NEAR(t_end - t_start, expect, 2 * m->dt);
  ENSURE(r.stage_missed_steps == 0);
  free(a);
  free(m);
}

static void drag_fall_effect_is_reported(void) {
  const double heights[2] = {15, 25};
  for (int i = 0; i < 2; i++) {
    char h[64];
    snprintf(h, sizeof h, "release.height=%g", heights[i]);
    const char *off[] = {"aero.enabled=true", h, "release.roll=3", "release.pitch=-2", "controller.mode=off"};
    const char *on[] = {"aero.enabled=true", h, "release.roll=3", "release.pitch=-2", "controller.mode=roll_pitch"};
    dr_result a = tu_run(off, 5, NULL), b = tu_run(on, 5, NULL);
    fprintf(stderr, "   drag on, %g m, 3/-2 deg: tilt at impact off %.2f deg, on %.2f deg; max tilt off %.2f on %.2f;"
                    " retained off %d on %d\n",
            heights[i], a.tilt_at_impact, b.tilt_at_impact, a.max_tilt, b.max_tilt, a.retained, b.retained);
    ENSURE(a.status == DR_STATUS_OK && b.status == DR_STATUS_OK);
  }
}

int main(void) {
  RUN_TEST(vacuum_device_changes_nothing_beyond_reaction);
  RUN_TEST(pivot_device_reduces_roll_after_disturbance);
  RUN_TEST(stage_moves_20mm_in_time);
  RUN_TEST(drag_fall_effect_is_reported);
  return TEST_SUMMARY();
}
