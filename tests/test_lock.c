/* test_lock.c: the stage lock (sim.stage_lock, phys.h dr_phys_lock_bodies): the hand-over keeps
 * momentum, angular momentum and a rigid state's kinetic energy; the locked body carries the
 * battery's centripetal load through the y slider as m w^2 r (analytic, steady spin about a
 * principal axis) and keeps L; a load above the motor's limit makes the shim redo the step
 * unlocked so the carriage slides; a whole drop with and without the lock ends the same; the
 * solver's convergence diagnostic changes nothing. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <string.h>

#include "body_totals.h"
#include "dr_test.h"
#include "mathx.h"
#include "sim.h"
#include "trial_util.h"

static void get_bodies(dr_phys *p, bodies *B) {
  for (int b = 0; b < DR_NBODY; b++) dr_phys_get_body(p, b, B->pos[b], B->quat[b], B->vel[b], B->omega[b]);
}

/* puts the bodies in a rigid motion: frame at x (attitude q), carriages at slider coordinates
 * s, all turning at w about the system CoM, which moves at v */
static void set_rigid(const dr_model *m, dr_state *st, const double q[4], const double x[3], const double s[2],
                      const double v[3], const double w[3]) {
  double R[9], c[DR_NBODY][3], X[3] = {0, 0, 0};
  quat_to_m3(R, q);
  for (int b = 0; b < DR_NBODY; b++) {
    double rel[3];
    v3_sub(rel, m->body[b].com, m->body[0].com);
    if (b >= 1) rel[0] += s[0];
    if (b >= 2) rel[1] += s[1];
    m3_apply(c[b], R, rel);
    v3_add(c[b], c[b], x);
    v3_axpy(X, m->body[b].mass / m->total_mass, c[b]);
  }
  for (int b = 0; b < DR_NBODY; b++) {
    double r[3], vb[3];
    v3_sub(r, c[b], X);
    v3_cross(vb, w, r);
    v3_add(vb, vb, v);
    dr_phys_set_body(st->phys, b, c[b], q, vb, w);
  }
}

static dr_model *spin_model(const char *force_limit) {
  const char *sets[] = {"sim.gravity=0", "ground.enabled=false", force_limit};
  return tu_model(sets, TU_N(sets));
}

/* lock and unlock of a rigid tumbling state: P, L and T kept (to float precision), poses and
 * slider coordinates unchanged */
static void handover_keeps_momentum(void) {
  dr_model *m = spin_model("stage.force_limit=4.5");
  dr_state st;
  char err[256];
  ENSURE(dr_state_init(m, &st, 1, 0, err, sizeof err) == 0);
  double q[4], x[3] = {0.1, -0.2, 0.3}, s[2] = {0.012, -0.015}, v[3] = {1, -2, 3}, w[3] = {4, -7, 2.5};
  quat_from_euler(q, 0.4, -0.3, 1.2);
  set_rigid(m, &st, q, x, s, v, w);
  bodies B0, B1, B2;
  get_bodies(st.phys, &B0);
  ENSURE(dr_phys_lock_bodies(st.phys, 1) == 0);
  ENSURE(dr_phys_locked(st.phys) == 1);
  get_bodies(st.phys, &B1);
  ENSURE(dr_phys_lock_bodies(st.phys, 0) == 0);
  get_bodies(st.phys, &B2);
  double P0[3], X0[3], L0[3], T0, P1[3], X1[3], L1[3], T1, P2[3], X2[3], L2[3], T2;
  totals(m, &B0, P0, X0, L0, &T0);
  totals(m, &B1, P1, X1, L1, &T1);
  totals(m, &B2, P2, X2, L2, &T2);
  double dpos = 0;
  for (int b = 0; b < DR_NBODY; b++)
    for (int i = 0; i < 3; i++) dpos = fmax(dpos, fmax(fabs(B1.pos[b][i] - B0.pos[b][i]), fabs(B2.pos[b][i] - B0.pos[b][i])));
  fprintf(stderr, "   lock/unlock: poses within %.1e m, |L| %.6g -> %.6g -> %.6g, T %.6g -> %.6g -> %.6g\n", dpos,
          v3_norm(L0), v3_norm(L1), v3_norm(L2), T0, T1, T2);
  ENSURE(dpos < 1e-6); /* single precision inside Bullet */
  for (int i = 0; i < 3; i++) {
    ENSURE_NEAR(P1[i], P0[i], 1e-5 * v3_norm(P0));
    ENSURE_NEAR(P2[i], P0[i], 1e-5 * v3_norm(P0));
    ENSURE_NEAR(L1[i], L0[i], 1e-5 * v3_norm(L0));
    ENSURE_NEAR(L2[i], L0[i], 1e-5 * v3_norm(L0));
  }
  ENSURE_NEAR(T1, T0, 1e-5 * T0);
  ENSURE_NEAR(T2, T0, 1e-5 * T0);
  dr_state_free(&st);
  free(m);
}

