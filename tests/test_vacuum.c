/* test_vacuum.c: free fall without ground or air. Moving the battery is an internal
 * force: total angular momentum is conserved and the frame only makes the small,
 * reversible reaction rotation -mu h dy / (I + mu y^2) (physics.md section 2). No gravity torque. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <string.h>

#include "dr_test.h"
#include "mathx.h"
#include "trial_util.h"

#define MAXS 20000
typedef struct rec {
  int n;
  double t[MAXS], roll[MAXS], pitch[MAXS], yaw[MAXS], sx[MAXS], sy[MAXS], L[MAXS][3];
} rec;

static void on_step(void *u, const dr_model *m, const dr_state *s) {
  rec *r = u;
  if (r->n >= MAXS) return;
  r->t[r->n] = s->t;
  r->roll[r->n] = s->roll;
  r->pitch[r->n] = s->pitch;
  r->yaw[r->n] = dr_state_yaw(s);
  r->sx[r->n] = s->stage_pos[0];
  r->sy[r->n] = s->stage_pos[1];
  dr_state_angular_momentum(m, s, r->L[r->n]);
  r->n++;
}

static rec *record(const char *const *sets, int n, dr_model **model_out) {
  rec *r = calloc(1, sizeof *r);
  dr_observer o = {r, on_step, NULL};
  tu_run_model(sets, n, &o, model_out);
  return r;
}

static void angular_momentum_is_conserved(void) {
  const char *sets[] = {"ground.enabled=false", "sim.duration=2", "release.omega=[20, -10, 5]",
                        "stage.drive=sine", "stage.offset_x=0.02", "stage.offset_y=0.02", "stage.sine_period=0.5"};
  rec *r = record(sets, TU_N(sets), NULL);
  double L0 = v3_norm(r->L[0]), drift = 0;
  for (int i = 0; i < r->n; i++) {
    double d[3];
    v3_sub(d, r->L[i], r->L[0]);
    drift = fmax(drift, v3_norm(d));
  }
  fprintf(stderr, "   |L0| = %.4e kg m^2/s, max |L - L0| / |L0| = %.2e over %.1f s\n", L0, drift / L0, r->t[r->n - 1]);
  ENSURE(drift / L0 < 1e-3);
  free(r);
}

/* mu h / I from the model: the moving body against the rest, about the system CoM; *second:
 * mu / I, whose product with the offset squared is the relative change of the inertia the
 * linear law leaves out */
static double reaction_ratio(const dr_model *m, int axis, double *second) {
  int moving_first = axis == 1 ? DR_BODY_CARRIAGE_Y : DR_BODY_CARRIAGE_X;
  double ms = 0, mf = 0, zs = 0, zf = 0;
  for (int b = 0; b < DR_NBODY; b++) {
    if (b >= moving_first) {
      ms += m->body[b].mass;
      zs += m->body[b].mass * m->body[b].com[2];
    } else {
      mf += m->body[b].mass;
      zf += m->body[b].mass * m->body[b].com[2];
    }
  }
  zs /= ms;
  zf /= mf;
  double mu = ms * mf / (ms + mf), h = zf - zs; /* moving mass hangs h below the rest */
  double I = axis == 1 ? m->inertia[0] : m->inertia[4];
  *second = mu / I;
  return mu * h / I;
}

static void reaction_rotation(int axis) {
  const char *sets_y[] = {"ground.enabled=false", "sim.duration=3", "stage.drive=sine", "stage.offset_y=0.02",
                          "stage.sine_period=1"};
  const char *sets_x[] = {"ground.enabled=false", "sim.duration=3", "stage.drive=sine", "stage.offset_x=0.02",
                          "stage.sine_period=1"};
  dr_model *m;
  rec *r = record(axis == 1 ? sets_y : sets_x, 5, &m);
  double mu_I, k = reaction_ratio(m, axis, &mu_I);
  /* roll responds to y: L_x = (I + mu y^2) phidot + mu h ydot = 0; pitch to x, with the opposite sign */
  double amp_meas = 0, amp_pred = 0, worst = 0, lin = 0;
  for (int i = 0; i < r->n; i++) {
    double ang = axis == 1 ? r->roll[i] : r->pitch[i];
    /* exact: d phi = -mu h dy / (I + mu y^2), so phi = -(k / s) (atan(s y) - atan(s y0)), s^2 = mu / I */
    double sq = sqrt(mu_I), u = axis == 1 ? r->sy[i] : r->sx[i], u0 = axis == 1 ? r->sy[0] : r->sx[0];
    double pred = (axis == 1 ? -1 : 1) * k / sq * (atan(sq * u) - atan(sq * u0));
    lin = fmax(lin, fabs(k * (u - u0)));
    amp_meas = fmax(amp_meas, fabs(ang));
    amp_pred = fmax(amp_pred, fabs(pred));
    worst = fmax(worst, fabs(ang - pred));
  }
  /* after whole periods the stage is back at centre: so is the frame (no steady rotation) */
  double end_ang = 0;
  for (int i = 0; i < r->n; i++)
    if (fabs(r->t[i] - 3.0) < 1e-9) end_ang = axis == 1 ? r->roll[i] : r->pitch[i];
  /* the linear law phi = -k (y - y0) takes the inertia of the centred stage; at offset A it is
     mu A^2 larger, and the law's amplitude is off by about mu A^2 / (3 I): 0.7 % here, which the
     exact law above removes. Bound 0.1 % of the amplitude (physics.md section 2). */
  const double tol = 1e-3;
  fprintf(stderr, "   %s: mu h / I = %.4f rad/m; amplitude %.4f deg, exact law %.4f deg (%+.3f%%; linear law %.4f deg, %+.2f%%);"
                  " worst error %.5f deg (%.3f%% of the amplitude); after 3 periods %.5f deg\n",
          axis == 1 ? "roll from y" : "pitch from x", k, amp_meas / DR_DEG, amp_pred / DR_DEG,
          100 * (amp_meas / amp_pred - 1), lin / DR_DEG, 100 * (amp_meas / lin - 1), worst / DR_DEG,
          100 * worst / amp_pred, end_ang / DR_DEG);
  ENSURE(amp_pred > 0.5 * DR_DEG); /* the effect is visible, so the comparison means something */
  ENSURE(fabs(lin / amp_pred - 1) > 3 * tol); /* and fine enough to tell the exact law from the linear one */
  ENSURE_NEAR(amp_meas, amp_pred, tol * amp_pred);
  ENSURE(worst < tol * amp_pred);
  ENSURE(fabs(end_ang) < tol * amp_pred);
  free(r);
  free(m);
}

