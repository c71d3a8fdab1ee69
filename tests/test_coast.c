/* test_coast.c: the reduced-coordinate flight integrator (src/coast.h) against analytic
 * results (momentum and angular momentum, the discrete parabola and its O(dt) error, the
 * slider motor's impulse on a reduced mass, energy with free carriages) and against Bullet's
 * 18-coordinate solution of the same bodies (whole trials, sim.coast on and off). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <string.h>

#include "body_totals.h"
#include "coast.h"
#include "dr_test.h"
#include "mathx.h"
#include "sim.h"
#include "trial_util.h"

/* the three bodies of a consistent reduced state: carriages at slider coordinates s, the
 * frame at x with attitude from roll/pitch/yaw, common w, slider rates sd, frame velocity v */
static void make_bodies(const dr_model *m, const double x[3], const double v[3], const double w[3],
                        const double s[2], const double sd[2], bodies *B) {
  double q[4], R[9];
  quat_from_euler(q, 0.3, -0.2, 1.1);
  quat_to_m3(R, q);
  double ex[3] = {R[0], R[3], R[6]}, ey[3] = {R[1], R[4], R[7]};
  for (int b = 0; b < DR_NBODY; b++) {
    double c[3], r[3], wxr[3];
    v3_sub(c, m->body[b].com, m->body[0].com);
    if (b >= 1) c[0] += s[0];
    if (b >= 2) c[1] += s[1];
    m3_apply(r, R, c);
    v3_add(B->pos[b], x, r);
    memcpy(B->quat[b], q, sizeof q);
    v3_cross(wxr, w, r);
    v3_add(B->vel[b], v, wxr);
    if (b >= 1) v3_axpy(B->vel[b], sd[0], ex);
    if (b >= 2) v3_axpy(B->vel[b], sd[1], ey);
    v3_copy(B->omega[b], w);
  }
}

static void read_bodies(const dr_coast *c, bodies *B) {
  for (int b = 0; b < DR_NBODY; b++) dr_coast_body(c, b, B->pos[b], B->quat[b], B->vel[b], B->omega[b]);
}

static const double zero3[DR_NBODY][3];

static void handover_round_trip(void) {
  dr_model *m = tu_model(NULL, 0);
  const double x[3] = {1, 2, 30}, v[3] = {0.5, -1, -12}, w[3] = {3, -2, 1}, s[2] = {0.012, -0.007}, sd[2] = {0.05, -0.02};
  bodies B, B2;
  make_bodies(m, x, v, w, s, sd, &B);
  dr_coast c, c2;
  dr_coast_enter(&c, m, (const double(*)[3])B.pos, (const double(*)[4])B.quat, (const double(*)[3])B.vel,
                 (const double(*)[3])B.omega);
  ENSURE_NEAR(c.s[0], s[0], 1e-12);
  ENSURE_NEAR(c.s[1], s[1], 1e-12);
  ENSURE_NEAR(c.sd[0], sd[0], 1e-12);
  ENSURE_NEAR(c.sd[1], sd[1], 1e-12);
  for (int i = 0; i < 3; i++) ENSURE_NEAR(c.w[i], w[i], 1e-12);
  read_bodies(&c, &B2);
  double err = 0;
  for (int b = 0; b < DR_NBODY; b++)
    for (int i = 0; i < 3; i++) {
      err = fmax(err, fabs(B2.pos[b][i] - B.pos[b][i]));
      err = fmax(err, fabs(B2.vel[b][i] - B.vel[b][i]));
    }
  fprintf(stderr, "   bodies -> reduced -> bodies: largest difference %.2e (m, m/s)\n", err);
  ENSURE(err < 1e-12);
  /* an inconsistent state (carriage off its axis, turning on its own): momentum and angular
     momentum are kept, the rest is projected away */
  B.pos[1][2] += 1e-4;
  B.omega[2][0] += 0.5;
  dr_coast_enter(&c2, m, (const double(*)[3])B.pos, (const double(*)[4])B.quat, (const double(*)[3])B.vel,
                 (const double(*)[3])B.omega);
  read_bodies(&c2, &B2);
  double P[3], X[3], L[3], T, P2[3], X2[3], L2[3], T2;
  totals(m, &B, P, X, L, &T);
  totals(m, &B2, P2, X2, L2, &T2);
  for (int i = 0; i < 3; i++) {
    ENSURE_NEAR(P2[i], P[i], 1e-12);
    ENSURE_NEAR(X2[i], X[i], 1e-12);
    ENSURE_NEAR(L2[i], L[i], 1e-12 * v3_norm(L));
  }
  ENSURE(T2 <= T); /* a projection onto the constraint can only remove kinetic energy */
  free(m);
}

/* tumbling at 20 rad/s while the motors drive the carriages on a sine: no torque about the
 * CoM, so L is constant; the CoM follows semi-implicit Euler's discrete parabola exactly and
 * the continuous one with the error g h t / 2 (first order: halving h halves it) */