/* steady spin at w about body x, battery carriage at y = s_y: x is a principal axis of the
 * whole vehicle (every part's x is 0), so the spin is steady and each carriage moves on a
 * circle: the y slider carries the battery carriage's centripetal force -m_y w^2 (y_y - Y),
 * the x slider nothing along x. Locked the shim gives it from the momentum balance over each
 * step, projected on the mid-step axis (exact to (w h)^2 / 24); unlocked, Bullet's joint
 * feedback is the same within 10 % (its rows act along the start-of-step axis, which at
 * w h = 0.02 rad lets in 0.02 of the larger z load, and its iterations are not converged). */
static void locked_carries_centripetal_load(void) {
  dr_model *m = spin_model("stage.force_limit=4.5");
  const double wx = 20.0, sy = 0.015, h = 1e-3;
  double expect = 0;
  for (int pass = 0; pass < 2; pass++) {
    dr_state st;
    char err[256];
    ENSURE(dr_state_init(m, &st, 1, 0, err, sizeof err) == 0);
    double q[4] = {0, 0, 0, 1}, x[3] = {0, 0, 0}, s[2] = {0, sy}, v[3] = {0, 0, 0}, w[3] = {wx, 0, 0};
    set_rigid(m, &st, q, x, s, v, w);
    for (int a = 0; a < 2; a++) dr_phys_slider_drive(st.phys, a == 0 ? st.joint_x : st.joint_y, 0, 4.5);
    /* the battery carriage's distance from the spin axis through the CoM, body y */
    double Y = 0;
    for (int b = 0; b < DR_NBODY; b++) Y += m->body[b].mass / m->total_mass * (m->body[b].com[1] + (b == 2 ? sy : 0.0));
    expect = -m->body[2].mass * wx * wx * (m->body[2].com[1] + sy - Y);
    if (pass == 0) ENSURE(dr_phys_lock_bodies(st.phys, 1) == 0);
    bodies B0, B1;
    get_bodies(st.phys, &B0);
    double Fy = 0, Fx = 0;
    const int n = 200;
    for (int k = 0; k < n; k++) {
      dr_phys_step(st.phys, h);
      Fy += dr_phys_slider_force(st.phys, st.joint_y) / n;
      Fx += dr_phys_slider_force(st.phys, st.joint_x) / n;
    }
    get_bodies(st.phys, &B1);
    double P0[3], X0[3], L0[3], T0, P1[3], X1[3], L1[3], T1;
    totals(m, &B0, P0, X0, L0, &T0);
    totals(m, &B1, P1, X1, L1, &T1);
    fprintf(stderr, "   %s: y slider %.6f N (m w^2 r: %.6f N), x slider %.2e N, |L| %.6g -> %.6g\n",
            pass == 0 ? "locked" : "unlocked", Fy, expect, Fx, v3_norm(L0), v3_norm(L1));
    if (pass == 0) {
      ENSURE(dr_phys_locked(st.phys) == 1); /* 2.3 N < 4.5 N: the lock stands */
      ENSURE_NEAR(Fy, expect, 1e-3 * fabs(expect));
      ENSURE(fabs(Fx) < 1e-3 * fabs(expect));
      for (int i = 0; i < 3; i++) ENSURE_NEAR(L1[i], L0[i], 1e-5 * v3_norm(L0));
    } else {
      ENSURE_NEAR(Fy, expect, 0.1 * fabs(expect));
    }
    dr_state_free(&st);
  }
  free(m);
}

