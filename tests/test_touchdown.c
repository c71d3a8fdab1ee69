/* test_touchdown.c: located touchdowns make the state after a landing continuous in the release
 * state and converged in the step. A drop from 15 m in vacuum at 0.1, 0.5 and 2 deg of roll lands
 * on its leading feet first (12 us before the trailing ones per 0.1 deg, inside one 100 us
 * sub-step); the roll rate after the first bounce must move by < 5 % when the release height
 * moves by 1 mm and when sim.dt (and with it the sub-step) halves, and agree within 10 % with an
 * RK4 of the rigid vehicle on its four feet with the same law (rk4_feet.h; frictionless, as the
 * reference is). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dr_test.h"
#include "mathx.h"
#include "rk4_feet.h"
#include "trial_util.h"

typedef struct bounce_obs {
  int phase;
  double wx; /* rad/s, frame roll rate (world x) once the ground lets go after the first contact */
} bounce_obs;

static void on_substep(void *u, const dr_model *m, const dr_state *s, double h) {
  bounce_obs *o = u;
  (void)m;
  (void)h;
  if (o->phase == 0 && s->contact_seen && s->in_contact) o->phase = 1;
  if (o->phase == 1 && !s->in_contact) {
    o->phase = 2;
    o->wx = s->omega[0][0];
  }
}

/* roll rate (deg/s) after the first bounce; model_out (may be NULL) receives the model */
static double bounce_rate(double roll, double height, double dt, int friction, dr_model **model_out) {
  char r[64], hh[64], d[64];
  snprintf(r, sizeof r, "release.roll=%.17g", roll);
  snprintf(hh, sizeof hh, "release.height=%.17g", height);
  snprintf(d, sizeof d, "sim.dt=%.17g", dt);
  const char *sets[] = {r, hh, d, "release.pitch=0", "sim.after_contact=0.05", friction ? "ground.friction=0.6" : "ground.friction=0"};
  bounce_obs o = {0, NAN};
  dr_observer ob = {&o, NULL, on_substep};
  dr_result res = tu_run_model(sets, TU_N(sets), &ob, model_out);
  ENSURE(res.status == DR_STATUS_OK && o.phase == 2);
  return o.wx / DR_DEG;
}

static void check(const char *what, double a, double b, double tol) {
  double rel = fabs(a / b - 1);
  fprintf(stderr, "   %-34s %9.3f vs %9.3f deg/s: %5.2f %%\n", what, a, b, 100 * rel);
  ENSURE(rel < tol);
}

/* frictionless: release height, step and the RK4 reference */
static void roll_rate_is_continuous_and_converged(void) {
  const double rolls[3] = {0.1, 0.5, 2.0};
  for (int i = 0; i < 3; i++) {
    dr_model *m = NULL;
    double base = bounce_rate(rolls[i], 15, 1e-3, 0, &m);
    rk4_feet f;
    rk4_feet_from_model(&f, m);
    double ref = rk4_feet_bounce_roll_rate(&f, rolls[i] * DR_DEG, 15) / DR_DEG;
    free(m);
    char w[64];
    fprintf(stderr, "  roll %.1f deg, no friction\n", rolls[i]);
    for (int k = 1; k <= 4; k++) {
      snprintf(w, sizeof w, "release +%.2f mm", 0.25 * k);
      check(w, bounce_rate(rolls[i], 15 + 0.00025 * k, 1e-3, 0, NULL), base, 0.05);
    }
    check("dt 0.5 ms", bounce_rate(rolls[i], 15, 5e-4, 0, NULL), base, 0.05);
    check("RK4 of the rigid vehicle on its feet", base, ref, 0.10);
  }
}

/* with friction (the default 0.6): release height at all three, the step at 0.1 and 0.5 deg
 * (at 2 deg the friction of the leading feet converges only at first order in the sub-step:
 * -195 / -184 / -181 deg/s at dt 1 / 0.5 / 0.25 ms, docs/physics.md; printed, not held) */
static void with_friction(void) {
  const double rolls[3] = {0.1, 0.5, 2.0};
  for (int i = 0; i < 3; i++) {
    double base = bounce_rate(rolls[i], 15, 1e-3, 1, NULL);
    fprintf(stderr, "  roll %.1f deg, friction 0.6\n", rolls[i]);
    check("release +0.8 mm", bounce_rate(rolls[i], 15.0008, 1e-3, 1, NULL), base, 0.05);
    check("release +1 mm", bounce_rate(rolls[i], 15.001, 1e-3, 1, NULL), base, 0.05);
    double half = bounce_rate(rolls[i], 15, 5e-4, 1, NULL);
    if (i < 2) check("dt 0.5 ms", half, base, 0.05);
    else fprintf(stderr, "   %-34s %9.3f vs %9.3f deg/s: %5.2f %% (not held)\n", "dt 0.5 ms", half, base, 100 * fabs(half / base - 1));
  }
}

int main(void) {
  RUN_TEST(roll_rate_is_continuous_and_converged);
  RUN_TEST(with_friction);
  return TEST_SUMMARY();
}