static void free_fall_conserves_and_converges(void) {
  dr_model *m = tu_model(NULL, 0);
  const double g[3] = {0, 0, -9.81}, flim[2] = {5, 5};
  double err_h[2];
  for (int pass = 0; pass < 2; pass++) {
    double h = pass == 0 ? 1e-3 : 5e-4;
    int n = (int)lround(1.0 / h);
    const double x[3] = {0, 0, 50}, v[3] = {1, 0.5, 0}, w[3] = {20, -10, 5}, s[2] = {0, 0}, sd[2] = {0, 0};
    bodies B;
    make_bodies(m, x, v, w, s, sd, &B);
    dr_coast c;
    dr_coast_enter(&c, m, (const double(*)[3])B.pos, (const double(*)[4])B.quat, (const double(*)[3])B.vel,
                   (const double(*)[3])B.omega);
    double P0[3], X0[3], L0[3], T0, V0[3];
    totals(m, &B, P0, X0, L0, &T0);
    v3_scale(V0, P0, 1 / m->total_mass);
    double dL = 0, smax = 0, dX = 0;
    for (int k = 1; k <= n; k++) {
      double t = k * h, target[2] = {0.1 * cos(8 * t), -0.08 * sin(11 * t)};
      dr_coast_step(&c, h, g, zero3, zero3, target, flim);
      read_bodies(&c, &B);
      double P[3], X[3], L[3], T, d[3];
      totals(m, &B, P, X, L, &T);
      v3_sub(d, L, L0);
      dL = fmax(dL, v3_norm(d) / v3_norm(L0));
      smax = fmax(smax, fmax(fabs(c.s[0]), fabs(c.s[1])));
      /* semi-implicit Euler: X_k = X0 + V0 t + g h^2 k (k + 1) / 2 */
      for (int i = 0; i < 3; i++) dX = fmax(dX, fabs(X[i] - (X0[i] + V0[i] * t + 0.5 * g[i] * h * h * k * (k + 1))));
      if (k == n) err_h[pass] = X[2] - (X0[2] + V0[2] * t + 0.5 * g[2] * t * t);
    }
    fprintf(stderr, "   h = %g: |L - L0| / |L0| <= %.2e over 1 s at 20 rad/s, carriages up to %.1f mm; "
                    "CoM off the discrete parabola by %.2e m, off the continuous one by %.4e m (g h t / 2 = %.4e)\n",
            h, dL, 1e3 * smax, dX, err_h[pass], 0.5 * g[2] * h);
    ENSURE(dL < 1e-10);
    ENSURE(smax > 0.005); /* the carriages did move */
    ENSURE(dX < 1e-9);
    ENSURE_NEAR(err_h[pass], 0.5 * g[2] * h, 1e-9);
  }
  ENSURE_NEAR(err_h[0] / err_h[1], 2.0, 1e-6);
  free(m);
}

/* from rest, no rotation: one step of the x motor towards rate v. The carriages hang below
 * the frame, so moving them along x also turns the vehicle (the reaction rotation): the motor
 * sees an effective mass below the reduced mass of carriages against frame. Whatever it is,
 * an impulse J from rest gives a rate v and the kinetic energy J v / 2 (computed from the
 * bodies), no momentum and no angular momentum; at the force limit J = limit h and the
 * rate halves with the limit. */
static void motor_impulse_from_rest(void) {
  dr_model *m = tu_model(NULL, 0);
  const double g[3] = {0, 0, 0}, x[3] = {0, 0, 10}, z[3] = {0, 0, 0}, s[2] = {0, 0}, sd[2] = {0, 0};
  double mf = m->body[0].mass, mxy = m->body[1].mass + m->body[2].mass, mu = mf * mxy / (mf + mxy);
  double h = 1e-3, vt = 0.2, full = 0;
  for (int pass = 0; pass < 2; pass++) {
    double flim[2] = {pass == 0 ? 1e6 : 0.5 * full, 1e6}, target[2] = {vt, 0};
    bodies B;
    make_bodies(m, x, z, z, s, sd, &B);
    dr_coast c;
    dr_coast_enter(&c, m, (const double(*)[3])B.pos, (const double(*)[4])B.quat, (const double(*)[3])B.vel,
                   (const double(*)[3])B.omega);
    dr_coast_step(&c, h, g, zero3, zero3, target, flim);
    read_bodies(&c, &B);
    double P[3], X[3], L[3], T;
    totals(m, &B, P, X, L, &T);
    double J = c.motor_force[0] * h, rate = pass == 0 ? vt : 0.5 * vt;
    fprintf(stderr, "   %s: motor force %.4f N, rate %.6f m/s, effective mass %.4f kg (carriages against frame: "
                    "%.4f kg); kinetic energy %.6e J vs J v / 2 = %.6e J\n",
            pass == 0 ? "reaches the target" : "at half that force", c.motor_force[0], c.sd[0], J / rate, mu, T,
            0.5 * J * rate);
    if (pass == 0) {
      full = c.motor_force[0];
      ENSURE(J / vt < mu && J / vt > 0.5 * mu);
    } else {
      ENSURE_NEAR(c.motor_force[0], flim[0], 1e-9 * flim[0]);
    }
    ENSURE_NEAR(c.sd[0], rate, 1e-6 * vt); /* the target holds at the start configuration */
    ENSURE_NEAR(T, 0.5 * J * rate, 1e-5 * T);
    ENSURE_NEAR(c.motor_force[1], 0, 1e-6);
    ENSURE(v3_norm(P) < 1e-12); /* internal force: no net momentum */
    ENSURE(v3_norm(L) < 1e-12);
  }
  free(m);
}

