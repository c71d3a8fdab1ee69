/* fit_model.c: a trial's force / specific-force history and its mean over sample intervals. */
#include "fit_model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fit.h"
#include "mathx.h"

void dr_fit_history_free(dr_fit_history *h) {
  free(h->T);
  free(h->C);
  memset(h, 0, sizeof *h);
}

/* world velocity of the sensor: the system CoM, or the centre of part h->part on its body */
static void sensor_velocity(const dr_model *m, const dr_state *s, int part, double v[3]) {
  if (part < 0) {
    v3_copy(v, s->com_vel);
    return;
  }
  int b = m->parts[part].body;
  double R[9], r[3], w[3];
  quat_to_m3(R, s->quat[b]);
  m3_apply(r, R, m->part_rel[part]);
  v3_cross(w, s->omega[b], r);
  v3_add(v, s->vel[b], w);
}

static void on_step(void *user, const dr_model *m, const dr_state *s) {
  dr_fit_history *h = user;
  if (h->have_v) return;
  sensor_velocity(m, s, h->part, h->v_prev);
  h->have_v = 1;
}

static int push(dr_fit_history *h, double T, const double C[3]) {
  if (h->n == h->cap) {
    int cap = h->cap ? 2 * h->cap : 2048;
    double *t = realloc(h->T, (size_t)cap * sizeof *t);
    if (t) h->T = t;
    double *c = realloc(h->C, (size_t)cap * 3 * sizeof *c);
    if (c) h->C = c;
    if (!t || !c) {
      h->oom = 1;
      return -1;
    }
    h->cap = cap;
  }
  h->T[h->n] = T;
  v3_copy(&h->C[3 * h->n], C);
  h->n++;
  return 0;
}

static void on_substep(void *user, const dr_model *m, const dr_state *s, double dt) {
  dr_fit_history *h = user;
  double v[3] = {0, 0, 0};
  if (h->kind == DR_TRACE_FORCE) {
    v[2] = s->ground_force; /* N, vertical ground force over this sub-step */
  } else {
    /* specific force of the sensor, a - g (what an accelerometer reads), m/s^2 */
    double vel[3];
    sensor_velocity(m, s, h->part, vel);
    for (int i = 0; i < 3; i++) v[i] = (vel[i] - h->v_prev[i]) / dt;
    v[2] += m->si.sim_gravity;
    v3_copy(h->v_prev, vel);
  }
  if (h->n == 0) {
    const double zero[3] = {0, 0, 0};
    if (push(h, s->t, zero) != 0) return;
    v3_copy(h->v_first, v);
  }
  double C[3];
  v3_copy(C, &h->C[3 * (h->n - 1)]);
  v3_axpy(C, dt, v);
  if (push(h, s->t + dt, C) != 0) return;
  v3_copy(h->v_last, v);
  if (s->contact_seen && !h->contact) {
    h->contact = 1;
    h->t_contact = s->t_first;
  }
}

dr_rc dr_fit_history_run(const dr_model *m, int kind, int part, dr_workspace *ws, dr_fit_history *h, char *err,
                         size_t errlen) {
  h->n = 0;
  h->contact = 0;
  h->have_v = 0;
  h->oom = 0;
  h->kind = kind;
  h->part = part;
  memset(h->v_first, 0, sizeof h->v_first);
  memset(h->v_last, 0, sizeof h->v_last);
  h->g = m->si.sim_gravity;
  dr_observer obs = {h, on_step, on_substep};
  dr_result r;
  dr_rc rc = dr_trial_run_ws(m, 1, 0, &r, &obs, ws, err, errlen);
  if (rc != DR_OK) return rc;
  h->status = r.status;
  if (h->n == 0 || h->oom) {
    snprintf(err, errlen, "the trial recorded no sub-steps (out of memory?)");
    return DR_FAIL;
  }
  return DR_OK;
}

/* integral of the signal from the start of the trial to model time t */
static void cumulative(const dr_fit_history *h, double t, double C[3]) {
  if (t <= h->T[0]) {
    for (int i = 0; i < 3; i++) C[i] = h->C[i] + h->v_first[i] * (t - h->T[0]);
    return;
  }
  if (t >= h->T[h->n - 1]) {
    for (int i = 0; i < 3; i++) C[i] = h->C[3 * (h->n - 1) + i] + h->v_last[i] * (t - h->T[h->n - 1]);
    return;
  }
  int lo = 0, hi = h->n - 1; /* T[lo] <= t < T[hi] */
  while (hi - lo > 1) {
    int mid = (lo + hi) / 2;
    if (h->T[mid] <= t) lo = mid;
    else hi = mid;
  }
  double f = (t - h->T[lo]) / (h->T[hi] - h->T[lo]);
  for (int i = 0; i < 3; i++) C[i] = h->C[3 * lo + i] + f * (h->C[3 * hi + i] - h->C[3 * lo + i]);
}

double dr_fit_history_mean(const dr_fit_history *h, double a, double b, double t0) {
  double shift = h->t_contact - t0, ca[3], cb[3], m[3];
  cumulative(h, a + shift, ca);
  cumulative(h, b + shift, cb);
  for (int i = 0; i < 3; i++) m[i] = (cb[i] - ca[i]) / (b - a);
  if (h->kind == DR_TRACE_FORCE) return m[2];
  return h->g > 0 ? v3_norm(m) / h->g : v3_norm(m);
}

void dr_fit_sample_interval(const double *t, int n, int i, double *a, double *b) {
  double left = i > 0 ? t[i] - t[i - 1] : t[1] - t[0];
  double right = i < n - 1 ? t[i + 1] - t[i] : t[n - 1] - t[n - 2];
  *a = t[i] - 0.5 * left;
  *b = t[i] + 0.5 * right;
}

int dr_fit_sensor_part(const dr_model *m, const char *name) {
  if (!name || !name[0]) return -1;
  for (int k = 0; k < m->n_parts; k++)
    if (!strcmp(m->parts[k].name, name)) return k;
  return -2;
}