static void roll_reaction_to_y(void) { reaction_rotation(1); }
static void pitch_reaction_to_x(void) { reaction_rotation(0); }

/* a held offset in vacuum: no gravity torque, so no rotation at all after the release */
static void held_offset_gives_no_gravity_torque(void) {
  const char *sets[] = {"ground.enabled=false", "sim.duration=5", "stage.offset_x=0.02", "stage.offset_y=0.02"};
  rec *r = record(sets, TU_N(sets), NULL);
  double worst = 0;
  for (int i = 0; i < r->n; i++) worst = fmax(worst, fmax(fabs(r->roll[i]), fabs(r->pitch[i])));
  fprintf(stderr, "   offset 20 mm x and y held for 5 s of free fall: max |roll|, |pitch| = %.2e deg\n", worst / DR_DEG);
  ENSURE(worst < 0.01 * DR_DEG); /* a gravity torque m_s g d would give ~45 rad of roll in 5 s */
  free(r);
}

static void far_from_origin_matches_near_origin(void) {
  /* gravity off so the reference really stays at the origin; stage moving both axes, 10 s */
  const char *near[] = {"ground.enabled=false", "sim.gravity=0", "sim.duration=10", "release.height=0.001",
                        "sim.recenter=false", "stage.drive=sine", "stage.offset_x=0.02", "stage.offset_y=0.015",
                        "stage.sine_period=0.7", "release.omega=[3, 2, 1]"};
  const char *far[] = {"ground.enabled=false", "sim.gravity=0", "sim.duration=10", "release.height=25",
                       "sim.recenter=true", "stage.drive=sine", "stage.offset_x=0.02", "stage.offset_y=0.015",
                       "stage.sine_period=0.7", "release.omega=[3, 2, 1]"};
  const char *raw[] = {"ground.enabled=false", "sim.gravity=0", "sim.duration=10", "release.height=25",
                       "sim.recenter=false", "stage.drive=sine", "stage.offset_x=0.02", "stage.offset_y=0.015",
                       "stage.sine_period=0.7", "release.omega=[3, 2, 1]"};
  rec *a = record(near, TU_N(near), NULL), *b = record(far, TU_N(far), NULL), *c = record(raw, TU_N(raw), NULL);
  double worst = 0, worst_raw = 0;
  for (int i = 0; i < a->n && i < b->n && i < c->n; i++) {
    double d[3] = {a->roll[i] - b->roll[i], a->pitch[i] - b->pitch[i], remainder(a->yaw[i] - b->yaw[i], 2 * DR_PI)};
    double e[3] = {a->roll[i] - c->roll[i], a->pitch[i] - c->pitch[i], remainder(a->yaw[i] - c->yaw[i], 2 * DR_PI)};
    for (int k = 0; k < 3; k++) {
      worst = fmax(worst, fabs(d[k]));
      worst_raw = fmax(worst_raw, fabs(e[k]));
    }
  }
  fprintf(stderr, "   25 m up, re-centred: attitude differs from the origin run by %.2e deg; without re-centring %.3f deg\n",
          worst / DR_DEG, worst_raw / DR_DEG);
  ENSURE(a->n == b->n);
  /* bound 0.005 deg (physics.md section 2): a tenth of what the same run without re-centring drifts */
  ENSURE(worst < 0.005 * DR_DEG);
  free(a);
  free(b);
  free(c);
}

int main(void) {
  RUN_TEST(angular_momentum_is_conserved);
  RUN_TEST(roll_reaction_to_y);
  RUN_TEST(pitch_reaction_to_x);
  RUN_TEST(held_offset_gives_no_gravity_torque);
  RUN_TEST(far_from_origin_matches_near_origin);
  return TEST_SUMMARY();
}
