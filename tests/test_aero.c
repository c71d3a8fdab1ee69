/* test_aero.c: falls with quadratic drag against the analytic solution, and the drag force
 * and moment on a tilted vehicle against the per-part law summed from the rig's geometry
 * (physics.md section 2). */
#include <math.h>
#include <string.h>

#include <droprig/model.h>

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
  /* documented bound (physics.md section 2): within 0.1 % (measured <= 0.03 %: the 1 ms step) */
  ENSURE_NEAR(r.fall_time, t, 0.001 * t);
  ENSURE_NEAR(r.impact_speed, v, 0.001 * v);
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

/* The analytic drag of the per-part law (physics.md sections 1 and 9, "Drag") for a vehicle in
 * pure translation at velocity v through still air, from the rig's geometry alone: each part k
 * with drag takes F_k = -1/2 rho Cd_k A_k(u) |v| v at its centre, A_k its shape's area projected
 * along u = v / |v| (box: 4 (hy hz |ux| + hx hz |uy| + hx hy |uz|); cylinder of radius r, half
 * length L along its z: 4 r L sqrt(1 - uz^2) + pi r^2 |uz|; capsule: + pi r^2), each prop disc
 * -1/2 rho Cd_prop A_prop |v_z| v. All forces are parallel, so the moment about the system CoM
 * is sum (c_k - CoM) x F_k. Body axes in and out; the stage centred. */
static void analytic_drag(const dr_model *m, const double vb[3], double F[3], double tau[3]) {
  const dr_spec *sp = &m->spec;
  double V = v3_norm(vb), u[3];
  v3_scale(u, vb, 1 / V);
  v3_set(F, 0, 0, 0);
  v3_set(tau, 0, 0, 0);
  for (int k = 0; k < m->n_parts; k++) {
    const dr_part *p = &m->parts[k];
    int kind = dr_part_classes[p->cls].drag;
    if (kind == DR_DRAG_NONE) continue;
    double cd = kind == DR_DRAG_ARM ? sp->aero_cd_arm : kind == DR_DRAG_CYLINDER ? sp->aero_cd_cylinder : sp->aero_cd_box;
    double up[3], A;
    m3_apply_t(up, p->rot, u);
    const double *e = p->half;
    if (p->shape == DR_SHAPE_BOX)
      A = 4 * (e[1] * e[2] * fabs(up[0]) + e[0] * e[2] * fabs(up[1]) + e[0] * e[1] * fabs(up[2]));
    else
      A = 4 * e[0] * e[2] * sqrt(fmax(0, 1 - up[2] * up[2])) +
          DR_PI * e[0] * e[0] * (p->shape == DR_SHAPE_CAPSULE ? 1 : fabs(up[2]));
    double f[3], r[3], rxf[3];
    v3_scale(f, vb, -0.5 * sp->aero_rho * cd * A * V);
    v3_sub(r, p->pos, m->com);
    v3_cross(rxf, r, f);
    v3_add(F, F, f);
    v3_add(tau, tau, rxf);
  }
  for (int j = 0; j < DR_NARM; j++) {
    double f[3], r[3], rxf[3];
    v3_scale(f, vb, -0.5 * sp->aero_rho * sp->aero_cd_prop * sp->aero_prop_area * fabs(vb[2]));
    v3_add(r, m->prop_rel[j], m->body[0].com);
    v3_sub(r, r, m->com);
    v3_cross(rxf, r, f);
    v3_add(F, F, f);
    v3_add(tau, tau, rxf);
  }
}

/* drag torque about the system CoM on a vehicle rolled by +10 deg, falling at 15 m/s: the
 * model's forces (dr_aero_forces) against the analytic sum over the parts */
static double roll_drag_moment(const char *mount) {
  char mnt[64];
  snprintf(mnt, sizeof mnt, "stage.mount=%s", mount);
  const char *sets[] = {"aero.enabled=true", "release.roll=10", "release.velocity=[0, 0, -15]", mnt};
  dr_model *m = tu_model(sets, 4);
  dr_state s;
  char err[256];
  ENSURE(dr_state_init(m, &s, 1, 0, err, sizeof err) == 0);
  double F[DR_NBODY][3], T[DR_NBODY][3], tau[3] = {0, 0, 0}, Fsum[3] = {0, 0, 0};
  dr_aero_forces(m, &s, F, T);
  for (int b = 0; b < DR_NBODY; b++) {
    double r[3], rxf[3];
    v3_sub(r, s.pos[b], s.com);
    v3_cross(rxf, r, F[b]);
    v3_add(tau, tau, T[b]);
    v3_add(tau, tau, rxf);
    v3_add(Fsum, Fsum, F[b]);
  }
  /* the analytic value, in body axes, turned into the world by the release attitude */
  double R[9], vw[3] = {0, 0, -15}, vb[3], Fa_b[3], ta_b[3], Fa[3], ta[3];
  quat_to_m3(R, s.quat[0]);
  m3_apply_t(vb, R, vw);
  analytic_drag(m, vb, Fa_b, ta_b);
  m3_apply(Fa, R, Fa_b);
  m3_apply(ta, R, ta_b);
  double Fz = Fsum[2];
  /* r x F for the drag resultant: its line of action passes through the centre of pressure
     h above the CoM along body z; a roll phi gives tau_x = -h sin(phi) Fz */
  double h = -tau[0] / (sin(10 * DR_DEG) * Fz);
  fprintf(stderr, "   %s: drag %.4f N up (analytic %.4f), moment about the CoM %.6f N m (x; analytic %.6f, %.1e apart;"
                  " y %.1e z %.1e), centre of pressure %.1f mm above the CoM\n",
          mount, Fz, Fa[2], tau[0], ta[0], tau[0] - ta[0], tau[1], tau[2], 1000 * h);
  ENSURE(Fz > 0);
  for (int i = 0; i < 3; i++) {
    /* the same law summed two ways: equal to the rounding of the bodies' poses, which Bullet
       holds in single precision (6e-8 of a lever up to the rig's reach) */
    ENSURE_NEAR(Fsum[i], Fa[i], 1e-7 * Fz);
    ENSURE_NEAR(tau[i], ta[i], 1e-7 * Fz * m->reach);
  }
  dr_state_free(&s);
  free(m);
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