/* carriages free (no motor force): the energy about the CoM changes only by the scheme's
 * bounded error, first order in h */
static void free_carriages_keep_energy(void) {
  dr_model *m = tu_model(NULL, 0);
  const double g[3] = {0, 0, -9.81}, flim[2] = {0, 0}, target[2] = {0, 0};
  double dE[2];
  for (int pass = 0; pass < 2; pass++) {
    double h = pass == 0 ? 1e-3 : 5e-4;
    const double x[3] = {0, 0, 50}, v[3] = {0, 0, 0}, w[3] = {4, -3, 6}, s[2] = {0.002, -0.003}, sd[2] = {0.01, 0.02};
    bodies B;
    make_bodies(m, x, v, w, s, sd, &B);
    dr_coast c;
    dr_coast_enter(&c, m, (const double(*)[3])B.pos, (const double(*)[4])B.quat, (const double(*)[3])B.vel,
                   (const double(*)[3])B.omega);
    double P[3], X[3], L[3], T0, T;
    totals(m, &B, P, X, L, &T0);
    double Trel0 = T0 - 0.5 * v3_dot(P, P) / m->total_mass;
    dE[pass] = 0;
    double smax = 0;
    for (int k = 0; k < (int)lround(0.3 / h); k++) {
      dr_coast_step(&c, h, g, zero3, zero3, target, flim);
      read_bodies(&c, &B);
      totals(m, &B, P, X, L, &T);
      double Trel = T - 0.5 * v3_dot(P, P) / m->total_mass;
      dE[pass] = fmax(dE[pass], fabs(Trel - Trel0) / Trel0);
      smax = fmax(smax, fmax(fabs(c.s[0]), fabs(c.s[1])));
    }
    fprintf(stderr, "   h = %g: free carriages (up to %.1f mm) over 0.3 s: kinetic energy about the CoM within %.2e\n", h,
            1e3 * smax, dE[pass]);
    ENSURE(dE[pass] < 2e-3);
  }
  ENSURE(dE[1] < 0.7 * dE[0]);
  free(m);
}

/* whole trials: the flight coasted against Bullet stepping the same bodies, converged (50
 * solver iterations: Bullet's 10-iteration slider solution is itself off by ~1 % in the
 * carriages' reaction). Device off: the attitude at impact agrees; the impact is then the same. */
static void trial_matches_bullet(void) {
  const char *base[] = {"aero.enabled=true", "release.height=25", "release.roll=2.5", "release.pitch=-2.7",
                        "release.omega=[10, -5, 3]", "sim.after_contact=0.05", "", ""};
  base[6] = "sim.coast=true";
  base[7] = "sim.flight_iterations=10";
  dr_result a = tu_run(base, 8, NULL);
  base[6] = "sim.coast=false";
  base[7] = "sim.flight_iterations=50";
  dr_result b = tu_run(base, 8, NULL);
  base[7] = "sim.flight_iterations=10";
  dr_result b10 = tu_run(base, 8, NULL);
  fprintf(stderr, "   25 m, tumbling: tilt at impact %.5f (coast) vs %.5f (Bullet, 50 it.) vs %.5f deg (10 it.); "
                  "impact speed %.6f vs %.6f m/s; fall %.4f vs %.4f s\n",
          a.tilt_at_impact, b.tilt_at_impact, b10.tilt_at_impact, a.impact_speed, b.impact_speed, a.fall_time,
          b.fall_time);
  ENSURE_NEAR(a.tilt_at_impact, b.tilt_at_impact, 0.01);
  ENSURE_NEAR(a.impact_speed, b.impact_speed, 1e-4);
  ENSURE_NEAR(a.fall_time, b.fall_time, 1e-3);
  ENSURE_NEAR(a.loads_total_impulse[2], b.loads_total_impulse[2], 0.005 * fabs(b.loads_total_impulse[2]));
}

int main(void) {
  RUN_TEST(handover_round_trip);
  RUN_TEST(free_fall_conserves_and_converges);
  RUN_TEST(motor_impulse_from_rest);
  RUN_TEST(free_carriages_keep_energy);
  RUN_TEST(trial_matches_bullet);
  return TEST_SUMMARY();
}