/* the same spin with a 1 N motor limit: the 1.4 N load cannot be held, so the locked step is
 * redone unlocked, the lock is off afterwards, and the run is the one that never locked (to
 * float rounding of the hand-over): the battery carriage slides outward */
static void overload_redoes_unlocked(void) {
  dr_model *m = spin_model("stage.force_limit=1.0");
  bodies B[2];
  for (int pass = 0; pass < 2; pass++) {
    dr_state st;
    char err[256];
    ENSURE(dr_state_init(m, &st, 1, 0, err, sizeof err) == 0);
    double q[4] = {0, 0, 0, 1}, x[3] = {0, 0, 0}, s[2] = {0, 0.015}, v[3] = {0, 0, 0}, w[3] = {20, 0, 0};
    set_rigid(m, &st, q, x, s, v, w);
    for (int a = 0; a < 2; a++) dr_phys_slider_drive(st.phys, a == 0 ? st.joint_x : st.joint_y, 0, 1.0);
    if (pass == 0) ENSURE(dr_phys_lock_bodies(st.phys, 1) == 0);
    dr_phys_step(st.phys, 1e-3);
    long steps = 0, redone = 0;
    dr_phys_lock_counts(st.phys, &steps, &redone);
    ENSURE(steps == (pass == 0) && redone == (pass == 0));
    ENSURE(dr_phys_locked(st.phys) == 0);
    for (int k = 0; k < 50; k++) dr_phys_step(st.phys, 1e-3);
    get_bodies(st.phys, &B[pass]);
    dr_state_free(&st);
  }
  double d[3], R[9], db[3], dpos = 0;
  v3_sub(d, B[0].pos[2], B[0].pos[1]);
  quat_to_m3(R, B[0].quat[1]);
  m3_apply_t(db, R, d);
  double rel0 = m->body[2].com[1] - m->body[1].com[1] + 0.015;
  for (int b = 0; b < DR_NBODY; b++)
    for (int i = 0; i < 3; i++) dpos = fmax(dpos, fabs(B[0].pos[b][i] - B[1].pos[b][i]));
  fprintf(stderr, "   overload: redone unlocked; the battery carriage moved out %.3f mm in 51 ms, %.1e m from the run that never locked\n",
          1e3 * (db[1] - rel0), dpos);
  ENSURE(db[1] - rel0 > 1e-3);
  ENSURE(dpos < 1e-5); /* float rounding of the hand-over (3e-8 m) grown over 51 steps */
  free(m);
}

typedef struct lock_obs {
  long steps, redone;
  double F_locked_rest; /* N s: ground impulse of the locked steps at rest, and their time (s) */
  double T_locked_rest;
} lock_obs;

static void count_locks(void *user, const dr_model *m, const dr_state *s) {
  lock_obs *o = user;
  dr_phys_lock_counts(s->phys, &o->steps, &o->redone);
  if (dr_phys_locked(s->phys) && s->rest_since >= 0) {
    o->F_locked_rest += s->ground_force * m->dt;
    o->T_locked_rest += m->dt;
  }
}

/* a 15 m drop (device off, tips over onto an arm and comes to rest): with the lock the rest
 * is solved as one body; the end state is the same, and the ground carries the weight to 1e-4
 * on the locked steps at rest (rest_force, the mean over the whole rest window, also holds
 * steps before the lock, where the vehicle still settles: it is within 1 %, the bound of
 * test_drop) */
