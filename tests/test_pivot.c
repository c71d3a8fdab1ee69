/* test_pivot.c: the paper's roll test rig, a hinge about body x through the hub centre.
 * Static torque of the payload m_s g d (eq. 1: 0.0392 N m for 0.20 kg at 20 mm) and the
 * pendulum swing about the shifted equilibrium. */
#include <math.h>
#include <string.h>

#include "dr_test.h"
#include "mathx.h"
#include "trial_util.h"

static const double g = 9.81;

static double static_torque(const char *battery, const char *offset) {
  const char *sets[] = {"fixture.type=pivot_roll", "ground.enabled=false", "sim.duration=0.01", battery, offset};
  return tu_run(sets, 5, NULL).pivot_torque;
}

static void payload_static_torque(void) {
  /* the torque the 0.20 kg payload adds at 20 mm: with it minus without it (the carriage
     it rides on cancels) */
  double with = static_torque("battery.mass=0.2", "stage.offset_y=0.02");
  double without = static_torque("battery.mass=0.0001", "stage.offset_y=0.02");
  double payload = with - without, expect = -(0.2 - 0.0001) * g * 0.02;
  double total_expect = -(0.14 + 0.2) * g * 0.02; /* upper carriage 0.14 kg moves with it */
  fprintf(stderr, "   payload torque %.5f N m (analytic -m_s g d = %.5f, %+.2f%%); total %.5f (analytic %.5f, %+.2f%%)\n",
          payload, expect, 100 * (payload / expect - 1), with, total_expect, 100 * (with / total_expect - 1));
  /* sign: battery to the left (+y) rolls the left side down: negative about +x */
  ENSURE(payload < 0);
  ENSURE_NEAR(payload, expect, 0.01 * fabs(expect));
  ENSURE_NEAR(fabs(payload), 0.0392, 0.01 * 0.0392);
  /* the total carries Bullet's static joint-reaction error (documented bound 2%) */
  ENSURE_NEAR(with, total_expect, 0.02 * fabs(total_expect));
  double centred = static_torque("battery.mass=0.2", "stage.offset_y=0");
  ENSURE(fabs(centred) < 1e-4);
}

#define MAXN 4000
typedef struct { int n; double roll[MAXN]; } roll_rec;
static void on_step(void *u, const dr_model *m, const dr_state *s) {
  (void)m;
  roll_rec *r = u;
  if (r->n < MAXN) r->roll[r->n++] = s->roll;
}

static void pendulum_swings_to_twice_the_equilibrium(void) {
  /* released level with the battery shifted: an undamped pendulum swings from 0 to twice its
     equilibrium angle, tan(phi_eq) = y_c / z_c (CoM offset from the hinge) */
  const char *sets[] = {"fixture.type=pivot_roll", "ground.enabled=false", "sim.duration=1.2", "stage.offset_y=0.02",
                        "fixture.pivot_damping=0"};
  dr_model *m = tu_model(sets, 5);
  double com[3], I[9];
  dr_model_inertia_at(m, 0, 0.02, com, I);
  double phi_eq = atan2(-com[1], -com[2]); /* CoM hangs below the hinge: com[2] < 0 */
  roll_rec *rec = calloc(1, sizeof *rec);
  dr_observer o = {rec, on_step, NULL};
  dr_result r;
  char err[256];
  ENSURE(dr_trial_run(m, 1, 0, &r, &o, err, sizeof err) == 0);
  double extreme = 0;
  for (int i = 0; i < rec->n; i++)
    if (fabs(rec->roll[i]) > fabs(extreme)) extreme = rec->roll[i];
  fprintf(stderr, "   equilibrium %.3f deg; swing extreme %.3f deg (analytic %.3f, %+.2f%%)\n", phi_eq / DR_DEG,
          extreme / DR_DEG, 2 * phi_eq / DR_DEG, 100 * (extreme / (2 * phi_eq) - 1));
  ENSURE(phi_eq < 0);
  /* bound 0.2 % (physics.md section 2): undamped, the swing keeps its energy but for the
     integrator's first-order error, and the extreme is read on the 1 ms step grid */
  ENSURE_NEAR(extreme, 2 * phi_eq, 0.002 * fabs(2 * phi_eq));
  free(rec);
  free(m);
}

int main(void) {
  RUN_TEST(payload_static_torque);
  RUN_TEST(pendulum_swings_to_twice_the_equilibrium);
  return TEST_SUMMARY();
}
