/* test_aero.c: falls with quadratic drag against the analytic solution, and the sign of
 * the drag moment on a tilted vehicle (physics.md sections 2 and 6). */
#include <math.h>
#include <string.h>

#include "aero.h"
#include "dr_test.h"
#include "mathx.h"
#include "trial_util.h"

static const double g = 9.81, rho = 1.225;

/* v_t = sqrt(2 m g / (rho CdA)), t = (v_t / g) acosh(exp(g h / v_t^2)), v = v_t tanh(g t / v_t) */
static void check_fall(const char *label, const char *const *sets, int n) {
  dr_result r = tu_run(sets, n, NULL);
  double h = 0;
  for (int i = 0; i < n; i++)
    if (!strncmp(sets[i], "release.height=", 15)) h = atof(sets[i] + 15);
  double vt = sqrt(2 * r.total_mass * g / (rho * r.aero_cda));
  double t = vt / g * acosh(exp(g * h / (vt * vt))), v = vt * tanh(g * t / vt);
  fprintf(stderr, "   %s h=%g: CdA %.5f m^2, v_t %.3f m/s; fall %.4f s (analytic %.4f, %+.3f%%), impact %.3f m/s (%.3f, %+.3f%%)\n",
          label, h, r.aero_cda, vt, r.fall_time, t, 100 * (r.fall_time / t - 1), r.impact_speed, v,
          100 * (r.impact_speed / v - 1));
  ENSURE_NEAR(r.fall_time, t, 0.01 * t);
  ENSURE_NEAR(r.impact_speed, v, 0.01 * v);
}

static void point_drag_matches_analytic(void) {
  const char *a[] = {"aero.enabled=true", "aero.model=point", "aero.point_cda=0.04", "release.height=15"};
  check_fall("point", a, 4);
  const char *b[] = {"aero.enabled=true", "aero.model=point", "aero.point_cda=0.04", "release.height=25"};
  check_fall("point", b, 4);
  /* long enough to reach terminal speed */
  const char *c[] = {"aero.enabled=true", "aero.model=point", "aero.point_cda=0.04", "release.height=400", "sim.duration=60"};
  check_fall("point", c, 5);
}

static void part_drag_upright_matches_analytic(void) {
  /* upright and symmetric: part drags add up to one vertical force, the analytic case */
  const char *a[] = {"aero.enabled=true", "release.height=15"};
  check_fall("parts", a, 2);
  const char *b[] = {"aero.enabled=true", "release.height=25"};
  check_fall("parts", b, 2);
  const char *c[] = {"aero.enabled=true", "release.height=300", "sim.duration=60"};
  check_fall("parts", c, 3);
}

/* drag torque about the system CoM on a vehicle rolled by +10 deg, falling at 15 m/s */
static double roll_drag_moment(const char *mount) {
  char mnt[64];
  snprintf(mnt, sizeof mnt, "stage.mount=%s", mount);
  const char *sets[] = {"aero.enabled=true", "release.roll=10", "release.velocity=[0, 0, -15]", mnt};
  dr_model *m = tu_model(sets, 4);
  dr_state s;
  char err[256];
  dr_state_init(m, &s, 1, 0, err, sizeof err);
  double F[DR_NBODY][3], T[DR_NBODY][3], tau[3] = {0, 0, 0}, Fz = 0;
  dr_aero_forces(m, &s, F, T);
  for (int b = 0; b < DR_NBODY; b++) {
    double r[3], rxf[3];
    v3_sub(r, s.pos[b], s.com);
    v3_cross(rxf, r, F[b]);
    v3_add(tau, tau, T[b]);
    v3_add(tau, tau, rxf);
    Fz += F[b][2];
  }
  /* r x F for the drag resultant: its line of action passes through the centre of pressure
     h above the CoM along body z; a roll phi gives tau_x = -h sin(phi) Fz */
  double h = -tau[0] / (sin(10 * DR_DEG) * Fz);
  fprintf(stderr, "   %s: drag %.3f N up, moment about the CoM %.5f N m (x), centre of pressure %.1f mm above the CoM\n",
          mount, Fz, tau[0], 1000 * h);
  dr_state_free(&s);
  free(m);
  ENSURE(Fz > 0);
  return tau[0];
}

static void underslung_battery_gives_restoring_drag_moment(void) {
  double under = roll_drag_moment("under"), over = roll_drag_moment("over");
  ENSURE(under < 0); /* roll +10 deg: a negative moment rolls back: restoring */
  ENSURE(under < over); /* the under-slung CoM sits further below the centre of pressure */
  /* and in a fall the tilt decays */
  const char *sets[] = {"aero.enabled=true", "release.roll=10", "release.height=25"};
  dr_result r = tu_run(sets, 3, NULL);
  fprintf(stderr, "   25 m fall from 10 deg roll with drag: tilt at impact %.2f deg\n", r.tilt_at_impact);
  ENSURE(r.tilt_at_impact < 10.0);
}

int main(void) {
  RUN_TEST(point_drag_matches_analytic);
  RUN_TEST(part_drag_upright_matches_analytic);
  RUN_TEST(underslung_battery_gives_restoring_drag_moment);
  return TEST_SUMMARY();
}