static void drop_ends_the_same(void) {
  dr_result r[3];
  lock_obs o[3];
  memset(o, 0, sizeof o);
  dr_model *m = NULL;
  const char *mode[3] = {"sim.stage_lock=true", "sim.stage_lock=false", "sim.lock_tolerance=0"};
  for (int pass = 0; pass < 3; pass++) {
    const char *sets[] = {"release.roll=2.5", "release.pitch=-2.5", mode[pass]};
    dr_observer obs;
    memset(&obs, 0, sizeof obs);
    obs.user = &o[pass];
    obs.on_step = count_locks;
    r[pass] = tu_run_model(sets, TU_N(sets), &obs, pass ? NULL : &m);
  }
  double W = m->total_mass * m->spec.sim_gravity;
  fprintf(stderr, "   lock on/off: locked steps %ld (redone %ld) / %ld, final tilt %.5f / %.5f deg, rest force %.5f / %.5f N (W %.5f)\n",
          o[0].steps, o[0].redone, o[1].steps, r[0].final_tilt, r[1].final_tilt, r[0].rest_force, r[1].rest_force, W);
  double F_rest = o[0].F_locked_rest / o[0].T_locked_rest;
  fprintf(stderr, "   ground force on the locked steps at rest: %.6f N over %.3f s (W %.6f N)\n", F_rest, o[0].T_locked_rest, W);
  ENSURE(o[0].steps >= 100);
  ENSURE(o[0].T_locked_rest >= 0.05);
  ENSURE_NEAR(F_rest, W, 1e-4 * W);
  ENSURE(o[1].steps == 0);
  ENSURE(r[0].rested && r[1].rested);
  ENSURE(r[0].tipped_over == r[1].tipped_over);
  ENSURE_NEAR(r[0].final_tilt, r[1].final_tilt, 0.01);
  /* the window starts once the frame is below sim.rest_speed, so its mean may be off by up to
     M rest_speed / rest_time = 0.5 % of W, more while a carriage still settles (physics.md: 1 %) */
  ENSURE_NEAR(r[0].rest_force, W, 1e-2 * W);
  ENSURE_NEAR(r[1].rest_force, W, 1e-2 * W);
  ENSURE_NEAR(r[0].sim_time, r[1].sim_time, 0.05);
  ENSURE(r[0].energy_gain_max <= r[1].energy_gain_max + 1e-3);
  /* the locked solver's stopping tolerance (1e-5 m/s) against all 20 iterations: the ground
     force on the locked steps at rest (rest_force also averages the settling before the lock,
     where the two runs differ a little) */
  double F_rest0 = o[2].F_locked_rest / o[2].T_locked_rest;
  fprintf(stderr, "   lock_tolerance 1e-5 / 0: ground force locked at rest %.6f / %.6f N, final tilt %.6f / %.6f deg\n",
          F_rest, F_rest0, r[0].final_tilt, r[2].final_tilt);
  ENSURE(o[2].steps >= 100 && o[2].T_locked_rest >= 0.05);
  ENSURE_NEAR(F_rest, F_rest0, 1e-4 * W);
  ENSURE_NEAR(r[0].final_tilt, r[2].final_tilt, 1e-3);
  free(m);
}

/* the solver's convergence diagnostic (phys.h dr_phys_set_diagnostics) only reads: a drop with
 * it on steps bit for bit as without, and it counts every step with contacts, locked or not,
 * each kind of row in exactly one bin. What it shows (freefall-15m): locked steps, solved to
 * 1e-5 m/s, end converged; unlocked, the contact normals converge in the 20 iterations and the
 * slider rows mostly do not (still moving >= 1e-3 m/s in 517 of 654 steps) */
static void diagnostic_is_read_only(void) {
  const char *sets[] = {"aero.enabled=true", "release.roll=2.5", "release.pitch=-2.5"};
  dr_model *m = tu_model(sets, TU_N(sets));
  dr_state a, b;
  char err[256];
  ENSURE(dr_state_init(m, &a, 1, 0, err, sizeof err) == 0 && dr_state_init(m, &b, 1, 0, err, sizeof err) == 0);
  dr_phys_set_diagnostics(b.phys, 1);
  int da = 0, db = 0, same = 1;
  long n = 0;
  while (!(da && db)) {
    if (!da) da = dr_step(m, &a);
    if (!db) db = dr_step(m, &b);
    same &= da == db && memcmp(a.pos, b.pos, sizeof a.pos) == 0 && memcmp(a.vel, b.vel, sizeof a.vel) == 0 &&
            memcmp(a.omega, b.omega, sizeof a.omega) == 0;
    n++;
  }
  ENSURE(same && n > 1000);
  long c[2][3][DR_PHYS_CONV_BINS], steps[2], none[3][DR_PHYS_CONV_BINS];
  for (int l = 0; l < 2; l++) steps[l] = dr_phys_convergence(b.phys, l, c[l]);
  ENSURE(dr_phys_convergence(a.phys, 0, none) == 0 && dr_phys_convergence(a.phys, 1, none) == 0);
  for (int l = 0; l < 2; l++)
    for (int k = 0; k < 3; k++) {
      long sum = 0;
      for (int i = 0; i < DR_PHYS_CONV_BINS; i++) sum += c[l][k][i];
      ENSURE(sum == steps[l]);
    }
  const char *kind[3] = {"joint", "friction", "normal"};
  for (int l = 0; l < 2; l++)
    for (int k = 0; k < 3; k++)
      fprintf(stderr, "   %s steps (%ld), %s rows: %ld %ld %ld %ld\n", l ? "locked" : "unlocked", steps[l], kind[k], c[l][k][0],
              c[l][k][1], c[l][k][2], c[l][k][3]);
  ENSURE(steps[0] > 50 && steps[1] > 50);
  /* locked, the solver stops at 1e-5 m/s: its contact rows end converged to that; unlocked, the
     contact normals converge within the 20 iterations and the slider rows mostly do not */
  ENSURE(c[1][1][0] >= 0.95 * steps[1] && c[1][2][0] >= 0.95 * steps[1]);
  ENSURE(c[0][2][0] + c[0][2][1] >= 0.95 * steps[0]);
  ENSURE(c[0][0][0] < c[0][2][0] && c[0][0][3] > steps[0] / 2);
  dr_state_free(&a);
  dr_state_free(&b);
  free(m);
}

static void last_stage_pos(void *user, const dr_model *m, const dr_state *s) {
  (void)m;
  double *pos = user;
  pos[0] = s->stage_pos[0];
  pos[1] = s->stage_pos[1];
}

/* the finding behind the lock (physics.md section 1): unlocked, the slider rows' iterations do
 * not hold the battery at its command at rest; after the 15 m drop (device off, command 0,
 * tipped over onto a 52 deg tilt) it rests 9 um off it, an error that shrinks with the solver's
 * iterations, so it is the solver's: 10 slider iterations (sim.joint_iterations) against 100
 * on every row */
static void unlocked_rest_offset_is_solver_error(void) {
  double pos10[2] = {0, 0}, pos100[2] = {0, 0};
  const char *s10[] = {"aero.enabled=true", "release.roll=2.5", "release.pitch=-2.5", "sim.stage_lock=false"};
  const char *s100[] = {"aero.enabled=true", "release.roll=2.5", "release.pitch=-2.5", "sim.stage_lock=false", "sim.solver_iterations=100",
                        "sim.joint_iterations=0"};
  dr_observer obs;
  memset(&obs, 0, sizeof obs);
  obs.on_step = last_stage_pos;
  obs.user = pos10;
  dr_result r10 = tu_run(s10, TU_N(s10), &obs);
  obs.user = pos100;
  dr_result r100 = tu_run(s100, TU_N(s100), &obs);
  fprintf(stderr, "   battery carriage at rest, unlocked: %.3g m off its command at 10 slider iterations, %.3g m at 100\n",
          fabs(pos10[1]), fabs(pos100[1]));
  ENSURE(r10.rested && r100.rested && r10.tipped_over == 1 && r100.tipped_over == 1);
  ENSURE(fabs(pos10[1]) > 2e-6);
  ENSURE(fabs(pos100[1]) < 1e-2 * fabs(pos10[1]));
}

int main(void) {
  RUN_TEST(unlocked_rest_offset_is_solver_error);
  RUN_TEST(handover_keeps_momentum);
  RUN_TEST(locked_carries_centripetal_load);
  RUN_TEST(overload_redoes_unlocked);
  RUN_TEST(drop_ends_the_same);
  RUN_TEST(diagnostic_is_read_only);
  return TEST_SUMMARY();
}
